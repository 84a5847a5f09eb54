"""Benchmark of the Model Exchange coupling (quartercar.me_coupling) beside the CS coupling. Not a test.

For the bump of eqs. (18)-(19) (3 s simulated, from rest) and the conventional (n=2), the modified
(n=2, ν=1) damper with eq. (11) as printed and in the split relief form (reliefSplit=true, the default):

* ME: the vehicle and the FMU's `energy` state in one solve_ivp with the FMU's event indicators as
  terminal events (``transient_me``), for each ``--methods`` entry (LSODA is the default of
  ``transient_me``; ``Radau-fd``: Radau with a finite-difference Jacobian instead of the FMU's
  directional derivatives), at ``--rtol`` (= atol_rel);
* CS: the rig's default coupling ``quartercar.bump.transient`` (Dormand-Prince, FMU at every stage,
  rtol 1e-7, kink stepping).

Printed per run: wall time (best of ``--repeat``, this process, FMU instance reused) and the
process CPU time of that run (the machine is shared: wall > CPU when others load it), steps, FMU
right-hand-side evaluations (f + der(energy)), Jacobians (2 fmi2GetDirectionalDerivative calls each),
fmi2GetEventIndicators calls, valve events, and the largest relative error of the peaks
(x_max, x_min, max|x'|, x1_max, x1_min) against the reference (``quartercar.reference``: scipy
LSODA rtol 1e-10, own damper formulas for both relief forms). Every result also as ``BENCH <name> <measured> <goal> <met>``.

    PYTHONPATH=rig .venv/bin/python benchmarks/bench_me_coupling.py [--fmu PATH] [--repeat 2]
        [--methods LSODA,Radau,BDF,Radau-fd] [--rtol 1e-8] [--cases conv,mod,split]
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "rig"))

from quartercar.bump import transient  # noqa: E402
from quartercar.fmu_master import FmuDamper, default_fmu_path  # noqa: E402
from quartercar.me_coupling import MeDamper, transient_me  # noqa: E402
from quartercar.model import Bump, QuarterCar  # noqa: E402
from quartercar.reference import BumpRoad, QuarterCarRef, reference_transient  # noqa: E402
from quartercar.sweep import conventional, modified  # noqa: E402

T_END = 3.0
TOL = 0.005
KEYS = ("x_max", "x_min", "xd_absmax", "x1_max", "x1_min")
CASES = {"conv": conventional(2), "mod": modified(2, 1.0, reliefSplit=False),
         "split": modified(2, 1.0, reliefSplit=True)}


def bench(name, measured, goal="-", met="-"):
    print(f"BENCH {name} {measured} {goal} {met}", flush=True)


def max_err(pk, ref):
    return max(abs(pk[k] / ref[k] - 1.0) for k in KEYS) if ref else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=default_fmu_path())
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--methods", default="LSODA,Radau,BDF,Radau-fd")
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--cases", default="conv,mod,split")
    a = ap.parse_args(argv)
    rows = []
    for cid in a.cases.split(","):
        p = CASES[cid]
        _, _, ref = reference_transient(QuarterCarRef(), p, BumpRoad(), T_END)  # both relief forms (D7)
        me = MeDamper(a.fmu, p, instance_name="bench_me")
        for m in a.methods.split(","):
            method, jac = (m[:-3], False) if m.endswith("-fd") else (m, True)
            best = None
            try:
                for _ in range(a.repeat):
                    c0 = time.process_time()
                    r = transient_me(me, Bump(), QuarterCar(), t_end=T_END, rtol=a.rtol, atol_rel=a.rtol,
                                     method=method, jacobian=jac)
                    r.cpu_s = time.process_time() - c0
                    if best is None or r.wall_s < best.wall_s:
                        best = r
            except (RuntimeError, ValueError, FloatingPointError) as e:
                # e.g. Radau-fd: scipy's finite-difference Jacobian grows its perturbation of the
                # energy column (no derivative depends on it) until energy = inf, which the FMU refuses
                print(f"{cid} me_{m}: failed: {str(e).splitlines()[0]}", flush=True)
                bench(f"bump_{cid}_me_{m}_failed", "1")
                me.close()
                me = MeDamper(a.fmu, p, instance_name="bench_me")
                continue
            rows.append((cid, f"me_{m}", best.wall_s, best.cpu_s, best.n_steps, best.n_rhs, best.n_jac, best.n_z,
                         best.n_valve_events, max_err(best.peaks, ref)))
        me.close()
        cs = FmuDamper(a.fmu, p, instance_name="bench_cs")
        best = None
        for _ in range(a.repeat):
            c0 = time.process_time()
            r = transient(cs, Bump(), QuarterCar(), t_end=T_END)
            r.cpu_s = time.process_time() - c0
            if best is None or r.wall_s < best.wall_s:
                best = r
        cs.close()
        rows.append((cid, "cs_dopri", best.wall_s, best.cpu_s, best.n_steps, None, 0, 0, None, max_err(best.peaks, ref)))
    print(f"\n| damper | coupling | wall [s] | CPU [s] | steps | FMU evaluations | Jacobians | indicator calls "
          f"| valve events | max peak error vs reference |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for cid, name, wall, cpu, steps, nrhs, njac, nz, nev, err in rows:
        print(f"| {cid} | {name} | {wall:.3f} | {cpu:.3f} | {steps} | {'' if nrhs is None else nrhs} | {njac} | {nz} "
              f"| {'' if nev is None else nev} | {err:.2e} |")
    print()
    cs_wall = {cid: wall for cid, name, wall, *_ in rows if name == "cs_dopri"}
    cs_cpu = {cid: cpu for cid, name, wall, cpu, *_ in rows if name == "cs_dopri"}
    for cid, name, wall, cpu, steps, nrhs, njac, nz, nev, err in rows:
        bench(f"bump_{cid}_{name}_wall_s", f"{wall:.4g}")
        bench(f"bump_{cid}_{name}_cpu_s", f"{cpu:.4g}")
        if name != "cs_dopri":
            bench(f"bump_{cid}_{name}_wall_vs_cs", f"{wall / cs_wall[cid]:.3g}")
            bench(f"bump_{cid}_{name}_cpu_vs_cs", f"{cpu / cs_cpu[cid]:.3g}")
        if err == err:  # not NaN
            bench(f"bump_{cid}_{name}_peak_err", f"{err:.2e}", f"<={TOL}", "yes" if err <= TOL else "NO")


if __name__ == "__main__":
    main()
