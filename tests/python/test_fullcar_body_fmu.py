"""FullCarBody.fmu (fullcar-fmu/): the rig's 7-DOF full car as an FMU, against references written
here that share no code with it (nor with the rig: the car's numbers are typed from
docs/vehicle.md's parameter table, the equations from its text, in matrix form):

    q = (z, theta, phi, z_u FL, FR, RL, RR),  s = T q  (T_j = (1, -x_j, y_j, -e_j)),
    M q'' + K q = -T^T f + E k_t z_r,   K = T^T (K_s + K_arb) T + diag(0, 0, 0, k_t),

with the tyre force k_t (z_r - z_u) limited to >= -F_static (lift-off) in the Model Exchange
check. Checked: every output and state derivative at random states and inputs (Model Exchange,
with and without a wheel off the ground); the Co-Simulation step against the exact discrete
propagation of the linear system with held inputs (matrix exponential) and with input ramps
(fmi2SetRealInputDerivatives) against solve_ivp; static equilibrium;
a symmetric load; each corner's force and road input acting on its own corner only; the
built-in bump and pothole on one side with the wheelbase delay; validation messages for bad parameters.

Measured: Model Exchange outputs and derivatives agree to rounding (asserted at rtol 1e-12); Co-Simulation (1 ms steps, 2 s)
3.2e-8 of the states' largest value (RK4 at h_sub = 0.02/omega_max; bound 1e-7), ramps on all
eight inputs over one 0.2 s step (input derivatives, order 1) 7.0e-9 (bound 2e-8).
"""
import math
import pathlib
import sys

import numpy as np
import pytest
from scipy.linalg import expm

import fmu_ctypes as fc
import fmu_ctypes_me as fcm

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import ssp_tools  # noqa: E402

CORNERS = ("FL", "FR", "RL", "RR")
#: docs/vehicle.md, "Parameters (a mid-size car)"
CAR = dict(m_s=1400.0, I_x=500.0, I_y=2520.0, a=1.20, b=1.50, track_f=1.55, track_r=1.55, m_uf=45.0,
           m_ur=40.0, k_sf=25000.0, k_sr=27000.0, k_tf=200000.0, k_tr=200000.0, k_arb_f=0.0, k_arb_r=0.0,
           seat_x=0.10, seat_y=0.37)
G = 9.81


@pytest.fixture(scope="module")
def fmu():
    ssp_tools.ensure_built(ssp_tools.FULLCAR_SSP)
    return ssp_tools.FULLCAR_FMU


@pytest.fixture(scope="module")
def md(fmu):
    import fmpy
    return fmpy.read_model_description(str(fmu))


@pytest.fixture(scope="module")
def vr(md):
    return {v.name: v.valueReference for v in md.modelVariables}


@pytest.fixture(scope="module")
def lib(fmu, tmp_path_factory):
    d = fc.extract_fmu(fmu, tmp_path_factory.mktemp("fcb"))
    return fcm.Library(fc.shared_object(d, "FullCarBody"))


class Car:
    """The independent matrix model of a parameter set (docs/vehicle.md)."""

    def __init__(self, **kw):
        p = dict(CAR, **kw)
        self.p = p
        L = p["a"] + p["b"]
        self.x = np.array([p["a"], p["a"], -p["b"], -p["b"]])
        self.y = np.array([p["track_f"] / 2, -p["track_f"] / 2, p["track_r"] / 2, -p["track_r"] / 2])
        self.mu = np.array([p["m_uf"], p["m_uf"], p["m_ur"], p["m_ur"]])
        self.ks = np.array([p["k_sf"], p["k_sf"], p["k_sr"], p["k_sr"]])
        self.kt = np.array([p["k_tf"], p["k_tf"], p["k_tr"], p["k_tr"]])
        mc = np.array([p["b"], p["b"], p["a"], p["a"]]) * p["m_s"] / L / 2
        self.f_static = (mc + self.mu) * G
        T = np.zeros((4, 7))
        for j in range(4):
            T[j, :3] = (1.0, -self.x[j], self.y[j])
            T[j, 3 + j] = -1.0
        self.T = T
        Karb = np.zeros((4, 4))
        for (l, r), k in (((0, 1), p["k_arb_f"]), ((2, 3), p["k_arb_r"])):
            Karb[np.ix_([l, r], [l, r])] += k * np.array([[1, -1], [-1, 1]])
        self.K = T.T @ (np.diag(self.ks) + Karb) @ T
        self.K[3:, 3:] += np.diag(self.kt)
        self.M = np.diag(np.concatenate([[p["m_s"], p["I_y"], p["I_x"]], self.mu]))
        self.Mi = np.linalg.inv(self.M)
        E = np.zeros((7, 4))
        E[3:, :] = np.diag(self.kt)
        self.E = E

    def tyre(self, q, zr, lift=True):
        ft = self.kt * (zr - q[3:])
        return np.maximum(ft, -self.f_static) if lift else ft

    def acc(self, q, f, zr, lift=True):
        """q'' with the tyre law (lift-off)."""
        lin = -self.K @ q + self.E @ zr          # the linear tyre inside K and E
        ft_lin = self.kt * (zr - q[3:])
        lin[3:] += self.tyre(q, zr, lift) - ft_lin
        return self.Mi @ (lin - self.T.T @ f)

    def system(self):
        """dy/dt = A y + B u, y = (q, q'), u = (f, z_r) (tyres in contact)."""
        A = np.block([[np.zeros((7, 7)), np.eye(7)], [-self.Mi @ self.K, np.zeros((7, 7))]])
        B = np.vstack([np.zeros((7, 8)), self.Mi @ np.hstack([-self.T.T, self.E])])
        return A, B


