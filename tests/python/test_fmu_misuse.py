"""Misuse of HydraulicDamper.so through the raw FMI 2.0 C functions (fmu_ctypes).

What the FMI 2.0 standard and the project's rules require of a robust FMU:
NULL components and arrays, unknown value references, wrong types and wrong calling sequences are
answered with fmi2Error and a logged message naming the function, never a crash; after fmi2Error
only the permitted calls work and fmi2Reset recovers; invalid input and parameter values (NaN,
±inf, non-physical ones) are refused with a message naming the variable, the value and the
allowed range, leaving the previous values in place; fmi2Instantiate refuses what it cannot
serve; log messages reach the (variadic) logger intact and the debug categories are honoured;
instances are independent; the Co-Simulation status functions answer as a synchronous slave.
"""

import ctypes
import math
import re

import pytest

import fmu_ctypes as fc
from fmu_ctypes import DISCARD, ERROR, OK, WARNING

VR = dict(s_rel=1, v_rel=2, f=10, f_gas=11, f_damp=12, p12=13, p32=14, p30=15, beta=16, valve=17,
          lossPower=18, energy=19, rho=100, Cd1=101, Cd2=102, A_P=103, A_R=104, a1=105, a2=106,
          gamma=107, V0=108, p0=109, n=110, relief=111, nu=112, k=113, m=114, X_i=115,
          **{"lambda": 200}, alpha=201, p12_limit=202)
REAL_OUTPUTS = ["f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower", "energy"]
ALL_REALS = ["s_rel", "v_rel"] + REAL_OUTPUTS + ["rho", "Cd1", "Cd2", "A_P", "A_R", "a1", "a2", "gamma",
                                                 "V0", "p0", "nu", "k", "m", "X_i", "lambda", "alpha", "p12_limit"]
# The paper's values (interface defaults) needed for bounds below.
V0, A_R, A_P = 1.9e-4, 3.1416e-4, 2.513e-3

# Numbers in a message, not counting digits inside identifiers (fmi2SetReal, Cd1, a2 ...).
_NUM = re.compile(r"(?<![A-Za-z0-9_.])[-+]?(?:NaN|nan|inf|(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)")


def numbers_in(msg):
    out = []
    for tok in _NUM.findall(msg):
        try:
            out.append(float(tok))
        except ValueError:
            pass
    return out


def mentions_number(msg, x, rel=1e-12):
    for y in numbers_in(msg):
        if math.isnan(x) and math.isnan(y):
            return True
        if x == y or (math.isfinite(x) and abs(y - x) <= rel * abs(x)):
            return True
    return False


def reals(sl, names=ALL_REALS):
    st, vals = sl.get_real([VR[n] for n in names])
    assert st == OK, sl.log
    return dict(zip(names, vals))


def last_message(sl, status):
    msgs = sl.messages(status=status)
    assert msgs, f"a message with status {fc.STATUS_NAMES[status]} must be logged; log: {sl.log}"
    return msgs[-1]


def assert_error_logged(sl, func):
    errs = [(cat, m) for (st, cat, m, _n) in sl.log if st == ERROR]
    assert errs, f"{func}: fmi2Error must come with a logged message; log: {sl.log}"
    cat, msg = errs[-1]
    assert func in msg, f"the message must name {func}: {msg!r}"
    assert cat == "logStatusError", (cat, msg)
    return msg


def v_open_default():
    """|v_rel| at which the default relief valve opens (eqs. 3, 9, 10, 15), about 9.5 mm/s."""
    lam = 1.0 * (2 * 3.1416e-6 / 3.1416e-6) ** 2 * (A_R / A_P) ** 2
    alpha = A_P + lam * A_R
    p12_o = 1.0 * 16000.0 * 1.86e-3 / alpha
    c = 797.18 / (2 * 2**2 * 0.7**2) * (A_P / 3.1416e-6) ** 2
    return math.sqrt(p12_o / c)


# ---- NULL component, NULL arrays, nvr = 0 -----------------------------------------------------

def plausible_args(argtypes):
    """Valid-looking arguments after the component: small buffers, sizes 1, zeros."""
    args = []
    for t in argtypes[1:]:
        if t is ctypes.c_size_t:
            args.append(1)
        elif t is ctypes.c_double:
            args.append(0.0)
        elif t is ctypes.c_int:
            args.append(0)
        elif t is ctypes.c_void_p:
            args.append(None)
        else:  # POINTER(X): a zeroed array of X
            args.append((t._type_ * 8)())
    return args


def test_functions_without_instance_answer_as_the_standard_says(hd_lib):
    assert hd_lib.fmi2GetTypesPlatform() == b"default"
    assert hd_lib.fmi2GetVersion() == b"2.0"


@pytest.mark.parametrize("name", fc.STATUS_FUNCTIONS)
def test_null_component_is_an_error_not_a_crash(hd_lib, name):
    f = getattr(hd_lib, name)
    assert f(None, *plausible_args(fc.SIGNATURES[name][1])) == ERROR


def test_free_instance_of_null_is_harmless(hd_lib):
    hd_lib.fmi2FreeInstance(None)


