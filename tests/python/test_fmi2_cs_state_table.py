"""The FMU's calling-sequence checks against the FMI 2.0 Co-Simulation state table, through ctypes.

FMI 2.0 (section 4.2.4, "State Machine of Calling Sequence from Master to Slave") ends with a
table: one row per function, one column per state of the slave, a cross where the function may
be called. That table is written out below as data (FMI2_CS_TABLE), independently of the FMU's
own mask (fmi-layer/src/fmi2/machine.rs), and every function is called in every state this FMU can
be driven to:

* where the table allows the call, the FMU must not refuse it for the state (no "illegal call
  sequence"/"not allowed in state" error, a status of fmi2OK, fmi2Warning or fmi2Discard);
* where the table forbids it, the FMU must return fmi2Error and say it is the calling sequence.

States StepInProgress and StepCanceled cannot be reached (fmi2DoStep never returns fmi2Pending,
canRunAsynchronuously = false), StepFailed neither (fmi2DoStep never returns fmi2Discard), and
Fatal only through a panic (test_panic_guard.py checks that it refuses every call). Their
columns are kept in the table for completeness. A table for Model Exchange (FMI 2.0 section
3.2.3) can be added beside it as FMI2_ME_TABLE with its own state drivers.

fmi2FreeInstance (void) and the three functions without an instance (fmi2GetTypesPlatform,
fmi2GetVersion, fmi2Instantiate) have no status to check and are not rows of this test.
"""
import ctypes

import pytest

import fmu_ctypes as fc

# ---- the standard's table -----------------------------------------------------------------------

CS_STATES = ("Instantiated", "InitializationMode", "StepComplete", "StepInProgress", "StepFailed",
             "StepCanceled", "Terminated", "Error", "Fatal")

#: FMI 2.0 CS: function -> marks in the order of CS_STATES. "x": allowed; "-": not allowed;
#: a digit: allowed under the condition of that footnote (FOOTNOTES).
FMI2_CS_TABLE = {
    #                              Inst Init Done Prog Fail Canc Term Err  Fatal
    "fmi2SetDebugLogging":         "x    x    x    x    x    x    x    x    -",
    "fmi2SetupExperiment":         "x    -    -    -    -    -    -    -    -",
    "fmi2EnterInitializationMode": "x    -    -    -    -    -    -    -    -",
    "fmi2ExitInitializationMode":  "-    x    -    -    -    -    -    -    -",
    "fmi2Terminate":               "-    -    x    -    x    -    -    -    -",
    "fmi2Reset":                   "x    x    x    -    x    x    x    x    -",
    "fmi2GetReal":                 "-    2    x    -    8    7    x    7    -",
    "fmi2GetInteger":              "-    2    x    -    8    7    x    7    -",
    "fmi2GetBoolean":              "-    2    x    -    8    7    x    7    -",
    "fmi2GetString":               "-    2    x    -    8    7    x    7    -",
    "fmi2SetReal":                 "1    3    6    -    -    -    -    -    -",
    "fmi2SetInteger":              "1    3    6    -    -    -    -    -    -",
    "fmi2SetBoolean":              "1    3    6    -    -    -    -    -    -",
    "fmi2SetString":               "1    3    6    -    -    -    -    -    -",
    "fmi2GetFMUstate":             "x    x    x    -    8    7    x    7    -",
    "fmi2SetFMUstate":             "x    x    x    -    x    x    x    x    -",
    "fmi2FreeFMUstate":            "x    x    x    -    x    x    x    x    -",
    "fmi2SerializedFMUstateSize":  "x    x    x    -    x    x    x    x    -",
    "fmi2SerializeFMUstate":       "x    x    x    -    x    x    x    x    -",
    "fmi2DeSerializeFMUstate":     "x    x    x    -    x    x    x    x    -",
    "fmi2GetDirectionalDerivative": "-   x    x    -    8    7    x    7    -",
    "fmi2SetRealInputDerivatives": "x    x    x    -    -    -    -    -    -",
    "fmi2GetRealOutputDerivatives": "-   -    x    -    8    x    x    7    -",
    "fmi2DoStep":                  "-    -    x    -    -    -    -    -    -",
    "fmi2CancelStep":              "-    -    -    x    -    -    -    -    -",
    "fmi2GetStatus":               "-    -    x    x    x    -    x    -    -",
    "fmi2GetRealStatus":           "-    -    x    x    x    -    x    -    -",
    "fmi2GetIntegerStatus":        "-    -    x    x    x    -    x    -    -",
    "fmi2GetBooleanStatus":        "-    -    x    x    x    -    x    -    -",
    "fmi2GetStringStatus":         "-    -    x    x    x    -    x    -    -",
}

