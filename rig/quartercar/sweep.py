"""Frequency sweeps, serial or in parallel on Dask (local cluster by default, or a scheduler address).

A sweep is a list of tasks (case, frequency). Every worker process keeps one FMU instance per FMU
path (``fmi2Reset`` + re-initialisation between tasks), so the FMU is extracted and loaded once
per process.
"""
from __future__ import annotations

import csv
import os
import sys
from dataclasses import dataclass, field, asdict

import numpy as np

from .damper_ref import DamperParams
from .model import QuarterCar, SDOF

# CSV columns in this order; meaning in docs/rig.md
CASE_COLUMNS = ["case", "label", "model", "n", "relief", "nu", "k", "X_i"]
RESULT_COLUMNS = ["freq_hz", "steady", "T_disp", "T_disp_peak", "T_vel", "T_vel_peak", "Tu_disp",
                  "Tu_disp_peak", "z_amp", "vrel_amp", "p12_amp", "fdamp_amp", "beta_peak", "beta_eq",
                  "valve_open_frac", "residual", "amp_change", "n_extrapolations", "n_extrapolations_rejected", "t_end",
                  "window_periods", "n_steps", "n_rejected", "n_evals", "wall_s", "status"]


@dataclass(frozen=True)
class Case:
    """One damper/vehicle configuration of a sweep."""

    name: str
    damper: DamperParams = field(default_factory=DamperParams)
    model: str = "quartercar"  # or "sdof"
    vehicle: tuple = ()  # (("m_s", 240.0), ...) overrides of QuarterCar / SDOF fields
    label: str = ""

    def make_model(self):
        kw = dict(self.vehicle)
        return QuarterCar(**kw) if self.model == "quartercar" else SDOF(**kw)

    @property
    def title(self):
        return self.label or self.damper.label


def conventional(n=2, **kw) -> DamperParams:
    """Conventional damper; ``kw`` may hold any FMU parameter (quartercar.fmu_params.FmuParams)."""
    from .fmu_params import FmuParams
    return FmuParams.make(**{**kw, "n": n, "relief": False})


def modified(n=2, nu=1.0, **kw) -> DamperParams:
    from .fmu_params import FmuParams
    return FmuParams.make(**{**kw, "n": n, "relief": True, "nu": nu})


def default_frequencies(n: int = 61, fmin: float = 0.5, fmax: float = 20.0):
    return np.geomspace(fmin, fmax, n)


# --------------------------------------------------------------------------- one task
_DAMPERS: dict = {}


def _damper(fmu_path, params):
    from .fmu_master import FmuDamper, PythonDamper
    if fmu_path == "python":  # development stand-in, never used for published numbers
        return PythonDamper(params)
    key = (os.path.abspath(fmu_path), os.getpid())
    d = _DAMPERS.get(key)
    if d is None:
        d = _DAMPERS[key] = FmuDamper(fmu_path, params, instance_name=f"damper{os.getpid()}")
    d.configure(params)
    return d


def run_point(case: Case, f_hz: float, fmu_path: str, options: dict | None = None) -> dict:
    """Steady-state harmonic response of one case at one frequency -> CSV row (dict)."""
    from .transmissibility import steady_state
    d = _damper(fmu_path, case.damper)
    r = steady_state(case.make_model(), d, float(f_hz), case.damper.X_i, **(options or {}))
    row = {"case": case.name, "label": case.title, "model": case.model, "n": case.damper.n,
           "relief": case.damper.relief, "nu": case.damper.nu, "k": case.damper.k,
           "X_i": case.damper.X_i}
    row.update(r.as_dict())
    return row


# --------------------------------------------------------------------------- sweeps
def _run_points(items, fmu, options):
    """One Dask task: the points [(index, case, frequency), ...] in turn -> [(index, row), ...];
    fmu: the FMU's path or its shipped bytes (quartercar.cluster)."""
    from .cluster import local_fmu
    fmu_path = local_fmu(fmu)
    return [(i, run_point(c, f, fmu_path, options)) for i, c, f in items]


