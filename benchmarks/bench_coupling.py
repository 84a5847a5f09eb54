"""Benchmark of the fixed-step FMU couplings in the bump (issue 4). Not a test: it prints numbers.

For the bump of eqs. (18)-(19) (3 s simulated, from rest) and the conventional (n=2, the stiff
case) and modified (n=2, ν=1) dampers, finds for each coupling scheme of
``quartercar.implicit`` the largest fixed communication step whose sprung peak displacement
``x_max``, sprung peak speed ``xd_absmax`` and unsprung peak displacement ``x1_max`` are all within
0.5 % of the tight-tolerance reference (``quartercar.reference``: scipy, own damper formulas).

Search: geometric step grid h_k = 1e-5 s · 2^(k/8); bisection between a passing and a failing
grid step (a run that fails - leaves the model's domain, not finite - counts as failing), then the
two grid steps below the result are checked as well and the bisection continues below any of
them that fails, so the reported step is the largest one of a passing run of three grid steps.

Printed: scheme, max step at 0.5 %, steps taken, FMU force evaluations, Jacobian evaluations
(2 fmi2GetDirectionalDerivative calls each), repeated steps, wall time (best of --repeat, at the
max step) and the ratio of the step to the explicit ZOH step (goal of issue 4: ≥ 10 × for the
implicit coupling). Every result is also printed as ``BENCH <name> <measured> <goal> <met>``.

    PYTHONPATH=rig .venv/bin/python benchmarks/bench_coupling.py [--fmu PATH] [--repeat 3]
        [--schemes ros34pw2,ros2,zoh,rk4] [--cases conv,mod] [--tol 0.005]
"""
import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "rig"))

from quartercar.bump import peaks_of  # noqa: E402
from quartercar.fmu_master import FmuDamper, default_fmu_path  # noqa: E402
from quartercar.implicit import FixedStepCoupling  # noqa: E402
from quartercar.model import Bump, QuarterCar  # noqa: E402
from quartercar.reference import BumpRoad, QuarterCarRef, reference_transient  # noqa: E402
from quartercar.sweep import conventional, modified  # noqa: E402
from quartercar.transmissibility import hermite  # noqa: E402

KEYS = ("x_max", "xd_absmax", "x1_max")
T_END = 3.0
H0, PER_OCTAVE, K_MAX = 1e-5, 8, 96  # grid 1e-5 s ... 4e-2 s
# the modified damper with eq. (11) as printed, as measured for README and docs/coupling.md (the
# FMU's default is now the split form: `reliefSplit=True` for that one)
CASES = {"conv": ("conventional n=2", conventional(2)),
         "mod": ("modified n=2 nu=1 eq.11", modified(2, 1.0, reliefSplit=False))}
LABEL = {"ros34pw2": "linearly implicit ROS34PW2 (order 3)", "ros2": "linearly implicit ROS2 (order 2)",
         "zoh": "explicit ZOH (force held, vehicle RK4)", "rk4": "explicit RK4, FMU at every stage"}


def grid(k):
    return H0 * 2.0 ** (k / PER_OCTAVE)


def run(damper, scheme, h):
    """(max relative peak error, peaks, sim, wall) of one bump run at fixed step h."""
    w0 = time.perf_counter()
    try:
        sim = FixedStepCoupling(QuarterCar(), Bump(), damper, h, scheme=scheme).run(T_END)
    except (RuntimeError, FloatingPointError, OverflowError, ValueError):
        return math.inf, None, None, time.perf_counter() - w0
    wall = time.perf_counter() - w0
    t, y, yd = sim.arrays()
    if not np.all(np.isfinite(y)):
        return math.inf, None, sim, wall
    tq = np.linspace(0.0, T_END, int(round(T_END / 1e-4)) + 1)
    Y = hermite(t, y, yd, tq)
    Y[-1] = y[-1]
    return None, peaks_of(tq, Y), sim, wall