FOOTNOTES = {
    "1": "for a variable with variability != constant that has initial = exact or approx",
    "2": "for a variable with causality = output, or with initial = exact/approx",
    "3": "for a variable with variability != constant that has initial = exact, or causality = input",
    "6": "for a variable with causality = input, or causality = parameter and variability = tunable",
    "7": "always, but retrieved values are usable for debugging only",
    "8": "always, but if status is other than fmi2Terminated, retrieved values are usable for "
         "debugging only",
}

#: The CS states this FMU can be driven to through its own API, and how.
REACHABLE = ("Instantiated", "InitializationMode", "StepComplete", "Terminated", "Error")


def allowed(table, func, state):
    mark = table[func].split()[CS_STATES.index(state)]
    assert mark == "-" or mark == "x" or mark in FOOTNOTES, (func, state, mark)
    return mark != "-"


def test_the_table_is_complete_and_well_formed():
    assert all(len(v.split()) == len(CS_STATES) for v in FMI2_CS_TABLE.values())
    status_functions = [n for n in fc.STATUS_FUNCTIONS if n not in ("fmi2Instantiate",)]
    assert sorted(FMI2_CS_TABLE) == sorted(status_functions)


# ---- driving an instance to a state --------------------------------------------------------------

VR_S_REL, VR_V_REL, VR_F, VR_VALVE, VR_N, VR_RELIEF = 1, 2, 10, 17, 110, 111


def drive(slave, state):
    """A fresh instance -> `state` (asserting every transition on the way)."""
    if state == "Error":
        slave.goto("StepComplete")
        # an illegal call sequence puts the instance into the Error state
        assert slave.enter_init() == fc.ERROR
        return slave
    return slave.goto(state)


def _donor_state(donor):
    """An FMU state and its serialization, from an instance in StepComplete."""
    st = fc.fmi2FMUstate()
    assert donor.lib.fmi2GetFMUstate(donor.c, ctypes.byref(st)) == fc.OK
    size = ctypes.c_size_t()
    assert donor.lib.fmi2SerializedFMUstateSize(donor.c, st, ctypes.byref(size)) == fc.OK
    buf = (fc.fmi2Byte * size.value)()
    assert donor.lib.fmi2SerializeFMUstate(donor.c, st, buf, size.value) == fc.OK
    return st, bytes(buf)


