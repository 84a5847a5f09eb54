"""Raw ctypes access to the HydraulicDamper FMU binary, for tests that need the plain statuses.

fmpy's FMU2Slave raises on every non-OK status and checks its arguments before they reach the
FMU, so the misuse tests call the 34 FMI 2.0 functions of binaries/linux64/HydraulicDamper.so
directly. `Library` loads the shared object and declares every signature (fmi2Functions.h,
fmi2FunctionTypes.h); `Slave` wraps one instance with a logger that collects
(status, category, message) tuples.

The FMI logger is variadic (`void logger(env, name, status, category, const char* message, ...)`).
ctypes callbacks cannot receive variadic arguments, so we do what fmpy does: its small native
proxy (fmpy/logging/<platform>/logging.so) formats the message with vsnprintf and hands the
formatted text to a Python callback of type fmpy.fmi2.fmi2CallbackLoggerTYPE. The proxy keeps the
Python callback in a global of the shared object, so we load a private copy of it (a copy under
another path is a separate library with its own global) and leave fmpy's own logging alone.
One Python sink serves every instance; it dispatches on the componentEnvironment pointer.
"""

from __future__ import annotations

import ctypes
import itertools
import os
import pathlib
import shutil
import tempfile
import zipfile
from ctypes import (
    CFUNCTYPE,
    POINTER,
    Structure,
    c_char,
    c_char_p,
    c_double,
    c_int,
    c_size_t,
    c_uint,
    c_void_p,
)

import fmpy
from fmpy.fmi2 import fmi2CallbackLoggerTYPE

# ---- FMI 2.0 types and constants --------------------------------------------------------------

fmi2Component = c_void_p
fmi2ComponentEnvironment = c_void_p
fmi2FMUstate = c_void_p
fmi2ValueReference = c_uint
fmi2Real = c_double
fmi2Integer = c_int
fmi2Boolean = c_int
fmi2String = c_char_p
fmi2Byte = c_char
fmi2Status = c_int
fmi2Type = c_int
fmi2StatusKind = c_int

OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
STATUS_NAMES = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]
MODEL_EXCHANGE, CO_SIMULATION = 0, 1
DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED = range(4)

AllocateMemoryTYPE = CFUNCTYPE(c_void_p, c_size_t, c_size_t)
FreeMemoryTYPE = CFUNCTYPE(None, c_void_p)
StepFinishedTYPE = CFUNCTYPE(None, fmi2ComponentEnvironment, fmi2Status)


class CallbackFunctions(Structure):
    """fmi2CallbackFunctions (field order and types as in fmi2FunctionTypes.h)."""

    _fields_ = [
        ("logger", fmi2CallbackLoggerTYPE),
        ("allocateMemory", AllocateMemoryTYPE),
        ("freeMemory", FreeMemoryTYPE),
        ("stepFinished", StepFinishedTYPE),
        ("componentEnvironment", fmi2ComponentEnvironment),
    ]


_VR = POINTER(fmi2ValueReference)
_REAL = POINTER(fmi2Real)
_INT = POINTER(fmi2Integer)
_BOOL = POINTER(fmi2Boolean)
_STR = POINTER(fmi2String)
_ST = fmi2Status
_C = fmi2Component

