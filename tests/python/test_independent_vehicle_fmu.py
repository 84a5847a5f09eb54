"""Every output, calculated parameter and partial derivative of QuarterCarBody.fmu, read and
checked against eq. (16) written again here (own matrices, own road formulas; nothing from the
FMU's sources or the rig), with non-default parameters so that a term taken from the wrong
parameter shows.

* the states after held-input (zero-order-hold) steps against the exact discrete propagation
  (matrix exponential), then every variable of the modelDescription (inputs, outputs, parameters,
  calculated parameters: the static tyre load, the internal step) against its formula, before
  and after new inputs (direct feedthrough);
* the built-in roads (bump of eqs. 18-19, sine) with non-default parameters: x_road at every
  step, the states against scipy solve_ivp;
* Model Exchange: the state derivatives at set states; the directional derivatives of every
  output and derivative with respect to the inputs (CS and ME) and the states (ME);
* the documented numbers (docs/vehicle-fmu.md, README): h_sub 0.27 ms with the paper's values.
"""
import math
import pathlib
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import ssp_tools  # noqa: E402

P = dict(m_s=310.0, m_u=42.0, k_s=21000.0, k_t=190000.0, g=9.79)  # not the defaults
PAPER = dict(m_s=240.0, m_u=36.0, k_s=16000.0, k_t=160000.0, g=9.81)


@pytest.fixture(scope="module")
def vehicle_fmu():
    ssp_tools.ensure_built()
    return str(ssp_tools.VEHICLE_FMU)


@pytest.fixture(scope="module")
def md(vehicle_fmu):
    import fmpy
    return fmpy.read_model_description(vehicle_fmu)


@pytest.fixture(scope="module")
def unzipped(vehicle_fmu, tmp_path_factory):
    import fmpy
    return fmpy.extract(vehicle_fmu, str(tmp_path_factory.mktemp("qcb_ind")))


def _open(md, unzipped, kind="cs", name="qcb", reals=None, integers=None):
    from fmpy.fmi2 import FMU2Model, FMU2Slave
    part = md.coSimulation if kind == "cs" else md.modelExchange
    cls = FMU2Slave if kind == "cs" else FMU2Model
    fmu = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=part.modelIdentifier, instanceName=name)
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if reals:
        fmu.setReal([vr[k] for k in reals], list(reals.values()))
    if integers:
        fmu.setInteger([vr[k] for k in integers], list(integers.values()))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    if kind == "me":
        fmu.enterContinuousTimeMode()
    return fmu, vr


def system(p):
    """dy/dt = A y + B u, y = (x_s, v_s, x_u, v_u), u = (f, x_road): eq. (16)."""
    ms, mu, ks, kt = p["m_s"], p["m_u"], p["k_s"], p["k_t"]
    A = np.array([[0, 1, 0, 0], [-ks / ms, 0, ks / ms, 0], [0, 0, 0, 1], [ks / mu, 0, -(ks + kt) / mu, 0]], float)
    B = np.array([[0, 0], [-1 / ms, 0], [0, 0], [1 / mu, kt / mu]], float)
    return A, B


def expected_outputs(p, y, f, x_road, x_i):
    """Every variable of QuarterCarBody from its definition (docs/vehicle-fmu.md)."""
    x_s, v_s, x_u, v_u = y
    z = x_s - x_u
    f_static = (p["m_s"] + p["m_u"]) * p["g"]
    w2 = max(2 * p["k_s"] / p["m_s"], (2 * p["k_s"] + p["k_t"]) / p["m_u"])
    return {"f": f, "x_i": x_i, "s_rel": z, "v_rel": v_s - v_u, "x_s": x_s, "v_s": v_s, "x_u": x_u, "v_u": v_u,
            "der(x_s)": v_s, "der(x_u)": v_u, "a_s": (-p["k_s"] * z - f) / p["m_s"],
            "a_u": (p["k_s"] * z + f - p["k_t"] * (x_u - x_road)) / p["m_u"],
            "F_tyre_dyn": p["k_t"] * (x_road - x_u), "F_tyre": f_static + p["k_t"] * (x_road - x_u),
            "x_road": x_road, "F_static": f_static, "h_sub": 0.02 / math.sqrt(w2)}


def read_all(fmu, md):
    out = {}
    for v in md.modelVariables:
        if v.type == "Real":
            out[v.name] = fmu.getReal([v.valueReference])[0]
        elif v.type == "Integer":
            out[v.name] = fmu.getInteger([v.valueReference])[0]
    return out


