"""Seed-to-seed spread of the full car's headline KPIs against the simulated time (docs/vehicle.md,
"How much road").

The car presets (front car_front, rear car_rear), relief valves off and on, ISO 8608 class C,
20 m/s, independent left/right tracks, seeds 1..N: one 40 s run per seed and damper on one 850 m
road (20 m/s x 40 s + 50 m), whose KPIs are taken over the default window [t_start, T] for
T = 5, 10, 20, 40 s (a T-second run on this road gives the same numbers: the run is causal).
For each T: the mean over the seeds, the sample standard deviation s (ddof = 1) and the relative
spread of a mean over n seeds, s / sqrt(n) / mean, for n = 1, 2, 4, 8.

    PYTHONPATH=rig .venv/bin/python scripts/seed_spread.py --seeds 16 --out results/seed_spread.csv

Also writes the KPIs of every seed (OUT with "_per_seed" before ".csv"); the run of 2026-12-24 is
kept in tests/python/data/seed_spread_per_seed.csv (test_vehicle_studies.py checks docs/vehicle.md's
table against it and two of its seeds against a new run).
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "rig"))

from quartercar import kpi  # noqa: E402
from quartercar.presets import load_preset  # noqa: E402
from quartercar.vehicle_study import VehicleCase, run_case  # noqa: E402

KPIS = ("a_wz", "tyre_load_rms_max", "travel_rms_max")
TIMES = (5.0, 10.0, 20.0, 40.0)
SPEED = 20.0


def seed_kpis(seeds, fmu, relief):
    """{(seed, T): {KPI: value}} of the 40 s runs of the car presets (front car_front, rear car_rear)
    with the relief valves on or off, over the default window up to each T of TIMES."""
    front = tuple(sorted(load_preset("car_front").items()))
    rear = tuple(sorted(load_preset("car_rear").items()))
    opts = {"rtol": 1e-5, "atol_rel": 1e-5, "kinks": False, "h_max": 4e-3}
    tmax = max(TIMES)
    case = VehicleCase("car", damper=(("relief", relief),),
                       corners=(("front", front + (("relief", relief),)), ("rear", rear + (("relief", relief),))))
    out = {}
    for seed in seeds:
        r = run_case(case, {"kind": "iso", "class": "C", "seed": seed, "lr": "independent",
                            "length": SPEED * tmax + 50.0}, SPEED, tmax, fmu, opts)
        for T in TIMES:
            k = kpi.compute(r, t_end=T)
            out[(seed, T)] = {key: k[key] for key in KPIS}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--fmu", default="target/fmu/HydraulicDamper.fmu")
    ap.add_argument("--out", default="results/seed_spread.csv")
    a = ap.parse_args(argv)
    rows, per_seed = [], []
    seeds = range(1, a.seeds + 1)
    for relief in (False, True):
        got = seed_kpis(seeds, a.fmu, relief)
        for (seed, T), k in got.items():
            per_seed.append({"relief": relief, "seed": seed, "T": T, **k})
        for T in TIMES:
            for key in KPIS:
                x = np.array([got[(s, T)][key] for s in seeds])
                m, s = float(np.mean(x)), float(np.std(x, ddof=1))
                row = {"relief": relief, "T": T, "kpi": key, "n_seeds": len(x), "mean": m, "std": s,
                       "rel_std": s / m}
                for n in (1, 2, 4, 8):
                    row[f"rel_spread_mean_{n}"] = s / math.sqrt(n) / m
                rows.append(row)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})
    with open(a.out.replace(".csv", "_per_seed.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(per_seed[0]))
        w.writeheader()
        for r in per_seed:
            w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items()})
    for r in rows:
        print(f"relief {r['relief']!s:5} T {r['T']:4g} {r['kpi']:18} mean {r['mean']:.4g} rel.std {r['rel_std']:.3f} "
              + " ".join(f"n={n}: {r[f'rel_spread_mean_{n}']:.3f}" for n in (1, 2, 4, 8)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