# (function, state it is allowed in, index of the array argument set to NULL, size argument index)
NULL_ARRAY_CASES = [
    ("fmi2GetReal", "StepComplete", [1, 3]),
    ("fmi2GetInteger", "StepComplete", [1, 3]),
    ("fmi2GetBoolean", "StepComplete", [1, 3]),
    ("fmi2GetString", "StepComplete", [1, 3]),
    ("fmi2SetReal", "InitializationMode", [1, 3]),
    ("fmi2SetInteger", "InitializationMode", [1, 3]),
    ("fmi2SetBoolean", "InitializationMode", [1, 3]),
    ("fmi2SetString", "InitializationMode", [1, 3]),
    ("fmi2SetRealInputDerivatives", "StepComplete", [1, 3, 4]),
    ("fmi2GetRealOutputDerivatives", "StepComplete", [1, 3, 4]),
    ("fmi2GetDirectionalDerivative", "StepComplete", [1, 3, 5, 6]),
    ("fmi2SetDebugLogging", "StepComplete", [3]),
]


def array_args(name):
    """Arguments that would be valid with nvr = 1 (real value references of the right kind)."""
    vr = lambda x: (fc.fmi2ValueReference * 1)(x)
    real = lambda x: (ctypes.c_double * 1)(x)
    if name in ("fmi2GetReal", "fmi2SetReal"):
        return [vr(VR["v_rel"]), 1, real(0.001)]
    if name in ("fmi2GetInteger", "fmi2SetInteger"):
        return [vr(VR["n"]), 1, (ctypes.c_int * 1)(2)]
    if name in ("fmi2GetBoolean", "fmi2SetBoolean"):
        return [vr(VR["relief"]), 1, (ctypes.c_int * 1)(1)]
    if name in ("fmi2GetString", "fmi2SetString"):
        return [vr(VR["rho"]), 1, (ctypes.c_char_p * 1)(b"x")]
    if name in ("fmi2SetRealInputDerivatives",):
        return [vr(VR["v_rel"]), 1, (ctypes.c_int * 1)(1), real(0.0)]
    if name in ("fmi2GetRealOutputDerivatives",):
        return [vr(VR["f"]), 1, (ctypes.c_int * 1)(1), real(0.0)]
    if name == "fmi2GetDirectionalDerivative":
        return [vr(VR["f"]), 1, vr(VR["v_rel"]), 1, real(1.0), real(0.0)]
    if name == "fmi2SetDebugLogging":
        return [1, 1, (ctypes.c_char_p * 1)(b"logCalls")]
    raise KeyError(name)


@pytest.mark.parametrize("name,state,null_at", NULL_ARRAY_CASES, ids=[c[0] for c in NULL_ARRAY_CASES])
def test_null_arrays_with_nonzero_length_are_errors(new_slave, name, state, null_at):
    for i in null_at:
        sl = new_slave().goto(state)
        args = [sl.c] + array_args(name)
        args[i] = None
        assert getattr(sl.lib, name)(*args) == ERROR, f"{name} with argument {i} NULL"
        assert_error_logged(sl, name)


@pytest.mark.parametrize("name,state,null_at", NULL_ARRAY_CASES, ids=[c[0] for c in NULL_ARRAY_CASES])
def test_zero_length_with_null_arrays_is_ok(new_slave, name, state, null_at):
    sl = new_slave().goto(state)
    args = [sl.c] + array_args(name)
    for i in null_at:
        args[i] = None
    # every length argument is 0
    for i, t in enumerate(fc.SIGNATURES[name][1]):
        if t is ctypes.c_size_t:
            args[i] = 0
    assert getattr(sl.lib, name)(*args) == OK, sl.log
    assert not sl.messages(status=ERROR)


def test_null_pointers_to_fmu_state_functions(new_slave, hd_lib):
    sl = new_slave().goto("StepComplete")
    assert hd_lib.fmi2GetFMUstate(sl.c, None) == ERROR
    assert_error_logged(sl, "fmi2GetFMUstate")
    sl = new_slave().goto("StepComplete")
    state = fc.fmi2FMUstate(None)
    assert hd_lib.fmi2FreeFMUstate(sl.c, ctypes.byref(state)) == OK, "freeing a NULL state is ignored"
    assert hd_lib.fmi2DeSerializeFMUstate(sl.c, None, 16, ctypes.byref(state)) == ERROR
    assert_error_logged(sl, "fmi2DeSerializeFMUstate")


# ---- unknown value references, wrong types -----------------------------------------------------

UNKNOWN_VRS = [0, 4, 9, 23, 99, 117, 129, 136, 139, 145, 199, 204, 0xDEAE, 2**31, 2**32 - 1]


@pytest.mark.parametrize("ty", ["Real", "Integer", "Boolean", "String"])
def test_unknown_value_references_are_errors(new_slave, ty):
    for vr in UNKNOWN_VRS:
        sl = new_slave().goto("StepComplete")
        st, _ = getattr(sl, f"get_{ty.lower()}")([vr])
        assert st == ERROR, (ty, vr)
        msg = assert_error_logged(sl, f"fmi2Get{ty}")
        assert mentions_number(msg, vr), msg
        sl = new_slave().goto("InitializationMode")
        value = {"Real": 1.0, "Integer": 1, "Boolean": True, "String": "x"}[ty]
        assert getattr(sl, f"set_{ty.lower()}")([vr], [value]) == ERROR, (ty, vr)
        msg = assert_error_logged(sl, f"fmi2Set{ty}")
        assert mentions_number(msg, vr), msg


