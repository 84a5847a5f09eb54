"""Command line: ``python -m quartercar figures --out results/`` reproduces every figure.

Sub-commands
------------
figures          all figures (or --only fig06,fig07,...) + their CSVs into --out
claims           the paper's claims for every relief form side by side (-> docs/claims.md)
sweep            transmissibility sweep of user-defined cases into one CSV
bump             bump (or CSV road profile) transient of user-defined cases into one CSV
fullcar          full (7-DOF) or half car on a random road, an event or a CSV road: time series + KPIs
road             write an ISO 8608 random road (or an event) as a distance-based CSV
kpi              ride/road-holding KPIs of damper cases over speeds (Dask sweep) into one CSV
vehicle-figures  full-car figures: acceleration PSD, KPIs against speed, comfort/road-holding trade-off
dyno             damper-dyno test of the FMU: force-velocity characteristic and work diagrams (CSV + figure)
fit              damping parameters fitted to a measured force-velocity curve (-> SSP 1.0 .ssv)

Damper parameters (--set NAME=VALUE, case specs) are the FMU's, read from its modelDescription;
vehicle parameters are the vehicle model's fields (--set m_s=400); see docs/rig.md, docs/vehicle.md.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import time

import numpy as np

from .damper_ref import DamperParams


from .cli_support import (CliError, Parser, check_dampers, check_scheduler, check_stiffness, fmu_path,  # noqa: E402
                          input_file, number, number_list, output_dir, output_file, parse_case, reject_with,
                          resolve)

# allowed values of the numeric options (argparse types; the --help texts show them)
FREQ = dict(lo=0.0, hi=100.0, lo_open=True, unit="Hz")
POSITIVE_NUMBER = number(0.0, lo_open=True)
SPEED = number(0.0, 100.0, lo_open=True, unit="m/s")
WORKERS = number(1, 64, integer=True)


def _settings(args, vehicle_cls):
    args.fmu = fmu_path(args)
    st = resolve(args, args.fmu, vehicle_cls)
    check_scheduler(getattr(args, "scheduler", None))
    return st


def _case_params(spec, st, fmu):
    from .fmu_params import FmuParams
    name, kw = parse_case(spec, st, fmu)
    try:
        return name, FmuParams.make(**kw)
    except TypeError as e:
        raise CliError(f"case {spec!r}: {e}") from None


def _check_quartercar_runs(args, st, model_cls, checks, t_span, span_opt):
    """Before any simulation: every damper parameter set through the FMU once, the vehicle model's
    stiffest mode against the explicit integrator's step budget."""
    import dataclasses
    check_dampers(args.fmu, checks, st)
    values = {f.name: f.default for f in dataclasses.fields(model_cls)}
    values.update(st.vehicle)
    for p, _, _ in checks:
        check_stiffness(model_cls.__name__, st, values, [p], t_span, span_opt)


def _no_relief_override(st, what):
    if "relief" in st.damper:
        raise CliError(f"{st.source.get('relief', '--set')} relief=...: {what} sets relief itself per case "
                       "(conventional / modified); remove it")


def _freqs(args, refine=True):
    """The frequencies of --freqs or --fmin/--fmax/--nfreq, with --refine's; every one checked."""
    if args.freqs is not None:
        f = np.array(number_list(args.freqs, "--freqs", **FREQ))
    else:
        if args.nfreq > 1 and not args.fmin < args.fmax:
            raise CliError(f"--fmin {args.fmin:g} --fmax {args.fmax:g}: --fmin must be below --fmax "
                           f"(or --nfreq 1)")
        f = np.geomspace(args.fmin, args.fmax, args.nfreq)
    if refine and getattr(args, "refine", None):
        parts = args.refine.split(":")
        try:
            a, b, d = (float(x) for x in parts)
        except ValueError:
            raise CliError(f"--refine {args.refine}: expected a:b:step in Hz (e.g. 10.9:11.4:0.05), or '' for none") from None
        if not (0 < a <= b <= FREQ["hi"] and d > 0 and np.isfinite(d)):
            raise CliError(f"--refine {args.refine}: expected a:b:step with 0 < a <= b <= {FREQ['hi']:g} Hz and step > 0")
        if (b - a) / d > 10000:
            raise CliError(f"--refine {args.refine}: {int((b - a) / d) + 1} frequencies, at most 10001 allowed")
        f = np.union1d(f, np.round(np.arange(a, b + 0.5 * d, d), 10))
    return f


