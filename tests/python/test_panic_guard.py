"""The FFI panic guard: a panic inside the FMU becomes fmi2Fatal, never an unwind or an abort.

The probe FMU is built with the cargo feature `panic-probe`, which makes fmi2GetReal panic when
its first value reference is 0xDEAD. Its .so is loaded with ctypes in a child process (so that
an abort, the failure this guards against, fails the test instead of killing pytest); the child
calls fmi2GetReal(0xDEAD), then more functions, and reports what it saw as JSON. The test checks:
- fmi2GetReal returns fmi2Fatal (4) and the process lives on (the child finishes, exit code 0);
- the logger got a message with status fmi2Fatal that names fmi2GetReal and the panic text;
- the instance is in the Fatal state: every further call but fmi2FreeInstance is refused;
- fmi2FreeInstance of the failed instance works, and a new instance works normally.

Run: .venv/bin/pytest tests/python/test_panic_guard.py
"""

import ctypes
import json
import pathlib
import platform
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PROBE_FMU = ROOT / "target" / "fmu-probe" / "HydraulicDamper.fmu"
PANIC_TEXT = "deliberate panic probe (feature panic-probe)"
FMI2_OK, FMI2_WARNING, FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL = range(5)

pytestmark = pytest.mark.skipif(
    platform.system() != "Linux" or platform.machine() != "x86_64",
    reason="the probe FMU is built for linux64 and the ctypes logger relies on the x86-64 ABI",
)


@pytest.fixture(scope="session")
def probe_binary(tmp_path_factory):
    """Builds the probe FMU and unpacks it: (path of the .so, GUID)."""
    subprocess.run(
        ["cargo", "run", "-q", "-p", "build-fmu", "--release", "--",
         "--features", "panic-probe", "--out", str(PROBE_FMU)],
        cwd=ROOT, check=True,
    )
    out = tmp_path_factory.mktemp("probe-fmu")
    with zipfile.ZipFile(PROBE_FMU) as z:
        z.extractall(out)
    guid = ET.parse(out / "modelDescription.xml").getroot().attrib["guid"]
    so = out / "binaries" / "linux64" / "HydraulicDamper.so"
    assert so.is_file(), f"{so} missing in {PROBE_FMU}"
    return so, guid


# ---- the child process ---------------------------------------------------------------------

# fmi2CallbackLogger is variadic: (env, instanceName, status, category, message, ...). The FMU
# always passes the format "%s" and the text as the one variadic argument; on x86-64 that
# argument is passed like a sixth fixed pointer argument, so a fixed-arity callback reads it.
LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                          ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p)


class CallbackFunctions(ctypes.Structure):
    _fields_ = [
        ("logger", LOGGER),
        ("allocateMemory", ctypes.c_void_p),
        ("freeMemory", ctypes.c_void_p),
        ("stepFinished", ctypes.c_void_p),
        ("componentEnvironment", ctypes.c_void_p),
    ]


