"""The quarter-car rig runs with either FMU: the same rig cases with HydraulicDamper.fmu (FMI 2.0)
and HydraulicDamper-fmi3.fmu (FMI 3.0), loaded through quartercar.fmu_master.open_fmu (fmpy's
FMU2Slave/FMU2Model or FMU3Slave/FMU3Model), give the same figures.

Both archives hold the same binary, so a coupling that makes the same calls must produce the same
numbers; the tolerance 1e-12 (relative) leaves room only for rounding, none for a coupling that
treats the FMI 3.0 FMU differently (a wrong parameter type, a missed setting, another event
handling). The CLI test runs `python -m quartercar` with `--fmu` of either archive.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from quartercar.bump import transient
from quartercar.fmu_master import FmuDamper, fmi_major_version
from quartercar.fmu_params import parameter_table
from quartercar.me_coupling import MeDamper, transient_me
from quartercar.model import SDOF, Bump, QuarterCar
from quartercar.sweep import conventional, modified
from quartercar.transmissibility import steady_state

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOL = 1e-12


@pytest.fixture(scope="module")
def fmus(hd_fmu_path):
    fmu2 = str(hd_fmu_path)
    fmu3 = str(hd_fmu_path.with_name(hd_fmu_path.stem + "-fmi3.fmu"))
    assert os.path.isfile(fmu3), f"{fmu3} missing (cargo run -p build-fmu --release writes it)"
    return fmu2, fmu3


@pytest.fixture(scope="module")
def dampers(fmus):
    ds = [FmuDamper(p, instance_name=f"rig_fmi{v}") for p, v in zip(fmus, (2, 3))]
    yield ds
    for d in ds:
        d.close()


def _close(a, b, what):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, what
    scale = max(np.max(np.abs(a)), np.max(np.abs(b)), 1e-300)
    err = np.max(np.abs(a - b)) / scale
    print(f"{what}: max |FMI 2.0 - FMI 3.0| / max = {err:.2e}")
    assert err <= TOL, f"{what}: FMI 2.0 and FMI 3.0 rigs differ by {err:.2e} (relative)"


def test_the_loader_detects_the_version_from_the_model_description(fmus, dampers):
    assert [fmi_major_version(p) for p in fmus] == [2, 3]
    assert [d.fmi_version for d in dampers] == [2, 3]
    # the FMI 3.0 archive runs through fmpy's FMU3Slave, not an FMI 2.0 entry point
    assert type(dampers[1].fmu._f3).__name__ == "FMU3Slave"
    assert type(dampers[0].fmu).__name__ == "FMU2Slave"


def test_the_parameter_tables_of_both_fmus_are_equal(fmus):
    """The rig's parameter handling (names, types in FMI 2.0 terms, start, min/max, unit,
    description) reads the same table from either modelDescription.xml."""
    t2, t3 = (parameter_table(p) for p in fmus)
    assert list(t2) == list(t3)
    for name in t2:
        assert t2[name] == t3[name], f"{name}: {t2[name]} vs {t3[name]}"
    assert {i.type for i in t3.values()} == {"Real", "Integer", "Boolean"}


# Non-default values of every kind of parameter (Float64 fixed and tunable, Int32, Boolean), so
# that one the loading layer failed to set would show.
OTHER = dict(k=20000.0, X_i=0.0025, A_R=3.3e-4, Cd2=0.65, reliefSplit=True)


@pytest.mark.parametrize("params", [conventional(2), modified(2, 1.0), modified(4, 1.3, **OTHER)],
                         ids=["conventional", "modified", "modified-n4-other"])
def test_bump_trajectories_agree(dampers, params):
    res = []
    for d in dampers:
        d.configure(params)
        res.append(transient(d, Bump(), QuarterCar(), t_end=1.5))
    a, b = res
    for k in ("x_max", "xd_absmax", "x1_max", "x_min"):
        assert math.isclose(a.peaks[k], b.peaks[k], rel_tol=TOL, abs_tol=0.0), (k, a.peaks[k], b.peaks[k])
    _close(a.y, b.y, f"bump {params.label}: states")


@pytest.mark.parametrize("model,params,f_hz", [
    (QuarterCar(), conventional(2), 1.0),
    (QuarterCar(), modified(2, 1.0), 11.0),
    (SDOF(), modified(2, 0.7), 5.0),
], ids=["qc-conventional-1Hz", "qc-modified-11Hz", "sdof-modified-5Hz"])
def test_transmissibility_points_agree(dampers, model, params, f_hz):
    res = []
    for d in dampers:
        d.configure(params)
        res.append(steady_state(model, d, f_hz))
    a, b = res
    assert a.steady and b.steady
    keys = ("T_disp", "T_vel", "p12_amp") if model.name == "sdof" else ("T_disp", "T_disp_peak", "T_vel", "Tu_disp")
    _close([getattr(a, k) for k in keys], [getattr(b, k) for k in keys], f"{params.label} {f_hz} Hz {keys}")


def test_implicit_coupling_agrees(dampers):
    """The linearly implicit coupling (directional derivatives through the loading layer)."""
    res = []
    for d in dampers:
        d.configure(modified(2, 1.0))
        res.append(transient(d, Bump(), QuarterCar(), t_end=1.0, coupling="ros34pw2", step=2e-3))
    _close(res[0].y, res[1].y, "implicit ROS34PW2 bump: states")


def test_model_exchange_coupling_agrees(fmus):
    """The Model Exchange coupling: one integrator for the car and the FMU's energy, valve
    events from the event indicators (fmi3UpdateDiscreteStates for the FMI 3.0 FMU)."""
    params = modified(2, 1.0)
    res = []
    for p, v in zip(fmus, (2, 3)):
        me = MeDamper(p, params, instance_name=f"rig_me_fmi{v}")
        try:
            assert type(me.fmu).__name__ == ("FMU2Model" if v == 2 else "Fmi3As2")
            res.append(transient_me(me, Bump(), QuarterCar(), t_end=1.0))
        finally:
            me.close()
    a, b = res
    assert a.n_valve_events == b.n_valve_events > 0
    _close(a.y, b.y, "ME bump: states")
    _close(a.energy, b.energy, "ME bump: FMU energy")
    _close([e[0] for e in a.events], [e[0] for e in b.events], "ME bump: event times")


def test_the_cli_gives_the_same_numbers_with_either_fmu(fmus, tmp_path):
    """`python -m quartercar bump --fmu X` writes the same CSV for both archives (the CLI's
    parameter handling reads the case's parameters from either modelDescription)."""
    cols = []
    for p, v in zip(fmus, (2, 3)):
        out = tmp_path / f"bump-fmi{v}.csv"
        r = subprocess.run([sys.executable, "-m", "quartercar", "bump", "--fmu", p, "--case", "mod:n=2,nu=1.0",
                            "--set", "k=20000", "--bump-time", "1.0", "--no-progress", "--out", str(out)],
                           cwd=ROOT, env={**os.environ, "PYTHONPATH": os.path.join(ROOT, "rig")},
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        # the header follows the '#' provenance lines; genfromtxt skips the '#' units row after it
        n_meta = next(i for i, ln in enumerate(out.read_text().splitlines()) if not ln.startswith("#"))
        data = np.genfromtxt(out, delimiter=",", names=True, skip_header=n_meta)
        cols.append(data)
    a, b = cols
    assert a.dtype.names == b.dtype.names and len(a.dtype.names) > 3
    for name in a.dtype.names:
        _close(a[name], b[name], f"CLI bump CSV column {name}")
