"""The presets' documented values and the documented numbers derived from them, pinned against
records and formulas written again here (independent_damper.py), not against the .ssv files'
own values.

1. Each presets/*.ssv holds the values presets/README.md documents (read here with ElementTree,
   and through the rig's reader), every parameter of the FMU, nothing else.
2. The car-sized presets' documented derivation, redone from their stated targets: the geometry
   from bore and rod diameters; car_front_symmetric's orifices from the forces at the knee and at
   1 m/s, X_i from (p12)_o; car_front's and car_rear's orifices, blow-off slopes and opening
   pressures from their low-speed damping, knees, opening forces, forces at 1 m/s and foot
   coefficients.
3. The documented forces, valve-opening velocities, caps and gas numbers (presets/README.md,
   README, docs/model.md) from the typed records, and the FMU given each .ssv reproduces them.
"""
import math
import xml.etree.ElementTree as ET

import fmpy
import numpy as np
import pytest

import independent_damper as ID
from quartercar import presets

SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"


def read_ssv_here(path):
    out = {}
    for p in ET.parse(path).getroot().iter(f"{SSV}Parameter"):
        (e,) = list(p)
        kind, text = e.tag[len(SSV):], e.get("value")
        out[p.get("name")] = {"Real": float, "Integer": int, "Boolean": lambda x: x == "true"}[kind](text)
    return out


@pytest.mark.parametrize("name", list(ID.PRESETS))
def test_each_preset_file_holds_its_documented_values(name):
    path = presets.preset_path(name)
    got = read_ssv_here(path)
    want = ID.PRESETS[name]
    skip = ID.UNDOCUMENTED.get(name, ())
    assert set(got) == set(want)
    bad = {k: (got[k], v) for k, v in want.items() if k not in skip and not (got[k] == v and type(got[k]) is type(v))}
    assert not bad, bad
    rig = presets.load_preset(name)
    assert {k: v for k, v in rig.items() if k not in skip} == {k: v for k, v in want.items() if k not in skip}


def test_the_preset_folder_holds_the_documented_presets():
    assert sorted(presets.list_presets()) == sorted(ID.PRESETS)


# ---- 2. the documented derivation of the car-sized presets -------------------------------------
def test_the_car_geometry_from_its_documented_dimensions():
    g = ID.CAR_GEOMETRY
    assert g["A_P"] == pytest.approx(math.pi / 4 * 0.032 ** 2, rel=1e-5)  # bore 32 mm
    assert g["A_R"] == pytest.approx(math.pi / 4 * 0.020 ** 2, rel=1e-5)  # rod 20 mm
    assert (g["V0"], g["p0"]) == (120e-6, 5e5)  # 120 cm^3 at 5 bar
    assert round(g["p0"] * g["A_R"]) == 157  # static preload
    assert round(g["gamma"] * g["p0"] * g["A_R"] ** 2 / g["V0"]) == 576  # gas stiffness [N/m]


def _areas_from_targets(f_knee, v_knee, f_1):
    """presets/README.md: A_R c_foot = (F(1 m/s) - F_knee)/(1 - v_knee^2), A_P c = F_knee/v_knee^2 -
    A_R c_foot; the areas from the orifice coefficients of eqs. (3), (4)."""
    g = ID.CAR_GEOMETRY
    foot = (f_1 - f_knee) / (1 - v_knee ** 2)
    piston = f_knee / v_knee ** 2 - foot
    a2 = g["A_R"] * math.sqrt(g["rho"] * g["A_R"] / (2 * g["Cd2"] ** 2 * foot))
    a1 = g["A_P"] * math.sqrt(g["rho"] * g["A_P"] / (2 * g["n"] ** 2 * g["Cd1"] ** 2 * piston))
    return foot, piston, a1, a2


