"""The FMI 3.0 FMU (target/fmu/HydraulicDamper-fmi3.fmu): validation, simulation against the
paper and against the FMI 2.0 FMU, the FMI 3.0 state machine through ctypes, derivatives.

The paper's equations are the independent reference of test_fmu_conformance.py
(`paper_outputs`, written out there from the paper, sharing no code with the FMU); this file
writes out the analytic partial derivatives itself.
"""
import ctypes as C
import math
import pathlib
import subprocess

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

import fmu_ctypes as fc
from test_fmu_conformance import (CUSTOM, H, PAPER, REAL_OUTPUTS, STEPS_PER_SEGMENT, VR,
                                  assert_close, input_table, paper_outputs, paper_parameters,
                                  segments_for)

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def fmu3(hd_fmu_path):
    path = hd_fmu_path.with_name(hd_fmu_path.stem + "-fmi3.fmu")
    if not path.is_file():
        subprocess.run(["cargo", "run", "-q", "-p", "build-fmu", "--release"], cwd=ROOT, check=True)
    assert path.is_file(), f"{path} missing"
    return path


@pytest.fixture(scope="session")
def md3(fmu3):
    return fmpy.read_model_description(str(fmu3))


# ---- 1. validation and the interface ---------------------------------------------------------

def test_fmpy_validation_of_the_fmi3_fmu_reports_no_problems(fmu3):
    assert validate_fmu(str(fmu3)) == []


def test_fmi3_interface_matches_the_fmi2_interface_number_for_number(fmu3, md3, hd_model_description):
    md2 = hd_model_description
    assert md3.fmiVersion == "3.0"
    assert md3.coSimulation.modelIdentifier == md3.modelExchange.modelIdentifier == "HydraulicDamper"
    assert md3.instantiationToken != md2.guid
    v2 = {v.name: v for v in md2.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables}
    fmi3_type = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for name, a in v2.items():
        b = v3[name]
        unit = b.declaredType.unit if b.declaredType is not None else b.unit
        assert (b.valueReference, b.causality, b.variability, unit, b.start, b.description) == \
            (a.valueReference, a.causality, a.variability, a.unit, a.start, a.description), name
        assert b.type == fmi3_type[a.type], name
    extra = set(v3) - set(v2)
    indicators = ["z_reboundValve", "z_compressionValve", "z_reboundStop", "z_bumpStop"]
    assert extra == {"time", *indicators}
    assert [z.variable.name for z in md3.eventIndicators] == indicators
    assert len(md3.eventIndicators) == md2.numberOfEventIndicators
    assert [d.variable.name for d in md3.derivatives] == ["lossPower"]
    assert md3.modelExchange.providesAdjointDerivatives and md3.coSimulation.providesAdjointDerivatives
    with zipfile_names(fmu3) as names:
        assert "binaries/x86_64-linux/HydraulicDamper.so" in names
        assert "documentation/index.html" in names


class zipfile_names:
    def __init__(self, path):
        import zipfile
        self.z = zipfile.ZipFile(path)

    def __enter__(self):
        return set(self.z.namelist())

    def __exit__(self, *a):
        self.z.close()


# ---- 2. simulation: the paper, and the FMI 2.0 FMU -----------------------------------------

def simulate(path, p, fmi_type, **kw):
    segs = segments_for(p)
    stop = len(segs) * STEPS_PER_SEGMENT * H
    start_values = {k: v for k, v in p.items()}
    outputs = ["s_rel", "v_rel", "valve"] + REAL_OUTPUTS
    return segs, fmpy.simulate_fmu(str(path), fmi_type=fmi_type, start_time=0.0, stop_time=stop,
                                   output_interval=H, step_size=H, input=input_table(segs),
                                   output=outputs, start_values=start_values, **kw)


