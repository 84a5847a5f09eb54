"""Relief settings and orifice damping per direction (docs/model.md D15), through the FMI.

The reference here is the paper's equations written out again with numpy, independently of the
FMU and of the Rust sources: eq. (3) and (4) with the orifice areas of the direction of motion
(a1·a1_scale_d, a2·a2_scale_d), the force from eq. (2) (A_P·p12 + A_R·p32, no α), λ as the ratio
of the two orifice coefficients, the relief limit (p12)_o of eq. (15) per direction
(ν·k·X_i/α_d), or the opening pressure p_relief_d, or the opening force F_relief_d/α_d, and
eq. (11) (paper's form or the split form of D7).

1. fmpy Co-Simulation and Model Exchange (FMI 2.0 and 3.0) with asymmetric settings: every
   output against the reference; ME valve events at the analytic crossings of each direction's
   opening velocity.
2. The settings are tunable: a change between steps takes effect at once, is logged under
   logTunableChanges; in ME event mode a change followed by the event iteration leaves the valve
   and the event indicators consistent; the orifice scales are fixed.
3. Validation: values outside the declared range and parameter sets whose derived limits
   overflow are refused with a message naming the function, the variable, the value and the range.
4. FMU state: the new parameters are part of it (get/set, serialize/deserialize).
5. Directional derivatives against central differences in the asymmetric case.
"""
import math

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions

import fmu_ctypes as fc
import fmu_ctypes_me as fme

PAPER = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6,
             a2=3.1416e-6, gamma=1.4, V0=1.9e-4, p0=13.7e5, n=2, relief=True, nu=1.0,
             k=16000.0, m=240.0, X_i=1.86e-3, reliefSplit=False, reliefSetting=1,
             p_relief_rebound=11750.6, p_relief_compression=11750.6, F_relief_rebound=29.76,
             F_relief_compression=29.76, a1_scale_rebound=1.0, a1_scale_compression=1.0,
             a2_scale_rebound=1.0, a2_scale_compression=1.0)

#: Every per-direction value differs between the two directions.
ASYM = dict(p_relief_rebound=3.0e4, p_relief_compression=8.0e3, F_relief_rebound=90.0,
            F_relief_compression=25.0, a1_scale_rebound=0.8, a1_scale_compression=1.7,
            a2_scale_rebound=2.5, a2_scale_compression=0.9)

VR = dict(s_rel=1, v_rel=2, f=10, f_gas=11, f_damp=12, p12=13, p32=14, p30=15, beta=16,
          valve=17, lossPower=18, energy=19, f_rod=20, nu=112, X_i=115, reliefSetting=120,
          p_relief_rebound=121, p_relief_compression=122, F_relief_rebound=123,
          F_relief_compression=124, a1_scale_rebound=125, a1_scale_compression=126,
          a2_scale_rebound=127, a2_scale_compression=128, p12_limit=202,
          p12_limit_compression=212, alpha=201, alpha_compression=211, **{"lambda": 200},
          lambda_compression=210)
REALS = ["f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower", "f_rod"]


def params(setting, split, **kw):
    return dict(PAPER, **ASYM, reliefSetting=setting, reliefSplit=split, **kw)


# ---- the reference ---------------------------------------------------------------------------

def direction(p, d):
    """Orifice coefficients, λ, α and (p12)_o of direction d ("rebound" or "compression")."""
    a1, a2 = p["a1"] * p[f"a1_scale_{d}"], p["a2"] * p[f"a2_scale_{d}"]
    c = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2       # eq. (3)
    c_foot = p["rho"] / (2 * p["Cd2"] ** 2) * (p["A_R"] / a2) ** 2                 # eq. (4)
    lam = c_foot / c                                                                # p32/p12
    alpha = p["A_P"] + lam * p["A_R"]                                               # (9)
    limit = {1: p["nu"] * p["k"] * p["X_i"] / alpha,                                # (15)
             2: p[f"p_relief_{d}"],
             3: p[f"F_relief_{d}"] / alpha}[p["reliefSetting"]]
    return dict(c=c, c_foot=c_foot, lam=lam, alpha=alpha, limit=limit, v_open=math.sqrt(limit / c))