def test_a_batch_with_one_unknown_reference_changes_nothing(new_slave):
    sl = new_slave().goto("StepComplete")
    assert sl.set_real([VR["v_rel"]], [0.004]) == OK
    before = reals(sl)
    assert sl.set_real([VR["v_rel"], VR["s_rel"], 4711], [0.2, 0.01, 1.0]) == ERROR
    assert reals(sl) == before


WRONG_TYPE = [("get_integer", "fmi2GetInteger", "f"), ("get_integer", "fmi2GetInteger", "rho"),
              ("get_boolean", "fmi2GetBoolean", "s_rel"), ("get_real", "fmi2GetReal", "valve"),
              ("get_real", "fmi2GetReal", "n"), ("get_real", "fmi2GetReal", "relief"),
              ("get_boolean", "fmi2GetBoolean", "n"), ("get_integer", "fmi2GetInteger", "relief")]


@pytest.mark.parametrize("method,func,name", WRONG_TYPE)
def test_getter_of_the_wrong_type_is_an_error(new_slave, method, func, name):
    sl = new_slave().goto("StepComplete")
    st, _ = getattr(sl, method)([VR[name]])
    assert st == ERROR
    msg = assert_error_logged(sl, func)
    assert mentions_number(msg, VR[name]), msg


def test_setter_of_the_wrong_type_is_an_error(new_slave):
    for method, func, name, value in [("set_integer", "fmi2SetInteger", "rho", 1),
                                      ("set_real", "fmi2SetReal", "n", 3.0),
                                      ("set_boolean", "fmi2SetBoolean", "s_rel", True),
                                      ("set_real", "fmi2SetReal", "relief", 0.0)]:
        sl = new_slave().goto("InitializationMode")
        assert getattr(sl, method)([VR[name]], [value]) == ERROR, (method, name)
        assert_error_logged(sl, func)


# ---- calling sequence ---------------------------------------------------------------------------

SEQUENCE_CASES = [
    ("Instantiated", "fmi2DoStep", lambda s: s.do_step(0.0, 0.01)),
    ("InitializationMode", "fmi2DoStep", lambda s: s.do_step(0.0, 0.01)),
    ("Terminated", "fmi2DoStep", lambda s: s.do_step(0.0, 0.01)),
    ("InitializationMode", "fmi2SetupExperiment", lambda s: s.setup()),
    ("StepComplete", "fmi2SetupExperiment", lambda s: s.setup()),
    ("InitializationMode", "fmi2EnterInitializationMode", lambda s: s.enter_init()),
    ("StepComplete", "fmi2EnterInitializationMode", lambda s: s.enter_init()),
    ("Instantiated", "fmi2ExitInitializationMode", lambda s: s.exit_init()),
    ("StepComplete", "fmi2ExitInitializationMode", lambda s: s.exit_init()),
    ("Instantiated", "fmi2Terminate", lambda s: s.terminate()),
    ("InitializationMode", "fmi2Terminate", lambda s: s.terminate()),
    ("Terminated", "fmi2Terminate", lambda s: s.terminate()),
    ("Instantiated", "fmi2GetReal", lambda s: s.get_real([VR["f"]])[0]),
    ("Instantiated", "fmi2GetInteger", lambda s: s.get_integer([VR["valve"]])[0]),
    ("Instantiated", "fmi2GetBoolean", lambda s: s.get_boolean([VR["relief"]])[0]),
    ("Terminated", "fmi2SetReal", lambda s: s.set_real([VR["v_rel"]], [0.1])),
    ("Terminated", "fmi2SetInteger", lambda s: s.set_integer([VR["n"]], [3])),
    ("Instantiated", "fmi2CancelStep", lambda s: s.cancel_step()),
    ("StepComplete", "fmi2CancelStep", lambda s: s.cancel_step()),
    ("Instantiated", "fmi2GetStatus", lambda s: s.get_status(fc.DO_STEP_STATUS)[0]),
    ("Instantiated", "fmi2GetRealStatus", lambda s: s.get_real_status(fc.LAST_SUCCESSFUL_TIME)[0]),
    ("InitializationMode", "fmi2GetBooleanStatus", lambda s: s.get_boolean_status(fc.TERMINATED)[0]),
]


@pytest.mark.parametrize("state,func,call", SEQUENCE_CASES,
                         ids=[f"{f}-in-{s}" for s, f, _ in SEQUENCE_CASES])
def test_calls_in_the_wrong_state_are_errors_naming_the_function(new_slave, state, func, call):
    sl = new_slave().goto(state)
    assert call(sl) == ERROR
    assert_error_logged(sl, func)