#: name -> (restype, argtypes) for all 34 FMI 2.0 Co-Simulation functions.
SIGNATURES = {
    "fmi2GetTypesPlatform": (c_char_p, []),
    "fmi2GetVersion": (c_char_p, []),
    "fmi2SetDebugLogging": (_ST, [_C, fmi2Boolean, c_size_t, _STR]),
    "fmi2Instantiate": (
        _C,
        [fmi2String, fmi2Type, fmi2String, fmi2String, POINTER(CallbackFunctions), fmi2Boolean, fmi2Boolean],
    ),
    "fmi2FreeInstance": (None, [_C]),
    "fmi2SetupExperiment": (_ST, [_C, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real]),
    "fmi2EnterInitializationMode": (_ST, [_C]),
    "fmi2ExitInitializationMode": (_ST, [_C]),
    "fmi2Terminate": (_ST, [_C]),
    "fmi2Reset": (_ST, [_C]),
    "fmi2GetReal": (_ST, [_C, _VR, c_size_t, _REAL]),
    "fmi2GetInteger": (_ST, [_C, _VR, c_size_t, _INT]),
    "fmi2GetBoolean": (_ST, [_C, _VR, c_size_t, _BOOL]),
    "fmi2GetString": (_ST, [_C, _VR, c_size_t, _STR]),
    "fmi2SetReal": (_ST, [_C, _VR, c_size_t, _REAL]),
    "fmi2SetInteger": (_ST, [_C, _VR, c_size_t, _INT]),
    "fmi2SetBoolean": (_ST, [_C, _VR, c_size_t, _BOOL]),
    "fmi2SetString": (_ST, [_C, _VR, c_size_t, _STR]),
    "fmi2GetFMUstate": (_ST, [_C, POINTER(fmi2FMUstate)]),
    "fmi2SetFMUstate": (_ST, [_C, fmi2FMUstate]),
    "fmi2FreeFMUstate": (_ST, [_C, POINTER(fmi2FMUstate)]),
    "fmi2SerializedFMUstateSize": (_ST, [_C, fmi2FMUstate, POINTER(c_size_t)]),
    "fmi2SerializeFMUstate": (_ST, [_C, fmi2FMUstate, POINTER(fmi2Byte), c_size_t]),
    "fmi2DeSerializeFMUstate": (_ST, [_C, POINTER(fmi2Byte), c_size_t, POINTER(fmi2FMUstate)]),
    "fmi2GetDirectionalDerivative": (_ST, [_C, _VR, c_size_t, _VR, c_size_t, _REAL, _REAL]),
    "fmi2SetRealInputDerivatives": (_ST, [_C, _VR, c_size_t, _INT, _REAL]),
    "fmi2GetRealOutputDerivatives": (_ST, [_C, _VR, c_size_t, _INT, _REAL]),
    "fmi2DoStep": (_ST, [_C, fmi2Real, fmi2Real, fmi2Boolean]),
    "fmi2CancelStep": (_ST, [_C]),
    "fmi2GetStatus": (_ST, [_C, fmi2StatusKind, POINTER(fmi2Status)]),
    "fmi2GetRealStatus": (_ST, [_C, fmi2StatusKind, _REAL]),
    "fmi2GetIntegerStatus": (_ST, [_C, fmi2StatusKind, _INT]),
    "fmi2GetBooleanStatus": (_ST, [_C, fmi2StatusKind, _BOOL]),
    "fmi2GetStringStatus": (_ST, [_C, fmi2StatusKind, _STR]),
}
assert len(SIGNATURES) == 34

#: The functions that take a component and return an fmi2Status (all but four).
STATUS_FUNCTIONS = [
    n for n, (res, args) in SIGNATURES.items() if res is _ST and args and args[0] is _C
]


def extract_fmu(fmu_path, dest) -> pathlib.Path:
    """Unzips the FMU into `dest` and returns `dest`."""
    dest = pathlib.Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu_path) as z:
        z.extractall(dest)
    return dest


def shared_object(extracted_dir, model_identifier="HydraulicDamper") -> pathlib.Path:
    return pathlib.Path(extracted_dir) / "binaries" / "linux64" / f"{model_identifier}.so"


class Library:
    """The FMU's shared object with every FMI 2.0 signature declared."""

    def __init__(self, so_path):
        self.path = pathlib.Path(so_path)
        self.dll = ctypes.CDLL(str(self.path))
        for name, (restype, argtypes) in SIGNATURES.items():
            f = getattr(self.dll, name)  # AttributeError if the symbol is not exported
            f.restype = restype
            f.argtypes = argtypes
            setattr(self, name, f)


# ---- logging -------------------------------------------------------------------------------

_collectors: dict[int, list] = {}
_env_ids = itertools.count(1)


def _dispatch(env, instance_name, status, category, message):
    try:
        sink = _collectors.get(env or 0)
        if sink is not None:
            dec = lambda b: None if b is None else b.decode("utf-8", "replace")
            sink.append((int(status), dec(category), dec(message), dec(instance_name)))
    except Exception:  # never let an exception cross into the FMU
        pass


