"""The hot paths of the CS step and the ME stage calls run outside the FFI panic guard.

fmi-layer/src/fmi2/ffi.rs (the FMI layer, compiled into each model's library; its C-ABI core fmi-layer/src/ffi_core.rs): fmi2SetReal,
fmi2GetReal, fmi2DoStep (a Co-Simulation step) and fmi2SetTime, fmi2GetDerivatives, fmi2GetEventIndicators (a Model Exchange stage): each first
tries the instance's `try_*_hot` method without `catch_unwind` (no call logging, after initialization, the usual
call), and otherwise calls its guarded general entry (`*_guarded`, which catches panics and makes
the messages). That is sound only if the hot code cannot panic or allocate: no bounds check, no
unwrap, no formatting, no call into code that might. This test reads the machine code of the FMU's
linux64 release build (objdump, readelf, nm from binutils, installed with gcc; the unstripped
`target/release` library, as build-fmu packages it on this host: the archives' copies are
stripped) and checks that these entry points call, or jump to (a tail call: the guarded entries
are `extern "C"`, so they cannot unwind and the entry point ends in a jump to them), nothing but
- `pow` (libm, the gas column),
- their own guarded entry (`get_real_guarded`, `set_some_reals_guarded`, `do_step_guarded`,
  `set_time_guarded`, `me_array_guarded`),
- `core::panicking::panic_cannot_unwind` (the abort pad rustc adds to every `extern "C"`
  function: reached only if a callee unwinds, which the guarded entries never let happen).
A panicking operation on the hot path (an indexing bounds check, an `unwrap`, an overflow check,
a `format!`) shows up as a call to `core::panicking::*`, `alloc::*` or similar and fails the test.

Run: .venv/bin/pytest tests/python/test_hot_paths.py
"""

import pathlib
import platform
import re
import shutil
import subprocess

import pytest

pytestmark = pytest.mark.skipif(
    platform.system() != "Linux" or platform.machine() != "x86_64",
    reason="reads the x86-64 machine code of the linux64 binary",
)

HOT = {
    "fmi2SetReal": "set_some_reals_guarded",
    "fmi2GetReal": "get_real_guarded",
    "fmi2DoStep": "do_step_guarded",
    "fmi2SetTime": "set_time_guarded",
    "fmi2GetDerivatives": "me_array_guarded",
    "fmi2GetEventIndicators": "me_array_guarded",
}
ALLOWED = re.compile(
    r"^pow(@|$)|panic_cannot_unwind|(get_real|set_some_reals|do_step|set_time|me_array)_guarded"
)


def _tool(name):
    path = shutil.which(name)
    assert path, f"{name} (binutils) is needed: apt install binutils"
    return path


