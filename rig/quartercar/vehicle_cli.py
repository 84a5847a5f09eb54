"""CLI subcommands of the vehicle studies: fullcar, road, kpi, vehicle-figures (docs/vehicle.md)."""
from __future__ import annotations

import math
import os
import shutil
import sys
import time

from .cli_support import (CliError, check_dampers, check_scheduler, check_stiffness, fmu_path, number, number_list,
                          output_dir, output_file, parse_case, reject_with, resolve)
from .vehicle import FullCar

EVENT_FIELDS = {"bump": ("h", "s0"), "pothole": ("depth", "length", "s0"), "ramp": ("height", "length", "s0")}
#: allowed event parameters [m]: (lo, open) - h, depth, length > 0; s0 >= 0 (ahead of the front axle at t = 0)
EVENT_RANGES = {"h": (0.0, True), "depth": (0.0, True), "length": (0.0, True), "s0": (0.0, False),
                "height": (-math.inf, False)}

# allowed values of the numeric options (argparse types; the --help texts show them)
SPEED = number(0.0, 100.0, lo_open=True, unit="m/s")
RUN_TIME = number(0.0, 3600.0, lo_open=True, unit="s")
RTOL = number(1e-10, 0.1, unit="")
SEED = number(0, integer=True)
#: longest ISO 8608 road period [m] (its harmonic table grows with it) and of a written road
MAX_ROAD_LENGTH = 10000.0
ROAD_LENGTH = number(0.0, MAX_ROAD_LENGTH, lo_open=True, unit="m")
#: most output samples of a time series (--time / --dt-out) and of a written road (--length / --ds)
MAX_SAMPLES = 1_000_000
#: the spatial frequencies an ISO 8608 road is generated over [cycles/m] (docs/vehicle.md "Roads")
ROAD_BAND = (0.011, 2.83)
#: most harmonic terms the road command sums (samples x harmonics x tracks; about 10 s)
MAX_ROAD_TERMS = 200_000_000


def _lr(text):
    if text in ("independent", "identical"):
        return text
    try:
        rho = float(text)
    except ValueError:
        raise CliError(f"--lr {text}: expected independent, identical or a correlation in [-1, 1]") from None
    if not -1 <= rho <= 1:
        raise CliError(f"--lr {text}: the correlation must be in [-1, 1]")
    return rho


def _road_class(text):
    from .roads import ISO_CLASSES
    c = str(text).strip().upper()
    if c not in ISO_CLASSES:
        raise CliError(f"--road-class {text}: an ISO 8608 class {', '.join(ISO_CLASSES)}")
    return c


def _road_spec(args, speed, t_end, speeds_opt="--speed", time_opt="--time"):
    """Road description from --road / --road-csv and its options, every value checked (a road CSV
    is read here); options of another road refused. ``speed``/``t_end``: the fastest run, None
    for the road command."""
    event_opts = {"event": "--event", "side": "--side"}
    iso_opts = {"road_class": "--road-class", "seed": "--seed", "seeds": "--seeds", "lr": "--lr",
                "road_length": "--road-length"}
    if args.road_csv:
        if args.road is not None:
            raise CliError("--road and --road-csv exclude each other")
        reject_with(args, "--road-csv", {**event_opts, **iso_opts})
        from .roads import RoadCsvError, road_from_csv
        try:
            road_from_csv(args.road_csv, speed=speed)
        except RoadCsvError as e:
            raise CliError(f"--road-csv: {e}") from None
        return {"kind": "csv", "path": args.road_csv}
    kind = args.road or "iso"
    if kind == "iso":
        reject_with(args, "--road iso", event_opts)
        length = args.road_length
        if length is None and speed is not None:
            length = max(300.0, speed * t_end + 50.0)
            if length > MAX_ROAD_LENGTH:
                raise CliError(f"{speeds_opt} {speed:g} m/s with {time_opt} {t_end:g} s: the ISO 8608 road would be "
                               f"{length:g} m long (speed x time + 50 m), at most {MAX_ROAD_LENGTH:g} m allowed; "
                               "lower the speed or the time, or give a shorter --road-length (the road repeats)")
        return {"kind": "iso", "class": _road_class(args.road_class or "C"), "seed": args.seed or 0,
                "lr": _lr(args.lr) if args.lr is not None else "independent", "length": length}
    if kind == "flat":
        reject_with(args, "--road flat", {**event_opts, **iso_opts})
        return {"kind": "flat"}
    reject_with(args, f"--road {kind}", iso_opts)
    spec = {"kind": kind, "side": args.side or "left"}
    for it in args.event or []:
        k, eq, v = it.partition("=")
        k = k.strip()
        if not eq or k not in EVENT_FIELDS[kind]:
            raise CliError(f"--event {it}: {kind} parameters are {', '.join(EVENT_FIELDS[kind])} (KEY=VALUE, in m)")
        lo, lo_open = EVENT_RANGES[k]
        try:
            x = float(v)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and (x > lo if lo_open else x >= lo)):
            allowed = "a finite number" if lo == -math.inf else (f"> {lo:g}" if lo_open else f">= {lo:g}")
            raise CliError(f"--event {it}: {k} must be {allowed} [m]")
        spec[k] = x
    if kind == "bump":
        from .roads import HalfRoundBump
        h, s0 = spec.get("h", HalfRoundBump.h), spec.get("s0", HalfRoundBump.s0)
        if s0 < h:
            raise CliError(f"--event s0={s0:g}: the bump (radius h = {h:g} m) must lie ahead of the front axle "
                           "at t = 0: s0 >= h")
    if speed is not None:
        from .roads import HalfRoundBump, Pothole, Ramp
        default = {"bump": HalfRoundBump, "pothole": Pothole, "ramp": Ramp}[kind]
        start = spec.get("s0", default.s0) - (spec.get("h", default.h) if kind == "bump" else 0.0)
        if start >= speed * t_end:
            raise CliError(f"--event s0={spec.get('s0', default.s0):g}: the {kind} starts {start:g} m ahead, beyond the "
                           f"{speed * t_end:g} m the front axle travels ({speeds_opt} {speed:g} m/s x {time_opt} {t_end:g} s)")
    return spec


