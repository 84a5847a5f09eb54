"""Ride and road-holding KPIs (definitions and standards in docs/vehicle.md).

* ``a_wz``: ISO 2631-1 frequency-weighted RMS vertical acceleration (weighting W_k, Annex A of
  ISO 2631-1:1997; filter parameters as in ISO 8041) at the driver's seat point of the body;
  ``a_z_rms`` the unweighted RMS there, ``a_z_cg_rms`` at the centre of gravity;
* ``pitch_acc_rms``, ``roll_acc_rms``: RMS angular accelerations of the body (unweighted);
* ``tyre_load_rms_rel_<c>``: RMS of the dynamic tyre load divided by the static load, per corner
  (road holding), ``tyre_load_rms_rel_max`` the worst corner;
* ``lift_off_frac_<c>``: fraction of the time with zero tyre load (wheel off the ground);
* ``travel_rms_<c>``, ``travel_peak_<c>``: RMS and peak |suspension travel| s_rel;
* ``damper_energy_<c>``: dissipated energy, the integral of the FMU's lossPower = f_damp v_rel.

All statistics are taken over the evaluation window [t_start, t_end] of a uniformly sampled run.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

# ISO 2631-1 Annex A / ISO 8041 parameters of W_k
WK = dict(f1=0.4, f2=100.0, Q1=1 / math.sqrt(2), f3=12.5, f4=12.5, Q4=0.63, f5=2.37, Q5=0.91, f6=3.35,
          Q6=0.91, K=1.0)


def wk_analog(p=WK):
    """(b, a) polynomial coefficients (in s) of the analog W_k weighting:
    band limiting H_h H_l, acceleration-velocity transition H_t, upward step H_s."""
    w1, w2, w3, w4, w5, w6 = (2 * math.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))
    Q1, Q4, Q5, Q6 = p["Q1"], p["Q4"], p["Q5"], p["Q6"]
    hh = ([1.0, 0.0, 0.0], [1.0, w1 / Q1, w1 * w1])  # s^2 / (s^2 + w1 s/Q1 + w1^2)
    hl = ([w2 * w2], [1.0, w2 / Q1, w2 * w2])
    ht = ([1 / w3, 1.0], [1 / (w4 * w4), 1 / (Q4 * w4), 1.0])  # (1 + s/w3)/(1 + s/(Q4 w4) + s^2/w4^2)
    # (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) * w5^2/w6^2
    hs = ([1.0, w5 / Q5, w5 * w5], [1.0, w6 / Q6, w6 * w6])
    b, a = [p["K"]], [1.0]
    for bb, aa in (hh, hl, ht, hs):
        b = np.polymul(b, bb)
        a = np.polymul(a, aa)
    return np.asarray(b, float), np.asarray(a, float)


def wk_gain(f):
    """|W_k(j 2 pi f)| of the analog weighting."""
    b, a = wk_analog()
    _, h = signal.freqs(b, a, worN=2 * np.pi * np.asarray(f, dtype=float))
    return np.abs(h)


def wk_filter(fs: float):
    """Digital W_k as second-order sections for sampling rate fs (bilinear transform with the
    frequency axis prewarped at 5 Hz, the band of highest weight)."""
    b, a = wk_analog()
    z, p, k = signal.tf2zpk(b, a)
    fp = 5.0
    # prewarping at fp: scale the analog frequency axis so that fp maps exactly
    warp = 2 * fs * math.tan(math.pi * fp / fs) / (2 * math.pi * fp)
    zd, pd, kd = signal.bilinear_zpk(z * warp, p * warp, k * warp ** (len(p) - len(z)), fs=fs)
    return signal.zpk2sos(zd, pd, kd)


def weighted(acc, fs: float):
    """The W_k-weighted acceleration signal (time domain, zero initial state)."""
    return signal.sosfilt(wk_filter(fs), np.asarray(acc, dtype=float))


def rms(x):
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")


#: ISO 2631-1:1997 6.3.2: the integration time of the running RMS of the MTVV [s].
MTVV_TAU = 1.0


def iso2631_peaks(aw, fs: float) -> dict:
    """ISO 2631-1:1997's measures for peaky vibration of a W_k-weighted acceleration sampled at fs
    over the statistics window: the fourth-power vibration dose value VDV = (∫ a_w^4 dt)^(1/4)
    [m/s^1.75] (6.3.2, eq. 5; the integral as the sum over the samples times 1/fs), the crest
    factor max|a_w| / a_w,rms (6.2.1) and the maximum transient vibration value MTVV = the largest
    running RMS over MTVV_TAU = 1 s (6.3.1, eqs. 2-3, linear integration: the mean of a_w^2 over
    every run of round(fs) consecutive samples of the window; the window's RMS if shorter)."""
    aw = np.asarray(aw, dtype=float)
    a2 = aw * aw
    n = int(round(MTVV_TAU * fs))
    if aw.size >= n:
        c = np.concatenate(([0.0], np.cumsum(a2)))
        mtvv = float(np.sqrt(np.max(c[n:] - c[:-n]) / n))
    else:
        mtvv = rms(aw)
    a_rms = rms(aw)
    return {"vdv_z": float((np.sum(a2 * a2) / fs) ** 0.25),
            "crest_factor_z": float(np.max(np.abs(aw)) / a_rms) if a_rms > 0 else float("nan"),
            "mtvv_z": mtvv}


def compute(result, t_start: float | None = None, t_end: float | None = None) -> dict:
    """KPIs of a :class:`quartercar.vehicle_master.VehicleResult` over [t_start, t_end].

    The W_k filter runs over the whole record (from rest) and only its window is averaged, so the
    filter's start transient is excluded. Default t_start: after the rear axle has passed the first
    5 m of road plus 1 s."""
    car = result.car
    t = result.t
    fs = 1.0 / (t[1] - t[0])
    if t_start is None:
        t_start = min((car.wheelbase + 5.0) / result.speed + 1.0, 0.5 * t[-1])
    if t_end is None:
        t_end = t[-1]
    win = (t >= t_start - 1e-12) & (t <= t_end + 1e-12)
    seat_y = 0.0 if car.half else car.seat_y
    a_seat = result.body_acc(car.seat_x, seat_y)
    out = {"t_start": float(t_start), "t_end": float(t_end), "speed": float(result.speed)}
    aw = weighted(a_seat, fs)[win]
    out["a_wz"] = rms(aw)
    out.update(iso2631_peaks(aw, fs))
    out["a_z_rms"] = rms(a_seat[win])
    out["a_z_cg_rms"] = rms(result.acc[win, 0])
    out["pitch_acc_rms"] = rms(result.acc[win, 1])
    out["roll_acc_rms"] = 0.0 if car.half else rms(result.acc[win, 2])
    rel, newton, lift, trms, tpk, en = [], [], [], [], [], []
    for j, c in enumerate(result.corner_names):
        fdyn = result.f_tyre[win, j]
        f_rms = rms(fdyn)
        r = f_rms / result.f_static[j]
        out[f"tyre_load_rms_{c}"] = f_rms
        out[f"tyre_load_rms_rel_{c}"] = r
        lo = float(np.mean(result.f_static[j] + fdyn <= 1e-9 * result.f_static[j]))
        out[f"lift_off_frac_{c}"] = lo
        s = result.s_rel[win, j]
        out[f"travel_rms_{c}"] = rms(s)
        out[f"travel_peak_{c}"] = float(np.max(np.abs(s)))
        e = float(np.trapezoid(result.loss_power[win, j], t[win]))
        out[f"damper_energy_{c}"] = e
        rel.append(r)
        newton.append(f_rms)
        lift.append(lo)
        trms.append(out[f"travel_rms_{c}"])
        tpk.append(out[f"travel_peak_{c}"])
        en.append(e)
    out["tyre_load_rms_rel_max"] = max(rel)
    out["tyre_load_rms_max"] = max(newton)
    out["lift_off_frac_max"] = max(lift)
    out["travel_rms_max"] = max(trms)
    out["travel_peak_max"] = max(tpk)
    out["damper_energy_total"] = sum(en)
    out["damper_power_mean"] = sum(en) / max(t_end - t_start, 1e-12)
    return out


SUMMARY = ("a_wz", "vdv_z", "crest_factor_z", "mtvv_z", "a_z_rms", "pitch_acc_rms", "roll_acc_rms",
           "tyre_load_rms_rel_max", "tyre_load_rms_max", "lift_off_frac_max", "travel_rms_max", "travel_peak_max",
           "damper_energy_total")
UNITS = {"a_wz": "m/s^2", "vdv_z": "m/s^1.75", "crest_factor_z": "-", "mtvv_z": "m/s^2", "a_z_rms": "m/s^2",
         "a_z_cg_rms": "m/s^2", "pitch_acc_rms": "rad/s^2", "roll_acc_rms": "rad/s^2", "tyre_load_rms_rel_max": "-",
         "tyre_load_rms_max": "N", "lift_off_frac_max": "-", "travel_rms_max": "m", "travel_peak_max": "m",
         "damper_energy_total": "J", "damper_power_mean": "W"}


def summary_line(k: dict) -> str:
    """The SUMMARY KPIs of one row with their units (as `fullcar` and `kpi` print them)."""
    return ", ".join(f"{key} {k[key]:.4g} {UNITS[key]}" for key in SUMMARY)
