#!/usr/bin/env python3
"""Compare an importer's result CSV for HydraulicDamper.fmu with fmpy and with the paper.

Used by scripts/fmi-sim-check.sh:

    compare_outputs.py --fmu FMU --input inputs.csv --result out.csv \
        --stop 1.0 --interval 0.001 [--set n=4 --set relief=false ...]

`inputs.csv` has the columns time,s_rel,v_rel (sampled input, linearly interpolated by both
importers). `out.csv` is the importer's result: one row per communication point, a `time`
column and one column per output, where the row at t_k (k >= 1) holds the outputs after the
doStep from t_{k-1}, i.e. for the inputs applied at t_{k-1} (the convention of fmi-sim and of
fmpy's co-simulation loop); the row at t_0 holds the outputs after initialization.

Checks:
  1. every output column equals fmpy's simulate_fmu result on the same input, to a relative
     tolerance of 5e-14 (RTOL_IMPORTERS: the same binary, only the importers' input
     interpolation rounds differently);
  2. every output equals, to a relative tolerance of 1e-9, the paper's equations (docs/interface.md), evaluated here
     independently, with the dissipated energy summed up from lossPower.

The physics functions are also imported by tests/python/test_libcosim.py.
"""

import argparse
import csv
import math
import sys

import numpy as np

RTOL = 1e-9
# Two importers running the same binary on the same sampled input differ only by the rounding of
# their input interpolation: their outputs must agree far closer than to the paper (README).
RTOL_IMPORTERS = 5e-14
ATOL = 1e-12  # SI units: far below any resolution that matters for forces or pressures

REAL_OUTPUTS = ["f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower", "energy"]
OUTPUTS = REAL_OUTPUTS + ["valve"]
VR = {
    "s_rel": 1, "v_rel": 2,
    "f": 10, "f_gas": 11, "f_damp": 12, "p12": 13, "p32": 14, "p30": 15, "beta": 16,
    "valve": 17, "lossPower": 18, "energy": 19,
    "rho": 100, "Cd1": 101, "Cd2": 102, "A_P": 103, "A_R": 104, "a1": 105, "a2": 106,
    "gamma": 107, "V0": 108, "p0": 109, "n": 110, "relief": 111, "nu": 112, "k": 113,
    "m": 114, "X_i": 115, "reliefSplit": 116,
}

# Defaults of docs/interface.md.
DEFAULTS = {
    "rho": 797.18, "Cd1": 0.7, "Cd2": 0.7, "A_P": 2.513e-3, "A_R": 3.1416e-4,
    "a1": 3.1416e-6, "a2": 3.1416e-6, "gamma": 1.4, "V0": 1.9e-4, "p0": 13.7e5,
    "n": 2, "relief": True, "nu": 1.0, "k": 16000.0, "m": 240.0, "X_i": 1.86e-3,
    "reliefSplit": True,
}


def params_with(overrides):
    """Default parameters updated with `overrides` (name -> value)."""
    p = dict(DEFAULTS)
    for name, value in overrides.items():
        if name not in p:
            raise KeyError(f"unknown parameter {name}")
        p[name] = value
    return p


def parse_set(items):
    """['n=4', 'relief=false', 'nu=1.3'] -> {'n': 4, 'relief': False, 'nu': 1.3}"""
    out = {}
    for item in items:
        name, _, text = item.partition("=")
        default = DEFAULTS[name]
        if isinstance(default, bool):
            out[name] = text.strip().lower() in ("1", "true")
        elif isinstance(default, int):
            out[name] = int(text)
        else:
            out[name] = float(text)
    return out


def calculated(p):
    """lambda (10), alpha (9), p12_limit (15)."""
    lam = (p["Cd1"] / p["Cd2"]) ** 2 * (p["n"] * p["a1"] / p["a2"]) ** 2 * (p["A_R"] / p["A_P"]) ** 2
    alpha = p["A_P"] + lam * p["A_R"]
    limit = p["nu"] * p["k"] * p["X_i"] / alpha
    return lam, alpha, limit


def expected_outputs(p, s, v):
    """The paper's outputs for z = s, ż = v (energy excluded: see expected_series)."""
    lam, alpha, limit = calculated(p)
    n = p["n"]
    raw = p["rho"] / (2 * n * n * p["Cd1"] ** 2) * (p["A_P"] / p["a1"]) ** 2 * v * abs(v)
    p32 = lam * raw
    if p["relief"] and abs(raw) >= limit:
        sgn = 1.0 if v > 0 else -1.0
        p12, valve = limit * sgn, int(sgn)
        if not p["reliefSplit"]:  # eq. (11) as printed caps the foot orifice's p32 as well
            p32 = lam * p12
    else:
        p12, valve = raw, 0
    # eq. (2) without the gas term: alpha*p12 except with a valve open in the split form (D7)
    f_damp = p["A_P"] * p12 + p["A_R"] * p32
    vol = p["V0"] + p["A_R"] * s
    assert vol > 0, "input outside the domain of eq. (5)"
    g = p["gamma"]
    p30 = -(vol ** g - p["V0"] ** g) / vol ** g * p["p0"]
    f_gas = -p30 * p["A_R"]
    beta = 0.0 if v == 0 else f_damp / (2 * math.sqrt(p["m"] * p["k"]) * v)
    return {
        "f": f_gas + f_damp, "f_gas": f_gas, "f_damp": f_damp, "p12": p12,
        "p32": p32, "p30": p30, "beta": beta, "valve": valve,
        "lossPower": f_damp * v,
    }