def call(sl, func, state, donor):
    """One call of `func` with valid arguments for `state`; returns its status. donor["blob"] is a
    serialized state (from another instance), donor["own"] a state of this instance taken right
    after instantiation (FMU states belong to their instance)."""
    lib, c = sl.lib, sl.c
    params = state in ("Instantiated", "InitializationMode")
    if func == "fmi2SetDebugLogging":
        return sl.set_debug_logging(True, ["logStatusError"])
    if func == "fmi2SetupExperiment":
        return sl.setup()
    if func == "fmi2EnterInitializationMode":
        return sl.enter_init()
    if func == "fmi2ExitInitializationMode":
        return sl.exit_init()
    if func == "fmi2Terminate":
        return sl.terminate()
    if func == "fmi2Reset":
        return sl.reset()
    if func == "fmi2GetReal":
        return sl.get_real([VR_F])[0]  # an output (footnote 2)
    if func == "fmi2GetInteger":
        return sl.get_integer([VR_VALVE])[0]  # an output
    if func == "fmi2GetBoolean":
        return sl.get_boolean([])[0]  # the FMU has no Boolean output
    if func == "fmi2GetString":
        return sl.get_string([])[0]  # nor String variables
    if func == "fmi2SetReal":
        return sl.set_real([VR_S_REL], [0.0])  # an input (footnotes 1, 3, 6)
    if func == "fmi2SetInteger":  # a fixed parameter before initialization ends, none after
        return sl.set_integer([VR_N], [2]) if params else sl.set_integer([], [])
    if func == "fmi2SetBoolean":
        return sl.set_boolean([VR_RELIEF], [True]) if params else sl.set_boolean([], [])
    if func == "fmi2SetString":
        return sl.set_string([], [])
    if func == "fmi2GetFMUstate":
        st = fc.fmi2FMUstate()
        return lib.fmi2GetFMUstate(c, ctypes.byref(st))
    if func == "fmi2SetFMUstate":
        return lib.fmi2SetFMUstate(c, donor["own"])
    if func == "fmi2FreeFMUstate":
        st = fc.fmi2FMUstate(None)  # freeing NULL is a no-op, not an error
        return lib.fmi2FreeFMUstate(c, ctypes.byref(st))
    if func == "fmi2SerializedFMUstateSize":
        size = ctypes.c_size_t()
        return lib.fmi2SerializedFMUstateSize(c, donor["own"], ctypes.byref(size))
    if func == "fmi2SerializeFMUstate":
        blob = donor["blob"]
        buf = (fc.fmi2Byte * len(blob))()
        return lib.fmi2SerializeFMUstate(c, donor["own"], buf, len(blob))
    if func == "fmi2DeSerializeFMUstate":
        blob = donor["blob"]
        st = fc.fmi2FMUstate()
        return lib.fmi2DeSerializeFMUstate(c, (fc.fmi2Byte * len(blob)).from_buffer_copy(blob), len(blob),
                                           ctypes.byref(st))
    if func == "fmi2GetDirectionalDerivative":
        out = (fc.fmi2Real * 1)()
        return lib.fmi2GetDirectionalDerivative(c, (fc.fmi2ValueReference * 1)(VR_F), 1,
                                                (fc.fmi2ValueReference * 1)(VR_V_REL), 1, (fc.fmi2Real * 1)(1.0), out)
    if func == "fmi2SetRealInputDerivatives":
        return sl.set_real_input_derivatives([VR_V_REL], [1], [0.0])
    if func == "fmi2GetRealOutputDerivatives":
        out = (fc.fmi2Real * 1)()
        return lib.fmi2GetRealOutputDerivatives(c, (fc.fmi2ValueReference * 1)(VR_F), 1, (fc.fmi2Integer * 1)(1), out)
    if func == "fmi2DoStep":
        return sl.do_step(0.0, 1e-3)
    if func == "fmi2CancelStep":
        return sl.cancel_step()
    if func == "fmi2GetStatus":
        return sl.get_status(fc.DO_STEP_STATUS)[0]
    if func == "fmi2GetRealStatus":
        return sl.get_real_status(fc.LAST_SUCCESSFUL_TIME)[0]
    if func == "fmi2GetIntegerStatus":
        v = fc.fmi2Integer(0)
        return lib.fmi2GetIntegerStatus(c, fc.DO_STEP_STATUS, ctypes.byref(v))
    if func == "fmi2GetBooleanStatus":
        return sl.get_boolean_status(fc.TERMINATED)[0]
    if func == "fmi2GetStringStatus":
        v = fc.fmi2String()
        return lib.fmi2GetStringStatus(c, fc.PENDING_STATUS, ctypes.byref(v))
    raise AssertionError(f"no call for {func}")


def _refused_for_state(sl, func):
    return [m for m in sl.messages() if func in m and ("illegal call sequence" in m or "not allowed in state" in m)]


@pytest.fixture
def donor(new_slave):
    d = drive(new_slave(name="donor"), "StepComplete")
    _, blob = _donor_state(d)
    return {"blob": blob}


CASES = [(f, s) for f in FMI2_CS_TABLE for s in REACHABLE]


@pytest.mark.parametrize("func,state", CASES, ids=[f"{f}-{s}" for f, s in CASES])
def test_cs_call_in_state_follows_the_standard_table(new_slave, donor, func, state):
    sl = new_slave(logging_on=True)
    own = fc.fmi2FMUstate()
    assert sl.lib.fmi2GetFMUstate(sl.c, ctypes.byref(own)) == fc.OK
    drive(sl, state)
    donor = dict(donor, own=own)
    sl.set_debug_logging(True, [])  # every category, so a refusal names its reason
    del sl.log[:]
    status = call(sl, func, state, donor)
    refusals = _refused_for_state(sl, func)
    if allowed(FMI2_CS_TABLE, func, state):
        assert not refusals, f"{func} is allowed in {state} by FMI 2.0 but was refused: {refusals}"
        assert status in (fc.OK, fc.WARNING, fc.DISCARD), \
            f"{func} in {state}: {fc.STATUS_NAMES[status]}; log: {sl.log}"
    else:
        assert status == fc.ERROR, f"{func} is not allowed in {state} by FMI 2.0 but returned " \
                                   f"{fc.STATUS_NAMES[status]}; log: {sl.log}"
        assert refusals, f"{func} in {state} returned fmi2Error without naming the calling sequence: {sl.log}"