_PY_SINK = fmi2CallbackLoggerTYPE(_dispatch)
_proxy = None


def _logger_proxy():
    """A private copy of fmpy's variadic logger proxy, pointed at our Python sink."""
    global _proxy
    if _proxy is None:
        src = pathlib.Path(fmpy.__file__).parent / "logging" / fmpy.platform / ("logging" + fmpy.sharedLibraryExtension)
        tmp = pathlib.Path(tempfile.mkdtemp(prefix="hd_logproxy_"))
        dst = tmp / ("hd_logging_proxy" + fmpy.sharedLibraryExtension)
        shutil.copy(src, dst)
        lib = ctypes.CDLL(str(dst))
        lib.addLoggerProxy.argtypes = [c_void_p]
        lib.addLoggerProxy.restype = None
        # Register the Python sink once; afterwards the struct holds the native proxy.
        probe = CallbackFunctions()
        probe.logger = _PY_SINK
        lib.addLoggerProxy(ctypes.byref(probe))
        addr = c_void_p.from_buffer(probe, CallbackFunctions.logger.offset).value
        assert addr, "fmpy's addLoggerProxy did not install its proxy"
        _proxy = (lib, probe, addr)
    return _proxy


def make_callbacks(with_logger=True):
    """A fresh fmi2CallbackFunctions and the list its messages go to.

    allocateMemory/freeMemory are NULL (the FMU declares canNotUseMemoryManagementFunctions).
    """
    cb = CallbackFunctions()
    log: list = []
    env = next(_env_ids)
    if with_logger:
        _, _, addr = _logger_proxy()
        # the native variadic proxy, written as a raw function pointer
        c_void_p.from_buffer(cb, CallbackFunctions.logger.offset).value = addr
        _collectors[env] = log
    cb.componentEnvironment = env
    return cb, log


def _arr(ctype, values):
    values = list(values)
    return (ctype * max(len(values), 1))(*values)


