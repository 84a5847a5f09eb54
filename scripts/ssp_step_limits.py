"""The largest stable explicit communication step of the two-FMU quarter car, per damper, and
of the five-FMU full car (target/ssp/FullCar.ssp), per road.

    .venv/bin/python scripts/ssp_step_limits.py [--out docs/ssp-step-limits.md]   (about 5 min on 2 busy cores)

Runs target/ssp/QuarterCar.ssp (QuarterCarBody.fmu + HydraulicDamper.fmu, the paper's bump of
eqs. 18-19, 3 s from rest) in libcosim's SSP loader (fixed-step, explicit: every FMU steps with
the inputs of the last communication point) for each damper, first on a grid of steps, then by
bisection (in log h) between the largest good and the smallest bad step of the grid. A step is
*stable* when the run stays bounded (finite, |x_s| below twice the small-step peak) and its four
bump peaks (x_max, x_min, max|v_s|, x1_max) are within 2 % of the small-step (0.02 ms) run's.
The full car the same way: FullCar.ssp as built (car_front on FL, FR, car_rear on RL, RR) on its
bump (50 mm, left track, 5 m/s) and on an ISO 8608 class C road (seed 1, independent tracks, 20 m/s,
the rig's road heights fed to the body's inputs x_road_* before each step), 2 s from rest; stable
= bounded (finite, |z| below twice the small-step peak) and the peaks max|.| of z, theta, phi and
the four s_rel within 2 % of the small-step run's.
Writes the tables into docs/ssp-step-limits.md (and prints them).
"""
from __future__ import annotations

import argparse
import math
import pathlib
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "rig"))
import ssp_tools as st  # noqa: E402

DAMPERS = [
    ("conventional n = 2", "paper_conventional_n2.ssv"),
    ("conventional n = 4", "paper_conventional_n4.ssv"),
    ("modified (the FMU's defaults: relief, nu = 1, n = 2)", None),
]
SMALL = 2e-5
GRID = [1e-4, 2e-4, 3e-4, 5e-4, 7e-4, 1e-3, 1.5e-3, 2e-3, 3e-3, 5e-3]
TOL = 0.02
BISECTIONS = 6


def judge(directory, h, ref):
    t, b, _, _ = st.run_libcosim(directory, h)
    finite = len(t) == int(round(3.0 / h)) and all(math.isfinite(x) for x in b["x_s"])
    if not finite or max(abs(b["x_s"])) > 2 * max(abs(ref["x_max"]), abs(ref["x_min"])):
        return False, math.inf
    p = st.peaks(b["x_s"], b["v_s"], b["x_u"])
    err = max(abs(p[k] / ref[k] - 1) for k in p)
    return err <= TOL, err


FULLCAR_PEAKS = ("z", "theta", "phi") + tuple(f"s_rel_{c}" for c in st.CORNERS)
FULLCAR_T = 2.0
#: the quarter car's grid, extended: the full car with the car presets stays bounded beyond 5 ms
FULLCAR_GRID = GRID + [7e-3, 1e-2, 1.5e-2, 2e-2]
FULLCAR_ROADS = [
    ("car presets (as built), the package's bump (50 mm, left track, 5 m/s)", "bump"),
    ("car presets, ISO 8608 class C (seed 1, independent tracks, 20 m/s) as road inputs", "iso"),
]


def fullcar_road(kind):
    """(package directory maker, road function or None) of a full-car case."""
    if kind == "bump":
        return None
    from quartercar import vehicle_study as vs
    from quartercar.vehicle import FullCar, WheelInputs

    speed = 20.0
    spec = {"kind": "iso", "class": "C", "seed": 1, "lr": "independent", "length": 100.0}
    wheels = WheelInputs(FullCar(), vs.make_road(spec, speed), speed)
    return lambda t: wheels.at_scalar(t)[0]


def fullcar_judge(directory, h, ref, road):
    t, b, _ = st.run_libcosim_fullcar(directory, h, FULLCAR_T, road=road)
    n = int(round(FULLCAR_T / h))
    if len(t) != n or not all(math.isfinite(x) for x in b["z"]) or max(abs(b["z"])) > 2 * ref["z"]:
        return False, math.inf
    err = max(abs(float(max(abs(b[k]))) / ref[k] - 1) for k in FULLCAR_PEAKS)
    return err <= TOL, err


