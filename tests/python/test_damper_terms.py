"""Low-speed damping, blow-off slope and seal friction (docs/model.md D16), through the FMI.

The reference is the issue's formulas written out again with numpy, independently of the FMU and
of the Rust sources: eqs. (3), (4) per direction (orifice areas a1·a1_scale_d, a2·a2_scale_d), the
raw piston pressure p12_raw = c_d·ż|ż| + (c_ls,d/α_d)·ż, p32 = λ_d·p12_raw, the opening velocity
where |p12_raw| = (p12)_o,d (numpy.roots of the quadratic), above it the piston pressure
sgn·min(|p12_raw|, (p12)_o + (c_hs/A_P)(|ż| − v_o)) (split form) or the force
α·sgn·min(|p12_raw|, (p12)_o + (c_hs/α)(|ż| − v_o)) (eq. 11 as printed), and the seal friction
F·tanh(ż/v_f), part of f and of lossPower.

1. Co-Simulation outputs (FMI 2.0 and 3.0, both relief forms) against the reference.
2. The slopes: ∂f_damp/∂ż at ż → 0± is c_ls,d, above v_o,d the relieved force rises with c_hs,d.
3. Model Exchange: the valve events at the roots of the quadratic (FMI 2.0 and 3.0).
4. Directional derivatives against central differences.
5. FMU state round trip with the new parameters.
6. Validation: out-of-range values and a blow-off slope above the closed-valve slope are refused
   with a message naming the function, the variable, the value and the allowed range.
7. Off by default: the start values, f_fric = 0.

Then the end stops (D17) and the control input u_orifice (D18): u = 0.5 is bit for bit
a1_scale_* = 0.5 (CS and ME, FMI 2.0 and 3.0, both relief forms, c_ls/c_hs on and off), the
outputs with u changing between steps against the formulas with the area a1·u, ∂/∂u against
central differences, the ME indicators following v_open(u), the input in ModelStructure, FMU
state, and the validation of u (range, derivatives, the c_hs bound at the new u).
"""
import math

import fmpy
import numpy as np
import pytest

import fmu_ctypes as fc
from test_relief_settings import Cs, held_table, unzipped  # noqa: F401 (fixture)

PAPER = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6,
             a2=3.1416e-6, gamma=1.4, V0=1.9e-4, p0=13.7e5, n=2, relief=True, nu=1.0,
             k=16000.0, m=240.0, X_i=1.86e-3, reliefSplit=True, reliefSetting=2,
             p_relief_rebound=3.0e4, p_relief_compression=8.0e3, F_relief_rebound=29.76,
             F_relief_compression=29.76, a1_scale_rebound=0.8, a1_scale_compression=1.7,
             a2_scale_rebound=2.5, a2_scale_compression=0.9)
TERMS = dict(c_ls_rebound=900.0, c_ls_compression=300.0, c_hs_rebound=450.0,
             c_hs_compression=120.0, F_friction=12.0, v_friction=0.02)
VR = dict(s_rel=1, v_rel=2, f=10, f_gas=11, f_damp=12, p12=13, p32=14, p30=15, beta=16,
          valve=17, lossPower=18, energy=19, f_rod=20, f_fric=21, c_ls_rebound=130,
          c_ls_compression=131, c_hs_rebound=132, c_hs_compression=133, F_friction=134,
          v_friction=135)
REALS = ["f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower", "f_rod", "f_fric"]


def params(split, **kw):
    return {**PAPER, **TERMS, "reliefSplit": split, **kw}


def direction(p, d):
    a1, a2 = p["a1"] * p[f"a1_scale_{d}"], p["a2"] * p[f"a2_scale_{d}"]
    c = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2       # eq. (3)
    c_foot = p["rho"] / (2 * p["Cd2"] ** 2) * (p["A_R"] / a2) ** 2                 # eq. (4)
    lam = c_foot / c
    alpha = p["A_P"] + lam * p["A_R"]
    limit = p[f"p_relief_{d}"]
    b = p[f"c_ls_{d}"] / alpha
    roots = np.roots([c, b, -limit])                     # c·v² + b·v − (p12)_o = 0
    v_open = float(max(r.real for r in roots))
    return dict(c=c, lam=lam, alpha=alpha, limit=limit, b=b, v_open=v_open,
                c_hs=p[f"c_hs_{d}"], c_ls=p[f"c_ls_{d}"])