def _damper_args(p, vehicle_help="m_s=400"):
    p.add_argument("--fmu", default=None,
                   help="path of HydraulicDamper.fmu or HydraulicDamper-fmi3.fmu (FMI 2.0 or 3.0, from its "
                        "modelDescription's fmiVersion; default: $HYDRAULIC_DAMPER_FMU, else "
                        "target/fmu/HydraulicDamper.fmu of the repository / the current directory or a parent)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="FMU parameter (any of its modelDescription, e.g. reliefSplit=true, k=160000) or vehicle "
                        f"parameter (e.g. {vehicle_help}) for every case (repeatable)")
    p.add_argument("--preset", default=None, metavar="NAME",
                   help="parameter set presets/NAME.ssv (SSP 1.0 parameter values; or a path to an .ssv); --set wins; "
                        "the full-car commands also take one per axle or corner: front=NAME,rear=NAME or "
                        "FL=NAME,FR=NAME,RL=NAME,RR=NAME")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _vehicle_epilog(model_cls, title):
    """The vehicle parameters of --set with their declared ranges (quartercar.vehicle_params)."""
    import dataclasses
    from .vehicle_params import describe
    defaults = {f.name: f.default for f in dataclasses.fields(model_cls)}
    return f"{title} (--set NAME=VALUE; checked before any run):\n" + describe(model_cls, defaults)


def _dask_args(p):
    p.add_argument("--workers", type=WORKERS, default=2,
                   help="Dask worker processes, 1-64 (1 = serial, default 2)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address (tcp://host:8786)")


def _steady_args(p):
    p.add_argument("--tol", type=number(0.0, 1.0, lo_open=True, hi_open=True), default=1e-3,
                   help="steady-state tolerance, in (0, 1) (default 1e-3)")
    p.add_argument("--t-max", type=number(0.0, 3600.0, lo_open=True, unit="s"), default=60.0,
                   help="max simulated time per frequency [s], in (0, 3600] (default 60)")


def _common(p):
    _damper_args(p)
    _dask_args(p)
    _steady_args(p)


def _opts(args):
    return {"tol": args.tol, "t_max": args.t_max}


def _meta(args, st, cases=None, freqs=None, road=None, t_end=None, extra=()):
    """Provenance lines of a quarter-car command's result file (quartercar.provenance): the FMU,
    the preset and every --set, the cases, the excitation (frequencies with the steady-state
    options, or the bump / road CSV with the duration and the integrator's tolerances)."""
    import inspect
    from .provenance import fmu_line, settings_lines
    items = [("fmu", fmu_line(args.fmu))] + settings_lines(args, st)
    if cases is not None:
        items.append(("cases", cases))
    if freqs is not None:
        items.append(("excitation", "harmonic road input x_i = X_i sin(2 pi f t), X_i per row (column X_i), "
                                    "started from the harmonic-balance state (docs/rig.md)"))
        items.append(("frequencies", f"{len(freqs)} [Hz]: " + " ".join(f"{f:.10g}" for f in freqs)))
        items.append(("steady state", f"tolerance {args.tol:g}, at most {args.t_max:g} s simulated per frequency"))
    if road is not None:
        from .model import Bump
        if isinstance(road, Bump):
            items.append(("road", f"half-round bump, h {road.h:g} m, u0 {road.u0:g} m, speed {road.speed:g} m/s"))
        else:
            items.append(("road", f"CSV {args.road_csv} (time-based, columns t, x_i)"))
        from .bump import transient
        d = {k: v.default for k, v in inspect.signature(transient).parameters.items()}
        items.append(("duration", f"{t_end:g} s per case, from rest"))
        items.append(("integration", f"{d['coupling']} coupling, rtol {d['rtol']:g}, atol_rel {d['atol_rel']:g}, "
                                     f"output every {d['dt_out']:g} s"))
    return items + list(extra)


