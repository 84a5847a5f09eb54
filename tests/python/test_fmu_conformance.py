"""FMI 2.0 conformance of HydraulicDamper.fmu: checkers, simulation against the paper, variable access.

1. fmpy's validation and fmu-manipulation-toolbox's `fmutool -check` accept the FMU (and both
   are shown to reject a deliberately broken copy, so these tests can fail).
2. fmpy.simulate_fmu with a piecewise-constant input table gives the outputs of the paper's
   equations (written out below, independently of the FMU's code) to 1e-9 relative, in both
   relief-valve regimes and without relief, for the default and a non-default parameter set; the
   energy is the sum of lossPower·h over the zero-order-hold steps.
3. Every declared variable can be set and read exactly as its causality and variability allow
   (raw calls through fmu_ctypes, so that statuses are seen instead of exceptions).
"""

import math
import pathlib
import subprocess
import sys
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

import fmu_ctypes as fc

# ---- the interface (docs/interface.md) and the paper's parameter values ----------------------

#: name -> (valueReference, causality, variability, type)
INTERFACE = {
    "s_rel": (1, "input", "continuous", "Real"),
    "v_rel": (2, "input", "continuous", "Real"),
    "u_orifice": (3, "input", "continuous", "Real"),
    "f": (10, "output", "continuous", "Real"),
    "f_gas": (11, "output", "continuous", "Real"),
    "f_damp": (12, "output", "continuous", "Real"),
    "p12": (13, "output", "continuous", "Real"),
    "p32": (14, "output", "continuous", "Real"),
    "p30": (15, "output", "continuous", "Real"),
    "beta": (16, "output", "continuous", "Real"),
    "valve": (17, "output", "discrete", "Integer"),
    "lossPower": (18, "output", "continuous", "Real"),
    "energy": (19, "output", "continuous", "Real"),
    "f_rod": (20, "output", "continuous", "Real"),
    "f_fric": (21, "output", "continuous", "Real"),
    "f_stop": (22, "output", "continuous", "Real"),
    "rho": (100, "parameter", "fixed", "Real"),
    "Cd1": (101, "parameter", "fixed", "Real"),
    "Cd2": (102, "parameter", "fixed", "Real"),
    "A_P": (103, "parameter", "fixed", "Real"),
    "A_R": (104, "parameter", "fixed", "Real"),
    "a1": (105, "parameter", "fixed", "Real"),
    "a2": (106, "parameter", "fixed", "Real"),
    "gamma": (107, "parameter", "fixed", "Real"),
    "V0": (108, "parameter", "fixed", "Real"),
    "p0": (109, "parameter", "fixed", "Real"),
    "n": (110, "parameter", "fixed", "Integer"),
    "relief": (111, "parameter", "fixed", "Boolean"),
    "reliefSplit": (116, "parameter", "fixed", "Boolean"),
    "nu": (112, "parameter", "tunable", "Real"),
    "k": (113, "parameter", "fixed", "Real"),
    "m": (114, "parameter", "fixed", "Real"),
    "X_i": (115, "parameter", "tunable", "Real"),
    "reliefSetting": (120, "parameter", "tunable", "Integer"),
    "p_relief_rebound": (121, "parameter", "tunable", "Real"),
    "p_relief_compression": (122, "parameter", "tunable", "Real"),
    "F_relief_rebound": (123, "parameter", "tunable", "Real"),
    "F_relief_compression": (124, "parameter", "tunable", "Real"),
    "a1_scale_rebound": (125, "parameter", "fixed", "Real"),
    "a1_scale_compression": (126, "parameter", "fixed", "Real"),
    "a2_scale_rebound": (127, "parameter", "fixed", "Real"),
    "a2_scale_compression": (128, "parameter", "fixed", "Real"),
    "c_ls_rebound": (130, "parameter", "fixed", "Real"),
    "c_ls_compression": (131, "parameter", "fixed", "Real"),
    "c_hs_rebound": (132, "parameter", "fixed", "Real"),
    "c_hs_compression": (133, "parameter", "fixed", "Real"),
    "F_friction": (134, "parameter", "fixed", "Real"),
    "v_friction": (135, "parameter", "fixed", "Real"),
    "stops": (140, "parameter", "fixed", "Boolean"),
    "s_rebound_stop": (141, "parameter", "fixed", "Real"),
    "s_bump_stop": (142, "parameter", "fixed", "Real"),
    "k_stop": (143, "parameter", "fixed", "Real"),
    "k3_stop": (144, "parameter", "fixed", "Real"),
    "lambda": (200, "calculatedParameter", "fixed", "Real"),
    "alpha": (201, "calculatedParameter", "fixed", "Real"),
    "p12_limit": (202, "calculatedParameter", "tunable", "Real"),
    "f_preload": (203, "calculatedParameter", "fixed", "Real"),
    "lambda_compression": (210, "calculatedParameter", "fixed", "Real"),
    "alpha_compression": (211, "calculatedParameter", "fixed", "Real"),
    "p12_limit_compression": (212, "calculatedParameter", "tunable", "Real"),
}
VR = {name: row[0] for name, row in INTERFACE.items()}

