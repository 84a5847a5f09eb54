"""Independent references for the vehicle side of the rig: tests only.

Nothing here imports ``quartercar`` (rig/quartercar) or reads its data: every number is typed
here from the documents it comes from, every formula written again from its definition.

* :data:`CAR`: the full car's parameters, typed from the table of docs/vehicle.md;
  :func:`corners` the corner layout, the static loads (lever rule) and each corner's eq. (15)
  ``k``, ``m`` (the corner's spring and sprung mass, docs/vehicle.md "Dampers");
* :data:`PAPER_DAMPER`: the paper's damper parameter list (docs/model.md, README's interface
  table) as a plain dict;
* :data:`ISO8608_GD0`: the ISO 8608 road classes' geometric-mean Gd(n0) [m^3] (ISO 8608:1995,
  Table 1: A 16, B 64, C 256, D 1024, E 4096, F 16384, G 65536, H 262144 x 1e-6 m^3), n0 = 0.1
  cycles/m, waviness w = 2; :func:`iso8608_tracks` generates the road from the formula by the
  documented harmonic superposition (docs/vehicle.md "Roads": A_i = sqrt(2 Gd(n_i) dn) on
  n_i = n_min + (i + 1/2) dn, phases from ``numpy.random.default_rng(seed)``, (1 - cos)/2 fade-in
  over 5 m, left/right independent / identical / correlated by phi +- arccos(rho));
* :func:`wk_analog_gain`, :func:`wk_weighted`: the ISO 2631-1:1997 Annex A weighting W_k
  (band limiting, acceleration-velocity transition, upward step) and its digital form as the
  rig documents it (bilinear transform prewarped at 5 Hz, docs/vehicle.md), built here section by
  section with scipy.signal.lfilter;
* :func:`kpis`: every KPI of docs/vehicle.md from signals computed by the reference itself
  (states -> accelerations, seat point, tyre loads, lossPower), with the documented default
  window (from 1 s after the rear axle has passed the 5 m fade-in, to the end);
* :class:`QuarterCar`: the paper's quarter car (eq. 16) with the damper formulas of
  ``fullcar_reference`` on a built-in road (the bump of eqs. 18-19 or a sine), integrated by scipy
  solve_ivp (DOP853) restarted at the bump's edges.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal
from scipy.integrate import solve_ivp

import fullcar_reference as FR

GRAV = 9.81

#: docs/vehicle.md, "Parameters (a mid-size car)".
CAR = dict(m_s=1400.0, I_x=500.0, I_y=2520.0, a=1.20, b=1.50, track_f=1.55, track_r=1.55, m_uf=45.0,
           m_ur=40.0, k_sf=25000.0, k_sr=27000.0, k_tf=200000.0, k_tr=200000.0, k_arb_f=0.0, k_arb_r=0.0,
           seat_x=0.10, seat_y=0.37, lift_off=True)

#: The paper's damper (docs/model.md parameter list; README interface table, start values).
PAPER_DAMPER = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6, a2=3.1416e-6,
                    gamma=1.4, V0=1.9e-4, p0=13.7e5, n=2, relief=True, reliefSplit=True, nu=1.0, k=16000.0,
                    m=240.0, X_i=1.86e-3)

#: ISO 8608 Table 1, geometric mean of each class [m^3] (n0 = 0.1 cycles/m).
ISO8608_GD0 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6, "F": 16384e-6,
               "G": 65536e-6, "H": 262144e-6}
N0 = 0.1
WAVINESS = 2.0


# --------------------------------------------------------------------------- the car
def corners(car: dict, half: bool = False):
    """[(name, x, y, side, delay, static load, eq.-15 k, eq.-15 m), ...] of the car's corners."""
    L = car["a"] + car["b"]
    m_front = car["m_s"] * car["b"] / L / 2  # lever rule: the rear axle carries m_s a / L
    m_rear = car["m_s"] * car["a"] / L / 2
    f_front = (m_front + car["m_uf"]) * GRAV
    f_rear = (m_rear + car["m_ur"]) * GRAV
    if half:
        return [("F", car["a"], 0.0, "left", 0.0, f_front, car["k_sf"], m_front),
                ("R", -car["b"], 0.0, "left", L, f_rear, car["k_sr"], m_rear)]
    tf, tr = car["track_f"] / 2, car["track_r"] / 2
    return [("FL", car["a"], tf, "left", 0.0, f_front, car["k_sf"], m_front),
            ("FR", car["a"], -tf, "right", 0.0, f_front, car["k_sf"], m_front),
            ("RL", -car["b"], tr, "left", L, f_rear, car["k_sr"], m_rear),
            ("RR", -car["b"], -tr, "right", L, f_rear, car["k_sr"], m_rear)]


