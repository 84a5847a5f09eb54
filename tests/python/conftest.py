"""Shared fixtures of the Python tests."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def hd_fmu_path():
    """target/fmu/HydraulicDamper.fmu (or $HYDRAULIC_DAMPER_FMU), built if it is missing."""
    env = os.environ.get("HYDRAULIC_DAMPER_FMU")
    if env:
        path = pathlib.Path(env)
        assert path.is_file(), f"HYDRAULIC_DAMPER_FMU={env} does not name a file"
        return path
    path = ROOT / "target" / "fmu" / "HydraulicDamper.fmu"
    if not path.is_file():
        subprocess.run(["cargo", "run", "-q", "-p", "build-fmu", "--release"], cwd=ROOT, check=True)
    assert path.is_file(), f"{path} missing after `cargo run -q -p build-fmu --release`"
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
