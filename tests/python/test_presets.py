"""The damper presets (presets/*.ssv) and their reader (rig/quartercar/presets.py).

1. Every preset is a schema-valid SSP 1.0 parameter set (fmpy's SSP reader validates it against
   the SSV XSD) and quartercar.presets reads the same values as fmpy's reader.
2. Every preset fits the FMU: each name is a parameter of the modelDescription, of its type and
   unit, inside min/max (and strictly above a min the description calls excluded), and the
   preset sets every parameter (so it does not depend on start values).
3. Each preset simulates in fmpy (start_values) and its forces equal the damper formulas written
   out below, independently of the FMU; the headline numbers of docs/model.md and
   presets/README.md are checked by hand values.
"""
import math

import fmpy
import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssv as fmpy_read_ssv

from quartercar import presets

EXPECTED = ["car_front", "car_front_symmetric", "car_rear", "paper_conventional_n2", "paper_conventional_n4",
            "paper_conventional_n6", "paper_modified_nu0.7", "paper_modified_nu1.0",
            "paper_modified_nu1.5"]


def test_the_presets_folder_holds_the_documented_presets():
    assert presets.list_presets() == EXPECTED


@pytest.mark.parametrize("name", EXPECTED)
def test_preset_is_valid_ssv_and_reads_like_fmpys_reader(name):
    path = presets.preset_path(name)
    ps = fmpy_read_ssv(str(path), validate=True)      # raises if the XSD rejects the file
    assert ps.name == name
    theirs = {}
    for p in ps.parameters:
        if p.type == "Real":
            theirs[p.name] = float(p.value)
        elif p.type == "Integer":
            theirs[p.name] = int(p.value)
        else:
            assert p.type == "Boolean"
            theirs[p.name] = p.value in ("true", "1")
    ours = presets.load_preset(name)
    assert ours == theirs
    assert all(type(ours[k]) is type(theirs[k]) for k in ours)


@pytest.mark.parametrize("name", EXPECTED)
def test_preset_fits_the_model_description(name, hd_model_description):
    values, units, _ = presets.read_ssv(presets.preset_path(name))
    assert presets.check_against_model_description(values, hd_model_description, units) == []
    params = {v.name: v for v in hd_model_description.modelVariables if v.causality == "parameter"}
    assert set(values) == set(params), "a preset sets every parameter"
    for k, v in params.items():
        if v.min is not None and "excluded" in v.description:
            assert values[k] > float(v.min), (k, values[k])


def test_the_checker_finds_what_is_wrong(hd_model_description):
    """Planted faults: an unknown name, an output, a value out of range, a wrong type, a unit."""
    good = presets.load_preset("paper_conventional_n2")
    md = hd_model_description
    assert presets.check_against_model_description(dict(good, Cd1=1.5), md)[0].startswith("Cd1 = 1.5 is above max")
    assert presets.check_against_model_description(dict(good, gamma=0.9), md)[0].startswith("gamma = 0.9 is below min")
    assert "no such variable" in presets.check_against_model_description(dict(good, zeta=1.0), md)[0]
    assert "not parameter" in presets.check_against_model_description(dict(good, f=1.0), md)[0]
    assert "for a Integer" in presets.check_against_model_description(dict(good, n=2.0), md)[0]
    assert "unit" in presets.check_against_model_description(good, md, {"rho": "g/cm3"})[0]


def test_the_reader_refuses_malformed_files(tmp_path):
    text = presets.preset_path("paper_conventional_n2").read_text()
    cases = {
        "namespace": text.replace("SSP1/SystemStructureParameterValues", "SSP2/Other"),
        "unit": text.replace('unit="kg/m3"', 'unit="g/cm3"'),
        "duplicate": text.replace('<ssv:Parameter name="Cd2">', '<ssv:Parameter name="Cd1">'),
        "boolean": text.replace('<ssv:Boolean value="false"/>', '<ssv:Boolean value="no"/>'),
        "version": text.replace('version="1.0"', 'version="2.0"'),
    }
    for what, bad in cases.items():
        f = tmp_path / f"{what}.ssv"
        f.write_text(bad)
        with pytest.raises(presets.PresetError):
            presets.read_ssv(f)
    with pytest.raises(FileNotFoundError, match="available"):
        presets.preset_path("no_such_preset")