def test_after_an_error_only_the_permitted_calls_work_and_reset_recovers(new_slave):
    sl = new_slave().goto("StepComplete")
    assert sl.set_real([VR["s_rel"], VR["v_rel"]], [0.02, 0.003]) == OK
    assert sl.do_step(0.0, 0.01) == OK
    good = reals(sl)
    # currentCommunicationPoint does not match the FMU's time
    assert sl.do_step(0.5, 0.01) == ERROR
    assert_error_logged(sl, "fmi2DoStep")
    assert sl.do_step(0.01, 0.01) == ERROR, "no step after fmi2Error"
    assert sl.set_real([VR["v_rel"]], [0.001]) == ERROR, "no setter after fmi2Error"
    assert sl.get_real([VR["f"]])[0] == OK, "getters are allowed after fmi2Error"
    assert reals(sl) == good, "the error must not change any value"
    assert sl.set_debug_logging(True, ["logCalls"]) == OK
    assert sl.reset() == OK
    # Instantiated again: parameters and the experiment can be set up anew, a full run works
    assert sl.set_integer([VR["n"]], [3]) == OK
    assert sl.setup(0.0, 1.0) == OK and sl.enter_init() == OK and sl.exit_init() == OK, sl.log
    ref = new_slave().initialize(stop=1.0, integers={VR["n"]: 3})
    for x in (sl, ref):
        assert x.set_real([VR["s_rel"], VR["v_rel"]], [-0.01, -0.2]) == OK
        assert x.do_step(0.0, 0.25) == OK and x.do_step(0.25, 0.25) == OK
    assert reals(sl) == reals(ref), "after fmi2Reset the instance behaves like a new one"
    st, (n,) = sl.get_integer([VR["n"]])
    assert (st, n) == (OK, 3)
    assert sl.terminate() == OK


def test_reset_restores_the_start_values(new_slave):
    sl = new_slave().initialize(reals={VR["rho"]: 900.0, VR["s_rel"]: 0.1}, integers={VR["n"]: 5},
                                booleans={VR["relief"]: False})
    assert sl.do_step(0.0, 0.1) == OK
    assert sl.reset() == OK
    ref = new_slave()
    for x in (sl, ref):
        assert x.setup() == OK and x.enter_init() == OK
    assert reals(sl) == reals(ref)
    assert sl.get_integer([VR["n"], VR["valve"]]) == ref.get_integer([VR["n"], VR["valve"]])
    assert sl.get_boolean([VR["relief"]]) == (OK, [1])


def test_reset_after_terminate_allows_a_new_run(new_slave):
    sl = new_slave().initialize()
    assert sl.set_real([VR["v_rel"]], [0.3]) == OK and sl.do_step(0.0, 0.5) == OK
    assert sl.terminate() == OK
    assert sl.reset() == OK
    sl.initialize(start=2.0)
    assert reals(sl, ["v_rel", "energy"]) == {"v_rel": 0.0, "energy": 0.0}
    assert sl.do_step(2.0, 0.5) == OK and sl.terminate() == OK


@pytest.mark.parametrize("t,h,what", [(0.0, -0.01, "negative step"), (0.0, float("nan"), "NaN step"),
                                       (0.0, float("inf"), "infinite step"),
                                       (float("nan"), 0.01, "NaN communication point"),
                                       (0.3, 0.01, "communication point not the FMU's time"),
                                       (0.0, 2.0, "step beyond stopTime")])
def test_bad_step_arguments_are_errors(new_slave, t, h, what):
    sl = new_slave().initialize(stop=1.0)
    before = reals(sl)
    assert sl.do_step(t, h) == ERROR, what
    assert_error_logged(sl, "fmi2DoStep")
    assert reals(sl) == before


@pytest.mark.parametrize("args,what", [((0.0, 1.0, None), None), ((float("nan"), None, None), "NaN start"),
                                        ((1.0, 0.5, None), "stop before start"),
                                        ((0.0, float("inf"), None), "infinite stop"),
                                        ((0.0, None, -1e-6), "negative tolerance")])
def test_setup_experiment_checks_its_arguments(new_slave, args, what):
    sl = new_slave()
    st = sl.setup(*args)
    if what is None:
        assert st == OK
    else:
        assert st == ERROR, what
        assert_error_logged(sl, "fmi2SetupExperiment")


# ---- invalid values -------------------------------------------------------------------------------

def refused(sl, st, name, value):
    """Common checks of a refused value: non-OK, message names variable, value and range."""
    assert st in (DISCARD, ERROR), f"{name} = {value} must be refused, got {fc.STATUS_NAMES[st]}"
    msg = last_message(sl, st)
    assert re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", msg), f"message must name {name}: {msg!r}"
    assert mentions_number(msg, value), f"message must give the value {value}: {msg!r}"
    assert "allowed" in msg or "range" in msg, f"message must give the allowed range: {msg!r}"
    return msg


INPUT_CASES = [
    ("s_rel", float("nan"), {}), ("s_rel", float("inf"), {}), ("s_rel", -float("inf"), {}),
    ("v_rel", float("nan"), {}), ("v_rel", float("inf"), {}), ("v_rel", -float("inf"), {}),
    ("s_rel", -V0 / A_R - 1e-3, {}), ("s_rel", -1.0, {}), ("s_rel", -1e300, {}),
    ("v_rel", 1e200, {VR["relief"]: False}), ("v_rel", -1e200, {VR["relief"]: False}),
]


