"""Benchmark of the Python quarter-car rig (issue 6). Not a test: it prints timings and goals.

Measures, in this order:

* bump: wall time of the rig's bump transient (eqs. 18-19, 3 s simulated, the tolerances of
  ``quartercar.bump.transient``) for the conventional (n=2) and the modified (n=2, ν=1) damper,
  best of ``--repeat``, and its peaks against the reference integrator;
* the Fig. 6/7 sweep: 3 dampers (conventional n=2, modified n=2 ν=1, conventional n=4) ×
  ``--nfreq`` log-spaced frequencies 0.5-20 Hz (61 by default), with the rig's default accuracy
  settings (the ones the rig tests hold to 0.5 % of the reference):
    - serial in this process,
    - on a Dask LocalCluster of 1 and of 2 single-threaded worker processes. The cluster is
      started and every worker warmed up (imports, FMU extracted and instantiated by one task)
      before the clock starts; start-up is reported separately. Speed-up = 1 worker / 2 workers.
      CPU accounting (/proc/stat, process CPU times) reports the load of other processes during
      each timing; with more than 0.1 cores of it the three timings are repeated (``--tries``);
    - serial by the reference integrator alone (``quartercar.reference``: scipy, own damper
      formulas, Newton shooting), whose results also give the rig's accuracy over the whole sweep;
* linearity of cost in simulated time: a harmonic run (modified damper, 5 Hz) for T, 2T, 4T, 8T
  simulated seconds; wall time per simulated second and the fitted exponent of wall ∝ T^p.

Every result is also printed as ``BENCH <name> <measured> <goal> <met>`` (no spaces inside a
field) for scripts/bench.sh.

    PYTHONPATH=rig .venv/bin/python benchmarks/bench_sweep.py [--nfreq 61] [--fmu PATH] [--repeat 3]
        [--cases conv_n2,mod_n2_nu1.0,conv_n4] [--skip-reference] [--lin-T 5]
"""
import argparse
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "rig"))

import numpy as np  # noqa: E402

from quartercar.bump import peaks_of, transient  # noqa: E402
from quartercar.figures import quartercar_cases  # noqa: E402
from quartercar.fmu_master import CoSimulation, FmuDamper, default_fmu_path  # noqa: E402
from quartercar.model import Bump, Harmonic, QuarterCar, harmonic_balance_state  # noqa: E402
from quartercar.reference import BumpRoad, QuarterCarRef, SdofRef, reference_steady_state, reference_transient  # noqa: E402
from quartercar.cluster import _ensure_worker_path  # noqa: E402
from quartercar.sweep import modified, conventional, run_point, sweep  # noqa: E402

TOL = 0.005  # the rig tests' accuracy bound against the reference (0.5 %)
SWEEP_GOAL_S = 60.0
SPEEDUP_GOAL = 1.8
EXP_GOAL = (0.9, 1.1)
KEYS = ("T_disp", "T_disp_peak", "T_vel", "T_vel_peak", "Tu_disp", "Tu_disp_peak")


def bench(name, measured, goal="-", met="-"):
    print(f"BENCH {name} {measured} {goal} {met}", flush=True)


def yes(ok):
    return "yes" if ok else "NO"


def rel(a, b):
    return abs(a / b - 1.0)


# --------------------------------------------------------------------------- bump
def bench_bump(fmu, repeat):
    d = FmuDamper(fmu, instance_name="bench_bump")
    for label, p in (("conv_n2", conventional(2)), ("mod_n2_nu1.0", modified(2, 1.0))):
        walls = []
        for _ in range(repeat):
            d.configure(p)
            t0 = time.perf_counter()
            r = transient(d, Bump(), QuarterCar(), t_end=3.0)
            walls.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        _, _, ref = reference_transient(QuarterCarRef(), p, BumpRoad(), 3.0)
        tref = time.perf_counter() - t0
        err = max(rel(r.peaks[k], ref[k]) for k in ("x_max", "xd_absmax", "x1_max", "x_min"))
        w = min(walls)
        print(f"bump {label}: rig {w * 1e3:.0f} ms (best of {repeat}; {r.n_steps} steps, {r.n_rejected} "
              f"rejected), reference {tref * 1e3:.0f} ms; max peak error vs reference {err:.1e}")
        bench(f"bump_{label}_rig", f"{w * 1e3:.0f}ms")
        bench(f"bump_{label}_reference", f"{tref * 1e3:.0f}ms")
        bench(f"bump_{label}_peak_err", f"{err * 100:.4f}%", "<=0.5%", yes(err <= TOL))
    d.close()


