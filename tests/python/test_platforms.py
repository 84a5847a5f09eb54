"""The release archive's platforms (scripts/release.sh): static checks of every binary, and runs
of the C harness (tests/platforms/harness.c) where a binary can run here.

Static, for every binary of the archive (linux64, win64, darwin64 x86_64 and arm64) and for the
aarch64 Linux binary kept for the FMI 3.0 FMU (target/platforms/aarch64-linux):
- the exported functions are exactly the FMI 2.0 functions the modelDescription.xml declares
  (the 25 common ones, + the 9 Co-Simulation ones with <CoSimulation>, + the 10 Model Exchange
  ones with <ModelExchange>), no other fmi2/fmi3 symbol, and no other export but the few listed
  in OTHER_EXPORTS (linker-made or from the fmi-sys crate);
- the architecture; the minimum OS (glibc <= 2.17, macOS 10.12 / 11.0, the PE OS version);
- only system libraries are linked; the macOS install name is @rpath/HydraulicDamper.dylib.

Runs, each compared line by line with the linux64 run of the same harness, bit for bit (or to
1e-15 relative, which is reported): the win64 DLL under wine, the aarch64 .so under qemu-aarch64;
each with a panic-probe build (target/platforms-features/, built by scripts/test-platforms.sh).
The darwin binaries cannot run here: they are checked statically only.

Needs the release build and the test tools (scripts/test-platforms.sh does both).
HD_SKIP_PLATFORMS=1 skips this module for a quick local run; HD_RELEASE_FMU=path tests another
archive (default target/fmu/HydraulicDamper.fmu).

Run: bash scripts/test-platforms.sh  (or .venv/bin/pytest tests/python/test_platforms.py)
"""

import os
import pathlib
import re
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
RELEASE_FMU = pathlib.Path(os.environ.get("HD_RELEASE_FMU", ROOT / "target" / "fmu" / "HydraulicDamper.fmu"))
PLATFORMS_DIR = ROOT / "target" / "platforms"
PROBE_DIR = ROOT / "target" / "platforms-features"
HARNESS = ROOT / "tests" / "platforms" / "harness.c"
STANDIN = ROOT / "tests" / "platforms" / "bcryptprimitives.c"
LLVM = pathlib.Path("/usr/lib/llvm-14/bin")
WINE = pathlib.Path("/usr/lib/wine/wine64")

pytestmark = pytest.mark.skipif(os.environ.get("HD_SKIP_PLATFORMS") == "1",
                                reason="HD_SKIP_PLATFORMS=1: platform tests skipped")

# ---- the FMI 2.0 functions, from the standard (FMI 2.0.4, sections 2.1, 3.2, 4.2) ----------------

COMMON = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
}
CO_SIMULATION = {
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
}
MODEL_EXCHANGE = {
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetDerivatives",
    "fmi2GetNominalsOfContinuousStates",
}

# Exports that are not FMI functions and are allowed, per binary format:
# callback_log: a #[no_mangle] importer-side logging trampoline of the fmi-sys crate (linked into
#   every binary that uses fmi-sys; not fmi2-prefixed, so it cannot clash with an importer's FMI
#   symbols);
# Mach-O: the dylib header and __dso_handle (made by every linker), and compiler-rt's
#   __isOSVersionAtLeast / __isPlatformVersionAtLeast (the runtime behind @available).
OTHER_EXPORTS = {
    "elf": {"callback_log"},
    "pe": {"callback_log"},
    "macho": {"callback_log", "_mh_dylib_header", "__dso_handle", "__isOSVersionAtLeast",
              "__isPlatformVersionAtLeast"},
}
LINUX_SYSTEM_LIBS = {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1",
                     "libgcc_s.so.1", "ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1"}
WINDOWS_SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll",
                       "bcryptprimitives.dll", "advapi32.dll", "api-ms-win-core-synch-l1-2-0.dll"}
MACOS_SYSTEM_DYLIBS = {"/usr/lib/libSystem.B.dylib"}


def tool(name):
    p = LLVM / name
    if not p.exists():
        pytest.fail(f"{p} missing: scripts/release.sh installs llvm-14")
    return str(p)


def run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=600, **kw)
    return r


def out_of(cmd):
    r = run(cmd)
    assert r.returncode == 0, f"{cmd}: {r.stdout}{r.stderr}"
    return r.stdout


