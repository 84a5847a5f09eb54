"""Declared ranges of the vehicle models' parameters: one table per model, the one source of truth.

The FMU declares its parameters' ranges in its modelDescription; the vehicle models (the quarter
car and the single-DOF system of :mod:`quartercar.model`, the full/half car of
:mod:`quartercar.vehicle`) declare theirs here. Every check uses these tables (the CLI before any
simulation, :class:`~quartercar.vehicle.FullCar` when it is built) and so does every list of them
(the CLI's ``--help``). Masses, inertias and stiffnesses are > 0, anti-roll bars >= 0, every
number finite; the full car's geometry is consistent: the centre of gravity between the axles
(``a, b > 0``), positive tracks, the driver's seat over the body (``-b <= seat_x <= a``,
``|seat_y| <= track_f/2``). A bound may name another parameter of the same model (``a``, ``-b``,
``track_f/2``); it is evaluated with that parameter's value.

A refusal reads like the FMU's own (name, value, allowed range, unit)::

    vehicle parameter I_y = -2520 is outside its allowed range (0, inf) (unit kg m2: pitch inertia)
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Range:
    """Allowed values of one parameter: ``lo``/``hi`` are numbers or expressions naming another
    parameter (``"a"``, ``"-b"``, ``"track_f/2"``); ``*_open`` excludes the bound itself."""

    unit: str
    what: str
    lo: float | str = -math.inf
    hi: float | str = math.inf
    lo_open: bool = False
    hi_open: bool = False
    kind: str = "Real"  # or "Boolean"

    def text(self) -> str:
        """'(0, inf)', '[-b, a]' (the bounds as declared)."""
        if self.kind == "Boolean":
            return "true or false"
        return (("(" if self.lo_open else "[") + _fmt(self.lo) + ", " + _fmt(self.hi)
                + (")" if self.hi_open else "]"))

    def bounds(self, values: dict) -> tuple[float, float]:
        return _eval(self.lo, values), _eval(self.hi, values)

    def refs(self) -> list[str]:
        """Other parameters the bounds name."""
        return [_ref(b) for b in (self.lo, self.hi) if isinstance(b, str)]


def _fmt(b) -> str:
    if isinstance(b, str):
        return b
    if b == math.inf:
        return "inf"
    if b == -math.inf:
        return "-inf"
    return f"{b:g}"


def _ref(expr: str) -> str:
    return expr.lstrip("-").split("/")[0]


def _eval(b, values: dict) -> float:
    if not isinstance(b, str):
        return float(b)
    sign = -1.0 if b.startswith("-") else 1.0
    name, _, div = b.lstrip("-").partition("/")
    return sign * float(values[name]) / (float(div) if div else 1.0)


_POS = dict(lo=0.0, lo_open=True, hi_open=True)
_NONNEG = dict(lo=0.0, hi_open=True)
_BOOL = dict(kind="Boolean")

#: {model class name: {parameter: Range}}; the keys are the dataclass fields of each model
#: (tests/python/test_cli_input.py checks that they agree).
TABLES: dict[str, dict[str, Range]] = {
    "QuarterCar": {
        "m_s": Range("kg", "sprung mass", **_POS),
        "m_u": Range("kg", "unsprung mass", **_POS),
        "k_s": Range("N/m", "suspension spring rate", **_POS),
        "k_t": Range("N/m", "tyre stiffness", **_POS),
    },
    "SDOF": {
        "m": Range("kg", "mass", **_POS),
        "k": Range("N/m", "spring rate", **_POS),
    },
    "FullCar": {
        "m_s": Range("kg", "sprung mass", **_POS),
        "I_x": Range("kg m2", "roll inertia", **_POS),
        "I_y": Range("kg m2", "pitch inertia", **_POS),
        "a": Range("m", "CG to front axle", **_POS),
        "b": Range("m", "CG to rear axle", **_POS),
        "track_f": Range("m", "front track width", **_POS),
        "track_r": Range("m", "rear track width", **_POS),
        "m_uf": Range("kg", "unsprung mass per front corner", **_POS),
        "m_ur": Range("kg", "unsprung mass per rear corner", **_POS),
        "k_sf": Range("N/m", "front suspension spring rate", **_POS),
        "k_sr": Range("N/m", "rear suspension spring rate", **_POS),
        "k_tf": Range("N/m", "front tyre stiffness", **_POS),
        "k_tr": Range("N/m", "rear tyre stiffness", **_POS),
        "k_arb_f": Range("N/m", "front anti-roll bar rate", **_NONNEG),
        "k_arb_r": Range("N/m", "rear anti-roll bar rate", **_NONNEG),
        "seat_x": Range("m", "driver's seat forward of the CG (over the body)", lo="-b", hi="a"),
        "seat_y": Range("m", "driver's seat left of the centre line (over the body)", lo="-track_f/2",
                        hi="track_f/2"),
        "lift_off": Range("", "tyre cannot pull (wheel lift-off)", **_BOOL),
        "half": Range("", "half car (pitch plane)", **_BOOL),
    },
}


class VehicleParameterError(ValueError):
    """A vehicle parameter outside its declared range: ``name``, ``value`` and the message."""

    def __init__(self, name: str, value, message: str):
        super().__init__(message)
        self.name = name
        self.value = value


def table(model) -> dict[str, Range]:
    """The table of a model class, instance or class name."""
    key = model if isinstance(model, str) else (model.__name__ if isinstance(model, type) else type(model).__name__)
    return TABLES[key]


def _num(x) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    return f"{x:g}" if isinstance(x, float) else str(x)


def message(name: str, value, r: Range, values: dict) -> str:
    """The refusal of ``name = value``, worded like the FMU's parameter errors."""
    rng = r.text()
    if r.refs():
        lo, hi = r.bounds(values)
        rng += " = " + (("(" if r.lo_open else "[") + _fmt(lo) + ", " + _fmt(hi) + (")" if r.hi_open else "]"))
    unit = f"unit {r.unit}: " if r.unit else ""
    return f"vehicle parameter {name} = {_num(value)} is outside its allowed range {rng} ({unit}{r.what})"


