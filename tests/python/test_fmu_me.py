"""FMI 2.0 Model Exchange of HydraulicDamper.fmu.

In Model Exchange the FMU has one continuous state, `energy` (der(energy) = lossPower), two event
indicators z0 = v_rel - v_open, z1 = v_rel + v_open (constant 1 without relief valves), and the
valve as a discrete state that changes only in fmi2NewDiscreteStates.

1. fmpy.simulate_fmu(fmi_type='ModelExchange', solver CVode) with input tables (a sinusoid and a
   velocity ramp through the valve-opening velocities), relief on (the paper's eq. 11 and errata
   7's split form) and off, n = 2 and 4:
   - f, f_damp, p12, p32, valve at every output point equal the paper's formulas written out
     below (independently of the FMU's code) at the linearly interpolated inputs;
   - the valve events happen at the analytic crossing times |v_rel| = v_open = sqrt(p12_limit/c)
     of the interpolated input (and near those of the exact sinusoid);
   - `energy` equals a scipy quadrature of the paper's loss power f_damp*v_rel along the input;
   - ME and CS (fmpy, small steps) agree on the same inputs.
   fmpy 0.3.32 applies the input table in CVode's root function only, not in its right-hand
   side; the energy checks patch that (fixture rhs_applies_inputs), one test shows the stock
   behaviour.
2. Raw ctypes calls (fmu_ctypes_me): every ME function in every state of the standard's table
   (refused with fmi2Error and a message where not allowed, fmi2OK where allowed), the functions
   of the other interface, NULL arrays and wrong nx/ni, non-finite states, finiteness and values
   of fmi2GetDerivatives and fmi2GetEventIndicators, and that the valve after an event update
   is consistent with the indicators an integrator sees (sign, and no indicator left at 0).
(fmpy's validation of the FMU is in test_fmu_conformance.py.) HYDRAULIC_DAMPER_FMU=path runs
all of it against another build.
"""

import math

import fmpy
import numpy as np
import pytest
from scipy.integrate import quad

import fmu_ctypes as fc
import fmu_ctypes_me as fme

# ---- the paper's formulas (eqs. 3-11, 15; errata 7 for the split form), written out ----------

PAPER = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6, a2=3.1416e-6,
             gamma=1.4, V0=1.9e-4, p0=13.7e5, nu=1.0, k=16000.0, m=240.0, X_i=1.86e-3)