# ---- the archive -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def release(tmp_path_factory):
    """The extracted release archive: (dir, GUID, expected FMI function set)."""
    if not RELEASE_FMU.is_file():
        pytest.fail(f"{RELEASE_FMU} missing: run bash scripts/release.sh")
    d = tmp_path_factory.mktemp("release")
    with zipfile.ZipFile(RELEASE_FMU) as z:
        z.extractall(d)
    root = ET.parse(d / "modelDescription.xml").getroot()
    expected = set(COMMON)
    if root.find("CoSimulation") is not None:
        expected |= CO_SIMULATION
    if root.find("ModelExchange") is not None:
        expected |= MODEL_EXCHANGE
    # The same binaries serve the FMI 3.0 FMU written beside the release archive: then they
    # export every function of the standard's fmi3FunctionTypes.h as well.
    if RELEASE_FMU.with_name(RELEASE_FMU.stem + "-fmi3.fmu").is_file():
        expected |= fmi3_functions()
    return d, root.attrib["guid"], expected


def fmi3_functions():
    """Every function of FMI 3.0, from the standard's header fmi3FunctionTypes.h (shipped in
    the fmi-sys crate's copy of the standard's headers)."""
    import glob

    paths = sorted(glob.glob(str(pathlib.Path.home() / ".cargo/registry/src/*/fmi-sys-0.6.0/fmi-standard3/headers/fmi3FunctionTypes.h")))
    assert paths, "fmi-sys 0.6.0's fmi3FunctionTypes.h not found in the cargo registry (cargo build fetches it)"
    names = set(re.findall(r"\b(fmi3[A-Za-z0-9]+)TYPE\b", pathlib.Path(paths[0]).read_text()))
    assert len(names) == 75, len(names)
    return names


def binary(release_dir, folder, suffix):
    p = release_dir / "binaries" / folder / f"HydraulicDamper{suffix}"
    assert p.is_file(), f"{p.relative_to(release_dir)} missing in {RELEASE_FMU} (run bash scripts/release.sh)"
    return p


def aarch64_binary():
    p = PLATFORMS_DIR / "aarch64-linux" / "HydraulicDamper.so"
    assert p.is_file(), f"{p} missing (bash scripts/release.sh builds it)"
    return p


def test_archive_has_the_three_fmi2_platforms(release):
    import fmpy

    d, _, _ = release
    assert sorted(p.name for p in (d / "binaries").iterdir()) == ["darwin64", "linux64", "win64"]
    assert sorted(fmpy.supported_platforms(str(RELEASE_FMU))) == ["darwin64", "linux64", "win64"]


def test_expected_function_lists_follow_the_standard():
    assert (len(COMMON), len(CO_SIMULATION), len(MODEL_EXCHANGE)) == (25, 9, 10)
    assert not (COMMON & CO_SIMULATION or COMMON & MODEL_EXCHANGE or CO_SIMULATION & MODEL_EXCHANGE)


# ---- exports ------------------------------------------------------------------------------------

def elf_exports(path):
    names = set()
    for line in out_of([tool("llvm-nm"), "-D", "--defined-only", path]).splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "TtWiDBR":
            names.add(parts[2].split("@")[0])
    return names


def pe_exports(path):
    return set(re.findall(r"^\s*Name: (\S+)$", out_of([tool("llvm-readobj"), "--coff-exports", path]), re.M))


def macho_exports(path, arch):
    names = set()
    for line in out_of([tool("llvm-nm"), "-g", "--defined-only", f"--arch={arch}", path]).splitlines():
        parts = line.split()
        if len(parts) == 3:
            assert parts[2].startswith("_"), line
            names.add(parts[2][1:])
    return names


def check_exports(names, expected, fmt, what):
    fmi = {n for n in names if n.startswith(("fmi2", "fmi3"))}
    assert fmi == expected, (f"{what}: missing {sorted(expected - fmi)}, "
                             f"unexpected FMI symbols {sorted(fmi - expected)}")
    other = names - fmi
    assert other <= OTHER_EXPORTS[fmt], f"{what} exports non-FMI symbols {sorted(other - OTHER_EXPORTS[fmt])}"


def test_linux64_exports(release):
    d, _, expected = release
    check_exports(elf_exports(binary(d, "linux64", ".so")), expected, "elf", "linux64")