def test_car_front_symmetric_is_solved_from_its_targets():
    """Targets 0.8 kN at 0.5 m/s, 1.2 kN at 1 m/s, knee 0.15 m/s (presets/README.md)."""
    p = ID.PRESETS["car_front_symmetric"]
    foot = (1200 - 800) / (1 - 0.25)
    assert round(foot) == 533
    a2 = p["A_R"] * math.sqrt(p["rho"] * p["A_R"] / (2 * p["Cd2"] ** 2 * foot))
    assert a2 == pytest.approx(p["a2"], rel=5e-3) and 2e3 * math.sqrt(a2 / math.pi) == pytest.approx(3.0, abs=0.05)
    piston = 1200 - foot  # the piston part at the knee: A_P c v_knee^2
    assert round(piston) == 667
    c = piston / p["A_P"] / 0.15 ** 2
    a1 = p["A_P"] * math.sqrt(p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2 * c))
    assert a1 == pytest.approx(p["a1"], rel=5e-3) and 2e3 * math.sqrt(a1 / math.pi) == pytest.approx(1.6, abs=0.05)
    c_p, lam, alpha, limit = ID.direction(p, "rebound")
    assert round(c_p / 1e7, 2) == 3.69 and round(lam, 4) == 0.0460 and round(alpha * 1e4, 3) == 8.187
    assert round(limit / 1e5, 2) == 8.31  # (p12)_o = nu k X_i / alpha with the documented X_i
    assert limit == pytest.approx(c_p * 0.15 ** 2, rel=3e-3)  # = c v_knee^2: X_i chosen for it
    assert round(p["nu"] * p["k"] * p["X_i"]) == 680
    assert round(ID.v_open(p), 3) == 0.150  # the knee
    fs = [ID.f_damp(p, v) for v in (0.05, 0.1, ID.v_open(p), 0.5, 1.0)]
    assert [round(f) for f in fs] == [75, 302, 680, 801, 1201]
    # secant damping ratio f/(v 2 sqrt(m k)), 2 sqrt(m k) = 6325 N s/m
    assert round(2 * math.sqrt(p["m"] * p["k"])) == 6325
    assert (round(fs[1] / (0.1 * 6325), 2), round(fs[3] / (0.5 * 6325), 2)) == (0.48, 0.25)


#: presets/README.md's targets: (c_ls, v_o, F_o, F at 1 m/s, Q_foot) per direction
TARGETS = {("car_front", "rebound"): (5000.0, 0.130, 750.0, 1400.0, 60.0),
           ("car_front", "compression"): (2000.0, 0.100, 230.0, 600.0, 40.0),
           ("car_rear", "rebound"): (4000.0, 0.150, 700.0, 1250.0, 60.0),
           ("car_rear", "compression"): (1500.0, 0.120, 210.0, 480.0, 40.0)}
#: ... and the documented results: Q, a1 (of the direction), a2 (of the direction), c_hs, p_relief
RESULTS = {("car_front", "rebound"): (5917, 4.39e-6, 2.12e-5, 629, 9.231e5),
           ("car_front", "compression"): (3000, 4.39e-6 * 1.41, 2.12e-5 * 1.22, 340, 2.822e5),
           ("car_rear", "rebound"): (4444, 5.07e-6, 2.12e-5, 524, 8.586e5),
           ("car_rear", "compression"): (2083, 5.07e-6 * 1.47, 2.12e-5 * 1.22, 233, 2.561e5)}