def _chunks(order, n_workers):
    """Split ``order`` into consecutive chunks of decreasing size (guided self-scheduling: what
    remains / (2 n_workers), down to 1). Dask costs a few ms of scheduler and
    worker CPU per task, 5-15 % of a 20-90 ms point; ~8 chunks per worker pay it rarely while the
    last, single-point chunks keep the workers' finishing times within about one point."""
    out, k, n = [], 0, len(order)
    while k < n:
        size = max(1, -(-(n - k) // (2 * n_workers)))
        out.append(order[k:k + size])
        k += size
    return out


def sweep(cases, freqs, fmu_path: str, n_workers: int = 1, scheduler: str | None = None,
          progress: bool = True, options: dict | None = None, desc: str = "sweep", report: bool = True):
    """Run all (case, frequency) points; returns rows sorted by case order then frequency.

    n_workers <= 1 and no scheduler: serial in this process. Otherwise Dask: a
    ``distributed.LocalCluster`` with ``n_workers`` single-threaded worker processes, or the
    existing cluster at ``scheduler`` (address ``tcp://host:8786``), to which the rig and the
    FMU's bytes are shipped (quartercar.cluster).

    report: print every failed or not-steady point with its cause to stderr
    (:func:`problem_report`); failed points keep NaN amplitudes and ``status = "failed: ..."``.
    """
    from tqdm.auto import tqdm
    tasks = [(ci, c, float(f)) for ci, c in enumerate(cases) for f in freqs]
    rows = []
    if n_workers <= 1 and not scheduler:
        for ci, c, f in tqdm(tasks, desc=desc, disable=not progress, file=sys.stderr):
            rows.append((ci, run_point(c, f, fmu_path, options)))
    else:
        from dask.distributed import as_completed
        from .cluster import dask_client
        with dask_client(n_workers, scheduler, fmu_path) as (client, fmu):
            # high frequencies first; points grouped into chunks of decreasing size
            order = sorted(range(len(tasks)), key=lambda i: -tasks[i][2])
            nw = max(1, sum(client.nthreads().values()))
            futs = {}
            for chunk in _chunks(order, nw):
                items = [(i, tasks[i][1], tasks[i][2]) for i in chunk]
                futs[client.submit(_run_points, items, fmu, options, pure=False)] = len(items)
            with tqdm(total=len(tasks), desc=desc, disable=not progress, file=sys.stderr) as bar:
                for fut in as_completed(futs):
                    for i, row in fut.result():
                        rows.append((tasks[i][0], row))
                    bar.update(futs[fut])
    rows.sort(key=lambda r: (r[0], r[1]["freq_hz"]))
    rows = [r for _, r in rows]
    if report:
        for line in problem_report(rows):
            print(line, file=sys.stderr)
    return rows


def failed_points(rows):
    """Rows whose integration failed (NaN amplitudes; the cause in ``status``)."""
    return [r for r in rows if str(r["status"]).startswith("failed")]


def bottomed_out_points(rows):
    """Rows whose response grew until the damper bottomed out (the gas volume closed): an unbounded
    resonance, a physical outcome (amplitudes of the last period before it; time in ``status``)."""
    return [r for r in rows if str(r["status"]).startswith("bottomed out")]


def unsteady_points(rows):
    """Rows computed but not steady after t_max (amplitudes of the last window; cause in ``status``);
    the bottomed-out rows are not among them."""
    return [r for r in rows if not r["steady"] and not str(r["status"]).startswith(("failed", "bottomed out"))]


def problem_report(rows):
    """One line per failed, bottomed-out or not-steady point, with its cause; nothing when all are
    steady."""
    bad, bot, uns = failed_points(rows), bottomed_out_points(rows), unsteady_points(rows)
    if not bad and not bot and not uns:
        return []
    lines = [f"sweep: {len(bad)} failed, {len(bot)} bottomed out and {len(uns)} not steady of {len(rows)} points"]
    lines += [f"  FAILED {r['case']} at {r['freq_hz']:g} Hz: {r['status']}" for r in bad]
    lines += [f"  bottomed out {r['case']} at {r['freq_hz']:g} Hz: {r['status']}" for r in bot]
    lines += [f"  not steady {r['case']} at {r['freq_hz']:g} Hz: {r['status']}" for r in uns]
    return lines


def write_csv(rows, path, meta=()):
    """Sweep rows into ``path`` (columns CASE_COLUMNS + RESULT_COLUMNS) with the provenance lines
    ``meta`` (quartercar.provenance.header) and the units row."""
    from .provenance import write_rows
    write_rows(path, rows, list(meta), keys=CASE_COLUMNS + RESULT_COLUMNS)


def read_csv(path):
    """The rows of a sweep CSV (the '#' provenance lines and units row skipped; a file without them
    reads as well)."""
    from .provenance import data_lines
    out = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(data_lines(fh)):
            row = {}
            for k, v in r.items():
                if k in ("case", "label", "model", "status"):
                    row[k] = v
                elif v in ("True", "False"):
                    row[k] = v == "True"
                else:
                    row[k] = float(v)
            out.append(row)
    return out


def by_case(rows):
    d = {}
    for r in rows:
        d.setdefault(r["case"], []).append(r)
    return d