@pytest.mark.parametrize("name,value,booleans", INPUT_CASES, ids=[f"{c[0]}={c[1]}" for c in INPUT_CASES])
def test_invalid_inputs_after_initialization_are_refused_and_nothing_is_lost(new_slave, name, value, booleans):
    sl = new_slave().initialize(booleans=booleans)
    assert sl.set_real([VR["s_rel"], VR["v_rel"]], [0.01, -0.004]) == OK
    assert sl.do_step(0.0, 0.01) == OK
    before = reals(sl)
    msg = refused(sl, sl.set_real([VR[name]], [value]), name, value)
    if name == "s_rel" and math.isfinite(value):
        assert mentions_number(msg, -V0 / A_R, rel=1e-9), f"the bound -V0/A_R must be given: {msg!r}"
    after = reals(sl)
    assert after == before, "the previous values must still be in place"
    assert all(math.isfinite(x) for x in after.values())


@pytest.mark.parametrize("name,value,booleans", INPUT_CASES[:6], ids=[f"{c[0]}={c[1]}" for c in INPUT_CASES[:6]])
def test_non_finite_inputs_are_refused_in_instantiated_and_initialization_mode(new_slave, name, value, booleans):
    for state in ("Instantiated", "InitializationMode"):
        sl = new_slave().goto(state)
        assert sl.set_real([VR["v_rel"], VR["s_rel"]], [0.25, 0.125]) == OK
        refused(sl, sl.set_real([VR[name]], [value]), name, value)
        st, vals = sl.get_real([VR["v_rel"], VR["s_rel"]])
        assert (st, vals) == (OK, [0.25, 0.125])


def test_a_batch_with_one_invalid_input_changes_nothing(new_slave):
    sl = new_slave().initialize()
    assert sl.set_real([VR["s_rel"], VR["v_rel"]], [0.01, 0.002]) == OK
    before = reals(sl)
    assert sl.set_real([VR["v_rel"], VR["s_rel"]], [0.5, float("nan")]) == ERROR
    assert reals(sl) == before


@pytest.mark.parametrize("s", [-1.0, -V0 / A_R - 1e-6])
def test_gas_volume_not_positive_set_before_initialization_is_reported_at_the_latest_on_exit(new_slave, s):
    """V0 + A_R·s_rel ≤ 0 (docs/model.md D5). Before initialization V0 and A_R may still change, so the FMU
    may defer the check, but fmi2ExitInitializationMode must not succeed."""
    sl = new_slave()
    assert sl.setup() == OK
    st = sl.set_real([VR["s_rel"]], [s])
    if st == OK:
        assert sl.enter_init() == OK
        st = sl.exit_init()
    msg = refused(sl, st, "s_rel", s)
    assert "V0" in msg and "A_R" in msg, msg


def test_gas_volume_check_uses_the_final_parameters(new_slave):
    """s_rel = -1 m is fine once V0 is large enough: the order of setting must not matter."""
    sl = new_slave()
    assert sl.set_real([VR["s_rel"]], [-1.0]) == OK, sl.log
    assert sl.set_real([VR["V0"]], [5e-4]) == OK
    assert sl.setup() == OK and sl.enter_init() == OK and sl.exit_init() == OK, sl.log
    st, (p30,) = sl.get_real([VR["p30"]])
    vol = 5e-4 - A_R
    assert st == OK and p30 == pytest.approx(-(vol**1.4 - 5e-4**1.4) / vol**1.4 * 13.7e5, rel=1e-9)


PARAM_CASES = []
for _name in ["rho", "Cd1", "Cd2", "A_P", "A_R", "a1", "a2", "gamma", "V0", "p0", "nu", "k", "m", "X_i"]:
    for _v in [float("nan"), float("inf"), -float("inf"), 0.0, -1.0]:
        PARAM_CASES.append((_name, _v))
PARAM_CASES += [("Cd1", 1.0000001), ("Cd1", 2.0), ("Cd2", 1.5), ("gamma", 0.999), ("gamma", 0.5),
                ("rho", -1e-300), ("A_R", -3.1416e-4)]
#: Lower and upper limits that the message must state.
RANGE_BOUNDS = {"Cd1": (0.0, 1.0), "Cd2": (0.0, 1.0), "gamma": (1.0,), "n": (1.0,)}


@pytest.mark.parametrize("state", ["Instantiated", "InitializationMode"])
@pytest.mark.parametrize("name,value", PARAM_CASES, ids=[f"{n}={v}" for n, v in PARAM_CASES])
def test_non_physical_real_parameters_are_refused(new_slave, state, name, value):
    sl = new_slave().goto(state)
    st, (old,) = sl.get_real([VR[name]]) if state != "Instantiated" else (OK, [None])
    msg = refused(sl, sl.set_real([VR[name]], [value]), name, value)
    for bound in RANGE_BOUNDS.get(name, (0.0,)):
        assert mentions_number(msg, bound), f"the range limit {bound} must be given: {msg!r}"
    if state == "Instantiated":
        assert sl.reset() == OK and sl.setup() == OK and sl.enter_init() == OK
        st, (old,) = sl.get_real([VR[name]])
        assert st == OK
    else:
        st, (now,) = sl.get_real([VR[name]])
        assert (st, now) == (OK, old), "the previous parameter value must still be in place"
        assert all(math.isfinite(x) for x in reals(sl).values())


@pytest.mark.parametrize("n", [0, -1, -2**31])
def test_fewer_than_one_orifice_is_refused(new_slave, n):
    sl = new_slave().goto("InitializationMode")
    msg = refused(sl, sl.set_integer([VR["n"]], [n]), "n", n)
    assert mentions_number(msg, 1.0), msg
    assert sl.get_integer([VR["n"]]) == (OK, [2])