def expected_series(p, s_held, v_held, h, first_row_initial=True):
    """Expected output rows for a run of steps of size h.

    s_held[j], v_held[j] are the inputs held over step j. With first_row_initial the result
    starts with the row at t_0 (outputs for the inputs of step 0, energy 0) and row k >= 1 holds
    the outputs after step k-1; otherwise row k holds the outputs after step k.
    """
    rows = []
    energy = 0.0
    if first_row_initial:
        r = expected_outputs(p, s_held[0], v_held[0])
        r["energy"] = 0.0
        rows.append(r)
    for s, v in zip(s_held, v_held):
        r = expected_outputs(p, s, v)
        energy += r["lossPower"] * h
        r["energy"] = energy
        rows.append(r)
    return rows


def close(got, want, rtol=RTOL):
    d = abs(got - want)
    return d <= rtol * max(abs(got), abs(want)) or d <= ATOL


def compare_rows(label, got_rows, want_rows, rtol=RTOL):
    """Returns a list of failure messages (at most a few per column)."""
    failures = []
    if len(got_rows) != len(want_rows):
        return [f"{label}: {len(got_rows)} rows, expected {len(want_rows)}"]
    for name in OUTPUTS:
        bad = 0
        worst = 0.0
        for k, (g, w) in enumerate(zip(got_rows, want_rows)):
            gv, wv = g[name], w[name]
            ok = (gv == wv) if name == "valve" else close(gv, wv, rtol)
            if not ok:
                bad += 1
                if bad <= 3:
                    failures.append(f"{label}: row {k} {name} = {gv!r}, expected {wv!r}")
            elif name != "valve" and wv != 0:
                worst = max(worst, abs(gv - wv) / abs(wv))
        if bad > 3:
            failures.append(f"{label}: {name}: {bad} rows differ in all")
        print(f"  {label}: {name:9s} max rel. diff {worst:.2e} (tolerance {rtol:g})"
              f"{'' if not bad else f'  ({bad} BAD)'}")
    return failures


def read_result_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    out = []
    for r in rows:
        d = {k.strip().strip('"'): v for k, v in r.items()}
        row = {"time": float(d["time"])}
        for name in REAL_OUTPUTS:
            row[name] = float(d[name])
        row["valve"] = int(float(d["valve"]))
        out.append(row)
    return out


def read_input_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=np.float64)
    return np.atleast_1d(data)


def fmpy_rows(fmu, inputs, stop, interval, start_values):
    import fmpy

    res = fmpy.simulate_fmu(
        fmu, fmi_type="CoSimulation", start_time=0.0, stop_time=stop, output_interval=interval,
        input=inputs, start_values=start_values, output=OUTPUTS, validate=True,
    )
    return [{"time": float(r["time"]), **{n: (int(r[n]) if n == "valve" else float(r[n])) for n in OUTPUTS}}
            for r in res]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", required=True)
    ap.add_argument("--input", required=True, help="CSV time,s_rel,v_rel")
    ap.add_argument("--result", required=True, help="importer result CSV")
    ap.add_argument("--stop", type=float, required=True)
    ap.add_argument("--interval", type=float, required=True)
    ap.add_argument("--set", action="append", default=[], help="parameter=value, as given to the importer")
    ap.add_argument("--label", default="importer")
    a = ap.parse_args(argv)

    overrides = parse_set(a.set)
    p = params_with(overrides)
    inputs = read_input_csv(a.input)
    got = read_result_csv(a.result)

    failures = []
    ref = fmpy_rows(a.fmu, inputs, a.stop, a.interval, overrides)
    n = len(ref)
    if len(got) != n:
        failures.append(f"{a.label}: {len(got)} rows, fmpy has {n}")
    for k, (g, r) in enumerate(zip(got, ref)):
        if abs(g["time"] - r["time"]) > 1e-9 * max(1.0, abs(r["time"])):
            failures.append(f"{a.label}: row {k} at time {g['time']}, fmpy's at {r['time']}")
            break
    failures += compare_rows(f"{a.label} vs fmpy", got, ref, RTOL_IMPORTERS)

    # The paper, independently: the inputs held over step j are those at t_j.
    times = np.array([r["time"] for r in ref[:-1]])
    s_held = np.interp(times, inputs["time"], inputs["s_rel"])
    v_held = np.interp(times, inputs["time"], inputs["v_rel"])
    want = expected_series(p, s_held.tolist(), v_held.tolist(), a.interval)
    failures += compare_rows(f"{a.label} vs paper", got, want)
    valves = sorted({r["valve"] for r in want})
    print(f"  {a.label}: valve states in the expected rows: {valves}")
    if p["relief"] and valves != [-1, 0, 1]:
        failures.append(f"{a.label}: test input does not reach all valve states: {valves}")

    if failures:
        print("\n".join(failures), file=sys.stderr)
        print(f"FAILED: {len(failures)} mismatches", file=sys.stderr)
        return 1
    print(f"OK: {len(got)} rows of {a.label} agree with fmpy to {RTOL_IMPORTERS:g} and with the paper to {RTOL:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
