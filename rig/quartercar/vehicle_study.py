"""Vehicle studies: full/half-car runs on roads -> KPIs, serial or as a Dask sweep.

A :class:`VehicleCase` holds the damper parameter overrides (for all corners, and per corner or
axle: keys ``FL``/``FR``/``RL``/``RR``/``F``/``R`` or ``front``/``rear``) and vehicle overrides. Each
corner's FMU gets the paper's damper with ``k`` = that corner's spring rate and ``m`` = its sprung
mass (D6's default reading for eq. 15), unless ``k``/``m`` are set explicitly.

A road is described by a small dict (so that Dask workers rebuild it from the seed):
``{"kind": "iso", "class": "C", "seed": 1, "lr": "independent", "length": 300}``,
``{"kind": "bump"|"pothole"|"ramp", "side": "left", ...event parameters}`` or
``{"kind": "csv", "path": "road.csv"}``.
"""
from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field

import numpy as np

from .fmu_params import FmuParams
from .vehicle import FullCar

AXLES = {"F": ("FL", "FR", "F"), "R": ("RL", "RR", "R")}


def corner_keys(corner_name: str):
    """Override groups that apply to a corner, from general to specific."""
    axle = corner_name[0]
    keys = ["front" if axle == "F" else "rear", axle]
    if len(corner_name) == 2:
        keys.append(corner_name)
    return keys


CORNER_GROUPS = ("front", "rear", "F", "R", "FL", "FR", "RL", "RR")


@dataclass(frozen=True)
class VehicleCase:
    name: str
    damper: tuple = ()  # ((key, value), ...) for every corner
    corners: tuple = ()  # ((group, ((key, value), ...)), ...) per corner/axle overrides
    vehicle: tuple = ()  # ((FullCar field, value), ...)
    label: str = ""
    control: object = None  # a quartercar.control.Control (semi-active u_orifice), None: passive

    def make_car(self) -> FullCar:
        return FullCar(**dict(self.vehicle))

    def corner_params(self, car: FullCar | None = None):
        car = car or self.make_car()
        base = dict(self.damper)
        groups = {g: dict(kv) for g, kv in self.corners}
        out = []
        for c in car.corners:
            kw = {"k": c.k_s, "m": c.m_c}
            kw.update(base)
            for g in corner_keys(c.name):
                kw.update(groups.get(g, {}))
            out.append(FmuParams.make(**kw))
        return out

    @property
    def title(self):
        if self.label:
            return self.label
        return self.corner_params()[0].label


def make_road(spec: dict, speed: float | None = None):
    from . import roads
    spec = dict(spec)
    kind = spec.pop("kind", "iso")
    if kind == "iso":
        return roads.iso8608_road(spec.pop("class", "C"), spec.pop("length", 300.0), spec.pop("seed", 0),
                                  spec.pop("lr", "independent"), **spec)
    if kind == "csv":  # the file, or its bytes shipped to a cluster's worker (quartercar.cluster)
        from .cluster import local_file
        path = local_file(spec["shipped"]) if "shipped" in spec else spec["path"]
        return roads.road_from_csv(path, speed=speed)
    if kind == "flat":
        return roads.Road.both(roads.FlatTrack(), "flat")
    side = spec.pop("side", "both")
    return roads.event_road(kind, side=side, **spec)


_DAMPERS: dict = {}


def corner_dampers(fmu_path: str, params):
    """One FmuDamper per corner, cached per worker process and FMU path; (re)configured."""
    from .fmu_master import FmuDamper, PythonDamper
    out = []
    for j, p in enumerate(params):
        if fmu_path == "python":
            out.append(PythonDamper(p))
            continue
        key = (os.path.abspath(fmu_path), os.getpid(), j)
        d = _DAMPERS.get(key)
        if d is None:
            d = _DAMPERS[key] = FmuDamper(fmu_path, p, instance_name=f"damper{j}_{os.getpid()}")
        d.configure(p)
        out.append(d)
    return out


def run_case(case: VehicleCase, road_spec: dict, speed: float, t_end: float, fmu_path: str,
             options: dict | None = None, progress: bool = False):
    """Simulate one case -> VehicleResult."""
    from .vehicle_master import simulate
    car = case.make_car()
    params = case.corner_params(car)
    ds = corner_dampers(fmu_path, params)
    road = make_road(road_spec, speed)
    opts = dict(options or {})
    return simulate(car, road, speed, ds, t_end, progress=progress, desc=case.name, control=case.control, **opts)