#: The paper's simulation parameters; n = 2 and nu = 1 (docs/model.md D8), k = k_s and m = m_s
#: (D6); relief on (the modified damper), in the split form (D7): the FMU's start values.
PAPER = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6,
             a2=3.1416e-6, gamma=1.4, V0=1.9e-4, p0=13.7e5, n=2, relief=True, nu=1.0,
             k=16000.0, m=240.0, X_i=1.86e-3, reliefSplit=True)
#: The per-direction relief settings and orifice scales at their start values (symmetric, the
#: relief limit from eq. 15; the direct settings start at the paper's (p12)_o and nu*k*X_i).
PER_DIRECTION = dict(reliefSetting=1, p_relief_rebound=11750.6, p_relief_compression=11750.6,
                     F_relief_rebound=29.76, F_relief_compression=29.76, a1_scale_rebound=1.0,
                     a1_scale_compression=1.0, a2_scale_rebound=1.0, a2_scale_compression=1.0)
PAPER.update(PER_DIRECTION)
#: The terms of docs/model.md D16 at their start values: all off (tests/python/
#: test_damper_terms.py checks their physics).
TERMS = dict(c_ls_rebound=0.0, c_ls_compression=0.0, c_hs_rebound=0.0, c_hs_compression=0.0,
             F_friction=0.0, v_friction=0.01)
PAPER.update(TERMS)
#: The end stops of docs/model.md D17 at their start values: off.
STOPS = dict(stops=False, s_rebound_stop=0.1, s_bump_stop=0.1, k_stop=1.0e5, k3_stop=1.0e7)
PAPER.update(STOPS)

#: A physically valid parameter set in which every value differs from the paper's.
CUSTOM = dict(rho=870.0, Cd1=0.62, Cd2=0.81, A_P=3.1e-3, A_R=4.2e-4, a1=2.2e-6, a2=4.5e-6,
              gamma=1.25, V0=2.4e-4, p0=9.5e5, n=4, relief=True, nu=0.7, k=21000.0, m=310.0,
              X_i=2.4e-3)
#: Values different from the start for the per-direction parameters (tests/python/
#: test_relief_settings.py checks the asymmetric physics; here: settable, stored, derived).
CUSTOM_PER_DIRECTION = dict(reliefSetting=3, p_relief_rebound=2.0e4, p_relief_compression=9.0e3,
                            F_relief_rebound=60.0, F_relief_compression=25.0,
                            a1_scale_rebound=1.3, a1_scale_compression=0.8,
                            a2_scale_rebound=1.6, a2_scale_compression=0.7,
                            c_ls_rebound=800.0, c_ls_compression=350.0, c_hs_rebound=40.0,
                            c_hs_compression=25.0, F_friction=15.0, v_friction=0.03,
                            stops=True, s_rebound_stop=0.12, s_bump_stop=0.09, k_stop=2.5e5,
                            k3_stop=4.0e7)

REAL_OUTPUTS = ["f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower", "energy"]


# ---- the paper's equations, written out independently of the FMU -----------------------------

def sgn(x):
    return (x > 0) - (x < 0)


def paper_parameters(p):
    """lambda (10), alpha (9), (p12)_o (15) and the valve-opening velocity."""
    lam = (p["Cd1"] / p["Cd2"]) ** 2 * (p["n"] * p["a1"] / p["a2"]) ** 2 * (p["A_R"] / p["A_P"]) ** 2
    alpha = p["A_P"] + lam * p["A_R"]
    p12_o = p["nu"] * p["k"] * p["X_i"] / alpha
    # |p12| of eq. (3) reaches (p12)_o at this |v_rel|.
    c3 = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / p["a1"]) ** 2
    v_open = math.sqrt(p12_o / c3)
    return lam, alpha, p12_o, v_open


