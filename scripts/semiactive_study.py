#!/usr/bin/env python3
"""The semi-active study of docs/vehicle.md ("Semi-active against the modified damper").

Runs the full car at car scale (``--preset front=car_front,rear=car_rear``) through the ``kpi``
command for each damper of :data:`DAMPERS`, ISO 8608 roads of classes C and D, seeds 1-3 and
speeds 10, 20, 30 m/s, 20 s each, and writes one row per run (damper, class, seed, speed, the
KPIs, steps, wall time) into ``docs/semiactive_runs.csv``; tests/python/test_semiactive.py checks
docs/vehicle.md's table against it and recomputes some of its rows.

    PYTHONPATH=rig .venv/bin/python scripts/semiactive_study.py [--classes C,D] [--seeds 1,2,3] [--jobs 2]
    PYTHONPATH=rig .venv/bin/python scripts/semiactive_study.py --dampers skyhook_modified   # rerun some
    PYTHONPATH=rig .venv/bin/python scripts/semiactive_study.py --table   # docs/vehicle.md's table

About 10 CPU minutes (AMD EPYC, quiet, one core per job: 108 runs in 4.9 min on 2 jobs).
"""
from __future__ import annotations

import argparse
import csv
import os
import pathlib
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "semiactive_runs.csv"

CAR = ["--preset", "front=car_front,rear=car_rear"]
CONV = ["--case", "conv:n=2", *CAR, "--set", "front.relief=false", "--set", "rear.relief=false"]
NO_BLEED = ["--set", "front.c_ls_rebound=0", "--set", "front.c_ls_compression=0",
            "--set", "rear.c_ls_rebound=0", "--set", "rear.c_ls_compression=0"]
#: (name, kpi arguments, what it is)
DAMPERS = (
    ("conventional", CONV, "the car presets with the relief valves off"),
    ("modified", ["--case", "mod:n=2", *CAR], "the car presets as given (relief valves on, reliefSetting 3)"),
    ("skyhook", [*CONV, "--control", "skyhook", "--sky-gain", "2000", "--u-min", "0.3", "--u-max", "2"],
     "skyhook on the conventional car damper (u_orifice scales the orifice term, not the laminar bleed)"),
    ("skyhook_orifice", [*CONV, *NO_BLEED, "--control", "skyhook", "--sky-gain", "2000", "--u-min", "0.05",
                         "--u-max", "2"],
     "skyhook on the conventional car damper without its laminar bleed (c_ls = 0: all damping through the "
     "controlled orifice)"),
    ("hybrid_orifice", [*CONV, *NO_BLEED, "--control", "hybrid", "--sky-gain", "2000", "--ground-gain", "1000",
                        "--u-min", "0.05", "--u-max", "2"],
     "hybrid sky/groundhook on the same bleed-less damper"),
    ("skyhook_modified", ["--case", "mod:n=2", *CAR, "--control", "skyhook", "--sky-gain", "2000", "--u-min", "0.3",
                          "--u-max", "2"],
     "skyhook on the modified car damper (relief valves on: the controller scales the orifice, the valves "
     "still cap its force)"),
)
KPIS = ("a_wz", "vdv_z", "tyre_load_rms_max", "tyre_load_rms_rel_max", "travel_rms_max", "travel_peak_max",
        "lift_off_frac_max")
SPEEDS = "10,20,30"
TIME = 20.0


def kpi_args(damper_args, road_class, seed, speeds=SPEEDS, t=TIME, out="kpi.csv"):
    return ["kpi", *damper_args, "--road-class", road_class, "--seed", str(seed), "--speeds", speeds,
            "--time", f"{t:g}", "--no-progress", "--out", str(out)]


