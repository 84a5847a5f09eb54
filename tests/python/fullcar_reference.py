"""Independent reference for the full (7-DOF) and half (4-DOF) car: tests only.

Written separately from the rig (rig/quartercar/vehicle*.py): its own equations of motion in matrix
form, its own damper formulas from the paper (eqs. 3-11, 15; errata 1, 2, 6, 7) and its own road
evaluation; it imports nothing from ``quartercar``, only numpy and scipy. The damper force comes
from the formulas, not from the FMU. Integration: scipy ``solve_ivp`` (DOP853, rtol 1e-10,
atol 1e-12), restarted at every road kink; the damper kinks (v_rel = 0, relief-valve opening) are
left to the error control.

Body coordinates q = [z, theta, phi] (heave up, pitch nose down, roll left side up), a body
point (x, y) moves by z - x theta + y phi; wheel hops z_u per corner.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

GRAV = 9.81


def damper_force(s, v, d):
    """Total damper force f = f_gas + f_damp (paper eqs. 3-11, 15) for one parameter dict d."""
    f_gas, f_damp = damper_parts(s, v, d)
    return f_gas + f_damp


def damper_parts(s, v, d):
    """(f_gas, f_damp) of the damper (paper eqs. 3-11, 15) for one parameter dict d."""
    c12 = d["rho"] / (2.0 * d["n"] ** 2 * d["Cd1"] ** 2) * (d["A_P"] / d["a1"]) ** 2  # eq. 3, erratum 1
    lam = (d["Cd1"] / d["Cd2"]) ** 2 * (d["n"] * d["a1"] / d["a2"]) ** 2 * (d["A_R"] / d["A_P"]) ** 2  # eq. 10
    alpha = d["A_P"] + lam * d["A_R"]  # eq. 9
    p12 = c12 * v * abs(v)
    p32 = lam * p12  # eq. 4
    if d["relief"]:
        lim = d["nu"] * d["k"] * d["X_i"] / alpha  # eq. 15
        if abs(p12) >= lim:
            p12 = math.copysign(lim, v)  # eq. 11
            if not d.get("reliefSplit", True):  # the FMU's default is the split form (D7)
                p32 = lam * p12
    fd = d["A_P"] * p12 + d["A_R"] * p32  # = alpha p12 unless the split form keeps the unlimited p32
    vol = d["V0"] + d["A_R"] * s
    p30 = -(1.0 - (d["V0"] / vol) ** d["gamma"]) * d["p0"]  # eq. 5
    return -p30 * d["A_R"], fd  # eqs. 7, 8 (their sum is eq. 6)


def damper_kinks(d):
    """v_rel where the damping force is not smooth: 0 and +-(valve opening)."""
    out = [0.0]
    if d["relief"]:
        c12 = d["rho"] / (2.0 * d["n"] ** 2 * d["Cd1"] ** 2) * (d["A_P"] / d["a1"]) ** 2
        lam = (d["Cd1"] / d["Cd2"]) ** 2 * (d["n"] * d["a1"] / d["a2"]) ** 2 * (d["A_R"] / d["A_P"]) ** 2
        lim = d["nu"] * d["k"] * d["X_i"] / (d["A_P"] + lam * d["A_R"])
        vo = math.sqrt(lim / c12)
        out += [vo, -vo]
    return out


class Car:
    """The car from a parameter dict (names as the rig's FullCar fields) - own matrices."""

    def __init__(self, p: dict, half: bool = False):
        L = p["a"] + p["b"]
        self.half = half
        self.L = L
        if half:
            self.px = np.array([p["a"], -p["b"]])
            self.py = np.zeros(2)
            self.mu = np.array([p["m_uf"], p["m_ur"]])
            self.ks = np.array([p["k_sf"], p["k_sr"]])
            self.kt = np.array([p["k_tf"], p["k_tr"]])
            self.mb = np.diag([p["m_s"] / 2, p["I_y"] / 2])
            self.side = [0, 0]
            self.karb = np.zeros((2, 2))
        else:
            tf, tr = p["track_f"] / 2, p["track_r"] / 2
            self.px = np.array([p["a"], p["a"], -p["b"], -p["b"]])
            self.py = np.array([tf, -tf, tr, -tr])
            self.mu = np.array([p["m_uf"], p["m_uf"], p["m_ur"], p["m_ur"]])
            self.ks = np.array([p["k_sf"], p["k_sf"], p["k_sr"], p["k_sr"]])
            self.kt = np.array([p["k_tf"], p["k_tf"], p["k_tr"], p["k_tr"]])
            self.mb = np.diag([p["m_s"], p["I_y"], p["I_x"]])
            self.side = [0, 1, 0, 1]
            # anti-roll bars: generalised stiffness on the travels, k (s_L - s_R) per axle
            K = np.zeros((4, 4))
            for (i, j), k in (((0, 1), p["k_arb_f"]), ((2, 3), p["k_arb_r"])):
                K[np.ix_([i, j], [i, j])] += k * np.array([[1, -1], [-1, 1]])
            self.karb = K
        nc = len(self.px)
        self.nc = nc
        self.nb = self.mb.shape[0]
        cols = [np.ones(nc), -self.px] + ([] if half else [self.py])
        self.G = np.column_stack(cols)  # body point displacement = G @ q_b
        self.mb_inv = np.linalg.inv(self.mb)
        # static corner loads: the body weight split by the lever rule, plus the wheel
        front = p["m_s"] * p["b"] / L / 2
        rear = p["m_s"] * p["a"] / L / 2
        self.fstat = (np.array([front, rear] if half else [front, front, rear, rear]) + self.mu) * GRAV
        self.delay = np.where(self.px > 0, 0.0, L)
        self.lift_off = p.get("lift_off", True)


class ReferenceRun:
    """Full-car response to road functions road[side](s) -> (z, dz/ds) at speed V."""

    def __init__(self, car: Car, dampers: list, road, speed: float, road_kinks=()):
        self.car, self.d, self.road, self.V = car, dampers, road, speed
        # times when a wheel reaches a road kink
        self.t_kinks = sorted({(sk + dl) / speed for sk in road_kinks for dl in car.delay})

    def wheel_road(self, t):
        c = self.car
        z = np.empty(c.nc)
        for j in range(c.nc):
            z[j] = self.road[c.side[j]](self.V * t - c.delay[j])[0]
        return z

    def split(self, y):
        c = self.car
        nq = c.nb + c.nc
        return y[:c.nb], y[c.nb:nq], y[nq:nq + c.nb], y[nq + c.nb:]

    def travel(self, y):
        qb, zu, qbd, zud = self.split(y)
        return self.car.G @ qb - zu, self.car.G @ qbd - zud

    def rhs(self, t, y):
        c = self.car
        qb, zu, qbd, zud = self.split(y)
        s, v = self.travel(y)
        f = np.array([damper_force(s[j], v[j], self.d[j]) for j in range(c.nc)])
        fs = c.ks * s + f + c.karb @ s  # suspension force, pushing body up = -fs, wheel = +fs
        ft = c.kt * (self.wheel_road(t) - zu)
        if c.lift_off:
            ft = np.maximum(ft, -c.fstat)
        qbdd = c.mb_inv @ (c.G.T @ (-fs))
        zudd = (fs + ft) / c.mu
        return np.concatenate([qbd, zud, qbdd, zudd])

    def signals(self, t_eval, Y):
        """What the KPIs need, computed here from the states Y at times t_eval (not handed over):
        travel s and rate v per corner, the body accelerations (heave, pitch[, roll]) from the
        equations of motion, the dynamic tyre force (with lift-off) and f_damp per corner."""
        c = self.car
        n = len(t_eval)
        out = {"s": np.empty((n, c.nc)), "v": np.empty((n, c.nc)), "acc": np.empty((n, c.nb)),
               "f_tyre": np.empty((n, c.nc)), "f_damp": np.empty((n, c.nc))}
        for k, (t, y) in enumerate(zip(t_eval, Y)):
            s, v = self.travel(y)
            out["s"][k], out["v"][k] = s, v
            out["acc"][k] = self.rhs(t, y)[c.nb + c.nc:2 * c.nb + c.nc]
            ft = c.kt * (self.wheel_road(t) - self.split(y)[1])
            out["f_tyre"][k] = np.maximum(ft, -c.fstat) if c.lift_off else ft
            out["f_damp"][k] = [damper_parts(s[j], v[j], self.d[j])[1] for j in range(c.nc)]
        return out

    def run(self, t_end: float, t_eval, rtol: float = 1e-10, atol: float = 1e-12):
        """States at t_eval, integrating from rest; restarted at every road kink."""
        c = self.car
        n = 2 * (c.nb + c.nc)
        y = np.zeros(n)
        t = 0.0
        bounds = [tk for tk in self.t_kinks if 0 < tk < t_end] + [t_end]
        starts, sols = [], []
        for tb in bounds:
            if tb <= t:
                continue
            sol = solve_ivp(self.rhs, (t, tb), y, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
            if sol.status != 0:
                raise RuntimeError(sol.message)
            starts.append(t)
            sols.append(sol.sol)
            t, y = tb, sol.y[:, -1].copy()
        t_eval = np.asarray(t_eval)
        idx = np.clip(np.searchsorted(starts, t_eval, side="right") - 1, 0, len(sols) - 1)
        Y = np.empty((len(t_eval), n))
        for k in range(len(sols)):
            m = idx == k
            if m.any():
                Y[m] = sols[k](t_eval[m]).T
        return Y
