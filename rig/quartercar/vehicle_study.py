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
from dataclasses import dataclass, field, replace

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
    preset: str = ""  # the --preset the corners' parameters came from ("car_front", "front=car_front,rear=car_rear")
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
        return self.label or describe(self)[1]

    def named(self) -> "VehicleCase":
        """This case with the name and label of :func:`describe` (what its corners' dampers are)."""
        tag, text = describe(self)
        return replace(self, name=tag, label=text)


# --------------------------------------------------------------------------- names that say what a case is
def damper_form(p) -> list:
    """[(tag, text), ...] of one corner's damper: its kind and orifices, and with relief valves how
    their limit is set (reliefSetting 1: eq. (15) with nu; 2: opening pressures; 3: opening forces)
    and the relief form (reliefSplit false: eq. (11) as printed; true: the split form of D7). Only
    parameters the damper uses appear (no nu without relief or with a direct valve setting)."""
    n = int(p.get("n"))
    if not p.get("relief"):
        return [("conv", "conventional"), (f"n{n}", f"n={n}")]
    setting = int(p.get("reliefSetting", 1))
    if setting == 2:
        r, c = p.get("p_relief_rebound") / 1e3, p.get("p_relief_compression") / 1e3
        limit = (f"p{r:g}k-{c:g}k", f"valves open at {r:g}/{c:g} kPa")
    elif setting == 3:
        r, c = p.get("F_relief_rebound"), p.get("F_relief_compression")
        limit = (f"F{r:g}-{c:g}", f"valves open at {r:g}/{c:g} N")
    else:
        limit = (f"nu{p.get('nu'):g}", f"ν={p.get('nu'):g}")
    form = ("split", "split relief (D7)") if p.get("reliefSplit", True) else ("eq11", "paper eq. (11)")
    return [("mod", "modified"), (f"n{n}", f"n={n}"), limit, form]


def _by_corner(values, names):
    """One value if every corner has it; else per axle ('F', 'R') if each axle is uniform; else per corner."""
    if all(v == values[0] for v in values):
        return [(None, values[0])]
    if len(names) == 4 and values[0] == values[1] and values[2] == values[3]:
        return [("F", values[0]), ("R", values[2])]
    return list(zip(names, values))


def preset_names(preset: str) -> str:
    """'car_front/car_rear' of 'front=car_front,rear=car_rear' (the presets in group order)."""
    return "/".join(part.split("=", 1)[-1].strip() for part in preset.split(",")) if preset else ""


def preset_tag(preset: str) -> tuple:
    """(tag, text) of a --preset value: 'car_front' or 'front=car_front,rear=car_rear'."""
    if not preset:
        return "", ""
    if "=" not in preset:
        return preset, f"preset {preset}"
    parts = [tuple(x.strip() for x in part.split("=", 1)) for part in preset.split(",")]
    return ("+".join(f"{n}@{g}" for g, n in parts),
            "presets " + ", ".join(f"{g} {n}" for g, n in parts))


def describe(case: "VehicleCase", car: FullCar | None = None) -> tuple:
    """(name, label) of a case from what its corners' dampers are (:func:`damper_form`) and its
    preset: one entry per component, split by axle or corner where the corners differ. Two cases
    get the same name only if every corner's kind, orifices, relief limit and form are the same."""
    car = car or case.make_car()
    names = car.corner_names
    forms = [damper_form(p) for p in case.corner_params(car)]
    width = max(len(f) for f in forms)
    tags, texts = [], []
    for i in range(width):
        comp = [f[i] if i < len(f) else ("", "") for f in forms]
        groups = _by_corner(comp, names)
        if len(groups) == 1:
            tags.append(groups[0][1][0])
            texts.append(groups[0][1][1])
        else:
            tags.append("+".join(f"{v[0]}@{g}" for g, v in groups if v[0]))
            parts = [(g, v[1]) for g, v in groups if v[1]]
            head = os.path.commonprefix([t for _, t in parts])
            head = head[:head.rfind(" ") + 1] if " " in head else ""  # whole words: "valves open at "
            texts.append(", ".join(f"{t if i == 0 else t[len(head):]} ({g})" for i, (g, t) in enumerate(parts)))
    ptag, ptext = preset_tag(case.preset)
    ctl = case.control if case.control is not None and case.control.active else None
    name = "_".join(t for t in [ptag] + tags + [ctl.tag if ctl else ""] if t)
    texts = [t for t in texts if t] + ([ctl.label] if ctl else [])
    label = " ".join(texts[:2]) + "".join(", " + t for t in texts[2:])  # "modified n=2, ν=1, split relief (D7)"
    return name, (f"{ptext}: {label}" if ptext else label)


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


#: Welch segment of the seat-acceleration PSD [s] (bins of 1/PSD_SEGMENT = 0.1 Hz, Hann window, 50 % overlap)
PSD_SEGMENT = 10.0