def paper_outputs(p, s, v):
    """All outputs for displacement z = s and velocity ż = v, from the paper (docs/model.md).

    Eq. (3) and (4) with ż|ż| (D1) and C_d2 in (4) (D2); relief per eq. (11) with the
    valve opening when |p12| of eq. (3) reaches (p12)_o; gas column eq. (5), valid while
    V0 + A_R·z > 0 (D5); beta from eq. (13)/(14); k, m per D6.
    """
    lam, alpha, p12_o, _ = paper_parameters(p)
    n, rho = p["n"], p["rho"]
    p12_eq3 = rho / (2 * n**2 * p["Cd1"] ** 2) * (p["A_P"] / p["a1"]) ** 2 * v * abs(v)
    p32_eq4 = rho / (2 * p["Cd2"] ** 2) * (p["A_R"] / p["a2"]) ** 2 * v * abs(v)
    two_sqrt_mk = 2 * math.sqrt(p["m"] * p["k"])
    if p["relief"] and abs(p12_eq3) >= p12_o and p.get("reliefSplit", True):  # D7's default form
        # The split form of D7: the relief valves bypass the piston only; the foot orifice
        # still carries the rod's flow, eq. (4), and f_d follows eq. (2) without the gas term.
        valve = sgn(v)
        p12 = p12_o * sgn(v)
        p32 = p32_eq4
        f_damp = p12 * p["A_P"] + p32 * p["A_R"]
        beta = f_damp / (two_sqrt_mk * v)                   # (12)
    elif p["relief"] and abs(p12_eq3) >= p12_o:
        valve = sgn(v)
        p12 = p12_o * sgn(v)
        p32 = lam * p12                                    # (10)
        f_damp = alpha * p12_o * sgn(p12)                   # (11)
        beta = alpha * p12_o / (two_sqrt_mk * abs(v))       # (14), second case
    else:
        valve = 0
        p12, p32 = p12_eq3, p32_eq4
        f_damp = p12 * p["A_P"] + p32 * p["A_R"]            # (2) without the gas term, = alpha·p12 (8)
        beta = alpha / two_sqrt_mk * rho / (2 * n**2 * p["Cd1"] ** 2) * (p["A_P"] / p["a1"]) ** 2 * abs(v)  # (13)
    vol = p["V0"] + p["A_R"] * s
    assert vol > 0, "eq. (5) is defined only while V0 + A_R*z > 0"
    p30 = -(vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"] * p["p0"]   # (5)
    f_gas = -p30 * p["A_R"]                                  # (7)
    return dict(f=f_gas + f_damp, f_gas=f_gas, f_damp=f_damp, p12=p12, p32=p32, p30=p30,
                beta=beta, valve=valve, lossPower=f_damp * v)


def assert_close(actual, expected, what, scale=0.0, rel=1e-9):
    """|actual − expected| ≤ rel·max(|expected|, scale); scale covers sums that cancel."""
    tol = rel * max(abs(expected), scale)
    assert math.isfinite(actual) and abs(actual - expected) <= tol, (
        f"{what}: FMU {actual!r}, paper {expected!r} (tolerance {tol:.3g})")


def test_paper_functions_reproduce_the_papers_consistency_relations():
    """Guards the reference itself: eq. (4)/(3) is the constant lambda of eq. (10), and the
    closed-valve damping force of eq. (2) equals alpha·p12 of eqs. (8), (9)."""
    for p in (PAPER, CUSTOM):
        lam, alpha, p12_o, v_open = paper_parameters(p)
        o = paper_outputs(dict(p, relief=False), 0.0, 0.3 * v_open)
        assert o["p32"] / o["p12"] == pytest.approx(lam, rel=1e-13)
        assert o["f_damp"] == pytest.approx(alpha * o["p12"], rel=1e-13)
        assert o["beta"] == pytest.approx(o["f_damp"] / (2 * math.sqrt(p["m"] * p["k"]) * 0.3 * v_open), rel=1e-13)
    # The relief valve of the default damper opens at about 9.5 mm/s.
    assert paper_parameters(PAPER)[3] == pytest.approx(9.5e-3, rel=0.01)


# ---- 1. checkers ------------------------------------------------------------------------------

def fmutool_path():
    p = pathlib.Path(sys.executable).parent / "fmutool"
    if not p.exists():
        pytest.fail(f"fmutool not found next to {sys.executable} (fmu-manipulation-toolbox in requirements.txt)")
    return p


def run_fmutool_check(fmu):
    r = subprocess.run([str(fmutool_path()), "-input", str(fmu), "-check"],
                       capture_output=True, text=True, timeout=120)
    return r.returncode, r.stdout + r.stderr


@pytest.fixture(scope="module")
def broken_fmu(hd_fmu_path, tmp_path_factory):
    """A copy of the FMU whose modelDescription.xml declares an invalid causality."""
    d = tmp_path_factory.mktemp("broken")
    src = d / "src"
    with zipfile.ZipFile(hd_fmu_path) as z:
        z.extractall(src)
    md = src / "modelDescription.xml"
    text = md.read_text()
    assert 'causality="input"' in text
    md.write_text(text.replace('causality="input"', 'causality="inlet"', 1))
    out = d / "broken.fmu"
    with zipfile.ZipFile(out, "w") as z:
        for f in sorted(src.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(src).as_posix())
    return out


def test_fmpy_validation_reports_no_problems(hd_fmu_path):
    problems = validate_fmu(str(hd_fmu_path))
    assert problems == [], "\n".join(problems)


def test_fmpy_validation_detects_a_broken_model_description(broken_fmu):
    problems = validate_fmu(str(broken_fmu))
    assert any("causality" in p for p in problems), problems


def test_fmutool_check_passes(hd_fmu_path):
    rc, out = run_fmutool_check(hd_fmu_path)
    assert rc == 0, out
    lines = out.splitlines()
    assert not [l for l in lines if l.startswith(("ERROR", "WARNING", "FATAL"))], out
    assert "compliant with FMI-2.0" in out, out
    assert "No semantic error" in out, out


def test_fmutool_check_fails_on_a_broken_model_description(broken_fmu):
    rc, out = run_fmutool_check(broken_fmu)
    assert rc != 0, out
    assert any(l.startswith("ERROR") and "causality" in l for l in out.splitlines()), out
    assert "compliant with FMI-2.0" not in out


def test_model_description_declares_the_documented_interface(hd_model_description):
    md = hd_model_description
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.coSimulation.modelIdentifier == "HydraulicDamper"
    assert md.modelExchange is not None and md.modelExchange.modelIdentifier == "HydraulicDamper"
    # the two relief valves and the two end stops (docs/model.md D17)
    assert md.numberOfEventIndicators == 4
    assert [d.variable.name for d in md.derivatives] == ["lossPower"]
    assert [d.variable.derivative.name for d in md.derivatives] == ["energy"]
    got = {v.name: (v.valueReference, v.causality, v.variability, v.type) for v in md.modelVariables}
    assert got == INTERFACE
    starts = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    for name, value in PAPER.items():
        declared = starts[name]
        if isinstance(value, bool):
            assert declared in (("true", "1", True) if value else ("false", "0", False)), (name, declared)
        else:
            assert float(declared) == value, (name, declared, value)
    for v in md.modelVariables:
        if v.causality == "input":
            # the control input u_orifice starts at the passive damper (docs/model.md D18)
            assert float(v.start) == (1.0 if v.name == "u_orifice" else 0.0), v.name
        if v.causality in ("output", "calculatedParameter") and v.name != "energy":
            assert v.start is None, f"{v.name} has causality {v.causality} and must not declare a start"
        if v.name == "energy":
            # The continuous state of Model Exchange: initial = exact, start 0 J.
            assert v.initial == "exact" and float(v.start) == 0.0


#: The allowed range of every bounded parameter, written out from docs/model.md and the
#: variable descriptions: (min, max, min excluded?). FMI min/max are inclusive, so an excluded
#: min is declared and explained in the description.
RANGES = {
    "rho": (0.0, None, True), "Cd1": (0.0, 1.0, True), "Cd2": (0.0, 1.0, True),
    "A_P": (0.0, None, True), "A_R": (0.0, None, True), "a1": (0.0, None, True),
    "a2": (0.0, None, True), "gamma": (1.0, None, False), "V0": (0.0, None, True),
    "p0": (0.0, None, True), "n": (1, None, False), "nu": (0.0, None, True),
    "k": (0.0, None, True), "m": (0.0, None, True), "X_i": (0.0, None, True),
    "reliefSetting": (1, 3, False), "p_relief_rebound": (0.0, None, True),
    "p_relief_compression": (0.0, None, True), "F_relief_rebound": (0.0, None, True),
    "F_relief_compression": (0.0, None, True), "a1_scale_rebound": (0.0, None, True),
    "a1_scale_compression": (0.0, None, True), "a2_scale_rebound": (0.0, None, True),
    "a2_scale_compression": (0.0, None, True), "c_ls_rebound": (0.0, None, False),
    "c_ls_compression": (0.0, None, False), "c_hs_rebound": (0.0, None, False),
    "c_hs_compression": (0.0, None, False), "F_friction": (0.0, None, False),
    "v_friction": (0.0, None, True), "s_rebound_stop": (0.0, None, True),
    "s_bump_stop": (0.0, None, True), "k_stop": (0.0, None, False),
    "k3_stop": (0.0, None, False),
    "u_orifice": (0.05, 2.0, False),
}


def test_min_and_max_are_declared_and_equal_the_ranges(hd_model_description):
    declared = {v.name: v for v in hd_model_description.modelVariables}
    for name, v in declared.items():
        if name in RANGES:
            lo, hi, excluded = RANGES[name]
            assert v.min is not None and float(v.min) == lo, (name, v.min)
            assert (v.max is None) if hi is None else (float(v.max) == hi), (name, v.max)
            if excluded:
                assert "excluded" in v.description, f"{name}: exclusive min not explained"
        else:
            # the other inputs, outputs, Booleans and calculated parameters are unbounded
            assert v.min is None and v.max is None, (name, v.min, v.max)


@pytest.mark.parametrize("name", sorted(RANGES))
def test_the_fmu_enforces_the_declared_bounds(new_slave, name):
    """A value at an inclusive bound is accepted, at an excluded min or beyond a bound refused
    (a refused value puts the instance in the Error state, so each value gets a new instance)."""
    lo, hi, excluded = RANGES[name]
    vr = VR[name]
    is_int = INTERFACE[name][3] == "Integer"

    def status(x):
        sl = new_slave()
        return sl.set_integer([vr], [x]) if is_int else sl.set_real([vr], [x])

    below = lo - 1 if is_int else math.nextafter(lo, -math.inf)
    assert status(lo) == (fc.ERROR if excluded else fc.OK), (name, lo)
    assert status(below) == fc.ERROR, (name, below)
    if hi is not None:
        assert status(hi) == fc.OK, (name, hi)
        above = hi + 1 if is_int else math.nextafter(hi, math.inf)
        assert status(above) == fc.ERROR, (name, hi)


# ---- 2. simulation with fmpy against the paper -----------------------------------------------

H = 1.0 / 1024          # output interval = communication step (binary-exact)
STEPS_PER_SEGMENT = 4
T_SEG = STEPS_PER_SEGMENT * H


def segments_for(p):
    """(s_rel, v_rel) pairs held for T_SEG each: velocities on both sides of the valve opening
    (fractions and multiples of the valve-opening velocity), both signs, zero; displacements in
    compression and extension."""
    v_open = paper_parameters(p)[3]
    factors = [0.0, 0.2, -0.2, 0.9, -0.9, 0.99, -0.99, 1.01, -1.01, 1.5, -1.5, 8.0, -8.0, 60.0, -60.0]
    displacements = [0.0, 0.012, -0.03, 0.1, -0.25, 0.3, -0.004]
    return [(displacements[i % len(displacements)], f * v_open) for i, f in enumerate(factors)]


def input_table(segments):
    rows = []
    for i, (s, v) in enumerate(segments):
        rows.append((i * T_SEG, s, v))
        rows.append(((i + 1) * T_SEG, s, v))
    return np.array(rows, dtype=[("time", np.float64), ("s_rel", np.float64), ("v_rel", np.float64)])


@pytest.mark.parametrize("relief", [True, False, "split"], ids=["relief", "conventional", "split"])
@pytest.mark.parametrize("pset", ["paper", "custom"])
def test_simulate_fmu_matches_the_paper(hd_fmu_path, pset, relief):
    p = dict(PAPER if pset == "paper" else CUSTOM, relief=bool(relief), reliefSplit=relief == "split")
    # the paper's values with the split relief form are the FMU's start values: simulated as they are
    start_values = {} if (pset == "paper" and relief == "split") else {k: v for k, v in p.items()}
    segs = segments_for(p)
    stop = len(segs) * T_SEG
    outputs = ["s_rel", "v_rel", "valve", "lambda", "alpha", "p12_limit"] + REAL_OUTPUTS
    res = fmpy.simulate_fmu(str(hd_fmu_path), start_time=0.0, stop_time=stop, output_interval=H,
                            step_size=H, input=input_table(segs), output=outputs,
                            start_values=start_values)
    n_rows = len(segs) * STEPS_PER_SEGMENT + 1
    assert len(res) == n_rows
    assert np.array_equal(res["time"], np.arange(n_rows) * H)

    lam, alpha, p12_o, _ = paper_parameters(p)
    assert_close(res["lambda"][0], lam, "lambda")
    assert_close(res["alpha"][0], alpha, "alpha")
    assert_close(res["p12_limit"][0], p12_o, "p12_limit")

    regimes = set()
    energy = 0.0
    for i in range(n_rows):
        # fmpy sets the inputs at the start of each step and records after it: row i > 0 shows
        # the outputs for the inputs held over step i−1, i.e. segment (i−1)//4.
        s, v = segs[0] if i == 0 else segs[(i - 1) // STEPS_PER_SEGMENT]
        assert res["s_rel"][i] == s and res["v_rel"][i] == v, (i, res["s_rel"][i], res["v_rel"][i], s, v)
        exp = paper_outputs(p, s, v)
        where = f"{pset}, relief={relief}, t={res['time'][i]}, s_rel={s}, v_rel={v}"
        for name in ("f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower"):
            assert_close(res[name][i], exp[name], f"{name} ({where})")
        assert_close(res["f"][i], exp["f"], f"f ({where})", scale=abs(exp["f_gas"]) + abs(exp["f_damp"]))
        assert res["valve"][i] == exp["valve"], where
        if i > 0:
            energy += exp["lossPower"] * H      # zero-order hold over step i−1
        assert_close(res["energy"][i], energy, f"energy ({where})")
        regimes.add((exp["valve"], v != 0))
    # The input really covers both regimes (and no relief at all when relief=false).
    if relief:
        assert {(0, True), (1, True), (-1, True)} <= regimes
    else:
        assert {r[0] for r in regimes} == {0}


def test_energy_sums_loss_power_over_variable_steps(new_slave):
    """Zero-order hold with steps of different sizes: energy = Σ lossPower(v_k)·h_k."""
    sl = new_slave().initialize()
    t, energy = 0.0, 0.0
    v_open = paper_parameters(PAPER)[3]
    for h, v in [(1e-3, 0.5 * v_open), (2.5e-3, -3 * v_open), (0.125, 1.2 * v_open), (0.03, 40 * v_open),
                 (7e-4, -0.7 * v_open)]:
        assert sl.set_real([VR["v_rel"]], [v]) == fc.OK
        st, (loss,) = sl.get_real([VR["lossPower"]])
        assert st == fc.OK
        assert_close(loss, paper_outputs(PAPER, 0.0, v)["lossPower"], "lossPower")
        assert sl.do_step(t, h) == fc.OK, sl.log
        t += h
        energy += paper_outputs(PAPER, 0.0, v)["lossPower"] * h
        st, (e,) = sl.get_real([VR["energy"]])
        assert st == fc.OK
        assert_close(e, energy, f"energy after t={t}")
    assert energy > 0, "dissipation is positive"


def test_outputs_are_direct_feedthrough_at_the_same_communication_point(new_slave):
    sl = new_slave().initialize()
    for s, v in [(0.05, 0.004), (-0.1, -0.3)]:
        assert sl.set_real([VR["s_rel"], VR["v_rel"]], [s, v]) == fc.OK
        st, vals = sl.get_real([VR[n] for n in REAL_OUTPUTS if n != "energy"])
        assert st == fc.OK
        exp = paper_outputs(PAPER, s, v)
        for name, x in zip([n for n in REAL_OUTPUTS if n != "energy"], vals):
            assert_close(x, exp[name], name, scale=abs(exp["f_gas"]) + abs(exp["f_damp"]))


# ---- 3. variable access as the causality allows ----------------------------------------------

def variables(md, causality=None):
    return [v for v in md.modelVariables if causality is None or v.causality == causality]


SETTERS = {"Real": "set_real", "Integer": "set_integer", "Boolean": "set_boolean"}
GETTERS = {"Real": "get_real", "Integer": "get_integer", "Boolean": "get_boolean"}


def other_value(v):
    """A valid value different from the start, for each settable variable."""
    if v.causality == "input":
        return {"s_rel": 0.0375, "v_rel": -0.0123, "u_orifice": 0.7}[v.name]
    if v.type == "Boolean":
        return not PAPER[v.name]
    value = CUSTOM[v.name] if v.name in CUSTOM else CUSTOM_PER_DIRECTION[v.name]
    return value


def get1(sl, v):
    st, vals = getattr(sl, GETTERS[v.type])([v.valueReference])
    return st, vals[0]


def set1(sl, v, x):
    return getattr(sl, SETTERS[v.type])([v.valueReference], [x])


def last_error(sl):
    errs = sl.messages(status=fc.ERROR)
    assert errs, f"an fmi2Error must be logged; log: {sl.log}"
    return errs[-1]


STATES = ["Instantiated", "InitializationMode", "StepComplete"]


@pytest.mark.parametrize("state", STATES)
def test_inputs_are_settable_before_during_and_after_initialization(new_slave, hd_model_description, state):
    for v in variables(hd_model_description, "input"):
        sl = new_slave().goto(state)
        x = other_value(v)
        assert set1(sl, v, x) == fc.OK, sl.log
        if state == "Instantiated":
            assert sl.setup() == fc.OK and sl.enter_init() == fc.OK
        assert get1(sl, v) == (fc.OK, x)
        # the outputs follow the new input at once (direct feedthrough)
        st, (f,) = sl.get_real([VR["f"]])
        inputs = {"s_rel": 0.0, "v_rel": 0.0, v.name: x}
        exp = paper_outputs(PAPER, inputs["s_rel"], inputs["v_rel"])
        assert st == fc.OK
        assert_close(f, exp["f"], "f", scale=abs(exp["f_gas"]) + abs(exp["f_damp"]))


@pytest.mark.parametrize("state", ["Instantiated", "InitializationMode"])
def test_parameters_are_settable_before_initialization_ends(new_slave, hd_model_description, state):
    params = variables(hd_model_description, "parameter")
    sl = new_slave().goto(state)
    for v in params:
        assert set1(sl, v, other_value(v)) == fc.OK, sl.log
    if state == "Instantiated":
        assert sl.setup() == fc.OK and sl.enter_init() == fc.OK
    assert sl.exit_init() == fc.OK, sl.log
    for v in params:
        st, x = get1(sl, v)
        assert st == fc.OK
        assert x == other_value(v) or (v.type == "Boolean" and bool(x) == other_value(v)), (v.name, x)
    # lambda, alpha and p12_limit are the rebound direction's: the orifice areas times their
    # rebound scales, and with reliefSetting = 3 the limit F_relief_rebound/alpha.
    q = CUSTOM_PER_DIRECTION
    for d in ("rebound", "compression"):
        lam, alpha, _, _ = paper_parameters(dict(CUSTOM, a1=CUSTOM["a1"] * q[f"a1_scale_{d}"],
                                                 a2=CUSTOM["a2"] * q[f"a2_scale_{d}"]))
        p12_o = q[f"F_relief_{d}"] / alpha
        names = ("lambda", "alpha", "p12_limit") if d == "rebound" else (
            "lambda_compression", "alpha_compression", "p12_limit_compression")
        st, got = sl.get_real([VR[n] for n in names])
        assert st == fc.OK
        for x, e, name in zip(got, (lam, alpha, p12_o), names):
            assert_close(x, e, name)


@pytest.mark.parametrize("state", ["StepComplete", "Terminated"])
def test_parameters_are_refused_after_initialization(new_slave, hd_model_description, state):
    """Fixed parameters after initialization, and tunable ones in Terminated (they may change
    only between steps: test_tunable_parameters_change_between_steps)."""
    for v in variables(hd_model_description, "parameter"):
        if v.variability == "tunable" and state == "StepComplete":
            continue
        sl = new_slave().goto(state)
        st, before = get1(sl, v)
        assert st == fc.OK
        assert set1(sl, v, other_value(v)) == fc.ERROR, f"setting parameter {v.name} in {state} must be refused"
        msg = last_error(sl)
        assert f"fmi2Set{v.type}" in msg, msg
        if state == "StepComplete":  # (in Terminated no setter is allowed at all)
            assert v.name in msg, msg
        assert get1(sl, v) == (fc.OK, before), f"{v.name} changed although the set was refused"


def test_tunable_parameters_change_between_steps(new_slave, hd_model_description):
    """nu and X_i are tunable: set between steps, they move the relief limit of eq. (15) at once."""
    tunable = {v.name for v in variables(hd_model_description, "parameter") if v.variability == "tunable"}
    assert tunable == {"nu", "X_i", "reliefSetting", "p_relief_rebound", "p_relief_compression",
                       "F_relief_rebound", "F_relief_compression"}
    p = dict(PAPER)
    sl = new_slave().goto("StepComplete")
    s, v = 0.0, 0.2  # the relief valve is open
    assert sl.set_real([VR["s_rel"], VR["v_rel"]], [s, v]) == fc.OK
    for name, value in [("nu", 0.6), ("X_i", 3.1e-3)]:
        assert sl.set_real([VR[name]], [value]) == fc.OK, sl.log
        p[name] = value
        st, (f_damp,) = sl.get_real([VR["f_damp"]])
        assert st == fc.OK
        assert_close(f_damp, paper_outputs(p, s, v)["f_damp"], f"f_damp after {name} = {value}")


def test_the_state_output_energy_depends_on_the_state_itself(hd_model_description):
    """ModelStructure: the knowns of an Unknown are the inputs, the continuous states and time
    (FMI 2.0 section 2.2.8). The output energy is the continuous state (der(energy) =
    lossPower): it depends on no input, only on itself."""
    md = hd_model_description
    (u,) = [u for u in md.outputs if u.variable.name == "energy"]
    assert [d.name for d in u.dependencies] == ["energy"]
    (der,) = md.derivatives
    assert der.variable.name == "lossPower" and der.variable.derivative.name == "energy"


def test_fixed_variables_keep_their_values_when_every_tunable_changes(new_slave, hd_model_description):
    """FMI 2.0 section 2.2.7: a fixed variable's value does not change after initialization. Each
    tunable parameter set between steps to another valid value (every relief setting in turn)
    leaves every fixed parameter and calculated parameter as it was; the calculated parameters
    that follow a tunable (p12_limit, p12_limit_compression) must therefore be declared tunable,
    and one of them changes here (so the test sees the tunables act)."""
    md = hd_model_description
    fixed = [v for v in md.modelVariables
             if v.causality in ("parameter", "calculatedParameter") and v.variability == "fixed"]
    tunable = [v for v in variables(md, "parameter") if v.variability == "tunable"]
    sl = new_slave().goto("StepComplete")
    before = {v.name: get1(sl, v) for v in fixed}
    limit0 = get1(sl, md.modelVariables[[v.name for v in md.modelVariables].index("p12_limit")])
    for setting in (1, 2, 3):
        for v in tunable:
            value = setting if v.name == "reliefSetting" else other_value(v)
            assert set1(sl, v, value) == fc.OK, (v.name, sl.log)
            for w in fixed:
                assert get1(sl, w) == before[w.name], f"fixed {w.name} changed after {v.name} = {value}"
    limit = get1(sl, md.modelVariables[[v.name for v in md.modelVariables].index("p12_limit")])
    assert limit != limit0


@pytest.mark.parametrize("state", STATES)
def test_outputs_and_calculated_parameters_are_never_settable(new_slave, hd_model_description, state):
    for v in variables(hd_model_description, "output") + variables(hd_model_description, "calculatedParameter"):
        sl = new_slave().goto(state)
        before = get1(sl, v) if state != "Instantiated" else None
        value = {"Real": 1.25, "Integer": 1}[v.type]
        assert set1(sl, v, value) == fc.ERROR, f"{v.causality} {v.name} must not be settable in {state}"
        msg = last_error(sl)
        assert f"fmi2Set{v.type}" in msg and v.name in msg, msg
        if before is not None:
            assert get1(sl, v) == before


@pytest.mark.parametrize("state", ["InitializationMode", "StepComplete", "Terminated"])
def test_every_variable_is_readable_after_initialization(new_slave, hd_model_description, state):
    sl = new_slave().goto(state)
    md = hd_model_description
    for ty in ("Real", "Integer", "Boolean"):
        vs = [v for v in md.modelVariables if v.type == ty]
        st, vals = getattr(sl, GETTERS[ty])([v.valueReference for v in vs])
        assert st == fc.OK, sl.log
        for v, x in zip(vs, vals):
            assert math.isfinite(x), (v.name, x)
            if v.causality == "parameter":
                assert x == PAPER[v.name], (v.name, x)
            if v.causality == "input":
                assert x == (1.0 if v.name == "u_orifice" else 0.0), v.name
            if v.causality == "output" and v.name == "f_rod":
                # the static gas preload p0*A_R alone, pushing the rod out (docs/model.md D11)
                assert x == -PAPER["p0"] * PAPER["A_R"], x
            elif v.causality == "output":
                assert x == 0, f"{v.name} at s_rel = v_rel = 0 and no step taken must be 0, got {x}"
        # one at a time gives the same values
        for v, x in zip(vs, vals):
            assert get1(sl, v) == (fc.OK, x)


def test_getters_and_setters_of_the_wrong_type_are_refused(new_slave, hd_model_description):
    for v in hd_model_description.modelVariables:
        for ty in ("Real", "Integer", "Boolean"):
            if ty == v.type:
                continue
            sl = new_slave().goto("StepComplete")
            st, _ = getattr(sl, GETTERS[ty])([v.valueReference])
            assert st == fc.ERROR, f"fmi2Get{ty} on {v.type} variable {v.name} must fail"
            msg = last_error(sl)
            assert f"fmi2Get{ty}" in msg and str(v.valueReference) in msg, msg
            if v.causality in ("input", "parameter"):
                sl = new_slave().goto("InitializationMode")
                assert set1(sl, type("V", (), {"type": ty, "valueReference": v.valueReference})(),
                            {"Real": 0.5, "Integer": 1, "Boolean": True}[ty]) == fc.ERROR, \
                    f"fmi2Set{ty} on {v.type} variable {v.name} must fail"
                assert f"fmi2Set{ty}" in last_error(sl)
        # there are no String variables
        sl = new_slave().goto("StepComplete")
        assert sl.get_string([v.valueReference])[0] == fc.ERROR
        sl = new_slave().goto("InitializationMode")
        assert sl.set_string([v.valueReference], ["x"]) == fc.ERROR


def test_energy_with_interpolated_inputs_is_the_integral_of_the_loss_power(new_slave):
    """canInterpolateInputs: with dv_rel/dt given by fmi2SetRealInputDerivatives the FMU integrates
    the loss power along the linear velocity of each step, across the valve kinks and v = 0.
    (fmpy 0.3.32's set_input_derivatives=True fails in fmpy itself for two inputs, so the master
    loop is written here.)"""
    from scipy.integrate import quad

    p = PAPER
    v_open = paper_parameters(p)[3]
    n_steps = 64
    T = n_steps * H
    v_a, v_b = -3.0 * v_open, 4.0 * v_open
    slope = (v_b - v_a) / T
    v_of_t = lambda t: v_a + slope * t
    loss = lambda t: paper_outputs(p, 0.0, v_of_t(t))["lossPower"]
    kinks = [(x - v_a) / slope for x in (-v_open, 0.0, v_open)]
    sl = new_slave().initialize(stop=T)
    energy = 0.0
    for i in range(n_steps):
        t = i * H
        assert sl.set_real([VR["v_rel"]], [v_of_t(t)]) == fc.OK
        assert sl.set_real_input_derivatives([VR["v_rel"]], [1], [slope]) == fc.OK
        assert sl.do_step(t, H) == fc.OK, sl.log
        pts = [k for k in kinks if t < k < t + H]
        piece, _ = quad(loss, t, t + H, points=pts or None, epsabs=0.0, epsrel=1e-13, limit=200)
        energy += piece
        st, (e,) = sl.get_real([VR["energy"]])
        assert st == fc.OK
        assert_close(e, energy, f"energy at t={t + H}")
    assert any(0 < k < T for k in kinks)


def test_parameter_changes_in_initialization_mode_reach_the_outputs_at_once(new_slave, hd_model_description):
    """Outputs read in InitializationMode follow every parameter set before them (no stale values)."""
    sl = new_slave().goto("InitializationMode")
    p = dict(PAPER)
    s, v = 0.05, 0.012  # the default relief valve is open at this velocity
    assert sl.set_real([VR["s_rel"], VR["v_rel"]], [s, v]) == fc.OK
    names = [n for n in REAL_OUTPUTS if n != "energy"]
    seen = set()
    by_name = {x.name: x for x in hd_model_description.modelVariables}
    for name in ["rho", "n", "relief", "Cd1", "V0", "gamma", "nu", "A_R", "k", "relief", "a1", "m", "p0"]:
        x = other_value(by_name[name]) if not (name == "relief" and p["relief"] is False) else True
        assert set1(sl, by_name[name], x) == fc.OK, sl.log
        p[name] = x
        st, vals = sl.get_real([VR[n] for n in names])
        assert st == fc.OK, sl.log
        exp = paper_outputs(p, s, v)
        for n_, got in zip(names, vals):
            assert_close(got, exp[n_], f"{n_} after setting {name}", scale=abs(exp["f_gas"]) + abs(exp["f_damp"]))
        assert sl.get_integer([VR["valve"]]) == (fc.OK, [exp["valve"]])
        seen.add(exp["valve"])
    assert seen == {0, 1}, "both valve states occur along the way"
    assert sl.exit_init() == fc.OK


def test_outputs_at_rest_are_not_negative_zero(new_slave):
    """At s_rel = v_rel = 0 every Real output reads +0.0 (no "-0" in tools' displays)."""
    sl = new_slave().initialize()
    names = [n for n in REAL_OUTPUTS if n != "energy"]
    st, vals = sl.get_real([VR[n] for n in names])
    assert st == fc.OK
    for n, x in zip(names, vals):
        assert x == 0.0 and math.copysign(1.0, x) == 1.0, (n, x)


def test_the_documentation_contains_the_model_and_cites_the_paper(hd_fmu_path):
    """documentation/index.html carries docs/model.md (rendered) and the paper's title."""
    with zipfile.ZipFile(hd_fmu_path) as z:
        html = z.read("documentation/index.html").decode("utf-8")
    assert "Analysis of a Modified Passive Hydraulic Damper with Variable Damping Characteristics" in html
    model_md = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "model.md").read_text()
    decisions = [line.split("—")[0].strip("* ") for line in model_md.splitlines() if line.startswith("**D") and " — " in line]
    assert len(decisions) == 18
    for d in decisions:
        assert f"<strong>{d} —" in html, d
    assert "shared/paper" not in html
