"""Independent reference of the damper FMU's outputs and of the documented presets: tests only.

Imports nothing from ``quartercar`` and reads no preset file: the parameter records are typed
here from the documents (the paper's parameter list and docs/model.md's parameter table for the
defaults; presets/README.md for the presets), the formulas written again from docs/model.md:
eqs. (3)-(15), the split relief form (D7), per-direction orifice scales and relief settings (D15),
low-speed damping, blow-off slope and seal friction (D16), end stops (D17), the control input
u_orifice (D18), the static gas preload (D11).
"""
from __future__ import annotations

import math

#: README interface table: the FMU's start values (the paper's damper, D15 defaults).
DEFAULTS = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=0.002513, A_R=0.00031416, a1=3.1416e-6, a2=3.1416e-6,
                gamma=1.4, V0=0.00019, p0=1370000.0, n=2, relief=True, reliefSplit=True, nu=1.0, k=16000.0,
                m=240.0, X_i=0.00186, reliefSetting=1, p_relief_rebound=11750.6, p_relief_compression=11750.6,
                F_relief_rebound=29.76, F_relief_compression=29.76, a1_scale_rebound=1.0,
                a1_scale_compression=1.0, a2_scale_rebound=1.0, a2_scale_compression=1.0,
                # docs/model.md's table: the optional terms of D16 (off) and the end stops of D17 (off)
                c_ls_rebound=0.0, c_ls_compression=0.0, c_hs_rebound=0.0, c_hs_compression=0.0, F_friction=0.0,
                v_friction=0.01, stops=False, s_rebound_stop=0.1, s_bump_stop=0.1, k_stop=1e5, k3_stop=1e7)

#: presets/README.md: the car-sized geometry (bore 32 mm, rod 20 mm, oil 850 kg/m^3, C_d 0.7,
#: gas 120 cm^3 at 5 bar, gamma 1.4), k = 25 000 N/m, m = 400 kg.
CAR_GEOMETRY = dict(rho=850.0, Cd1=0.7, Cd2=0.7, A_P=8.0425e-4, A_R=3.1416e-4, gamma=1.4, V0=1.2e-4, p0=5e5, n=2,
                    k=25000.0, m=400.0)

#: presets/README.md, each preset's documented values (the paper presets: the paper's list with
#: the n and nu of the table; the conventional ones keep nu = 1, unused without relief).
PRESETS = {
    "paper_conventional_n2": dict(DEFAULTS, n=2, relief=False),
    "paper_conventional_n4": dict(DEFAULTS, n=4, relief=False),
    "paper_conventional_n6": dict(DEFAULTS, n=6, relief=False),
    "paper_modified_nu0.7": dict(DEFAULTS, n=2, relief=True, nu=0.7),
    "paper_modified_nu1.0": dict(DEFAULTS, n=2, relief=True, nu=1.0),
    "paper_modified_nu1.5": dict(DEFAULTS, n=2, relief=True, nu=1.5),
    "car_front_symmetric": dict(DEFAULTS, **CAR_GEOMETRY, a1=1.95e-6, a2=7.1e-6, nu=1.0, X_i=0.0272),
    # presets/README.md, "car_front and car_rear": a1, a2, scales, c_hs rounded to 3 digits, valves
    # set by their opening forces F_o, p_relief_d = F_o/alpha, no friction, k and m per axle
    "car_front": dict(DEFAULTS, **CAR_GEOMETRY, a1=4.39e-6, a2=2.12e-5, reliefSetting=3, F_relief_rebound=750.0,
                      F_relief_compression=230.0, p_relief_rebound=9.231e5, p_relief_compression=2.822e5,
                      a1_scale_compression=1.41, a2_scale_compression=1.22, c_ls_rebound=5000.0,
                      c_ls_compression=2000.0, c_hs_rebound=629.0, c_hs_compression=340.0),
    "car_rear": dict(DEFAULTS, **dict(CAR_GEOMETRY, k=22000.0, m=330.0), a1=5.07e-6, a2=2.12e-5, reliefSetting=3,
                     F_relief_rebound=700.0, F_relief_compression=210.0, p_relief_rebound=8.586e5,
                     p_relief_compression=2.561e5, a1_scale_compression=1.47, a2_scale_compression=1.22,
                     c_ls_rebound=4000.0, c_ls_compression=1500.0, c_hs_rebound=524.0, c_hs_compression=233.0),
}
#: car_front, car_rear: "nu, X_i are not used" (reliefSetting = 3): presets/README.md gives no value.
UNDOCUMENTED = {"car_front": ("nu", "X_i"), "car_rear": ("nu", "X_i")}