def _run(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


ROOT = pathlib.Path(__file__).resolve().parents[2]


def _release_library(package, library):
    """The release build of a model's library, as `cargo run -p build-fmu --release` packages
    it for linux64 on this host (same rustc, same profile). The copies in the archives are
    stripped, so the internal symbols this test names are read from this unstripped build;
    `cargo build` is a no-op when it is up to date."""
    subprocess.run(["cargo", "build", "-q", "--release", "-p", package], cwd=ROOT, check=True)
    so = ROOT / "target" / "release" / library
    assert so.is_file(), so
    return so


@pytest.fixture(scope="module")
def linux64_so():
    return _release_library("hydraulic-damper", "libhydraulic_damper.so")


@pytest.fixture(scope="module")
def vehicle_so():
    """The vehicle FMU's library (QuarterCarBody), the second model over the same layer."""
    return _release_library("quarter-car-body", "libquarter_car_body.so")


@pytest.fixture(scope="module")
def fullcar_so():
    """The full-car body's library (FullCarBody), the third model over the same layer."""
    return _release_library("full-car-body", "libfull_car_body.so")


def call_targets(so, function, prefix=False):
    """The names of everything `function` (or the first symbol starting with it) calls or
    jumps to outside its own body (a tail call): direct and through the GOT."""
    symbols = {}
    for line in _run(_tool("nm"), "--defined-only", str(so)).splitlines():
        parts = line.split()
        if len(parts) == 3:
            symbols[int(parts[0], 16)] = parts[2]
    slots = {}
    for line in _run(_tool("readelf"), "-rW", str(so)).splitlines():
        parts = line.split()
        if len(parts) >= 4 and re.fullmatch(r"[0-9a-f]{8,16}", parts[0]):
            if parts[2].endswith("RELATIVE"):
                slots[int(parts[0], 16)] = symbols.get(int(parts[3], 16), f"?{parts[3]}")
            elif len(parts) >= 5:
                slots[int(parts[0], 16)] = parts[4]
    text = _run(_tool("objdump"), "-d", "--no-show-raw-insn", str(so))
    name = re.escape(function) + (r"[^>]*" if prefix else "")
    m = re.search(rf"^[0-9a-f]+ <{name}>:\n(.*?)(?:\n\n|\Z)", text, re.S | re.M)
    assert m, f"{function} not found in the disassembly of {so}"
    targets = []
    for line in m.group(1).splitlines():
        if not re.search(r"\t(call|jmp)", line):
            continue
        if re.search(r"\tjmp\s+\*%r", line):
            # A jump through a register: a jump table of a `match` within the function.
            continue
        direct = re.search(r"(?:call|jmp)\s+[0-9a-f]+ <([^>]+)>", line)
        via_got = re.search(r"(?:call|jmp)\s+\*0x[0-9a-f]+\(%rip\)\s+# ([0-9a-f]+)", line)
        if direct:
            # A jump within the function (`<fmi2DoStep+0x14>`) is a branch, not a call.
            if "\tjmp" in line and re.fullmatch(name + r"\+0x[0-9a-f]+", direct.group(1)):
                continue
            targets.append(direct.group(1))
        elif via_got:
            targets.append(slots.get(int(via_got.group(1), 16), f"?slot {via_got.group(1)}"))
        else:
            targets.append(f"indirect: {line.strip()}")
    return targets


@pytest.mark.parametrize("function", sorted(HOT))
def test_hot_entry_point_calls_only_pow_and_its_guarded_path(linux64_so, function):
    targets = call_targets(linux64_so, function)
    guarded = [t for t in targets if HOT[function] in t]
    assert guarded, f"{function} never falls back to {HOT[function]}: {targets}"
    others = sorted({t for t in targets if not ALLOWED.search(t)})
    assert not others, f"{function}'s hot path calls code that may panic or allocate: {others}"


@pytest.mark.parametrize("function", sorted(HOT))
def test_the_vehicle_fmus_hot_entry_points_are_panic_free_too(vehicle_so, function):
    """The layer's hot paths with the vehicle model's own hot methods inlined."""
    targets = call_targets(vehicle_so, function)
    assert any(HOT[function] in t for t in targets), targets
    others = sorted({t for t in targets if not ALLOWED.search(t)})
    assert not others, f"QuarterCarBody {function}'s hot path may panic or allocate: {others}"


@pytest.mark.parametrize("function", sorted(HOT))
def test_the_full_car_fmus_hot_entry_points_are_panic_free_too(fullcar_so, function):
    """The layer's hot paths with the full car's own hot methods inlined."""
    targets = call_targets(fullcar_so, function)
    assert any(HOT[function] in t for t in targets), targets
    others = sorted({t for t in targets if not ALLOWED.search(t)})
    assert not others, f"FullCarBody {function}'s hot path may panic or allocate: {others}"


def test_the_check_sees_a_panicking_call(linux64_so):
    """The check is not vacuous: the guarded general path itself calls the panic machinery
    (catch_unwind's payload handling, formatting of messages)."""
    targets = call_targets(linux64_so, "_ZN9fmi_layer4fmi23ffi16get_real_guarded", prefix=True)
    assert any(not ALLOWED.search(t) for t in targets), targets