# ---- 3. simulation against the formulas --------------------------------------------------------

def damper_formulas(p, s, v):
    """f_damp and f_gas of docs/model.md, eqs. (3)-(11), (15) and the split form (D7), with the
    orifice areas and the relief setting of the direction of motion (D15) and the low-speed damping
    and blow-off slope of D16 (f_fric is a separate output, not in f_damp)."""
    n, rho = p["n"], p["rho"]
    d = "rebound" if v > 0 else "compression"
    a1, a2 = p["a1"] * p[f"a1_scale_{d}"], p["a2"] * p[f"a2_scale_{d}"]
    c = rho / (2 * n * n * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2                # eq. (3) coefficient
    c_foot = rho / (2 * p["Cd2"] ** 2) * (p["A_R"] / a2) ** 2                   # eq. (4) coefficient
    alpha = p["A_P"] + c_foot / c * p["A_R"]                                      # (9), (10)
    limit = {1: p["nu"] * p["k"] * p["X_i"] / alpha,                              # (15)
             2: p[f"p_relief_{d}"],
             3: p[f"F_relief_{d}"] / alpha}[p["reliefSetting"]]
    b = p[f"c_ls_{d}"] / alpha
    p12 = c * v * abs(v) + b * v                                                  # D16: + (c_ls/alpha) v
    v_open = (math.sqrt(b * b + 4 * c * limit) - b) / (2 * c)                     # c v^2 + b v = limit
    chs, u, sg = p[f"c_hs_{d}"], abs(v), math.copysign(1, v)
    if not p["relief"] or abs(p12) < limit:
        f_damp = alpha * p12                                                      # (2), = A_P p12 + A_R p32
    elif p["reliefSplit"]:
        f_damp = (p["A_P"] * sg * min(abs(p12), limit + chs / p["A_P"] * (u - v_open))
                  + p["A_R"] * (c_foot / c) * p12)
    else:
        f_damp = alpha * sg * min(abs(p12), limit + chs / alpha * (u - v_open))   # (11) with c_hs
    vol = p["V0"] + p["A_R"] * s
    f_gas = (vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"] * p["p0"] * p["A_R"]  # (5), (7)
    return f_damp, f_gas


POINTS = [(0.0, 0.0), (0.0, 0.005), (0.01, -0.02), (-0.03, 0.1), (0.02, -0.25), (0.0, 0.5),
          (-0.05, -0.5), (0.04, 1.0), (0.0, -1.0)]


def simulate(fmu, start_values, points, extra=()):
    h = 1.0 / 64
    rows = []
    for i, (s, v) in enumerate(points):
        rows += [(i * h, s, v), ((i + 1) * h, s, v)]
    table = np.array(rows, dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    return fmpy.simulate_fmu(str(fmu), start_time=0.0, stop_time=len(points) * h, step_size=h,
                             output_interval=h, input=table, start_values=start_values,
                             output=["s_rel", "v_rel", "f_damp", "f_gas", "f", *extra])


@pytest.mark.parametrize("name", EXPECTED)
def test_preset_simulates_and_matches_the_formulas(name, hd_fmu_path):
    p = presets.load_preset(name)
    res = simulate(hd_fmu_path, p, POINTS)
    for i in range(1, len(res)):
        s, v = POINTS[i - 1]
        assert (res["s_rel"][i], res["v_rel"][i]) == (s, v)
        f_damp, f_gas = damper_formulas(p, s, v)
        assert res["f_damp"][i] == pytest.approx(f_damp, rel=1e-9, abs=1e-9), (name, s, v)
        assert res["f_gas"][i] == pytest.approx(f_gas, rel=1e-9, abs=1e-9), (name, s, v)
        assert res["f"][i] == pytest.approx(f_damp + f_gas, rel=1e-9, abs=1e-9)


def force(fmu, name, v):
    return simulate(fmu, presets.load_preset(name), [(0.0, v)])["f_damp"][1]


def test_headline_numbers(hd_fmu_path):
    """Hand values of docs/model.md and presets/README.md (4 significant digits)."""
    fmu = hd_fmu_path
    assert force(fmu, "paper_conventional_n2", 0.5) == pytest.approx(82.39e3, rel=5e-4)
    assert force(fmu, "paper_conventional_n4", 0.5) == pytest.approx(21.08e3, rel=5e-4)
    assert force(fmu, "paper_conventional_n6", 0.5) == pytest.approx(9.722e3, rel=5e-4)
    # split form: A_P*(p12)_o + A_R*p32 = 29.53*nu N + 2556 N s²/m² * v²
    assert force(fmu, "paper_modified_nu1.0", 0.5) == pytest.approx(668.4, rel=5e-4)
    assert force(fmu, "paper_modified_nu1.0", 1.0) == pytest.approx(2585, rel=5e-4)
    assert force(fmu, "paper_modified_nu0.7", 1.0) == pytest.approx(2576, rel=5e-4)
    assert force(fmu, "paper_modified_nu1.5", -1.0) == pytest.approx(-2600, rel=5e-4)
    # the car-sized damper: about 0.80 kN at 0.5 m/s and 1.20 kN at 1 m/s, symmetric
    car = [force(fmu, "car_front_symmetric", v) for v in (0.5, 1.0, -0.5, -1.0)]
    assert car[0] == pytest.approx(801.4, rel=5e-4) and car[1] == pytest.approx(1201.5, rel=5e-4)
    assert car[2] == -car[0] and car[3] == -car[1]


# presets/README.md, "car_front and car_rear": the documented targets per direction:
# (c_ls [N s/m], knee v_o [m/s], opening force F_o [N], F at 1 m/s [N], foot-orifice term Q_foot [N s^2/m^2])
CAR_TARGETS = {
    "car_front": {"rebound": (5000.0, 0.130, 750.0, 1400.0, 60.0),
                  "compression": (2000.0, 0.100, 230.0, 600.0, 40.0)},
    "car_rear": {"rebound": (4000.0, 0.150, 700.0, 1250.0, 60.0),
                 "compression": (1500.0, 0.120, 210.0, 480.0, 40.0)},
}
# the documented forces at 0.5 m/s (rebound, compression)
CAR_AT_05 = {"car_front": (1015.0, -386.0), "car_rear": (916.0, -319.0)}


@pytest.mark.parametrize("name", sorted(CAR_TARGETS))
def test_the_car_dampers_hit_their_targets(name, hd_fmu_path):
    """car_front / car_rear (presets/README.md): every number of the preset derived again from the
    documented targets (the split form above the knee: A_P*(p12)_o + c_hs*(v - v_o) + A_R*lam*p12_raw,
    below it c_ls*v + Q*v^2), then the FMU's forces against the targets. a1, a2, the scales and
    c_hs are rounded to 3 digits in the file, hence 0.5 %."""
    p = presets.load_preset(name)
    assert p["reliefSetting"] == 3 and p["relief"] and p["reliefSplit"] and p["F_friction"] == 0.0
    rho, ap, ar = p["rho"], p["A_P"], p["A_R"]
    derived = {}
    for d, (cls, vo, fo, f1, qf) in CAR_TARGETS[name].items():
        q = (fo - cls * vo) / vo ** 2                  # F_o = c_ls v_o + Q v_o^2
        a2 = ar * math.sqrt(rho * ar / (2 * p["Cd2"] ** 2 * qf))     # Q_foot = A_R rho/(2 Cd2^2) (A_R/a2)^2
        c = (q - qf) / ap                              # Q = A_P c + Q_foot
        a1 = ap / (p["n"] * p["Cd1"]) * math.sqrt(rho / (2 * c))    # c = rho/(2 n^2 Cd1^2) (A_P/a1)^2
        alpha = ap * q / (q - qf)
        chs = (f1 - fo * ap / alpha - qf - (1 - ap / alpha) * cls) / (1 - vo)
        derived[d] = (a1, a2, chs, fo / alpha)
        assert p[f"c_ls_{d}"] == cls and p[f"F_relief_{d}"] == fo
        assert p[f"c_hs_{d}"] == pytest.approx(chs, rel=5e-3)
        assert p[f"p_relief_{d}"] == pytest.approx(fo / alpha, rel=5e-4)
    assert p["a1"] == pytest.approx(derived["rebound"][0], rel=5e-3)
    assert p["a2"] == pytest.approx(derived["rebound"][1], rel=5e-3)
    assert p["a1_scale_rebound"] == 1.0 and p["a2_scale_rebound"] == 1.0
    assert p["a1"] * p["a1_scale_compression"] == pytest.approx(derived["compression"][0], rel=1e-2)
    assert p["a2"] * p["a2_scale_compression"] == pytest.approx(derived["compression"][1], rel=1e-2)
    vs = [0.01, 0.05, 0.1, 0.5, 1.0, -0.01, -0.05, -0.1, -0.5, -1.0]
    res = simulate(hd_fmu_path, p, [(0.0, v) for v in vs], extra=["valve"])
    f = dict(zip(vs, res["f_damp"][1:]))
    for v in vs:   # the FMU against the formulas written out above
        assert f[v] == pytest.approx(damper_formulas(p, 0.0, v)[0], rel=1e-9)
    for d, sg in (("rebound", 1), ("compression", -1)):
        cls, vo, fo, f1, qf = CAR_TARGETS[name][d]
        assert f[sg * 1.0] == pytest.approx(sg * f1, rel=5e-3)
        assert f[sg * 0.01] == pytest.approx(sg * (cls * 0.01 + (fo - cls * vo) / vo ** 2 * 1e-4), rel=5e-3)
    # 0.5 m/s from the targets (above the knee) and the documented values there; compression a third to a half of rebound (0.5 and 1 m/s)
    for d, sg in (("rebound", 1), ("compression", -1)):
        cls, vo, fo, f1, qf = CAR_TARGETS[name][d]
        _, _, chs, po = derived[d]
        ratio = po * ap / fo          # A_P/alpha
        f05 = fo * ratio + chs * (0.5 - vo) + qf * 0.25 + (1 - ratio) * cls * 0.5
        assert f[sg * 0.5] == pytest.approx(sg * f05, rel=5e-3)
    assert f[0.5] == pytest.approx(CAR_AT_05[name][0], abs=1.5) and f[-0.5] == pytest.approx(CAR_AT_05[name][1], abs=1.5)
    for v in (0.5, 1.0):
        assert 1 / 3 <= -f[-v] / f[v] <= 1 / 2
    # linear at low speed: the secant slope at 0.01 m/s is the c_ls within 2 %
    assert f[0.01] / 0.01 == pytest.approx(p["c_ls_rebound"], rel=0.02)
    # the valves open at the documented knees (within the 3-digit rounding), where f_damp = F_o
    for d, sg in (("rebound", 1), ("compression", -1)):
        cls, vo, fo, f1, qf = CAR_TARGETS[name][d]
        r = simulate(hd_fmu_path, p, [(0.0, sg * 1.005 * vo), (0.0, sg * 0.995 * vo)], extra=["valve"])
        assert list(r["valve"][1:]) == [sg, 0]
        assert abs(r["f_damp"][1]) == pytest.approx(fo, rel=5e-3)
    # digressive: the slope above the knee is below a sixth of the slope just below it
    h = 1e-4
    for d, sg in (("rebound", 1), ("compression", -1)):
        vo = CAR_TARGETS[name][d][1]
        r = simulate(hd_fmu_path, p, [(0.0, sg * (0.99 * vo - h)), (0.0, sg * 0.99 * vo),
                                      (0.0, sg * 1.5 * vo), (0.0, sg * (1.5 * vo + h))])
        k_below = abs(r["f_damp"][2] - r["f_damp"][1]) / h
        k_above = abs(r["f_damp"][4] - r["f_damp"][3]) / h
        assert k_above < k_below / 6, (d, k_below, k_above)