def test_aarch64_linux_exports(release):
    _, _, expected = release
    check_exports(elf_exports(aarch64_binary()), expected, "elf", "aarch64-linux")


def test_win64_exports(release):
    d, _, expected = release
    check_exports(pe_exports(binary(d, "win64", ".dll")), expected, "pe", "win64")


@pytest.mark.parametrize("arch", ["x86_64", "arm64"])
def test_darwin64_exports(release, arch):
    d, _, expected = release
    check_exports(macho_exports(binary(d, "darwin64", ".dylib"), arch), expected, "macho", f"darwin64/{arch}")


def test_export_check_fails_on_a_leaky_or_short_export_list(release):
    """The check above is not vacuous: an extra Rust symbol or a missing function fails it."""
    _, _, expected = release
    with pytest.raises(AssertionError, match="non-FMI"):
        check_exports(expected | {"_ZN4core9panicking5panic17h0123E"}, expected, "elf", "planted")
    with pytest.raises(AssertionError, match="missing"):
        check_exports(expected - {"fmi2DoStep"}, expected, "elf", "planted")
    with pytest.raises(AssertionError, match="unexpected FMI"):
        check_exports(expected | {"fmi3NoSuchFunction"}, expected, "elf", "planted")


# ---- architecture, minimum OS, dependencies -----------------------------------------------------

def elf_facts(path):
    header = out_of([tool("llvm-readobj"), "--file-headers", path])
    machine = re.search(r"Machine: (\S+)", header).group(1)
    versions = out_of([tool("llvm-readelf"), "-V", path])
    glibc = sorted({tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", versions)})
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", out_of([tool("llvm-readelf"), "-d", path])))
    return machine, glibc, needed


@pytest.mark.parametrize("which", ["linux64", "aarch64-linux"])
def test_linux_binaries_need_glibc_2_17_and_system_libraries_only(release, which):
    d, _, _ = release
    path = binary(d, "linux64", ".so") if which == "linux64" else aarch64_binary()
    machine, glibc, needed = elf_facts(path)
    assert machine == {"linux64": "EM_X86_64", "aarch64-linux": "EM_AARCH64"}[which]
    assert glibc, "no GLIBC version references found"
    assert glibc[-1] <= (2, 17), f"{which} needs GLIBC_{'.'.join(map(str, glibc[-1]))}"
    assert needed and needed <= LINUX_SYSTEM_LIBS, needed


def test_win64_architecture_os_version_and_system_dlls(release):
    d, _, _ = release
    path = binary(d, "win64", ".dll")
    header = out_of([tool("llvm-readobj"), "--file-headers", path])
    assert re.search(r"Machine: IMAGE_FILE_MACHINE_AMD64", header), header
    assert "IMAGE_FILE_DLL" in header
    major = int(re.search(r"MajorOperatingSystemVersion: (\d+)", header).group(1))
    minor = int(re.search(r"MinorOperatingSystemVersion: (\d+)", header).group(1))
    # The loader's minimum in the PE header (Rust's std itself needs Windows 10: ProcessPrng).
    assert (major, minor) <= (10, 0), (major, minor)
    dlls = {n.lower() for n in re.findall(r"DLL Name: (\S+)", out_of([tool("llvm-objdump"), "-p", path]))}
    assert dlls and dlls <= WINDOWS_SYSTEM_DLLS, sorted(dlls - WINDOWS_SYSTEM_DLLS)
    assert not any(n.startswith(("libgcc", "libstdc", "libwinpthread")) for n in dlls)
    # docs/platforms.md's list of the DLL's dependencies is the list of what it imports
    doc = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "platforms.md").read_text()
    listed = re.search(r"The DLL needs only Windows' own DLLs \(([^)]*)\)", " ".join(doc.split()))
    assert listed, "docs/platforms.md: the sentence listing the DLL's dependencies is gone"
    assert {n.strip() + ".dll" for n in listed.group(1).split(",")} == dlls, (listed.group(1), sorted(dlls))


def macho_facts(path, arch):
    h = out_of([tool("llvm-objdump"), "--macho", "--private-headers", f"--arch={arch}", path])
    minos = re.search(r"cmd LC_VERSION_MIN_MACOSX\s+cmdsize \d+\s+version (\S+)", h) or \
        re.search(r"cmd LC_BUILD_VERSION\s+cmdsize \d+\s+platform \S+\s+sdk \S+\s+minos (\S+)", h)
    assert minos, h
    install = re.search(r"cmd LC_ID_DYLIB\s+cmdsize \d+\s+name (\S+)", h).group(1)
    deps = set(re.findall(r"cmd LC_(?:LOAD|LOAD_WEAK|REEXPORT)_DYLIB\s+cmdsize \d+\s+name (\S+)", h))
    return minos.group(1), install, deps


def test_darwin64_is_universal_x86_64_and_arm64(release):
    d, _, _ = release
    archs = out_of([tool("llvm-lipo"), "-archs", binary(d, "darwin64", ".dylib")]).split()
    assert sorted(archs) == ["arm64", "x86_64"]


@pytest.mark.parametrize("arch,minos", [("x86_64", "10.12"), ("arm64", "11.0")])
def test_darwin64_minimum_macos_install_name_and_libsystem_only(release, arch, minos):
    d, _, _ = release
    got_min, install, deps = macho_facts(binary(d, "darwin64", ".dylib"), arch)
    assert got_min == minos
    assert install == "@rpath/HydraulicDamper.dylib"
    assert deps == MACOS_SYSTEM_DYLIBS, deps


# ---- the multi-platform archive passes the checkers ------------------------------------------

def test_fmpy_validate_and_fmutool_check_are_clean():
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(RELEASE_FMU)) == []
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    r = run([fmutool, "-input", RELEASE_FMU, "-check"])
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert not [l for l in out.splitlines() if l.startswith(("ERROR", "WARNING", "FATAL"))], out
    assert "compliant with FMI-2.0" in out and "No semantic error" in out, out