# --------------------------------------------------------------------------- ISO 8608 roads
class HarmonicSum:
    """z(s) = fade(s) * sum_i A_i cos(2 pi n_i s + phi_i), fade = (1 - cos(pi s/fade))/2 on [0, fade]."""

    def __init__(self, n, amp, phase, fade=5.0):
        self.n, self.amp, self.phase, self.fade = np.asarray(n), np.asarray(amp), np.asarray(phase), fade
        self._k = 2 * np.pi * self.n

    def z(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float)).ravel()
        out = np.empty(s.shape)
        for i in range(0, s.size, 2048):
            ss = s[i:i + 2048]
            raw = np.cos(2 * np.pi * np.outer(ss, self.n) + self.phase) @ self.amp
            if self.fade > 0:
                w = np.where(ss <= 0, 0.0, np.where(ss >= self.fade, 1.0,
                                                   0.5 * (1 - np.cos(np.pi * np.clip(ss, 0, self.fade) / self.fade))))
            else:
                w = np.where(ss >= 0, 1.0, 0.0)
            out[i:i + 2048] = w * raw
        return out

    def __call__(self, s):
        """(z, dz/ds) at one distance (the reference integrator needs z only)."""
        if s <= 0.0:
            return 0.0, 0.0
        raw = float(np.dot(np.cos(self._k * s + self.phase), self.amp))
        if s < self.fade:
            raw *= 0.5 * (1 - math.cos(math.pi * s / self.fade))
        return raw, 0.0


def iso8608_tracks(road_class="C", length=250.0, seed=0, lr="independent", n_min=0.011, n_max=2.83, fade=5.0):
    """(left, right) HarmonicSums of an ISO 8608 class, generated from the standard's formula."""
    gd0 = ISO8608_GD0[road_class]
    dn = 1.0 / length
    m = max(1, int(round((n_max - n_min) / dn)))
    n = n_min + (np.arange(m) + 0.5) * dn
    gd = gd0 * (n / N0) ** (-WAVINESS)  # ISO 8608 eq. (displacement PSD, one-sided)
    amp = np.sqrt(2.0 * gd * dn)  # variance of A cos(.) is A^2/2 = Gd dn
    rng = np.random.default_rng(seed)
    phi_l = rng.uniform(0.0, 2 * np.pi, m)
    phi_r = rng.uniform(0.0, 2 * np.pi, m)
    signs = rng.choice([-1.0, 1.0], m)
    left = HarmonicSum(n, amp, phi_l, fade)
    if lr == "identical":
        return left, left
    if lr != "independent":
        phi_r = phi_l + signs * math.acos(float(lr))
    return left, HarmonicSum(n, amp, phi_r, fade)


# --------------------------------------------------------------------------- ISO 2631-1 W_k
#: ISO 2631-1:1997 Table A.2 (W_k): band limits f1, f2; a-v transition f3, f4, Q4; upward step f5, Q5, f6, Q6.
WK_PARAMS = dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.63, f5=2.37, Q5=0.91, f6=3.35, Q6=0.91)