def run_one(name, dargs, road_class, seed, tmp):
    out = pathlib.Path(tmp) / f"{name}_{road_class}_{seed}.csv"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "rig"))
    p = subprocess.run(["nice", sys.executable, "-m", "quartercar", *kpi_args(dargs, road_class, seed, out=out),
                        "--workers", "1"],
                       cwd=ROOT, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{name} {road_class} {seed}: {p.stderr.strip()}")
    with open(out) as fh:  # the kpi CSV's provenance lines and units row start with '#'
        rows = list(csv.DictReader(ln for ln in fh if not ln.startswith("#")))
    print(f"{name} class {road_class} seed {seed}: " + ", ".join(f"{r['speed']} m/s a_wz {float(r['a_wz']):.3f}"
                                                                 for r in rows), flush=True)
    return [{"damper": name, "road_class": road_class, "seed": seed, "speed": float(r["speed"]), "time": TIME,
             **{k: float(r[k]) for k in KPIS}, "n_steps": int(r["n_steps"]), "wall_s": float(r["wall_s"])}
            for r in rows]


#: docs/vehicle.md's table: (KPI, header, scale, digits)
TABLE = (("a_wz", "a_wz [m/s²]", 1.0, 3), ("vdv_z", "VDV [m/s^1.75]", 1.0, 2),
         ("tyre_load_rms_max", "tyre load RMS, worst corner [N]", 1.0, 0),
         ("travel_rms_max", "travel RMS, worst corner [mm]", 1000.0, 2))


def table(path=OUT):
    """docs/vehicle.md's table (mean ± sample standard deviation over the seeds) from the runs CSV."""
    import statistics
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    groups = {}
    for r in rows:
        groups.setdefault((r["road_class"], float(r["speed"]), r["damper"]), []).append(r)
    order = [d[0] for d in DAMPERS]
    lines = ["| class | speed [m/s] | damper | " + " | ".join(h for _, h, _, _ in TABLE) + " |",
             "|---|---|---|" + "---|" * len(TABLE)]
    for (c, v, d) in sorted(groups, key=lambda k: (k[0], k[1], order.index(k[2]))):
        g = groups[(c, v, d)]
        cells = []
        for key, _, sc, dig in TABLE:
            x = [float(r[key]) * sc for r in g]
            cells.append(f"{statistics.mean(x):.{dig}f} ± {statistics.stdev(x):.{dig}f}")
        lines.append(f"| {c} | {v:g} | {d} | " + " | ".join(cells) + " |")
    # the summary: mean change against the conventional damper over the road/speed points [%]
    points = sorted({(c, v) for c, v, _ in groups})

    def seed_mean(c, v, d, key):
        return statistics.mean(float(r[key]) for r in groups[(c, v, d)])

    def change(d, key):
        return statistics.mean(100 * (seed_mean(c, v, d, key) / seed_mean(c, v, "conventional", key) - 1)
                               for c, v in points)
    keys = ("a_wz", "vdv_z", "tyre_load_rms_max", "travel_rms_max")
    lines += ["", "| damper | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
    for d in order[1:]:
        lines.append(f"| {d} | " + " | ".join(f"{change(d, k):+.0f} %" for k in keys) + " |")
    lines.append(f"share: {100 * change('modified', 'a_wz') / change('skyhook_orifice', 'a_wz'):.0f} %")
    rel = [100 * statistics.stdev(float(r["a_wz"]) for r in g) / statistics.mean(float(r["a_wz"]) for r in g)
           for g in groups.values()]
    lines.append(f"spread: mean {statistics.mean(rel):.1f} %, max {max(rel):.1f} %")
    lines.append("wall: " + ", ".join(
        f"{statistics.mean(float(r['wall_s']) for k, g in groups.items() if k[2] == d for r in g):.1f} s ({d})"
        for d in order))
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--classes", default="C,D")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--table", action="store_true", help="only print docs/vehicle.md's table from --out")
    ap.add_argument("--dampers", help="comma-separated names of DAMPERS to run; their rows replace theirs in "
                                      "--out, the other dampers' rows are kept (default: all, --out rewritten)")
    a = ap.parse_args(argv)
    if a.table:
        print(table(a.out))
        return
    names = [d[0] for d in DAMPERS]
    chosen = names if a.dampers is None else a.dampers.split(",")
    unknown = [n for n in chosen if n not in names]
    if unknown:
        raise SystemExit(f"--dampers {a.dampers}: unknown {', '.join(unknown)}; allowed: {', '.join(names)}")
    jobs = [(n, d, c, int(s)) for c in a.classes.split(",") for s in a.seeds.split(",") for n, d, _ in DAMPERS
            if n in chosen]
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(a.jobs) as ex:
        rows = [r for rs in ex.map(lambda j: run_one(*j, tmp), jobs) for r in rs]
    if a.dampers is not None and os.path.exists(a.out):
        with open(a.out) as fh:
            kept = [r for r in csv.DictReader(fh) if r["damper"] not in chosen]
        # the order of a full run: class, seed, damper, speed
        rows = sorted(kept + rows, key=lambda r: (r["road_class"], int(r["seed"]), names.index(r["damper"]),
                                                 float(r["speed"])))
    keys = list(rows[0])
    with open(a.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{float(v):.10g}" if k in KPIS or k in ("speed", "time", "wall_s") else v)
                        for k, v in r.items()})
    print(f"wrote {a.out} ({len(rows)} runs, {sum(float(r['wall_s']) for r in rows):.0f} s of simulation wall time)")


if __name__ == "__main__":
    main()