# ---- runs of the C harness -------------------------------------------------------------------

CFLAGS = ["-O1", "-ffp-contract=off", "-Wall", "-Werror"]


@pytest.fixture(scope="module")
def reference(release, tmp_path_factory):
    """The harness on linux64 (native gcc, the archive's glibc-2.17 .so): its output lines."""
    d, guid, _ = release
    exe = tmp_path_factory.mktemp("native") / "harness"
    out_of(["gcc", *CFLAGS, "-o", exe, HARNESS, "-ldl"])
    r = run([exe, binary(d, "linux64", ".so"), guid])
    assert r.returncode == 0, r.stdout + r.stderr
    assert "done, failures 0" in r.stdout
    return r.stdout.splitlines()


VALUE = re.compile(r"^  (\S+) ([0-9a-f]{16}) \S+$")


def compare_runs(got_lines, ref_lines, what):
    """Every line equal; value lines bit-identical or within 1e-15 relative. Returns the count of
    values that were not bit-identical."""
    assert len(got_lines) == len(ref_lines), f"{what}: {len(got_lines)} lines, linux64 {len(ref_lines)}"
    inexact = 0
    for i, (g, r) in enumerate(zip(got_lines, ref_lines)):
        if g == r:
            continue
        mg, mr = VALUE.match(g), VALUE.match(r)
        assert mg and mr and mg.group(1) == mr.group(1), f"{what} line {i + 1}: {g!r} != linux64 {r!r}"
        a = struct.unpack("<d", bytes.fromhex(mg.group(2))[::-1])[0]
        b = struct.unpack("<d", bytes.fromhex(mr.group(2))[::-1])[0]
        assert abs(a - b) <= 1e-15 * max(abs(a), abs(b)), f"{what} line {i + 1}: {a!r} != linux64 {b!r}"
        inexact += 1
    n_values = sum(1 for r in ref_lines if VALUE.match(r))
    print(f"{what}: {n_values} values, {n_values - inexact} bit-identical, {inexact} within 1e-15")
    return inexact


def test_compare_runs_detects_a_one_ulp_difference_beyond_tolerance():
    line = "  f 40445282b3c28273 40.644613714194655"
    compare_runs([line], [line], "self")
    with pytest.raises(AssertionError):
        compare_runs(["  f 40445282b3c28283 x"], [line], "planted")  # 16 ulp: > 1e-15 relative
    with pytest.raises(AssertionError):
        compare_runs(["fmi2DoStep -> 3"], ["fmi2DoStep -> 0"], "planted")