class Paper:
    """The damper of the paper for n orifices, relief on/off, the paper's or the split form."""

    def __init__(self, n=2, relief=True, split=False, **over):
        p = dict(PAPER, **over)
        self.p, self.n, self.relief, self.split = p, n, relief, split
        self.lam = (p["Cd1"] / p["Cd2"]) ** 2 * (n * p["a1"] / p["a2"]) ** 2 * (p["A_R"] / p["A_P"]) ** 2  # (10)
        self.alpha = p["A_P"] + self.lam * p["A_R"]  # (9)
        self.limit = p["nu"] * p["k"] * p["X_i"] / self.alpha  # (15)
        self.c = p["rho"] / (2 * n * n * p["Cd1"] ** 2) * (p["A_P"] / p["a1"]) ** 2  # (3)
        self.v_open = math.sqrt(self.limit / self.c)

    def mode(self, v):
        """+1 / -1 where the rebound / compression relief valve is open, else 0 (array)."""
        v = np.asarray(v, float)
        if not self.relief:
            return np.zeros_like(v, dtype=int)
        return np.where(v > self.v_open, 1, np.where(v < -self.v_open, -1, 0))

    def damping(self, v, mode=None):
        """(p12, p32, f_damp) at velocity v in valve mode `mode` (default: the mode of v)."""
        v = np.asarray(v, float)
        mode = self.mode(v) if mode is None else np.asarray(mode)
        raw = self.c * v * np.abs(v)  # (3) before relief
        p12 = np.where(mode != 0, self.limit * mode, raw)  # (11)
        if self.split:  # errata 7: the foot orifice keeps p32 = lambda*raw
            p32 = self.lam * raw
            f_damp = np.where(mode != 0, self.p["A_P"] * p12 + self.p["A_R"] * p32, self.alpha * raw)
        else:
            p32 = self.lam * p12  # (4)
            f_damp = self.alpha * p12  # (8)
        return p12, p32, f_damp

    def f_gas(self, s):
        p = self.p
        vol = p["V0"] + p["A_R"] * np.asarray(s, float)
        p30 = -((vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"]) * p["p0"]  # (5)
        return -p30 * p["A_R"]  # (7)

    def loss(self, v):
        return self.damping(v)[2] * v


CASES = {
    # name: (n, relief, split)
    "paper-n2": (2, True, False),
    "split-n2": (2, True, True),
    "paper-n4": (4, True, False),
    "split-n4": (4, True, True),
    "off-n2": (2, False, False),
    "off-n4": (4, False, False),
}

# ---- the input signals -----------------------------------------------------------------------

A_SIN, W_SIN = 0.01, 2 * np.pi  # s_rel = A sin(wt), v_rel = A w cos(wt): peak 62.8 mm/s
DT_SIN = 5e-4  # table spacing (2001 rows over 1 s)
V_RAMP = 0.06  # v_rel from -V to +V over 1 s (the valve-opening velocities are 9.5 / 19 mm/s)


def sinusoid():
    t = np.linspace(0.0, 1.0, int(round(1.0 / DT_SIN)) + 1)
    return t, A_SIN * np.sin(W_SIN * t), A_SIN * W_SIN * np.cos(W_SIN * t)


def ramp():
    t = np.linspace(0.0, 1.0, 11)
    return t, -V_RAMP * t + V_RAMP * t * t, -V_RAMP + 2 * V_RAMP * t


SIGNALS = {"sinusoid": sinusoid, "ramp": ramp}


def table(t, s, v):
    return np.array(list(zip(t, s, v)), dtype=[("time", float), ("s_rel", float), ("v_rel", float)])


def crossings(t, v, level):
    """Times where the piecewise-linear interpolant of (t, v) crosses `level` (exactly), with
    the direction of the crossing (+1 upwards)."""
    out = []
    for i in range(len(t) - 1):
        a, b = v[i] - level, v[i + 1] - level
        if a * b < 0:
            out.append((t[i] + (level - v[i]) / (v[i + 1] - v[i]) * (t[i + 1] - t[i]), 1 if b > 0 else -1))
    return out


def expected_events(model, t, v):
    """[(time, valve before, valve after)] of the interpolated input, from the analytic crossings."""
    if not model.relief:
        return []
    ev = []
    for tc, d in crossings(t, v, model.v_open):
        ev.append((tc, 0, 1) if d > 0 else (tc, 1, 0))
    for tc, d in crossings(t, v, -model.v_open):
        ev.append((tc, -1, 0) if d > 0 else (tc, 0, -1))
    return sorted(ev)


def energy_quadrature(model, t, v, t_out):
    """Cumulative integral of the paper's loss power along the interpolated input, at t_out, by
    scipy.integrate.quad on the pieces between table rows, valve crossings and v_rel = 0 (where
    the integrand is smooth)."""
    brk = set(t.tolist()) | {tc for tc, *_ in expected_events(model, t, v)} | {tc for tc, _ in crossings(t, v, 0.0)}
    brk = np.array(sorted(brk | set(np.asarray(t_out).tolist())))
    lp = lambda x: float(model.loss(np.interp(x, t, v)))
    # (pieces shorter than 1 ns, between an output time and a nearby break point: midpoint rule)
    pieces = [quad(lp, a, b, epsabs=1e-15, epsrel=1e-13, limit=200)[0] if b - a > 1e-9 else lp(0.5 * (a + b)) * (b - a)
              for a, b in zip(brk[:-1], brk[1:])]
    cum = np.concatenate([[0.0], np.cumsum(pieces)])
    return np.interp(t_out, brk, cum), cum[-1]


def start_values(n, relief, split):
    return {"n": n, "relief": relief, "reliefSplit": split}


OUTPUTS = ["s_rel", "v_rel", "f", "f_damp", "p12", "p32", "valve", "energy", "lossPower"]


def simulate(path, fmi_type, sig, case, **kw):
    t, s, v = SIGNALS[sig]()
    n, relief, split = CASES[case]
    return fmpy.simulate_fmu(str(path), fmi_type=fmi_type, start_time=0.0, stop_time=1.0, input=table(t, s, v),
                             start_values=start_values(n, relief, split), output=OUTPUTS, **kw)


@pytest.fixture
def rhs_applies_inputs(monkeypatch):
    """fmpy 0.3.32's CVodeSolver applies the input table only in the root function g(t), not in
    the right-hand side f(t): CVode's derivative evaluations see the inputs of the last root
    check (a hold over each internal step), so `energy` is only first-order accurate in the
    internal step (1.8e-4 relative at rtol 1e-8 for the sinusoid). This patch applies the inputs
    at t in f(t) as well, as an ME importer must; the FMU is not changed."""
    import fmpy.sundials as sun

    orig = sun.CVodeSolver.f

    def f(self, t, y, ydot, user_data):
        self.input.apply(t)
        return orig(self, t, y, ydot, user_data)

    monkeypatch.setattr(sun.CVodeSolver, "f", f)


ME_RTOL = 1e-10  # CVode relative tolerance of the ME runs (absolute: nominal(energy) * rtol)

# ---- 1. fmpy simulate_fmu in Model Exchange --------------------------------------------------


@pytest.mark.parametrize("sig", list(SIGNALS))
@pytest.mark.parametrize("case", list(CASES))
def test_me_outputs_match_the_paper_at_every_output_point(hd_fmu_path, sig, case):
    """f, f_damp, p12, p32 at every recorded point (output grid and both sides of each event)
    equal the paper's formulas at the interpolated input. They are algebraic in the inputs and
    the valve, so the tolerance is rounding (1e-11 relative; the inputs themselves are
    interpolated by fmpy and by np.interp with different rounding, 1e-16 relative)."""
    n, relief, split = CASES[case]
    model = Paper(n, relief, split)
    t, s, v = SIGNALS[sig]()
    res = simulate(hd_fmu_path, "ModelExchange", sig, case, relative_tolerance=1e-8, output_interval=1e-3)
    tt = res["time"]
    assert tt[0] == 0.0 and abs(tt[-1] - 1.0) < 1e-12 and len(tt) >= 1001
    s_x, v_x = np.interp(tt, t, s), np.interp(tt, t, v)
    np.testing.assert_allclose(res["s_rel"], s_x, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(res["v_rel"], v_x, rtol=1e-13, atol=1e-16)
    # The valve follows the analytic mode except at the event instants themselves, where the
    # left and right limits are both recorded (|v| = v_open there, both formulas agree).
    mode = model.mode(v_x)
    at_event = np.zeros(len(tt), bool)
    for te, *_ in expected_events(model, t, v):
        at_event |= np.abs(tt - te) < 1e-9
    bad = np.flatnonzero((res["valve"] != mode) & ~at_event)
    assert bad.size == 0, f"valve differs from the paper's mode at t = {tt[bad][:5]}: {res['valve'][bad][:5]} vs {mode[bad][:5]}"
    p12, p32, f_damp = model.damping(v_x)
    scale = model.alpha * model.c * np.max(np.abs(v)) ** 2
    for name, want, sc in [("p12", p12, model.c * np.max(np.abs(v)) ** 2), ("p32", p32, model.lam * model.c * np.max(np.abs(v)) ** 2),
                           ("f_damp", f_damp, scale), ("f", model.f_gas(s_x) + f_damp, scale)]:
        np.testing.assert_allclose(res[name], want, rtol=1e-11, atol=1e-12 * sc, err_msg=f"{name} ({case}, {sig})")
    np.testing.assert_allclose(res["lossPower"], f_damp * v_x, rtol=1e-11, atol=1e-12 * scale * np.max(np.abs(v)))


def recorded_events(res):
    """[(time, valve before, valve after)] from the rows where the valve changes; fmpy records
    both sides of an event at the same time."""
    tt, val = res["time"], res["valve"]
    i = np.flatnonzero(np.diff(val) != 0)
    for k in i:
        assert tt[k] == tt[k + 1], f"valve changed between two different times {tt[k]}, {tt[k + 1]} (not at an event)"
    return [(tt[k + 1], int(val[k]), int(val[k + 1])) for k in i]


@pytest.mark.parametrize("sig", list(SIGNALS))
@pytest.mark.parametrize("case", list(CASES))
def test_me_valve_events_are_at_the_analytic_crossings(hd_fmu_path, sig, case):
    """The valve changes exactly at the crossings |v_rel| = v_open = sqrt(p12_limit/c) of the
    (linearly interpolated) input, in the right direction; CVode locates the roots of the FMU's
    indicators to ~100 ulp of t (measured <= 1.6e-13 s), so 1e-12 s. Without relief valves no
    event at all."""
    n, relief, split = CASES[case]
    model = Paper(n, relief, split)
    t, s, v = SIGNALS[sig]()
    res = simulate(hd_fmu_path, "ModelExchange", sig, case, relative_tolerance=1e-8, output_interval=1e-3)
    want = expected_events(model, t, v)
    got = recorded_events(res)
    assert [(a, b) for _, a, b in got] == [(a, b) for _, a, b in want], f"got {got}, want {want}"
    for (tg, *_), (tw, *_) in zip(got, want):
        assert abs(tg - tw) < 1e-12, f"event at {tg}, analytic crossing {tw} ({case}, {sig})"
    if relief:
        assert len(want) == (4 if sig == "sinusoid" else 2)
    # The initial valve position comes from the initial input (initialization tracks v_rel).
    assert res["valve"][0] == model.mode(v[0])
    if sig == "sinusoid" and relief:
        # Against the exact sinusoid: the table interpolates v to within dt^2/8 max|v''|, so the
        # crossings move by at most that over |v'| at the crossing.
        c = math.acos(model.v_open / (A_SIN * W_SIN)) / W_SIN
        c2 = math.acos(-model.v_open / (A_SIN * W_SIN)) / W_SIN
        exact = sorted([c, 2 * math.pi / W_SIN - c, c2, 2 * math.pi / W_SIN - c2])
        vpp, vp = A_SIN * W_SIN ** 3, A_SIN * W_SIN ** 2 * math.sqrt(1 - (model.v_open / (A_SIN * W_SIN)) ** 2)
        bound = DT_SIN ** 2 / 8 * vpp / vp
        assert bound < 1e-6
        for (tg, *_), te in zip(got, exact):
            assert abs(tg - te) < 1.01 * bound, f"event at {tg}, sinusoid crossing {te}, bound {bound}"


@pytest.mark.parametrize("sig", list(SIGNALS))
@pytest.mark.parametrize("case", list(CASES))
def test_me_energy_is_the_quadrature_of_the_papers_loss_power(hd_fmu_path, sig, case, rhs_applies_inputs):
    """energy(t) at every output point = integral of f_damp*v_rel (the paper's formulas, scipy
    quad, 1e-13) along the interpolated input. CVode at rtol = 1e-10 (atol = 1e-10 J with the
    nominal 1 J); the error is CVode's global error over the ~2000 kinks of the piecewise-linear
    input (per output interval ~1e-10 J, accumulating; not at the events): measured <= 1.05e-7
    relative of the final energy (sinusoid, no relief, n = 4), <= 2.2e-8 for the ramps. We
    demand 2e-7. (rtol 1e-12 does not do much better on the sinusoid with relief, 1e-8..4e-8,
    and takes 10x longer.)"""
    n, relief, split = CASES[case]
    model = Paper(n, relief, split)
    t, s, v = SIGNALS[sig]()
    res = simulate(hd_fmu_path, "ModelExchange", sig, case, relative_tolerance=ME_RTOL, output_interval=1e-2)
    e_ref, e_end = energy_quadrature(model, t, v, res["time"])
    assert e_end > 0.01
    err = np.max(np.abs(res["energy"] - e_ref)) / e_end
    assert err < 2e-7, f"energy off by {err:.3g} of {e_end} J ({case}, {sig})"


def test_me_energy_with_fmpys_stock_cvode_interface_is_first_order(hd_fmu_path):
    """Without the patch (see rhs_applies_inputs) fmpy holds the inputs over CVode's internal
    steps; the FMU's energy is still the integral of its lossPower, to the accuracy that hold
    allows (measured 1.8e-4 relative at rtol 1e-8; bound 1e-3). A gross error (e.g. a factor
    in der(energy)) would not pass."""
    model = Paper(2, True, False)
    t, s, v = sinusoid()
    res = simulate(hd_fmu_path, "ModelExchange", "sinusoid", "paper-n2", relative_tolerance=1e-8, output_interval=1e-3)
    _, e_end = energy_quadrature(model, t, v, [1.0])
    assert abs(res["energy"][-1] / e_end - 1) < 1e-3


@pytest.mark.parametrize("case", ["paper-n2", "split-n4", "off-n2"])
def test_me_and_cs_agree_on_the_same_inputs(hd_fmu_path, case, rhs_applies_inputs):
    """The sinusoid through ME (CVode) and CS (fmpy, fixed step h = 1e-4, inputs held over a
    step). fmpy's CS loop records after each step the outputs of the inputs set at its start,
    so the CS row at t + h is compared with the ME row at t: equal to rounding (same inputs,
    same valve). CS energy is the left Riemann sum of the paper's lossPower at the step starts
    (to rounding); with the end correction h/2 (L(t) - L(0)) it is the trapezoid sum, which
    differs from the exact integral (ME) by at most h^2/8 * TV(dL/dt) (the trapezoid rule's
    Peano-kernel bound; measured 1.5x-7x below it), plus the ME tolerance (2e-7)."""
    n, relief, split = CASES[case]
    model = Paper(n, relief, split)
    t, s, v = sinusoid()
    h = 1e-4
    me = simulate(hd_fmu_path, "ModelExchange", "sinusoid", case, relative_tolerance=ME_RTOL, output_interval=1e-3)
    cs = simulate(hd_fmu_path, "CoSimulation", "sinusoid", case, output_interval=h)
    tc = cs["time"]
    assert len(tc) == 10001 and np.allclose(np.diff(tc), h, rtol=1e-9)
    # ME rows on the output grid (the left rows of the events dropped)
    keep = np.concatenate([np.diff(me["time"]) > 0, [True]])
    mt = me["time"][keep]
    idx = np.searchsorted(tc, mt + h - 1e-9)
    ok = (idx < len(cs)) & (np.abs(tc[np.minimum(idx, len(cs) - 1)] - (mt + h)) < 1e-9)
    assert ok.sum() >= 999
    a, b = me[keep][ok], cs[idx[ok]]
    # the same inputs (the two loops compute t differently: 1 ulp)
    np.testing.assert_allclose(a["v_rel"], b["v_rel"], rtol=1e-14, atol=0)
    np.testing.assert_array_equal(a["valve"], b["valve"])
    for name in ["f", "f_damp", "p12"]:
        np.testing.assert_allclose(b[name], a[name], rtol=1e-12, atol=1e-13 * np.max(np.abs(a[name])), err_msg=name)
    # CS energy: the left Riemann sum of the paper's loss power
    loss = lambda x: model.loss(np.interp(x, t, v))
    left = np.concatenate([[0.0], np.cumsum(h * loss(tc[:-1]))])
    e_end = left[-1]
    np.testing.assert_allclose(cs["energy"], left, rtol=1e-12, atol=1e-14 * e_end)
    # ME energy vs the trapezoid sum, at the same times
    trap = cs["energy"] + 0.5 * h * (loss(tc) - loss(0.0))
    j = np.searchsorted(tc, mt - 1e-9)
    ok2 = np.abs(tc[np.minimum(j, len(tc) - 1)] - mt) < 1e-9
    assert ok2.sum() >= 1000
    fine = np.linspace(0.0, 1.0, 400001)
    lf = loss(fine)
    tv1 = np.sum(np.abs(np.diff(np.diff(lf) / np.diff(fine))))
    d = np.max(np.abs(me[keep][ok2]["energy"] - trap[j[ok2]]))
    bound = h * h / 8 * tv1 + 2e-7 * e_end
    assert d <= bound, f"ME vs CS energy differ by {d}, bound {bound}"


# ---- 2. raw calls: the ME state machine and the arguments ------------------------------------

VR_S, VR_V, VR_VALVE, VR_ENERGY = 1, 2, 17, 19


@pytest.fixture(scope="session")
def hd_me_lib(hd_lib):
    return fme.Library(hd_lib.path)


@pytest.fixture
def new_model(hd_me_lib, hd_model_description):
    made = []

    def make(**kw):
        kw.setdefault("guid", hd_model_description.guid)
        m = fme.Model(hd_me_lib, **kw)
        assert m.c, "fmi2Instantiate(fmi2ModelExchange) returned NULL"
        made.append(m)
        return m

    yield make
    for m in made:
        m.free()


ME_STATES = ["Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated", "Error"]

#: FMI 2.0 section 3.2.3, written out from the standard's table: the states in which each ME
#: function may be called (I instantiated, N initialization mode, E event mode, C continuous-time
#: mode, T terminated, R error).
ME_ALLOWED = {
    "fmi2EnterEventMode": "EC",
    "fmi2NewDiscreteStates": "E",
    "fmi2EnterContinuousTimeMode": "E",
    "fmi2CompletedIntegratorStep": "C",
    "fmi2SetTime": "EC",
    "fmi2SetContinuousStates": "C",
    "fmi2GetEventIndicators": "NECTR",
    "fmi2GetContinuousStates": "NECTR",
    "fmi2GetDerivatives": "ECTR",
    "fmi2GetNominalsOfContinuousStates": "IECTR",
}
LETTER = dict(zip(ME_STATES, "INECTR"))

#: name -> a well-formed call (right array lengths), returning the status
ME_CALLS = {
    "fmi2EnterEventMode": lambda m: m.enter_event_mode(),
    "fmi2NewDiscreteStates": lambda m: m.new_discrete_states()[0],
    "fmi2EnterContinuousTimeMode": lambda m: m.enter_continuous_time_mode(),
    "fmi2CompletedIntegratorStep": lambda m: m.completed_integrator_step()[0],
    "fmi2SetTime": lambda m: m.set_time(0.25),
    "fmi2SetContinuousStates": lambda m: m.set_continuous_states([0.5]),
    "fmi2GetEventIndicators": lambda m: m.get_event_indicators(4)[0],
    "fmi2GetContinuousStates": lambda m: m.get_continuous_states(1)[0],
    "fmi2GetDerivatives": lambda m: m.get_derivatives(1)[0],
    "fmi2GetNominalsOfContinuousStates": lambda m: m.get_nominals(1)[0],
}
assert set(ME_CALLS) == set(fme.ME_SIGNATURES) == set(ME_ALLOWED)


def errors(m):
    return m.messages(status=fc.ERROR)


@pytest.mark.parametrize("state", ME_STATES)
@pytest.mark.parametrize("func", list(ME_CALLS))
def test_me_function_in_each_state(new_model, func, state):
    """Not allowed: fmi2Error, a message naming the function, and the instance in the Error state
    (fmi2EnterEventMode then refused too). Allowed: fmi2OK."""
    m = new_model().goto_me(state)
    n_err = len(errors(m))
    st = ME_CALLS[func](m)
    if LETTER[state] in ME_ALLOWED[func]:
        assert st == fc.OK, f"{func} in {state}: {fc.STATUS_NAMES[st]}; log {m.log}"
        assert len(errors(m)) == n_err
    else:
        assert st == fc.ERROR, f"{func} in {state}: {fc.STATUS_NAMES[st]}"
        new = errors(m)[n_err:]
        assert len(new) == 1 and func in new[0] and "not allowed in state" in new[0], new
        assert state in new[0] or state == "Error", new
        assert m.enter_event_mode() == fc.ERROR, "a refused call puts the instance into the Error state"
        if state != "Error":
            assert "Error" in errors(m)[-1]


def test_me_allowed_calls_report_the_documented_values(new_model):
    """fmi2NewDiscreteStates: no further iteration, no termination, no time event, states and
    nominals unchanged; fmi2CompletedIntegratorStep: no step event, no termination (the FMU
    declares completedIntegratorStepNotNeeded); the nominal of energy is positive."""
    m = new_model().goto_me("EventMode", reals={VR_V: 0.2})
    st, info = m.new_discrete_states()
    assert st == fc.OK
    assert (info.newDiscreteStatesNeeded, info.terminateSimulation, info.nominalsOfContinuousStatesChanged,
            info.valuesOfContinuousStatesChanged, info.nextEventTimeDefined) == (0, 0, 0, 0, 0)
    assert m.get_integer([VR_VALVE]) == (fc.OK, [1])
    assert m.enter_continuous_time_mode() == fc.OK
    assert m.completed_integrator_step() == (fc.OK, 0, 0)
    st, nom = m.get_nominals()
    assert st == fc.OK and nom[0] > 0 and math.isfinite(nom[0])


CS_ONLY = {
    "fmi2DoStep": lambda m: m.do_step(0.0, 1e-3),
    "fmi2SetRealInputDerivatives": lambda m: m.set_real_input_derivatives([VR_V], [1], [1.0]),
    "fmi2GetRealOutputDerivatives": lambda m: m.lib.fmi2GetRealOutputDerivatives(
        m.c, (fc.fmi2ValueReference * 1)(10), 1, (fc.fmi2Integer * 1)(1), (fc.fmi2Real * 1)()),
    "fmi2CancelStep": lambda m: m.cancel_step(),
    "fmi2GetStatus": lambda m: m.get_status(fc.DO_STEP_STATUS)[0],
    "fmi2GetRealStatus": lambda m: m.get_real_status(fc.LAST_SUCCESSFUL_TIME)[0],
    "fmi2GetIntegerStatus": lambda m: m.lib.fmi2GetIntegerStatus(m.c, fc.DO_STEP_STATUS, (fc.fmi2Integer * 1)()),
    "fmi2GetBooleanStatus": lambda m: m.get_boolean_status(fc.TERMINATED)[0],
    "fmi2GetStringStatus": lambda m: m.lib.fmi2GetStringStatus(m.c, fc.PENDING_STATUS, (fc.fmi2String * 1)()),
}


@pytest.mark.parametrize("state", ["EventMode", "ContinuousTimeMode"])
@pytest.mark.parametrize("func", list(CS_ONLY))
def test_cs_functions_on_an_me_instance_are_refused(new_model, func, state):
    m = new_model().goto_me(state)
    st = CS_ONLY[func](m)
    assert st == fc.ERROR, f"{func} on an ME instance in {state}: {fc.STATUS_NAMES[st]}"
    msg = errors(m)
    assert msg and func in msg[-1] and "Co-Simulation function" in msg[-1] and "Model Exchange" in msg[-1], msg


@pytest.mark.parametrize("func", list(ME_CALLS))
def test_me_functions_on_a_cs_instance_are_refused(new_model, func):
    m = new_model(fmu_type=fc.CO_SIMULATION).goto("StepComplete")
    st = ME_CALLS[func](m)
    assert st == fc.ERROR, f"{func} on a CS instance: {fc.STATUS_NAMES[st]}"
    msg = errors(m)
    assert msg and func in msg[-1] and "Model Exchange function" in msg[-1], msg
    assert m.do_step(0.0, 1e-3) == fc.ERROR, "the refused call put the instance into the Error state"


NULL_CALLS = {
    "fmi2SetContinuousStates": ("x[]", lambda m: m.lib.fmi2SetContinuousStates(m.c, None, 1)),
    "fmi2GetContinuousStates": ("x[]", lambda m: m.lib.fmi2GetContinuousStates(m.c, None, 1)),
    "fmi2GetDerivatives": ("derivatives[]", lambda m: m.lib.fmi2GetDerivatives(m.c, None, 1)),
    "fmi2GetEventIndicators": ("eventIndicators[]", lambda m: m.lib.fmi2GetEventIndicators(m.c, None, 2)),
    "fmi2GetNominalsOfContinuousStates": ("x_nominal[]", lambda m: m.lib.fmi2GetNominalsOfContinuousStates(m.c, None, 1)),
    "fmi2NewDiscreteStates": ("eventInfo", lambda m: m.lib.fmi2NewDiscreteStates(m.c, None)),
    "fmi2CompletedIntegratorStep": ("enterEventMode", lambda m: m.lib.fmi2CompletedIntegratorStep(
        m.c, 1, None, ctypes_bool())),
}


def ctypes_bool():
    import ctypes

    return ctypes.byref(fc.fmi2Boolean(0))


@pytest.mark.parametrize("func", list(NULL_CALLS))
def test_me_null_arrays_are_refused_with_a_message(new_model, func):
    state = "EventMode" if func == "fmi2NewDiscreteStates" else "ContinuousTimeMode"
    m = new_model().goto_me(state, reals={VR_V: 0.003})
    if state == "ContinuousTimeMode":
        assert m.set_continuous_states([1.25]) == fc.OK
    arg, call = NULL_CALLS[func]
    assert call(m) == fc.ERROR
    msg = errors(m)
    assert msg and func in msg[-1] and arg in msg[-1] and "NULL" in msg[-1], msg
    if state == "ContinuousTimeMode":
        assert m.get_real([VR_ENERGY]) == (fc.OK, [1.25]), "a refused call changes nothing"


WRONG_LENGTHS = [
    ("fmi2SetContinuousStates", "nx", 0, lambda m, k: m.set_continuous_states([7.0] * max(k, 1), n=k)),
    ("fmi2SetContinuousStates", "nx", 2, lambda m, k: m.set_continuous_states([7.0] * k)),
    ("fmi2GetContinuousStates", "nx", 2, lambda m, k: m.get_continuous_states(k)[0]),
    ("fmi2GetDerivatives", "nx", 0, lambda m, k: m.get_derivatives(k)[0]),
    ("fmi2GetDerivatives", "nx", 3, lambda m, k: m.get_derivatives(k)[0]),
    ("fmi2GetNominalsOfContinuousStates", "nx", 2, lambda m, k: m.get_nominals(k)[0]),
    ("fmi2GetEventIndicators", "ni", 0, lambda m, k: m.get_event_indicators(k)[0]),
    ("fmi2GetEventIndicators", "ni", 1, lambda m, k: m.get_event_indicators(k)[0]),
    ("fmi2GetEventIndicators", "ni", 3, lambda m, k: m.get_event_indicators(k)[0]),
    ("fmi2GetEventIndicators", "ni", 5, lambda m, k: m.get_event_indicators(k)[0]),
]


@pytest.mark.parametrize("func,what,k,call", WRONG_LENGTHS, ids=[f"{f}-{w}{k}" for f, w, k, _ in WRONG_LENGTHS])
def test_me_wrong_array_lengths_are_refused_with_a_message(new_model, func, what, k, call):
    """nx must be 1 (numberOfContinuousStates: energy) and ni 4 (numberOfEventIndicators: the two
    relief valves and the two end stops, docs/model.md D17)."""
    m = new_model().goto_me("ContinuousTimeMode", reals={VR_V: 0.003})
    assert m.set_continuous_states([1.25]) == fc.OK
    assert call(m, k) == fc.ERROR
    msg = errors(m)
    assert msg and func in msg[-1] and f"{what} = {k}" in msg[-1], msg
    assert m.get_real([VR_ENERGY]) == (fc.OK, [1.25]), "a refused call changes nothing"
    assert m.get_continuous_states(1) == (fc.OK, [1.25])


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_me_non_finite_state_is_refused_and_changes_nothing(new_model, bad):
    m = new_model().goto_me("ContinuousTimeMode", reals={VR_V: 0.003})
    assert m.set_continuous_states([2.5]) == fc.OK
    assert m.set_continuous_states([bad]) == fc.ERROR
    msg = errors(m)
    assert msg and "fmi2SetContinuousStates" in msg[-1] and "energy" in msg[-1], msg
    assert m.get_continuous_states(1) == (fc.OK, [2.5])
    assert m.get_real([VR_ENERGY]) == (fc.OK, [2.5])
    st, dx = m.get_derivatives(1)
    assert st == fc.OK and math.isfinite(dx[0])


def grid_velocities(model):
    vo = model.v_open
    vs = [0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1e-9, -1e-9, 0.5 * vo, -0.5 * vo, vo, -vo,
          np.nextafter(vo, 1), np.nextafter(-vo, -1), 2 * vo, -2 * vo, 0.3, -0.3, 5.0, -5.0, 1e3, -1e3, 1e6, -1e6]
    return vs


@pytest.mark.parametrize("case", list(CASES))
def test_me_derivatives_and_indicators_are_finite_and_match_the_paper(new_model, case):
    """For accepted inputs (velocities from 0 and subnormals to 1e6 m/s, the gas volume from
    nearly empty to large), in every valve position the event update can give:
    der(energy) = lossPower of the current valve mode, z = (v - v_open, v + v_open) (constant 1
    without relief). Never NaN. 1e-12 relative (rounding)."""
    n, relief, split = CASES[case]
    model = Paper(n, relief, split)
    m = new_model().goto_me("ContinuousTimeMode", integers={110: n}, booleans={111: relief, 116: split})
    s_min = -PAPER["V0"] / PAPER["A_R"]
    checked = 0
    for valve_v in ([0.0, 1.0, -1.0] if relief else [0.0]):
        # put the valve into a mode by an event update at velocity valve_v
        assert m.enter_event_mode() == fc.OK
        assert m.set_real([VR_V], [valve_v]) == fc.OK
        assert m.new_discrete_states()[0] == fc.OK
        mode = int(model.mode(valve_v))
        assert m.get_integer([VR_VALVE]) == (fc.OK, [mode])
        assert m.enter_continuous_time_mode() == fc.OK
        for s in [0.0, 0.9 * s_min, 0.05, 1.0]:
            for v in grid_velocities(model):
                st = m.set_real([VR_S, VR_V], [s, v])
                if st != fc.OK:
                    assert st == fc.ERROR, m.log
                    pytest.fail(f"input s={s}, v={v} refused: {errors(m)[-1]}")
                st, dx = m.get_derivatives(1)
                assert st == fc.OK and math.isfinite(dx[0]), (s, v, dx, m.log[-1:])
                _, _, f_damp = model.damping(v, mode)
                want = float(f_damp) * v
                assert abs(dx[0] - want) <= 1e-12 * abs(want) + 1e-300, (case, mode, s, v, dx[0], want)
                st, z = m.get_event_indicators(4)
                assert st == fc.OK and all(math.isfinite(x) for x in z), (s, v, z)
                # the valves' two, then the end stops' two (constant 1: stops off)
                wz = ([v - model.v_open, v + model.v_open] if relief else [1.0, 1.0]) + [1.0, 1.0]
                assert len(z) == len(wz) == 4
                for a, b in zip(z, wz):
                    assert abs(a - b) <= 1e-12 * max(abs(b), model.v_open), (case, v, z, wz)
                # the valve is a discrete state: unchanged in continuous-time mode
                assert m.get_integer([VR_VALVE]) == (fc.OK, [mode])
                checked += 1
    assert checked >= 4 * len(grid_velocities(model))


def z_root(m, side):
    """The float v_rel (> 0 for side 0, < 0 for side 1) at which the FMU's indicator z[side] is
    exactly 0, found by bisection on the FMU's own indicator (the point a secant root finder
    lands on when v_rel is linear in t, as between the rows of an input table)."""
    sgn = 1.0 if side == 0 else -1.0
    lo, hi = 1e-6, 10.0
    for _ in range(400):
        mid = 0.5 * (lo + hi)
        assert m.set_real([VR_V], [sgn * mid]) == fc.OK
        if sgn * m.get_event_indicators(4)[1][side] > 0:
            hi = mid
        else:
            lo = mid
    for v in (lo, hi):
        assert m.set_real([VR_V], [sgn * v]) == fc.OK
        if m.get_event_indicators(4)[1][side] == 0.0:
            return sgn * v
    return None


def test_me_valve_after_an_event_update_agrees_with_the_indicator_signs(new_model):
    """After fmi2NewDiscreteStates the valve is on the side of the indicators the integrator
    sees: +1 where z0 > 0, -1 where z1 < 0, 0 between (z != 0). 60 random parameter sets, the
    9 floats around each root of each indicator. (The build of commit 1263836 decided the valve
    by c*v^2 >= p12_limit, which rounds differently: at nu = 0.816262890005794,
    k = 39004.86098911853, n = 4, v_rel = 0.02650352701034624 it opened the rebound valve at
    z0 = -3.5e-18, so that a closing located there left it open.)"""
    rng = np.random.default_rng(7)
    sets = [dict(nu=0.816262890005794, k=39004.86098911853, n=4)]
    sets += [dict(nu=rng.uniform(0.3, 2.0), k=rng.uniform(5e3, 2e5), n=int(rng.integers(1, 7))) for _ in range(59)]
    checked = 0
    for ps in sets:
        m = new_model().goto_me("ContinuousTimeMode", reals={112: ps["nu"], 113: ps["k"]}, integers={110: ps["n"]})
        for side in (0, 1):
            v0 = z_root(m, side)
            if v0 is None:  # no float with z exactly 0: take the last float before the root
                continue
            v = v0
            for _ in range(4):
                v = np.nextafter(v, -v)
            for _ in range(9):
                assert m.enter_event_mode() == fc.OK
                assert m.set_real([VR_V], [float(v)]) == fc.OK
                assert m.new_discrete_states()[0] == fc.OK
                st, z = m.get_event_indicators(4)
                valve = m.get_integer([VR_VALVE])[1][0]
                if z[side] != 0.0:
                    want = 1 if z[0] > 0 else (-1 if z[1] < 0 else 0)
                    assert valve == want, f"{ps}, v = {float(v)!r}: z = {z}, valve {valve}, want {want}"
                    checked += 1
                assert m.enter_continuous_time_mode() == fc.OK
                v = np.nextafter(v, math.copysign(math.inf, v))
        m.free()
    assert checked >= 60 * 2 * 6


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("valve_before", ["open", "closed"])
def test_me_no_indicator_is_zero_after_an_event_update(new_model, side, valve_before):
    """An integrator (CVode in fmpy) reports a state event when an indicator changes sign
    between two points; an indicator that is exactly 0 after the event update and then moves
    away from 0 is no sign change, so that event is lost. A root finder lands on z = 0.0 exactly
    when v_rel is linear in t (it does in fmpy's sinusoid run: the rebound closing at
    t = 0.225836 s was located at v_rel = 0.00950283135673942, z0 = 0.0; the valve stayed +1
    and the rebound force 29.8 N acted until t = 0.274 s, through v_rel < 0). So after
    fmi2NewDiscreteStates at the root of an indicator, no indicator may be 0 (e.g. a
    hysteresis: in each valve mode the indicator of its own switching, offset so that the
    update moves it away from 0)."""
    m = new_model().goto_me("ContinuousTimeMode")
    sgn = 1 if side == 0 else -1
    far = 3 * sgn * Paper().v_open if valve_before == "open" else 0.0
    assert m.enter_event_mode() == fc.OK
    assert m.set_real([VR_V], [far]) == fc.OK
    assert m.new_discrete_states()[0] == fc.OK
    before = m.get_integer([VR_VALVE])[1][0]
    assert before == (sgn if valve_before == "open" else 0)
    assert m.enter_continuous_time_mode() == fc.OK
    # the root of the indicator in the current valve mode (continuous time: the valve stays)
    v0 = z_root(m, side)
    assert v0 is not None, "no float v_rel with the indicator exactly 0 for the default parameters"
    assert m.get_integer([VR_VALVE]) == (fc.OK, [before])
    assert m.set_real([VR_V], [v0]) == fc.OK
    assert m.get_event_indicators(4)[1][side] == 0.0
    # the integrator stops at this root: event update there
    assert m.enter_event_mode() == fc.OK
    assert m.new_discrete_states()[0] == fc.OK
    st, z = m.get_event_indicators(4)
    valve = m.get_integer([VR_VALVE])[1][0]
    assert st == fc.OK and 0.0 not in z, (
        f"after the event update at v_rel = {v0!r} (valve {before} -> {valve}) the indicators are {z}: "
        f"a motion of v_rel away from the root is no sign change, the next valve event is lost")