def violations(model, values: dict):
    """[(name, value, message), ...] of every parameter of ``values`` (a complete set: the model's
    defaults with the overrides) outside its range, in table order."""
    out = []
    for name, r in table(model).items():
        if name not in values:
            continue
        v = values[name]
        if r.kind == "Boolean":
            if not isinstance(v, bool):
                out.append((name, v, f"vehicle parameter {name} = {v!r} is not a Boolean (true or false) ({r.what})"))
            continue
        try:
            x = float(v)
        except (TypeError, ValueError):
            out.append((name, v, f"vehicle parameter {name} = {v!r} is not a number ({r.what})"))
            continue
        if not math.isfinite(x):
            out.append((name, v, message(name, v, r, values).replace("is outside its allowed range",
                                                                    "is not a finite number; allowed range")))
            continue
        try:
            lo, hi = r.bounds(values)
        except (KeyError, TypeError, ValueError):
            continue  # a bound's own parameter is refused by its own entry
        if (x < lo or (r.lo_open and x == lo)) or (x > hi or (r.hi_open and x == hi)):
            out.append((name, v, message(name, v, r, values)))
    return out


def check(model, values: dict):
    """Raise :class:`VehicleParameterError` for the first parameter outside its range."""
    bad = violations(model, values)
    if bad:
        name, v, msg = bad[0]
        raise VehicleParameterError(name, v, msg)


def describe(model, defaults: dict | None = None) -> str:
    """The table as text lines (the CLI's --help): name, what, unit, default, allowed range."""
    lines = []
    for name, r in table(model).items():
        d = "" if defaults is None or name not in defaults else f", default {_num(defaults[name])}"
        unit = f" [{r.unit}]" if r.unit else ""
        lines.append(f"  {name:<9} {r.what}{unit}{d}; allowed {r.text()}")
    return "\n".join(lines)