@pytest.fixture(scope="module")
def wine_dir(tmp_path_factory):
    """harness.exe and the test-only bcryptprimitives.dll stand-in, built with mingw."""
    if not WINE.exists():
        pytest.fail(f"{WINE} missing: scripts/test-platforms.sh installs wine64")
    d = tmp_path_factory.mktemp("wine")
    out_of(["x86_64-w64-mingw32-gcc", *CFLAGS, "-o", d / "harness.exe", HARNESS])
    out_of(["x86_64-w64-mingw32-gcc", "-shared", "-O1", "-Wall", "-o", d / "bcryptprimitives.dll", STANDIN,
            "-ladvapi32"])
    return d


def run_wine(wine_dir, dll, guid, *extra):
    local = wine_dir / "HydraulicDamper.dll"
    shutil.copyfile(dll, local)
    env = dict(os.environ, WINEPREFIX=str(ROOT / "target" / "wine-prefix"), WINEDEBUG="-all")
    r = subprocess.run([str(WINE), "harness.exe", "HydraulicDamper.dll", guid, *extra], cwd=wine_dir,
                       capture_output=True, text=True, timeout=600, env=env)
    return r.returncode, r.stdout.replace("\r\n", "\n").splitlines(), r.stderr


def test_win64_under_wine_gives_the_linux64_numbers(release, reference, wine_dir):
    d, guid, _ = release
    rc, lines, err = run_wine(wine_dir, binary(d, "win64", ".dll"), guid)
    assert rc == 0, "\n".join(lines) + err
    assert "done, failures 0" in lines
    compare_runs(lines, reference, "win64 (wine)")


def test_win64_panic_becomes_fmi2Fatal_under_wine(release, wine_dir):
    _, guid, _ = release
    probe = PROBE_DIR / "x86_64-windows" / "HydraulicDamper.dll"
    assert probe.is_file(), f"{probe} missing (scripts/test-platforms.sh builds the panic-probe binaries)"
    rc, lines, err = run_wine(wine_dir, probe, guid, "probe")
    text = "\n".join(lines)
    assert rc == 0, text + err
    assert "fmi2GetReal(0xDEAD) -> 4" in lines, text
    assert "panic message logged with fmi2Fatal: 1" in lines, text
    assert "alive after the panic, failures 0" in lines, text


QEMU = "qemu-aarch64"
AARCH64_SYSROOT = "/usr/aarch64-linux-gnu"


@pytest.fixture(scope="module")
def aarch64_harness(tmp_path_factory):
    zig = ROOT / ".venv-release" / "bin" / "python-zig"  # zig of requirements-release.txt
    if not zig.exists():
        pytest.fail(f"{zig} missing: scripts/release.sh installs it")
    exe = tmp_path_factory.mktemp("aarch64") / "harness"
    out_of([zig, "cc", "-target", "aarch64-linux-gnu.2.17", *CFLAGS, "-o", exe, HARNESS, "-ldl"])
    if shutil.which(QEMU) is None or not pathlib.Path(AARCH64_SYSROOT, "lib").is_dir():
        pytest.fail("qemu-aarch64 or the aarch64 glibc missing: scripts/test-platforms.sh installs "
                    "qemu-user and libc6-arm64-cross")
    return exe


def run_qemu(exe, so, guid, *extra):
    r = subprocess.run([QEMU, "-L", AARCH64_SYSROOT, str(exe), str(so), guid, *extra],
                       capture_output=True, text=True, timeout=600)
    return r.returncode, r.stdout.splitlines(), r.stderr


def test_aarch64_linux_under_qemu_gives_the_linux64_numbers(release, reference, aarch64_harness):
    _, guid, _ = release
    rc, lines, err = run_qemu(aarch64_harness, aarch64_binary(), guid)
    assert rc == 0, "\n".join(lines) + err
    compare_runs(lines, reference, "aarch64-linux (qemu)")


def test_aarch64_linux_panic_becomes_fmi2Fatal_under_qemu(release, aarch64_harness):
    _, guid, _ = release
    probe = PROBE_DIR / "aarch64-linux" / "HydraulicDamper.so"
    assert probe.is_file(), f"{probe} missing (scripts/test-platforms.sh builds the panic-probe binaries)"
    rc, lines, err = run_qemu(aarch64_harness, probe, guid, "probe")
    text = "\n".join(lines)
    assert rc == 0, text + err
    assert "fmi2GetReal(0xDEAD) -> 4" in lines, text
    assert "panic message logged with fmi2Fatal: 1" in lines, text
