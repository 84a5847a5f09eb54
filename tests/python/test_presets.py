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

EXPECTED = ["car_front", "car_front_symmetric", "paper_conventional_n2", "paper_conventional_n4",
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
    orifice areas and the relief setting of the direction of motion (D15)."""
    n, rho = p["n"], p["rho"]
    d = "rebound" if v > 0 else "compression"
    a1, a2 = p["a1"] * p[f"a1_scale_{d}"], p["a2"] * p[f"a2_scale_{d}"]
    c = rho / (2 * n * n * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2                # eq. (3) coefficient
    c_foot = rho / (2 * p["Cd2"] ** 2) * (p["A_R"] / a2) ** 2                   # eq. (4) coefficient
    alpha = p["A_P"] + c_foot / c * p["A_R"]                                      # (9), (10)
    limit = {1: p["nu"] * p["k"] * p["X_i"] / alpha,                              # (15)
             2: p[f"p_relief_{d}"],
             3: p[f"F_relief_{d}"] / alpha}[p["reliefSetting"]]
    p12 = c * v * abs(v)
    if not p["relief"] or abs(p12) < limit:
        f_damp = p["A_P"] * p12 + p["A_R"] * c_foot * v * abs(v)                  # (2), = alpha*p12
    elif p["reliefSplit"]:
        f_damp = p["A_P"] * limit * math.copysign(1, v) + p["A_R"] * c_foot * v * abs(v)
    else:
        f_damp = alpha * limit * math.copysign(1, v)                             # (11)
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


def test_the_asymmetric_car_damper_hits_its_targets(hd_fmu_path):
    """car_front (presets/README.md): rebound 1.0 kN at its knee (0.150 m/s, the rebound valve's
    opening force F_relief_rebound) and 1.8 kN at 1 m/s, compression 0.40 kN at 0.120 m/s and
    0.80 kN at 1 m/s; rebound 2-2.5x compression at 0.5 m/s. The targets are round numbers;
    a1, a2 and the scales are rounded to 3 digits, hence 0.3 %."""
    p = presets.load_preset("car_front")
    vs = [0.05, 0.1, 0.5, 1.0, -0.05, -0.1, -0.5, -1.0]
    res = simulate(hd_fmu_path, p, [(0.0, v) for v in vs])
    f = dict(zip(vs, res["f_damp"][1:]))
    for v in vs:   # the FMU against the formulas written out above
        assert f[v] == pytest.approx(damper_formulas(p, 0.0, v)[0], rel=1e-9)
    assert f[1.0] == pytest.approx(1800, rel=3e-3) and f[-1.0] == pytest.approx(-800, rel=3e-3)
    assert f[0.5] == pytest.approx(1186, rel=3e-3) and f[-0.5] == pytest.approx(-495.7, rel=3e-3)
    assert 2.0 < f[0.5] / -f[-0.5] < 2.5
    # the valves open where f_damp reaches the opening forces (eq. 3 reaches (p12)_o)
    def knee(d):
        a1, a2 = p["a1"] * p[f"a1_scale_{d}"], p["a2"] * p[f"a2_scale_{d}"]
        c = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2
        c_foot = p["rho"] / (2 * p["Cd2"] ** 2) * (p["A_R"] / a2) ** 2
        return math.sqrt(p[f"F_relief_{d}"] / (p["A_P"] * c + p["A_R"] * c_foot))
    assert knee("rebound") == pytest.approx(0.150, rel=3e-3)
    assert knee("compression") == pytest.approx(0.120, rel=3e-3)
    kr, kc = knee("rebound"), knee("compression")
    res = simulate(hd_fmu_path, p, [(0.0, 1.001 * kr), (0.0, 0.999 * kr), (0.0, -1.001 * kc),
                                    (0.0, -0.999 * kc)], extra=["valve"])
    assert list(res["valve"][1:]) == [1, 0, -1, 0]
    fk = res["f_damp"][1:]
    assert fk[0] == pytest.approx(1000.0, rel=3e-3) and fk[2] == pytest.approx(-400.0, rel=3e-3)
