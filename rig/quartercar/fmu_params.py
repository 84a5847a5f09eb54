"""FMU parameters from the FMU's own modelDescription (no second copy of the parameter table).

:class:`FmuParams` is the rig's :class:`~quartercar.damper_ref.DamperParams` plus ``extra``: FMU
parameters the Python dataclass does not list; :meth:`as_dict` gives every
value that :class:`~quartercar.fmu_master.FmuDamper` sets on the FMU.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from .damper_ref import DamperParams

_DP_FIELDS = {f.name for f in fields(DamperParams)}


@dataclass(frozen=True)
class FmuParams(DamperParams):
    extra: tuple = ()  # ((name, value), ...) of FMU parameters that DamperParams lacks

    @classmethod
    def make(cls, **kw) -> "FmuParams":
        base = {k: v for k, v in kw.items() if k in _DP_FIELDS}
        extra = tuple(sorted((k, v) for k, v in kw.items() if k not in _DP_FIELDS))
        return cls(**base, extra=extra)

    def as_dict(self) -> dict:
        d = {f: getattr(self, f) for f in _DP_FIELDS}
        d.update(dict(self.extra))
        return d

    def get(self, name, default=None):
        if name in _DP_FIELDS:
            return getattr(self, name)
        return dict(self.extra).get(name, default)

    def updated(self, **kw) -> "FmuParams":
        d = self.as_dict()
        d.update(kw)
        return FmuParams.make(**d)


def to_fmu_params(p) -> FmuParams:
    if isinstance(p, FmuParams):
        return p
    return FmuParams.make(**{f: getattr(p, f) for f in _DP_FIELDS})


# --------------------------------------------------------------------------- the FMU's parameter table
@dataclass(frozen=True)
class ParamInfo:
    name: str
    type: str  # Real, Integer, Boolean
    start: object
    min: float | None
    max: float | None
    unit: str | None
    description: str


_TABLES: dict = {}

# FMI 3.0 type names in the FMI 2.0 terms the rig uses (the FMU's Float64 variables are its
# FMI 2.0 Reals, Int32 its Integers).
_FMI3_TYPES = {"Float64": "Real", "Int32": "Integer"}


def fmi2_type_name(t: str) -> str:
    """'Real', 'Integer', 'Boolean' for a variable type of either standard."""
    return _FMI3_TYPES.get(t, t)


def parameter_table(fmu_path: str) -> dict:
    """{name: ParamInfo} of the FMU's tunable/fixed parameters (causality 'parameter'), read from
    its modelDescription.xml (FMI 2.0 or 3.0; types in FMI 2.0 terms)."""
    import os
    key = os.path.abspath(fmu_path)
    if key not in _TABLES:
        from fmpy import read_model_description
        md = read_model_description(key)
        tab = {}
        for v in md.modelVariables:
            if v.causality != "parameter":
                continue

            def num(x):
                return None if x is None else float(x)
            unit = v.unit or (v.declaredType.unit if getattr(v, "declaredType", None) is not None else None)
            tab[v.name] = ParamInfo(v.name, fmi2_type_name(v.type), v.start, num(getattr(v, "min", None)),
                                    num(getattr(v, "max", None)), unit, v.description or "")
        _TABLES[key] = tab
    return _TABLES[key]


_TRUE = ("true", "1", "yes", "on")
_FALSE = ("false", "0", "no", "off")


def declared_range(info: ParamInfo) -> str:
    """'[0, inf] (unit m2)': the modelDescription's min/max and unit of a parameter."""
    def b(x, inf):
        return inf if x is None else f"{x:g}"
    unit = f" (unit {info.unit})" if info.unit else ""
    return f"[{b(info.min, '-inf')}, {b(info.max, 'inf')}]{unit}"


def parse_value(info: ParamInfo, value, source: str = "--set"):
    """Convert a text (or an already typed value) to the parameter's type; check its declared range.
    A refusal (ValueError) names the source, the parameter, the value and the declared range."""
    name = info.name
    where = f"{source} {name}={value}"
    if info.type == "Boolean":
        if isinstance(value, bool):
            return value
        t = str(value).strip().lower()
        if t in _TRUE:
            return True
        if t in _FALSE:
            return False
        raise ValueError(f"{where}: {name} is a Boolean (true/false)")
    if info.type == "Integer":
        try:
            if isinstance(value, float) and not value.is_integer():
                raise ValueError
            x = int(str(value).strip()) if not isinstance(value, (int, float)) else int(value)
        except ValueError:
            raise ValueError(f"{where}: {name} is an Integer; the FMU declares {name} in {declared_range(info)}") from None
    elif info.type == "Real":
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: {name} is a Real; the FMU declares {name} in {declared_range(info)}") from None
        if not math.isfinite(x):
            raise ValueError(f"{where}: {name} = {value} is not a finite number; the FMU declares {name} in "
                             f"{declared_range(info)}")
    else:
        raise ValueError(f"{source} {name}: parameters of type {info.type} are not supported")
    if (info.min is not None and x < info.min) or (info.max is not None and x > info.max):
        raise ValueError(f"{where}: {name} = {value} is outside the FMU's declared range {declared_range(info)}")
    return x
