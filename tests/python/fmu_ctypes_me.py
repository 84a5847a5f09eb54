"""Raw ctypes access to the Model Exchange functions of the HydraulicDamper FMU binary.

fmu_ctypes.py declares the 34 common and Co-Simulation functions; this module adds the 10
FMI 2.0 Model Exchange functions (fmi2FunctionTypes.h) and `Model`, a `fmu_ctypes.Slave`
instantiated as fmi2ModelExchange with the ME calls as methods. Every method returns the plain
fmi2Status (and the values), so tests can see fmi2Error where fmpy would raise.
"""

from __future__ import annotations

import ctypes
from ctypes import POINTER, Structure, c_size_t

import fmu_ctypes
from fmu_ctypes import (
    ERROR,
    MODEL_EXCHANGE,
    OK,
    STATUS_NAMES,
    fmi2Boolean,
    fmi2Component,
    fmi2Real,
    fmi2Status,
)


class EventInfo(Structure):
    """fmi2EventInfo (field order and types as in fmi2FunctionTypes.h)."""

    _fields_ = [
        ("newDiscreteStatesNeeded", fmi2Boolean),
        ("terminateSimulation", fmi2Boolean),
        ("nominalsOfContinuousStatesChanged", fmi2Boolean),
        ("valuesOfContinuousStatesChanged", fmi2Boolean),
        ("nextEventTimeDefined", fmi2Boolean),
        ("nextEventTime", fmi2Real),
    ]


_C = fmi2Component
_ST = fmi2Status
_REAL = POINTER(fmi2Real)
_BOOL = POINTER(fmi2Boolean)

#: name -> (restype, argtypes) of the 10 FMI 2.0 Model Exchange functions.
ME_SIGNATURES = {
    "fmi2EnterEventMode": (_ST, [_C]),
    "fmi2NewDiscreteStates": (_ST, [_C, POINTER(EventInfo)]),
    "fmi2EnterContinuousTimeMode": (_ST, [_C]),
    "fmi2CompletedIntegratorStep": (_ST, [_C, fmi2Boolean, _BOOL, _BOOL]),
    "fmi2SetTime": (_ST, [_C, fmi2Real]),
    "fmi2SetContinuousStates": (_ST, [_C, _REAL, c_size_t]),
    "fmi2GetDerivatives": (_ST, [_C, _REAL, c_size_t]),
    "fmi2GetEventIndicators": (_ST, [_C, _REAL, c_size_t]),
    "fmi2GetContinuousStates": (_ST, [_C, _REAL, c_size_t]),
    "fmi2GetNominalsOfContinuousStates": (_ST, [_C, _REAL, c_size_t]),
}
assert len(ME_SIGNATURES) == 10

class Library(fmu_ctypes.Library):
    """The FMU's shared object with all 44 FMI 2.0 signatures (CS + common + ME) declared."""

    def __init__(self, so_path):
        super().__init__(so_path)
        for name, (restype, argtypes) in ME_SIGNATURES.items():
            f = getattr(self.dll, name)  # AttributeError if the symbol is not exported
            f.restype = restype
            f.argtypes = argtypes
            setattr(self, name, f)


NAN = float("nan")


class Model(fmu_ctypes.Slave):
    """One instance (fmi2ModelExchange by default) driven through the raw C functions."""

    def __init__(self, lib: Library, guid: str, fmu_type=MODEL_EXCHANGE, **kw):
        super().__init__(lib, guid, fmu_type=fmu_type, **kw)

    # ---- the ME functions; arrays of length `n` (default: the model's nx = 1, ni = 4) ----------
    def enter_event_mode(self):
        return self.lib.fmi2EnterEventMode(self.c)

    def new_discrete_states(self):
        info = EventInfo()
        s = self.lib.fmi2NewDiscreteStates(self.c, ctypes.byref(info))
        return s, info

    def enter_continuous_time_mode(self):
        return self.lib.fmi2EnterContinuousTimeMode(self.c)

    def completed_integrator_step(self, no_set_prior=True):
        ev, term = fmi2Boolean(-1), fmi2Boolean(-1)
        s = self.lib.fmi2CompletedIntegratorStep(self.c, 1 if no_set_prior else 0,
                                                 ctypes.byref(ev), ctypes.byref(term))
        return s, ev.value, term.value

    def set_time(self, t):
        return self.lib.fmi2SetTime(self.c, t)

    def set_continuous_states(self, x, n=None):
        x = list(x)
        arr = (fmi2Real * max(len(x), 1))(*x)
        return self.lib.fmi2SetContinuousStates(self.c, arr, len(x) if n is None else n)

    def _array(self, fn, n):
        out = (fmi2Real * max(n, 1))(*([NAN] * max(n, 1)))
        s = fn(self.c, out, n)
        return s, list(out)[:n]

    def get_continuous_states(self, n=1):
        return self._array(self.lib.fmi2GetContinuousStates, n)

    def get_derivatives(self, n=1):
        return self._array(self.lib.fmi2GetDerivatives, n)

    def get_event_indicators(self, n=4):
        return self._array(self.lib.fmi2GetEventIndicators, n)

    def get_nominals(self, n=1):
        return self._array(self.lib.fmi2GetNominalsOfContinuousStates, n)

    # ---- conveniences ----------------------------------------------------------------------
    def ok(self, status, what):
        assert status == OK, f"{what} returned {STATUS_NAMES[status]}; log: {self.log}"

    def goto_me(self, state, reals=None, integers=None, booleans=None):
        """Drives a fresh ME instance to one of the ME states (asserting OK on the way):
        Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error."""
        order = ["Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated"]
        if state == "Error":
            self.goto_me("EventMode", reals, integers, booleans)
            # A fixed parameter set after initialization: fmi2Error, the instance enters Error.
            assert self.set_real([100], [800.0]) == ERROR, self.log
            return self
        assert state in order, state
        k = order.index(state)
        if reals:
            self.ok(self.set_real(reals.keys(), reals.values()), "fmi2SetReal")
        if integers:
            self.ok(self.set_integer(integers.keys(), integers.values()), "fmi2SetInteger")
        if booleans:
            self.ok(self.set_boolean(booleans.keys(), booleans.values()), "fmi2SetBoolean")
        if k >= 1:
            self.ok(self.setup(), "fmi2SetupExperiment")
            self.ok(self.enter_init(), "fmi2EnterInitializationMode")
        if k >= 2:
            self.ok(self.exit_init(), "fmi2ExitInitializationMode")
        if k == 3:
            s, info = self.new_discrete_states()
            self.ok(s, "fmi2NewDiscreteStates")
            self.ok(self.enter_continuous_time_mode(), "fmi2EnterContinuousTimeMode")
        if k == 4:
            self.ok(self.terminate(), "fmi2Terminate")
        return self
