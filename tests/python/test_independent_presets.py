"""The presets' documented values and the documented numbers derived from them, pinned against
records and formulas written again here (independent_damper.py), not against the .ssv files'
own values.

1. Each presets/*.ssv holds the values presets/README.md documents (read here with ElementTree,
   and through the rig's reader), every parameter of the FMU, nothing else.
2. The car-sized presets' documented derivation, redone from its stated targets: the geometry
   from bore and rod diameters, the foot and piston orifice coefficients and areas from the
   forces at the knee and at 1 m/s, the opening pressures F/alpha, X_i from (p12)_o.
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


def test_car_front_is_solved_from_its_targets():
    """Targets: rebound 1000 N at the knee 0.150 m/s and 1800 N at 1 m/s, compression 400 N at
    0.120 m/s and 800 N at 1 m/s (presets/README.md); areas rounded to 3 digits."""
    p = ID.PRESETS["car_front"]
    fr, pr, a1r, a2r = _areas_from_targets(1000.0, 0.150, 1800.0)
    fc, pc, a1c, a2c = _areas_from_targets(400.0, 0.120, 800.0)
    assert (round(fr), round(fc)) == (818, 406)
    assert a1r == pytest.approx(p["a1"], rel=3e-3) and a2r == pytest.approx(p["a2"], rel=3e-3)
    assert a1c / a1r == pytest.approx(p["a1_scale_compression"], rel=3e-3)
    assert a2c / a2r == pytest.approx(p["a2_scale_compression"], rel=3e-3)
    assert (p["a1_scale_rebound"], p["a2_scale_rebound"]) == (1.0, 1.0)
    # the opening pressures: F/alpha per direction
    for d, F, pres, digits in (("rebound", 1000.0, p["p_relief_rebound"], 3), ("compression", 400.0,
                                                                               p["p_relief_compression"], 4)):
        alpha = ID.direction(p, d)[2]
        assert float(f"{F / alpha:.{digits}g}") == pres, d
    # the documented forces and knees
    # "998 N at the knee" (0.150 m/s, just below the opening at 0.1502 m/s), "-400 N at the knee"
    reb = [ID.f_damp(p, v) for v in (0.05, 0.1, 0.150, 0.5, 1.0)]
    com = [ID.f_damp(p, -v) for v in (0.05, 0.1, 0.120, 0.5, 1.0)]
    assert [round(f) for f in reb] == [111, 443, 998, 1186, 1801]
    assert [round(f) for f in com] == [-70, -278, -400, -496, -800]
    assert ID.f_damp(p, ID.v_open(p, "rebound")) == pytest.approx(1000.0, rel=1e-12)  # the opening forces
    assert ID.f_damp(p, -ID.v_open(p, "compression")) == pytest.approx(-400.0, rel=1e-12)
    assert round(ID.v_open(p, "rebound"), 3) == 0.150 and round(ID.v_open(p, "compression"), 3) == 0.120
    assert (round(reb[3] / -com[3], 1), round(reb[4] / -com[4], 2)) == (2.4, 2.25)


# ---- 3. the documented numbers, from the records and from the FMU with each .ssv ---------------
# presets/README.md's table: f_damp at 0.5 and 1 m/s (printed digits), valve opening [mm/s]
TABLE = {"paper_conventional_n2": (82.4e3, 3, 330e3, 3, None),
         "paper_conventional_n4": (21.1e3, 3, 84.3e3, 3, None),
         "paper_conventional_n6": (9.72e3, 3, 38.9e3, 3, None),
         "paper_modified_nu0.7": (660.0, 3, 2.58e3, 3, 7.95),
         "paper_modified_nu1.0": (668.0, 3, 2.59e3, 3, 9.50),
         "paper_modified_nu1.5": (683.0, 3, 2.60e3, 3, 11.6),
         "car_front": (1186.0, 4, 1801.0, 4, 150.0),
         "car_front_symmetric": (801.0, 3, 1.20e3, 3, 150.0)}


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
    for name, k_gas in (("paper_modified_nu1.0", 996), ("car_front", 576), ("car_front_symmetric", 576)):
        r = fmpy.simulate_fmu(str(hd_fmu_path), start_time=0.0, stop_time=h, step_size=h, output_interval=h,
                              input=table, start_values=presets.load_preset(name), output=["f_gas", "f_rod", "f"])
        assert round(r["f_gas"][1] / s) == k_gas, name
        preload = r["f"][1] - r["f_rod"][1]
        assert round(preload, 1) == {"paper_modified_nu1.0": 430.4}.get(name, 157.1), name