@pytest.mark.parametrize("a_r", [A_P, 1.5 * A_P, 1.0])
def test_rod_area_not_below_piston_area_is_refused_at_the_latest_on_exit(new_slave, a_r):
    sl = new_slave()
    assert sl.setup() == OK
    st = sl.set_real([VR["A_R"]], [a_r])
    if st == OK:
        assert sl.enter_init() == OK
        st = sl.exit_init()
    msg = refused(sl, st, "A_R", a_r)
    assert "A_P" in msg and mentions_number(msg, A_P), f"message must give A_P = {A_P}: {msg!r}"


def test_areas_can_be_set_in_any_order(new_slave):
    """Scaling both areas up, the rod first: only the final combination counts."""
    sl = new_slave()
    assert sl.set_real([VR["A_R"]], [4e-3]) == OK, sl.log
    assert sl.set_real([VR["A_P"]], [2e-2]) == OK, sl.log
    assert sl.setup() == OK and sl.enter_init() == OK and sl.exit_init() == OK, sl.log
    st, (lam,) = sl.get_real([VR["lambda"]])
    assert st == OK and lam == pytest.approx(4 * (4e-3 / 2e-2) ** 2, rel=1e-12)


def test_parameters_whose_derived_values_overflow_are_refused(new_slave):
    """Each value is in its range, but the orifice coefficient (A_P/a1)² overflows (and lambda
    underflows): refused by fmi2ExitInitializationMode at the latest, never NaN/inf outputs."""
    sl = new_slave()
    st = sl.set_real([VR["a1"]], [1e-300])
    if st == OK:
        assert sl.setup() == OK and sl.enter_init() == OK
        st = sl.exit_init()
    assert st in (DISCARD, ERROR)
    msg = last_message(sl, st)
    assert "parameter" in msg, msg
    st, vals = sl.get_real([VR["f"]])
    assert st != OK or all(math.isfinite(x) for x in vals)


@pytest.mark.parametrize("v", [1e-150, 1e-170, -1e-200, 1e-300, 5e-324, -5e-324])
def test_tiny_velocities_are_valid_inputs(new_slave, v):
    """A velocity decaying towards rest passes through tiny magnitudes: they are finite, far inside
    the allowed range, and every output is (practically) zero."""
    sl = new_slave().initialize()
    st = sl.set_real([VR["v_rel"]], [v])
    assert st == OK, f"v_rel = {v} refused: {sl.log[-1:]}"
    out = reals(sl)
    assert all(math.isfinite(x) for x in out.values()), out
    for name in ("f", "f_damp", "p12", "p32", "beta", "lossPower"):
        assert abs(out[name]) <= 1e-140, (name, out[name])
    assert sl.get_integer([VR["valve"]]) == (OK, [0])
    assert sl.do_step(0.0, 0.01) == OK, sl.log[-1:]


# ---- fmi2Instantiate -------------------------------------------------------------------------------

def instantiate_raw(lib, name=b"x", fmu_type=fc.CO_SIMULATION, guid=None, res=b"file:///tmp",
                    callbacks="logger"):
    if callbacks == "logger":
        cb, log = fc.make_callbacks(True)
        cbp = ctypes.byref(cb)
    elif callbacks == "nologger":
        cb, log = fc.make_callbacks(False)
        cbp = ctypes.byref(cb)
    else:
        cb, log, cbp = None, [], None
    c = lib.fmi2Instantiate(name, fmu_type, guid, res, cbp, 0, 0)
    return c, log, cb


def test_wrong_guid_is_refused_with_a_message(hd_lib):
    for guid in [b"{00000000-0000-0000-0000-000000000000}", b"", None]:
        c, log, _ = instantiate_raw(hd_lib, guid=guid)
        assert not c, f"GUID {guid!r} must be refused"
        if guid is not None:
            assert any(st == ERROR and "GUID" in m.upper() for st, _c, m, _n in log), log


@pytest.mark.parametrize("fmu_type", [2, -1])
def test_fmu_types_other_than_model_exchange_and_co_simulation_are_refused(hd_lib, hd_model_description, fmu_type):
    c, log, _ = instantiate_raw(hd_lib, guid=hd_model_description.guid.encode(), fmu_type=fmu_type)
    assert not c
    assert any(st == ERROR and "fmuType" in m for st, _c, m, _n in log), log


def test_null_instance_name_and_null_callbacks_are_refused(hd_lib, hd_model_description):
    g = hd_model_description.guid.encode()
    c, log, _ = instantiate_raw(hd_lib, name=None, guid=g)
    assert not c
    assert any(st == ERROR and "instanceName" in m for st, _c, m, _n in log), log
    c, _, _ = instantiate_raw(hd_lib, guid=g, callbacks=None)
    assert not c


def test_null_logger_works(new_slave):
    sl = new_slave(with_logger=False)
    assert sl.c
    assert sl.do_step(0.0, 0.1) == ERROR, "errors without a logger must not crash"
    assert sl.reset() == OK
    sl.initialize()
    assert sl.set_real([VR["v_rel"]], [0.1]) == OK and sl.do_step(0.0, 0.1) == OK
    assert sl.set_debug_logging(True, ["logAll"]) == OK
    assert sl.set_real([VR["v_rel"]], [-0.1]) == OK and sl.do_step(0.1, 0.1) == OK