def names(prefix):
    return [f"{prefix}_{c}" for c in CORNERS]


STATES = ["z", "theta", "phi"] + names("z_u") + ["v_z", "w_theta", "w_phi"] + names("v_u")


def me_instance(lib, md, vr, reals=None, integers=None, booleans=None):
    m = fcm.Model(lib, md.guid, name="me")
    m.goto_me("ContinuousTimeMode", reals=reals, integers=integers, booleans=booleans)
    return m


def read(s, vr, keys):
    st, v = s.get_real([vr[k] for k in keys])
    assert st == fc.OK, s.log
    return np.array(v)


def test_the_defaults_are_the_rigs_car(md):
    starts = {v.name: v.start for v in md.modelVariables}
    for k, x in CAR.items():
        assert float(starts[k]) == x, k
    assert starts["lift_off"] in ("true", True)


@pytest.mark.parametrize("lifted", [False, True], ids=["contact", "FL_lifted_off"])
def test_me_outputs_and_derivatives_are_the_equations(lib, md, vr, lifted):
    car = Car(k_arb_f=8000.0, k_arb_r=3000.0)
    rng = np.random.default_rng(3)
    m = me_instance(lib, md, vr, reals={vr["k_arb_f"]: 8000.0, vr["k_arb_r"]: 3000.0})
    for trial in range(20):
        y = rng.normal(0, 0.01, 14)
        if lifted:
            y[3] = 0.15  # the FL wheel 15 cm up: the tyre would pull 30 kN, more than F_static
        f = rng.normal(0, 500, 4)
        zr = rng.normal(0, 0.01, 4)
        m.ok(m.set_continuous_states(y), "fmi2SetContinuousStates")
        assert m.set_real([vr[k] for k in names("f") + names("x_road")], list(f) + list(zr)) == fc.OK, m.log
        st, dx = m.get_derivatives(14)
        m.ok(st, "fmi2GetDerivatives")
        q, qd = y[:7], y[7:]
        acc = car.acc(q, f, zr)
        np.testing.assert_allclose(dx, np.concatenate([qd, acc]), rtol=1e-12, atol=1e-12)
        out = read(m, vr, names("s_rel") + names("v_rel") + names("F_tyre_dyn") + names("F_tyre") + names("z_r")
                   + ["a_z", "a_theta", "a_phi", "a_z_seat"] + names("a_u"))
        ft = car.tyre(q, zr)
        seat = acc[0] - CAR["seat_x"] * acc[1] + CAR["seat_y"] * acc[2]
        want = np.concatenate([car.T @ q, car.T @ qd, ft, car.f_static + ft, zr, acc[:3], [seat], acc[3:]])
        np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-10)
        if lifted:
            assert out[12] == 0.0  # F_tyre_FL: the wheel is off the ground
    m.free()


def test_cs_zero_order_hold_matches_the_matrix_exponential(lib, md, vr):
    """Every force and road input held over each 1 ms step, each corner its own signal."""
    car = Car()
    A, B = car.system()
    h, n = 1e-3, 2000
    t = h * np.arange(n)
    u = np.column_stack([200.0 * (j + 1) * np.sin(2 * math.pi * (0.7 + 0.9 * j) * t) for j in range(4)]
                        + [0.004 * np.sin(2 * math.pi * (1.3 + 2.1 * j) * t + j) for j in range(4)])
    aug = np.zeros((22, 22))
    aug[:14, :14], aug[:14, 14:] = A, B
    Ed = expm(aug * h)
    Phi, Gam = Ed[:14, :14], Ed[:14, 14:]
    y = np.zeros(14)
    ref = []
    for uk in u:
        y = Phi @ y + Gam @ uk
        ref.append(y.copy())
    ref = np.array(ref)
    with fc.Slave(lib, md.guid, name="zoh") as s:
        s.initialize()
        got = []
        for k in range(n):
            assert s.set_real([vr[x] for x in names("f") + names("x_road")], u[k]) == fc.OK, s.log
            assert s.do_step(t[k], h) == fc.OK, s.log
            got.append(read(s, vr, STATES))
    got = np.array(got)
    err = float(np.max(np.abs(got - ref)) / np.max(np.abs(ref)))
    assert err < 1e-7, err


