"""Parsing and checks shared by the CLI's subcommands: --set, --preset, case specs, the FMU path,
numeric options, files; the checks of every input before any simulation.

Names and types of damper parameters come from the FMU's modelDescription
(:func:`quartercar.fmu_params.parameter_table`); vehicle parameters from the vehicle dataclass of
the subcommand (QuarterCar, SDOF, FullCar) with their ranges from
:data:`quartercar.vehicle_params.TABLES`. A bare ``NAME`` is a damper parameter if the FMU has
it, else a vehicle parameter; ``damper.NAME`` / ``vehicle.NAME`` force one (the SDOF's ``m`` and
``k`` share names with the FMU's eq.-15 parameters); on the full-car commands ``FL.NAME``,
``front.NAME``, ``R.NAME``... set one corner or axle (any case). Any other prefix is refused.
Precedence: FMU defaults < --preset < --set < the case spec (``conv:n=4``), with contradictions
(a case kind against an explicit ``relief``, a key given twice with different values) refused.

Every refusal is a :class:`CliError`: one line ``error: ...`` on stderr naming the option, the
value and what is allowed, exit status 2.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import re
from dataclasses import dataclass, field

from .fmu_params import parameter_table, parse_value

CORNER_GROUPS = ("front", "rear", "F", "R", "FL", "FR", "RL", "RR")
_GROUP_OF = {g.lower(): g for g in CORNER_GROUPS}
_SELECTORS = ("damper", "vehicle")


class CliError(SystemExit):
    """A usage error: exits with status 2 and the message on stderr (one line)."""

    def __init__(self, msg, status=2):
        import sys
        msg = " ".join(str(msg).split())  # one line
        print(f"error: {msg}", file=sys.stderr)
        super().__init__(status)
        self.msg = msg

    def __str__(self):
        return self.msg


class Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (no usage block): ``prog: error: msg (see prog --help)``."""

    def error(self, message):
        msg = " ".join(message.split())
        self.exit(2, f"{self.prog}: error: {msg} (see {self.prog} --help)\n")


# --------------------------------------------------------------------------- numeric options
def _fmt(x) -> str:
    if x == math.inf:
        return "inf"
    if x == -math.inf:
        return "-inf"
    return f"{x:g}"


def range_text(lo=-math.inf, hi=math.inf, lo_open=False, hi_open=False, unit="") -> str:
    r = ("(" if lo_open or lo == -math.inf else "[") + _fmt(lo) + ", " + _fmt(hi) + (")" if hi_open or hi == math.inf else "]")
    return r + (f" {unit}" if unit else "")


def in_range(x, lo=-math.inf, hi=math.inf, lo_open=False, hi_open=False) -> bool:
    return (math.isfinite(x) and (x > lo if lo_open else x >= lo) and (x < hi if hi_open else x <= hi))


def number(lo=-math.inf, hi=math.inf, lo_open=False, hi_open=False, unit="", integer=False):
    """An argparse ``type``: a finite number (an integer with ``integer``) in the range; argparse
    reports a refusal as ``argument --opt: VALUE is ... allowed: RANGE``."""
    allowed = range_text(lo, hi, lo_open, hi_open, unit)
    kind = "an integer" if integer else "a finite number"

    def convert(text):
        try:
            x = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {kind}; allowed: {allowed}") from None
        if not in_range(float(x), lo, hi, lo_open, hi_open):
            raise argparse.ArgumentTypeError(f"{text} is outside the allowed range {allowed}")
        return x
    convert.__name__ = "integer" if integer else "number"
    return convert