def fullcar_rows(tmp):
    rows = []
    for label, kind in FULLCAR_ROADS:
        road = fullcar_road(kind)
        d = pathlib.Path(tmp) / f"full_{kind}"
        st.fullcar_variant(d, rebind={} if kind == "bump" else {"body": "full_car_road_inputs.ssv"})
        _, b, _ = st.run_libcosim_fullcar(d, SMALL, FULLCAR_T, road=road)
        ref = {k: float(max(abs(b[k]))) for k in FULLCAR_PEAKS}
        marks, good, bad, diverged = [], None, None, None
        for h in FULLCAR_GRID:
            ok, err = fullcar_judge(d, h, ref, road)
            if not math.isfinite(err) and diverged is None:
                diverged = h
            marks.append(f"{h * 1e3:g} ms: " + (f"{err:.1e}" if math.isfinite(err) else "diverged"))
            if ok and bad is None:
                good = h
            elif not ok and bad is None:
                bad = h
        if good is None:
            rows.append((label, "< 0.1 ms", "-", "-", "; ".join(marks)))
            continue
        lo, hi = good, bad
        if hi is not None:
            for _ in range(BISECTIONS):
                mid = math.sqrt(lo * hi)
                ok, _ = fullcar_judge(d, mid, ref, road)
                lo, hi = (mid, hi) if ok else (lo, mid)
        _, err = fullcar_judge(d, lo, ref, road)
        unbounded = f"{diverged * 1e3:g} ms" if diverged else f"none up to {FULLCAR_GRID[-1] * 1e3:g} ms"
        rows.append((label, f"{lo * 1e3:.3g} ms", f"{err:.1e}" if hi is not None else "-", unbounded,
                     "; ".join(marks)))
        print(rows[-1], flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(st.ROOT / "docs" / "ssp-step-limits.md"))
    args = ap.parse_args(argv)
    st.ensure_built()
    st.ensure_built(st.FULLCAR_SSP)
    wall = time.perf_counter()
    rows, grids = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for label, ssv in DAMPERS:
            d = st.variant(pathlib.Path(tmp) / "v", damper_ssv=ssv)
            t, b, _, _ = st.run_libcosim(d, SMALL)
            ref = st.peaks(b["x_s"], b["v_s"], b["x_u"])
            marks, good, bad, bounded, diverged = [], None, None, None, None
            for h in GRID:
                ok, err = judge(d, h, ref)
                if math.isfinite(err):
                    bounded = h
                elif diverged is None:
                    diverged = h
                marks.append(f"{h * 1e3:g} ms: " + (f"{err:.1e}" if math.isfinite(err) else "diverged"))
                if ok and bad is None:
                    good = h
                elif not ok and bad is None:
                    bad = h
            if good is None:
                rows.append((label, "< 0.1 ms", "-", "-", "; ".join(marks)))
                continue
            lo, hi = good, bad
            if hi is not None:
                for _ in range(BISECTIONS):
                    mid = math.sqrt(lo * hi)
                    ok, _ = judge(d, mid, ref)
                    lo, hi = (mid, hi) if ok else (lo, mid)
            _, err = judge(d, lo, ref)
            unbounded = f"{diverged * 1e3:g} ms" if diverged else f"none up to {GRID[-1] * 1e3:g} ms"
            rows.append((label, f"{lo * 1e3:.3g} ms", f"{err:.1e}" if hi is not None else "-",
                         unbounded, "; ".join(marks)))
            grids.append(label)
            print(rows[-1], flush=True)
        full = fullcar_rows(tmp)
    table = ["| damper (parameter set) | largest stable step | peak error there | first unbounded step of the grid "
             "| error at each step of the grid (diverged: unbounded) |",
             "|---|---|---|---|---|"]
    table += [f"| {a} | {b} | {c} | {u} | {g} |" for a, b, c, u, g in rows]
    table_full = ["| case | largest stable step | peak error there | first unbounded step of the grid "
                  "| error at each step of the grid (diverged: unbounded) |",
                  "|---|---|---|---|---|"]
    table_full += [f"| {a} | {b} | {c} | {u} | {g} |" for a, b, c, u, g in full]
    text = f"""# Largest stable explicit communication step of the two-FMU quarter car and the full car

Written by `.venv/bin/python scripts/ssp_step_limits.py` ({time.perf_counter() - wall:.0f} s on
this machine); do not edit by hand.

The SSP package `target/ssp/QuarterCar.ssp` (QuarterCarBody.fmu + HydraulicDamper.fmu, the
paper's bump of eqs. (18)-(19), 3 s from rest) in libcosim's SSP loader at a fixed
communication step h: an explicit (Jacobi) coupling, every FMU steps with the other's outputs
of the last communication point. A step is *stable* when the run stays bounded (finite, |x_s|
below twice the small-step peak) and its four bump peaks (x_max, x_min, max|v_s|, x1_max) are
within {TOL:.0%} of the {SMALL * 1e3:g} ms run's; the limit is bisected ({BISECTIONS} halvings in log h)
between the grid's largest stable and smallest unstable step. Damper parameter sets: the
package's `resources/*.ssv` (the repository's presets/), the modified damper with the FMU's
default parameters (no binding).

{chr(10).join(table)}

The error column of the grid is the largest relative peak error against the small-step run.

## The full car (FullCar.ssp: FullCarBody.fmu + four HydraulicDamper.fmu)

The package as built (car_front on FL and FR, car_rear on RL and RR), {FULLCAR_T:g} s from rest, in
libcosim at a fixed step: on its own bump (50 mm half-round bump on the left track, 5 m/s) and on
an ISO 8608 class C road (seed 1, independent left/right tracks, 20 m/s; the body rebound to
`full_car_road_inputs.ssv` and the rig's road heights per wheel set on its inputs `x_road_*`
before each step). Stable: bounded (finite, |z| below twice the small-step peak) and the peaks
max|.| of z, theta, phi and the four s_rel within {TOL:.0%} of the {SMALL * 1e3:g} ms run's; bisected as above, on
the quarter car's grid extended to {FULLCAR_GRID[-1] * 1e3:g} ms.

{chr(10).join(table_full)}

Above these steps use Model Exchange (one integrator for the vehicle and the damper, see
docs/fmu.md, "Which interface to use") or an implicit/iterative master.
"""
    pathlib.Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