def test_cs_input_derivatives_follow_ramps_within_one_step(lib, md, vr):
    """fmi2SetRealInputDerivatives (order 1) on all eight inputs: ramps over one 0.2 s step
    against solve_ivp of the matrix system with the same ramps."""
    from scipy.integrate import solve_ivp

    car = Car()
    A, B = car.system()
    T = 0.2
    slopes = np.array([1000.0, -400.0, 250.0, 700.0, 0.05, -0.02, 0.03, 0.01])
    sol = solve_ivp(lambda t, y: A @ y + B @ (slopes * t), (0.0, T), np.zeros(14), method="DOP853",
                    rtol=1e-11, atol=1e-14, max_step=1e-3)
    assert sol.success
    ref = sol.y[:, -1]
    keys = names("f") + names("x_road")
    with fc.Slave(lib, md.guid, name="ramp") as s:
        s.initialize()
        assert s.set_real_input_derivatives([vr[k] for k in keys], [1] * 8, list(slopes)) == fc.OK, s.log
        assert s.do_step(0.0, T) == fc.OK, s.log
        got = read(s, vr, STATES)
        # at the end of the step the inputs are the extrapolated values
        np.testing.assert_allclose(read(s, vr, keys), slopes * T, rtol=1e-14)
    err = float(np.max(np.abs(got - ref)) / np.max(np.abs(ref)))
    assert err < 2e-8, err


def test_static_equilibrium_stays_at_rest_with_the_static_tyre_loads(lib, md, vr):
    car = Car()
    # the static loads add up to the car's weight, front and rear as the CG position says
    assert car.f_static.sum() == pytest.approx((1400 + 2 * 45 + 2 * 40) * G, rel=1e-14)
    assert car.f_static[0] == pytest.approx((1400 * 1.5 / 2.7 / 2 + 45) * G, rel=1e-14)
    with fc.Slave(lib, md.guid, name="rest") as s:
        s.initialize()
        for k in range(100):
            assert s.do_step(k * 0.01, 0.01) == fc.OK, s.log
        assert np.all(read(s, vr, STATES + names("s_rel") + ["a_z", "a_theta", "a_phi"] + names("a_u")) == 0.0)
        np.testing.assert_allclose(read(s, vr, names("F_tyre")), car.f_static, rtol=1e-14)
        np.testing.assert_allclose(read(s, vr, names("F_static")), car.f_static, rtol=1e-14)


def test_a_symmetric_load_gives_no_roll_and_equal_left_and_right(lib, md, vr):
    with fc.Slave(lib, md.guid, name="sym") as s:
        s.initialize()
        for k in range(300):
            assert s.set_real([vr[x] for x in names("f")], [300.0, 300.0, 200.0, 200.0]) == fc.OK
            assert s.do_step(k * 1e-3, 1e-3) == fc.OK, s.log
        phi, w_phi = read(s, vr, ["phi", "w_phi"])
        assert phi == 0.0 and w_phi == 0.0
        sr = read(s, vr, names("s_rel"))
        assert sr[0] == sr[1] and sr[2] == sr[3] and sr[0] < 0  # the forces pull the body down
        z, theta = read(s, vr, ["z", "theta"])
        assert z < 0


@pytest.mark.parametrize("j", range(4), ids=CORNERS)
def test_each_corners_inputs_act_on_its_own_corner(lib, md, vr, j):
    """At rest, a damper force on corner j accelerates wheel j only (+f/m_u), the body by -f/m_s at
    the CG; a road input under tyre j loads tyre j only (k_t x)."""
    car = Car()
    m = me_instance(lib, md, vr)
    f = np.zeros(4)
    f[j] = 100.0
    assert m.set_real([vr[k] for k in names("f")], list(f)) == fc.OK
    a_u = read(m, vr, names("a_u"))
    want = np.zeros(4)
    want[j] = 100.0 / car.mu[j]
    np.testing.assert_allclose(a_u, want, rtol=1e-14, atol=0)
    a = read(m, vr, ["a_z", "a_theta", "a_phi"])
    np.testing.assert_allclose(a, [-100.0 / 1400.0, 100.0 * car.x[j] / 2520.0, -100.0 * car.y[j] / 500.0],
                               rtol=1e-14)
    assert m.set_real([vr[k] for k in names("f")], [0.0] * 4) == fc.OK
    zr = np.zeros(4)
    zr[j] = 0.01
    assert m.set_real([vr[k] for k in names("x_road")], list(zr)) == fc.OK
    np.testing.assert_allclose(read(m, vr, names("F_tyre_dyn")), car.kt * zr, rtol=1e-14, atol=0)
    np.testing.assert_allclose(read(m, vr, names("z_r")), zr, rtol=0, atol=0)
    m.free()


