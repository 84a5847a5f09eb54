"""HydraulicDamper.fmu as a slave of libcosim (libcosimpy), compared with fmpy and the paper.

libcosim runs a fixed-step co-simulation (its times are integer nanoseconds). The inputs s_rel
and v_rel are prescribed per step with an override manipulator, the outputs are read with a
last-value observer after each step. The same sampled input is simulated with fmpy's
simulate_fmu, and both are checked against the paper's equations (scripts/compare_outputs.py
evaluates them independently of the FMU's code), all to a relative tolerance of 1e-9.

The FMU is target/fmu/HydraulicDamper.fmu (built with `cargo run -p build-fmu --release` if it
is missing), or the file named by HYDRAULIC_DAMPER_FMU.
"""

import importlib.util
import math
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

_spec = importlib.util.spec_from_file_location("compare_outputs", ROOT / "scripts" / "compare_outputs.py")
co = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(co)

STEP_NS = 1_000_000  # 1 ms
H = STEP_NS * 1e-9
N_STEPS = 400


@pytest.fixture(scope="module")
def fmu_path(hd_fmu_path):
    """The FMU of conftest.py (built if missing, or $HYDRAULIC_DAMPER_FMU)."""
    return hd_fmu_path


def sampled_input():
    """Inputs held over step k, sampled at t_k = k·H: a displacement with its exact velocity.

    Up to 0.25 s z(t) = 0.04 sin(2π·2 t) + 0.003 sin(2π·13 t), whose velocity changes sign
    several times (both relief regimes, briefly closed); then the slow, small
    z(t) = 0.0008 sin(2π·1.5 t) keeps the relief valves closed.
    """
    t = np.arange(N_STEPS) * H
    w1, w2, w3 = 2 * math.pi * 2.0, 2 * math.pi * 13.0, 2 * math.pi * 1.5
    fast = t < 0.25
    s = np.where(fast, 0.04 * np.sin(w1 * t) + 0.003 * np.sin(w2 * t), 0.0008 * np.sin(w3 * t))
    v = np.where(fast, 0.04 * w1 * np.cos(w1 * t) + 0.003 * w2 * np.cos(w2 * t), 0.0008 * w3 * np.cos(w3 * t))
    return t, s, v


def run_libcosim(fmu, s, v, params):
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)  # libcosim logs every FMI call at debug level
    from libcosimpy.CosimEnums import CosimExecutionState
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    slave = CosimLocalSlave(fmu_path=str(fmu), instance_name="damper")
    idx = execution.add_local_slave(local_slave=slave)
    assert idx >= 0, "libcosim could not add the FMU as a slave"

    names = {d.name.decode(): d.reference for d in execution.slave_variables(idx)}
    for name, vr in co.VR.items():
        assert names.get(name) == vr, f"libcosim sees {name} at vr {names.get(name)}, interface says {vr}"

    for name, value in params.items():
        vr = co.VR[name]
        if isinstance(value, bool):
            ok = execution.boolean_initial_value(idx, vr, value)
        elif isinstance(value, int):
            ok = execution.integer_initial_value(idx, vr, value)
        else:
            ok = execution.real_initial_value(idx, vr, value)
        assert ok, f"libcosim could not set the initial value of {name}"

    manipulator = CosimManipulator.create_override()
    assert execution.add_manipulator(manipulator=manipulator)
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer=observer)

    real_vrs = [co.VR[n] for n in co.REAL_OUTPUTS]
    rows = []
    for k, (sk, vk) in enumerate(zip(s, v)):
        assert manipulator.slave_real_values(idx, [co.VR["s_rel"], co.VR["v_rel"]], [float(sk), float(vk)])
        assert execution.step(), f"libcosim step {k} failed: {execution.status()}"
        reals = observer.last_real_values(idx, real_vrs)
        valve = observer.last_integer_values(idx, [co.VR["valve"]])[0]
        row = dict(zip(co.REAL_OUTPUTS, reals))
        row["valve"] = valve
        rows.append(row)
    status = execution.status()
    assert status.current_time == N_STEPS * STEP_NS
    assert CosimExecutionState(status.state) != CosimExecutionState.ERROR
    return rows


def run_fmpy(fmu, t, s, v, params):
    """fmpy's co-simulation loop on the same input; row k+1 is after the step from t_k."""
    inputs = np.zeros(len(t), dtype=[("time", np.float64), ("s_rel", np.float64), ("v_rel", np.float64)])
    inputs["time"], inputs["s_rel"], inputs["v_rel"] = t, s, v
    rows = co.fmpy_rows(str(fmu), inputs, N_STEPS * H, H, params)
    assert len(rows) == N_STEPS + 1
    for k, r in enumerate(rows):
        assert abs(r["time"] - k * H) < 1e-12
    return rows[1:]


CASES = {
    "modified (defaults)": {},  # the split relief form (docs/model.md D7)
    "modified eq. (11) as printed": {"reliefSplit": False},
    "conventional n=4": {"n": 4, "relief": False},
    "modified n=4 nu=1.3": {"n": 4, "nu": 1.3, "k": 20000.0, "X_i": 2.5e-3, "m": 300.0},
    "modified n=6 Cd2=0.6": {"n": 6, "Cd2": 0.6, "V0": 2.2e-4, "p0": 12e5, "gamma": 1.3},
}


@pytest.mark.parametrize("params", CASES.values(), ids=CASES.keys())
def test_libcosim_agrees_with_fmpy_and_paper(fmu_path, params):
    t, s, v = sampled_input()
    p = co.params_with(params)
    expected = co.expected_series(p, s.tolist(), v.tolist(), H, first_row_initial=False)
    valves = {r["valve"] for r in expected}
    if p["relief"]:
        assert valves == {-1, 0, 1}, "test input must cover all valve states"

    cosim = run_libcosim(fmu_path, s, v, params)
    ref = run_fmpy(fmu_path, t, s, v, params)

    failures = co.compare_rows("libcosim vs fmpy", cosim, ref)
    failures += co.compare_rows("libcosim vs paper", cosim, expected)
    failures += co.compare_rows("fmpy vs paper", ref, expected)
    assert not failures, "\n".join(failures)