@pytest.mark.parametrize("name, d", list(TARGETS))
def test_car_front_and_car_rear_are_solved_from_their_targets(name, d):
    """presets/README.md: below the knee f = c_ls v + Q v^2, above it A_P (p12)_o + c_hs (v - v_o) +
    A_R lambda p12_raw (D16); Q = (F_o - c_ls v_o)/v_o^2, the foot orifice from Q_foot, the piston
    from A_P c = Q - Q_foot, alpha = A_P Q/(Q - Q_foot), c_hs from the force at 1 m/s, p_relief =
    F_o/alpha; a1, a2, the scales and c_hs rounded to 3 digits."""
    g = ID.CAR_GEOMETRY
    c_ls, v_o, F_o, F_1, q_foot = TARGETS[name, d]
    Q = (F_o - c_ls * v_o) / v_o ** 2
    a2 = g["A_R"] * math.sqrt(g["rho"] * g["A_R"] / (2 * g["Cd2"] ** 2 * q_foot))
    a1 = g["A_P"] * math.sqrt(g["rho"] * g["A_P"] / (2 * g["n"] ** 2 * g["Cd1"] ** 2 * (Q - q_foot)))
    alpha = g["A_P"] * Q / (Q - q_foot)
    c_hs = (F_1 - F_o * g["A_P"] / alpha - q_foot - (1 - g["A_P"] / alpha) * c_ls) / (1 - v_o)
    q_doc, a1_doc, a2_doc, c_hs_doc, p_doc = RESULTS[name, d]
    assert round(Q) == q_doc
    assert a1 == pytest.approx(a1_doc, rel=6e-3) and a2 == pytest.approx(a2_doc, rel=6e-3)
    assert round(c_hs) == c_hs_doc
    assert float(f"{F_o / alpha:.4g}") == p_doc
    # the typed record holds them
    p = ID.PRESETS[name]
    assert (p[f"c_ls_{d}"], p[f"F_relief_{d}"], p[f"c_hs_{d}"], p[f"p_relief_{d}"]) == (c_ls, F_o, c_hs_doc, p_doc)
    assert p["a1"] * p[f"a1_scale_{d}"] == pytest.approx(a1_doc, rel=1e-12)
    assert p["a2"] * p[f"a2_scale_{d}"] == pytest.approx(a2_doc, rel=1e-12)
    # and its force curve meets the targets: the knee, the opening force, 1 m/s, the low-speed slope
    sg = 1.0 if d == "rebound" else -1.0
    assert ID.v_open(p, d) == pytest.approx(v_o, rel=3e-3)
    assert ID.f_damp(p, sg * ID.v_open(p, d)) == pytest.approx(sg * F_o, rel=1e-12)
    assert ID.f_damp(p, sg * 1.0) == pytest.approx(sg * F_1, rel=2e-3)
    assert ID.f_damp(p, sg * 1e-6) / (sg * 1e-6) == pytest.approx(c_ls, rel=1e-3)


def test_the_documented_forces_of_car_front_and_car_rear():
    """presets/README.md: forces at 0.05, 0.1, 0.5 and 1 m/s per direction."""
    want = {"car_front": ([265, 559, 1015, 1400], [-107, -230, -386, -600]),
            "car_rear": ([211, 444, 916, 1250], [-80, -171, -319, -480])}
    for name, (reb, com) in want.items():
        p = ID.PRESETS[name]
        # to the printed newton (rounded: within half a newton)
        got = [ID.f_damp(p, v) for v in (0.05, 0.1, 0.5, 1.0)] + [ID.f_damp(p, -v) for v in (0.05, 0.1, 0.5, 1.0)]
        assert got == pytest.approx(reb + com, abs=0.5), name


# ---- 3. the documented numbers, from the records and from the FMU with each .ssv ---------------
# presets/README.md's table: f_damp at 0.5 and 1 m/s (printed digits), valve opening [mm/s]
TABLE = {"paper_conventional_n2": (82.4e3, 3, 330e3, 3, None),
         "paper_conventional_n4": (21.1e3, 3, 84.3e3, 3, None),
         "paper_conventional_n6": (9.72e3, 3, 38.9e3, 3, None),
         "paper_modified_nu0.7": (660.0, 3, 2.58e3, 3, 7.95),
         "paper_modified_nu1.0": (668.0, 3, 2.59e3, 3, 9.50),
         "paper_modified_nu1.5": (683.0, 3, 2.60e3, 3, 11.6),
         "car_front": (1015.0, 4, 1400.0, 4, 130.0),
         "car_rear": (916.0, 3, 1250.0, 4, 150.0),
         "car_front_symmetric": (801.0, 3, 1.20e3, 3, 150.0)}
#: ... and the compression side of the asymmetric presets: f_damp at -0.5 and -1 m/s, the knee [mm/s]
TABLE_COMPRESSION = {"car_front": (-386.0, -600.0, 100.0), "car_rear": (-319.0, -480.0, 120.0)}


def _sig(x, digits):
    return float(f"{x:.{digits}g}")