def reference(p, s, v):
    """Every output for displacement s and velocity v (arrays)."""
    s, v = np.asarray(s, float), np.asarray(v, float)
    r, k = direction(p, "rebound"), direction(p, "compression")
    pick = {name: np.where(v > 0, r[name], k[name]) for name in r}
    raw, foot = pick["c"] * v * np.abs(v), pick["c_foot"] * v * np.abs(v)
    sg = np.sign(v)
    is_open = p["relief"] & (np.abs(raw) >= pick["limit"])
    p12 = np.where(is_open, pick["limit"] * sg, raw)
    if p["reliefSplit"]:
        p32 = foot
    else:
        p32 = np.where(is_open, pick["lam"] * pick["limit"] * sg, foot)
    f_damp = p["A_P"] * p12 + p["A_R"] * p32                                         # (2)
    vol = p["V0"] + p["A_R"] * s
    p30 = -(vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"] * p["p0"]  # (5)
    f_gas = -p30 * p["A_R"]                                                          # (7)
    two = 2 * math.sqrt(p["m"] * p["k"])
    beta = np.where(v != 0, f_damp / (two * np.where(v != 0, v, 1.0)), 0.0)        # (12)
    return dict(f=f_gas + f_damp, f_gas=f_gas, f_damp=f_damp, p12=p12, p32=p32, p30=p30, beta=beta,
                lossPower=f_damp * v, f_rod=f_gas + f_damp - p["p0"] * p["A_R"],
                valve=np.where(is_open, sg, 0).astype(int))


def test_the_reference_is_continuous_at_each_opening_and_asymmetric():
    """Guards the reference: the force is continuous where each valve opens; the two
    directions differ; the force setting opens the valve at f_damp = F_relief."""
    for setting in (1, 2, 3):
        for split in (False, True):
            p = params(setting, split)
            for d, sg in (("rebound", 1), ("compression", -1)):
                vo = direction(p, d)["v_open"]
                lo, hi = reference(p, 0.0, [sg * vo * (1 - 1e-9), sg * vo * (1 + 1e-9)])["f_damp"]
                assert lo == pytest.approx(hi, rel=1e-8)
                if setting == 3:
                    assert abs(hi) == pytest.approx(p[f"F_relief_{d}"], rel=1e-8)
            f = reference(p, 0.0, [0.3, -0.3])["f_damp"]
            if setting == 1 and not split:
                # eq. (11) with eq. (15): both valves cap f_damp at nu*k*X_i whatever alpha_d
                assert f[0] == pytest.approx(29.76, rel=1e-12) and f[1] == pytest.approx(-29.76, rel=1e-12)
            else:
                assert abs(f[0] + f[1]) > 0.05 * abs(f[0])


# ---- 1. fmpy, Co-Simulation and Model Exchange ----------------------------------------------

def velocities(p):
    """Both directions, closed and open, at least 1e-3 relative away from each threshold."""
    vs = [0.001, 0.003, 0.006, 0.009, 0.012, 0.02, 0.05, 0.1, 0.3, 0.7, 1.0]
    thresholds = [direction(p, "rebound")["v_open"], direction(p, "compression")["v_open"]]
    out = [x for x in vs + [-x for x in vs]
           if all(abs(abs(x) - t) > 1e-3 * t for t in thresholds)]
    return out


def held_table(points, h):
    rows = []
    for i, (s, v) in enumerate(points):
        rows += [(i * h, s, v), ((i + 1) * h, s, v)]
    return np.array(rows, dtype=[("time", float), ("s_rel", float), ("v_rel", float)])


@pytest.fixture(scope="module")
def fmu3(hd_fmu_path):
    return hd_fmu_path.with_name(hd_fmu_path.stem + "-fmi3.fmu")


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
@pytest.mark.parametrize("setting", [1, 2, 3])
def test_cs_outputs_match_the_equations_per_direction(hd_fmu_path, fmu3, fmi, split, setting):
    p = params(setting, split)
    vs = velocities(p)
    points = [(0.01 * (-1) ** i * (i % 3), v) for i, v in enumerate(vs)]
    h = 1.0 / 64
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), start_time=0.0,
                            stop_time=len(points) * h, step_size=h, output_interval=h,
                            input=held_table(points, h), start_values=p,
                            output=["s_rel", "v_rel", "valve", *REALS])
    s = np.array([x for x, _ in points])
    v = np.array(vs)
    assert np.array_equal(res["s_rel"][1:], s) and np.array_equal(res["v_rel"][1:], v)
    want = reference(p, s, v)
    assert set(want["valve"]) == {-1, 0, 1}, "both valves open and closed in the sweep"
    np.testing.assert_array_equal(res["valve"][1:], want["valve"])
    for name in REALS:
        np.testing.assert_allclose(res[name][1:], want[name], rtol=1e-12,
                                   atol=1e-12 * np.max(np.abs(want[name])), err_msg=name)
    # asymmetric at ±0.3 m/s (except eq. 11 with eq. 15: both capped at nu*k*X_i)
    i, j = vs.index(0.3), vs.index(-0.3)
    if not (setting == 1 and not split):
        assert abs(res["f_damp"][i + 1] + res["f_damp"][j + 1]) > 0.05 * res["f_damp"][i + 1]


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_calculated_parameters_per_direction(hd_fmu_path, fmu3, fmi):
    p = params(3, True)
    names = ["lambda", "alpha", "p12_limit", "lambda_compression", "alpha_compression",
             "p12_limit_compression"]
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), stop_time=0.01,
                            step_size=0.01, start_values=p, output=names)
    r, k = direction(p, "rebound"), direction(p, "compression")
    for name, want in zip(names, [r["lam"], r["alpha"], r["limit"], k["lam"], k["alpha"], k["limit"]]):
        assert res[name][0] == pytest.approx(want, rel=1e-12), name


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
@pytest.mark.parametrize("setting", [1, 2, 3])
def test_me_valve_events_at_each_directions_opening_velocity(hd_fmu_path, fmu3, fmi, split, setting):
    """A ramp v = -V..+V over 1 s: the compression valve closes where v = -v_open,compression,
    the rebound valve opens where v = +v_open,rebound (two different times); CVode locates the
    FMU's indicators to ~100 ulp of t, so 1e-12 s. Outputs at every recorded point match the
    reference in the recorded valve position (both sides of an event are recorded)."""
    p = params(setting, split)
    vr, vc = direction(p, "rebound")["v_open"], direction(p, "compression")["v_open"]
    V = 2.5 * max(vr, vc)
    table = np.array([(0.0, 0.0, -V), (1.0, 0.02, V)],
                     dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), fmi_type="ModelExchange",
                            stop_time=1.0, output_interval=1e-2, solver="CVode",
                            relative_tolerance=1e-8, input=table, start_values=p,
                            output=["s_rel", "v_rel", "valve", "f_damp", "p12", "p32"])
    tt, val = res["time"], res["valve"]
    k = np.flatnonzero(np.diff(val) != 0)
    events = [(tt[i + 1], int(val[i]), int(val[i + 1])) for i in k]
    want = [((V - vc) / (2 * V), -1, 0), ((V + vr) / (2 * V), 0, 1)]
    assert [e[1:] for e in events] == [w[1:] for w in want], events
    for (tg, *_), (tw, *_) in zip(events, want):
        assert abs(tg - tw) < 1e-12, (tg, tw)
    assert abs(want[0][0] - want[1][0]) > 0.01, "the two opening velocities differ"
    # away from the event instants the outputs are the reference's
    at_event = np.zeros(len(tt), bool)
    for te, *_ in want:
        at_event |= np.abs(tt - te) < 1e-9
    ref = reference(p, res["s_rel"], res["v_rel"])
    ok = ~at_event
    np.testing.assert_array_equal(val[ok], ref["valve"][ok])
    for name in ("f_damp", "p12", "p32"):
        np.testing.assert_allclose(res[name][ok], ref[name][ok], rtol=1e-11,
                                   atol=1e-12 * np.max(np.abs(ref[name])), err_msg=name)


