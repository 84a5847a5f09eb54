"""Independent Python implementation of the damper formulas (paper eqs. 3-15, docs/model.md D1-D8).

Both relief forms of docs/model.md D7: ``reliefSplit = True`` (the FMU's default) caps only the
piston pressure p12 while the foot orifice keeps eq. (4), so an open valve gives
``f_damp = A_P*(p12)_o*sgn(zd) + A_R*lambda*c12*zd|zd|``; ``reliefSplit = False`` is eq. (11) as
printed, ``f_damp = alpha*(p12)_o*sgn(zd)``.

This module does NOT use the FMU. It is the damper of the reference integrator
(:mod:`quartercar.reference`) against which the FMU-coupled rig is checked, and it is
written from the paper, not from the Rust sources.

All functions accept scalars or numpy arrays.

Sign convention (erratum 4): ``z = x - x1`` (extension positive), ``zd = dz/dt``.
The damper force ``f = f_gas + f_damp`` acts on the sprung mass as ``-f``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, asdict, replace

import numpy as np


@dataclass(frozen=True)
class DamperParams:
    """Damper parameters with the paper's values as defaults (names as in docs/interface.md)."""

    rho: float = 797.18
    Cd1: float = 0.7
    Cd2: float = 0.7
    A_P: float = 2.513e-3
    A_R: float = 3.1416e-4
    a1: float = 3.1416e-6
    a2: float = 3.1416e-6
    gamma: float = 1.4
    V0: float = 1.9e-4
    p0: float = 13.7e5
    n: int = 2
    relief: bool = True
    reliefSplit: bool = True  # docs/model.md D7: the relief valves bypass the piston only
    nu: float = 1.0
    k: float = 16000.0
    m: float = 240.0
    X_i: float = 1.86e-3

    # ---- derived quantities -------------------------------------------------
    @property
    def lam(self) -> float:
        """lambda = p32/p12, eq. (10)."""
        return (self.Cd1 / self.Cd2) ** 2 * (self.n * self.a1 / self.a2) ** 2 * (self.A_R / self.A_P) ** 2

    @property
    def alpha(self) -> float:
        """alpha = A_P + lambda*A_R, eq. (9)."""
        return self.A_P + self.lam * self.A_R

    @property
    def c12(self) -> float:
        """p12_raw = c12 * zd|zd|, eq. (3) with erratum 1."""
        return self.rho / (2.0 * self.n ** 2 * self.Cd1 ** 2) * (self.A_P / self.a1) ** 2

    @property
    def p12_limit(self) -> float:
        """(p12)_o = nu*k*X_i/alpha, eq. (15)."""
        return self.nu * self.k * self.X_i / self.alpha

    @property
    def c_force(self) -> float:
        """f_damp = c_force * zd|zd| while the relief valves are closed."""
        return self.alpha * self.c12

    @property
    def v_relief(self) -> float:
        """|zd| at which the relief valves open (inf without relief)."""
        if not self.relief:
            return float("inf")
        return float(np.sqrt(self.p12_limit / self.c12))

    @property
    def k_gas(self) -> float:
        """Linearised gas-spring stiffness at z = 0: d f_gas/dz = gamma*p0*A_R^2/V0."""
        return self.gamma * self.p0 * self.A_R ** 2 / self.V0

    def with_(self, **kw) -> "DamperParams":
        return replace(self, **kw)

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def label(self) -> str:
        if self.relief:
            return f"modified n={self.n} nu={self.nu:g}" + ("" if self.reliefSplit else " eq.11")
        return f"conventional n={self.n}"


def p12_raw(zd, p: DamperParams):
    """Piston pressure differential without relief, eq. (3) (erratum 1: zd|zd|)."""
    zd = np.asarray(zd, dtype=float)
    return p.c12 * zd * np.abs(zd)


def p12(zd, p: DamperParams):
    """Piston pressure differential after relief limiting, eq. (11)."""
    raw = p12_raw(zd, p)
    if not p.relief:
        return raw
    lim = p.p12_limit
    return np.where(np.abs(raw) >= lim, lim * np.sign(zd), raw)


def valve(zd, p: DamperParams):
    """-1 compression relief open, 0 closed, +1 rebound relief open."""
    if not p.relief:
        return np.zeros_like(np.asarray(zd, dtype=float), dtype=int)
    raw = p12_raw(zd, p)
    return np.where(np.abs(raw) >= p.p12_limit, np.sign(zd), 0).astype(int)