def reference(p, s, v):
    s, v = np.asarray(s, float), np.asarray(v, float)
    r, k = direction(p, "rebound"), direction(p, "compression")
    pick = {name: np.where(v > 0, r[name], k[name]) for name in r}
    raw = pick["c"] * v * np.abs(v) + pick["b"] * v
    sg = np.sign(v)
    is_open = np.abs(raw) >= pick["limit"]
    if p["reliefSplit"]:
        capped = sg * np.minimum(np.abs(raw), pick["limit"] + pick["c_hs"] / p["A_P"] * (np.abs(v) - pick["v_open"]))
        p12 = np.where(is_open, capped, raw)
        p32 = pick["lam"] * raw
        f_damp = p["A_P"] * p12 + p["A_R"] * p32
    else:
        f_cap = pick["alpha"] * sg * np.minimum(
            np.abs(raw), pick["limit"] + pick["c_hs"] / pick["alpha"] * (np.abs(v) - pick["v_open"]))
        f_damp = np.where(is_open, f_cap, pick["alpha"] * raw)
        p12 = f_damp / pick["alpha"]
        p32 = pick["lam"] * p12
    f_fric = p["F_friction"] * np.tanh(v / p["v_friction"])
    vol = p["V0"] + p["A_R"] * s
    p30 = -(vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"] * p["p0"]
    f_gas = -p30 * p["A_R"]
    two = 2 * math.sqrt(p["m"] * p["k"])
    beta = np.where(v != 0, f_damp / (two * np.where(v != 0, v, 1.0)), 0.0)
    f = f_gas + f_damp + f_fric
    return dict(f=f, f_gas=f_gas, f_damp=f_damp, p12=p12, p32=p32, p30=p30, beta=beta,
                lossPower=(f_damp + f_fric) * v, f_rod=f - p["p0"] * p["A_R"], f_fric=f_fric,
                valve=np.where(is_open, sg, 0).astype(int))


def velocities(p):
    vs = [0.0005, 0.002, 0.006, 0.01, 0.02, 0.05, 0.1, 0.3, 0.7, 1.0, 1.5]
    th = [direction(p, "rebound")["v_open"], direction(p, "compression")["v_open"]]
    return [x for x in vs + [-x for x in vs] if all(abs(abs(x) - t) > 1e-3 * t for t in th)]


def get(cs, *names):
    return cs.fmu.getReal([VR[n] for n in names])


@pytest.fixture(scope="module")
def fmu3(hd_fmu_path):
    return hd_fmu_path.with_name(hd_fmu_path.stem + "-fmi3.fmu")


def test_the_reference_opens_where_the_quadratic_says_and_is_continuous():
    for split in (False, True):
        p = params(split)
        for d, sg in (("rebound", 1), ("compression", -1)):
            x = direction(p, d)
            vo = x["v_open"]
            # the root: c·vo² + b·vo = (p12)_o, and below the plain √((p12)_o/c)
            assert x["c"] * vo * vo + x["b"] * vo == pytest.approx(x["limit"], rel=1e-12)
            assert vo < math.sqrt(x["limit"] / x["c"])
            lo, hi = reference(p, 0.0, [sg * vo * (1 - 1e-9), sg * vo * (1 + 1e-9)])["f_damp"]
            assert lo == pytest.approx(hi, rel=1e-7)


# ---- 1. Co-Simulation outputs ------------------------------------------------------------

@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
def test_cs_outputs_match_the_formulas(hd_fmu_path, fmu3, fmi, split):
    p = params(split)
    vs = velocities(p)
    points = [(0.01 * (-1) ** i * (i % 3), v) for i, v in enumerate(vs)]
    h = 1.0 / 64
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), start_time=0.0,
                            stop_time=len(points) * h, step_size=h, output_interval=h,
                            input=held_table(points, h), start_values=p,
                            output=["s_rel", "v_rel", "valve", "energy", *REALS])
    s, v = np.array([x for x, _ in points]), np.array(vs)
    assert np.array_equal(res["v_rel"][1:], v)
    want = reference(p, s, v)
    assert set(want["valve"]) == {-1, 0, 1}
    np.testing.assert_array_equal(res["valve"][1:], want["valve"])
    for name in REALS:
        np.testing.assert_allclose(res[name][1:], want[name], rtol=1e-11,
                                   atol=1e-12 * np.max(np.abs(want[name])), err_msg=name)
    # held inputs: energy is the sum of lossPower·h (friction included)
    np.testing.assert_allclose(res["energy"][1:], np.cumsum(want["lossPower"]) * h, rtol=1e-12)
    assert np.all(np.abs(res["f_fric"][1:]) > 0)


# ---- 2. the slopes at rest and above the opening -----------------------------------------

@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
def test_slope_at_rest_is_c_ls_and_above_the_opening_c_hs(hd_model_description, unzipped, split):
    p = params(split, F_friction=0.0)
    a = Cs(hd_model_description, unzipped, p)
    f = a.fmu
    for v, want in [(1e-10, 900.0), (-1e-10, 300.0)]:
        f.setReal([1, 2], [0.0, v])
        fd, = get(a, "f_damp")
        assert fd / v == pytest.approx(want, rel=1e-6), (v, fd / v)
        dd, = f.getDirectionalDerivative([VR["f_damp"]], [2], [1.0])
        assert dd == pytest.approx(want, rel=1e-6)
    f.setReal([2], [0.0])
    assert f.getDirectionalDerivative([VR["f_damp"]], [2], [1.0])[0] == 900.0
    # above each opening: the relieved force (split: A_P·p12 = f_damp − A_R·p32) rises with c_hs
    for v, chs in [(0.4, 450.0), (-0.4, 120.0)]:
        vals = []
        for x in (v - 1e-3, v + 1e-3):
            f.setReal([2], [x])
            fd, p32 = get(a, "f_damp", "p32")
            vals.append(fd - p["A_R"] * p32 if split else fd)
        assert (vals[1] - vals[0]) / 2e-3 == pytest.approx(chs, rel=1e-8)
    a.free()


# ---- 3. Model Exchange events at the roots of the quadratic ------------------------------

@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
def test_me_valve_events_at_the_roots_of_the_quadratic(hd_fmu_path, fmu3, fmi, split):
    p = params(split)
    vr, vc = direction(p, "rebound")["v_open"], direction(p, "compression")["v_open"]
    V = 2.5 * max(vr, vc)
    table = np.array([(0.0, 0.0, -V), (1.0, 0.02, V)],
                     dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), fmi_type="ModelExchange",
                            stop_time=1.0, output_interval=1e-2, solver="CVode",
                            relative_tolerance=1e-8, input=table, start_values=p,
                            output=["s_rel", "v_rel", "valve", "f_damp", "f_fric", "f"])
    tt, val = res["time"], res["valve"]
    k = np.flatnonzero(np.diff(val) != 0)
    events = [(tt[i + 1], int(val[i]), int(val[i + 1])) for i in k]
    want = [((V - vc) / (2 * V), -1, 0), ((V + vr) / (2 * V), 0, 1)]
    assert [e[1:] for e in events] == [w[1:] for w in want], events
    for (tg, *_), (tw, *_) in zip(events, want):
        assert abs(tg - tw) < 1e-12, (tg, tw)
    at_event = np.zeros(len(tt), bool)
    for te, *_ in want:
        at_event |= np.abs(tt - te) < 1e-9
    ref = reference(p, res["s_rel"], res["v_rel"])
    ok = ~at_event
    for name in ("f_damp", "f_fric", "f"):
        np.testing.assert_allclose(res[name][ok], ref[name][ok], rtol=1e-10,
                                   atol=1e-12 * np.max(np.abs(ref[name])), err_msg=name)