# ---- 2. tunable between steps, logged; ME event mode ---------------------------------------

def test_tunable_settings_change_between_steps_and_are_logged(new_slave):
    sl = new_slave().goto("StepComplete")
    assert sl.set_debug_logging(True, ["logTunableChanges"]) == fc.OK
    p = dict(PAPER)

    def check(s, v, what):
        st, got = sl.get_real([VR[n] for n in REALS])
        assert st == fc.OK, sl.log
        want = reference(p, s, v)
        for name, x in zip(REALS, got):
            assert x == pytest.approx(float(want[name]), rel=1e-12, abs=1e-9), (what, name)
        st, (valve,) = sl.get_integer([VR["valve"]])
        assert valve == int(want["valve"]), what

    assert sl.set_real([VR["s_rel"], VR["v_rel"]], [0.01, 0.2]) == fc.OK
    check(0.01, 0.2, "start")
    assert sl.do_step(0.0, 0.01) == fc.OK
    # to the pressure setting, then a rebound pressure of 30 kPa: the cap follows at once
    assert sl.set_integer([VR["reliefSetting"]], [2]) == fc.OK, sl.log
    p["reliefSetting"] = 2
    check(0.01, 0.2, "reliefSetting = 2")
    assert sl.set_real([VR["p_relief_rebound"]], [3.0e4]) == fc.OK, sl.log
    p["p_relief_rebound"] = 3.0e4
    check(0.01, 0.2, "p_relief_rebound = 3e4")
    assert sl.do_step(0.01, 0.01) == fc.OK
    # compression uses its own setting
    assert sl.set_real([VR["v_rel"]], [-0.2]) == fc.OK
    assert sl.set_real([VR["p_relief_compression"]], [5.0e3]) == fc.OK
    p["p_relief_compression"] = 5.0e3
    check(0.01, -0.2, "p_relief_compression = 5e3")
    # the force setting, both directions in one call
    assert sl.set_integer([VR["reliefSetting"]], [3]) == fc.OK
    assert sl.set_real([VR["F_relief_rebound"], VR["F_relief_compression"]], [80.0, 20.0]) == fc.OK
    p.update(reliefSetting=3, F_relief_rebound=80.0, F_relief_compression=20.0)
    check(0.01, -0.2, "forces")
    assert sl.do_step(0.02, 0.01) == fc.OK
    msgs = sl.messages(category="logTunableChanges")
    for m in ["tunable parameter reliefSetting changed from 1 to 2",
              "tunable parameter p_relief_rebound changed from 11750.6 to 30000 Pa",
              "tunable parameter p_relief_compression changed from 11750.6 to 5000 Pa",
              "tunable parameter reliefSetting changed from 2 to 3",
              "tunable parameter F_relief_rebound changed from 29.76 to 80 N",
              "tunable parameter F_relief_compression changed from 29.76 to 20 N"]:
        assert any(m in x for x in msgs), (m, msgs)
    # the orifice scales are fixed: refused after initialization, with the rule in the message
    assert sl.set_real([VR["a1_scale_rebound"]], [1.2]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and "a1_scale_rebound" in msg and "fixed" in msg, msg


@pytest.fixture
def new_model(hd_lib, hd_model_description):
    lib = fme.Library(hd_lib.path)
    made = []

    def make(**kw):
        kw.setdefault("guid", hd_model_description.guid)
        m = fme.Model(lib, **kw)
        made.append(m)
        return m

    yield make
    for m in made:
        m.free()


def test_me_event_mode_change_is_consistent_after_the_event_iteration(new_model):
    """Event mode: a new limit leaves the valve where it was until fmi2NewDiscreteStates; after
    it the valve and both indicators agree with the new per-direction opening velocities."""
    m = new_model().goto_me("EventMode", reals={VR["v_rel"]: 0.015})
    p = dict(PAPER)
    vo = direction(p, "rebound")["v_open"]            # 9.5 mm/s: the rebound valve is open
    assert m.get_integer([VR["valve"]]) == (fc.OK, [1])
    # quadruple the rebound pressure: v_open,rebound doubles to 19 mm/s > 15 mm/s
    assert m.set_integer([VR["reliefSetting"]], [2]) == fc.OK, m.log
    assert m.set_real([VR["p_relief_rebound"]], [4 * 11750.6]) == fc.OK, m.log
    p.update(reliefSetting=2, p_relief_rebound=4 * 11750.6)
    assert m.get_integer([VR["valve"]]) == (fc.OK, [1]), "frozen until the event update"
    st, info = m.new_discrete_states()
    assert st == fc.OK
    assert m.get_integer([VR["valve"]]) == (fc.OK, [0])
    vr, vc = direction(p, "rebound")["v_open"], direction(p, "compression")["v_open"]
    assert vr == pytest.approx(2 * vo, rel=1e-5)
    st, z = m.get_event_indicators()
    assert st == fc.OK
    assert z[0] == pytest.approx(0.015 - vr, rel=1e-12) and z[0] < 0
    assert z[1] == pytest.approx(0.015 + vc, rel=1e-12) and z[1] > 0
    st, (f_damp,) = m.get_real([VR["f_damp"]])
    assert f_damp == pytest.approx(float(reference(p, 0.0, 0.015)["f_damp"]), rel=1e-12)
    # a second iteration changes nothing
    assert m.new_discrete_states()[0] == fc.OK
    assert m.get_integer([VR["valve"]]) == (fc.OK, [0])
    # compression: a lower compression pressure opens the compression valve at -5 mm/s
    assert m.set_real([VR["v_rel"], VR["p_relief_compression"]], [-0.005, 11750.6 / 16]) == fc.OK
    p.update(p_relief_compression=11750.6 / 16)
    assert m.new_discrete_states()[0] == fc.OK
    assert m.get_integer([VR["valve"]]) == (fc.OK, [-1])
    vc = direction(p, "compression")["v_open"]
    st, z = m.get_event_indicators()
    assert z[1] < 0 and z[1] == pytest.approx(-0.005 + vc, rel=1e-9)
    assert z[0] < 0
    st, (f_damp,) = m.get_real([VR["f_damp"]])
    assert f_damp == pytest.approx(float(reference(p, 0.0, -0.005)["f_damp"]), rel=1e-12)
    # in continuous-time mode the settings are not settable
    assert m.enter_continuous_time_mode() == fc.OK
    assert m.set_real([VR["p_relief_rebound"]], [1.0e4]) == fc.ERROR


# ---- 3. validation ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["p_relief_rebound", "p_relief_compression", "F_relief_rebound",
                                  "F_relief_compression", "a1_scale_rebound",
                                  "a1_scale_compression", "a2_scale_rebound",
                                  "a2_scale_compression"])