def number_list(text, opt, lo=-math.inf, hi=math.inf, lo_open=False, hi_open=False, unit="", max_len=10000):
    """'1,2.5,4' -> [1.0, 2.5, 4.0]; empty, non-numeric or out-of-range items refused."""
    allowed = range_text(lo, hi, lo_open, hi_open, unit)
    items = [x.strip() for x in str(text).split(",")]
    if not any(items):
        raise CliError(f"{opt} {text!r}: expected comma-separated numbers in {allowed}")
    out = []
    for it in items:
        if not it:
            raise CliError(f"{opt} {text}: an empty item; expected comma-separated numbers in {allowed}")
        try:
            x = float(it)
        except ValueError:
            raise CliError(f"{opt} {text}: {it!r} is not a number; expected comma-separated numbers in {allowed}") from None
        if not in_range(x, lo, hi, lo_open, hi_open):
            raise CliError(f"{opt} {text}: {it} is outside the allowed range {allowed}")
        out.append(x)
    if len(out) > max_len:
        raise CliError(f"{opt}: {len(out)} values, at most {max_len} allowed")
    return out


# --------------------------------------------------------------------------- files
def fmu_path(args) -> str:
    """The damper FMU of ``--fmu`` / $HYDRAULIC_DAMPER_FMU / the repository, checked to be an FMU
    with the damper's interface (a zip archive with a modelDescription.xml declaring Co-Simulation
    and the variables s_rel, v_rel, f)."""
    import zipfile
    from .locate import FMU_ENV, FmuNotFound, find_fmu
    explicit = getattr(args, "fmu", None)
    try:
        path = find_fmu(explicit)
    except FmuNotFound as e:
        raise CliError(str(e)) from None
    if path == "python":
        return path
    where = f"--fmu {path}" if explicit else (f"{FMU_ENV}={path}" if os.environ.get(FMU_ENV) else path)
    try:
        ok = zipfile.is_zipfile(path)
    except OSError as e:
        raise CliError(f"{where}: cannot be read ({e.strerror or e})") from None
    if not ok:
        raise CliError(f"{where}: not an FMU (an FMU is a zip archive; this file is not one)")
    try:
        from fmpy import read_model_description
        md = read_model_description(path)
    except Exception as e:  # noqa: BLE001 - any reason an archive is not a readable FMU
        raise CliError(f"{where}: not a readable FMU ({type(e).__name__}: {e})") from None
    causality = {v.name: v.causality for v in md.modelVariables}
    want = {"s_rel": "input", "v_rel": "input", "f": "output"}
    missing = [f"{n} ({c})" for n, c in want.items() if causality.get(n) != c]
    if missing:
        raise CliError(f"{where}: not the HydraulicDamper FMU (model {md.modelName!r} lacks the "
                       f"{', '.join(missing)} of the damper); expected HydraulicDamper.fmu or HydraulicDamper-fmi3.fmu")
    if md.coSimulation is None:
        raise CliError(f"{where}: the FMU does not declare Co-Simulation, which the rig drives")
    return path


def input_file(path, opt):
    """An existing, readable file given to ``opt``."""
    if not os.path.exists(path):
        raise CliError(f"{opt} {path}: no such file")
    if not os.path.isfile(path):
        raise CliError(f"{opt} {path}: not a file")
    if not os.access(path, os.R_OK):
        raise CliError(f"{opt} {path}: not readable")
    return path


def _writable_parent(path, opt):
    d = os.path.dirname(os.path.abspath(path))
    while not os.path.exists(d):
        d = os.path.dirname(d)
    if not os.path.isdir(d):
        raise CliError(f"{opt} {path}: {d} is a file, not a folder")
    if not os.access(d, os.W_OK | os.X_OK):
        raise CliError(f"{opt} {path}: the folder {d} is not writable")


def output_file(path, opt):
    """Refuse an output file that cannot be written (checked before the simulation, so that no
    result is lost at the end): its folder is created and the file opened for appending (a new
    file is removed again)."""
    if path is None:
        return None
    if os.path.isdir(path):
        raise CliError(f"{opt} {path}: a folder; expected a file name")
    _writable_parent(path, opt)
    existed = os.path.exists(path)
    try:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "a"):
            pass
        if not existed:
            os.remove(path)
    except OSError as e:
        raise CliError(f"{opt} {path}: cannot be written ({e.strerror or e})") from None
    return path