def max_step(damper, scheme, ref, tol):
    cache = {}

    def err(k):
        if k not in cache:
            e, pk, sim, wall = run(damper, scheme, grid(k))
            if pk is not None:
                e = max(abs(pk[key] / ref[key] - 1.0) for key in KEYS)
            cache[k] = e
        return cache[k]

    lo, hi = 0, K_MAX
    if err(lo) > tol:
        return None, cache
    if err(hi) <= tol:
        return hi, cache
    while True:
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if err(mid) <= tol:
                lo = mid
            else:
                hi = mid
        bad = [k for k in (lo - 1, lo - 2) if k >= 0 and err(k) > tol]
        if not bad:
            return lo, cache
        hi, lo = min(bad), 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=default_fmu_path())
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--schemes", default="ros34pw2,ros2,zoh,rk4")
    ap.add_argument("--cases", default="conv,mod")
    ap.add_argument("--tol", type=float, default=0.005)
    a = ap.parse_args(argv)
    schemes = a.schemes.split(",")
    damper = FmuDamper(a.fmu, instance_name="bench_coupling")
    rows = []
    for cid in a.cases.split(","):
        label, params = CASES[cid]
        damper.configure(params)
        _, _, ref = reference_transient(QuarterCarRef(), params, BumpRoad(), T_END)
        print(f"\n== bump, {label}: reference x_max {ref['x_max']:.6g} m, xd_absmax {ref['xd_absmax']:.6g} m/s, "
              f"x1_max {ref['x1_max']:.6g} m")
        res = {}
        for sch in schemes:
            k, cache = max_step(damper, sch, ref, a.tol)
            if k is None:
                res[sch] = None
                print(f"  {sch}: no grid step passes")
                continue
            h = grid(k)
            walls, sim, pk = [], None, None
            for _ in range(a.repeat):
                _, pk, sim, wall = run(damper, sch, h)
                walls.append(wall)
            errs = {key: pk[key] / ref[key] - 1.0 for key in KEYS}
            nxt = cache.get(k + 1)
            res[sch] = dict(h=h, steps=sim.n_steps, evals=sim.n_evals, jac=sim.n_jac, redo=sim.n_redo,
                            wall=min(walls), errs=errs, next_err=nxt, runs=len(cache))
            print(f"  {sch}: h = {h * 1e3:.4g} ms ({len(cache)} runs); errors "
                  + ", ".join(f"{key} {v:+.2e}" for key, v in errs.items())
                  + (f"; next grid step {grid(k + 1) * 1e3:.4g} ms: error {nxt:.2e}" if nxt is not None else ""))
        zoh = res.get("zoh")
        print(f"\n| scheme ({label}) | max step at {a.tol:.1%} | steps | FMU f evals | Jacobians | repeated steps "
              f"| wall [s] | step / ZOH step |")
        print("|---|---|---|---|---|---|---|---|")
        for sch in schemes:
            r = res[sch]
            if r is None:
                print(f"| {LABEL[sch]} | none | | | | | | |")
                continue
            ratio = r["h"] / zoh["h"] if zoh else float("nan")
            print(f"| {LABEL[sch]} | {r['h'] * 1e3:.3g} ms | {r['steps']} | {r['evals']} | {r['jac']} | {r['redo']} "
                  f"| {r['wall']:.3f} | {ratio:.1f} × |")
            rows.append((cid, sch, r, ratio))
    print()
    for cid, sch, r, ratio in rows:
        print(f"BENCH coupling_{cid}_{sch}_max_step_ms {r['h'] * 1e3:.4g} - -")
        print(f"BENCH coupling_{cid}_{sch}_wall_s {r['wall']:.4g} - -")
        if sch in ("ros34pw2", "ros2"):
            print(f"BENCH coupling_{cid}_{sch}_step_ratio_vs_zoh {ratio:.3g} >=10 {'yes' if ratio >= 10 else 'no'}")
    damper.close()


if __name__ == "__main__":
    main()