def compare_all(got, want, params, road, tol=1e-9):
    """Every variable read against its expected value; the set of variables must be covered."""
    want = dict(want, **params, road=road)
    assert set(got) == set(want) | {"bump_h", "bump_u0", "speed", "sine_X", "sine_f"}, set(got) ^ set(want)
    bad = {}
    for k, w in want.items():
        scale = max(abs(w), 1e-300)
        if not abs(got[k] - w) <= tol * scale + 1e-15:
            bad[k] = (got[k], w)
    assert not bad, bad


def test_every_variable_after_held_input_steps(md, unzipped):
    h, n = 1e-3, 800
    t = h * np.arange(n)
    u = np.column_stack([250.0 * np.sin(2 * math.pi * 1.7 * t) - 80.0, 0.012 * np.sin(2 * math.pi * 2.9 * t)])
    A, B = system(P)
    aug = np.zeros((6, 6))
    aug[:4, :4], aug[:4, 4:] = A, B
    E = expm(aug * h)
    fmu, vr = _open(md, unzipped, "cs", "every", reals=P)
    try:
        y = np.zeros(4)
        for k in range(n):
            fmu.setReal([vr["f"], vr["x_i"]], list(u[k]))
            fmu.doStep(currentCommunicationPoint=t[k], communicationStepSize=h)
            y = E[:4, :4] @ y + E[:4, 4:] @ u[k]
        got = read_all(fmu, md)
        err = max(abs(got[nm] - y[i]) / np.max(np.abs(y)) for i, nm in enumerate(("x_s", "v_s", "x_u", "v_u")))
        print(f"zoh error {err:.2e}")
        assert err < 5e-9, err  # measured 1.6e-9
        # every variable, at the FMU's own states (the formulas, not the integration, are checked here)
        ys = [got["x_s"], got["v_s"], got["x_u"], got["v_u"]]
        f, xi = u[-1]
        compare_all(got, expected_outputs(P, ys, f, xi, xi), P, 0)
        # direct feedthrough: new inputs, no step
        fmu.setReal([vr["f"], vr["x_i"]], [-412.0, -0.021])
        compare_all(read_all(fmu, md), expected_outputs(P, ys, -412.0, -0.021, -0.021), P, 0)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def _road_run(md, unzipped, integers, reals, road_fn, kinks, t_end=1.0, h=5e-3, x_i=0.0):
    fmu, vr = _open(md, unzipped, "cs", "road", reals=reals, integers=integers)
    A, B = system(reals)
    rhs = lambda tt, yy: A @ yy + B @ np.array([0.0, road_fn(tt) + x_i])  # noqa: E731
    tq = h * np.arange(1, int(round(t_end / h)) + 1)
    ref, y0, ts = np.zeros((len(tq), 4)), np.zeros(4), 0.0
    for te in [k for k in kinks if 0 < k < t_end] + [t_end]:
        sol = solve_ivp(rhs, (ts, te), y0, method="DOP853", rtol=1e-11, atol=1e-14, max_step=1e-3, dense_output=True)
        sel = (tq > ts) & (tq <= te)
        ref[sel] = sol.sol(tq[sel]).T
        y0, ts = sol.y[:, -1], te
    got, xr = [], []
    try:
        fmu.setReal([vr["x_i"]], [x_i])
        for k, tk in enumerate(tq):
            fmu.doStep(currentCommunicationPoint=tk - h, communicationStepSize=h)
            got.append(fmu.getReal([vr["x_s"], vr["v_s"], vr["x_u"], vr["v_u"]]))
            xr.append(fmu.getReal([vr["x_road"]])[0])
        last = read_all(fmu, md)
    finally:
        fmu.terminate()
        fmu.freeInstance()
    want_xr = np.array([road_fn(tt) + x_i for tt in tq])
    assert np.max(np.abs(np.array(xr) - want_xr)) < 1e-12 * np.max(np.abs(want_xr))
    err = float(np.max(np.abs(np.array(got) - ref)) / np.max(np.abs(ref)))
    return err, last, ref[-1]


def test_the_bump_road_with_its_parameters(md, unzipped):
    """road = 1, bump_h 0.08 m, bump_u0 -0.2 m, speed 3 m/s, plus a constant x_i: x_road =
    sqrt(h^2 - u^2) + x_i for |u| < h, u = u0 + V t (eqs. 18-19); the states against solve_ivp."""
    hb, u0, V = 0.08, -0.2, 3.0

    def road(t):
        u = u0 + V * t
        return math.sqrt(hb * hb - u * u) if abs(u) < hb else 0.0
    reals = dict(P, bump_h=hb, bump_u0=u0, speed=V)
    err, last, _ = _road_run(md, unzipped, {"road": 1}, reals, road, [(-hb - u0) / V, (hb - u0) / V], x_i=0.004)
    print(f"bump error {err:.2e}")
    assert err < 7e-7, err  # measured 2.2e-7
    assert (last["bump_h"], last["bump_u0"], last["speed"]) == (hb, u0, V)