def run_point(case: VehicleCase, road_spec: dict, speed: float, t_end: float, fmu_path: str,
              options: dict | None = None, psd: bool = False) -> dict:
    """One sweep point -> a row of KPIs (plus the seat-acceleration PSD if ``psd``)."""
    from . import kpi
    r = run_case(case, road_spec, speed, t_end, fmu_path, options)
    k = kpi.compute(r)
    row = {"case": case.name, "label": case.title, "damper": describe(case, r.car)[1], "model": r.car.name,
           **form_columns(case.corner_params(r.car)[0]), "speed": float(speed), "road": road_label(road_spec)}
    if case.control is not None:
        row["control"] = case.control.label
    row.update(k)
    row.update({"n_steps": r.n_steps, "n_rejected": r.n_rejected, "wall_s": r.wall_s})
    if psd:
        from scipy import signal
        fs = 1.0 / (r.t[1] - r.t[0])
        win = r.t >= k["t_start"]
        a = r.body_acc(r.car.seat_x, 0.0 if r.car.half else r.car.seat_y)[win]
        # PSD_SEGMENT s segments: 0.1 Hz bins, fine enough for the 1.2 Hz body mode (a shorter window
        # gives coarser bins: 1/its length)
        f, P = signal.welch(a, fs=fs, nperseg=min(len(a), int(PSD_SEGMENT * fs)))
        row["_psd"] = (f, P)
        row["psd_df"] = float(f[1] - f[0])
    return row


def form_columns(p) -> dict:
    """The first corner's damper form as row columns; a parameter the damper does not use is empty
    (no nu without relief or with a direct valve setting, no reliefSplit without relief)."""
    relief = bool(p.get("relief"))
    setting = int(p.get("reliefSetting", 1)) if relief else ""
    return {"n": int(p.get("n")), "relief": relief,
            "reliefSplit": bool(p.get("reliefSplit", True)) if relief else "",
            "reliefSetting": setting, "nu": p.get("nu") if setting == 1 else "",
            "relief_limit": damper_form(p)[2][1] if relief else ""}


#: row columns that describe a run, not a statistic of it: never averaged over seeds
_NOT_AVERAGED = ("speed", "t_start", "t_end", "n", "nu", "reliefSetting", "n_steps", "n_rejected", "wall_s", "psd_df")
#: the integrator's counters and wall time: summed over the seeds (the cost of the mean)
_SUMMED = ("n_steps", "n_rejected", "wall_s")


def seed_mean(rows: list) -> dict:
    """One row from the rows of the same case and speed on several road seeds: every KPI column
    (a float from kpi.compute) holds the mean over the seeds and ``<kpi>_std`` the sample standard
    deviation (ddof = 1; NaN for one seed); ``n_seeds``, ``seeds`` (e.g. "1 2 3 4"); the step
    counts and wall time summed; the seat-acceleration PSD ("_psd") averaged."""
    first = rows[0]
    out = {k: v for k, v in first.items() if not k.startswith("_")}
    kpis = [k for k, v in first.items() if isinstance(v, float) and not k.startswith("_") and k not in _NOT_AVERAGED]
    stds = {}
    for k in kpis:
        x = np.array([r[k] for r in rows], dtype=float)
        out[k] = float(np.mean(x))
        stds[f"{k}_std"] = float(np.std(x, ddof=1)) if len(x) > 1 else float("nan")
    for k in _SUMMED:
        if k in first:
            out[k] = type(first[k])(sum(r[k] for r in rows))
    out["n_seeds"] = len(rows)
    out["seeds"] = " ".join(str(r.get("_seed", "")) for r in rows)
    out.update(stds)
    if "_psd" in first:
        f = first["_psd"][0]
        if all(len(r["_psd"][0]) == len(f) for r in rows):
            out["_psd"] = (f, np.mean([r["_psd"][1] for r in rows], axis=0))
    return out


def seed_points(points, seeds):
    """[(case, road_spec, speed, t_end, options, psd), ...] -> the same points once per ISO road
    seed (other roads once), and the groups of indices of each original point."""
    out, groups = [], []
    for c, rs, v, te, o, p in points:
        ss = seeds if rs.get("kind", "iso") == "iso" else [rs.get("seed", None)]
        groups.append(list(range(len(out), len(out) + len(ss))))
        out += [(c, {**rs, "seed": s} if rs.get("kind", "iso") == "iso" else rs, v, te, o, p) for s in ss]
    return out, groups


def seed_sweep(points, seeds, fmu_path, **kw):
    """:func:`sweep` over every seed of each point, then :func:`seed_mean` per point."""
    pts, groups = seed_points(points, seeds)
    rows = sweep(pts, fmu_path, **kw)
    for r, (_, rs, *_rest) in zip(rows, pts):
        r["_seed"] = rs.get("seed", "")
    out = []
    for (_, rs, *_rest), g in zip(points, groups):
        row = seed_mean([rows[i] for i in g])
        if rs.get("kind", "iso") == "iso":
            row["road"] = road_label({**rs, "seed": " ".join(str(pts[i][1]["seed"]) for i in g)})
        out.append(row)
    return out


