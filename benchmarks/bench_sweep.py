"""Benchmark: wall time of the Fig. 6 sweep (conventional n=2 and modified n=2, ν=1; 61 log-spaced
frequencies 0.5-20 Hz by default), serial and on 2 Dask workers. Not a test.

    PYTHONPATH=rig .venv/bin/python benchmarks/bench_sweep.py [--nfreq 61] [--workers 2] [--fmu PATH]
                                                               [--cases conv_n2,mod_n2_nu1.0,conv_n4]
"""
import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "rig"))

import numpy as np  # noqa: E402

from quartercar.figures import quartercar_cases  # noqa: E402
from quartercar.fmu_master import default_fmu_path  # noqa: E402
from quartercar.sweep import sweep  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nfreq", type=int, default=61)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--fmu", default=default_fmu_path())
    ap.add_argument("--cases", default="conv_n2,mod_n2_nu1.0",
                    help="quarter-car cases without the qc_ prefix (Fig. 6: conv_n2,mod_n2_nu1.0)")
    a = ap.parse_args()
    names = {"qc_" + c for c in a.cases.split(",")}
    cases = [c for c in quartercar_cases() if c.name in names]
    freqs = np.geomspace(0.5, 20.0, a.nfreq)
    n = len(cases) * len(freqs)
    print(f"Fig. 6 sweep: {len(cases)} dampers x {len(freqs)} frequencies = {n} steady states, FMU {a.fmu}")
    t0 = time.perf_counter()
    serial = sweep(cases, freqs, a.fmu, n_workers=1, progress=False)
    ts = time.perf_counter() - t0
    t0 = time.perf_counter()
    par = sweep(cases, freqs, a.fmu, n_workers=a.workers, progress=False)
    tp = time.perf_counter() - t0
    same = all(r["T_vel_peak"] == q["T_vel_peak"] for r, q in zip(serial, par))
    steady = sum(bool(r["steady"]) for r in serial)
    steps = sum(r["n_steps"] for r in serial)
    evals = sum(r["n_evals"] for r in serial)
    simt = sum(r["t_end"] for r in serial)
    print(f"serial:              {ts:6.2f} s  ({ts / n * 1e3:.0f} ms per steady state)")
    print(f"{a.workers} Dask workers:     {tp:6.2f} s  (includes LocalCluster start-up), speed-up {ts / tp:.2f}")
    print(f"steady: {steady}/{n}; simulated {simt:.0f} s in {steps} communication steps, {evals} FMU evaluations "
          f"({ts / evals * 1e6:.1f} us per evaluation incl. integrator); parallel == serial: {same}")


if __name__ == "__main__":
    main()
