"""Shared fixtures of the Python tests."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


#: What target/fmu/HydraulicDamper.fmu is built from (as the Rust tests' common::is_up_to_date).
FMU_SOURCES = ("fmi-layer", "fmu-src", "modelDescription", "build-fmu", "Cargo.toml", "Cargo.lock")


def _newest_mtime(path: pathlib.Path) -> float:
    """Newest modification time of path and everything below it (0 if it does not exist)."""
    if not path.exists():
        return 0.0
    newest = path.stat().st_mtime
    if path.is_dir():
        for p in path.rglob("*"):
            newest = max(newest, p.stat().st_mtime)
    return newest


def fmu_is_stale(fmu: pathlib.Path, root: pathlib.Path = ROOT) -> bool:
    """True if the FMU is missing or older than any of its sources (FMU_SOURCES under root)."""
    if not fmu.is_file():
        return True
    built = fmu.stat().st_mtime
    return any(_newest_mtime(root / s) > built for s in FMU_SOURCES)


@pytest.fixture(scope="session")
def hd_fmu_path():
    """target/fmu/HydraulicDamper.fmu (or $HYDRAULIC_DAMPER_FMU), rebuilt with
    `cargo run -q -p build-fmu --release` when it is missing or older than any of its sources,
    so pytest never tests a stale FMU."""
    env = os.environ.get("HYDRAULIC_DAMPER_FMU")
    if env:
        path = pathlib.Path(env)
        assert path.is_file(), f"HYDRAULIC_DAMPER_FMU={env} does not name a file"
        return path
    path = ROOT / "target" / "fmu" / "HydraulicDamper.fmu"
    if fmu_is_stale(path):
        subprocess.run(["cargo", "run", "-q", "-p", "build-fmu", "--release"], cwd=ROOT, check=True)
    assert path.is_file(), f"{path} missing after `cargo run -q -p build-fmu --release`"
    assert not fmu_is_stale(path), f"{path} is still older than its sources after the rebuild"
    return path


# ---- fixtures of test_fmu_conformance.py and test_fmu_misuse.py ------------------------------


@pytest.fixture(scope="session")
def hd_model_description(hd_fmu_path):
    """The FMU's modelDescription.xml, parsed by fmpy."""
    import fmpy

    return fmpy.read_model_description(str(hd_fmu_path))


@pytest.fixture(scope="session")
def hd_lib(hd_fmu_path, tmp_path_factory):
    """binaries/linux64/HydraulicDamper.so of the extracted FMU, loaded with every FMI 2.0
    signature declared (fmu_ctypes.Library)."""
    import fmu_ctypes

    d = fmu_ctypes.extract_fmu(hd_fmu_path, tmp_path_factory.mktemp("hd_fmu"))
    return fmu_ctypes.Library(fmu_ctypes.shared_object(d))


@pytest.fixture
def new_slave(hd_lib, hd_model_description):
    """Factory of fmu_ctypes.Slave instances (right GUID by default), freed after the test."""
    import fmu_ctypes

    made = []

    def make(**kw):
        kw.setdefault("guid", hd_model_description.guid)
        s = fmu_ctypes.Slave(hd_lib, **kw)
        made.append(s)
        return s

    yield make
    for s in made:
        s.free()


# ---- quarter-car rig (tests/python/test_rig_*.py) --------------------------------------------
# The rig package lives in rig/quartercar; make it importable without installing it.
import sys as _sys  # noqa: E402

_RIG = str(ROOT / "rig")
if _RIG not in _sys.path:
    _sys.path.insert(0, _RIG)
