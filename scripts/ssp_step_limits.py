"""The largest stable explicit communication step of the two-FMU quarter car, per damper.

    .venv/bin/python scripts/ssp_step_limits.py [--out docs/ssp-step-limits.md]   (about 3 min)

Runs target/ssp/QuarterCar.ssp (QuarterCarBody.fmu + HydraulicDamper.fmu, the paper's bump of
eqs. 18-19, 3 s from rest) in libcosim's SSP loader (fixed-step, explicit: every FMU steps with
the inputs of the last communication point) for each damper, first on a grid of steps, then by
bisection (in log h) between the largest good and the smallest bad step of the grid. A step is
*stable* when the run stays bounded (finite, |x_s| below twice the small-step peak) and its four
bump peaks (x_max, x_min, max|v_s|, x1_max) are within 2 % of the small-step (0.02 ms) run's.
Writes the table into docs/ssp-step-limits.md (and prints it).
"""
from __future__ import annotations

import argparse
import math
import pathlib
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(st.ROOT / "docs" / "ssp-step-limits.md"))
    args = ap.parse_args(argv)
    st.ensure_built()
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
    table = ["| damper (parameter set) | largest stable step | peak error there | first unbounded step of the grid "
             "| error at each step of the grid (diverged: unbounded) |",
             "|---|---|---|---|---|"]
    table += [f"| {a} | {b} | {c} | {u} | {g} |" for a, b, c, u, g in rows]
    text = f"""# Largest stable explicit communication step of the two-FMU quarter car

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
Above these steps use Model Exchange (one integrator for the vehicle and the damper, see
docs/fmu.md, "Which interface to use") or an implicit/iterative master.
"""
    pathlib.Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