# --------------------------------------------------------------------------- sweep
def _warm(case, fmu):
    """Run on every worker before the clock: imports, FMU extraction + instantiation."""
    from quartercar.sweep import run_point as rp
    rp(case, 20.0, fmu)
    return os.getpid()


def _cpu():
    return time.process_time()


def busy_cpu():
    """CPU seconds (all processes, all cores) spent so far, from /proc/stat; None if unavailable."""
    try:
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
    except OSError:
        return None
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return (sum(v[:8]) - idle) / os.sysconf("SC_CLK_TCK")


class CpuMeter:
    """Wall time, this process's CPU time and the machine's total busy CPU over a block; what the
    machine spent beyond ``own`` (given afterwards, e.g. plus worker CPU) is foreign load."""

    def __enter__(self):
        self.w0, self.c0, self.b0 = time.perf_counter(), time.process_time(), busy_cpu()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.w0
        self.cpu = time.process_time() - self.c0
        b1 = busy_cpu()
        self.busy = b1 - self.b0 if (b1 is not None and self.b0 is not None) else math.nan

    def foreign(self, own_cpu):
        """Average number of cores used by other processes during the block."""
        return max(0.0, self.busy - own_cpu) / self.wall


def dask_sweep(cases, freqs, fmu, n_workers):
    """The sweep on a fresh LocalCluster (started and warmed before the clock). Returns rows, wall
    time, start-up time and a dict of CPU accounting: scheduler/client process, each worker."""
    from dask.distributed import Client, LocalCluster
    _ensure_worker_path()
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    client.wait_for_workers(n_workers)
    pids = client.run(_warm, cases[0], fmu)
    t_start = time.perf_counter() - t0
    try:
        w0 = client.run(_cpu)
        with CpuMeter() as m:
            rows = sweep(cases, freqs, fmu, scheduler=cluster.scheduler_address, progress=False)
        w1 = client.run(_cpu)
    finally:
        client.close()
        cluster.close()
    assert len(pids) == n_workers
    workers = [w1[k] - w0[k] for k in w0]
    acc = {"main": m.cpu, "workers": workers, "tasks": sum(r["wall_s"] for r in rows),
           "foreign": m.foreign(m.cpu + sum(workers))}
    return rows, m.wall, t_start, acc


def same_rows(a, b):
    return all(r["case"] == q["case"] and r["freq_hz"] == q["freq_hz"] and
               all(r[k] == q[k] or (math.isnan(r[k]) and math.isnan(q[k])) for k in KEYS + ("n_steps",))
               for r, q in zip(a, b)) and len(a) == len(b)