def direction(p, d, u=1.0):
    """(c, lambda, alpha, limit) of direction d ('rebound' or 'compression') at u_orifice = u (D15, D18)."""
    a1 = p["a1"] * p[f"a1_scale_{d}"] * u
    a2 = p["a2"] * p[f"a2_scale_{d}"]
    c = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2  # eq. (3): p12 = c v|v|
    lam = (p["Cd1"] / p["Cd2"]) ** 2 * (p["n"] * a1 / a2) ** 2 * (p["A_R"] / p["A_P"]) ** 2  # eq. (10)
    alpha = p["A_P"] + lam * p["A_R"]  # eq. (9)
    setting = p["reliefSetting"]
    if setting == 1:
        limit = p["nu"] * p["k"] * p["X_i"] / alpha  # eq. (15)
    elif setting == 2:
        limit = p[f"p_relief_{d}"]
    else:
        limit = p[f"F_relief_{d}"] / alpha
    return c, lam, alpha, limit


def calculated(p):
    _, lam_r, al_r, lim_r = direction(p, "rebound")
    _, lam_c, al_c, lim_c = direction(p, "compression")
    return {"lambda": lam_r, "alpha": al_r, "p12_limit": lim_r, "f_preload": p["p0"] * p["A_R"],
            "lambda_compression": lam_c, "alpha_compression": al_c, "p12_limit_compression": lim_c}


def v_open(p, d="rebound", u=1.0):
    """|v_rel| at which the relief valve of direction d opens: c v^2 + (c_ls/alpha) v = (p12)_o (D16)."""
    c, _, alpha, limit = direction(p, d, u)
    b = p[f"c_ls_{d}"] / alpha
    return 2 * limit / (b + math.sqrt(b * b + 4 * c * limit))


def outputs(p, s, v, u=1.0):
    """Every output of the damper at inputs (s_rel, v_rel, u_orifice) but energy (docs/model.md:
    eqs. (3)-(12), D7, D15, the low-speed damping, blow-off slope and friction of D16, the end
    stops of D17, u_orifice of D18)."""
    # at v = 0 the FMU takes the rebound constants (they matter only for beta's limit there)
    d = "rebound" if v >= 0 else "compression"
    c, lam, alpha, limit = direction(p, d, u)
    b = p[f"c_ls_{d}"] / alpha
    raw = c * v * abs(v) + b * v
    sg = 1.0 if v > 0 else -1.0
    is_open = bool(p["relief"]) and v != 0 and abs(v) >= v_open(p, d, u)
    if not is_open:
        p12, p32 = raw, lam * raw
        f_damp = p["A_P"] * p12 + p["A_R"] * p32  # = alpha p12_raw
    elif p["reliefSplit"]:  # D7: the foot orifice keeps p32 of the unlimited flow
        p12 = sg * min(abs(raw), limit + p[f"c_hs_{d}"] / p["A_P"] * (abs(v) - v_open(p, d, u)))
        p32 = lam * raw
        f_damp = p["A_P"] * p12 + p["A_R"] * p32
    else:  # eq. (11)
        f_damp = alpha * sg * min(abs(raw), limit + p[f"c_hs_{d}"] / alpha * (abs(v) - v_open(p, d, u)))
        p12 = f_damp / alpha
        p32 = lam * p12
    vol = p["V0"] + p["A_R"] * s
    p30 = -((vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"]) * p["p0"]  # eq. (5)
    f_gas = -p30 * p["A_R"]  # eq. (7)
    f_fric = p["F_friction"] * math.tanh(v / p["v_friction"])
    f_stop = 0.0
    if p["stops"]:
        dr, db = s - p["s_rebound_stop"], -s - p["s_bump_stop"]
        if dr > 0:
            f_stop = p["k_stop"] * dr + p["k3_stop"] * dr ** 3
        elif db > 0:
            f_stop = -(p["k_stop"] * db + p["k3_stop"] * db ** 3)
    f = f_gas + f_damp + f_fric + f_stop  # eq. (6) with D16, D17
    k2 = 2 * math.sqrt(p["m"] * p["k"])
    beta = f_damp / (k2 * v) if v != 0 else p[f"c_ls_{d}"] / k2  # eq. (12); its limit at v = 0
    valve = int(sg) if is_open else 0
    return {"f": f, "f_gas": f_gas, "f_damp": f_damp, "p12": p12, "p32": p32, "p30": p30, "beta": beta,
            "valve": valve, "lossPower": (f_damp + f_fric) * v, "f_rod": f - p["p0"] * p["A_R"], "f_fric": f_fric,
            "f_stop": f_stop}


def f_damp(p, v):
    return outputs(p, 0.0, v)["f_damp"]
