"""The full car's KPIs, roads and parameters against references that share no code and no data
with the rig (tests/python/independent_ride.py: the car's parameters typed from docs/vehicle.md,
the ISO 8608 road generated from the standard's formula, W_k from ISO 2631-1 Annex A, every KPI
from its definition, the seat acceleration from the reference's own body motion).

* every KPI on every corner of a full car and a half car with a different damper per corner
  (one lifts its wheel off), through the sweep path (``vehicle_study.run_point``: corner
  parameters, road from its spec, the KPIs' default window), against the same KPIs computed
  from an independent integration of the car (fullcar_reference: own equations, own damper
  formulas, scipy DOP853). Measured (2026-12-24): every KPI within 1.6e-7 relative (states
  within 1.6e-6 of their range); bound 2e-6;
* the rig's signals (accelerations, seat acceleration column, travel, tyre loads, lossPower);
* the rig's ISO 8608 tracks equal the formula's for every class and left/right option;
* W_k: the rig's analog gain and digital filter against the weighting written again here;
* the car's default parameters and the numbers docs/vehicle.md derives from them;
* the trade-off chart's numbers quoted in docs/vehicle.md.
"""
import math

import numpy as np
import pytest

import independent_ride as IR
from quartercar import kpi, roads
from quartercar.vehicle import FullCar
from quartercar.vehicle_study import VehicleCase, corner_dampers, make_road, paper_tradeoff_cases, run_case, run_point

T_END = 3.0
KPI_REL = 2e-6  # measured 1.6e-7

# one damper per corner: eq. (11) as printed (the wheel lifts off), split relief, conventional n = 4, 6
FULL = dict(
    case=VehicleCase("mixed", damper=(("n", 2),),
                     corners=(("FL", (("relief", True), ("nu", 1.0), ("reliefSplit", False))),
                              ("FR", (("relief", True), ("nu", 1.5))),
                              ("RL", (("relief", False), ("n", 4))), ("RR", (("relief", False), ("n", 6))))),
    specs=[dict(relief=True, nu=1.0, reliefSplit=False), dict(relief=True, nu=1.5),
           dict(relief=False, n=4), dict(relief=False, n=6)],
    road=dict(kind="iso", **{"class": "C"}, seed=7, lr="independent", length=100.0), lr="independent",
    road_class="C", seed=7, length=100.0, speed=20.0, half=False, options={"rtol": 1e-9, "atol_rel": 1e-9})
HALF = dict(
    case=VehicleCase("mixed_half", damper=(("relief", True), ("nu", 1.0), ("reliefSplit", False)),
                     corners=(("rear", (("relief", False), ("n", 4))),), vehicle=(("half", True),)),
    specs=[dict(relief=True, nu=1.0, reliefSplit=False), dict(relief=False, n=4)],
    road=dict(kind="iso", **{"class": "D"}, seed=4, lr="identical", length=80.0), lr="identical",
    road_class="D", seed=4, length=80.0, speed=20.0, half=True, options={"rtol": 1e-10, "atol_rel": 1e-10})


def _reference(sc):
    cs = IR.corners(IR.CAR, sc["half"])
    dampers = [dict(IR.PAPER_DAMPER, k=c[6], m=c[7], **sp) for c, sp in zip(cs, sc["specs"])]
    left, right = IR.iso8608_tracks(sc["road_class"], sc["length"], sc["seed"], sc["lr"])
    return IR.reference_run(IR.CAR, dampers, left, right, sc["speed"], T_END, half=sc["half"])


@pytest.fixture(scope="module", params=["fullcar", "halfcar"])
def runs(request, hd_fmu_path):
    sc = FULL if request.param == "fullcar" else HALF
    fmu = str(hd_fmu_path)
    r = run_case(sc["case"], sc["road"], sc["speed"], T_END, fmu, sc["options"])
    row = run_point(sc["case"], sc["road"], sc["speed"], T_END, fmu, sc["options"])
    t, Y, sig = _reference(sc)
    return sc, r, row, t, Y, sig


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(np.max(np.abs(b)), 1e-300))