@pytest.mark.parametrize("relief", [True, False, "split"], ids=["relief", "conventional", "split"])
def test_fmi3_co_simulation_matches_the_paper_and_the_fmi2_fmu(fmu3, hd_fmu_path, relief):
    p = dict(CUSTOM if relief == "split" else PAPER, relief=bool(relief), reliefSplit=relief == "split")
    segs, r3 = simulate(fmu3, p, "CoSimulation")
    _, r2 = simulate(hd_fmu_path, p, "CoSimulation")
    assert len(r3) == len(r2) == len(segs) * STEPS_PER_SEGMENT + 1
    energy = 0.0
    for i in range(len(r3)):
        s, v = segs[0] if i == 0 else segs[(i - 1) // STEPS_PER_SEGMENT]
        exp = paper_outputs(p, s, v)
        where = f"relief={relief}, t={r3['time'][i]}, s={s}, v={v}"
        for name in ("f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower"):
            assert_close(r3[name][i], exp[name], f"{name} ({where})")
        assert r3["valve"][i] == exp["valve"], where
        if i > 0:
            energy += exp["lossPower"] * H
        assert_close(r3["energy"][i], energy, f"energy ({where})")
    for name in ["valve"] + REAL_OUTPUTS:
        np.testing.assert_allclose(r3[name], r2[name], rtol=1e-12, atol=0, err_msg=name)


def test_fmi3_model_exchange_matches_the_paper_and_the_fmi2_fmu(fmu3, hd_fmu_path):
    p = dict(PAPER, relief=True, reliefSplit=False)
    segs, r3 = simulate(fmu3, p, "ModelExchange", solver="CVode", relative_tolerance=1e-10)
    _, r2 = simulate(hd_fmu_path, p, "ModelExchange", solver="CVode", relative_tolerance=1e-10)
    t_seg = STEPS_PER_SEGMENT * H
    regimes = set()
    checked = 0
    for i, t in enumerate(r3["time"]):
        k = int(round(t / t_seg, 9) // 1)
        if abs(t - k * t_seg) < 1e-9 or k >= len(segs):
            continue            # at an input discontinuity the recorded side is the importer's choice
        s, v = segs[k]
        assert r3["s_rel"][i] == s and r3["v_rel"][i] == v
        exp = paper_outputs(p, s, v)
        for name in ("f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower"):
            assert_close(r3[name][i], exp[name], f"{name} at t={t}")
        assert r3["valve"][i] == exp["valve"], t
        # energy: the integral of the piecewise-constant loss power (solver tolerance)
        e = sum(paper_outputs(p, *segs[j])["lossPower"] for j in range(k)) * t_seg \
            + exp["lossPower"] * (t - k * t_seg)
        assert abs(r3["energy"][i] - e) <= 1e-8 * max(1.0, abs(e)), (t, r3["energy"][i], e)
        regimes.add(exp["valve"])
        checked += 1
    assert checked > 20 and regimes == {-1, 0, 1}
    assert len(r3) == len(r2)
    for name in ["valve"] + REAL_OUTPUTS:
        np.testing.assert_allclose(r3[name], r2[name], rtol=1e-12, atol=1e-12, err_msg=name)


# ---- 3. the FMI 3.0 state machine through ctypes -------------------------------------------

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)
VRA = lambda xs: (C.c_uint32 * len(xs))(*xs)   # noqa: E731


class Lib3:
    def __init__(self, so):
        self.lib = C.CDLL(str(so))
        L = self.lib
        L.fmi3InstantiateCoSimulation.restype = C.c_void_p
        L.fmi3InstantiateCoSimulation.argtypes = [C.c_char_p, C.c_char_p, C.c_char_p, C.c_bool, C.c_bool,
                                                  C.c_bool, C.c_bool, C.c_void_p, C.c_size_t, C.c_void_p,
                                                  LOGGER, C.c_void_p]
        L.fmi3InstantiateModelExchange.restype = C.c_void_p
        L.fmi3InstantiateModelExchange.argtypes = [C.c_char_p, C.c_char_p, C.c_char_p, C.c_bool, C.c_bool,
                                                   C.c_void_p, LOGGER]
        L.fmi3FreeInstance.argtypes = [C.c_void_p]
        L.fmi3FreeInstance.restype = None
        L.fmi3EnterInitializationMode.argtypes = [C.c_void_p, C.c_bool, C.c_double, C.c_double, C.c_bool,
                                                  C.c_double]
        for f in ("ExitInitializationMode", "Terminate", "Reset", "EnterEventMode", "EnterStepMode",
                  "EnterContinuousTimeMode", "EnterConfigurationMode", "ExitConfigurationMode",
                  "EvaluateDiscreteStates"):
            getattr(L, "fmi3" + f).argtypes = [C.c_void_p]
        for f, t in (("Float64", C.c_double), ("Int32", C.c_int32), ("Boolean", C.c_bool),
                     ("Float32", C.c_float), ("UInt8", C.c_uint8), ("Int64", C.c_int64)):
            getattr(L, "fmi3Get" + f).argtypes = [C.c_void_p, C.c_void_p, C.c_size_t, C.POINTER(t), C.c_size_t]
            getattr(L, "fmi3Set" + f).argtypes = [C.c_void_p, C.c_void_p, C.c_size_t, C.POINTER(t), C.c_size_t]
        L.fmi3DoStep.argtypes = [C.c_void_p, C.c_double, C.c_double, C.c_bool, C.POINTER(C.c_bool),
                                 C.POINTER(C.c_bool), C.POINTER(C.c_bool), C.POINTER(C.c_double)]
        for f in ("GetDirectionalDerivative", "GetAdjointDerivative"):
            getattr(L, "fmi3" + f).argtypes = [C.c_void_p, C.c_void_p, C.c_size_t, C.c_void_p, C.c_size_t,
                                               C.POINTER(C.c_double), C.c_size_t, C.POINTER(C.c_double),
                                               C.c_size_t]
        L.fmi3SetTime.argtypes = [C.c_void_p, C.c_double]
        L.fmi3UpdateDiscreteStates.argtypes = [C.c_void_p] + [C.POINTER(C.c_bool)] * 5 + [C.POINTER(C.c_double)]
        L.fmi3GetClock.argtypes = [C.c_void_p, C.c_void_p, C.c_size_t, C.c_void_p]
        L.fmi3GetNumberOfVariableDependencies.argtypes = [C.c_void_p, C.c_uint32, C.POINTER(C.c_size_t)]
        L.fmi3GetVariableDependencies.argtypes = [C.c_void_p, C.c_uint32, C.POINTER(C.c_size_t),
                                                  C.POINTER(C.c_uint32), C.POINTER(C.c_size_t),
                                                  C.POINTER(C.c_int), C.c_size_t]
        L.fmi3GetVersion.restype = C.c_char_p


class Inst3:
    """One FMI 3.0 instance with a logger that records (status, message)."""

    def __init__(self, lib, token, kind="cs", event_mode=False, name=b"hd3"):
        self.lib, self.L, self.log = lib, lib.lib, []
        self.cb = LOGGER(lambda env, st, cat, msg: self.log.append((st, msg.decode())))
        if kind == "cs":
            self.h = self.L.fmi3InstantiateCoSimulation(name, token, None, False, False, event_mode, False,
                                                       None, 0, None, self.cb, None)
        else:
            self.h = self.L.fmi3InstantiateModelExchange(name, token, None, False, False, None, self.cb)

    def call(self, f, *args):
        return getattr(self.L, "fmi3" + f)(self.h, *args)

    def init(self):
        assert self.call("EnterInitializationMode", False, 0.0, 0.0, False, 0.0) == OK
        assert self.call("ExitInitializationMode") == OK

    def set(self, vrs, xs):
        return self.call("SetFloat64", VRA(vrs), len(vrs), (C.c_double * len(xs))(*xs), len(xs))

    def get(self, vrs):
        out = (C.c_double * len(vrs))()
        st = self.call("GetFloat64", VRA(vrs), len(vrs), out, len(vrs))
        return st, list(out)

    def step(self, t, h):
        flags = [C.c_bool(True) for _ in range(3)]
        last = C.c_double(-1.0)
        st = self.call("DoStep", t, h, False, *[C.byref(f) for f in flags], C.byref(last))
        return st, [f.value for f in flags], last.value

    def free(self):
        if self.h:
            self.L.fmi3FreeInstance(self.h)
            self.h = None


@pytest.fixture(scope="session")
def lib3(fmu3, tmp_path_factory):
    d = fc.extract_fmu(fmu3, tmp_path_factory.mktemp("hd3"))
    return Lib3(d / "binaries" / "x86_64-linux" / "HydraulicDamper.so")


@pytest.fixture
def new3(lib3, md3):
    made = []

    def make(**kw):
        i = Inst3(lib3, md3.instantiationToken.encode(), **kw)
        made.append(i)
        return i
    yield make
    for i in made:
        i.free()


def test_version_and_instantiation_checks(lib3, new3):
    assert lib3.lib.fmi3GetVersion() == b"3.0"
    bad = Inst3(lib3, b"{not-the-token}")
    assert not bad.h and "instantiationToken" in bad.log[-1][1]
    ev = new3(event_mode=True)
    assert not ev.h and "eventModeUsed" in ev.log[-1][1]
    assert new3().h and new3(kind="me").h


def test_co_simulation_step_reports_its_outputs_truthfully(new3):
    i = new3()
    i.init()
    v = 0.5
    assert i.set([VR["v_rel"]], [v]) == OK
    st, flags, last = i.step(0.0, 1e-3)
    assert st == OK and flags == [False, False, False] and last == 1e-3
    st, (e,) = i.get([VR["energy"]])
    exp = paper_outputs(dict(PAPER, relief=True), 0.0, v)
    assert_close(e, exp["lossPower"] * 1e-3, "energy")
    # a step from the wrong time: fmi3Error, and lastSuccessfulTime stays where the FMU is
    st, _, last = i.step(0.5, 1e-3)
    assert st == ERROR and last == 1e-3 and "fmi3DoStep" in i.log[-1][1]


@pytest.mark.parametrize("call,args,state", [
    ("DoStep", None, "instantiated"),
    ("ExitInitializationMode", (), "instantiated"),
    ("EnterInitializationMode", (False, 0.0, 0.0, False, 0.0), "step"),
    ("EnterEventMode", (), "step"),          # no event mode in Co-Simulation
    ("EnterStepMode", (), "step"),
    ("EnterContinuousTimeMode", (), "step"),  # a Model Exchange function
    ("SetTime", (0.1,), "step"),
])
def test_co_simulation_calls_in_the_wrong_state_are_refused(new3, call, args, state):
    i = new3()
    if state == "step":
        i.init()
    if call == "DoStep":
        st = i.step(0.0, 1e-3)[0]
    else:
        st = i.call(call, *args)
    assert st == ERROR
    assert i.log and i.log[-1][0] == ERROR and ("fmi3" + call) in i.log[-1][1], i.log


def test_model_exchange_state_machine(new3):
    i = new3(kind="me")
    i.init()                                         # -> Event Mode
    assert i.call("SetTime", 0.1) == ERROR           # only in Continuous-Time Mode
    assert "fmi3SetTime" in i.log[-1][1]
    i = new3(kind="me")
    i.init()
    assert i.call("EnterContinuousTimeMode") == OK
    assert i.call("SetTime", 0.1) == OK
    assert i.call("EnterContinuousTimeMode") == ERROR   # not from Continuous-Time Mode
    i = new3(kind="me")
    i.init()
    assert i.step(0.0, 1e-3)[0] == ERROR             # a Co-Simulation function
    assert "Co-Simulation function" in i.log[-1][1]
    # the parameters are fixed after initialization, and Int32 setters are refused in CT mode
    i = new3(kind="me")
    i.init()
    n = C.c_int32(3)
    assert i.call("SetInt32", VRA([VR["n"]]), 1, C.byref(n), 1) == ERROR
    # after fmi3Error the FMU is in the Terminated-like error state: getters still work,
    # Terminate is refused, Reset recovers
    st, (f,) = i.get([VR["f"]])
    assert st == OK and math.isfinite(f)
    assert i.call("Terminate") == ERROR
    assert i.call("Reset") == OK
    i.init()


def test_bad_values_change_nothing_and_name_the_function(new3):
    i = new3()
    i.init()
    assert i.set([VR["v_rel"]], [0.2]) == OK
    assert i.set([VR["v_rel"], VR["s_rel"]], [0.3, float("nan")]) == ERROR
    assert "fmi3SetFloat64" in i.log[-1][1] and "s_rel" in i.log[-1][1]
    i = new3()
    i.init()
    assert i.set([VR["v_rel"]], [0.2]) == OK
    # nValues must equal nValueReferences
    out = (C.c_double * 2)()
    assert i.call("GetFloat64", VRA([VR["f"]]), 1, out, 2) == ERROR
    assert "nValues" in i.log[-1][1]
    # NULL arrays
    i = new3()
    i.init()
    assert i.call("GetFloat64", None, 1, out, 1) == ERROR
    assert "valueReferences" in i.log[-1][1]


@pytest.mark.parametrize("func", ["GetFloat32", "SetUInt8", "GetInt64"])
def test_getters_of_types_without_variables_return_error_naming_the_function(new3, func):
    i = new3()
    i.init()
    ctype = {"GetFloat32": C.c_float, "SetUInt8": C.c_uint8, "GetInt64": C.c_int64}[func]
    buf = (ctype * 1)()
    assert i.call(func, VRA([VR["f"]]), 1, buf, 1) == ERROR
    assert ("fmi3" + func) in i.log[-1][1]
    j = new3()
    j.init()
    assert j.call(func, VRA([]), 0, buf, 0) == OK


@pytest.mark.parametrize("func,args", [
    ("GetClock", (None, 0, None)),
    ("EnterConfigurationMode", ()),
    ("EvaluateDiscreteStates", ()),
])
def test_unsupported_features_return_error_with_a_message(new3, func, args):
    i = new3()
    assert i.call(func, *args) == ERROR
    assert ("fmi3" + func) in i.log[-1][1] and "not supported" in i.log[-1][1]


def test_event_indicators_and_time_are_variables(new3, md3):
    i = new3(kind="me")
    i.init()
    v = 0.004
    assert i.set([VR["v_rel"]], [v]) == OK
    z_vrs = [z.variable.valueReference for z in md3.eventIndicators]
    st, z = i.get(z_vrs + [0])
    v_open = paper_parameters(dict(PAPER))[3]
    assert st == OK
    assert_close(z[0], v - v_open, "z0")
    assert_close(z[1], v + v_open, "z1")
    assert z[2:4] == [1.0, 1.0]                # the end stops' (off: constant 1, D17)
    assert z[4] == 0.0                         # time
    assert i.set([z_vrs[0]], [1.0]) == ERROR and "local" in i.log[-1][1]


def test_variable_dependencies_follow_the_model_structure(new3, md3):
    i = new3()
    by_vr = {u.variable.valueReference: u for u in md3.outputs}
    for vr, u in by_vr.items():
        n = C.c_size_t(99)
        assert i.call("GetNumberOfVariableDependencies", vr, C.byref(n)) == OK
        deps = sorted(d.valueReference for d in u.dependencies)
        assert n.value == len(deps), u.variable.name
        k = n.value
        e, ind, ei, kinds = (C.c_size_t * k)(), (C.c_uint32 * k)(), (C.c_size_t * k)(), (C.c_int * k)()
        assert i.call("GetVariableDependencies", vr, e, ind, ei, kinds, k) == OK
        assert sorted(ind) == deps and all(x == 5 for x in kinds)   # fmi3Dependent


# ---- 4. directional and adjoint derivatives against the analytic formulas -----------------

def analytic_partials(p, s, v):
    """∂/∂s_rel and ∂/∂v_rel of (f, f_gas, f_damp, p12, lossPower), differentiated by hand from
    eqs. (3), (5), (7), (8), (11): d(v|v|)/dv = 2|v|; 0 in v while the relief valve limits in
    eq. (11) as printed; in the split form (docs/model.md D7, the default) an open valve leaves the
    foot orifice's A_R·λ·c3·v|v|."""
    lam, alpha, p12_o, v_open = paper_parameters(p)
    c3 = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / p["a1"]) ** 2
    vol = p["V0"] + p["A_R"] * s
    # p30 = -(1 - (V0/vol)^γ) p0  =>  dp30/ds = -γ p0 V0^γ A_R / vol^(γ+1); f_gas = -A_R p30
    dp30_ds = -p["gamma"] * p["p0"] * p["V0"] ** p["gamma"] * p["A_R"] / vol ** (p["gamma"] + 1)
    dfgas_ds = -p["A_R"] * dp30_ds
    limited = p["relief"] and abs(v) >= v_open
    dp12_dv = 0.0 if limited else 2 * c3 * abs(v)
    dfdamp_dv = alpha * dp12_dv
    fdamp = alpha * (p12_o * math.copysign(1, v) if limited else c3 * v * abs(v))
    if limited and p.get("reliefSplit", True):
        foot = p["A_R"] * lam * c3
        dfdamp_dv = 2 * foot * abs(v)
        fdamp = p["A_P"] * p12_o * math.copysign(1, v) + foot * v * abs(v)
    return {
        VR["f"]: (dfgas_ds, dfdamp_dv), VR["f_gas"]: (dfgas_ds, 0.0), VR["f_damp"]: (0.0, dfdamp_dv),
        VR["p12"]: (0.0, dp12_dv), VR["lossPower"]: (0.0, fdamp + v * dfdamp_dv),
    }


