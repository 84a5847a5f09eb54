"""CLI subcommands of the vehicle studies: fullcar, road, kpi, vehicle-figures (docs/vehicle.md)."""
from __future__ import annotations

import csv
import os
import shutil
import sys
import time

from .cli_support import CliError, fmu_path, parse_case, reject_with, resolve
from .vehicle import FullCar

EVENT_FIELDS = {"bump": ("h", "s0"), "pothole": ("depth", "length", "s0"), "ramp": ("height", "length", "s0")}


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


def _road_spec(args, speed, t_end):
    """Road description from --road / --road-csv and its options; options of another road refused."""
    event_opts = {"event": "--event", "side": "--side"}
    iso_opts = {"road_class": "--road-class", "seed": "--seed", "lr": "--lr", "road_length": "--road-length"}
    if args.road_csv:
        if args.road is not None:
            raise CliError("--road and --road-csv exclude each other")
        reject_with(args, "--road-csv", {**event_opts, **iso_opts})
        return {"kind": "csv", "path": args.road_csv}
    kind = args.road or "iso"
    if kind == "iso":
        reject_with(args, "--road iso", event_opts)
        length = args.road_length or max(300.0, speed * t_end + 50.0)
        return {"kind": "iso", "class": (args.road_class or "C").upper(), "seed": args.seed or 0,
                "lr": _lr(args.lr) if args.lr is not None else "independent", "length": length}
    if kind == "flat":
        reject_with(args, "--road flat", {**event_opts, **iso_opts})
        return {"kind": "flat"}
    reject_with(args, f"--road {kind}", iso_opts)
    spec = {"kind": kind, "side": args.side or "left"}
    for it in args.event or []:
        k, eq, v = it.partition("=")
        if not eq or k not in EVENT_FIELDS[kind]:
            raise CliError(f"--event {it}: {kind} parameters are {', '.join(EVENT_FIELDS[kind])} (KEY=VALUE)")
        spec[k] = float(v)
    return spec


def _cases(args, st, fmu):
    from .vehicle_study import VehicleCase
    out = []
    from . import axle_presets
    for spec in args.case or ["mod:n=2,nu=1.0"]:
        if args.case:  # a given case against --preset front=...,rear=... (the default case gives way)
            axle_presets.check_case(spec, args, st, fmu, _raise)
        name, kw = parse_case(spec, st, fmu)
        out.append(VehicleCase(name, tuple(sorted(kw.items())), st.corner_tuple(), tuple(sorted(st.vehicle.items()))))
    return out


def _raise(msg):
    raise CliError(msg)


def _vehicle_settings(args):
    args.fmu = fmu_path(args)
    st = resolve(args, args.fmu, FullCar, corners=True)
    if args.half:
        if "half" in st.vehicle:
            raise CliError("--half and --set half=... exclude each other")
        st.vehicle["half"] = True
        bad = [g for g in st.corners if g in ("FL", "FR", "RL", "RR")]
        if bad:
            raise CliError(f"--set {bad[0]}.*: a half car has corners F and R (or front/rear), not {bad[0]}")
    return st


def _write_rows(path, rows):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys and not k.startswith("_")]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items() if not k.startswith("_")})


def cmd_fullcar(args):
    from . import kpi
    from .figures import write_columns_csv
    from .vehicle_study import run_case
    st = _vehicle_settings(args)
    road = _road_spec(args, args.speed, args.time)
    cases = _cases(args, st, args.fmu)
    cols, rows = {}, []
    opts = {"rtol": args.rtol, "atol_rel": args.rtol, "dt_out": args.dt_out, "kinks": args.rtol <= 1e-6}
    for c in cases:
        try:
            r = run_case(c, road, args.speed, args.time, args.fmu, opts, progress=not args.no_progress)
        except ValueError as e:  # e.g. a road CSV error
            raise CliError(str(e)) from None
        k = kpi.compute(r)
        rows.append({"case": c.name, "label": c.title, "model": r.car.name, **k, "n_steps": r.n_steps,
                     "wall_s": r.wall_s})
        col = r.columns()
        if not cols:
            cols["t"] = col["t"]
        for key, v in col.items():
            if key != "t":
                cols[f"{c.name}:{key}"] = v
        print(f"{c.name}: " + ", ".join(f"{key} {k[key]:.4g}" for key in kpi.SUMMARY)
              + f"  ({r.n_steps} steps, {r.wall_s:.1f} s)")
    write_columns_csv(_mk(args.out), cols)
    print(f"wrote {args.out}")
    if args.kpi_out:
        _write_rows(args.kpi_out, rows)
        print(f"wrote {args.kpi_out}")
    return 0