def test_states_and_signals_match_the_reference(runs):
    sc, r, _, t, Y, sig = runs
    assert np.array_equal(r.t, t)
    assert r.corner_names == tuple(c[0] for c in IR.corners(IR.CAR, sc["half"]))
    errs = {k: _rel(r.y[:, k], Y[:, k]) for k in range(Y.shape[1])}
    assert max(errs.values()) < 1e-5, errs  # measured 1.6e-6
    nb = 2 if sc["half"] else 3
    for k in range(nb):
        assert _rel(r.acc[:, k], sig["acc"][:, k]) < 1e-5, k
    assert _rel(r.s_rel, sig["s"]) < 1e-5 and _rel(r.v_rel, sig["v"]) < 1e-5
    assert _rel(r.f_tyre, sig["f_tyre"]) < 1e-5
    assert _rel(r.loss_power, sig["f_damp"] * sig["v"]) < 1e-5
    assert r.f_static.tolist() == pytest.approx([c[5] for c in IR.corners(IR.CAR, sc["half"])], rel=1e-14)
    # the seat acceleration of the CSV columns, from the reference's own body motion
    a = sig["acc"]
    seat = a[:, 0] - IR.CAR["seat_x"] * a[:, 1] + (0.0 if sc["half"] else IR.CAR["seat_y"] * a[:, 2])
    assert _rel(r.columns()["a_z_seat"], seat) < 1e-5
    # the front-left (full car) / front (half car) wheel lifts off: lift-off is part of what is compared
    assert (sig["f_tyre"][:, 0] == -IR.corners(IR.CAR, sc["half"])[0][5]).any()


def test_every_kpi_on_every_corner_with_the_default_window(runs):
    """run_point (the sweep's KPI row, kpi.compute's default window) against the KPIs computed
    from their definitions on the reference's own signals."""
    sc, r, row, t, _, sig = runs
    ref = IR.kpis(t, sig, IR.CAR, sc["speed"], half=sc["half"])
    names = [c[0] for c in IR.corners(IR.CAR, sc["half"])]
    assert ref["t_start"] == pytest.approx((2.7 + 5.0) / sc["speed"] + 1.0, rel=1e-15)
    kpi_keys = set(kpi.compute(r))
    assert kpi_keys == set(ref), kpi_keys ^ set(ref)
    assert {f"tyre_load_rms_rel_{c}" for c in names} <= kpi_keys
    bad = {}
    n_win = int(np.count_nonzero(t >= ref["t_start"] - 1e-12))
    for key, want in ref.items():
        got = row[key]
        if key.startswith("lift_off_frac"):
            ok = abs(got - want) <= 2.0 / n_win  # a sample at a lift-off instant may flip
        else:
            ok = abs(got - want) <= KPI_REL * abs(want) + 1e-12
        if not ok:
            bad[key] = (got, want)
    assert not bad, bad
    assert ref[f"lift_off_frac_{names[0]}"] > 0.05
    if not sc["half"]:
        assert ref["roll_acc_rms"] > 0.5
    # the per-corner values differ (so a value of another corner is not mistaken for this one's)
    assert len({round(ref[f"tyre_load_rms_rel_{c}"], 6) for c in names}) == len(names)


def test_every_kpi_with_a_given_window(runs):
    sc, r, _, t, _, sig = runs
    got = kpi.compute(r, t_start=1.7, t_end=2.6)
    ref = IR.kpis(t, sig, IR.CAR, sc["speed"], half=sc["half"], t_start=1.7, t_end=2.6)
    n_win = int(np.count_nonzero((t >= 1.7 - 1e-12) & (t <= 2.6 + 1e-12)))
    for key, want in ref.items():
        tol = 2.0 / n_win if key.startswith("lift_off_frac") else KPI_REL * abs(want) + 1e-12
        assert abs(got[key] - want) <= tol, (key, got[key], want)