def test_the_sine_road_with_its_parameters(md, unzipped):
    """road = 2, sine_X 4 mm, sine_f 2.5 Hz: x_road = sine_X sin(2 pi sine_f t) (+ x_i)."""
    X, fr = 0.004, 2.5
    reals = dict(P, sine_X=X, sine_f=fr)
    err, last, _ = _road_run(md, unzipped, {"road": 2}, reals, lambda t: X * math.sin(2 * math.pi * fr * t), [],
                             x_i=-0.002)
    print(f"sine error {err:.2e}")
    assert err < 1.5e-7, err  # measured 4.9e-8
    assert (last["sine_X"], last["sine_f"]) == (X, fr)


def _partials(p):
    """d(variable)/d(x_s, v_s, x_u, v_u, f, x_i) of the linear model (the road is the input x_i)."""
    ms, mu, ks, kt = p["m_s"], p["m_u"], p["k_s"], p["k_t"]
    return {"s_rel": [1, 0, -1, 0, 0, 0], "v_rel": [0, 1, 0, -1, 0, 0],
            "a_s": [-ks / ms, 0, ks / ms, 0, -1 / ms, 0], "a_u": [ks / mu, 0, -(ks + kt) / mu, 0, 1 / mu, kt / mu],
            "F_tyre_dyn": [0, 0, -kt, 0, 0, kt], "F_tyre": [0, 0, -kt, 0, 0, kt], "x_road": [0, 0, 0, 0, 0, 1],
            "x_s": [1, 0, 0, 0, 0, 0], "v_s": [0, 1, 0, 0, 0, 0], "x_u": [0, 0, 1, 0, 0, 0], "v_u": [0, 0, 0, 1, 0, 0],
            "der(x_s)": [0, 1, 0, 0, 0, 0], "der(x_u)": [0, 0, 0, 1, 0, 0]}


def test_model_exchange_derivatives_and_every_directional_derivative(md, unzipped):
    J = _partials(P)
    fmu, vr = _open(md, unzipped, "me", "me", reals=P)
    try:
        y = [0.011, -0.23, -0.004, 0.61]
        fmu.setContinuousStates(ctypes_array(y), 4)
        fmu.setReal([vr["f"], vr["x_i"]], [137.0, 0.007])
        A, B = system(P)
        want = A @ np.array(y) + B @ np.array([137.0, 0.007])
        dx = ctypes_array([0.0] * 4)
        fmu.getDerivatives(dx, 4)
        assert list(dx) == pytest.approx(list(want), rel=1e-12, abs=1e-12)
        compare_all(read_all(fmu, md), expected_outputs(P, y, 137.0, 0.007, 0.007), P, 0)
        knowns = ["x_s", "v_s", "x_u", "v_u", "f", "x_i"]
        outs = [u.variable.name for u in md.outputs]
        assert set(outs) == set(J)
        for name in outs:
            for j, k in enumerate(knowns):
                d = fmu.getDirectionalDerivative([vr[name]], [vr[k]], [1.0])[0]
                assert d == pytest.approx(J[name][j], rel=1e-14, abs=1e-15), (name, k)
    finally:
        fmu.terminate()
        fmu.freeInstance()
    fmu, vr = _open(md, unzipped, "cs", "cs_dd", reals=P)
    try:
        for name in outs:
            for j, k in ((4, "f"), (5, "x_i")):
                d = fmu.getDirectionalDerivative([vr[name]], [vr[k]], [1.0])[0]
                assert d == pytest.approx(J[name][j], rel=1e-14, abs=1e-15), (name, k)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def ctypes_array(values):
    import ctypes
    return (ctypes.c_double * len(values))(*values)


def test_defaults_and_documented_numbers(md, unzipped):
    """The paper's car as the start values; F_static = (m_s + m_u) g; h_sub 0.27 ms (docs)."""
    starts = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert {k: float(starts[k]) for k in PAPER} == PAPER
    assert (float(starts["bump_h"]), float(starts["bump_u0"]), float(starts["speed"])) == (0.1524, -0.2524, 5.0)
    assert (float(starts["sine_X"]), float(starts["sine_f"]), int(starts["road"])) == (1.86e-3, 1.0, 0)
    fmu, vr = _open(md, unzipped, "cs", "defaults")
    try:
        got = read_all(fmu, md)
    finally:
        fmu.terminate()
        fmu.freeInstance()
    compare_all(got, expected_outputs(PAPER, [0.0] * 4, 0.0, 0.0, 0.0), PAPER, 0)
    assert round(got["h_sub"] * 1e3, 2) == 0.27