def _cases(args, st, fmu):
    from .vehicle_study import VehicleCase
    out = []
    from . import axle_presets
    for spec in args.case or ["mod:n=2,nu=1.0"]:
        if args.case:  # a given case against --preset front=...,rear=... (the default case gives way)
            axle_presets.check_case(spec, args, st, fmu, _raise)
        _, kw = parse_case(spec, st, fmu)
        case = VehicleCase("", tuple(sorted(kw.items())), st.corner_tuple(), tuple(sorted(st.vehicle.items())),
                           preset=getattr(args, "preset", None) or "").named()  # name, label: what it is
        for other_spec, other in out:
            if other.name != case.name:
                continue
            if other.corner_params() == case.corner_params():
                raise CliError(f"--case {spec}: the same dampers as --case {other_spec} ({case.label}); "
                               "give each case once")
            # the same kind, limit and form, other parameters (e.g. a1): the spec tells them apart
            tail = spec.partition(":")[2].replace(",", "_").replace("=", "")
            case = VehicleCase(f"{case.name}_{tail}", case.damper, case.corners, case.vehicle,
                               f"{case.label} ({spec})", case.preset)
        out.append((spec, case))
    return out


def _control(args):
    """The semi-active law of --control and its options (quartercar.control), every value checked;
    None for no control (or --control passive: the passive damper, bit for bit the run without it)."""
    from . import control as C
    law = args.control or "passive"
    opts = {"sky_gain": "--sky-gain", "ground_gain": "--ground-gain", "u_min": "--u-min", "u_max": "--u-max",
            "control_period": "--control-period"}
    if law == "passive":
        reject_with(args, (f"--control {law}" if args.control else "no --control") + " (they apply to --control skyhook, groundhook or hybrid)", opts)
        return None
    if law == "skyhook":
        reject_with(args, "--control skyhook (it uses --sky-gain only)", {"ground_gain": "--ground-gain"})
    if law == "groundhook":
        reject_with(args, "--control groundhook (it uses --ground-gain only)", {"sky_gain": "--sky-gain"})
    u_min = C.Control.u_min if args.u_min is None else args.u_min
    u_max = C.Control.u_max if args.u_max is None else args.u_max
    if u_min > u_max:
        raise CliError(f"--u-min {u_min:g} is above --u-max {u_max:g}: need u_min <= u_max, both in "
                       f"[{C.U_LO:g}, {C.U_HI:g}]")
    return C.Control(law, C.DEFAULT_SKY_GAIN if args.sky_gain is None else args.sky_gain,
                     C.DEFAULT_GROUND_GAIN if args.ground_gain is None else args.ground_gain, u_min, u_max,
                     C.DEFAULT_PERIOD if args.control_period is None else args.control_period)