# --------------------------------------------------------------------------- roads
def _same_tracks(rig, mine, s, what):
    for a, b in zip(rig, mine):
        want = b.z(s)
        scale = math.sqrt(float(np.mean(want[s > 5] ** 2)))
        assert np.max(np.abs(a.z(s) - want)) < 1e-9 * scale, what
        zs = np.array([a.zs(x)[0] for x in s])
        assert np.max(np.abs(zs - want)) < 1e-5 * scale, what


@pytest.mark.parametrize("road_class", list(IR.ISO8608_GD0))
def test_iso8608_tracks_equal_the_formula(road_class):
    """Every class: the rig's tracks (array and integrator paths), and the road a sweep builds
    from its spec, equal the road generated here from ISO 8608's Gd(n0) for that class."""
    s = np.linspace(-1.0, 120.0, 400)
    mine = IR.iso8608_tracks(road_class, 120.0, 11, "independent")
    _same_tracks(roads.iso8608_tracks(road_class, 120.0, 11), mine, s, road_class)
    r = make_road({"kind": "iso", "class": road_class, "length": 120.0, "seed": 11})
    _same_tracks((r.left, r.right), mine, s, road_class)
    n = np.array([0.02, 0.1, 1.0, 2.5])
    assert roads.iso8608_psd(n, road_class) == pytest.approx(IR.ISO8608_GD0[road_class] * (n / 0.1) ** -2.0,
                                                             rel=1e-14)


@pytest.mark.parametrize("lr", ["identical", 0.6, -0.3])
def test_iso8608_left_right_options_equal_the_formula(lr):
    s = np.linspace(-1.0, 120.0, 400)
    mine = IR.iso8608_tracks("C", 120.0, 4, lr)
    rig = roads.iso8608_tracks("C", 120.0, 4, lr)
    _same_tracks(rig, mine, s, lr)
    r = make_road({"kind": "iso", "class": "C", "length": 120.0, "seed": 4, "lr": lr})
    _same_tracks((r.left, r.right), mine, s, lr)


# --------------------------------------------------------------------------- W_k
# ISO 2631-1:1997 Table 3, W_k x 1000 (a few bands, typed again for the reference's own check)
WK_ISO = {0.5: 418, 1.0: 482, 2.0: 531, 4.0: 967, 6.3: 1054, 10.0: 988, 16.0: 768, 31.5: 405, 80.0: 132}


def test_the_reference_weighting_is_iso_2631():
    f = np.array(list(WK_ISO))
    assert np.max(np.abs(IR.wk_analog_gain(f) / (np.array(list(WK_ISO.values())) / 1000) - 1)) < 0.005


def test_wk_of_the_rig_equals_the_reference():
    f = np.logspace(-1, 2.6, 200)
    assert np.max(np.abs(kpi.wk_gain(f) / IR.wk_analog_gain(f) - 1)) < 1e-12
    rng = np.random.default_rng(3)
    for fs in (500.0, 1000.0, 2000.0):
        x = np.cumsum(rng.standard_normal(int(6 * fs))) * 0.01 + rng.standard_normal(int(6 * fs))
        a, b = kpi.weighted(x, fs), IR.wk_weighted(x, fs)
        assert np.max(np.abs(a - b)) < 1e-9 * np.max(np.abs(b)), fs


def test_rms():
    x = np.array([3.0, -4.0, 0.0, 0.0])
    assert kpi.rms(x) == pytest.approx(2.5, rel=1e-15) == IR.rms(x)


# --------------------------------------------------------------------------- the car
def test_the_cars_default_parameters_are_docs_vehicle_md():
    car = FullCar()
    for k, v in IR.CAR.items():
        assert getattr(car, k) == v, k
    half = FullCar(half=True)
    for c, ref in ((car, IR.corners(IR.CAR)), (half, IR.corners(IR.CAR, half=True))):
        assert [x.name for x in c.corners] == [r[0] for r in ref]
        for x, (name, px, py, side, delay, f_stat, k, m) in zip(c.corners, ref):
            assert (x.x, x.y, x.side, x.delay_s) == pytest.approx((px, py, side, delay), abs=1e-15), name
            assert (x.k_s, x.m_c) == pytest.approx((k, m), rel=1e-15), name
        assert c.static_loads().tolist() == pytest.approx([r[5] for r in ref], rel=1e-15)