def road_label(spec: dict) -> str:
    kind = spec.get("kind", "iso")
    if kind == "iso":
        seed = spec.get("seed", 0)
        word = "seeds" if " " in str(seed) else "seed"
        return f"ISO 8608 {spec.get('class', 'C')} {word} {seed} lr {spec.get('lr', 'independent')}"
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
#: the car-sized dampers of the vehicle studies: front car_front, rear car_rear (presets/README.md)
CAR_PRESET = "front=car_front,rear=car_rear"
#: the trade-off chart's valve settings: the presets' opening forces times these factors
RELIEF_SCALES = (0.5, 0.7, 1.0, 1.4, 2.0)
_F_RELIEF = ("F_relief_rebound", "F_relief_compression")


def preset_corners(preset: str = CAR_PRESET) -> tuple:
    """``VehicleCase.corners`` of a per-axle/corner --preset spec, read from the presets (what the
    CLI's ``--preset`` gives without --set)."""
    from .presets import load_preset
    from .axle_presets import parse

    def error(msg):
        raise ValueError(msg)
    return tuple((g, tuple(sorted(load_preset(name).items()))) for g, name in parse(preset, error).items())


def car_variant(name, label, corners, preset=CAR_PRESET, vehicle=(), relief_scale=1.0, **overrides):
    """A case on the car presets' corners (``corners`` as :func:`preset_corners` or the CLI gives
    them) with ``overrides`` on every corner and the valves' opening forces times ``relief_scale``."""
    label = label.format(preset=preset_names(preset))
    out = []
    for g, kv in corners:
        d = dict(kv)
        d.update(overrides)
        if relief_scale != 1.0:
            for k in _F_RELIEF:
                d[k] = d[k] * relief_scale
        out.append((g, tuple(sorted(d.items()))))
    return VehicleCase(name, (), tuple(out), tuple(vehicle), label, preset)


def _car_skyhook():
    from .control import Control
    return Control("skyhook", sky_gain=2000.0, u_min=0.3, u_max=2.0)


#: the semi-active damper of the car comparison: skyhook on the conventional car damper (docs/vehicle.md)
CAR_SKYHOOK = _car_skyhook()


def car_cases(corners, vehicle=(), preset=CAR_PRESET):
    """The car-sized comparison on the same roads (KPIs against speed, the PSD, the pothole): the
    car presets' dampers with the relief valves off (conventional) and on, in the split form the
    presets set (D7) and as the paper's eq. (11), and the valves off with the semi-active skyhook
    controller :data:`CAR_SKYHOOK` setting u_orifice (quartercar.control)."""
    return [
        car_variant("car_conv", "{preset}: relief valves off (conventional)", corners, preset, vehicle,
                    relief=False),
        car_variant("car_mod_split", "{preset}: relief valves on, split relief (D7)", corners, preset, vehicle,
                    relief=True, reliefSplit=True),
        car_variant("car_mod_eq11", "{preset}: relief valves on, paper eq. (11)", corners, preset,
                    vehicle, relief=True, reliefSplit=False),
        replace(car_variant(f"car_conv_{CAR_SKYHOOK.tag}", "{preset}: relief valves off, semi-active "
                            + CAR_SKYHOOK.label, corners, preset, vehicle, relief=False), control=CAR_SKYHOOK),
    ]


def car_tradeoff_cases(corners, vehicle=(), preset=CAR_PRESET):
    """The comfort / road-holding chart at car scale: the car presets with the relief valves off, and
    on with the presets' opening forces times RELIEF_SCALES, in the split form (D7) and eq. (11)."""
    out = [car_variant("car_conv", "{preset}: relief valves off", corners, preset, vehicle, relief=False)]
    for split in (True, False):
        tag = "split" if split else "eq11"
        for f in RELIEF_SCALES:
            out.append(car_variant(f"car_mod_{tag}_F{f:g}x", f"{{preset}}: valves at {f:g} x the presets' forces, "
                                   + ("split relief (D7)" if split else "paper eq. (11)"), corners, preset, vehicle,
                                   relief_scale=f, relief=True, reliefSplit=split))
    return out


def paper_tradeoff_cases(base=(), vehicle=()):
    """The paper's own dampers on the car (not car-sized, docs/vehicle.md "Dampers"): conventional
    n = 2, 4, 6, 8; modified n = 2, 4, 6 x nu = 0.7, 1.0, 1.5 with the paper's relief form (eq. 11)
    and the split form (D7); each corner's eq. (15) k, m from the car."""
    b = tuple(base)
    v = tuple(vehicle)
    out = []
    for n in (2, 4, 6, 8):
        out.append(VehicleCase(f"paper_conv_n{n}", b + (("n", n), ("relief", False)), vehicle=v,
                               label=f"paper's damper: conventional n={n}"))
    for split in (False, True):
        for n in (2, 4, 6):
            for nu in (0.7, 1.0, 1.5):
                tag = "split" if split else "eq11"
                out.append(VehicleCase(f"paper_mod_n{n}_nu{nu:g}_{tag}",
                                       b + (("n", n), ("relief", True), ("nu", nu), ("reliefSplit", split)),
                                       vehicle=v, label=f"paper's damper: modified n={n}, ν={nu:g}, "
                                       + ("split relief (D7)" if split else "paper eq. (11)")))
    return out