def output_dir(path, opt):
    """Refuse an output folder that cannot be created or written (it is created here)."""
    if path is None:
        return None
    if os.path.exists(path) and not os.path.isdir(path):
        raise CliError(f"{opt} {path}: a file; expected a folder")
    _writable_parent(os.path.join(path, "x"), opt)
    try:
        os.makedirs(path, exist_ok=True)
        import tempfile
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as e:
        raise CliError(f"{opt} {path}: cannot be written ({e.strerror or e})") from None
    return path


def check_scheduler(address, opt="--scheduler", timeout=5.0):
    """A dask.distributed scheduler address ``tcp://host:port`` that accepts a connection (within
    ``timeout`` seconds), so that a typo does not wait for Dask's own connection timeout."""
    if address is None:
        return None
    m = re.fullmatch(r"(tcp|tls)://([^:/\s]+|\[[0-9a-fA-F:]+\]):(\d{1,5})/?", address)
    if not m or not 0 < int(m.group(3)) < 65536:
        raise CliError(f"{opt} {address}: expected a scheduler address tcp://HOST:PORT (or tls://HOST:PORT)")
    import socket
    try:
        with socket.create_connection((m.group(2).strip("[]"), int(m.group(3))), timeout=timeout):
            pass
    except OSError as e:
        raise CliError(f"{opt} {address}: cannot connect ({e.strerror or e})") from None
    return address


# --------------------------------------------------------------------------- --set / --preset
def _vehicle_fields(vehicle_cls):
    out = {}
    for f in dataclasses.fields(vehicle_cls):
        default = f.default
        out[f.name] = type(default) if default is not dataclasses.MISSING else float
    return out


def _vehicle_value(name, typ, value, origin):
    if typ is bool:
        if isinstance(value, bool):
            return value
        t = str(value).strip().lower()
        if t in ("true", "1", "yes", "on"):
            return True
        if t in ("false", "0", "no", "off"):
            return False
        raise CliError(f"{origin}: vehicle parameter {name} is a Boolean (true or false)")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise CliError(f"{origin}: vehicle parameter {name} is a number") from None
    return x


@dataclass
class Settings:
    damper: dict = field(default_factory=dict)
    vehicle: dict = field(default_factory=dict)
    corners: dict = field(default_factory=dict)  # group -> {name: value}
    source: dict = field(default_factory=dict)  # damper name -> where it was set ("--set", "preset X:")
    # where each value was set ("--set k=v"), by damper name, ("vehicle", name), (group, name), (case spec, name)
    origin: dict = field(default_factory=dict)

    def corner_tuple(self):
        return tuple((g, tuple(sorted(kv.items()))) for g, kv in self.corners.items())


def _raise(msg):
    raise CliError(msg)


def _items_from_preset(name):
    from .locate import find_preset
    from .ssv import SsvError, read_ssv
    try:
        path = find_preset(name)
        vals = read_ssv(path, with_units=True)
    except (FileNotFoundError, SsvError) as e:
        raise CliError(str(e)) from None
    return [(k, v, u, f"preset {path}:") for k, (v, u) in vals.items()]


def _model_names(fmu):
    """Component names an SSP-style key may carry for the damper ("HydraulicDamper")."""
    names = {"HydraulicDamper"}
    if fmu != "python":
        from fmpy import read_model_description
        md = read_model_description(fmu)
        names.add(md.modelName)
        if md.coSimulation is not None:
            names.add(md.coSimulation.modelIdentifier)
    return names


def _valid_prefixes(components, corners):
    sel = ", ".join(f"{p}." for p in _SELECTORS + tuple(sorted(components)))
    grp = ", ".join(f"{g}." for g in CORNER_GROUPS)
    if corners:
        return f"valid prefixes: {sel}, {grp} (corner and axle prefixes in any case)"
    return f"valid prefixes: {sel} (the corner and axle prefixes {grp} only on the full-car commands)"