def _mk(path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    return path


def cmd_road(args):
    from . import roads
    spec = _road_spec(args, 1.0, 0.0)
    if spec["kind"] == "csv":
        raise CliError("road writes generated roads; --road-csv is an input of fullcar/kpi")
    if spec["kind"] == "iso":
        spec["length"] = args.road_length or args.length
    from .vehicle_study import make_road
    road = make_road(spec)
    roads.write_road_csv(_mk(args.out), road, args.length, args.ds)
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
            ax.loglog(n[1:], P[1:], label=f"{lab} track (Welch)")
        n = np.geomspace(0.011, 2.83, 50)
        ax.loglog(n, roads.iso8608_psd(n, spec["class"]), "k--", label=f"ISO 8608 class {spec['class']}")
        ax.set_xlabel("spatial frequency n [cycles/m]")
        ax.set_ylabel("Gd(n) [m³]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(_mk(args.psd_png), dpi=120)
        plt.close(fig)
        print(f"wrote {args.psd_png}")
    return 0


def _speeds(text):
    try:
        v = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise CliError(f"--speeds {text}: comma-separated speeds in m/s") from None
    if not v or min(v) <= 0:
        raise CliError(f"--speeds {text}: speeds must be > 0")
    return v


def cmd_kpi(args):
    from .vehicle_study import sweep
    st = _vehicle_settings(args)
    cases = _cases(args, st, args.fmu)
    speeds = _speeds(args.speeds)
    opts = {"rtol": args.rtol, "atol_rel": args.rtol, "kinks": args.rtol <= 1e-6, "h_max": 4e-3 if args.rtol > 1e-6 else 2e-3}
    road = _road_spec(args, max(speeds), args.time)  # one road for every speed
    pts = [(c, road, v, args.time, opts, False) for c in cases for v in speeds]
    rows = sweep(pts, args.fmu, n_workers=args.workers, scheduler=args.scheduler, progress=not args.no_progress,
                 desc="KPI sweep")
    _write_rows(args.out, rows)
    for r in rows:
        print(f"{r['case']} {r['speed']:g} m/s: a_wz {r['a_wz']:.3f} m/s2, tyre load {r['tyre_load_rms_rel_max']:.3f}, "
              f"travel rms {r['travel_rms_max'] * 1e3:.2f} mm")
    print(f"wrote {args.out}")
    return 0


def cmd_vehicle_figures(args):
    from . import vehicle_figures as VF
    from .vehicle_study import VehicleCase, run_case, speed_cases, sweep, tradeoff_cases
    st = _vehicle_settings(args)
    for key in ("relief", "n", "nu", "reliefSplit"):
        if key in st.damper:
            raise CliError(f"--set {key}=...: vehicle-figures varies {key} itself over its damper settings")
    base = tuple(sorted(st.damper.items()))
    veh = tuple(sorted(st.vehicle.items()))
    os.makedirs(args.out, exist_ok=True)
    t0 = time.perf_counter()
    opts = {"rtol": args.rtol, "atol_rel": args.rtol, "kinks": False, "h_max": 4e-3}
    speeds = _speeds(args.speeds)
    if args.psd_speed not in speeds:
        raise CliError(f"--psd-speed {args.psd_speed:g} must be one of --speeds {args.speeds}")
    tmax = max(speeds + [args.tradeoff_speed])
    road = {"kind": "iso", "class": args.road_class.upper(), "seed": args.seed, "lr": _lr(args.lr),
            "length": max(300.0, tmax * args.time + 50)}
    sc = [VehicleCase(c.name, c.damper, st.corner_tuple(), veh, c.label) for c in speed_cases(base, veh)]
    tc = [VehicleCase(c.name, c.damper, st.corner_tuple(), veh, c.label) for c in tradeoff_cases(base, veh)]
    if args.quick:  # a small subset (tests)
        sc, tc, speeds = sc[::2], tc[::6], speeds[:2]
    pts = [(c, road, v, args.time, opts, v == args.psd_speed) for c in sc for v in speeds]
    pts += [(c, road, args.tradeoff_speed, args.time, opts, False) for c in tc]
    rows = sweep(pts, args.fmu, n_workers=args.workers, scheduler=args.scheduler, progress=not args.no_progress,
                 desc="vehicle KPI sweep")
    srows, trows = rows[:len(sc) * len(speeds)], rows[len(sc) * len(speeds):]
    _write_rows(os.path.join(args.out, "vehicle_kpi_speed.csv"), srows)
    _write_rows(os.path.join(args.out, "vehicle_tradeoff.csv"), trows)
    rtxt = f"ISO 8608 class {args.road_class.upper()}, seed {args.seed}, left/right {args.lr}"
    car = FullCar(**dict(veh))
    paths = []
    prow = [r for r in srows if "_psd" in r]
    if prow:
        paths.append(VF.psd_figure(prow, args.out, f"{car.name}: seat vertical acceleration PSD, {rtxt}, "
                                                    f"{args.psd_speed * 3.6:.0f} km/h"))
    paths.append(VF.speed_figure(srows, args.out, f"{car.name}: KPIs against speed, {rtxt}"))
    paths.append(VF.tradeoff_figure(trows, args.out, f"{car.name}: comfort / road holding, {rtxt}, "
                                                     f"{args.tradeoff_speed * 3.6:.0f} km/h"))
    ev = {"kind": "pothole", "side": "left", "depth": 0.04, "length": 0.5, "s0": 3.0}
    res = []
    for c in sc:
        res.append((c.title, run_case(c, ev, args.event_speed, 1.5, args.fmu, {"rtol": 1e-6, "atol_rel": 1e-6})))
    paths.append(VF.event_figure(res, args.out, f"{car.name} over a 40 mm pothole (left track) at "
                                                f"{args.event_speed * 3.6:.0f} km/h"))
    from .figures import write_columns_csv
    cols = {"t": res[0][1].t}
    for c, (_, r) in zip(sc, res):
        for k, v in r.columns().items():
            if k != "t":
                cols[f"{c.name}:{k}"] = v
    write_columns_csv(os.path.join(args.out, "vehicle_pothole.csv"), cols)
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
    p.add_argument("--seed", type=int, default=None, help="random-road seed (default 0)")
    p.add_argument("--lr", default=None, help="left/right tracks: independent (default), identical or a correlation")
    p.add_argument("--road-length", type=float, default=None, help="random-road period length [m]")
    p.add_argument("--event", action="append", metavar="KEY=VALUE",
                   help="event parameters (bump: h, s0; pothole: depth, length, s0; ramp: height, length, s0) [m]")
    p.add_argument("--side", choices=["left", "right", "both"], default=None, help="track of the event (default left)")


def add_subcommands(sub, damper_args, dask_args):
    veh_help = "m_s=1500, front.nu=1.2, RL.n=4"
    pf = sub.add_parser("fullcar", help="full (or --half) car on a road: time series CSV + KPIs")
    pf.add_argument("--case", action="append", help="damper of every corner: conv:n=2 | mod:n=2,nu=1.0 (repeatable)")
    pf.add_argument("--half", action="store_true", help="half car (pitch plane: heave, pitch, two wheels)")
    pf.add_argument("--speed", type=float, default=20.0, help="vehicle speed [m/s] (default 20)")
    pf.add_argument("--time", type=float, default=5.0, help="simulated time [s] (default 5)")
    pf.add_argument("--rtol", type=float, default=1e-5, help="integrator tolerance (default 1e-5)")
    pf.add_argument("--dt-out", type=float, default=1e-3, help="output step [s] (default 1e-3)")
    pf.add_argument("--out", default="results/fullcar.csv")
    pf.add_argument("--kpi-out", default=None, help="KPIs of each case into this CSV")
    _road_args(pf)
    damper_args(pf, veh_help)
    pf.set_defaults(func=cmd_fullcar)

    pr = sub.add_parser("road", help="write an ISO 8608 random road (or an event) as a distance-based CSV")
    pr.add_argument("--length", type=float, default=200.0, help="length written [m] (default 200)")
    pr.add_argument("--ds", type=float, default=0.05, help="sampling distance [m] (default 0.05)")
    pr.add_argument("--out", default="results/road.csv")
    pr.add_argument("--psd-png", default=None, help="also plot the tracks' PSD against ISO 8608 into this PNG")
    _road_args(pr, csv_ok=False)
    pr.set_defaults(func=cmd_road, road_csv=None)

    pk = sub.add_parser("kpi", help="ride / road-holding KPIs of damper cases over speeds (Dask sweep)")
    pk.add_argument("--case", action="append", help="conv:n=2 | mod:n=2,nu=1.0 (repeatable)")
    pk.add_argument("--half", action="store_true")
    pk.add_argument("--speeds", default="10,20,30", help="comma-separated speeds [m/s] (default 10,20,30)")
    pk.add_argument("--time", type=float, default=5.0, help="simulated time per run [s] (default 5)")
    pk.add_argument("--rtol", type=float, default=1e-5)
    pk.add_argument("--out", default="results/kpi.csv")
    _road_args(pk)
    damper_args(pk, veh_help)
    dask_args(pk)
    pk.set_defaults(func=cmd_kpi)

    pv = sub.add_parser("vehicle-figures", help="full-car figures: PSD, KPIs vs speed, trade-off, pothole")
    pv.add_argument("--out", default="results")
    pv.add_argument("--copy-to", default=None, help="also copy the PNGs here (e.g. docs/figures)")
    pv.add_argument("--half", action="store_true")
    pv.add_argument("--road-class", default="C")
    pv.add_argument("--seed", type=int, default=1)
    pv.add_argument("--lr", default="independent")
    pv.add_argument("--speeds", default="10,15,20,30", help="speeds of the KPI-vs-speed figure [m/s]")
    pv.add_argument("--psd-speed", type=float, default=20.0, help="speed of the PSD figure [m/s] (one of --speeds)")
    pv.add_argument("--tradeoff-speed", type=float, default=20.0, help="speed of the trade-off chart [m/s]")
    pv.add_argument("--event-speed", type=float, default=10.0, help="speed over the pothole [m/s]")
    pv.add_argument("--time", type=float, default=5.0, help="simulated time per random-road run [s]")
    pv.add_argument("--rtol", type=float, default=1e-5)
    pv.add_argument("--quick", action="store_true", help="a small subset of cases and speeds (tests)")
    damper_args(pv, veh_help)
    dask_args(pv)
    pv.set_defaults(func=cmd_vehicle_figures)
