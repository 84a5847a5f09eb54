"""Full vehicle (7 DOF) and half car (4 DOF) around one damper per corner.

Coordinates (deviations from the static equilibrium; gravity is balanced by the static spring and
tyre preloads): ``x`` forward, ``y`` to the left, ``z`` up. Body: heave ``z`` at the centre of
gravity, pitch ``theta`` (positive nose down), roll ``phi`` (positive left side up). A body point
at (x_j, y_j) moves by ``z_bj = z - x_j theta + y_j phi``.

Corner j (FL, FR, RL, RR; a half car has F and R): suspension travel ``s_j = z_bj - z_uj`` (the
FMU's ``s_rel``, extension > 0), ``v_j = ds_j/dt`` (``v_rel``). Forces on the body at corner j::

    F_j = -k_s,j s_j - f_j(s_j, v_j) - k_arb,axle (s_j - s_opposite)

(f_j the damper force, acting as -f on the sprung and +f on the unsprung mass as in the quarter
car; an anti-roll bar couples left and right of an axle), and ``-F_j`` on the wheel. Tyre (point
contact, linear, with lift-off): dynamic tyre force ``F_t,j = max(k_t,j (z_r,j - z_uj), -F_stat,j)``
(the total load ``F_stat + F_t`` cannot pull). Equations::

    M z'' = sum F_j,  I_y theta'' = -sum x_j F_j,  I_x phi'' = sum y_j F_j,
    m_u,j z_uj'' = -F_j + F_t,j.

Road inputs: wheel j at distance ``s = V t - (a - x_j)`` (front axle at s = 0 at t = 0, the rear
axle a wheelbase behind) on the left or right track.

Default parameters: a mid-size (D-segment) passenger car, derived in docs/vehicle.md from stated
design rules (mass and geometry of a 4.8 m saloon, ride frequencies 1.2/1.4 Hz with the rear higher
(flat ride), dynamic index I_y/(M a b) = 1, tyre 200 kN/m) - representative values, not one
manufacturer's data.

A half car (``half=True``) is the pitch plane of the same car: half the sprung mass and pitch
inertia, one front and one rear corner with the full car's corner parameters, no roll; it
equals the full car driven with identical left and right tracks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

G = 9.81


@dataclass(frozen=True)
class Corner:
    name: str
    x: float  # longitudinal position from the CG [m], front > 0
    y: float  # lateral position [m], left > 0
    m_u: float
    k_s: float
    k_t: float
    k_arb: float  # anti-roll bar rate of the axle [N/m of travel difference]
    m_c: float  # sprung mass carried by the corner (static) [kg]
    side: str  # "left" or "right" (a half car's corners: "left")
    delay_s: float  # distance behind the front axle [m]


@dataclass(frozen=True)
class FullCar:
    """7-DOF full vehicle (``half=False``) or 4-DOF half car (``half=True``); see module docstring."""

    m_s: float = 1400.0  # sprung mass [kg]
    I_x: float = 500.0  # roll inertia [kg m^2]
    I_y: float = 2520.0  # pitch inertia [kg m^2] (dynamic index I_y/(m_s a b) = 1)
    a: float = 1.20  # CG to front axle [m]
    b: float = 1.50  # CG to rear axle [m]
    track_f: float = 1.55  # front track width [m]
    track_r: float = 1.55  # rear track width [m]
    m_uf: float = 45.0  # unsprung mass per front corner [kg]
    m_ur: float = 40.0  # unsprung mass per rear corner [kg]
    k_sf: float = 25000.0  # front suspension spring rate (at the wheel) [N/m]
    k_sr: float = 27000.0  # rear suspension spring rate [N/m]
    k_tf: float = 200000.0  # front tyre vertical stiffness [N/m]
    k_tr: float = 200000.0  # rear tyre vertical stiffness [N/m]
    k_arb_f: float = 0.0  # front anti-roll bar rate [N/m]
    k_arb_r: float = 0.0  # rear anti-roll bar rate [N/m]
    seat_x: float = 0.10  # driver's seat, forward of the CG [m] (comfort KPI point)
    seat_y: float = 0.37  # driver's seat, left of the centre line [m]
    lift_off: bool = True  # tyre cannot pull (wheel lift-off)
    half: bool = False  # half car (pitch plane)

    def __post_init__(self):
        # the declared ranges (quartercar.vehicle_params.TABLES["FullCar"]): masses, inertias and
        # stiffnesses > 0, the CG between the axles, the seat over the body; VehicleParameterError
        from .vehicle_params import check
        check(FullCar, {f.name: getattr(self, f.name) for f in fields(self)})

    @property
    def name(self):
        return "halfcar" if self.half else "fullcar"

    @property
    def wheelbase(self):
        return self.a + self.b

    @property
    def mass(self):
        return self.m_s / 2 if self.half else self.m_s

    @property
    def inertia_y(self):
        return self.I_y / 2 if self.half else self.I_y

    @property
    def n_body(self):
        return 2 if self.half else 3

    @property
    def corners(self):
        L = self.wheelbase
        mcf = self.m_s * self.b / L / 2  # sprung mass per front corner
        mcr = self.m_s * self.a / L / 2
        if self.half:
            return (Corner("F", self.a, 0.0, self.m_uf, self.k_sf, self.k_tf, 0.0, mcf, "left", 0.0),
                    Corner("R", -self.b, 0.0, self.m_ur, self.k_sr, self.k_tr, 0.0, mcr, "left", L))
        tf, tr = self.track_f / 2, self.track_r / 2
        return (Corner("FL", self.a, tf, self.m_uf, self.k_sf, self.k_tf, self.k_arb_f, mcf, "left", 0.0),
                Corner("FR", self.a, -tf, self.m_uf, self.k_sf, self.k_tf, self.k_arb_f, mcf, "right", 0.0),
                Corner("RL", -self.b, tr, self.m_ur, self.k_sr, self.k_tr, self.k_arb_r, mcr, "left", L),
                Corner("RR", -self.b, -tr, self.m_ur, self.k_sr, self.k_tr, self.k_arb_r, mcr, "right", L))

    @property
    def corner_names(self):
        return tuple(c.name for c in self.corners)

    def static_loads(self):
        """Static tyre load per corner [N]."""
        return np.array([(c.m_c + c.m_u) * G for c in self.corners])

    def with_(self, **kw):
        return replace(self, **kw)

    @classmethod
    def parameter_names(cls):
        return [f.name for f in fields(cls)]

    # body-DOF names and state layout
    @property
    def dof_names(self):
        body = ["z", "theta"] if self.half else ["z", "theta", "phi"]
        return body + [f"z_u{c.name}" for c in self.corners]


class VehicleEquations:
    """Right-hand side of the vehicle equations in plain floats (fast scalar code)."""

    def __init__(self, car: FullCar):
        self.car = car
        cs = car.corners
        self.nc = len(cs)
        self.nb = car.n_body
        self.nq = self.nb + self.nc
        self.n_states = 2 * self.nq
        self.x = [c.x for c in cs]
        self.y = [c.y for c in cs]
        self.ks = [c.k_s for c in cs]
        self.kt = [c.k_t for c in cs]
        self.mu = [c.m_u for c in cs]
        self.karb = [c.k_arb for c in cs]
        self.opp = [j ^ 1 for j in range(self.nc)] if self.nc == 4 else [None] * self.nc
        self.M = car.mass
        self.Iy = car.inertia_y
        self.Ix = car.I_x
        self.fstat = car.static_loads().tolist()
        self.lift_off = car.lift_off
        # inverse effective mass of each corner's suspension mode (stiffness cap of the explicit step)
        self.mu_inv = []
        for j in range(self.nc):
            inv = 1 / self.M + self.x[j] ** 2 / self.Iy + (self.y[j] ** 2 / self.Ix if self.nb == 3 else 0.0)
            self.mu_inv.append(inv + 1 / self.mu[j])

    def rel(self, y):
        """Suspension travel and rate per corner: lists s, v."""
        nb, nq = self.nb, self.nq
        z, th = y[0], y[1]
        zd, thd = y[nq], y[nq + 1]
        ph = y[2] if nb == 3 else 0.0
        phd = y[nq + 2] if nb == 3 else 0.0
        s, v = [], []
        for j in range(self.nc):
            s.append(z - self.x[j] * th + self.y[j] * ph - y[nb + j])
            v.append(zd - self.x[j] * thd + self.y[j] * phd - y[nq + nb + j])
        return s, v

    def tyre(self, y, zr):
        out = []
        nb = self.nb
        for j in range(self.nc):
            ft = self.kt[j] * (zr[j] - y[nb + j])
            if self.lift_off and ft < -self.fstat[j]:
                ft = -self.fstat[j]
            out.append(ft)
        return out

    def deriv(self, y, s, f, zr):
        """dy/dt for travels s and damper forces f (lists per corner) and road heights zr."""
        nb, nq, nc = self.nb, self.nq, self.nc
        Fz = Mth = Mph = 0.0
        acc_u = []
        ft = self.tyre(y, zr)
        for j in range(nc):
            o = self.opp[j]
            arb = self.karb[j] * (s[j] - s[o]) if o is not None else 0.0
            F = -self.ks[j] * s[j] - f[j] - arb
            Fz += F
            Mth -= self.x[j] * F
            Mph += self.y[j] * F
            acc_u.append((-F + ft[j]) / self.mu[j])
        out = np.empty(2 * nq)
        out[:nq] = y[nq:]
        out[nq] = Fz / self.M
        out[nq + 1] = Mth / self.Iy
        if nb == 3:
            out[nq + 2] = Mph / self.Ix
        out[nq + nb:] = acc_u
        return out


class WheelInputs:
    """Road heights and rates at the wheels: wheel j at distance V t - delay_j on its track."""

    def __init__(self, car: FullCar, road, speed: float):
        if not speed > 0:
            raise ValueError(f"vehicle speed must be > 0, got {speed}")
        self.speed = float(speed)
        cs = car.corners
        self.delay = np.array([c.delay_s for c in cs])
        self.side = [c.side for c in cs]
        self.road = road
        tracks = {"left": road.left, "right": road.right}
        # group wheels by track object (identical tracks are evaluated once per position)
        self.groups = []
        for tr in {id(t): t for t in tracks.values()}.values():
            idx = [j for j, c in enumerate(cs) if tracks[c.side] is tr]
            if idx:
                self.groups.append((tr, np.array(idx)))
        bps = set()
        for j, c in enumerate(cs):
            for b in tracks[c.side].breakpoints:
                bps.add((b + c.delay_s) / self.speed)
        self.breakpoints = tuple(sorted(bps))
        self.scale = road.scale
        self.nc = len(cs)
        self._wheel_tracks = [tracks[c.side] for c in cs]
        self._delays = self.delay.tolist()

    def at_scalar(self, t: float):
        """(z_r, dz_r/dt) lists per wheel at one time (the integrator's fast path)."""
        V = self.speed
        z, zd = [], []
        for tr, d in zip(self._wheel_tracks, self._delays):
            a, b = tr.zs(V * t - d)
            z.append(a)
            zd.append(b * V)
        return z, zd

    def at(self, t):
        """(z_r, dz_r/dt) arrays per wheel at times t (array, shape (len(t), nc)), by the same
        scalar path as the integrator."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        z = np.empty((len(t), self.nc))
        zd = np.empty((len(t), self.nc))
        for k, tk in enumerate(t.tolist()):
            z[k], zd[k] = self.at_scalar(tk)
        return z, zd

    def at_exact(self, t):
        """(z_r, dz_r/dt) from the tracks' array functions (exact sums; slow for long records)."""
        t = np.asarray(t, dtype=float)
        s = self.speed * t[..., None] - self.delay
        z = np.empty(s.shape)
        zd = np.empty(s.shape)
        for tr, idx in self.groups:
            ss = s[..., idx]
            if hasattr(tr, "z_dz"):
                a, b = tr.z_dz(ss)
            else:
                a, b = tr.z(ss), tr.dz(ss)
            z[..., idx] = a
            zd[..., idx] = b * self.speed
        return z, zd