def cmd_figures(args):
    from . import figures as F
    from .bump import transient
    from .sweep import sweep, write_csv, _damper
    from .model import Bump
    out = output_dir(args.out, "--out")
    output_dir(args.copy_to, "--copy-to")
    if args.only is not None:
        only = {x.strip() for x in args.only.split(",")}
        unknown = sorted(only - set(F.FIGURES))
        if unknown or not args.only.strip():
            raise CliError(f"--only {args.only}: unknown figure {', '.join(map(repr, unknown)) or '(none given)'}; "
                           f"known: {', '.join(sorted(F.FIGURES))}")
    else:
        only = set(F.FIGURES)
    from .model import SDOF, QuarterCar
    st = _settings(args, QuarterCar)
    _no_relief_override(st, "figures")
    ov = st.damper
    veh = tuple(sorted(st.vehicle.items()))
    freqs = _freqs(args)
    _freqs(args, refine=False)
    t_span = max(args.t_max, args.bump_time)
    _check_quartercar_runs(args, st, QuarterCar, [(c.damper, None, ()) for c in F.quartercar_cases(ov, vehicle=veh)
                                                  + F.bump_cases(ov)], t_span, "--t-max/--bump-time")
    check_dampers(args.fmu, [(c.damper, None, ()) for c in F.sdof_cases(ov)], st)
    for c in F.sdof_cases(ov):
        check_stiffness("SDOF", st, {"m": SDOF.m, "k": SDOF.k}, [c.damper], args.t_max, "--t-max")
    os.makedirs(out, exist_ok=True)
    progress = not args.no_progress
    paths = []
    qc_rows, bump_series = [], {}
    t0 = time.perf_counter()
    kinds = {F.FIGURES[n][0] for n in only}
    if "sdof" in kinds or "quartercar" in kinds:
        cases = []
        need = {c for n in only for c in F.FIGURES[n][1]}
        allc = F.sdof_cases(ov) + F.quartercar_cases(ov, vehicle=veh)
        cases = [c for c in allc if c.name in need]
        # the SDOF sweeps use the plain grid, the quarter-car sweeps also the refined band
        f_sd = _freqs(args, refine=False)
        sd_cases = [c for c in cases if c.model == "sdof"]
        qc_cases = [c for c in cases if c.model != "sdof"]
        rows = []
        if sd_cases:
            rows += sweep(sd_cases, f_sd, args.fmu, n_workers=args.workers, scheduler=args.scheduler,
                          progress=progress, options=_opts(args), desc="SDOF sweeps")
        if qc_cases:
            rows += sweep(qc_cases, freqs, args.fmu, n_workers=args.workers, scheduler=args.scheduler,
                          progress=progress, options=_opts(args), desc="quarter-car sweeps")
        sd = [r for r in rows if r["model"] == "sdof"]
        qc = [r for r in rows if r["model"] == "quartercar"]
        from .provenance import header
        if sd:
            write_csv(sd, os.path.join(out, "sweep_sdof.csv"), header("figures (SDOF sweeps)", _meta(
                args, st, cases=", ".join(c.name for c in sd_cases), freqs=f_sd)))
        if qc:
            write_csv(qc, os.path.join(out, "sweep_quartercar.csv"), header("figures (quarter-car sweeps)", _meta(
                args, st, cases=", ".join(c.name for c in qc_cases), freqs=freqs)))
            qc_rows = qc
        for n in sorted(only):
            if F.FIGURES[n][0] in ("sdof", "quartercar"):
                paths.append(F.sweep_figure(n, rows, out, freqs.min(), freqs.max()))
    if "bump" in kinds:
        need = {c for n in only for c in F.FIGURES[n][1]}
        bumps = {}
        cols = {}
        peaks = []
        road = Bump(h=args.bump_h, u0=args.bump_u0, speed=args.bump_speed)
        from tqdm.auto import tqdm
        for c in tqdm([c for c in F.bump_cases(ov) if c.name in need], desc="bump", disable=not progress,
                      file=sys.stderr):
            d = _damper(args.fmu, c.damper)
            model = QuarterCar(**dict(veh))
            r = transient(d, road=road, model=model, t_end=args.bump_time)
            bumps[c.name] = (c.title, r)
            if not cols:
                cols = {"t": r.t, "x_i": r.x_i}
            _signal_columns(cols, c.name, d, model, r)
            peaks.append({"case": c.name, "label": c.title, **r.peaks})
            bump_series[c.name] = (r.t, r.y[:, 0], r.y[:, 1], r.y[:, 2])
        from .provenance import header, write_columns, write_rows
        meta = _meta(args, st, cases=", ".join(p["case"] for p in peaks), road=road, t_end=args.bump_time)
        write_columns(os.path.join(out, "bump.csv"), cols, header("figures (bump)", meta))
        write_rows(os.path.join(out, "bump_peaks.csv"), peaks, header("figures (bump peaks)", meta))
        for n in sorted(only):
            if F.FIGURES[n][0] == "bump":
                paths.append(F.bump_figure(n, bumps, out, t_max=args.bump_time))
    if "fig_fv" in only:
        data = F.force_velocity_data(args.fmu, ov)
        from .provenance import header, write_columns
        write_columns(os.path.join(out, "force_velocity.csv"), data, header("figures (force-velocity)", _meta(
            args, st, cases=", ".join(k for k in data if k != "v_rel"), extra=[
                ("columns", "v_rel, then the FMU's f_damp of each damper at s_rel = 0")])),
            units={k: "N" for k in data if k != "v_rel"})
        paths.append(F.force_velocity_figure(data, out))
    from .sweep import by_case
    from . import claims as C
    qcd = by_case(qc_rows)
    need_qc = {"qc_conv_n2", "qc_conv_n4", "qc_mod_n2_nu0.7", "qc_mod_n2_nu1.0", "qc_mod_n2_nu1.5"}
    if need_qc <= set(qcd):
        bs = bump_series if len(bump_series) == 4 else {}
        cl = C.evaluate(qcd, bs)
        with open(os.path.join(out, "claims.md"), "w") as fh:
            fh.write(C.markdown(cl, C.header(freqs, ov)))
        print(f"claims: {sum(c['holds'] for c in cl)}/{len(cl)} hold -> {os.path.join(out, 'claims.md')}")
    if args.copy_to:
        os.makedirs(args.copy_to, exist_ok=True)
        for p in paths:
            shutil.copy2(p, args.copy_to)
    print(f"wrote {len(paths)} figures to {out} in {time.perf_counter() - t0:.1f} s")
    for p in paths:
        print("  ", p)
    return 0