@pytest.mark.parametrize("side", [0, 1, 2], ids=["both", "left", "right"])
def test_the_built_in_bump_on_its_side_with_the_wheelbase_delay(lib, md, vr, side):
    """z_r per wheel at times on the bump: sqrt(h^2 - u^2), u = V t - d_j - s0, d_j = 0 front,
    a + b rear, on the chosen track only."""
    h, s0, V = 0.05, 0.5, 5.0
    m = me_instance(lib, md, vr, reals={vr["bump_h"]: h, vr["bump_s0"]: s0, vr["speed"]: V},
                    integers={vr["road"]: 1, vr["road_side"]: side})
    on = {0: [1, 1, 1, 1], 1: [1, 0, 1, 0], 2: [0, 1, 0, 1]}[side]
    d = np.array([0.0, 0.0, 2.7, 2.7])
    for t in np.linspace(0.0, 1.0, 57):
        m.ok(m.set_time(float(t)), "fmi2SetTime")
        u = V * t - d - s0
        want = np.where(np.abs(u) < h, np.sqrt(np.clip(h * h - u * u, 0, None)), 0.0) * on
        np.testing.assert_allclose(read(m, vr, names("z_r")), want, rtol=1e-12, atol=1e-15)
    m.free()


@pytest.mark.parametrize("side", [0, 1, 2], ids=["both", "left", "right"])
def test_the_built_in_pothole_on_its_side_with_the_wheelbase_delay(lib, md, vr, side):
    """z_r per wheel: -depth (1 - cos(2 pi u/L))/2 for 0 < u < L, u = V t - d_j - s0."""
    depth, length, s0, V = 0.04, 0.8, 2.0, 10.0
    m = me_instance(lib, md, vr, reals={vr["pothole_depth"]: depth, vr["pothole_length"]: length,
                                        vr["pothole_s0"]: s0, vr["speed"]: V},
                    integers={vr["road"]: 2, vr["road_side"]: side})
    on = {0: [1, 1, 1, 1], 1: [1, 0, 1, 0], 2: [0, 1, 0, 1]}[side]
    d = np.array([0.0, 0.0, 2.7, 2.7])
    for t in np.linspace(0.0, 0.6, 61):
        m.ok(m.set_time(float(t)), "fmi2SetTime")
        u = V * t - d - s0
        want = np.where((u > 0) & (u < length), -depth * (1 - np.cos(2 * np.pi * u / length)) / 2, 0.0) * on
        np.testing.assert_allclose(read(m, vr, names("z_r")), want, rtol=1e-12, atol=1e-15)
    m.free()


def test_bad_parameters_are_refused_with_a_message(lib, md, vr):
    with fc.Slave(lib, md.guid, name="bad") as s:
        assert s.set_real([vr["I_y"]], [-2520.0]) == fc.ERROR
        assert any("fmi2SetReal" in m and "I_y = -2520" in m and "(0, inf)" in m for m in s.messages()), s.log
    with fc.Slave(lib, md.guid, name="seat") as s:
        assert s.setup() == fc.OK
        assert s.set_real([vr["seat_y"]], [1.0]) == fc.OK
        assert s.enter_init() == fc.OK
        assert s.exit_init() == fc.ERROR
        assert any("fmi2ExitInitializationMode" in m and "seat_y = 1 m" in m and "[-track_f/2, track_f/2]" in m
                   and "0.775" in m for m in s.messages()), s.log
    with fc.Slave(lib, md.guid, name="side") as s:
        assert s.set_integer([vr["road_side"]], [3]) == fc.ERROR
        assert any("road_side = 3" in m and "[0, 2]" in m for m in s.messages()), s.log
    with fc.Slave(lib, md.guid, name="nan") as s:
        s.initialize()
        assert s.set_real([vr["x_road_RL"]], [float("nan")]) == fc.ERROR
        assert any("x_road_RL" in m and "nan" in m.lower() for m in s.messages()), s.log
        assert np.all(np.isfinite(read(s, vr, names("F_tyre_dyn"))))


def test_fmpy_validate_is_clean(fmu):
    import subprocess
    out = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu)], capture_output=True, text=True)
    assert out.returncode == 0 and "No problems found" in out.stdout, out.stdout + out.stderr