def _split_key(key, origin, components, corners):
    """'FL.nu' -> ('FL', None, 'nu'); 'vehicle.m' -> (None, 'vehicle', 'm'); unknown prefixes refused."""
    parts = [p.strip() for p in key.split(".")]
    name = parts[-1]
    if not name or any(not p for p in parts):
        raise CliError(f"{origin}: expected NAME=VALUE or PREFIX.NAME=VALUE; {_valid_prefixes(components, corners)}")
    group = selector = None
    for p in parts[:-1]:
        if p.lower() in _GROUP_OF:
            if group is not None:
                raise CliError(f"{origin}: two corner/axle prefixes ({group}., {p}.)")
            group = _GROUP_OF[p.lower()]
        elif p in _SELECTORS or p in components:
            selector = "damper" if p in components else p
        else:
            raise CliError(f"{origin}: unknown prefix {p!r}; {_valid_prefixes(components, corners)}")
    if group is not None and not corners:
        raise CliError(f"{origin}: per-corner/axle parameters ({group}.) only apply to the full-car commands "
                       "(fullcar, kpi, vehicle-figures)")
    return group, selector, name


def resolve(args, fmu: str, vehicle_cls=None, corners: bool = False) -> Settings:
    """Settings from ``args.preset`` then ``args.set`` (later wins), every value checked: FMU
    parameters against the modelDescription (type, declared range), vehicle parameters against
    their declared ranges (:mod:`quartercar.vehicle_params`)."""
    table = parameter_table(fmu) if fmu != "python" else _python_table()
    components = _model_names(fmu)
    vfields = _vehicle_fields(vehicle_cls) if vehicle_cls is not None else {}
    items = []
    if getattr(args, "preset", None):
        from . import axle_presets
        if axle_presets.is_axle_spec(args.preset):  # front=car_front,rear=car_rear (axle_presets.py)
            items += axle_presets.items(args.preset, corners, _raise, _items_from_preset)
        else:
            items += _items_from_preset(args.preset)
    for it in getattr(args, "set", None) or []:
        k, eq, v = it.partition("=")
        if not eq or not k.strip():
            raise CliError(f"--set {it}: expected KEY=VALUE (e.g. --set nu=1.2)")
        items.append((k.strip(), v.strip(), None, "--set"))
    st = Settings()
    for key, value, unit, source in items:
        origin = f"{source} {key}={value}"
        group, selector, name = _split_key(key, origin, components, corners)
        if selector == "vehicle" or (selector is None and name not in table and name in vfields):
            if group is not None:
                raise CliError(f"{origin}: corner/axle prefixes apply to damper parameters; the vehicle's "
                               "per-axle parameters have their own names (m_uf, k_sf, ...)")
            if name not in vfields:
                raise CliError(f"{origin}: unknown vehicle parameter {name!r}; known: {', '.join(vfields) or 'none'}")
            st.vehicle[name] = _vehicle_value(name, vfields[name], value, origin)
            st.origin[("vehicle", name)] = origin
            continue
        if name not in table:
            known = ", ".join(table)
            extra = f"; vehicle parameters: {', '.join(vfields)}" if vfields else ""
            raise CliError(f"{origin}: unknown parameter {name!r}; FMU parameters: {known}{extra}")
        info = table[name]
        if unit and info.unit and unit != info.unit:
            raise CliError(f"{origin}: unit {unit!r} but the FMU declares {name} in {info.unit!r}")
        try:
            val = parse_value(info, value, source)
        except ValueError as e:
            raise CliError(str(e)) from None
        if group is not None:
            st.corners.setdefault(group, {})[name] = val
            st.origin[(group, name)] = origin
        else:
            st.damper[name] = val
            st.source[name] = source
            st.origin[name] = origin
    if vehicle_cls is not None:
        check_vehicle(vehicle_cls, st)
    return st


def check_vehicle(vehicle_cls, st: Settings):
    """The vehicle parameters (the model's defaults with the settings) against their declared ranges."""
    from .vehicle_params import table, violations
    values = {f.name: f.default for f in dataclasses.fields(vehicle_cls)}
    values.update(st.vehicle)
    bad = violations(vehicle_cls.__name__, values)
    if not bad:
        return
    name, _, msg = bad[0]
    if ("vehicle", name) in st.origin:
        raise CliError(f"{st.origin[('vehicle', name)]}: {msg}")
    refs = [st.origin[("vehicle", r)] for r in table(vehicle_cls.__name__)[name].refs() if ("vehicle", r) in st.origin]
    raise CliError(f"{', '.join(refs) or 'the defaults'}: {msg}")