def cmd_claims(args):
    """The paper's claims, one column per relief form (quartercar.claims.FORMS) -> --out (markdown)."""
    from . import claims as C
    from .model import Bump, QuarterCar
    from .sweep import write_csv
    st = _settings(args, QuarterCar)
    fixed = [k for k in ("relief", "reliefSplit", "k") if k in st.damper]
    if fixed:
        raise CliError(f"{st.source.get(fixed[0], '--set')} {fixed[0]}=...: the claims command sets "
                       "relief (per case), reliefSplit and k (per column) itself; remove it")
    output_file(args.out, "--out")
    output_file(args.csv, "--csv")
    veh = tuple(sorted(st.vehicle.items()))
    freqs = _freqs(args)
    from .figures import bump_cases, quartercar_cases
    k_t = QuarterCar(**dict(veh)).k_t
    checks = []
    for _, _, form in C.FORMS:
        o = {**st.damper, **{k: (k_t if v == "k_t" else v) for k, v in form.items()}}
        checks += [(c.damper, None, ()) for c in quartercar_cases(o, vehicle=veh) + bump_cases(o)]
    _check_quartercar_runs(args, st, QuarterCar, checks, max(args.t_max, args.bump_time), "--t-max/--bump-time")
    t0 = time.perf_counter()
    road = Bump(h=args.bump_h, u0=args.bump_u0, speed=args.bump_speed)
    given = None
    if args.rows:
        from .sweep import read_csv
        input_file(args.rows, "--rows")
        try:
            given = read_csv(args.rows)
        except (KeyError, ValueError, UnicodeDecodeError) as e:
            raise CliError(f"--rows {args.rows}: not a sweep CSV written by --csv ({type(e).__name__}: {e})") from None
        lacking = [c for c in ("case", "model", "freq_hz", "status") if not given or c not in given[0]]
        if lacking:
            raise CliError(f"--rows {args.rows}: not a sweep CSV written by --csv (no column {', '.join(lacking)})")
    try:
        rows, _, results = C.compute(args.fmu, freqs, n_workers=args.workers, scheduler=args.scheduler,
                                     progress=not args.no_progress, options=_opts(args), vehicle=veh,
                                     overrides=st.damper, bump_road=road, bump_time=args.bump_time, rows=given)
    except ValueError as e:
        raise CliError(f"claims: {e}") from None
    text = C.side_by_side(results, C.side_by_side_header(freqs, st.damper, veh))
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    old = open(args.out).read() if os.path.exists(args.out) else ""
    # a hand-written part after the generated one (docs/claims.md's notes) is kept
    notes = old[old.index(C.NOTES_MARK):] if C.NOTES_MARK in old else ""
    with open(args.out, "w") as fh:
        fh.write(text + ("\n" + notes if notes else ""))
    if args.csv:
        from .provenance import header
        write_csv(rows, args.csv, header("claims --csv", _meta(
            args, st, cases="the paper's quarter-car cases for every relief form (quartercar.claims.FORMS: "
                            + "; ".join(f"{f} = {t} {form}" for f, t, form in C.FORMS) + ")", freqs=freqs,
            extra=[("rows", f"taken from {args.rows}" if args.rows else "swept by this run")])))
    n = C.counts(results)
    print("claims that hold: " + ", ".join(f"{t} {n[f]} of {len(results[f])}" for f, t, _ in C.FORMS)
          + f" -> {args.out} ({time.perf_counter() - t0:.0f} s)")
    return 0