def wk_sections(p=WK_PARAMS):
    """The four analog sections of W_k as (numerator, denominator) in descending powers of s."""
    w = {k: 2 * math.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
    r2 = math.sqrt(2.0)
    high = ([1.0, 0.0, 0.0], [1.0, r2 * w["f1"], w["f1"] ** 2])  # 1/(1 + sqrt2 w1/s + (w1/s)^2)
    low = ([0.0, 0.0, 1.0], [1.0 / w["f2"] ** 2, r2 / w["f2"], 1.0])  # 1/(1 + sqrt2 s/w2 + (s/w2)^2)
    trans = ([0.0, 1.0 / w["f3"], 1.0], [1.0 / w["f4"] ** 2, 1.0 / (p["Q4"] * w["f4"]), 1.0])
    g = (w["f5"] / w["f6"]) ** 2
    step = ([g / w["f5"] ** 2, g / (p["Q5"] * w["f5"]), g], [1.0 / w["f6"] ** 2, 1.0 / (p["Q6"] * w["f6"]), 1.0])
    return [high, low, trans, step]


def wk_analog_gain(f):
    """|W_k(j 2 pi f)| of the analog weighting (product of the sections, evaluated directly)."""
    jw = 2j * np.pi * np.asarray(f, dtype=float)
    h = np.ones_like(jw)
    for b, a in wk_sections():
        h = h * np.polyval(b, jw) / np.polyval(a, jw)
    return np.abs(h)


def _bilinear_biquad(b, a, K):
    """Digital biquad of an analog biquad (b2 s^2 + b1 s + b0)/(a2 s^2 + a1 s + a0) by
    s = K (1 - 1/z)/(1 + 1/z), multiplied through by (1 + 1/z)^2."""
    def sub(c):
        c2, c1, c0 = c
        return np.array([c2 * K * K + c1 * K + c0, 2 * (c0 - c2 * K * K), c2 * K * K - c1 * K + c0])
    bd, ad = sub(b), sub(a)
    return bd / ad[0], ad / ad[0]


def wk_weighted(acc, fs, f_prewarp=5.0):
    """W_k-weighted acceleration: each analog section by the bilinear transform prewarped at
    f_prewarp (K = w_p / tan(w_p / (2 fs))), filtered from rest in turn."""
    wp = 2 * math.pi * f_prewarp
    K = wp / math.tan(wp / (2 * fs))
    y = np.asarray(acc, dtype=float)
    for b, a in wk_sections():
        bd, ad = _bilinear_biquad(b, a, K)
        y = signal.lfilter(bd, ad, y)
    return y


# --------------------------------------------------------------------------- KPIs
def rms(x):
    x = np.asarray(x, dtype=float)
    return math.sqrt(float(np.sum(x * x)) / x.size)


def default_window(car, speed, t_end):
    """docs/vehicle.md: from 1 s after the rear axle has passed the 5 m fade-in, to the end."""
    return (car["a"] + car["b"] + 5.0) / speed + 1.0, t_end


def kpis(t, states_signals, car, speed, half=False, t_start=None, t_end=None):
    """Every KPI of docs/vehicle.md from the reference's own signals (see ReferenceRun.signals)."""
    sig = states_signals
    cs = corners(car, half)
    if t_start is None:
        t_start, _ = default_window(car, speed, t[-1])
    if t_end is None:
        t_end = t[-1]
    fs = 1.0 / (t[1] - t[0])
    w = (t >= t_start - 1e-12) & (t <= t_end + 1e-12)
    acc = sig["acc"]
    x_seat, y_seat = car["seat_x"], (0.0 if half else car["seat_y"])
    # the seat point (x, y) moves by z - x theta + y phi
    a_seat = acc[:, 0] - x_seat * acc[:, 1] + (0.0 if half else y_seat * acc[:, 2])
    aw = wk_weighted(a_seat, fs)[w]
    out = {"t_start": t_start, "t_end": t_end, "speed": speed,
           "a_wz": rms(aw), "a_z_rms": rms(a_seat[w]), "a_z_cg_rms": rms(acc[w, 0]),
           "pitch_acc_rms": rms(acc[w, 1]), "roll_acc_rms": 0.0 if half else rms(acc[w, 2])}
    # ISO 2631-1:1997: VDV = (integral of a_w^4 dt)^(1/4) (6.3.2), crest factor = peak / RMS (6.2.1),
    # MTVV = max over t0 of sqrt(1/tau * integral_{t0-tau}^{t0} a_w^2 dt), tau = 1 s (6.3.1), all on the
    # sample grid (an integral is the sum of the samples times dt)
    dt = 1.0 / fs
    out["vdv_z"] = math.sqrt(math.sqrt(dt * sum(float(x) ** 4 for x in aw)))
    out["crest_factor_z"] = max(abs(float(x)) for x in aw) / out["a_wz"]
    n_tau = int(round(1.0 / dt))
    sq = np.convolve(aw * aw, np.ones(n_tau), mode="valid") if aw.size >= n_tau else np.array([np.mean(aw * aw)] )
    if aw.size >= n_tau:
        sq = sq / n_tau
    out["mtvv_z"] = math.sqrt(float(np.max(sq)))
    per = {"tyre_load_rms_rel": [], "tyre_load_rms": [], "lift_off_frac": [], "travel_rms": [], "travel_peak": [],
           "damper_energy": []}
    tw = t[w]
    for j, (name, *_rest) in enumerate(cs):
        f_static = cs[j][5]
        ft = sig["f_tyre"][w, j]
        s = sig["s"][w, j]
        p = sig["f_damp"][w, j] * sig["v"][w, j]  # lossPower = f_damp v_rel
        vals = {"tyre_load_rms_rel": rms(ft) / f_static, "tyre_load_rms": rms(ft),
                "lift_off_frac": float(np.count_nonzero(f_static + ft <= 1e-9 * f_static)) / ft.size,
                "travel_rms": rms(s), "travel_peak": float(np.max(np.abs(s))),
                "damper_energy": float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(tw)))}
        for k, v in vals.items():
            out[f"{k}_{name}"] = v
            per[k].append(v)
    for k in ("tyre_load_rms_rel", "tyre_load_rms", "lift_off_frac", "travel_rms", "travel_peak"):
        out[f"{k}_max"] = max(per[k])
    out["damper_energy_total"] = sum(per["damper_energy"])
    out["damper_power_mean"] = out["damper_energy_total"] / (t_end - t_start)
    return out