@pytest.mark.parametrize("kind", ["cs", "me"])
@pytest.mark.parametrize("v_factor", [0.5, -0.7, 3.0, -20.0])
def test_directional_and_adjoint_derivatives_match_the_analytic_formulas(new3, kind, v_factor):
    p = dict(PAPER, relief=True)
    s, v = 0.02, v_factor * paper_parameters(p)[3]
    i = new3(kind=kind)
    i.init()
    assert i.set([VR["s_rel"], VR["v_rel"]], [s, v]) == OK
    if kind == "me":
        # the valve is a discrete state: it follows v_rel at the event update
        flags = [C.c_bool() for _ in range(5)]
        t_next = C.c_double()
        assert i.call("UpdateDiscreteStates", *[C.byref(f) for f in flags], C.byref(t_next)) == OK
        assert [f.value for f in flags] == [False] * 5
    exp = analytic_partials(p, s, v)
    unknowns = list(exp)
    knowns = [VR["s_rel"], VR["v_rel"]]
    J = np.array([exp[u] for u in unknowns])                  # rows: unknowns, cols: knowns
    seed_k = [0.3, -1.7]
    out = (C.c_double * len(unknowns))()
    assert i.call("GetDirectionalDerivative", VRA(unknowns), len(unknowns), VRA(knowns), 2,
                  (C.c_double * 2)(*seed_k), 2, out, len(unknowns)) == OK
    np.testing.assert_allclose(list(out), J @ seed_k, rtol=1e-9, atol=1e-9 * np.abs(J).max())
    seed_u = [1.0, -2.0, 0.5, 3.0, 0.25]
    sens = (C.c_double * 2)()
    assert i.call("GetAdjointDerivative", VRA(unknowns), len(unknowns), VRA(knowns), 2,
                  (C.c_double * len(seed_u))(*seed_u), len(seed_u), sens, 2) == OK
    np.testing.assert_allclose(list(sens), np.array(seed_u) @ J, rtol=1e-9, atol=1e-9 * np.abs(J).max())
    # the lengths must agree (nSeed = nUnknowns for the adjoint)
    assert i.call("GetAdjointDerivative", VRA(unknowns), len(unknowns), VRA(knowns), 2,
                  (C.c_double * 2)(*seed_k), 2, sens, 2) == ERROR
    assert "fmi3GetAdjointDerivative" in i.log[-1][1]


