"""Independent reference of the damper FMU's outputs and of the documented presets: tests only.

Imports nothing from ``quartercar`` and reads no preset file: the parameter records are typed
here from the documents (the paper's parameter list and the README's interface table for the
defaults; presets/README.md for the presets), the formulas written again from docs/model.md:
eqs. (3)-(15), the split relief form (D7), per-direction orifice scales and relief settings (D15),
the static gas preload (D11).
"""
from __future__ import annotations

import math

#: README interface table: the FMU's start values (the paper's damper, D15 defaults).
DEFAULTS = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=0.002513, A_R=0.00031416, a1=3.1416e-6, a2=3.1416e-6,
                gamma=1.4, V0=0.00019, p0=1370000.0, n=2, relief=True, reliefSplit=True, nu=1.0, k=16000.0,
                m=240.0, X_i=0.00186, reliefSetting=1, p_relief_rebound=11750.6, p_relief_compression=11750.6,
                F_relief_rebound=29.76, F_relief_compression=29.76, a1_scale_rebound=1.0,
                a1_scale_compression=1.0, a2_scale_rebound=1.0, a2_scale_compression=1.0)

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
    "car_front": dict(DEFAULTS, **CAR_GEOMETRY, a1=1.61e-6, a2=5.73e-6, reliefSetting=3, F_relief_rebound=1000.0,
                      F_relief_compression=400.0, p_relief_rebound=1.22e6, p_relief_compression=4.901e5,
                      a1_scale_compression=1.26, a2_scale_compression=1.42),
}
#: car_front: "nu, X_i are not used (reliefSetting = 3)": presets/README.md gives no value for them.
UNDOCUMENTED = {"car_front": ("nu", "X_i")}


def direction(p, d):
    """(c, lambda, alpha, limit) of direction d ('rebound' or 'compression'), D15."""
    a1 = p["a1"] * p[f"a1_scale_{d}"]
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


def outputs(p, s, v):
    """Every output of the damper at inputs (s_rel, v_rel) but energy (docs/model.md)."""
    d = "rebound" if v > 0 else "compression"
    c, lam, alpha, limit = direction(p, d)
    raw = c * v * abs(v)
    is_open = p["relief"] and v != 0 and abs(raw) >= limit
    p12 = math.copysign(limit, v) if is_open else raw  # eq. (11)
    p32 = lam * (raw if (is_open and p["reliefSplit"]) else p12)  # eq. (4); D7: the foot orifice unrelieved
    f_damp = p["A_P"] * p12 + p["A_R"] * p32
    vol = p["V0"] + p["A_R"] * s
    p30 = -((vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"]) * p["p0"]  # eq. (5)
    f_gas = -p30 * p["A_R"]  # eq. (7)
    f = f_gas + f_damp  # eq. (6)
    beta = f_damp / (2 * math.sqrt(p["m"] * p["k"]) * v) if v != 0 else 0.0  # eq. (12)
    valve = (1 if v > 0 else -1) if is_open else 0
    return {"f": f, "f_gas": f_gas, "f_damp": f_damp, "p12": p12, "p32": p32, "p30": p30, "beta": beta,
            "valve": valve, "lossPower": f_damp * v, "f_rod": f - p["p0"] * p["A_R"]}


def f_damp(p, v):
    return outputs(p, 0.0, v)["f_damp"]


def v_open(p, d="rebound"):
    """|v_rel| at which the relief valve of direction d opens (c v^2 = limit)."""
    c, _, _, limit = direction(p, d)
    return math.sqrt(limit / c)