def cmd_sweep(args):
    from .model import QuarterCar, SDOF
    from .sweep import Case, sweep, write_csv
    model_cls = QuarterCar if args.model == "quartercar" else SDOF
    st = _settings(args, model_cls)
    output_file(args.out, "--out")
    veh = tuple(sorted(st.vehicle.items()))
    specs = [(s, _case_params(s, st, args.fmu)) for s in args.case]
    freqs = _freqs(args)
    _check_quartercar_runs(args, st, model_cls, [(p, s, ()) for s, (_, p) in specs], args.t_max, "--t-max")
    cases = [Case(name, p, args.model, veh) for _, (name, p) in specs]
    rows = sweep(cases, freqs, args.fmu, n_workers=args.workers, scheduler=args.scheduler,
                 progress=not args.no_progress, options=_opts(args))
    from .provenance import header
    write_csv(rows, args.out, header("sweep", _meta(
        args, st, cases=f"model {args.model}; " + "; ".join(f"{name} = {s}" for s, (name, _) in specs),
        freqs=freqs)))
    print(f"wrote {len(rows)} rows to {args.out}")
    return 0


def _signal_columns(cols, name, damper, model, r):
    """Time-series columns of one case: states, accelerations, travel, damper force, valve, tyre load."""
    from .signals import quartercar_signals
    sig = quartercar_signals(damper, model, r)
    for j, q in enumerate(("x", "xd", "x1", "x1d")):
        cols[f"{name}:{q}"] = r.y[:, j]
    for q in ("xdd", "x1dd", "s_rel", "v_rel", "f", "f_damp", "valve", "F_tyre"):
        cols[f"{name}:{q}"] = sig[q]