# ---- 5. NULL instances and FMU states ----------------------------------------------------------

def test_null_instances_get_error_and_free_of_null_is_ignored(lib3):
    L = lib3.lib
    out = (C.c_double * 1)()
    assert L.fmi3GetFloat64(None, VRA([VR["f"]]), 1, out, 1) == ERROR
    assert L.fmi3ExitInitializationMode(None) == ERROR
    assert L.fmi3EnterConfigurationMode(None) == ERROR
    L.fmi3FreeInstance(None)       # the standard: ignored


def test_fmu_state_round_trip_through_serialization_is_bit_identical(lib3, new3):
    L = lib3.lib
    L.fmi3GetFMUState.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
    L.fmi3SetFMUState.argtypes = [C.c_void_p, C.c_void_p]
    L.fmi3FreeFMUState.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
    L.fmi3SerializedFMUStateSize.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(C.c_size_t)]
    L.fmi3SerializeFMUState.argtypes = [C.c_void_p, C.c_void_p, C.c_void_p, C.c_size_t]
    L.fmi3DeserializeFMUState.argtypes = [C.c_void_p, C.c_void_p, C.c_size_t, C.POINTER(C.c_void_p)]
    a = new3()
    a.init()
    a.set([VR["s_rel"], VR["v_rel"]], [0.01, 0.3])
    assert a.step(0.0, 0.01)[0] == OK
    s = C.c_void_p()
    assert a.call("GetFMUState", C.byref(s)) == OK and s.value
    n = C.c_size_t()
    assert a.call("SerializedFMUStateSize", s, C.byref(n)) == OK
    buf = (C.c_uint8 * n.value)()
    assert a.call("SerializeFMUState", s, buf, n.value) == OK
    a.set([VR["v_rel"]], [-0.2])
    _, ref = a.step(0.01, 0.01)[0], a.get(REAL_VRS)[1]
    # another instance restores the bytes and continues identically
    b = new3()
    s2 = C.c_void_p()
    assert b.call("DeserializeFMUState", buf, n.value, C.byref(s2)) == OK
    assert b.call("SetFMUState", s2) == OK
    b.set([VR["v_rel"]], [-0.2])
    assert b.step(0.01, 0.01)[0] == OK
    assert b.get(REAL_VRS)[1] == ref
    assert b.call("FreeFMUState", C.byref(s2)) == OK and not s2.value
    # a flipped byte is refused with a message
    buf[20] ^= 0x01
    s3 = C.c_void_p()
    assert b.call("DeserializeFMUState", buf, n.value, C.byref(s3)) == ERROR
    assert "fmi3DeserializeFMUState" in b.log[-1][1]


REAL_VRS = [VR[n] for n in REAL_OUTPUTS]