def run_point(case: VehicleCase, road_spec: dict, speed: float, t_end: float, fmu_path: str,
              options: dict | None = None, psd: bool = False) -> dict:
    """One sweep point -> a row of KPIs (plus the seat-acceleration PSD if ``psd``)."""
    from . import kpi
    r = run_case(case, road_spec, speed, t_end, fmu_path, options)
    k = kpi.compute(r)
    p0 = case.corner_params(r.car)[0]
    row = {"case": case.name, "label": case.title, "model": r.car.name, "n": p0.n, "relief": p0.relief,
           "reliefSplit": bool(p0.get("reliefSplit", True)), "nu": p0.nu, "speed": float(speed),
           "road": road_label(road_spec)}
    if case.control is not None:
        row["control"] = case.control.label
    row.update(k)
    row.update({"n_steps": r.n_steps, "n_rejected": r.n_rejected, "wall_s": r.wall_s})
    if psd:
        from scipy import signal
        fs = 1.0 / (r.t[1] - r.t[0])
        win = r.t >= k["t_start"]
        a = r.body_acc(r.car.seat_x, 0.0 if r.car.half else r.car.seat_y)[win]
        f, P = signal.welch(a, fs=fs, nperseg=min(len(a), int(2 * fs)))  # 0.5 Hz bins, averaged
        row["_psd"] = (f, P)
    return row


def road_label(spec: dict) -> str:
    kind = spec.get("kind", "iso")
    if kind == "iso":
        return f"ISO 8608 {spec.get('class', 'C')} seed {spec.get('seed', 0)} lr {spec.get('lr', 'independent')}"
    return kind


def _run_chunk(items, fmu):
    """One task: [(index, (case, road, speed, t_end), options, psd), ...] -> [(index, row), ...];
    fmu: the FMU's path or its shipped bytes (quartercar.cluster)."""
    from .cluster import local_fmu
    fmu_path = local_fmu(fmu)
    return [(i, run_point(*args, fmu_path=fmu_path, options=opts, psd=psd)) for i, args, opts, psd in items]


def sweep(points, fmu_path: str, n_workers: int = 1, scheduler: str | None = None, progress: bool = True,
          desc: str = "vehicle sweep"):
    """points: [(case, road_spec, speed, t_end, options, psd), ...] -> rows in the same order.

    Serial for n_workers <= 1 without a scheduler; otherwise a local Dask cluster of n_workers
    single-threaded processes, or the cluster at ``scheduler`` (tcp://host:8786), to which the rig
    and the FMU's bytes are shipped (quartercar.cluster)."""
    from tqdm.auto import tqdm
    items = [(i, (c, rs, v, te), opts, psd) for i, (c, rs, v, te, opts, psd) in enumerate(points)]
    rows = [None] * len(items)
    if n_workers <= 1 and not scheduler:
        for it in tqdm(items, desc=desc, disable=not progress, file=sys.stderr):
            i, row = _run_chunk([it], fmu_path)[0]
            rows[i] = row
        return rows
    from dask.distributed import as_completed
    from .cluster import dask_client, file_blob
    if scheduler:  # road files travel with the tasks
        items = [(i, (c, {**rs, "shipped": file_blob(rs["path"])} if rs.get("kind") == "csv" else rs, v, te), o, p)
                 for i, (c, rs, v, te), o, p in items]
    with dask_client(n_workers, scheduler, fmu_path) as (client, fmu):
        # longest simulated time first
        order = sorted(range(len(items)), key=lambda i: -items[i][1][3])
        futs = [client.submit(_run_chunk, [items[i]], fmu, pure=False) for i in order]
        with tqdm(total=len(items), desc=desc, disable=not progress, file=sys.stderr) as bar:
            for fut in as_completed(futs):
                for i, row in fut.result():
                    rows[i] = row
                bar.update(1)
    return rows


# --------------------------------------------------------------------------- standard case sets
def tradeoff_cases(base=(), vehicle=()):
    """Damper settings of the comfort / road-holding chart: conventional n = 2, 4, 6, 8; modified
    n = 2, 4, 6 x nu = 0.7, 1.0, 1.5 with the paper's relief form and the split form (D7)."""
    b = tuple(base)
    v = tuple(vehicle)
    out = []
    for n in (2, 4, 6, 8):
        out.append(VehicleCase(f"conv_n{n}", b + (("n", n), ("relief", False)), vehicle=v,
                               label=f"conventional n={n}"))
    for split in (False, True):
        for n in (2, 4, 6):
            for nu in (0.7, 1.0, 1.5):
                tag = "split" if split else "paper"
                out.append(VehicleCase(f"mod_n{n}_nu{nu}_{tag}",
                                       b + (("n", n), ("relief", True), ("nu", nu), ("reliefSplit", split)),
                                       vehicle=v, label=f"modified n={n}, ν={nu}" + (", split" if split else "")))
    return out


def speed_cases(base=(), vehicle=()):
    b, v = tuple(base), tuple(vehicle)
    return [VehicleCase("conv_n2", b + (("n", 2), ("relief", False)), vehicle=v, label="conventional n=2"),
            VehicleCase("conv_n6", b + (("n", 6), ("relief", False)), vehicle=v, label="conventional n=6"),
            VehicleCase("mod_n2_nu1.0", b + (("n", 2), ("relief", True), ("nu", 1.0), ("reliefSplit", False)),
                        vehicle=v, label="modified n=2, ν=1"),
            VehicleCase("mod_n2_nu1.0_split", b + (("n", 2), ("relief", True), ("nu", 1.0), ("reliefSplit", True)),
                        vehicle=v, label="modified n=2, ν=1, split relief")]