def cmd_bump(args):
    from tqdm.auto import tqdm
    from .bump import transient
    from .model import Bump, QuarterCar, TableInput
    from .roads import RoadCsvError
    from .sweep import _damper
    st = _settings(args, QuarterCar)
    output_file(args.out, "--out")
    model = QuarterCar(**st.vehicle)
    if args.road_csv:
        reject_with(args, "--road-csv", {"bump_h": "--bump-h", "bump_u0": "--bump-u0", "bump_speed": "--bump-speed"})
        try:
            road = TableInput.from_csv(args.road_csv)
        except RoadCsvError as e:
            raise CliError(f"--road-csv: {e}") from None
    else:
        road = Bump(h=0.1524 if args.bump_h is None else args.bump_h,
                    u0=-0.2524 if args.bump_u0 is None else args.bump_u0,
                    speed=5.0 if args.bump_speed is None else args.bump_speed)
    specs = [(spec, _case_params(spec, st, args.fmu)) for spec in args.case]
    _check_quartercar_runs(args, st, QuarterCar, [(p, s, ()) for s, (_, p) in specs], args.bump_time, "--bump-time")
    cases = [c for _, c in specs]
    cols = {}
    for name, p in tqdm(cases, desc="bump", disable=args.no_progress, file=sys.stderr):
        d = _damper(args.fmu, p)
        r = transient(d, road=road, model=model, t_end=args.bump_time)
        if not cols:
            cols = {"t": r.t, "x_i": r.x_i}
        _signal_columns(cols, name, d, model, r)
        print(name, {k: round(v, 6) for k, v in r.peaks.items()})
    from .provenance import header, write_columns
    write_columns(args.out, cols, header("bump", _meta(
        args, st, cases="; ".join(f"{name} = {s}" for s, (name, _) in specs), road=road, t_end=args.bump_time)))
    print(f"wrote {args.out}")
    return 0