def _python_table():
    """Parameter table for the development stand-in (fmu='python'): DamperParams' fields."""
    from .damper_ref import DamperParams
    from .fmu_params import ParamInfo
    out = {}
    for f in dataclasses.fields(DamperParams):
        typ = {bool: "Boolean", int: "Integer"}.get(type(f.default), "Real")
        out[f.name] = ParamInfo(f.name, typ, f.default, None, None, None, "")
    return out


def parse_case(spec: str, settings: Settings, fmu: str):
    """'conv:n=2' / 'mod:n=2,nu=1.0,reliefSplit=true' -> (name, {damper parameter: value}).

    Refused: an unknown kind; a key given twice with different values; ``relief`` contradicting
    the kind (conv = relief false, mod = relief true), also from --set/--preset; ``reliefSplit=true``
    in a conventional case. The spec's own keys are recorded in ``settings.origin`` under
    ``(spec, name)`` for messages about them."""
    table = parameter_table(fmu) if fmu != "python" else _python_table()
    kind, _, rest = spec.partition(":")
    kind = kind.strip()
    if kind in ("conv", "conventional"):
        relief = False
    elif kind in ("mod", "modified"):
        relief = True
    else:
        raise CliError(f"case {spec!r}: kind must be conv or mod (e.g. conv:n=2, mod:n=2,nu=1.0), got {kind!r}")
    own = {}
    for part in filter(None, (p.strip() for p in rest.split(","))):
        k, eq, v = part.partition("=")
        k = k.strip()
        if not eq:
            raise CliError(f"case {spec!r}: {part!r} is not KEY=VALUE")
        if k not in table:
            raise CliError(f"case {spec!r}: unknown damper parameter {k!r}; FMU parameters: {', '.join(table)}")
        try:
            val = parse_value(table[k], v.strip(), f"case {spec!r}:")
        except ValueError as e:
            raise CliError(str(e)) from None
        if k in own and own[k] != val:
            raise CliError(f"case {spec!r}: {k} given twice ({own[k]} and {val})")
        own[k] = val
        settings.origin[(spec, k)] = f"case {spec!r}: {k}={v.strip()}"
    if "relief" in own and own["relief"] != relief:
        raise CliError(f"case {spec!r} is contradictory: {kind!r} means relief={str(relief).lower()}, "
                       f"but the case sets relief={str(own['relief']).lower()}")
    if "relief" in settings.damper and settings.damper["relief"] != relief:
        raise CliError(f"case {spec!r} contradicts {settings.source.get('relief', '--set')} "
                       f"relief={str(settings.damper['relief']).lower()}")
    if not relief and own.get("reliefSplit"):
        raise CliError(f"case {spec!r} is contradictory: reliefSplit applies to the relief valves, which a "
                       "conventional damper does not have")
    kw = dict(settings.damper)
    kw.update(own)
    kw["relief"] = relief
    name = spec.replace(":", "_").replace(",", "_").replace("=", "")
    return name, kw


def reject_with(args, flag: str, others: dict):
    """Refuse options that ``flag`` makes meaningless: others = {dest: option string}."""
    given = [opt for dest, opt in others.items() if getattr(args, dest, None) is not None]
    if given:
        raise CliError(f"{', '.join(given)} cannot be used with {flag}")