def bench_sweep(cases, freqs, fmu, skip_reference, tries=3):
    n = len(cases) * len(freqs)
    print(f"Fig. 6/7 sweep: {len(cases)} dampers ({', '.join(c.name for c in cases)}) x {len(freqs)} "
          f"frequencies = {n} steady states, FMU {fmu}")
    run_point(cases[0], 20.0, fmu)  # warm this process the same way as the workers
    best = None
    for attempt in range(max(1, tries)):
        with CpuMeter() as m:
            serial = sweep(cases, freqs, fmu, n_workers=1, progress=False)
        par1, t1, s1, a1 = dask_sweep(cases, freqs, fmu, 1)
        par2, t2, s2, a2 = dask_sweep(cases, freqs, fmu, 2)
        foreign = max(m.foreign(m.cpu), a1["foreign"], a2["foreign"])
        print(f"attempt {attempt + 1}: serial {m.wall:.2f} s, 1 worker {t1:.2f} s, 2 workers {t2:.2f} s; "
              f"other processes up to {foreign:.2f} cores", flush=True)
        if best is None or foreign < best[0]:
            best = (foreign, m, serial, par1, t1, s1, a1, par2, t2, s2, a2)
        if foreign <= 0.1:
            break
    foreign, m, serial, par1, t1, s1, a1, par2, t2, s2, a2 = best
    ts = m.wall
    same = same_rows(serial, par1) and same_rows(serial, par2)
    steady = sum(bool(r["steady"]) for r in serial)
    walls = np.array([r["wall_s"] for r in serial])
    steps = sum(r["n_steps"] for r in serial)
    evals = sum(r["n_evals"] for r in serial)
    simt = sum(r["t_end"] for r in serial)
    sp = t1 / t2
    print(f"serial:            {ts:6.2f} s  ({ts / n * 1e3:.0f} ms per steady state; task wall min/median/max "
          f"{walls.min() * 1e3:.0f}/{np.median(walls) * 1e3:.0f}/{walls.max() * 1e3:.0f} ms)")
    print(f"Dask, 1 worker:    {t1:6.2f} s  (cluster start-up + warm-up {s1:.2f} s, not included)")
    print(f"Dask, 2 workers:   {t2:6.2f} s  (cluster start-up + warm-up {s2:.2f} s, not included); "
          f"speed-up 2 vs 1 worker {sp:.2f}, vs serial {ts / t2:.2f}")
    print(f"ideal 2-worker time (longest-first schedule of the serial task times): {lpt(walls, 2):.2f} s")
    print(f"CPU accounting [s]:  serial: cpu {m.cpu:.2f} of wall {ts:.2f}, other processes {m.foreign(m.cpu):.2f} cores")
    for nw, t, a in ((1, t1, a1), (2, t2, a2)):
        print(f"  {nw} worker(s): wall {t:.2f}; worker cpu {'+'.join(f'{w:.2f}' for w in a['workers'])}; "
              f"inside tasks (wall) {a['tasks']:.2f}; scheduler+client process cpu {a['main']:.2f} "
              f"({a['main'] / n * 1e3:.1f} ms per task); other processes {a['foreign']:.2f} cores")
    if foreign > 0.1:
        print(f"WARNING: other processes used up to {foreign:.2f} of {os.cpu_count()} cores during the timings")
    print(f"steady: {steady}/{n}; simulated {simt:.0f} s in {steps} communication steps, {evals} FMU evaluations "
          f"({ts / evals * 1e6:.1f} us per evaluation incl. integrator); Dask == serial (bitwise): {same}")
    bench("sweep_serial", f"{ts:.2f}s", f"<={SWEEP_GOAL_S:.0f}s", yes(ts <= SWEEP_GOAL_S))
    bench("sweep_dask_1worker", f"{t1:.2f}s", "-", "-")
    bench("sweep_dask_2workers", f"{t2:.2f}s", f"<={SWEEP_GOAL_S:.0f}s", yes(t2 <= SWEEP_GOAL_S))
    bench("sweep_dask_2workers_incl_startup", f"{t2 + s2:.2f}s", f"<={SWEEP_GOAL_S:.0f}s",
          yes(t2 + s2 <= SWEEP_GOAL_S))
    bench("sweep_speedup_2v1_workers", f"{sp:.2f}x", f">={SPEEDUP_GOAL}x", yes(sp >= SPEEDUP_GOAL))
    bench("sweep_foreign_load_max", f"{foreign:.2f}cores", "<=0.1cores", yes(foreign <= 0.1))
    bench("sweep_dask_equals_serial", yes(same), "yes", yes(same))
    bench("sweep_steady_points", f"{steady}/{n}", f"{n}/{n}", yes(steady == n))
    if skip_reference:
        return
    t0 = time.perf_counter()
    refs = [reference_steady_state(QuarterCarRef() if c.model == "quartercar" else SdofRef(), c.damper, float(f),
                                   c.damper.X_i) for c in cases for f in freqs]
    tr = time.perf_counter() - t0
    errs = []
    for r, q in zip(serial, refs):
        if r["steady"] and q["converged"]:
            e = max(rel(r[k], q[k]) for k in KEYS)
            errs.append((e, r["case"], r["freq_hz"]))
    errs.sort(reverse=True)
    emax = errs[0][0] if errs else math.nan
    nconv = sum(bool(q["converged"]) for q in refs)
    print(f"reference alone:   {tr:6.2f} s serial ({tr / n * 1e3:.0f} ms per periodic orbit; converged "
          f"{nconv}/{n}); rig serial / reference = {ts / tr:.2f}")
    print(f"rig vs reference over {len(errs)} points (6 transmissibilities each): max error {emax:.2e}; worst: "
          + ", ".join(f"{c} {f:.2f} Hz {e:.1e}" for e, c, f in errs[:3]))
    bench("sweep_reference_serial", f"{tr:.2f}s", "-", "-")
    bench("sweep_rig_serial_over_reference", f"{ts / tr:.2f}x", "-", "-")
    bench("sweep_max_err_vs_reference", f"{emax * 100:.3f}%", "<=0.5%", yes(emax <= TOL and len(errs) == n))