# ---- 4. directional derivatives -----------------------------------------------------------

@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
def test_directional_derivatives_match_central_differences(hd_model_description, unzipped, split):
    p = params(split)
    a = Cs(hd_model_description, unzipped, p)
    f = a.fmu
    outs = ["f", "f_damp", "f_fric", "p12", "p32", "beta", "lossPower", "f_rod", "f_gas", "p30"]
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
                assert abs(an - num) <= 1e-5 * scale, (split, s, v, known, name, an, num)
    a.free()


# ---- 5. FMU state ---------------------------------------------------------------------------

def test_the_new_parameters_are_part_of_the_fmu_state(hd_model_description, unzipped):
    md = hd_model_description
    p = params(True)
    a = Cs(md, unzipped, p)
    f = a.fmu
    f.setReal([1, 2], [0.0, 0.2])
    f.doStep(0.0, 0.01)
    names = list(TERMS) + ["f", "f_damp", "f_fric", "lossPower", "energy"]
    before = get(a, *names)
    blob = f.serializeFMUstate(f.getFMUstate())
    # a fresh instance with the defaults (every term off) takes all of them from the blob
    b = Cs(md, unzipped)
    assert get(b, "f_fric", *TERMS) == [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01]
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    assert [x.hex() for x in get(b, *names)] == [x.hex() for x in before]
    want = reference(p, 0.0, 0.2)
    assert before[names.index("f")] == pytest.approx(float(want["f"]), rel=1e-12)
    assert before[names.index("f_fric")] == pytest.approx(float(want["f_fric"]), rel=1e-14)
    a.free()
    b.free()


# ---- 6. validation --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["c_ls_rebound", "c_ls_compression", "c_hs_rebound",
                                  "c_hs_compression", "F_friction"])