def _with_control(args, st, specs):
    """The cases with the --control law; every corner's FMU is asked, before any run, to take the
    u_orifice values the law may set (u_min, u_max and eight between: a set blow-off slope has a
    u-dependent bound, docs/model.md D18)."""
    import dataclasses
    ctl = _control(args)
    if ctl is None:
        return specs
    if args.fmu != "python":
        from .fmu_master import FmuDamper
        car = FullCar(**st.vehicle)
        us = sorted({ctl.u_min, ctl.u_max} | {ctl.u_min * (ctl.u_max / ctl.u_min) ** (k / 9) for k in range(1, 9)})
        damper, seen = None, set()
        try:
            for _, case in specs:
                for p in case.corner_params(car):
                    if p in seen:
                        continue
                    seen.add(p)
                    if damper is None:
                        damper = FmuDamper(args.fmu, p, instance_name="control_check")
                    else:
                        damper.configure(p)
                    for u in us:
                        try:
                            damper.set_u(u)
                        except RuntimeError as e:
                            raise CliError(f"--u-min {ctl.u_min:g} / --u-max {ctl.u_max:g}: {e}") from None
        finally:
            if damper is not None:
                damper.close()
    # the law in the name and label: a case's name says what it is (unique per damper and control)
    return [(spec, dataclasses.replace(c, control=ctl, name=f"{c.name}_{ctl.tag}", label=f"{c.title}, {ctl.label}"))
            for spec, c in specs]


def _check_runs(args, st, specs, t_span, span_opt):
    """Before any simulation: every corner's damper parameters through the FMU once (eq. 15's k and
    m derived from the car unless set), the car's stiffest mode against the step budget."""
    from .vehicle_study import corner_keys
    car = FullCar(**st.vehicle)
    values = {f: getattr(car, f) for f in FullCar.parameter_names()}
    o = st.origin
    checks, per_case = [], []
    for spec, case in specs:
        params = case.corner_params(car)
        per_case.append(params)
        checks += [(p, spec, tuple(corner_keys(c.name))) for p, c in zip(params, car.corners)]
    derived = {"k": ", ".join(o[("vehicle", n)] for n in ("k_sf", "k_sr") if ("vehicle", n) in o)
               or "eq. (15)'s k (the corner's spring rate k_sf or k_sr)",
               "m": ", ".join(o[("vehicle", n)] for n in ("m_s", "a", "b") if ("vehicle", n) in o)
               or "eq. (15)'s m (the corner's sprung mass from m_s, a, b)"}
    check_dampers(args.fmu, checks, st, derived)
    for params in per_case:
        check_stiffness("FullCar", st, values, params, t_span, span_opt)


def _raise(msg):
    raise CliError(msg)


def _vehicle_settings(args):
    args.fmu = fmu_path(args)
    st = resolve(args, args.fmu, FullCar, corners=True)
    if args.half:
        if "half" in st.vehicle:
            raise CliError("--half and --set half=... exclude each other")
        st.vehicle["half"] = True
    if st.vehicle.get("half"):
        bad = [(g, n) for g in st.corners if g in ("FL", "FR", "RL", "RR") for n in st.corners[g]]
        if bad:
            raise CliError(f"{st.origin.get(bad[0], '--set ' + bad[0][0] + '.*')}: a half car has corners F and R "
                           f"(or front/rear), not {bad[0][0]}")
    check_scheduler(getattr(args, "scheduler", None))
    return st


def _samples(t_end, dt, opts=("--time", "--dt-out")):
    n = round(t_end / dt) + 1
    if dt > t_end:
        raise CliError(f"{opts[1]} {dt:g} s is longer than {opts[0]} {t_end:g} s")
    if n > MAX_SAMPLES:
        raise CliError(f"{opts[0]} {t_end:g} with {opts[1]} {dt:g}: {n} output samples, at most {MAX_SAMPLES} allowed")
    return n


def _write_rows(path, rows, meta):
    from .provenance import write_rows
    write_rows(path, rows, meta)


#: most road seeds of one study (--seeds)
MAX_SEEDS = 1000
#: the default road seeds of the KPI studies: the mean over 4 seeds of 20 s runs spreads by <= 1.6 %
#: (docs/vehicle.md "How much road")
DEFAULT_SEEDS = "1-4"
DEFAULT_STUDY_TIME = 20.0


def _seeds(text, opt="--seeds"):
    """'1-4' or '1,3,5' (or both: '1-3,7') -> [1, 2, 3, 4]; integers >= 0, each once."""
    out = []
    for part in str(text).split(","):
        part = part.strip()
        lo, dash, hi = part.partition("-")
        try:
            a = int(lo)
            b = int(hi) if dash else a
        except ValueError:
            raise CliError(f"{opt} {text}: {part!r} is not a seed (an integer >= 0) or a range A-B of seeds") from None
        if a < 0 or b < a:
            raise CliError(f"{opt} {text}: {part!r}: seeds are integers >= 0 and a range A-B needs A <= B")
        out += range(a, b + 1)
        if len(out) > MAX_SEEDS:
            raise CliError(f"{opt} {text}: more than {MAX_SEEDS} seeds")
    if len(set(out)) != len(out):
        raise CliError(f"{opt} {text}: a seed is given twice")
    return out