def lpt(walls, m):
    """Makespan of a longest-processing-time-first schedule on m machines (a lower bound proxy)."""
    loads = [0.0] * m
    for w in sorted(walls, reverse=True):
        loads[loads.index(min(loads))] += w
    return max(loads)


# --------------------------------------------------------------------------- linearity
def bench_linearity(fmu, T, repeat):
    p = modified(2, 1.0)
    f_hz, X = 5.0, p.X_i
    d = FmuDamper(fmu, params=p, instance_name="bench_lin")
    model = QuarterCar()
    road = Harmonic.from_hz(f_hz, X)
    y0, amps = harmonic_balance_state(model, d.force, road.omega, X, return_amplitudes=True,
                                      z_max=0.5 * p.V0 / p.A_R)
    floor = [X if i % 2 == 0 else X * road.omega for i in range(4)]
    atol = [1e-6 * max(a, 1e-2 * fl) for a, fl in zip(amps, floor)]
    Ts = [T * 2 ** i for i in range(4)]
    per = []
    for Ti in Ts:
        best = math.inf
        for _ in range(repeat):
            d.configure(p)
            t0 = time.perf_counter()
            sim = CoSimulation(model, road, d, y0=y0, rtol=1e-6, atol=atol, h_max=1 / f_hz / 16)
            sim.advance(Ti)
            best = min(best, time.perf_counter() - t0)
        per.append(best)
        print(f"harmonic run {Ti:5.1f} s simulated: {best:6.3f} s wall, {best / Ti * 1e3:.2f} ms per simulated s, "
              f"{sim.n_accepted} steps")
    pexp = float(np.polyfit(np.log(Ts), np.log(per), 1)[0])
    rates = [w / t for w, t in zip(per, Ts)]
    spread = max(rates) / min(rates)
    print(f"cost vs simulated time: wall ∝ T^{pexp:.3f}; ms per simulated s max/min = {spread:.3f}")
    d.close()
    for Ti, w in zip(Ts, per):
        bench(f"harmonic_{Ti:g}s_per_sim_s", f"{w / Ti * 1e3:.2f}ms", "-", "-")
    bench("cost_exponent_vs_sim_time", f"{pexp:.3f}", f"{EXP_GOAL[0]}-{EXP_GOAL[1]}",
          yes(EXP_GOAL[0] <= pexp <= EXP_GOAL[1]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nfreq", type=int, default=61)
    ap.add_argument("--fmu", default=default_fmu_path())
    ap.add_argument("--cases", default="conv_n2,mod_n2_nu1.0,conv_n4",
                    help="quarter-car cases without the qc_ prefix (Figs. 6/7: conv_n2,mod_n2_nu1.0,conv_n4)")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions of the short runs (best is reported)")
    ap.add_argument("--lin-T", type=float, default=5.0, help="shortest simulated time of the linearity runs [s]")
    ap.add_argument("--tries", type=int, default=3,
                    help="repeat the serial/1/2-worker timings up to this often while other processes load "
                         "the machine (> 0.1 cores); the least disturbed attempt is reported")
    ap.add_argument("--skip-reference", action="store_true", help="no reference sweep (and no accuracy check)")
    a = ap.parse_args()
    if not os.path.exists(a.fmu):
        sys.exit(f"FMU {a.fmu} not found: build it with `cargo run -p build-fmu --release`")
    names = ["qc_" + c for c in a.cases.split(",")]
    byname = {c.name: c for c in quartercar_cases()}
    cases = [byname[nm] for nm in names]
    freqs = np.geomspace(0.5, 20.0, a.nfreq)
    bench_bump(a.fmu, a.repeat)
    bench_sweep(cases, freqs, a.fmu, a.skip_reference, a.tries)
    bench_linearity(a.fmu, a.lin_T, a.repeat)


if __name__ == "__main__":
    main()