@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_negative_or_non_finite_terms_are_refused(new_slave, name, value):
    sl = new_slave().goto("InitializationMode")
    assert sl.set_real([VR[name]], [value]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and name in msg and "[0, inf)" in msg, msg


@pytest.mark.parametrize("value", [0.0, -0.01, math.inf])
def test_v_friction_must_be_positive(new_slave, value):
    sl = new_slave().goto("InitializationMode")
    assert sl.set_real([VR["v_friction"]], [value]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and "v_friction" in msg and "(0, inf)" in msg, msg


@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
def test_a_blow_off_slope_above_the_closed_valve_slope_is_refused(new_slave, split):
    """The bound, written out: (A_P or α)·(2c·v_o + c_ls/α) in rebound with the paper's damper
    and c_ls_rebound = 50 N·s/m."""
    p = dict(PAPER, a1_scale_rebound=1.0, a2_scale_rebound=1.0, reliefSetting=1,
             c_ls_rebound=50.0, c_ls_compression=0.0, c_hs_rebound=0.0, c_hs_compression=0.0,
             F_friction=0.0, v_friction=0.01, reliefSplit=split)
    x = direction(p, "rebound")
    x["limit"] = p["nu"] * p["k"] * p["X_i"] / x["alpha"]
    vo = float(max(r.real for r in np.roots([x["c"], x["b"], -x["limit"]])))
    bound = (p["A_P"] if split else x["alpha"]) * (2 * x["c"] * vo + x["b"])
    for chs, ok in [(0.999 * bound, True), (1.001 * bound, False)]:
        sl = new_slave().goto("InitializationMode")
        assert sl.set_boolean([116], [split]) == fc.OK
        assert sl.set_real([VR["c_ls_rebound"], VR["c_hs_rebound"]], [50.0, chs]) == fc.OK
        st = sl.exit_init()
        if ok:
            assert st == fc.OK, sl.messages()
            continue
        assert st == fc.ERROR
        msg = sl.messages(status=fc.ERROR)[-1]
        assert "fmi2ExitInitializationMode" in msg and f"c_hs_rebound = {chs!r}" in msg, msg
        got = float(msg.split("allowed c_hs_rebound in [0, ")[1].split("]")[0])
        assert got == pytest.approx(bound, rel=1e-9), msg


# ---- 7. off by default ----------------------------------------------------------------------

def test_the_terms_are_off_by_default(hd_model_description):
    md = {v.name: v for v in hd_model_description.modelVariables}
    for name, start, unit in [("c_ls_rebound", 0.0, "N.s/m"), ("c_ls_compression", 0.0, "N.s/m"),
                              ("c_hs_rebound", 0.0, "N.s/m"), ("c_hs_compression", 0.0, "N.s/m"),
                              ("F_friction", 0.0, "N"), ("v_friction", 0.01, "m/s")]:
        v = md[name]
        assert (v.causality, v.variability, v.type, float(v.start), v.unit) == \
            ("parameter", "fixed", "Real", start, unit), name
    v = md["f_fric"]
    assert (v.causality, v.valueReference, v.unit) == ("output", 21, "N")


# ==== end stops (docs/model.md D17) ==========================================================
#
# The reference, written out from the issue: δ = s_rel − s_rebound_stop > 0 adds
# f_stop = k_stop·δ + k3_stop·δ³, δ = −s_rel − s_bump_stop > 0 adds −(k_stop·δ + k3_stop·δ³);
# f_stop is part of f (and f_rod), not of lossPower.

STOPS = dict(stops=True, s_rebound_stop=0.07, s_bump_stop=0.05, k_stop=2.0e5, k3_stop=3.0e8)
VR.update(f_stop=22, stops=140, s_rebound_stop=141, s_bump_stop=142, k_stop=143, k3_stop=144)


def stop_reference(p, s):
    s = np.asarray(s, float)
    dr = s - p["s_rebound_stop"]
    db = -s - p["s_bump_stop"]
    k, k3 = p["k_stop"], p["k3_stop"]
    return np.where(dr > 0, k * dr + k3 * dr ** 3, np.where(db > 0, -(k * db + k3 * db ** 3), 0.0))


def stop_points():
    # free, on each contact, inside each stop; with velocities through both valves
    ss = [0.0, 0.03, 0.069, 0.07, 0.0701, 0.08, 0.1, 0.15, -0.049, -0.05, -0.0501, -0.06, -0.09, -0.2]
    vs = [0.002, -0.3, 0.05, -0.01, 0.7, -0.002, 0.2, -1.0, 0.0, 0.3, -0.05, 1.2, -0.7, 0.01]
    return list(zip(ss, vs))


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_stop_forces_on_both_sides_are_in_f_not_in_loss_power(hd_fmu_path, fmu3, fmi):
    p = params(True, **STOPS)
    points = stop_points()
    h = 1.0 / 64
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), start_time=0.0,
                            stop_time=len(points) * h, step_size=h, output_interval=h,
                            input=held_table(points, h), start_values=p,
                            output=["s_rel", "v_rel", "energy", "f_stop", *REALS])
    s, v = np.array([x for x, _ in points]), np.array([y for _, y in points])
    assert np.array_equal(res["s_rel"][1:], s)
    want = reference(p, s, v)
    f_stop = stop_reference(p, s)
    assert np.sum(f_stop > 0) == 4 and np.sum(f_stop < 0) == 4
    np.testing.assert_allclose(res["f_stop"][1:], f_stop, rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(res["f"][1:], want["f"] + f_stop, rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(res["f_rod"][1:], want["f_rod"] + f_stop, rtol=1e-11, atol=1e-9)
    # not in the dissipated power: lossPower and energy as without stops
    np.testing.assert_allclose(res["lossPower"][1:], want["lossPower"], rtol=1e-11,
                               atol=1e-12 * np.max(np.abs(want["lossPower"])))
    np.testing.assert_allclose(res["energy"][1:], np.cumsum(want["lossPower"]) * h, rtol=1e-12)
    for name in ("f_damp", "f_gas", "f_fric", "p12", "p32"):
        np.testing.assert_allclose(res[name][1:], want[name], rtol=1e-11,
                                   atol=1e-12 * np.max(np.abs(want[name])), err_msg=name)


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_me_stop_contacts_are_state_events_at_the_contact_times(hd_fmu_path, fmu3, fmi):
    """s_rel ramps from −0.15 m to +0.15 m over 1 s (v_rel = 0: no valve event): the solver
    stops where s_rel crosses −s_bump_stop (the bump contact ends) and s_rebound_stop (the
    rebound contact begins); between them f_stop is 0, beyond them the contact's formula (which
    a frozen contact without events would get wrong)."""
    p = params(True, **STOPS)
    s0, s1 = -0.15, 0.15
    table = np.array([(0.0, s0, 0.0), (1.0, s1, 0.0)],
                     dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), fmi_type="ModelExchange",
                            stop_time=1.0, output_interval=1e-2, solver="CVode",
                            relative_tolerance=1e-8, input=table, start_values=p,
                            output=["s_rel", "f_stop", "f", "f_gas", "f_damp"])
    tt = res["time"]
    grid = np.abs(tt * 100 - np.round(tt * 100)) < 1e-9
    events = sorted(set(np.round(tt[~grid], 15)))
    want = [(-p["s_bump_stop"] - s0) / (s1 - s0), (p["s_rebound_stop"] - s0) / (s1 - s0)]
    assert len(events) == 2, events
    for tg, tw in zip(events, want):
        assert abs(tg - tw) < 1e-12, (tg, tw)
    ref = stop_reference(p, res["s_rel"])
    ok = np.all([np.abs(tt - te) > 1e-9 for te in want], axis=0)
    assert np.sum(ref[ok] > 0) > 10 and np.sum(ref[ok] < 0) > 10
    np.testing.assert_allclose(res["f_stop"][ok], ref[ok], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(res["f"][ok], (res["f_gas"] + res["f_damp"] + ref)[ok],
                               rtol=1e-12, atol=1e-9)


def test_me_stop_indicators_and_event_updates(hd_model_description, hd_lib):
    """The indicators s_rel − s_rebound_stop and s_rel + s_bump_stop (the valves' two first);
    the contact changes only at event updates, and right after one no indicator is 0."""
    import fmu_ctypes_me as me
    p = params(True, **STOPS)
    m = me.Model(me.Library(hd_lib.path), hd_model_description.guid)
    names = {v.name: v.valueReference for v in hd_model_description.modelVariables}
    kinds = [{names[k]: x for k, x in p.items() if type(x) is ty} for ty in (float, int, bool)]
    m.goto_me("ContinuousTimeMode", reals=kinds[0], integers=kinds[1], booleans=kinds[2])

    def z():
        st, x = m.get_event_indicators(4)
        assert st == fc.OK
        return x[2:]

    def f_stop():
        return m.get_real([VR["f_stop"]])[1][0]

    sr, sb, k, k3 = p["s_rebound_stop"], p["s_bump_stop"], p["k_stop"], p["k3_stop"]
    for s in (0.01, 0.08):
        # continuous-time mode: the contact is frozen (free), f_stop stays 0 past the stop
        assert m.set_real([VR["s_rel"]], [s]) == fc.OK
        assert z() == [s - sr, s + sb]
        assert f_stop() == 0.0
    assert m.enter_event_mode() == fc.OK
    assert m.new_discrete_states()[0] == fc.OK
    d = 0.08 - sr
    assert f_stop() == pytest.approx(k * d + k3 * d ** 3, rel=1e-13)
    assert m.enter_continuous_time_mode() == fc.OK
    # in contact the branch extends: just inside the free range it pulls (no event yet)
    assert m.set_real([VR["s_rel"]], [0.069]) == fc.OK
    assert f_stop() == pytest.approx(-(k * 0.001 + k3 * 1e-9), rel=1e-9)
    # an event update exactly at the contact keeps the contact (hysteresis), indicators not 0
    for s, want in [(sr, 1), (-sb, -1)]:
        assert m.enter_event_mode() == fc.OK
        assert m.set_real([VR["s_rel"]], [s]) == fc.OK
        assert m.new_discrete_states()[0] == fc.OK
        zz = z()
        assert 0.0 not in zz, zz
        assert (zz[0] > 0) == (want == 1) and (zz[1] < 0) == (want == -1), (s, zz)
        assert f_stop() == 0.0
        assert m.enter_continuous_time_mode() == fc.OK
    m.free()


def test_stop_derivatives_match_central_differences(hd_model_description, unzipped):
    p = params(True, **STOPS)
    a = Cs(hd_model_description, unzipped, p)
    f = a.fmu
    outs = ["f", "f_stop", "f_rod", "f_gas", "lossPower"]
    vrs = [VR[n] for n in outs]
    for s, v in [(0.085, 0.1), (0.12, -0.4), (-0.07, 0.02), (-0.12, -0.9), (0.02, 0.3)]:
        f.setReal([1, 2], [s, v])
        d_s = f.getDirectionalDerivative(vrs, [1], [1.0])
        h = 1e-7
        f.setReal([1], [s + h])
        up = f.getReal(vrs)
        f.setReal([1], [s - h])
        dn = f.getReal(vrs)
        f.setReal([1], [s])
        for name, an, a_, b_ in zip(outs, d_s, up, dn):
            num = (a_ - b_) / (2 * h)
            assert abs(an - num) <= 1e-6 * max(abs(num), 1.0), (s, name, an, num)
        ds_stop = d_s[outs.index("f_stop")]
        dr, db = s - p["s_rebound_stop"], -s - p["s_bump_stop"]
        dd = dr if dr > 0 else db
        want = p["k_stop"] + 3 * p["k3_stop"] * dd ** 2 if max(dr, db) > 0 else 0.0
        assert ds_stop == pytest.approx(want, rel=1e-12, abs=1e-9), (s, ds_stop, want)
        assert f.getDirectionalDerivative([VR["f_stop"]], [2], [1.0]) == [0.0]
    a.free()


def test_the_stops_are_part_of_the_fmu_state(hd_model_description, unzipped):
    md = hd_model_description
    p = params(True, **STOPS)
    a = Cs(md, unzipped, p)
    f = a.fmu
    f.setReal([1, 2], [-0.08, 0.2])
    f.doStep(0.0, 0.01)
    names = ["s_rebound_stop", "s_bump_stop", "k_stop", "k3_stop", "f", "f_stop", "energy"]
    before = get(a, *names)
    assert f.getBoolean([VR["stops"]]) == [True]
    blob = f.serializeFMUstate(f.getFMUstate())
    b = Cs(md, unzipped)
    assert get(b, "f_stop") == [0.0] and b.fmu.getBoolean([VR["stops"]]) == [False]
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    assert b.fmu.getBoolean([VR["stops"]]) == [True]
    assert [x.hex() for x in get(b, *names)] == [x.hex() for x in before]
    assert before[names.index("f_stop")] == pytest.approx(float(stop_reference(p, -0.08)), rel=1e-13)
    a.free()
    b.free()


@pytest.mark.parametrize("name,value,allowed", [
    ("s_rebound_stop", 0.0, "(0, inf)"), ("s_rebound_stop", -0.1, "(0, inf)"),
    ("s_bump_stop", 0.0, "(0, inf)"), ("s_bump_stop", math.inf, "(0, inf)"),
    ("k_stop", -1.0, "[0, inf)"), ("k_stop", math.nan, "[0, inf)"),
    ("k3_stop", -1.0, "[0, inf)"), ("k3_stop", math.inf, "[0, inf)")])
def test_out_of_range_stop_parameters_are_refused(new_slave, name, value, allowed):
    sl = new_slave().goto("InitializationMode")
    assert sl.set_real([VR[name]], [value]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and name in msg and allowed in msg, msg


def test_an_overflowing_stop_force_is_refused_with_the_range(new_slave):
    sl = new_slave().goto("InitializationMode")
    assert sl.set_boolean([VR["stops"]], [True]) == fc.OK
    assert sl.set_real([VR["k3_stop"]], [1e300]) == fc.OK
    assert sl.exit_init() == fc.OK
    assert sl.set_real([1], [1e3]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and "s_rel = 1000" in msg and "end-stop force" in msg, msg
    assert "allowed range" in msg, msg


def test_the_stops_are_off_by_default(hd_model_description):
    md = {v.name: v for v in hd_model_description.modelVariables}
    for name, start, unit in [("s_rebound_stop", 0.1, "m"), ("s_bump_stop", 0.1, "m"),
                              ("k_stop", 1.0e5, "N/m"), ("k3_stop", 1.0e7, "N/m3")]:
        v = md[name]
        assert (v.causality, v.variability, v.type, float(v.start), v.unit) == \
            ("parameter", "fixed", "Real", start, unit), name
    v = md["stops"]
    assert (v.causality, v.variability, v.type, v.start) == ("parameter", "fixed", "Boolean", "false")
    v = md["f_stop"]
    assert (v.causality, v.valueReference, v.unit) == ("output", 22, "N")


# ==== the control input u_orifice (docs/model.md D18) =========================================
#
# The reference: the formulas above (reference(), direction()) with the piston orifice area
# a1·u, i.e. the parameter a1 multiplied by u and u = 1 (written out again, not the FMU's code).

VR.update(u_orifice=3)
U_OUTS = ["f", "f_damp", "p12", "p32", "beta", "lossPower", "f_rod"]     # depend on a1, so on u


def with_u(p, u):
    """The parameter set whose hardware orifice area is a1·u (the oracle's reading of u)."""
    return {**p, "a1": p["a1"] * u}


def held_table_u(points, h):
    rows = []
    for i, (s, v, u) in enumerate(points):
        rows += [(i * h, s, v, u), ((i + 1) * h, s, v, u)]
    return np.array(rows, dtype=[("time", float), ("s_rel", float), ("v_rel", float),
                                 ("u_orifice", float)])


def symmetric(split, terms, setting=2):
    p = params(split, a1_scale_rebound=1.0, a1_scale_compression=1.0, reliefSetting=setting)
    if not terms:
        p.update({k: 0.0 for k in TERMS if k != "v_friction"})
    return p


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("kind", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
@pytest.mark.parametrize("terms", [False, True], ids=["plain", "c_ls_c_hs"])
def test_u_half_is_a1_scales_of_one_half(hd_fmu_path, fmu3, fmi, kind, split, terms):
    """u_orifice = 0.5 (an input) and a1_scale_rebound = a1_scale_compression = 0.5 (parameters,
    u = 1) are the same piston orifice area a1·0.5: the same outputs, to the bit."""
    p = symmetric(split, terms)
    t = np.linspace(0, 1, 401)
    s = 0.02 * np.sin(2 * np.pi * 3 * t)
    v = 0.8 * np.sin(2 * np.pi * 4 * t) * np.exp(-2 * t)
    outs = ["valve", "energy", "f_gas", "p30", "f_fric", *U_OUTS]
    kw = dict(fmi_type=kind, stop_time=1.0, output_interval=2.5e-3, output=outs)
    if kind == "ModelExchange":
        kw.update(solver="CVode", relative_tolerance=1e-8)
    else:
        kw.update(step_size=2.5e-3)
    path = str(hd_fmu_path if fmi == "2.0" else fmu3)
    with_input = np.array(list(zip(t, s, v, np.full_like(t, 0.5))),
                          dtype=[("time", float), ("s_rel", float), ("v_rel", float), ("u_orifice", float)])
    a = fmpy.simulate_fmu(path, input=with_input, start_values=p, **kw)
    plain_input = np.array(list(zip(t, s, v)), dtype=[("time", float), ("s_rel", float), ("v_rel", float)])
    b = fmpy.simulate_fmu(path, input=plain_input,
                          start_values={**p, "a1_scale_rebound": 0.5, "a1_scale_compression": 0.5}, **kw)
    assert len(a) == len(b)
    assert np.sum(np.diff(a["valve"]) != 0) >= 4, "both valves open and close"
    for o in outs:
        x, y = np.asarray(a[o], float), np.asarray(b[o], float)
        assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), o
    # and u = 0.5 is not u = 1 (the input reaches the model)
    c = fmpy.simulate_fmu(path, input=plain_input, start_values=p, **kw)
    assert not np.allclose(np.asarray(a["f_damp"]), np.asarray(c["f_damp"]), rtol=0.1)


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
def test_cs_forces_with_u_changing_between_steps_match_the_formulas(hd_fmu_path, fmu3, fmi, split):
    """u_orifice changes at every communication point (asymmetric orifices, c_ls, c_hs and
    friction on): each step's outputs are the formulas with the area a1·a1_scale_d·u."""
    p = params(split)
    us = [0.3, 0.5, 0.8, 1.0, 1.3, 0.65]
    points = []
    for i, u in enumerate(us):
        for v in velocities(with_u(p, u)):
            points.append((0.01 * (-1) ** i * (1 + i % 3), v, u))
    h = 1.0 / 64
    res = fmpy.simulate_fmu(str(hd_fmu_path if fmi == "2.0" else fmu3), start_time=0.0,
                            stop_time=len(points) * h, step_size=h, output_interval=h,
                            input=held_table_u(points, h), start_values=p,
                            output=["u_orifice", "valve", "energy", *REALS])
    got_u = np.asarray(res["u_orifice"][1:])
    assert np.array_equal(got_u, [u for *_, u in points])
    loss = []
    for u in us:
        k = np.flatnonzero(got_u == u)
        s = np.array([points[i][0] for i in k])
        v = np.array([points[i][1] for i in k])
        want = reference(with_u(p, u), s, v)
        assert set(want["valve"]) == {-1, 0, 1}, u
        np.testing.assert_array_equal(res["valve"][1:][k], want["valve"])
        for name in REALS:
            np.testing.assert_allclose(res[name][1:][k], want[name], rtol=1e-11,
                                       atol=1e-12 * np.max(np.abs(want[name])), err_msg=f"{name}, u = {u}")
        loss.append((k, want["lossPower"]))
    lp = np.zeros(len(points))
    for k, x in loss:
        lp[k] = x
    np.testing.assert_allclose(res["energy"][1:], np.cumsum(lp) * h, rtol=1e-12)


@pytest.mark.parametrize("split", [False, True], ids=["eq11", "split"])
@pytest.mark.parametrize("setting", [1, 2, 3])
@pytest.mark.parametrize("terms", [False, True], ids=["plain", "c_ls_c_hs"])
def test_u_derivatives_match_central_differences(hd_model_description, unzipped, split, setting, terms):
    p = params(split, reliefSetting=setting)
    if not terms:
        p.update({k: 0.0 for k in TERMS if k != "v_friction"})
    a = Cs(hd_model_description, unzipped, p)
    f = a.fmu
    outs = ["f", "f_damp", "f_fric", "p12", "p32", "beta", "lossPower", "f_rod", "f_gas", "p30"]
    vrs = [VR[n] for n in outs]
    h = 1e-6
    for u in (0.4, 0.9, 1.2):
        for v in velocities(with_u(p, u)):
            f.setReal([1, 2, 3], [0.01, v, u])
            valve = f.getInteger([VR["valve"]])
            dd = f.getDirectionalDerivative(vrs, [3], [1.0])
            f.setReal([3], [u + h])
            up = f.getReal(vrs)
            assert f.getInteger([VR["valve"]]) == valve
            f.setReal([3], [u - h])
            dn = f.getReal(vrs)
            assert f.getInteger([VR["valve"]]) == valve
            for name, an, x, y in zip(outs, dd, up, dn):
                num = (x - y) / (2 * h)
                noise = 1e-12 * (abs(x) + abs(y)) / h
                assert abs(an - num) <= 1e-6 * abs(num) + noise, (u, v, name, an, num)
                if name in ("f_fric", "f_gas", "p30"):
                    assert an == 0.0
    a.free()


def test_me_indicators_follow_v_open_when_u_changes(hd_model_description, hd_lib):
    """Model Exchange, valve closed at u = 1 with v_rel below both opening velocities; u = 0.4
    moves them below |v_rel| (the indicators, ż − v_open,r and ż + v_open,c, change sign at once:
    a state event for the importer), the event update opens the valve, and the force is the
    formula with the area a1·u."""
    import fmu_ctypes_me as me
    p = params(True)
    m = me.Model(me.Library(hd_lib.path), hd_model_description.guid)
    names = {v.name: v.valueReference for v in hd_model_description.modelVariables}
    kinds = [{names[k]: x for k, x in p.items() if type(x) is ty} for ty in (float, int, bool)]
    m.goto_me("ContinuousTimeMode", reals=kinds[0], integers=kinds[1], booleans=kinds[2])
    for d, sg in (("rebound", 1.0), ("compression", -1.0)):
        vo1 = direction(p, d)["v_open"]
        vo_u = direction(with_u(p, 0.4), d)["v_open"]
        assert vo_u < 0.6 * vo1
        v = sg * 0.8 * vo1
        assert m.set_real([VR["u_orifice"], VR["v_rel"]], [1.0, v]) == fc.OK
        st, z = m.get_event_indicators(4)
        i = 0 if sg > 0 else 1
        assert z[i] == pytest.approx(v - sg * vo1, rel=1e-12)
        assert sg * z[i] < 0
        assert m.set_real([VR["u_orifice"]], [0.4]) == fc.OK
        st, z = m.get_event_indicators(4)
        assert st == fc.OK
        assert z[i] == pytest.approx(v - sg * vo_u, rel=1e-12)
        assert sg * z[i] > 0, "the indicator crossed: a state event"
        # until the event update the valve keeps its (closed) branch, at the new u
        want_closed = reference(with_u({**p, "c_hs_rebound": 1e12, "c_hs_compression": 1e12}, 0.4), 0.0, v)
        assert m.get_integer([VR["valve"]])[1] == [0]
        assert m.get_real([VR["f_damp"]])[1][0] == pytest.approx(float(want_closed["f_damp"]), rel=1e-12)
        assert m.enter_event_mode() == fc.OK
        assert m.new_discrete_states()[0] == fc.OK
        assert m.get_integer([VR["valve"]])[1] == [int(sg)]
        want = reference(with_u(p, 0.4), 0.0, v)
        assert m.get_real([VR["f_damp"]])[1][0] == pytest.approx(float(want["f_damp"]), rel=1e-12)
        # back to u = 1 in event mode: the valve closes at the next update
        assert m.set_real([VR["u_orifice"]], [1.0]) == fc.OK
        assert m.new_discrete_states()[0] == fc.OK
        assert m.get_integer([VR["valve"]])[1] == [0]
        assert m.enter_continuous_time_mode() == fc.OK
    m.free()


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_u_is_an_input_in_the_model_structure(hd_fmu_path, fmu3, fmi):
    md = fmpy.read_model_description(str(hd_fmu_path if fmi == "2.0" else fmu3))
    by = {v.name: v for v in md.modelVariables}
    u = by["u_orifice"]
    unit = u.unit if fmi == "2.0" else u.declaredType.unit      # FMI 3.0: a declared type "1"
    assert (u.causality, u.variability, u.valueReference, unit) == ("input", "continuous", 3, "1")
    assert float(u.start) == 1.0 and float(u.min) == 0.05 and float(u.max) == 2.0
    deps = {o.variable.name: {d.name for d in (o.dependencies or [])} for o in md.outputs}
    for name in ["f", "f_damp", "p12", "p32", "beta", "valve", "lossPower", "f_rod"]:
        assert "u_orifice" in deps[name], name
    for name in ["f_gas", "p30", "f_fric", "f_stop", "energy"]:
        assert "u_orifice" not in deps[name], name
    der = {o.variable.name: {d.name for d in (o.dependencies or [])} for o in md.derivatives}
    assert der == {"lossPower": {"v_rel", "u_orifice"}}
    if fmi == "3.0":
        z = {o.variable.name: {d.name for d in (o.dependencies or [])} for o in md.eventIndicators}
        assert z["z_reboundValve"] == z["z_compressionValve"] == {"v_rel", "u_orifice"}
        assert z["z_reboundStop"] == z["z_bumpStop"] == {"s_rel"}


def test_u_is_part_of_the_fmu_state(hd_model_description, unzipped):
    md = hd_model_description
    p = params(True)
    a = Cs(md, unzipped, p)
    f = a.fmu
    f.setReal([1, 2, 3], [0.0, 0.2, 0.6])
    f.doStep(0.0, 0.01)
    names = ["u_orifice", "f", "f_damp", "p12", "lossPower", "energy"]
    before = f.getReal([VR[n] for n in names])
    blob = f.serializeFMUstate(f.getFMUstate())
    b = Cs(md, unzipped, p)
    assert b.fmu.getReal([3]) == [1.0]
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    assert [x.hex() for x in b.fmu.getReal([VR[n] for n in names])] == [x.hex() for x in before]
    assert before[1] == pytest.approx(float(reference(with_u(p, 0.6), 0.0, 0.2)["f"]), rel=1e-12)
    a.free()
    b.free()


@pytest.mark.parametrize("value,text", [(0.0, "0"), (0.04, "0.04"), (-0.5, "-0.5"), (2.01, "2.01"),
                                        (10.0, "10"), (math.nan, "NaN"), (math.inf, "inf")])
@pytest.mark.parametrize("state", ["InitializationMode", "StepComplete"])
def test_an_out_of_range_u_is_refused(new_slave, value, text, state):
    sl = new_slave().goto(state)
    assert sl.set_real([VR["u_orifice"]], [value]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert msg == f"fmi2SetReal: input u_orifice = {text} is outside its allowed range [0.05, 2] (unit 1)", msg


def test_u_at_the_ends_of_its_range_is_accepted(new_slave):
    sl = new_slave().goto("StepComplete")
    for k, u in enumerate((0.05, 2.0)):
        assert sl.set_real([VR["u_orifice"], VR["v_rel"]], [u, 0.3]) == fc.OK, sl.messages()
        assert sl.do_step(k * 1e-3, 1e-3) == fc.OK, sl.messages()
        assert sl.get_real([VR["u_orifice"]])[1] == [u]


def test_derivatives_of_u_are_refused_and_zero_is_held(new_slave):
    sl = new_slave().goto("StepComplete")
    assert sl.set_real_input_derivatives([VR["u_orifice"]], [1], [0.0]) == fc.OK
    assert sl.set_real([VR["v_rel"]], [0.3]) == fc.OK
    f0 = sl.get_real([VR["f"]])[1]
    assert sl.do_step(0.0, 0.01) == fc.OK
    assert sl.get_real([VR["f"], VR["v_rel"]])[1] == [f0[0], 0.3], "held: not a derivative of v_rel"
    assert sl.set_real_input_derivatives([VR["u_orifice"]], [1], [0.5]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetRealInputDerivatives" in msg and "u_orifice" in msg and "0.5" in msg
    assert "allowed value 0" in msg, msg


def test_a_blow_off_slope_above_its_bound_at_the_new_u_is_an_input_error(new_slave):
    """The bound without c_ls in the split form, A_P·√(4·c·(p12)_o) with eq. (15), written out:
    at u = 1 a c_hs of 0.7 times it is allowed, at u = 2 (c/4, α larger) it exceeds the bound."""
    p = dict(PAPER, a1_scale_rebound=1.0, a1_scale_compression=1.0, a2_scale_rebound=1.0,
             a2_scale_compression=1.0, reliefSetting=1, c_ls_rebound=0.0)

    def bound(u):
        x = direction(with_u({**p, "c_hs_rebound": 0.0, "c_hs_compression": 0.0,
                              "c_ls_compression": 0.0}, u), "rebound")
        limit = p["nu"] * p["k"] * p["X_i"] / x["alpha"]
        return p["A_P"] * math.sqrt(4 * x["c"] * limit)

    chs = 0.7 * bound(1.0)
    assert bound(2.0) < chs < bound(1.0)
    sl = new_slave().goto("InitializationMode")
    assert sl.set_real([VR["c_hs_rebound"]], [chs]) == fc.OK
    assert sl.exit_init() == fc.OK
    assert sl.set_real([VR["u_orifice"]], [2.0]) == fc.ERROR
    msg = sl.messages(status=fc.ERROR)[-1]
    assert "fmi2SetReal" in msg and "input u_orifice = 2.0" in msg and "c_hs_rebound" in msg, msg
    got = float(msg.split("closed-valve force at the valve opening")[1].split(": ")[1].split(" N*s/m")[0])
    assert got == pytest.approx(bound(2.0), rel=1e-9), msg
    # the allowed values: [0.05, u*] with bound(u*) = c_hs
    hi = float(msg.split("allowed range of u_orifice for these parameters: [0.05, ")[1].split("]")[0])
    assert bound(hi) == pytest.approx(chs, rel=1e-9), (hi, msg)
    assert sl.get_real([VR["u_orifice"]])[1] == [1.0], "nothing changed"