def _study_seeds(args, road):
    """The road seeds of a KPI study: --seeds, or the one --seed, or DEFAULT_SEEDS (ISO roads only)."""
    if road.get("kind", "iso") != "iso":
        return [None]
    if args.seeds is not None and args.seed is not None:
        raise CliError("--seed and --seeds exclude each other (--seeds 3 is the one seed 3)")
    if args.seeds is not None:
        return _seeds(args.seeds)
    return [args.seed] if args.seed is not None else _seeds(DEFAULT_SEEDS)


def _meta(args, st, road, seeds=None, speeds=None, t_end=None, extra=()):
    """Provenance lines of a vehicle command's result file (quartercar.provenance)."""
    from .provenance import fmu_line, settings_lines
    from .vehicle_study import road_label
    items = [("fmu", fmu_line(args.fmu))] + settings_lines(args, st) if st is not None else []
    if road.get("kind", "iso") == "iso":
        seed_text = " ".join(str(x) for x in seeds) if seeds else str(road.get("seed", 0))
        items.append(("road", f"ISO 8608 class {road.get('class', 'C')}, seed(s) {seed_text}, left/right "
                               f"{road.get('lr', 'independent')}, period {road.get('length', 0):g} m"))
    elif road.get("kind") == "csv":
        items.append(("road", f"CSV {road['path']}"))
    else:
        items.append(("road", road_label(road) + "".join(f", {k} {v}" for k, v in road.items() if k != "kind")))
    if speeds is not None:
        items.append(("speed", " ".join(f"{v:g}" for v in speeds) + " m/s"))
    if t_end is not None:
        items.append(("duration", f"{t_end:g} s per run"))
    return items + list(extra)


_WINDOW = ("window", "the statistics of each row are over [t_start, t_end] of its run (columns t_start, t_end)")
_SEED_STATS = ("statistics", "each KPI column is the mean over the row's n_seeds road seeds (column seeds), "
                             "<KPI>_std its sample standard deviation (ddof = 1; nan for one seed)")


def cmd_fullcar(args):
    from . import kpi
    from .provenance import header
    from .vehicle_study import run_case
    st = _vehicle_settings(args)
    output_file(args.out, "--out")
    output_file(args.kpi_out, "--kpi-out")
    _samples(args.time, args.dt_out)
    road = _road_spec(args, args.speed, args.time)
    specs = _cases(args, st, args.fmu)
    _check_runs(args, st, specs, args.time, "--time")
    specs = _with_control(args, st, specs)
    cases = [c for _, c in specs]
    cols, rows = {}, []
    opts = {"rtol": args.rtol, "atol_rel": args.rtol, "dt_out": args.dt_out, "kinks": args.rtol <= 1e-6}
    for c in cases:
        r = run_case(c, road, args.speed, args.time, args.fmu, opts, progress=not args.no_progress)
        k = kpi.compute(r)
        rows.append({"case": c.name, "label": c.title, "model": r.car.name,
                     **({"control": c.control.label} if c.control else {}), **k, "n_steps": r.n_steps,
                     "wall_s": r.wall_s})
        col = r.columns()
        if not cols:
            cols["t"] = col["t"]
        for key, v in col.items():
            if key != "t":
                cols[f"{c.name}:{key}"] = v
        print(f"{c.name}: " + kpi.summary_line(k) + f"  ({r.n_steps} steps, {r.wall_s:.1f} s)")
    from .provenance import write_columns
    meta = _meta(args, st, road, speeds=[args.speed], t_end=args.time)
    write_columns(_mk(args.out), cols, header("fullcar", meta + [("cases", "; ".join(
        f"{c.name} = {c.title}" for c in cases))]))
    print(f"wrote {args.out}")
    if args.kpi_out:
        _write_rows(args.kpi_out, rows, header("fullcar --kpi-out", meta + [_WINDOW]))
        print(f"wrote {args.kpi_out}")
    return 0


