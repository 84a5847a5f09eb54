"""Parsing shared by the CLI's subcommands: --set, --preset, case specs, the FMU path.

Names and types of damper parameters come from the FMU's modelDescription
(:func:`quartercar.fmu_params.parameter_table`); vehicle parameters from the vehicle dataclass of
the subcommand (QuarterCar, SDOF, FullCar). A bare ``NAME`` is a damper parameter if the FMU has
it, else a vehicle parameter; ``damper.NAME`` / ``vehicle.NAME`` force one (the SDOF's ``m`` and
``k`` share names with the FMU's eq.-15 parameters); on the full-car commands ``FL.NAME``,
``front.NAME``, ``R.NAME``... set one corner or axle.
Precedence: FMU defaults < --preset < --set < the case spec (``conv:n=4``), with contradictions
(a case kind against an explicit ``relief``, a key given twice with different values) refused.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from .fmu_params import parameter_table, parse_value

CORNER_GROUPS = ("front", "rear", "F", "R", "FL", "FR", "RL", "RR")


class CliError(SystemExit):
    """A usage error: exits with status 2 and the message on stderr."""

    def __init__(self, msg):
        import sys
        print(f"error: {msg}", file=sys.stderr)
        super().__init__(2)
        self.msg = msg

    def __str__(self):
        return self.msg


def fmu_path(args) -> str:
    from .locate import FmuNotFound, find_fmu
    try:
        return find_fmu(getattr(args, "fmu", None))
    except FmuNotFound as e:
        raise CliError(str(e)) from None


def _vehicle_fields(vehicle_cls):
    out = {}
    for f in dataclasses.fields(vehicle_cls):
        default = f.default
        out[f.name] = type(default) if default is not dataclasses.MISSING else float
    return out


def _vehicle_value(name, typ, value, source):
    if typ is bool:
        t = str(value).strip().lower()
        if t in ("true", "1", "yes", "on"):
            return True
        if t in ("false", "0", "no", "off"):
            return False
        raise CliError(f"{source} {name}={value}: {name} is a Boolean (true/false)")
    try:
        x = float(value)
    except ValueError:
        raise CliError(f"{source} {name}={value}: {name} is a number") from None
    return x


@dataclass
class Settings:
    damper: dict = field(default_factory=dict)
    vehicle: dict = field(default_factory=dict)
    corners: dict = field(default_factory=dict)  # group -> {name: value}
    source: dict = field(default_factory=dict)  # damper name -> where it was set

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


def resolve(args, fmu: str, vehicle_cls=None, corners: bool = False) -> Settings:
    """Settings from ``args.preset`` then ``args.set`` (later wins)."""
    table = parameter_table(fmu) if fmu != "python" else _python_table()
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
        if not eq:
            raise CliError(f"--set {it}: expected KEY=VALUE")
        items.append((k.strip(), v.strip(), None, "--set"))
    st = Settings()
    aliases = {g.lower(): g for g in CORNER_GROUPS if len(g) == 2}
    for key, value, unit, source in items:
        group, _, name = key.rpartition(".")
        group = aliases.get(group, group)
        if group in ("", "damper", "vehicle") or group in CORNER_GROUPS:
            pass
        else:
            # an SSP-style component prefix ("damper", "HydraulicDamper", "fl.damper"): take the last part
            head, _, g2 = group.rpartition(".")
            group = g2 if g2 in CORNER_GROUPS else ("" if name in table or name in vfields else group)
        if group in CORNER_GROUPS and not corners:
            raise CliError(f"{source} {key}: per-corner/axle parameters only apply to the full-car commands")
        if group == "vehicle" or (group == "" and name not in table and name in vfields):
            if name not in vfields:
                raise CliError(f"{source} {key}: unknown vehicle parameter; known: {', '.join(vfields) or 'none'}")
            st.vehicle[name] = _vehicle_value(name, vfields[name], value, source)
            continue
        if name not in table:
            known = ", ".join(table)
            extra = f"; vehicle parameters: {', '.join(vfields)}" if vfields else ""
            raise CliError(f"{source} {key}: unknown parameter {name!r}; FMU parameters: {known}{extra}")
        info = table[name]
        if unit and info.unit and unit != info.unit:
            raise CliError(f"{source} {key}: unit {unit!r} but the FMU declares {name} in {info.unit!r}")
        try:
            val = parse_value(info, value, source)
        except ValueError as e:
            raise CliError(str(e)) from None
        if group in CORNER_GROUPS:
            st.corners.setdefault(group, {})[name] = val
        else:
            st.damper[name] = val
            st.source[name] = source
    return st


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
    in a conventional case."""
    table = parameter_table(fmu) if fmu != "python" else _python_table()
    kind, _, rest = spec.partition(":")
    kind = kind.strip()
    if kind in ("conv", "conventional"):
        relief = False
    elif kind in ("mod", "modified"):
        relief = True
    else:
        raise CliError(f"case {spec!r}: kind must be conv or mod, got {kind!r}")
    own = {}
    for part in filter(None, (p.strip() for p in rest.split(","))):
        k, eq, v = part.partition("=")
        k = k.strip()
        if not eq:
            raise CliError(f"case {spec!r}: {part!r} is not KEY=VALUE")
        if k not in table:
            raise CliError(f"case {spec!r}: unknown damper parameter {k!r}; FMU parameters: {', '.join(table)}")
        try:
            val = parse_value(table[k], v, f"case {spec!r}:")
        except ValueError as e:
            raise CliError(str(e)) from None
        if k in own and own[k] != val:
            raise CliError(f"case {spec!r}: {k} given twice ({own[k]} and {val})")
        own[k] = val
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