def p32(zd, p: DamperParams):
    """Foot-orifice pressure differential, eqs. (4), (10) (erratum 2); in the split form (D7) the
    foot orifice is not relieved: lambda times the unlimited p12 of eq. (3)."""
    if p.relief and p.reliefSplit:
        return p.lam * p12_raw(zd, p)
    return p.lam * p12(zd, p)


def f_damp(zd, p: DamperParams):
    """Damping force, eq. (2)'s damping part A_P*p12 + A_R*p32: alpha*p12, eqs. (8), (11), in the
    printed form; A_P*(p12)_o*sgn(zd) + A_R*p32 with a valve open in the split form (D7)."""
    return p.A_P * p12(zd, p) + p.A_R * p32(zd, p)


def p30(z, p: DamperParams):
    """Gas-column pressure differential, eq. (5); requires V0 + A_R z > 0 (erratum 5)."""
    z = np.asarray(z, dtype=float)
    V = p.V0 + p.A_R * z
    if np.any(V <= 0):
        raise ValueError("gas volume V0 + A_R*z must stay positive (erratum 5)")
    return -(1.0 - (p.V0 / V) ** p.gamma) * p.p0


def f_gas(z, p: DamperParams):
    """Gas-spring force f_a = -p30*A_R, eq. (7)."""
    return -p30(z, p) * p.A_R


def f_total(z, zd, p: DamperParams):
    """Total damper force f_D = f_a + f_d, eq. (6)."""
    return f_gas(z, p) + f_damp(zd, p)


def beta(zd, p: DamperParams):
    """Damping parameter, eq. (12): f_d/(2 sqrt(m k) zd); 0 at zd = 0."""
    zd = np.asarray(zd, dtype=float)
    fd = f_damp(zd, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.where(zd != 0.0, fd / (2.0 * np.sqrt(p.m * p.k) * np.where(zd != 0, zd, 1.0)), 0.0)
    return b


def dfdz(z, p: DamperParams):
    """d f_total / d z (gas spring only)."""
    z = np.asarray(z, dtype=float)
    V = p.V0 + p.A_R * z
    return p.A_R ** 2 * p.p0 * p.gamma * p.V0 ** p.gamma / V ** (p.gamma + 1.0)


def dfdzd(zd, p: DamperParams):
    """d f_total / d zd (0 while a relief valve is open)."""
    zd = np.asarray(zd, dtype=float)
    d = 2.0 * p.c_force * np.abs(zd)
    if p.relief:
        open_slope = 2.0 * p.A_R * p.lam * p.c12 * np.abs(zd) if p.reliefSplit else 0.0
        d = np.where(np.abs(zd) >= p.v_relief, open_slope, d)
    return d


class ScalarDamper:
    """Fast scalar (math-module) evaluation of the same formulas, for the reference's RHS."""

    def __init__(self, p: DamperParams):
        self.p = p
        self.c = p.c_force
        self.flim = p.alpha * p.p12_limit if p.relief else math.inf
        self.vth = p.v_relief
        # split form (D7), valve open: f_damp = A_P*(p12)_o*sgn + c_foot*zd|zd|
        self.split = bool(p.relief and p.reliefSplit)
        self.fpist = p.A_P * p.p12_limit
        self.c_foot = p.A_R * p.lam * p.c12
        self.AR, self.V0, self.g, self.p0 = p.A_R, p.V0, p.gamma, p.p0

    def f(self, z, zd):
        q = zd * abs(zd)
        fd = self.c * q
        if abs(fd) >= self.flim:
            fd = math.copysign(self.fpist, zd) + self.c_foot * q if self.split else math.copysign(self.flim, zd)
        V = self.V0 + self.AR * z
        if V <= 0:
            raise ValueError("gas volume V0 + A_R*z must stay positive (erratum 5)")
        return self.AR * self.p0 * (1.0 - (self.V0 / V) ** self.g) + fd

    def dfdz(self, z):
        V = self.V0 + self.AR * z
        return self.AR ** 2 * self.p0 * self.g * self.V0 ** self.g / V ** (self.g + 1.0)

    def dfdzd(self, zd):
        if abs(zd) >= self.vth:
            return 2.0 * self.c_foot * abs(zd) if self.split else 0.0
        return 2.0 * self.c * abs(zd)