def test_the_numbers_docs_vehicle_md_derives_from_the_parameters():
    """The derivations of docs/vehicle.md's parameter table, from the typed parameters."""
    p = IR.CAR
    L = p["a"] + p["b"]
    assert L == pytest.approx(2.70) and p["b"] / L == pytest.approx(0.556, abs=5e-4)  # 55.6 % on the front
    assert p["I_y"] / (p["m_s"] * p["a"] * p["b"]) == pytest.approx(1.0, abs=5e-3)  # dynamic index
    r_gyr = math.sqrt(p["I_x"] / p["m_s"])
    assert r_gyr == pytest.approx(0.6, abs=0.05) and r_gyr / p["track_f"] == pytest.approx(0.39, abs=0.005)
    (_, *_f, m_f), (_, *_r, m_r) = IR.corners(p)[0], IR.corners(p)[2]
    assert (m_f, m_r) == pytest.approx((389, 311), abs=0.5)
    ride = [math.sqrt(k * kt / (k + kt) / m) / (2 * math.pi) for k, kt, m in
            ((p["k_sf"], p["k_tf"], m_f), (p["k_sr"], p["k_tr"], m_r))]
    assert ride == pytest.approx([1.20, 1.39], abs=0.005)
    hop = [math.sqrt((k + kt) / mu) / (2 * math.pi) for k, kt, mu in
           ((p["k_sf"], p["k_tf"], p["m_uf"]), (p["k_sr"], p["k_tr"], p["m_ur"]))]
    assert hop == pytest.approx([11.3, 12.0], abs=0.05)
    d = IR.PAPER_DAMPER
    c12 = d["rho"] / (2 * d["n"] ** 2 * d["Cd1"] ** 2) * (d["A_P"] / d["a1"]) ** 2
    lam = (d["Cd1"] / d["Cd2"]) ** 2 * (d["n"] * d["a1"] / d["a2"]) ** 2 * (d["A_R"] / d["A_P"]) ** 2
    assert (d["A_P"] + lam * d["A_R"]) * c12 == pytest.approx(3.3e5, abs=0.05e5)  # n = 2: 3.3e5 v|v| N
    assert (p["k_sf"] * d["X_i"], p["k_sr"] * d["X_i"]) == pytest.approx((46, 50), abs=0.5)  # nu k X_i


def test_each_corner_gets_its_spring_and_sprung_mass_in_eq_15(hd_fmu_path):
    """The damper of each corner gets k = the corner's spring rate, m = its sprung mass, and the
    paper's damper otherwise (docs/vehicle.md "Dampers"); what reaches the FMU, read back."""
    for half in (False, True):
        case = VehicleCase("c", damper=(("nu", 1.2),), vehicle=(("half", half),))
        ds = corner_dampers(str(hd_fmu_path), case.corner_params())
        for d, c in zip(ds, IR.corners(IR.CAR, half)):
            names = list(IR.PAPER_DAMPER)
            vals = {}
            for nm in names:
                v = d.vars[nm]
                vals[nm] = (d.fmu.getReal([v.valueReference])[0] if v.type == "Real" else
                            d.fmu.getInteger([v.valueReference])[0] if v.type == "Integer" else
                            d.fmu.getBoolean([v.valueReference])[0])
            want = dict(IR.PAPER_DAMPER, k=c[6], m=c[7], nu=1.2)
            assert set(vals) == set(want)
            for nm, v in want.items():
                assert vals[nm] == pytest.approx(v, rel=1e-15) if isinstance(v, float) else vals[nm] == v, (c[0], nm)


# --------------------------------------------------------------------------- docs/vehicle.md's trade-off
def _within(x, printed, digits):
    """x rounds to the printed value (half a unit of its last digit, a 1e-4 margin)."""
    return abs(x - printed) <= 0.5 * 10.0 ** -digits * (1 + 1e-4) + 1e-12