def run_probe(so_path, guid):
    """Runs in the child: the calls, with everything observed returned as a dict."""
    lib = ctypes.CDLL(str(so_path))
    c = ctypes.c_void_p
    u32_arr = ctypes.POINTER(ctypes.c_uint)
    real_arr = ctypes.POINTER(ctypes.c_double)
    lib.fmi2Instantiate.restype = c
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                    ctypes.c_char_p, ctypes.POINTER(CallbackFunctions),
                                    ctypes.c_int, ctypes.c_int]
    lib.fmi2FreeInstance.restype = None
    lib.fmi2FreeInstance.argtypes = [c]
    for name in ["fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                 "fmi2Reset"]:
        getattr(lib, name).argtypes = [c]
        getattr(lib, name).restype = ctypes.c_int
    lib.fmi2SetupExperiment.argtypes = [c, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                        ctypes.c_int, ctypes.c_double]
    lib.fmi2GetReal.argtypes = [c, u32_arr, ctypes.c_size_t, real_arr]
    lib.fmi2SetReal.argtypes = [c, u32_arr, ctypes.c_size_t, real_arr]
    lib.fmi2DoStep.argtypes = [c, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2GetFMUstate.argtypes = [c, ctypes.POINTER(ctypes.c_void_p)]
    lib.fmi2SetDebugLogging.argtypes = [c, ctypes.c_int, ctypes.c_size_t, ctypes.c_void_p]
    for name in ["fmi2SetupExperiment", "fmi2GetReal", "fmi2SetReal", "fmi2DoStep",
                 "fmi2GetFMUstate", "fmi2SetDebugLogging"]:
        getattr(lib, name).restype = ctypes.c_int

    log = []

    @LOGGER
    def logger(env, name, status, category, fmt, arg):
        text = arg if fmt == b"%s" else fmt
        log.append({"name": name.decode(), "status": status, "category": category.decode(),
                    "message": (text or b"").decode(errors="replace")})

    cb = CallbackFunctions(logger, None, None, None, None)
    libc = ctypes.CDLL(None)
    cb.allocateMemory = ctypes.cast(libc.calloc, ctypes.c_void_p)
    cb.freeMemory = ctypes.cast(libc.free, ctypes.c_void_p)

    def vrs(*v):
        return (ctypes.c_uint * len(v))(*v)

    def instantiate(name):
        inst = lib.fmi2Instantiate(name.encode(), 1, guid.encode(), b"file:///tmp/",
                                   ctypes.byref(cb), 0, 0)
        assert inst, "fmi2Instantiate returned NULL"
        init = [lib.fmi2SetupExperiment(inst, 0, 0.0, 0.0, 0, 0.0),
                lib.fmi2EnterInitializationMode(inst), lib.fmi2ExitInitializationMode(inst)]
        assert init == [FMI2_OK] * 3, init
        return inst

    r = {}
    inst = instantiate("probe")
    out = (ctypes.c_double * 1)(-1.0)
    r["before"] = lib.fmi2GetReal(inst, vrs(10), 1, out)
    n_before = len(log)
    r["probe"] = lib.fmi2GetReal(inst, vrs(0xDEAD), 1, out)
    r["probe_log"] = log[n_before:]
    r["alive_after_probe"] = True
    n_after = len(log)
    state = ctypes.c_void_p(None)
    r["after"] = {
        "fmi2GetReal": lib.fmi2GetReal(inst, vrs(10), 1, out),
        "fmi2SetReal": lib.fmi2SetReal(inst, vrs(2), 1, (ctypes.c_double * 1)(0.1)),
        "fmi2DoStep": lib.fmi2DoStep(inst, 0.0, 1e-3, 0),
        "fmi2GetFMUstate": lib.fmi2GetFMUstate(inst, ctypes.byref(state)),
        "fmi2SetDebugLogging": lib.fmi2SetDebugLogging(inst, 1, 0, None),
        "fmi2Terminate": lib.fmi2Terminate(inst),
        "fmi2Reset": lib.fmi2Reset(inst),
        "fmi2GetReal again": lib.fmi2GetReal(inst, vrs(10), 1, out),
    }
    r["after_log"] = log[n_after:]
    lib.fmi2FreeInstance(inst)
    r["freed"] = True
    # A new instance of the same binary still works.
    other = instantiate("after-probe")
    r["new_instance"] = [lib.fmi2SetReal(other, vrs(2), 1, (ctypes.c_double * 1)(0.1)),
                         lib.fmi2GetReal(other, vrs(10), 1, out),
                         lib.fmi2DoStep(other, 0.0, 1e-3, 0)]
    lib.fmi2FreeInstance(other)
    return r


# ---- the test --------------------------------------------------------------------------------

def test_panic_becomes_fatal_and_the_process_lives(probe_binary):
    so, guid = probe_binary
    p = subprocess.run([sys.executable, __file__, str(so), guid],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, (
        f"the child process died or failed (exit {p.returncode}): a panic escaped the FFI "
        f"guard?\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    r = json.loads(p.stdout.strip().splitlines()[-1])

    assert r["before"] == FMI2_OK
    assert r["probe"] == FMI2_FATAL, f"fmi2GetReal(0xDEAD) returned {r['probe']}, not fmi2Fatal"
    assert r["alive_after_probe"] and r["freed"]

    fatal = [m for m in r["probe_log"] if m["status"] == FMI2_FATAL]
    assert fatal, f"no fmi2Fatal message logged: {r['probe_log']}"
    msg = fatal[-1]
    assert "fmi2GetReal" in msg["message"], msg
    assert PANIC_TEXT in msg["message"], msg
    assert "panic" in msg["message"], msg
    assert msg["category"] == "logStatusFatal", msg
    assert msg["name"] == "probe", msg

    # Fatal: the instance refuses everything but fmi2FreeInstance.
    for func, status in r["after"].items():
        assert status in (FMI2_ERROR, FMI2_FATAL), f"{func} after fmi2Fatal returned {status}"
    refused = [m["message"] for m in r["after_log"]]
    assert len(refused) >= len(r["after"]), r["after_log"]
    assert all("Fatal" in m for m in refused), refused

    assert r["new_instance"] == [FMI2_OK] * 3, r["new_instance"]


if __name__ == "__main__":
    print(json.dumps(run_probe(sys.argv[1], sys.argv[2])))