@pytest.mark.parametrize("res", ["file:///tmp/a%20b", "file:///tmp/a%20b/resources/", "file://localhost/tmp/x",
                                 "file:/tmp/x", "file:///tmp/%C3%A9%25"])
def test_resource_locations_are_accepted(new_slave, res):
    sl = new_slave(resource_location=res)
    assert sl.c, f"fmuResourceLocation {res} must be accepted; log: {sl.log}"
    sl.initialize()


@pytest.mark.parametrize("res", [None, "", "http://example.org/x", "file:///bad%2"])
def test_odd_resource_locations_do_not_crash(new_slave, res):
    sl = new_slave(resource_location=res)
    if sl.c:  # the FMU needs no resources, so it may accept these
        sl.initialize()


# ---- logging -----------------------------------------------------------------------------------------

def test_percent_signs_reach_the_logger_verbatim(new_slave):
    sl = new_slave(name="inst%s%n%d").goto("StepComplete")
    assert sl.set_debug_logging(True, ["x%sy%n"]) == WARNING
    warn = [(cat, m, n) for st, cat, m, n in sl.log if st == WARNING]
    assert warn, sl.log
    cat, msg, inst = warn[-1]
    assert "x%sy%n" in msg, msg
    assert "fmi2SetDebugLogging" in msg
    assert cat == "logStatusWarning"
    assert inst == "inst%s%n%d"
    # unknown log categories are ignored, not an error: the instance still steps
    assert sl.do_step(0.0, 0.01) == OK
    # a NULL category name is unknown too, and no crash
    assert sl.lib.fmi2SetDebugLogging(sl.c, 1, 1, (ctypes.c_char_p * 1)(None)) == WARNING
    assert sl.do_step(0.01, 0.01) == OK


def count_valve_events(sl):
    return len(sl.messages(category="logValveEvents"))


def drive_valve(sl, t0=0.0):
    """Opens the rebound valve, switches to the compression valve, closes: 4 valve events."""
    vo = v_open_default()
    t = t0
    for v in (2 * vo, -3 * vo, 0.5 * vo):
        assert sl.set_real([VR["v_rel"]], [v]) == OK
        assert sl.get_integer([VR["valve"]])[0] == OK
        assert sl.do_step(t, 0.01) == OK
        t += 0.01
    return t


def test_valve_events_are_logged_only_when_enabled(new_slave):
    sl = new_slave(logging_on=False).initialize()
    t = drive_valve(sl)
    assert count_valve_events(sl) == 0
    assert not sl.messages(category="logCalls")
    assert sl.set_debug_logging(True, ["logValveEvents"]) == OK
    t = drive_valve(sl, t)
    events = sl.messages(category="logValveEvents")
    # rebound opened; rebound closed + compression opened; compression closed
    assert len(events) == 4, events
    assert "opened" in events[0] and "rebound" in events[0]
    assert "closed" in events[-1] and "compression" in events[-1]
    assert all(st == OK for st, cat, _m, _n in sl.log if cat == "logValveEvents")
    assert not sl.messages(category="logCalls"), "only the enabled category is logged"
    assert sl.set_debug_logging(False, ["logValveEvents"]) == OK
    drive_valve(sl, t)
    assert count_valve_events(sl) == 4


def test_log_calls_category(new_slave):
    sl = new_slave(logging_on=False).initialize()
    assert sl.set_debug_logging(True, ["logCalls"]) == OK
    n0 = len(sl.messages(category="logCalls"))
    assert sl.get_real([VR["f"]])[0] == OK and sl.do_step(0.0, 0.01) == OK
    calls = sl.messages(category="logCalls")[n0:]
    assert any("fmi2GetReal" in m for m in calls) and any("fmi2DoStep" in m for m in calls), calls
    assert sl.set_debug_logging(False, ["logCalls"]) == OK
    n1 = len(sl.messages(category="logCalls"))
    assert sl.get_real([VR["f"]])[0] == OK and sl.do_step(0.01, 0.01) == OK
    assert len(sl.messages(category="logCalls")) == n1


def test_logging_on_at_instantiation_and_all_categories(new_slave):
    sl = new_slave(logging_on=True)
    sl.initialize()
    assert any("fmi2SetupExperiment" in m for m in sl.messages(category="logCalls")), sl.log
    drive_valve(sl)
    assert count_valve_events(sl) == 4
    sl2 = new_slave(logging_on=False).initialize()
    assert sl2.set_debug_logging(True, []) == OK, "nCategories = 0 enables all categories"
    drive_valve(sl2)
    assert count_valve_events(sl2) == 4 and sl2.messages(category="logCalls")
    sl3 = new_slave(logging_on=False).initialize()
    assert sl3.set_debug_logging(True, ["logAll"]) == OK
    drive_valve(sl3)
    assert count_valve_events(sl3) == 4 and sl3.messages(category="logCalls")


def test_errors_are_logged_with_debug_logging_off(new_slave):
    sl = new_slave(logging_on=False)
    assert sl.do_step(0.0, 0.1) == ERROR
    assert_error_logged(sl, "fmi2DoStep")