class Slave:
    """One FMU instance driven through the raw C functions; every method returns the status."""

    def __init__(self, lib: Library, guid: str, name="hd", fmu_type=CO_SIMULATION,
                 resource_location="file:///tmp", logging_on=False, with_logger=True):
        self.lib = lib
        self.callbacks, self.log = make_callbacks(with_logger)
        enc = lambda s: None if s is None else s.encode("utf-8")
        self.c = lib.fmi2Instantiate(enc(name), fmu_type, enc(guid), enc(resource_location),
                                     ctypes.byref(self.callbacks), 0, 1 if logging_on else 0)

    # lifecycle
    def free(self):
        if self.c:
            self.lib.fmi2FreeInstance(self.c)
            self.c = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()

    def setup(self, start=0.0, stop=None, tolerance=None):
        return self.lib.fmi2SetupExperiment(self.c, tolerance is not None, tolerance or 0.0, start,
                                            stop is not None, 0.0 if stop is None else stop)

    def enter_init(self):
        return self.lib.fmi2EnterInitializationMode(self.c)

    def exit_init(self):
        return self.lib.fmi2ExitInitializationMode(self.c)

    def terminate(self):
        return self.lib.fmi2Terminate(self.c)

    def reset(self):
        return self.lib.fmi2Reset(self.c)

    def do_step(self, t, h, no_set_prior=True):
        return self.lib.fmi2DoStep(self.c, t, h, 1 if no_set_prior else 0)

    def set_debug_logging(self, on, categories=()):
        cats = [c if isinstance(c, (bytes, type(None))) else c.encode() for c in categories]
        arr = (fmi2String * max(len(cats), 1))(*cats)
        return self.lib.fmi2SetDebugLogging(self.c, 1 if on else 0, len(cats), arr)

    # getters / setters
    def _get(self, fn, ctype, vrs):
        out = (ctype * max(len(vrs), 1))()
        s = fn(self.c, _arr(fmi2ValueReference, vrs), len(vrs), out)
        return s, list(out)[: len(vrs)]

    def get_real(self, vrs):
        return self._get(self.lib.fmi2GetReal, fmi2Real, list(vrs))

    def get_integer(self, vrs):
        return self._get(self.lib.fmi2GetInteger, fmi2Integer, list(vrs))

    def get_boolean(self, vrs):
        return self._get(self.lib.fmi2GetBoolean, fmi2Boolean, list(vrs))

    def get_string(self, vrs):
        return self._get(self.lib.fmi2GetString, fmi2String, list(vrs))

    def set_real(self, vrs, vals):
        vrs, vals = list(vrs), list(vals)
        return self.lib.fmi2SetReal(self.c, _arr(fmi2ValueReference, vrs), len(vrs), _arr(fmi2Real, vals))

    def set_integer(self, vrs, vals):
        vrs, vals = list(vrs), list(vals)
        return self.lib.fmi2SetInteger(self.c, _arr(fmi2ValueReference, vrs), len(vrs), _arr(fmi2Integer, vals))

    def set_boolean(self, vrs, vals):
        vrs, vals = list(vrs), [1 if v else 0 for v in vals]
        return self.lib.fmi2SetBoolean(self.c, _arr(fmi2ValueReference, vrs), len(vrs), _arr(fmi2Boolean, vals))

    def set_string(self, vrs, vals):
        vrs, vals = list(vrs), [v.encode() for v in vals]
        return self.lib.fmi2SetString(self.c, _arr(fmi2ValueReference, vrs), len(vrs), _arr(fmi2String, vals))

    def set_real_input_derivatives(self, vrs, orders, vals):
        vrs, orders, vals = list(vrs), list(orders), list(vals)
        return self.lib.fmi2SetRealInputDerivatives(self.c, _arr(fmi2ValueReference, vrs), len(vrs),
                                                    _arr(fmi2Integer, orders), _arr(fmi2Real, vals))

    def get_status(self, kind):
        v = fmi2Status(-1)
        return self.lib.fmi2GetStatus(self.c, kind, ctypes.byref(v)), v.value

    def get_real_status(self, kind):
        v = fmi2Real(float("nan"))
        return self.lib.fmi2GetRealStatus(self.c, kind, ctypes.byref(v)), v.value

    def get_boolean_status(self, kind):
        v = fmi2Boolean(-1)
        return self.lib.fmi2GetBooleanStatus(self.c, kind, ctypes.byref(v)), v.value

    def cancel_step(self):
        return self.lib.fmi2CancelStep(self.c)

    # conveniences
    def initialize(self, start=0.0, stop=None, reals=None, integers=None, booleans=None):
        """Setup, parameters/inputs in Instantiated, enter and exit initialization; asserts OK."""
        steps = [("fmi2SetupExperiment", self.setup(start, stop))]
        if reals:
            steps.append(("fmi2SetReal", self.set_real(reals.keys(), reals.values())))
        if integers:
            steps.append(("fmi2SetInteger", self.set_integer(integers.keys(), integers.values())))
        if booleans:
            steps.append(("fmi2SetBoolean", self.set_boolean(booleans.keys(), booleans.values())))
        steps.append(("fmi2EnterInitializationMode", self.enter_init()))
        steps.append(("fmi2ExitInitializationMode", self.exit_init()))
        for name, s in steps:
            assert s == OK, f"{name} returned {STATUS_NAMES[s]}; log: {self.log}"
        return self

    def goto(self, state):
        """Drives a fresh instance to one of the FMI 2.0 CS states (asserting OK on the way)."""
        order = ["Instantiated", "InitializationMode", "StepComplete", "Terminated"]
        assert state in order, state
        k = order.index(state)
        if k >= 1:
            assert self.setup() == OK, self.log
            assert self.enter_init() == OK, self.log
        if k >= 2:
            assert self.exit_init() == OK, self.log
        if k >= 3:
            assert self.terminate() == OK, self.log
        return self

    def messages(self, category=None, status=None):
        return [m for (st, cat, m, _n) in self.log
                if (category is None or cat == category) and (status is None or st == status)]