@pytest.mark.parametrize("value", [0.0, -3.0, math.nan, math.inf])
def test_out_of_range_reals_are_refused_with_a_message(new_slave, name, value):
    sl = new_slave().goto("InitializationMode")
    assert sl.set_real([VR[name]], [value]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and name in msg and "(0, inf)" in msg, msg
    assert str(value) in msg or repr(value) in msg or "NaN" in msg or "inf" in msg, msg


@pytest.mark.parametrize("value", [0, 4, -1])
def test_a_relief_setting_outside_1_to_3_is_refused(new_slave, value):
    sl = new_slave().goto("StepComplete")
    assert sl.set_integer([VR["reliefSetting"]], [value]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetInteger" in msg and "reliefSetting" in msg and str(value) in msg and "[1, 3]" in msg, msg


def test_an_overflowing_relief_limit_is_refused_naming_its_direction(new_slave):
    """F_relief/α overflows: refused at fmi2ExitInitializationMode, and between steps."""
    sl = new_slave().goto("InitializationMode")
    assert sl.set_integer([VR["reliefSetting"]], [3]) == fc.OK
    assert sl.set_real([VR["F_relief_compression"]], [1e308]) == fc.OK
    assert sl.exit_init() == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2ExitInitializationMode" in msg and "F_relief_compression = 1e308" in msg, msg
    assert "compression" in msg and "finite" in msg, msg
    sl = new_slave().goto("StepComplete")
    assert sl.set_integer([VR["reliefSetting"]], [2]) == fc.OK
    assert sl.set_real([VR["p_relief_rebound"]], [1e308]) == fc.OK  # sqrt(1e308/c) is finite
    assert sl.set_integer([VR["reliefSetting"]], [3]) == fc.OK
    assert sl.set_real([VR["F_relief_rebound"]], [1e308]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and "F_relief_rebound = 1e308" in msg and "rebound" in msg, msg


# ---- 4. FMU state --------------------------------------------------------------------------

class Cs:
    """An fmpy FMU2Slave with a collecting logger, initialized with parameter set `p` (names of
    the modelDescription; Reals, Integers and Booleans by their Python type)."""

    def __init__(self, md, unzipped, p=None):
        cb, self.log = fc.make_callbacks()
        self._cb = cb
        vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="rs")
        self.fmu.instantiate(callbacks=fmi2CallbackFunctions.from_buffer_copy(cb))
        self.fmu.setupExperiment(startTime=0.0)
        p = p or {}
        for ty, setter in [(float, self.fmu.setReal), (int, self.fmu.setInteger), (bool, self.fmu.setBoolean)]:
            items = [(vr[k], x) for k, x in p.items() if type(x) is ty]
            if items:
                setter([a for a, _ in items], [b for _, b in items])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def get(self, *names):
        return self.fmu.getReal([VR[n] for n in names])

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.fixture(scope="module")
def unzipped(hd_fmu_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("rs_fmu")
    fc.extract_fmu(hd_fmu_path, d)
    return d


TUNABLE = ["p_relief_rebound", "p_relief_compression", "F_relief_rebound", "F_relief_compression"]
FIXED = ["a1_scale_rebound", "a1_scale_compression", "a2_scale_rebound", "a2_scale_compression"]


def test_the_new_parameters_are_part_of_the_fmu_state(hd_model_description, unzipped):
    md = hd_model_description
    a = Cs(md, unzipped, {k: ASYM[k] for k in FIXED})
    f = a.fmu
    f.setReal([VR["s_rel"], VR["v_rel"]], [0.0, 0.2])
    f.doStep(0.0, 0.01)
    f.setInteger([VR["reliefSetting"]], [2])
    f.setReal([VR[k] for k in TUNABLE], [ASYM[k] for k in TUNABLE])
    names = TUNABLE + FIXED + ["f_damp", "p12_limit", "p12_limit_compression"]
    before = a.get(*names)
    state = f.getFMUstate()
    blob = f.serializeFMUstate(state)
    # change every tunable, then roll back
    f.setInteger([VR["reliefSetting"]], [3])
    f.setReal([VR[k] for k in TUNABLE], [1.5e4, 2.5e4, 50.0, 60.0])
    assert a.get("f_damp") != before[names.index("f_damp")]
    f.setFMUstate(state)
    assert f.getInteger([VR["reliefSetting"]]) == [2]
    assert [x.hex() for x in a.get(*names)] == [x.hex() for x in before]
    # a fresh instance with the default (symmetric) parameters takes all of them from the blob
    b = Cs(md, unzipped)
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    assert b.fmu.getInteger([VR["reliefSetting"]]) == [2]
    assert [x.hex() for x in b.get(*names)] == [x.hex() for x in before]
    p = params(2, False)
    assert before[names.index("f_damp")] == pytest.approx(float(reference(p, 0.0, 0.2)["f_damp"]), rel=1e-12)
    a.free()
    b.free()


# ---- 5. directional derivatives ---------------------------------------------------------------

@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
@pytest.mark.parametrize("setting", [1, 2, 3])
def test_directional_derivatives_match_central_differences_asymmetric(hd_model_description, unzipped,
                                                                     setting, split):
    p = params(setting, split)
    a = Cs(hd_model_description, unzipped, p)
    f = a.fmu
    outs = ["f", "f_damp", "p12", "p32", "beta", "lossPower", "f_rod", "f_gas", "p30"]
    vrs = [VR[n] for n in outs]
    for s, v in [(0.01, x) for x in velocities(p)]:
        f.setReal([1, 2], [s, v])
        d_v = f.getDirectionalDerivative(vrs, [2], [1.0])
        d_s = f.getDirectionalDerivative(vrs, [1], [1.0])
        for known, dd, x0, h in [(2, d_v, v, 1e-7 * abs(v)), (1, d_s, s, 1e-6)]:
            f.setReal([known], [x0 + h])
            up = f.getReal(vrs)
            f.setReal([known], [x0 - h])
            dn = f.getReal(vrs)
            f.setReal([known], [x0])
            for name, an, a_, b_ in zip(outs, dd, up, dn):
                num = (a_ - b_) / (2 * h)
                scale = max(abs(num), 1e-3 if name == "beta" else 1.0)
                assert abs(an - num) <= 1e-5 * scale, (setting, split, s, v, known, name, an, num)
    a.free()