# ---- independence of instances ------------------------------------------------------------------

def scenario(params):
    reals_, ints = params
    inputs = [(0.01 * k - 0.03, 0.004 * (-1) ** k * (k + 1)) for k in range(12)]
    return reals_, ints, inputs


def run_alone(new_slave, name, params):
    reals_, ints, inputs = scenario(params)
    sl = new_slave(name=name).initialize(reals=reals_, integers=ints)
    rows = []
    t = 0.0
    for s, v in inputs:
        assert sl.set_real([VR["s_rel"], VR["v_rel"]], [s, v]) == OK
        rows.append(reals(sl))
        assert sl.do_step(t, 0.002) == OK
        t += 0.002
        rows.append(reals(sl))
    return rows


def test_two_instances_in_one_process_are_independent(new_slave):
    pa = ({}, {})
    pb = ({VR["rho"]: 850.0, VR["nu"]: 0.7, VR["V0"]: 2.2e-4}, {VR["n"]: 4})
    alone_a = run_alone(new_slave, "A", pa)
    alone_b = run_alone(new_slave, "B", pb)
    ra, ia, in_a = scenario(pa)
    rb, ib, in_b = scenario(pb)
    a = new_slave(name="A")
    b = new_slave(name="B")
    # interleave everything, including the initialization
    assert a.setup() == OK and b.setup() == OK
    assert b.set_real(rb.keys(), rb.values()) == OK and b.set_integer(ib.keys(), ib.values()) == OK
    assert a.enter_init() == OK and b.enter_init() == OK and b.exit_init() == OK and a.exit_init() == OK
    rows_a, rows_b, t = [], [], 0.0
    for (sa, va), (sb, vb) in zip(in_a, in_b):
        assert b.set_real([VR["s_rel"], VR["v_rel"]], [sb, vb]) == OK
        assert a.set_real([VR["s_rel"], VR["v_rel"]], [sa, va]) == OK
        rows_b.append(reals(b))
        rows_a.append(reals(a))
        assert a.do_step(t, 0.002) == OK and b.do_step(t, 0.002) == OK
        t += 0.002
        rows_a.append(reals(a))
        rows_b.append(reals(b))
    assert rows_a == alone_a
    assert rows_b == alone_b
    assert rows_a != rows_b, "the scenarios differ, so equal results would mean shared state"
    # an error in one instance neither changes nor logs into the other
    assert b.do_step(99.0, 0.1) == ERROR
    assert b.messages(status=ERROR) and not a.messages(status=ERROR)
    assert all(n == "B" for *_x, n in b.log) and all(n == "A" for *_x, n in a.log)
    assert a.do_step(t, 0.002) == OK


# ---- Co-Simulation status functions -------------------------------------------------------------

def test_cancel_step_is_an_error_without_an_asynchronous_step(new_slave):
    sl = new_slave().initialize()
    assert sl.cancel_step() == ERROR
    assert_error_logged(sl, "fmi2CancelStep")


def test_status_functions_of_a_synchronous_slave(new_slave):
    sl = new_slave().initialize(start=0.25, stop=2.0)
    t = 0.25
    for h in (0.125, 0.0625, 0.5):
        assert sl.do_step(t, h) == OK
        t += h
        assert sl.get_status(fc.DO_STEP_STATUS)[0] == DISCARD, "no asynchronous step: status not available"
        assert sl.get_real_status(fc.LAST_SUCCESSFUL_TIME) == (OK, t)
        assert sl.get_boolean_status(fc.TERMINATED) == (OK, 0)
    assert sl.do_step(t, 0.0625) == OK, "fmi2Discard of fmi2GetStatus must not break the instance"
    t += 0.0625
    assert sl.terminate() == OK
    assert sl.get_real_status(fc.LAST_SUCCESSFUL_TIME) == (OK, t)
    assert sl.get_boolean_status(fc.TERMINATED) == (OK, 0)


def test_status_kinds_that_do_not_apply_are_not_ok(new_slave):
    sl = new_slave().initialize()
    assert sl.get_real_status(fc.DO_STEP_STATUS)[0] in (DISCARD, ERROR)
    sl = new_slave().initialize()
    assert sl.get_boolean_status(fc.LAST_SUCCESSFUL_TIME)[0] in (DISCARD, ERROR)
    sl = new_slave().initialize()
    assert sl.get_status(99)[0] in (DISCARD, ERROR)


# ---- through fmpy ---------------------------------------------------------------------------------

@pytest.mark.parametrize("start_values", [{"Cd1": 1.5}, {"gamma": 0.5}, {"n": 0}, {"rho": float("nan")},
                                          {"A_R": 3e-3}, {"s_rel": -1.0}])
def test_fmpy_simulation_with_an_invalid_start_value_fails_cleanly(hd_fmu_path, start_values):
    """The importer sees the refusal (fmpy raises on fmi2Error) instead of NaN results.

    (No `logger=` here: fmpy would install it in its process-wide native logger proxy.)
    """
    import fmpy
    from fmpy.fmi1 import FMICallException

    with pytest.raises(FMICallException) as e:
        fmpy.simulate_fmu(str(hd_fmu_path), stop_time=0.01, output_interval=1e-3, start_values=start_values)
    assert e.value.status == ERROR