def test_the_paper_damper_numbers_of_docs_vehicle_md(hd_fmu_path):
    """docs/vehicle.md "The paper's own dampers on this car": class C, seed 1, 20 m/s, 5 s: conventional
    a_wz 1.55 -> 0.93 m/s^2 and tyre-load ratio 0.42 -> 0.24 from n = 2 to 8; eq. (11) as printed:
    tyre-load ratio 0.89-1.15, wheels off the ground 25-43 % of the time, travel RMS 36-47 mm;
    split form: a_wz 0.60-0.61 m/s^2, tyre-load ratio 0.24-0.25."""
    road = {"kind": "iso", "class": "C", "seed": 1, "lr": "independent", "length": 300.0}
    opts = {"rtol": 1e-5, "atol_rel": 1e-5, "kinks": False, "h_max": 4e-3}
    rows = {c.name: run_point(c, road, 20.0, 5.0, str(hd_fmu_path), opts) for c in paper_tradeoff_cases()}
    assert len(rows) == 22
    assert _within(rows["paper_conv_n2"]["a_wz"], 1.55, 2) and _within(rows["paper_conv_n8"]["a_wz"], 0.93, 2)
    assert _within(rows["paper_conv_n2"]["tyre_load_rms_rel_max"], 0.42, 2)
    assert _within(rows["paper_conv_n8"]["tyre_load_rms_rel_max"], 0.24, 2)
    paper = [r for k, r in rows.items() if k.endswith("_eq11")]
    split = [r for k, r in rows.items() if k.endswith("_split")]
    assert len(paper) == len(split) == 9

    def span(rs, key, scale=1.0):
        v = [r[key] * scale for r in rs]
        return min(v), max(v)
    lo, hi = span(paper, "tyre_load_rms_rel_max")
    assert _within(lo, 0.89, 2) and _within(hi, 1.15, 2)
    lo, hi = span(paper, "lift_off_frac_max", 100)
    assert _within(lo, 25, 0) and _within(hi, 43, 0)
    lo, hi = span(paper, "travel_rms_max", 1000)
    assert _within(lo, 36, 0) and _within(hi, 47, 0)
    lo, hi = span(split, "a_wz")
    assert _within(lo, 0.60, 2) and _within(hi, 0.61, 2)
    lo, hi = span(split, "tyre_load_rms_rel_max")
    assert _within(lo, 0.24, 2) and _within(hi, 0.25, 2)


def test_iso2631_vdv_crest_factor_and_mtvv_on_known_signals():
    """On a weighted signal given directly: a 2 Hz sine of amplitude A over 10 s has
    VDV = A (3T/8)^(1/4), crest factor sqrt(2), MTVV = A/sqrt(2); a 1 s burst of amplitude 5A added
    at the end raises the MTVV to the burst's own RMS and the crest factor to its peak over the RMS."""
    fs, T, A = 1000.0, 10.0, 0.7
    t = np.arange(int(T * fs)) / fs
    a = A * np.sin(2 * np.pi * 2.0 * t)
    got = kpi.iso2631_peaks(a, fs)
    assert got["vdv_z"] == pytest.approx(A * (3 * T / 8) ** 0.25, rel=1e-9)
    assert got["crest_factor_z"] == pytest.approx(math.sqrt(2), rel=1e-6)
    assert got["mtvv_z"] == pytest.approx(A / math.sqrt(2), rel=1e-9)
    burst = np.concatenate([a, 5 * A * np.sin(2 * np.pi * 2.0 * t[:1000])])
    g2 = kpi.iso2631_peaks(burst, fs)
    total_rms = math.sqrt((T * A ** 2 / 2 + 25 * A ** 2 / 2) / (T + 1))
    assert g2["mtvv_z"] == pytest.approx(5 * A / math.sqrt(2), rel=1e-9)
    assert g2["crest_factor_z"] == pytest.approx(5 * A / total_rms, rel=1e-6)
