"""Semi-active damper control: skyhook, groundhook and their hybrid, through the FMU's ``u_orifice``.

The damper FMU's control input ``u_orifice`` (value reference 3, in [0.05, 2], start 1; docs/model.md
D18) multiplies the piston orifice area; it is held over a communication step. A controller here
sets it at every corner from that corner's measured signals: the body's absolute vertical velocity
at the corner ``v_body``, the wheel's ``v_wheel`` and the relative velocity ``v_rel = v_body -
v_wheel`` (the FMU's input).

**The law (continuous skyhook / groundhook / hybrid).** The wanted damper force (the FMU's sign:
``f > 0`` resists extension and acts on the body as ``-f``) is

    F* = c_sky * v_body - c_ground * v_wheel

(skyhook: ``c_ground = 0``, a damper to the sky on the body; groundhook: ``c_sky = 0``, one to the
ground on the wheel; hybrid: both). A passive damper can give it only when ``F* * v_rel > 0`` (its
force has the sign of ``v_rel``); then ``u`` is chosen so that the closed-valve damping force equals
``|F*|`` (:meth:`OrificeMap.u_for_force`), clipped to ``[u_min, u_max]``; otherwise the softest
``u_max``. The continuous version, not on/off: with the FMU's range the hard end ``u = 0.05`` is 400
times the orifice term of ``u = 1``, so an on/off law (``u_min`` whenever ``v_body * v_rel > 0``)
would lock the suspension whenever it switches on; the continuous law asks for the skyhook force
and only saturates at ``u_min``.

**The force-u relation** (docs/model.md, section "Control input u_orifice"; valves closed): in
direction ``d`` (rebound ``v_rel > 0``, compression ``v_rel < 0``) the damping force is

    f_damp = k_d(u) * v_rel|v_rel| + c_ls,d * v_rel,
    k_d(u) = alpha_d(u) * c_d(u) = A_P * c_d(1) / u^2 + lambda_d(1) * A_R * c_d(1)

with ``c_d(1) = rho/(2 n^2 C_d1^2) (A_P/(a1 s1,d))^2`` and ``lambda_d(1) = (C_d1/C_d2)^2 (n a1
s1,d/(a2 s2,d))^2 (A_R/A_P)^2``. The laminar bleed ``c_ls,d`` (D16) does not depend on ``u``; the
gas force, the friction and an open relief valve are not modelled by the map (the law aims at the
closed-valve damping force).

**Timing.** The controller samples at a fixed period (default :data:`DEFAULT_PERIOD`, 1 kHz) with
a zero-order hold: the master's steps end on the ticks, ``u`` is set between steps; period 0 samples
after every accepted step of the master instead (the sample times then follow the error control).

``Control`` is a frozen dataclass (hashable, picklable: it travels in a
:class:`~quartercar.vehicle_study.VehicleCase` to Dask workers).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

#: the FMU's declared range of u_orifice (docs/interface.md)
U_LO, U_HI = 0.05, 2.0
#: default sample period of the controller [s] (1 kHz)
DEFAULT_PERIOD = 1e-3
#: default gains [N*s/m] (docs/vehicle.md: the gain scan of the semi-active study)
DEFAULT_SKY_GAIN = 2000.0
DEFAULT_GROUND_GAIN = 1000.0
#: laws: passive = no controller (u_orifice stays at its start value 1)
LAWS = ("passive", "skyhook", "groundhook", "hybrid")


@dataclass(frozen=True)
class Control:
    """A semi-active law with its gains [N*s/m], u limits and sample period [s] (0: every step)."""

    law: str = "passive"
    sky_gain: float = 0.0
    ground_gain: float = 0.0
    u_min: float = 0.3
    u_max: float = 2.0
    period: float = DEFAULT_PERIOD

    def __post_init__(self):
        if self.law not in LAWS:
            raise ValueError(f"control law {self.law!r}: one of {', '.join(LAWS)}")
        if not (U_LO <= self.u_min <= self.u_max <= U_HI):
            raise ValueError(f"u_min {self.u_min:g}, u_max {self.u_max:g}: need {U_LO:g} <= u_min <= u_max <= {U_HI:g}")
        if not (self.sky_gain >= 0 and self.ground_gain >= 0 and self.period >= 0):
            raise ValueError("gains and period must be >= 0")

    @property
    def active(self) -> bool:
        return self.law != "passive"

    @property
    def gains(self):
        """(c_sky, c_ground) of the law (the other gain is 0 for skyhook and groundhook)."""
        if self.law == "skyhook":
            return self.sky_gain, 0.0
        if self.law == "groundhook":
            return 0.0, self.ground_gain
        if self.law == "hybrid":
            return self.sky_gain, self.ground_gain
        return 0.0, 0.0

    def wanted_force(self, v_body: float, v_wheel: float) -> float:
        cs, cg = self.gains
        return cs * v_body - cg * v_wheel

    @property
    def tag(self) -> str:
        """A short name for case names: law, gains [N*s/m], u limits, and the period if not 1 ms
        ("skyhook2000_u0.3-2", "hybrid2000-1000_u0.05-2_every_step"); "" when passive."""
        if not self.active:
            return ""
        cs, cg = self.gains
        g = {"skyhook": f"{cs:g}", "groundhook": f"{cg:g}", "hybrid": f"{cs:g}-{cg:g}"}[self.law]
        per = "" if self.period == DEFAULT_PERIOD else (f"_T{self.period * 1e3:g}ms" if self.period > 0 else "_every_step")
        return f"{self.law}{g}_u{self.u_min:g}-{self.u_max:g}{per}"

    @property
    def label(self) -> str:
        if not self.active:
            return "passive"
        cs, cg = self.gains
        g = {"skyhook": f"c_sky={cs:g}", "groundhook": f"c_ground={cg:g}",
             "hybrid": f"c_sky={cs:g},c_ground={cg:g}"}[self.law]
        per = f"{self.period * 1e3:g} ms" if self.period > 0 else "every step"
        return f"{self.law} {g} N*s/m, u in [{self.u_min:g}, {self.u_max:g}], {per}"


def _get(p, name, default):
    g = getattr(p, "get", None)
    if g is not None:
        return g(name, default)
    return getattr(p, name, default)


class OrificeMap:
    """The closed-valve damping force as a function of u for one damper's parameters (module docstring)."""

    def __init__(self, p):
        rho, cd1, cd2 = p.rho, p.Cd1, p.Cd2
        ap, ar, a1, a2, n = p.A_P, p.A_R, p.a1, p.a2, p.n
        self.dirs = {}
        for d, sign in (("rebound", 1), ("compression", -1)):
            s1 = float(_get(p, f"a1_scale_{d}", 1.0))
            s2 = float(_get(p, f"a2_scale_{d}", 1.0))
            c1 = rho / (2 * n * n * cd1 * cd1) * (ap / (a1 * s1)) ** 2
            lam1 = (cd1 / cd2) ** 2 * (n * a1 * s1 / (a2 * s2)) ** 2 * (ar / ap) ** 2
            c_ls = float(_get(p, f"c_ls_{d}", 0.0))
            # k(u) = kp / u^2 + kr
            self.dirs[sign] = (ap * c1, lam1 * ar * c1, c_ls)

    def force(self, v_rel: float, u: float) -> float:
        """Closed-valve f_damp at v_rel and u."""
        if v_rel == 0:
            return 0.0
        kp, kr, c_ls = self.dirs[1 if v_rel > 0 else -1]
        return (kp / (u * u) + kr) * v_rel * abs(v_rel) + c_ls * v_rel

    def u_for_force(self, f_wanted: float, v_rel: float, u_min: float, u_max: float) -> float:
        """The u in [u_min, u_max] whose closed-valve force at v_rel is nearest f_wanted: u_max when the
        damper cannot push that way (f_wanted * v_rel <= 0) or when even u_max gives more, u_min when
        even u_min gives less."""
        if not (f_wanted * v_rel > 0):
            return u_max
        kp, kr, c_ls = self.dirs[1 if v_rel > 0 else -1]
        q = v_rel * v_rel
        k_needed = (abs(f_wanted) - c_ls * abs(v_rel)) / q
        if k_needed <= kp / (u_max * u_max) + kr:
            return u_max
        if k_needed >= kp / (u_min * u_min) + kr:
            return u_min
        return min(u_max, max(u_min, math.sqrt(kp / (k_needed - kr))))


class Controller:
    """A :class:`Control` applied to the corners of a car: ``u(v_body, v_wheel)`` lists per corner."""

    def __init__(self, control: Control, params):
        self.control = control
        self.maps = [OrificeMap(p) for p in params]

    def u(self, v_body, v_wheel):
        c = self.control
        out = []
        for j, m in enumerate(self.maps):
            vb, vw = v_body[j], v_wheel[j]
            out.append(m.u_for_force(c.wanted_force(vb, vw), vb - vw, c.u_min, c.u_max))
        return out