def reference_run(car, dampers, left, right, speed, t_end, dt_out=1e-3, half=False, road_kinks=(0.0, 5.0)):
    """The independent full/half car (fullcar_reference) over the two tracks: (t, Y, signals)."""
    t = np.arange(int(round(t_end / dt_out)) + 1) * dt_out
    rc = FR.Car(car, half=half)
    run = FR.ReferenceRun(rc, dampers, [left, right], speed, road_kinks)
    Y = run.run(t_end, t)
    return t, Y, run.signals(t, Y)


# --------------------------------------------------------------------------- the quarter car
#: The paper's quarter car and bump (README, docs/vehicle-fmu.md; eqs. 16, 18-19).
QUARTER_CAR = dict(m_s=240.0, m_u=36.0, k_s=16000.0, k_t=160000.0, g=9.81)
BUMP = dict(h=0.1524, u0=-0.2524, speed=5.0)


class QuarterCar:
    """m_s x_s'' = -k_s z - f(z, z'),  m_u x_u'' = k_s z + f - k_t (x_u - x_road),  z = x_s - x_u."""

    def __init__(self, damper: dict | None, car=QUARTER_CAR, road=("bump", BUMP)):
        self.d, self.car = damper, car
        self.kind, self.rp = road

    def road(self, t):
        if self.kind == "bump":
            u = self.rp["u0"] + self.rp["speed"] * t
            return math.sqrt(self.rp["h"] ** 2 - u * u) if abs(u) < self.rp["h"] else 0.0
        if self.kind == "sine":
            return self.rp["X"] * math.sin(2 * math.pi * self.rp["f"] * t)
        return 0.0

    def road_kinks(self):
        if self.kind != "bump":
            return []
        return [(-self.rp["h"] - self.rp["u0"]) / self.rp["speed"], (self.rp["h"] - self.rp["u0"]) / self.rp["speed"]]

    def force(self, z, zd):
        return FR.damper_force(z, zd, self.d) if self.d is not None else 0.0

    def rhs(self, t, y):
        c = self.car
        z, zd = y[0] - y[2], y[1] - y[3]
        f = self.force(z, zd)
        return [y[1], (-c["k_s"] * z - f) / c["m_s"], y[3], (c["k_s"] * z + f - c["k_t"] * (y[2] - self.road(t))) / c["m_u"]]

    def run(self, t_eval, rtol=1e-11, atol=1e-13):
        """States (x_s, v_s, x_u, v_u) at t_eval from rest, restarted at the road's kinks (the
        damper's kinks, v_rel = 0 and +-v_open, are left to the error control)."""
        t_end = float(t_eval[-1])
        bounds = [b for b in self.road_kinks() if 0 < b < t_end] + [t_end]
        y, t = np.zeros(4), 0.0
        t_eval = np.asarray(t_eval, dtype=float)
        Y = np.empty((len(t_eval), 4))
        for tb in bounds:
            sol = solve_ivp(self.rhs, (t, tb), y, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
            if sol.status != 0:
                raise RuntimeError(sol.message)
            m = (t_eval >= t) & (t_eval <= tb)
            Y[m] = sol.sol(t_eval[m]).T
            t, y = tb, sol.y[:, -1].copy()
        return Y
