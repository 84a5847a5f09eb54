"""QuarterCarBody.fmu (vehicle-fmu/): validation, and the quarter car against references that
share no code with it.

References, written here from eq. (16) in matrix form (q = (x_s, x_u), M q'' + K q = d f + r x_road,
d = (-1, 1), r = (0, k_t)):

* zero-order-hold inputs: the exact discrete propagation of the linear system over each step,
  x_{k+1} = e^{Ah} x_k + (∫_0^h e^{As} ds) B u_k, from the matrix exponential of the augmented
  matrix [[A, B], [0, 0]] (scipy.linalg.expm);
* input derivatives (fmi2SetRealInputDerivatives, order 1) and the built-in roads: scipy
  solve_ivp (DOP853, rtol 1e-11) of the same matrix system with the input functions written out.

Co-Simulation integrates with RK4 on internal steps h_sub = 0.02/omega_max, graded towards the
bump's edges (vehicle-fmu/src/model.rs): measured agreement (largest error / largest value of the
states) 1.9e-8 (ZOH, 1 ms steps, 2 s), 1.2e-8 (ramps in one 0.2 s step), 2.5e-7 (bump, 10 ms steps);
Model Exchange (fmpy's CVode, rtol 1e-10): 2.9e-7. The tolerances below are 2.7-3.3x these.
"""
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import fmu_ctypes as fc

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import ssp_tools  # noqa: E402

M_S, M_U, K_S, K_T = 240.0, 36.0, 16000.0, 160000.0
VR = {"f": 1, "x_i": 2, "s_rel": 10, "v_rel": 11, "a_s": 12, "F_tyre_dyn": 13, "F_tyre": 14,
      "x_road": 15, "x_s": 20, "v_s": 21, "x_u": 22, "v_u": 23, "a_u": 26, "m_s": 100, "road": 105,
      "F_static": 200}


@pytest.fixture(scope="module")
def vehicle_fmu():
    ssp_tools.ensure_built()
    return ssp_tools.VEHICLE_FMU


@pytest.fixture(scope="module")
def so_path(vehicle_fmu, tmp_path_factory):
    d = fc.extract_fmu(vehicle_fmu, tmp_path_factory.mktemp("qcb"))
    return fc.shared_object(d, "QuarterCarBody")


@pytest.fixture(scope="module")
def lib(so_path):
    return fc.Library(so_path)


@pytest.fixture(scope="module")
def guid(vehicle_fmu):
    import fmpy
    return fmpy.read_model_description(str(vehicle_fmu)).guid


def system():
    """dy/dt = A y + B u, y = (x_s, x_u, v_s, v_u), u = (f, x_road)."""
    M = np.diag([M_S, M_U])
    K = np.array([[K_S, -K_S], [-K_S, K_S + K_T]])
    Bq = np.array([[-1.0, 0.0], [1.0, K_T]])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, np.zeros((2, 2))]])
    B = np.vstack([np.zeros((2, 2)), Mi @ Bq])
    return A, B


def zoh_reference(h, u):
    A, B = system()
    aug = np.zeros((6, 6))
    aug[:4, :4], aug[:4, 4:] = A, B
    E = expm(aug * h)
    Phi, Gam = E[:4, :4], E[:4, 4:]
    y = np.zeros(4)
    out = []
    for uk in u:
        y = Phi @ y + Gam @ uk
        out.append(y.copy())
    return np.array(out)


def ivp_reference(u_of_t, t_eval):
    A, B = system()
    sol = solve_ivp(lambda t, y: A @ y + B @ u_of_t(t), (0.0, t_eval[-1]), np.zeros(4), method="DOP853",
                    rtol=1e-11, atol=1e-14, t_eval=t_eval, max_step=1e-3)
    assert sol.success
    return sol.y.T


def states(s):
    st, v = s.get_real([VR["x_s"], VR["x_u"], VR["v_s"], VR["v_u"]])
    assert st == fc.OK, s.log
    return np.array(v)