def _fmu_forces(fmu, name, vs):
    h = 1.0 / 64
    rows = []
    for i, v in enumerate(vs):
        rows += [(i * h, 0.0, v), ((i + 1) * h, 0.0, v)]
    table = np.array(rows, dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    res = fmpy.simulate_fmu(str(fmu), start_time=0.0, stop_time=len(vs) * h, step_size=h, output_interval=h,
                            input=table, start_values=presets.load_preset(name), output=["f_damp", "f_gas", "valve"])
    return res["f_damp"][1:], res


@pytest.mark.parametrize("name", list(TABLE))
def test_the_documented_table_from_the_record_and_from_the_fmu(name, hd_fmu_path):
    p = ID.PRESETS[name]
    f05, d05, f1, d1, vo = TABLE[name]
    assert _sig(ID.f_damp(p, 0.5), d05) == f05 and _sig(ID.f_damp(p, 1.0), d1) == f1
    if vo is None:
        assert not p["relief"]
    else:
        assert _sig(1e3 * ID.v_open(p), 3) == vo
    if name in TABLE_COMPRESSION:
        f05c, f1c, voc = TABLE_COMPRESSION[name]
        assert (round(ID.f_damp(p, -0.5)), round(ID.f_damp(p, -1.0))) == (f05c, f1c)
        assert _sig(1e3 * ID.v_open(p, "compression"), 3) == voc
    vs = [0.5, 1.0, -0.5, -1.0, 0.05, -0.12, 0.004]
    got, _ = _fmu_forces(hd_fmu_path, name, vs)
    assert list(got) == pytest.approx([ID.f_damp(p, v) for v in vs], rel=1e-9)


def test_the_paper_presets_caps_and_foot_orifice():
    """presets/README.md: the piston part capped at A_P (p12)_o = 20.7 / 29.5 / 44.3 N, the whole
    force at nu k X_i = 20.8 / 29.8 / 44.6 N with eq. (11) as printed, the foot orifice adding
    2556 N s^2/m^2 v^2."""
    for name, piston, cap in (("paper_modified_nu0.7", 20.7, 20.8), ("paper_modified_nu1.0", 29.5, 29.8),
                              ("paper_modified_nu1.5", 44.3, 44.6)):
        p = ID.PRESETS[name]
        c, lam, alpha, limit = ID.direction(p, "rebound")
        assert round(p["A_P"] * limit, 1) == piston and round(alpha * limit, 1) == cap, name
        assert round(p["A_R"] * lam * c) == 2556
        assert ID.f_damp(p, 1.0) == pytest.approx(p["A_P"] * limit + 2556, rel=2e-4)
        assert ID.f_damp(dict(p, reliefSplit=False), 1.0) == pytest.approx(cap, rel=2e-3)


def test_readme_headline_numbers_of_the_default_damper(hd_fmu_path):
    """README: preload p0 A_R = 430.4 N; the valve opens at 9.5 mm/s where the damping force is
    nu k X_i = 29.8 N; the split form adds 2556 N s^2/m^2 v^2 (668 N at 0.5 m/s); without relief
    82.4 kN at 0.5 m/s. docs/model.md: gas stiffness gamma p0 A_R^2/V0 = 996 N/m."""
    p = ID.DEFAULTS
    assert round(p["p0"] * p["A_R"], 1) == 430.4
    assert round(1e3 * ID.v_open(p), 1) == 9.5 and round(p["nu"] * p["k"] * p["X_i"], 1) == 29.8
    assert round(ID.f_damp(p, 0.5)) == 668 and _sig(ID.f_damp(dict(p, relief=False), 0.5), 3) == 82.4e3
    assert round(p["gamma"] * p["p0"] * p["A_R"] ** 2 / p["V0"]) == 996
    # the FMU with the paper preset: the same numbers, and the gas stiffness of f_gas
    got, res = _fmu_forces(hd_fmu_path, "paper_modified_nu1.0", [0.5, 0.0095 * 1.001, 0.0095 * 0.99])
    assert round(got[0]) == 668 and list(res["valve"][2:]) == [1, 0]
    s = 1e-5
    h = 1.0 / 64
    table = np.array([(0.0, s, 0.0), (h, s, 0.0)], dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    for name, k_gas in (("paper_modified_nu1.0", 996), ("car_front", 576), ("car_rear", 576),
                        ("car_front_symmetric", 576)):
        r = fmpy.simulate_fmu(str(hd_fmu_path), start_time=0.0, stop_time=h, step_size=h, output_interval=h,
                              input=table, start_values=presets.load_preset(name), output=["f_gas", "f_rod", "f"])
        assert round(r["f_gas"][1] / s) == k_gas, name
        preload = r["f"][1] - r["f_rod"][1]
        assert round(preload, 1) == {"paper_modified_nu1.0": 430.4}.get(name, 157.1), name