def build_parser():
    from .model import SDOF, QuarterCar
    ap = Parser(prog="python -m quartercar", description=__doc__,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    qc_epilog = _vehicle_epilog(QuarterCar, "quarter-car parameters")
    sd_epilog = _vehicle_epilog(SDOF, "single-DOF parameters (sweep --model sdof; vehicle.m, vehicle.k)")
    raw = argparse.RawDescriptionHelpFormatter

    def freq_args(p):
        p.add_argument("--fmin", type=number(**FREQ), default=0.5, help="lowest frequency [Hz], in (0, 100]")
        p.add_argument("--fmax", type=number(**FREQ), default=20.0, help="highest frequency [Hz], in (0, 100]")
        p.add_argument("--nfreq", type=number(1, 10000, integer=True), default=61,
                       help="log-spaced frequencies, 1-10000 (default 61)")
        p.add_argument("--freqs", default=None, help="explicit comma-separated frequencies [Hz], each in (0, 100]")

    def bump_args(p, defaults=True):
        p.add_argument("--bump-time", type=number(0.0, 100.0, lo_open=True, unit="s"), default=3.0,
                       help="simulated time [s], in (0, 100] (default 3)")
        p.add_argument("--bump-h", type=POSITIVE_NUMBER, default=0.1524 if defaults else None,
                       help="bump radius/height [m], > 0 (default 0.1524)")
        p.add_argument("--bump-u0", type=number(unit="m"), default=-0.2524 if defaults else None,
                       help="bump position at t = 0 [m] (default -0.2524)")
        p.add_argument("--bump-speed", type=SPEED, default=5.0 if defaults else None,
                       help="speed over the bump [m/s], in (0, 100] (default 5)")

    pf = sub.add_parser("figures", help="reproduce the paper's figures", epilog=qc_epilog, formatter_class=raw)
    pf.add_argument("--out", default="results", help="output folder (default results/)")
    pf.add_argument("--only", default=None, help="comma-separated subset: fig03,fig04,fig06,fig07,fig08,"
                                                  "fig10,fig11,fig12,fig13,fig_fv")
    pf.add_argument("--copy-to", default=None, help="also copy the PNGs here (e.g. docs/figures)")
    pf.add_argument("--refine", default="10.9:11.4:0.05",
                    help="extra quarter-car frequencies a:b:step around the wheel-hop resonance of the "
                         "modified damper (default %(default)s; '' for none)")
    freq_args(pf)
    bump_args(pf)
    _common(pf)
    pf.set_defaults(func=cmd_figures)

    pc = sub.add_parser("claims", help="the paper's claims for every relief form side by side (markdown)",
                        epilog=qc_epilog, formatter_class=raw)
    pc.add_argument("--out", default="results/claims.md",
                    help="markdown file (default results/claims.md; docs/claims.md is the committed one: "
                         "a part after its '## Notes' heading is kept)")
    pc.add_argument("--csv", default=None, help="also write every sweep row to this CSV")
    pc.add_argument("--rows", default=None, metavar="CSV",
                    help="take the sweep rows from a CSV written by --csv of an earlier run with the same "
                         "frequencies and settings instead of sweeping again (the bumps are run)")
    pc.add_argument("--refine", default="10.9:11.4:0.05",
                    help="extra frequencies a:b:step around the wheel-hop resonance (default %(default)s)")
    freq_args(pc)
    bump_args(pc)
    _common(pc)
    pc.set_defaults(func=cmd_claims)

    ps = sub.add_parser("sweep", help="transmissibility sweep of custom cases to CSV",
                        epilog=qc_epilog + "\n" + sd_epilog, formatter_class=raw)
    ps.add_argument("--case", action="append", required=True,
                    help="conv:n=2 | mod:n=2,nu=1.0[,k=...] (repeatable)")
    ps.add_argument("--model", choices=["quartercar", "sdof"], default="quartercar")
    ps.add_argument("--out", default="results/sweep.csv")
    freq_args(ps)
    _common(ps)
    ps.set_defaults(func=cmd_sweep)

    pb = sub.add_parser("bump", help="bump / road-profile transient of custom cases to CSV", epilog=qc_epilog,
                        formatter_class=raw)
    pb.add_argument("--case", action="append", required=True)
    pb.add_argument("--road-csv", default=None, help="time-based road profile CSV with columns t [s], x_i [m]")
    pb.add_argument("--out", default="results/bump_custom.csv")
    bump_args(pb, defaults=False)
    _damper_args(pb)  # transients run serially and have no steady-state options
    pb.set_defaults(func=cmd_bump)

    from .vehicle_cli import add_subcommands
    add_subcommands(sub, _damper_args, _dask_args)
    from .dyno_cli import add_subcommands as add_dyno_fit
    add_dyno_fit(sub, _damper_args)  # dyno, fit
    return ap


def _failure(e) -> str:
    """One line for an error met during a run (after the checks of the input)."""
    from .fmu_master import FmuParameterError
    if isinstance(e, FmuParameterError):
        return f"the FMU refused the damper parameters: {'; '.join(e.messages) or e}"
    if isinstance(e, OSError) and e.filename:
        return f"{e.filename}: {e.strerror or e}"
    if isinstance(e, (RuntimeError, ValueError, OSError)):
        return str(e) or type(e).__name__
    return (f"{type(e).__name__}: {e} (an unexpected error; QUARTERCAR_TRACEBACK=1 shows where, please report it)")


def main(argv=None):
    """The CLI. Every refusal or failure is one line on stderr and a non-zero exit status: 2 for an
    input refused before any simulation, 1 for a failure during a run (set QUARTERCAR_TRACEBACK=1
    for the traceback instead)."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except CliError:
        raise
    except KeyboardInterrupt:
        raise CliError("interrupted", status=130) from None
    except Exception as e:  # noqa: BLE001 - the one place that turns any failure into one line
        if os.environ.get("QUARTERCAR_TRACEBACK"):
            raise
        raise CliError(_failure(e), status=1) from None


if __name__ == "__main__":
    sys.exit(main())