# --------------------------------------------------------------------------- checks before any run
def check_dampers(fmu, checks, st: Settings, derived: dict | None = None):
    """Configure the FMU once with every parameter set the run will use, before any simulation.

    ``checks``: [(params, case spec or None, the corner/axle groups that apply, general to specific)]; ``derived``: {damper parameter:
    text} for values the rig computes from other parameters (the full car's per-corner ``k``,
    ``m``). A refusal becomes one line naming the CLI's own parameter (where it was set) and the
    FMU's message."""
    if fmu == "python":
        return
    from .fmu_master import FmuDamper, FmuParameterError
    damper = None
    seen = set()
    try:
        for params, spec, groups in checks:
            if params in seen:
                continue
            seen.add(params)
            try:
                if damper is None:
                    damper = FmuDamper(fmu, params, instance_name="input_check")
                else:
                    damper.configure(params)
            except FmuParameterError as e:
                raise CliError(_refusal(e, st, spec, groups or (), derived or {})) from None
            except CliError:
                raise
            except Exception as e:  # noqa: BLE001 - an archive that cannot be loaded on this machine
                raise CliError(f"--fmu {fmu}: the FMU cannot be loaded ({type(e).__name__}: {e})") from None
    finally:
        if damper is not None:
            try:
                damper.close()
            except Exception:  # noqa: BLE001 - an instance in the error state
                pass


def _refusal(e, st, spec, groups, derived):
    text = "; ".join(e.messages) or str(e)
    named = re.findall(r"\bparameter (\w+)", text)
    mentioned = [w for w in dict.fromkeys(re.findall(r"\b\w+\b", text))]
    order = list(dict.fromkeys(named + mentioned))
    where = []
    for name in order:
        for key in [(g, name) for g in reversed(groups)] + [(spec, name), name]:  # as they take precedence
            if key in st.origin:
                where.append(st.origin[key])
                break
        else:
            if name in derived:
                where.append(derived[name])
        if where and name in named:
            break
    src = ", ".join(dict.fromkeys(where)) or (f"case {spec!r}" if spec else "the damper parameters")
    return f"{src}: the FMU refuses it: {text}"


#: bound on the explicit integrator's steps estimated from the stiffest mode (checked before a run)
MAX_EXPLICIT_STEPS = 200_000


def highest_frequency(model_name, values: dict, k_gas) -> float:
    """The largest undamped natural circular frequency [rad/s] of the vehicle model with the
    dampers' linearised gas springs ``k_gas`` (one per corner; N/m)."""
    import numpy as np
    if model_name == "SDOF":
        return math.sqrt((values["k"] + k_gas[0]) / values["m"])
    if model_name == "QuarterCar":
        ks = values["k_s"] + k_gas[0]
        M = np.diag([values["m_s"], values["m_u"]])
        K = np.array([[ks, -ks], [-ks, ks + values["k_t"]]])
    else:
        from .vehicle import FullCar, VehicleEquations
        eq = VehicleEquations(FullCar(**values))
        nq = eq.nq
        K = np.empty((nq, nq))
        d = 1e-6
        for j in range(nq):
            y = np.zeros(2 * nq)
            y[j] = d
            s, _ = eq.rel(y)
            acc = eq.deriv(y, s, [kg * sj for kg, sj in zip(k_gas, s)], [0.0] * eq.nc)[nq:]
            K[:, j] = -acc / d
        M = np.eye(nq)
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return float(math.sqrt(max(float(w2.max()), 0.0)))


def check_stiffness(model_name, st: Settings, values: dict, params_list, t_span: float, span_opt: str):
    """Refuse parameters whose stiffest mode would need more than :data:`MAX_EXPLICIT_STEPS` explicit
    steps over ``t_span`` (h <= 3.3/omega_max): such a run would not finish in a reasonable time."""
    k_gas = [p.gamma * p.p0 * p.A_R ** 2 / p.V0 for p in params_list]
    w = highest_frequency(model_name, values, k_gas)
    n = t_span * w / 3.3
    if n <= MAX_EXPLICIT_STEPS:
        return
    mine = [st.origin[("vehicle", k)] for k in values if ("vehicle", k) in st.origin]
    gas = [st.origin[k] for k in ("gamma", "p0", "A_R", "V0") if k in st.origin]
    src = ", ".join(mine + gas) or "the parameters"
    raise CliError(f"{src}: the stiffest mode of the {model_name} model ({w / (2 * math.pi):.3g} Hz, masses, "
                   f"springs, tyres and the dampers' gas springs) needs at least {n:.2g} explicit steps over "
                   f"{t_span:g} s ({span_opt}), more than the {MAX_EXPLICIT_STEPS} allowed; use larger masses or "
                   "smaller stiffnesses")
