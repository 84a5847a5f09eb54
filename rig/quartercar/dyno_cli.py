"""CLI subcommands ``dyno`` (the damper-dyno test, quartercar.dyno) and ``fit`` (parameters from a
measured force–velocity curve, quartercar.fit)."""
from __future__ import annotations

import math
import os

from .cli_support import CliError, fmu_path, resolve


def _positive(text, opt, what="a number > 0"):
    try:
        x = float(text)
    except ValueError:
        raise CliError(f"{opt} {text}: expected {what}") from None
    if not (math.isfinite(x) and x > 0):
        raise CliError(f"{opt} {text}: expected {what}")
    return x


def _velocities(text):
    parts = [t.strip() for t in text.split(",")]
    if not text.strip() or any(not t for t in parts):
        raise CliError(f"--velocities {text}: expected comma-separated peak velocities > 0 in m/s (e.g. 0.05,0.1,0.5)")
    out = [_positive(t, "--velocities", "comma-separated peak velocities > 0 in m/s (e.g. 0.05,0.1,0.5)")
           for t in parts]
    if len(set(out)) != len(out):
        raise CliError(f"--velocities {text}: a velocity is given twice")
    return sorted(out)


def _damper_settings(args):
    """FMU path and {parameter: value} from the FMU start values < --preset < --set (damper only)."""
    args.fmu = fmu_path(args)
    if args.fmu == "python":
        raise CliError(f"--fmu python: {args.cmd} runs the FMU; give the path of HydraulicDamper.fmu")
    st = resolve(args, args.fmu)
    if st.vehicle:
        k = next(iter(st.vehicle))
        raise CliError(f"--set {k}=...: {args.cmd} tests the damper alone; vehicle parameters do not apply")
    return st


def _full_params(fmu, overrides):
    from .fmu_params import parameter_table
    table = parameter_table(fmu)
    p = {k: info.start for k, info in table.items()}
    from .fmu_params import parse_value
    p = {k: parse_value(table[k], v, "start") for k, v in p.items()}
    p.update(overrides)
    return p


def cmd_dyno(args):
    from . import dyno
    stroke = _positive(args.stroke, "--stroke", "the stroke amplitude in m, > 0 (e.g. 0.025 for a 50 mm stroke)")
    vel = _velocities(args.velocities)
    if args.cycles < 2:
        raise CliError(f"--cycles {args.cycles}: at least 2 (the last one is measured)")
    if args.points < 16 or args.points % 4:
        raise CliError(f"--points {args.points}: points per cycle, a multiple of 4 and at least 16")
    ov = _damper_settings(args).damper
    params = _full_params(args.fmu, ov)
    try:
        d = dyno.open_damper(args.fmu, params)
        # the stroke must keep the gas volume positive: the FMU checks s_rel = ±stroke
        for s in (stroke, -stroke):
            try:
                d.force(s, 0.0)
            except RuntimeError:
                raise dyno.FmuRefused(f"s_rel = {s:g} m is outside the gas volume (V0 + A_R*s_rel > 0)") from None
        pts = dyno.run(d, stroke, vel, cycles=args.cycles, points=args.points)
    except dyno.FmuRefused as e:
        raise CliError(f"the FMU refuses these parameters: {e}") from None
    header = dyno.provenance(d, args.preset, args.set, stroke, vel, args.cycles, args.points)
    loops = dyno.write_csvs(args.out, pts, header)
    png = args.figure or os.path.splitext(args.out)[0] + ".png"
    title = (f"dyno test of {args.preset or 'the FMU defaults'}" + (f" with {' '.join(args.set)}" if args.set else "")
             + f": stroke ±{stroke * 1e3:g} mm, {vel[0]:g}–{vel[-1]:g} m/s")
    dyno.figure(pts, png, title)
    print(f"{'v_peak':>8} {'freq':>7} {'rebound':>9} {'compr.':>9} {'work':>8}")
    for p in pts:
        print(f"{p.v_peak:8.3f} {p.freq:7.3f} {p.f_rebound:9.1f} {p.f_compression:9.1f} {p.work:8.2f}")
    print(f"wrote {args.out}, {loops}, {png}")
    return 0


def cmd_fit(args):
    from . import dyno, fit
    st = _damper_settings(args)
    ov = st.damper
    try:
        data = fit.read_curve(args.data)
    except fit.CurveError as e:
        raise CliError(str(e)) from None
    base = _full_params(args.fmu, ov)
    fixed = [k for k in fit.FITTED_NAMES if st.source.get(k) == "--set"]
    if fixed:
        raise CliError(f"--set {fixed[0]}=...: fit determines {fixed[0]} itself; remove it (fitted: "
                       f"{', '.join(fit.FITTED_NAMES)})")
    try:
        res = fit.fit(args.fmu, base, data)
    except dyno.FmuRefused as e:
        raise CliError(f"the FMU refuses the base parameters (--preset/--set): {e}") from None
    except fit.FitError as e:
        raise CliError(f"--data {args.data}: {e}") from None
    name = args.name or os.path.splitext(os.path.basename(args.out))[0]
    desc = (f"fitted by quartercar fit to {os.path.basename(args.data)} (RMS relative error "
            f"{100 * res.rms:.2f} %); base: {args.preset or 'FMU start values'}"
            + (f", {' '.join(args.set)}" if args.set else ""))
    try:
        fit.write_ssv(args.out, res.params, args.fmu, name, desc)
    except OSError as e:
        raise CliError(f"--out {args.out}: cannot write ({e.strerror})") from None
    print(fit.report(res))
    png = args.figure or os.path.splitext(args.out)[0] + ".png"
    fit.figure(res, png, f"{name}: fit to {os.path.basename(args.data)}")
    print(f"wrote {args.out}, {png}")
    return 0


def add_subcommands(sub, damper_args):
    from .dyno import DEFAULT_STROKE, DEFAULT_VELOCITIES
    pd = sub.add_parser("dyno", help="damper-dyno test of the FMU: characteristic and work diagrams (CSV + figure)")
    pd.add_argument("--stroke", default=str(DEFAULT_STROKE),
                    help="stroke amplitude [m] (default %(default)s: a 50 mm stroke, ±25 mm)")
    pd.add_argument("--velocities", default=",".join(f"{v:g}" for v in DEFAULT_VELOCITIES),
                    help="peak velocities [m/s], comma-separated (default %(default)s); frequency v/(2π·stroke)")
    pd.add_argument("--cycles", type=int, default=3, help="cycles per velocity, the last measured (default 3)")
    pd.add_argument("--points", type=int, default=400, help="communication points per cycle (default 400)")
    pd.add_argument("--out", default="results/dyno.csv",
                    help="characteristic CSV (default %(default)s); the loops go to <stem>_loops.csv")
    pd.add_argument("--figure", default=None, help="figure PNG (default: <stem of --out>.png)")
    damper_args(pd)
    pd.set_defaults(func=cmd_dyno)

    pf = sub.add_parser("fit", help="fit the damping parameters to a measured force-velocity curve (-> .ssv)")
    pf.add_argument("--data", required=True, help="CSV with columns v [m/s] and F [N], signed (rebound > 0)")
    pf.add_argument("--out", required=True, help="the fitted SSP 1.0 parameter set (.ssv)")
    pf.add_argument("--name", default=None, help="name of the parameter set (default: the stem of --out)")
    pf.add_argument("--figure", default=None, help="data against fit (default: <stem of --out>.png)")
    damper_args(pf)
    pf.set_defaults(func=cmd_fit, preset_default="car_front")