def _mk(path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    return path


def cmd_road(args):
    from . import roads
    output_file(args.out, "--out")
    output_file(args.psd_png, "--psd-png")
    spec = _road_spec(args, None, None)
    n = _samples(args.length, args.ds, ("--length", "--ds"))
    if spec["kind"] == "iso":
        spec["length"] = args.road_length or args.length
        terms = 2 * n * max(1, round((2.83 - 0.011) * spec["length"]))
        if terms > MAX_ROAD_TERMS:
            raise CliError(f"--length {args.length:g} with --ds {args.ds:g} (road period {spec['length']:g} m): "
                           f"{terms:.3g} harmonic terms to sum, at most {MAX_ROAD_TERMS:.0e} allowed; use a larger "
                           "--ds or a shorter --length/--road-length")
    from .vehicle_study import make_road
    road = make_road(spec)
    from .provenance import header
    roads.write_road_csv(_mk(args.out), road, args.length, args.ds, header("road", _meta(
        args, None, spec, extra=[("sampling", f"{args.length:g} m every {args.ds:g} m")])))
    print(f"wrote {args.out} ({road.label}, {args.length:g} m every {args.ds:g} m)")
    if args.psd_png and spec["kind"] == "iso":
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
        from scipy import signal
        s = np.arange(0.0, args.length, args.ds)
        fig, ax = plt.subplots(figsize=(6.5, 4.4))
        for tr, lab in ((road.left, "left"), (road.right, "right")):
            z = np.array([tr.zs(x)[0] for x in s])
            n, P = signal.welch(z, fs=1 / args.ds, nperseg=min(len(z), int(100 / args.ds)))
            m = (n > 0) & (n <= ROAD_BAND[1] * 1.05)  # beyond the band: numerical noise only
            ax.loglog(n[m], P[m], label=f"{lab} track (Welch)")
        n_lo, n_hi = ROAD_BAND
        n = np.geomspace(n_lo, n_hi, 50)
        iso = roads.iso8608_psd(n, spec["class"])
        ax.loglog(n, iso, "k--", label=f"ISO 8608 class {spec['class']}")
        for x in (n_lo, n_hi):
            ax.axvline(x, color="0.5", lw=0.6, ls=":")
        ax.text(n_hi, iso.max(), " end of the\n generated band", fontsize=7, color="0.4", va="top")
        # the y-range of the class over its band, with a decade's margin above and two below: what lies
        # beyond the band is the harmonic sum's numerical noise, not road
        ax.set_ylim(iso.min() / 100, iso.max() * 10)
        ax.set_xlabel("spatial frequency n [cycles/m]")
        ax.set_ylabel("Gd(n) [m³]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(_mk(args.psd_png), dpi=120)
        plt.close(fig)
        print(f"wrote {args.psd_png}")
    return 0


def _speeds(text, opt="--speeds"):
    return number_list(text, opt, lo=0.0, hi=100.0, lo_open=True, unit="m/s", max_len=1000)


def cmd_kpi(args):
    from .provenance import header
    from .vehicle_study import seed_sweep
    st = _vehicle_settings(args)
    output_file(args.out, "--out")
    speeds = _speeds(args.speeds)
    specs = _cases(args, st, args.fmu)
    opts = {"rtol": args.rtol, "atol_rel": args.rtol, "kinks": args.rtol <= 1e-6, "h_max": 4e-3 if args.rtol > 1e-6 else 2e-3}
    road = _road_spec(args, max(speeds), args.time, "--speeds")  # one road for every speed
    seeds = _study_seeds(args, road)
    _check_runs(args, st, specs, args.time, "--time")
    specs = _with_control(args, st, specs)
    cases = [c for _, c in specs]
    pts = [(c, road, v, args.time, opts, False) for c in cases for v in speeds]
    rows = seed_sweep(pts, seeds, args.fmu, n_workers=args.workers, scheduler=args.scheduler,
                      progress=not args.no_progress, desc="KPI sweep")
    _write_rows(args.out, rows, header("kpi", _meta(args, st, road, seeds, speeds, args.time, [_WINDOW, _SEED_STATS])))
    from . import kpi
    for r in rows:
        print(f"{r['case']} {r['speed']:g} m/s ({r['n_seeds']} seed(s)): " + kpi.summary_line(r))
    print(f"wrote {args.out}")
    return 0


#: what vehicle-figures varies itself (refused in --set)
_FIGURE_VARIES = ("relief", "reliefSplit", "reliefSetting", "F_relief_rebound", "F_relief_compression")


def cmd_vehicle_figures(args):
    from . import vehicle_figures as VF
    from .provenance import header, write_columns
    from .vehicle_study import CAR_PRESET, PSD_SEGMENT, car_cases, car_tradeoff_cases, run_case, seed_sweep
    if args.preset is None:
        args.preset = CAR_PRESET  # the car-sized dampers (presets/README.md)
    st = _vehicle_settings(args)
    for key in _FIGURE_VARIES:
        for o in [st.origin.get(key, "")] + [st.origin.get((g, key), "") for g in st.corners]:
            if o.startswith("--set"):
                raise CliError(f"{o}: vehicle-figures varies {key} itself over its damper settings")
    veh = tuple(sorted(st.vehicle.items()))
    from .vehicle import FullCar as _Car
    corners = st.corner_tuple() if st.corners else tuple(
        (g, tuple(sorted(st.damper.items()))) for g in (("F", "R") if st.vehicle.get("half") else ("front", "rear")))
    for g, kv in corners:
        setting = dict(kv).get("reliefSetting", 1)
        if setting != 3:
            raise CliError(f"--preset {args.preset}: vehicle-figures compares dampers whose relief valves are set by "
                           f"their opening force (reliefSetting = 3, the car presets car_front, car_rear); the {g} "
                           f"corners have reliefSetting = {setting}")
    output_dir(args.out, "--out")
    output_dir(args.copy_to, "--copy-to")
    t0 = time.perf_counter()
    opts = {"rtol": args.rtol, "atol_rel": args.rtol, "kinks": False, "h_max": 4e-3}
    speeds = _speeds(args.speeds)
    if args.psd_speed not in speeds:
        raise CliError(f"--psd-speed {args.psd_speed:g} must be one of --speeds {args.speeds}")
    seeds = _seeds(args.seeds)
    tmax = max(speeds + [args.tradeoff_speed])
    length = max(300.0, tmax * args.time + 50)
    if length > MAX_ROAD_LENGTH:
        raise CliError(f"--speeds/--tradeoff-speed {tmax:g} m/s with --time {args.time:g} s: the ISO 8608 road would "
                       f"be {length:g} m long (speed x time + 50 m), at most {MAX_ROAD_LENGTH:g} m allowed")
    road = {"kind": "iso", "class": _road_class(args.road_class), "seed": seeds[0], "lr": _lr(args.lr),
            "length": length}
    sc = car_cases(corners, veh, args.preset)
    tc = car_tradeoff_cases(corners, veh, args.preset)
    _check_runs(args, st, [(None, c) for c in sc + tc], max(args.time, 1.5), "--time")
    os.makedirs(args.out, exist_ok=True)
    if args.quick:  # a small subset (tests)
        sc, tc, speeds = sc[:2], tc[::5], speeds[:2]
    pts = [(c, road, v, args.time, opts, v == args.psd_speed) for c in sc for v in speeds]
    pts += [(c, road, args.tradeoff_speed, args.time, opts, False) for c in tc]
    rows = seed_sweep(pts, seeds, args.fmu, n_workers=args.workers, scheduler=args.scheduler,
                      progress=not args.no_progress, desc="vehicle KPI sweep")
    srows, trows = rows[:len(sc) * len(speeds)], rows[len(sc) * len(speeds):]
    meta = _meta(args, st, road, seeds, None, args.time)
    _write_rows(os.path.join(args.out, "vehicle_kpi_speed.csv"), srows,
                header("vehicle-figures (KPIs against speed)", meta + [
                    ("speed", " ".join(f"{v:g}" for v in speeds) + " m/s"), _WINDOW, _SEED_STATS]))
    _write_rows(os.path.join(args.out, "vehicle_tradeoff.csv"), trows,
                header("vehicle-figures (comfort / road-holding trade-off)", meta + [
                    ("speed", f"{args.tradeoff_speed:g} m/s"), _WINDOW, _SEED_STATS]))
    rtxt = (f"ISO 8608 class {args.road_class.upper()}, mean of seeds {args.seeds}, left/right {args.lr}, "
            f"{args.time:g} s runs")
    car = _Car(**dict(veh))
    paths = []
    prow = [r for r in srows if "_psd" in r]
    if prow:
        paths.append(VF.psd_figure(prow, args.out, f"{car.name}: seat vertical acceleration PSD, {rtxt},\n"
                                                    f"{args.psd_speed * 3.6:.0f} km/h (Welch, {PSD_SEGMENT:g} s "
                                                    f"segments: {prow[0]['psd_df']:.2g} Hz bins)"))
    paths.append(VF.speed_figure(srows, args.out, f"{car.name}: KPIs against speed, {rtxt}"))
    paths.append(VF.tradeoff_figure(trows, args.out, f"{car.name}: comfort / road holding, {rtxt}, "
                                                     f"{args.tradeoff_speed * 3.6:.0f} km/h"))
    ev = {"kind": "pothole", "side": "left", "depth": 0.04, "length": 0.5, "s0": 3.0}
    res = []
    for c in sc:
        res.append((c.title, run_case(c, ev, args.event_speed, 1.5, args.fmu, {"rtol": 1e-6, "atol_rel": 1e-6})))
    paths.append(VF.event_figure(res, args.out, f"{car.name} over a 40 mm pothole (left track) at "
                                                f"{args.event_speed * 3.6:.0f} km/h"))
    cols = {"t": res[0][1].t}
    for c, (_, r) in zip(sc, res):
        for k, v in r.columns().items():
            if k != "t":
                cols[f"{c.name}:{k}"] = v
    write_columns(os.path.join(args.out, "vehicle_pothole.csv"), cols, header("vehicle-figures (pothole)", _meta(
        args, st, ev, speeds=[args.event_speed], t_end=1.5) + [("cases", "; ".join(f"{c.name} = {c.title}" for c in sc))]))
    if args.copy_to:
        os.makedirs(args.copy_to, exist_ok=True)
        for p in paths:
            shutil.copy2(p, args.copy_to)
    print(f"wrote {len(paths)} vehicle figures to {args.out} in {time.perf_counter() - t0:.1f} s")
    for p in paths:
        print("  ", p)
    return 0


def _road_args(p, csv_ok=True):
    p.add_argument("--road", choices=["iso", "bump", "pothole", "ramp", "flat"], default=None,
                   help="ISO 8608 random road (default), a discrete event or a flat road")
    if csv_ok:
        p.add_argument("--road-csv", default=None,
                       help="road CSV: t [s] + x_i (or x_i_left, x_i_right) [m], or s [m] + z (or z_left, z_right) [m]")
    p.add_argument("--road-class", default=None, help="ISO 8608 class A-H (default C)")
    p.add_argument("--seed", type=SEED, default=None, help="random-road seed, an integer >= 0 (default 0)")
    p.add_argument("--lr", default=None, help="left/right tracks: independent (default), identical or a correlation")
    p.add_argument("--road-length", type=ROAD_LENGTH, default=None,
                   help=f"random-road period length [m], in (0, {MAX_ROAD_LENGTH:g}] (default: the distance driven + 50 m, "
                        "at least 300 m)")
    p.add_argument("--event", action="append", metavar="KEY=VALUE",
                   help="event parameters (bump: h, s0; pothole: depth, length, s0; ramp: height, length, s0) [m]")
    p.add_argument("--side", choices=["left", "right", "both"], default=None, help="track of the event (default left)")


def _control_args(p):
    from .control import DEFAULT_GROUND_GAIN, DEFAULT_PERIOD, DEFAULT_SKY_GAIN, LAWS, U_HI, U_LO, Control
    gain = number(0.0, 1e6, unit="N*s/m")
    u = number(U_LO, U_HI)
    p.add_argument("--control", choices=list(LAWS), default=None,
                   help="semi-active control of every damper's u_orifice (docs/vehicle.md): continuous skyhook, "
                        "groundhook or their hybrid; passive (default) = no controller")
    p.add_argument("--sky-gain", type=gain, default=None,
                   help=f"skyhook gain c_sky [N*s/m], in [0, 1e6] (default {DEFAULT_SKY_GAIN:g}; skyhook, hybrid)")
    p.add_argument("--ground-gain", type=gain, default=None,
                   help=f"groundhook gain c_ground [N*s/m], in [0, 1e6] (default {DEFAULT_GROUND_GAIN:g}; groundhook, "
                        "hybrid)")
    p.add_argument("--u-min", type=u, default=None,
                   help=f"hardest u_orifice the controller sets, in [{U_LO:g}, {U_HI:g}] (default {Control.u_min:g})")
    p.add_argument("--u-max", type=u, default=None,
                   help=f"softest u_orifice the controller sets, in [{U_LO:g}, {U_HI:g}] (default {Control.u_max:g})")
    p.add_argument("--control-period", type=number(0.0, 0.1, unit="s"), default=None,
                   help=f"controller sample period [s], in [0, 0.1], zero-order hold; 0 = after every accepted "
                        f"step of the master (default {DEFAULT_PERIOD:g})")


def add_subcommands(sub, damper_args, dask_args):
    veh_help = "m_s=1500, front.nu=1.2, RL.n=4"
    import argparse
    from .cli import _vehicle_epilog
    epilog = _vehicle_epilog(FullCar, "vehicle parameters")
    raw = argparse.RawDescriptionHelpFormatter
    pf = sub.add_parser("fullcar", help="full (or --half) car on a road: time series CSV + KPIs", epilog=epilog,
                        formatter_class=raw)
    pf.add_argument("--case", action="append", help="damper of every corner: conv:n=2 | mod:n=2,nu=1.0 (repeatable)")
    pf.add_argument("--half", action="store_true", help="half car (pitch plane: heave, pitch, two wheels)")
    pf.add_argument("--speed", type=SPEED, default=20.0, help="vehicle speed [m/s], in (0, 100] (default 20)")
    pf.add_argument("--time", type=RUN_TIME, default=5.0, help="simulated time [s], in (0, 3600] (default 5)")
    pf.add_argument("--rtol", type=RTOL, default=1e-5, help="integrator tolerance, in [1e-10, 0.1] (default 1e-5)")
    pf.add_argument("--dt-out", type=number(0.0, 1.0, lo_open=True, unit="s"), default=1e-3,
                    help=f"output step [s], in (0, 1], at most {MAX_SAMPLES} samples (default 1e-3)")
    pf.add_argument("--out", default="results/fullcar.csv")
    pf.add_argument("--kpi-out", default=None, help="KPIs of each case into this CSV")
    _road_args(pf)
    _control_args(pf)
    damper_args(pf, veh_help)
    pf.set_defaults(func=cmd_fullcar)

    pr = sub.add_parser("road", help="write an ISO 8608 random road (or an event) as a distance-based CSV")
    pr.add_argument("--length", type=ROAD_LENGTH, default=200.0,
                    help=f"length written [m], in (0, {MAX_ROAD_LENGTH:g}] (default 200)")
    pr.add_argument("--ds", type=number(0.0, 10.0, lo_open=True, unit="m"), default=0.05,
                    help=f"sampling distance [m], in (0, 10], at most {MAX_SAMPLES} samples (default 0.05)")
    pr.add_argument("--out", default="results/road.csv")
    pr.add_argument("--psd-png", default=None, help="also plot the tracks' PSD against ISO 8608 into this PNG")
    pr.add_argument("--no-progress", action="store_true", help="no progress bars (the road command has none; "
                                                                "accepted like on the other commands)")
    _road_args(pr, csv_ok=False)
    pr.set_defaults(func=cmd_road, road_csv=None)

    pk = sub.add_parser("kpi", help="ride / road-holding KPIs of damper cases over speeds (Dask sweep)",
                        epilog=epilog, formatter_class=raw)
    pk.add_argument("--case", action="append", help="conv:n=2 | mod:n=2,nu=1.0 (repeatable)")
    pk.add_argument("--half", action="store_true")
    pk.add_argument("--speeds", default="10,20,30",
                    help="comma-separated speeds [m/s], each in (0, 100] (default 10,20,30)")
    pk.add_argument("--time", type=RUN_TIME, default=DEFAULT_STUDY_TIME,
                    help=f"simulated time per run [s], in (0, 3600] (default {DEFAULT_STUDY_TIME:g})")
    pk.add_argument("--seeds", default=None,
                    help=f"ISO 8608 road seeds, each KPI the mean over them (and its std): A-B or A,B,... (integers "
                         f">= 0; default {DEFAULT_SEEDS}, or the one --seed)")
    pk.add_argument("--rtol", type=RTOL, default=1e-5, help="integrator tolerance, in [1e-10, 0.1] (default 1e-5)")
    pk.add_argument("--out", default="results/kpi.csv")
    _road_args(pk)
    _control_args(pk)
    damper_args(pk, veh_help)
    dask_args(pk)
    pk.set_defaults(func=cmd_kpi)

    pv = sub.add_parser("vehicle-figures", help="full-car figures: PSD, KPIs vs speed, trade-off, pothole",
                        epilog=epilog, formatter_class=raw)
    pv.add_argument("--out", default="results")
    pv.add_argument("--copy-to", default=None, help="also copy the PNGs here (e.g. docs/figures)")
    pv.add_argument("--half", action="store_true")
    pv.add_argument("--road-class", default="C", help="ISO 8608 class A-H (default C)")
    pv.add_argument("--seeds", default=DEFAULT_SEEDS,
                    help=f"random-road seeds, averaged: A-B or A,B,... (integers >= 0; default {DEFAULT_SEEDS})")
    pv.add_argument("--lr", default="independent")
    pv.add_argument("--speeds", default="10,15,20,30", help="speeds of the KPI-vs-speed figure [m/s], each in (0, 100]")
    pv.add_argument("--psd-speed", type=SPEED, default=20.0, help="speed of the PSD figure [m/s] (one of --speeds)")
    pv.add_argument("--tradeoff-speed", type=SPEED, default=20.0, help="speed of the trade-off chart [m/s], in (0, 100]")
    pv.add_argument("--event-speed", type=SPEED, default=10.0, help="speed over the pothole [m/s], in (0, 100]")
    pv.add_argument("--time", type=RUN_TIME, default=DEFAULT_STUDY_TIME,
                    help=f"simulated time per random-road run [s], in (0, 3600] (default {DEFAULT_STUDY_TIME:g})")
    pv.add_argument("--rtol", type=RTOL, default=1e-5, help="integrator tolerance, in [1e-10, 0.1] (default 1e-5)")
    pv.add_argument("--quick", action="store_true", help="a small subset of cases and speeds (tests)")
    damper_args(pv, veh_help)
    dask_args(pv)
    pv.set_defaults(func=cmd_vehicle_figures)