def rel_err(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_fmpy_validate_is_clean(vehicle_fmu):
    from fmpy.validation import validate_fmu
    problems = validate_fmu(str(vehicle_fmu))
    assert problems == [], "\n".join(problems)


def test_fmutool_check_is_clean(vehicle_fmu):
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    r = subprocess.run([str(fmutool), "-input", str(vehicle_fmu), "-check"], capture_output=True, text=True,
                       timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert not [l for l in out.splitlines() if l.startswith(("ERROR", "WARNING", "FATAL"))], out
    assert "compliant with FMI-2.0" in out and "No semantic error" in out, out


def test_the_binary_exports_the_vehicle_and_not_the_damper(so_path):
    """44 fmi2 functions of the vehicle; none of the damper's fmi3 ones (feature `export` off)."""
    names = subprocess.run(["nm", "-D", "--defined-only", str(so_path)], capture_output=True, text=True,
                           check=True).stdout.split()
    assert len({n for n in names if n.startswith("fmi2")}) == 44
    assert not [n for n in names if n.startswith("fmi3")]


def test_cs_zero_order_hold_matches_the_matrix_exponential(lib, guid):
    """Force and road held over each 1 ms step (the co-simulation case): the FMU's states after
    every step equal the exact discrete propagation."""
    h, n = 1e-3, 2000
    t = h * np.arange(n)
    u = np.column_stack([300.0 * np.sin(2 * math.pi * 2.3 * t) + 100.0, 0.01 * np.sin(2 * math.pi * 1.1 * t)])
    ref = zoh_reference(h, u)
    with fc.Slave(lib, guid, name="zoh") as s:
        s.initialize()
        got = []
        for k in range(n):
            assert s.set_real([VR["f"], VR["x_i"]], u[k]) == fc.OK, s.log
            assert s.do_step(t[k], h) == fc.OK, s.log
            got.append(states(s))
        got = np.array(got)
        # the outputs of the last point from the states and inputs (eq. 16)
        _, (a_s, ftd, s_rel) = s.get_real([VR["a_s"], VR["F_tyre_dyn"], VR["s_rel"]])
    err = rel_err(got, ref)
    assert err < 6e-8, err
    x_s, x_u = ref[-1, 0], ref[-1, 1]
    f, xr = u[-1]
    assert a_s == pytest.approx((-K_S * (x_s - x_u) - f) / M_S, rel=1e-6, abs=1e-9)
    assert ftd == pytest.approx(K_T * (xr - x_u), rel=1e-6, abs=1e-6)
    assert s_rel == pytest.approx(x_s - x_u, rel=1e-6, abs=1e-12)


def test_cs_input_derivatives_follow_a_ramp_within_one_step(lib, guid):
    """fmi2SetRealInputDerivatives (order 1): a force ramp f = 2000 t N and a road ramp 0.05 t m
    over one 0.2 s step, against solve_ivp of the same inputs."""
    T = 0.2
    ref = ivp_reference(lambda t: np.array([2000.0 * t, 0.05 * t]), np.array([0.0, T]))[-1]
    with fc.Slave(lib, guid, name="ramp") as s:
        s.initialize()
        assert s.set_real_input_derivatives([VR["f"], VR["x_i"]], [1, 1], [2000.0, 0.05]) == fc.OK, s.log
        assert s.do_step(0.0, T) == fc.OK, s.log
        got = states(s)
        _, (f, xi) = s.get_real([VR["f"], VR["x_i"]])
    assert rel_err(got, ref) < 4e-8, (got, ref)
    assert (f, xi) == pytest.approx((400.0, 0.01), rel=1e-12)


def test_cs_bump_road_matches_solve_ivp(lib, guid):
    """road = 1: the paper's bump (eqs. 18-19) under the undamped car (f = 0), 10 ms steps."""
    h, n = 1e-2, 150
    tq = h * np.arange(1, n + 1)
    hb, u0, v = 0.1524, -0.2524, 5.0

    def road(t):
        uu = u0 + v * t
        return math.sqrt(hb * hb - uu * uu) if abs(uu) < hb else 0.0

    # solve_ivp restarted at the bump's edges (where the road's slope is infinite)
    A, B = system()
    rhs = lambda t, y: A @ y + B @ np.array([0.0, road(t)])  # noqa: E731
    y, ts, ref = np.zeros(4), 0.0, np.zeros((n, 4))
    for te in [(-hb - u0) / v, (hb - u0) / v, tq[-1]]:
        sol = solve_ivp(rhs, (ts, te), y, method="DOP853", rtol=1e-11, atol=1e-14, max_step=1e-3,
                        dense_output=True)
        sel = (tq > ts) & (tq <= te)
        ref[sel] = sol.sol(tq[sel]).T
        y, ts = sol.y[:, -1], te
    with fc.Slave(lib, guid, name="bump") as s:
        s.initialize(integers={VR["road"]: 1})
        got = []
        for k in range(n):
            assert s.do_step(k * h, h) == fc.OK, s.log
            got.append(states(s))
    err = rel_err(np.array(got), ref)
    print(f'bump error {err:.2e}')
    assert err < 8e-7, err


def test_me_with_cvode_matches_solve_ivp(vehicle_fmu):
    """Model Exchange, road = 2 (sine 5 mm at 3 Hz, time from fmi2SetTime) and a constant force
    (fmpy holds inputs between solver steps, so a time-varying input would not be exact),
    integrated by fmpy's CVode."""
    from fmpy import simulate_fmu
    res = simulate_fmu(str(vehicle_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                       start_values={"road": 2, "sine_X": 0.005, "sine_f": 3.0, "f": 150.0},
                       output_interval=1e-3, stop_time=2.0, output=["x_s", "x_u", "v_s", "v_u"])
    ref = ivp_reference(lambda tt: np.array([150.0, 0.005 * math.sin(2 * math.pi * 3.0 * tt)]), res["time"])
    got = np.column_stack([res["x_s"], res["x_u"], res["v_s"], res["v_u"]])
    err = rel_err(got, ref)
    print(f'ME error {err:.2e}')
    assert err < 8e-7, err


def test_bad_parameters_are_refused_with_a_message(lib, guid):
    with fc.Slave(lib, guid, name="bad") as s:
        assert s.set_real([VR["m_s"]], [-1.0]) == fc.ERROR
        assert any("m_s" in m and "-1" in m and "(0, inf)" in m for m in s.messages()), s.log
    with fc.Slave(lib, guid, name="bad2") as s:
        assert s.set_integer([VR["road"]], [3]) == fc.ERROR
        assert any("road" in m and "[0, 2]" in m for m in s.messages()), s.log
    with fc.Slave(lib, guid, name="nan") as s:
        s.initialize()
        assert s.set_real([VR["f"]], [float("nan")]) == fc.ERROR
        assert any("f" in m and "nan" in m.lower() for m in s.messages()), s.log
        _, (a_s,) = s.get_real([VR["a_s"]])
        assert math.isfinite(a_s)
