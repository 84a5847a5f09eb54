"""Full/half car, ISO 8608 roads and ride KPIs.

* the FMU-coupled full and half car against the independent reference (tests/python/
  fullcar_reference.py: own equations, own damper formulas from the paper, scipy DOP853), with
  the car's parameters typed from docs/vehicle.md and the road generated from ISO 8608's formula
  (independent_ride.py), not taken from the rig;
* the half car equals the full car on identical left/right tracks;
* the random road's PSD against the ISO 8608 formula; reproducibility from the seed; the
  left/right correlation;
* the W_k filter against ISO 2631-1's tabulated weighting factors; KPI definitions on signals with
  known answers.
"""
import math

import numpy as np
import pytest
from scipy import signal

import fullcar_reference as R
import independent_ride as IR
from quartercar import kpi, roads
from quartercar.fmu_master import FmuDamper
from quartercar.fmu_params import FmuParams
from quartercar.vehicle import FullCar
from quartercar.vehicle_master import simulate

PAPER = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6, a2=3.1416e-6, gamma=1.4,
             V0=1.9e-4, p0=13.7e5, X_i=1.86e-3)
# one different damper per corner: relief (paper form), relief split form (errata 7), two conventional
SPECS = [dict(n=2, relief=True, nu=1.0, reliefSplit=False), dict(n=2, relief=True, nu=1.5, reliefSplit=True),
         dict(n=4, relief=False), dict(n=6, relief=False)]


@pytest.fixture(scope="module")
def fmu(hd_fmu_path):
    return str(hd_fmu_path)


def _setup(fmu, car, specs):
    """The FMUs get each corner's k, m from the rig's car; the reference its own (docs/vehicle.md)."""
    ds, ref = [], []
    mine = IR.corners(IR.CAR, car.half)
    for c, own, sp in zip(car.corners, mine, specs):
        ds.append(FmuDamper(fmu, FmuParams.make(**dict(PAPER, k=c.k_s, m=c.m_c, **sp)), instance_name=f"veh_{c.name}"))
        ref.append(dict(PAPER, k=own[6], m=own[7], **sp))
    return ds, ref


def _close(ds):
    for d in ds:
        d.close()


def _rel_err(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


def _half_bump(h, s0):
    def f(s):
        u = s - s0
        return (math.sqrt(h * h - u * u), 0.0) if abs(u) < h else (0.0, 0.0)
    return f


# measured: bump 4.3e-6 (wheel hop), 9e-7 (body); ISO road 5e-8 (rtol 1e-9)
@pytest.mark.parametrize("half", [False, True], ids=["fullcar", "halfcar"])
def test_bump_against_reference(fmu, half):
    car = FullCar(k_arb_f=8000.0, k_arb_r=3000.0, half=half)
    ds, ref = _setup(fmu, car, SPECS if not half else [SPECS[0], SPECS[2]])
    try:
        road = roads.event_road("bump", side="left", h=0.05, s0=1.0)
        r = simulate(car, road, 5.0, ds, t_end=1.2, rtol=1e-9, atol_rel=1e-9, dt_out=1e-3)
    finally:
        _close(ds)
    rc = R.Car(dict(IR.CAR, k_arb_f=8000.0, k_arb_r=3000.0), half=half)  # the car typed from docs/vehicle.md
    Y = R.ReferenceRun(rc, ref, [_half_bump(0.05, 1.0), lambda s: (0.0, 0.0)], 5.0, (0.95, 1.05)).run(1.2, r.t)
    errs = {nm: _rel_err(r.y[:, k], Y[:, k]) for k, nm in enumerate(car.dof_names)}
    assert max(errs.values()) < 2e-5, errs
    # the wheel lifts off the ground behind the bump (lift-off is part of what is compared)
    assert (r.f_static[0] + r.f_tyre[:, 0]).min() == pytest.approx(0.0, abs=1e-9)


def test_iso_road_against_reference(fmu):
    car = FullCar(k_arb_f=8000.0)
    ds, ref = _setup(fmu, car, SPECS)
    road = roads.iso8608_road("B", 100.0, seed=3, lr=0.5)
    try:
        r = simulate(car, road, 15.0, ds, t_end=1.0, rtol=1e-9, atol_rel=1e-9, dt_out=1e-3)
    finally:
        _close(ds)

    # the reference generates the road itself from ISO 8608's formula (independent_ride), and
    # takes the car's parameters from docs/vehicle.md
    left, right = IR.iso8608_tracks("B", 100.0, 3, 0.5)
    rc = R.Car(dict(IR.CAR, k_arb_f=8000.0))
    Y = R.ReferenceRun(rc, ref, [left, right], 15.0, (0.0, 5.0)).run(1.0, r.t)
    errs = {nm: _rel_err(r.y[:, k], Y[:, k]) for k, nm in enumerate(car.dof_names)}
    assert max(errs.values()) < 5e-7, errs


def test_halfcar_is_fullcar_on_identical_tracks(fmu):
    full, half = FullCar(), FullCar(half=True)
    spec = [dict(n=2, relief=True, nu=1.0)] * 4
    dsf, _ = _setup(fmu, full, spec)
    dsh, _ = _setup(fmu, half, spec[:2])
    road = roads.iso8608_road("C", 100.0, seed=5, lr="identical")
    try:
        rf = simulate(full, road, 20.0, dsf, t_end=1.0, rtol=1e-8, atol_rel=1e-8)
        rh = simulate(half, road, 20.0, dsh, t_end=1.0, rtol=1e-8, atol_rel=1e-8)
    finally:
        _close(dsf + dsh)
    assert np.abs(rf.y[:, 2]).max() < 1e-12  # no roll
    assert _rel_err(rf.y[:, 0], rh.y[:, 0]) < 1e-5
    assert _rel_err(rf.y[:, 1], rh.y[:, 1]) < 1e-5
    assert _rel_err(rf.y[:, 3], rh.y[:, 2]) < 1e-5  # FL wheel = front wheel
    assert _rel_err(rf.y[:, 5], rh.y[:, 3]) < 1e-5  # RL wheel = rear wheel


def test_wheelbase_delay(fmu):
    """A ramp on the left track reaches the rear-left wheel a wheelbase later; the right stays flat."""
    car = FullCar()
    road = roads.event_road("ramp", side="left", height=0.02, length=0.5, s0=1.0)
    from quartercar.vehicle import WheelInputs
    wi = WheelInputs(car, road, 10.0)
    t = np.array([0.125, 0.125 + car.wheelbase / 10.0])
    z, _ = wi.at(t)
    assert z[0].tolist() == pytest.approx([0.01, 0.0, 0.0, 0.0])  # FL half way up at t = 1.25 m / V
    assert z[1].tolist() == pytest.approx([0.02, 0.0, 0.01, 0.0])


# --------------------------------------------------------------------------- roads
@pytest.mark.parametrize("cls", ["A", "C", "E"])
def test_iso8608_psd_matches_formula(cls):
    """Welch PSD of a 4 km profile (the integrator's sampled path) vs Gd(n) = Gd(n0) (n/n0)^-2 with
    the class's Gd(n0) written out here, in octave bands 0.04-2.56 cycles/m. The estimate scatters
    with the random phases: worst band over seeds 11-18 4.4 % (seed 11: 1.8 %)."""
    gd0 = {"A": 16e-6, "C": 256e-6, "E": 4096e-6}[cls]
    L, ds = 4000.0, 0.05
    left, right = roads.iso8608_tracks(cls, length=L, seed=11, fade=0.0)
    s = np.arange(0, L, ds)
    for tr in (left, right):
        z = np.array([tr.zs(x)[0] for x in s])
        n, P = signal.welch(z, fs=1 / ds, nperseg=int(400 / ds))
        for lo in (0.04, 0.08, 0.16, 0.32, 0.64, 1.28):
            m = (n >= lo) & (n < 2 * lo)
            formula = gd0 * (n[m] / 0.1) ** -2.0
            assert np.mean(P[m]) == pytest.approx(np.mean(formula), rel=0.05), (cls, lo)
        # variance = integral of Gd over the generated band 0.011-2.83 cycles/m (measured 4e-4)
        assert np.var(z) == pytest.approx(gd0 * 0.01 * (1 / 0.011 - 1 / 2.83), rel=0.005)
    # in time at speed V: G(f) = Gd(f/V)/V
    V = 20.0
    f, Pt = signal.welch(z, fs=V / ds, nperseg=int(400 / ds))
    m = (f >= 1.6) & (f < 3.2)
    assert np.mean(Pt[m]) == pytest.approx(np.mean(gd0 * (f[m] / V / 0.1) ** -2.0 / V), rel=0.05)


def test_iso8608_reproducible_and_lr_correlation():
    a1, b1 = roads.iso8608_tracks("C", 500, seed=4, lr=0.6, fade=0.0)
    a2, b2 = roads.iso8608_tracks("C", 500, seed=4, lr=0.6, fade=0.0)
    s = np.linspace(0, 500, 20001)[:-1]

    def z(tr):
        return np.array([tr.zs(x)[0] for x in s])
    assert np.array_equal(z(a1), z(a2)) and np.array_equal(z(b1), z(b2))
    assert not np.allclose(z(a1), z(roads.iso8608_tracks("C", 500, seed=5, fade=0.0)[0]))
    assert np.corrcoef(z(a1), z(b1))[0, 1] == pytest.approx(0.6, abs=0.01)
    ai, bi = roads.iso8608_tracks("C", 500, seed=4, lr="independent", fade=0.0)
    assert abs(np.corrcoef(z(ai), z(bi))[0, 1]) < 0.15
    same = roads.iso8608_tracks("C", 500, seed=4, lr="identical")
    assert same[0] is same[1]
    with pytest.raises(ValueError, match="class must be one of A, B, C, D, E, F, G, H"):
        roads.iso8608_tracks("Z")


def test_road_table_interpolation_exact():
    """The integrator's scalar road path (table + Hermite) equals the harmonic sum."""
    left, _ = roads.iso8608_tracks("D", 300, seed=2)
    s = np.random.default_rng(1).uniform(-1, 600, 3000)
    z, dz = left.z_dz(s)
    zs = np.array([left.zs(x) for x in s])
    assert np.abs(zs[:, 0] - z).max() < 1e-6 * left.scale
    assert np.abs(zs[:, 1] - dz).max() < 1e-4 * np.abs(dz).max()


def test_road_events_shapes():
    b = roads.HalfRoundBump(h=0.1524, s0=0.2524)
    assert float(b.z(0.2524)) == pytest.approx(0.1524) and float(b.z(0.05)) == 0.0
    p = roads.Pothole(depth=0.05, length=0.6, s0=5.0)
    assert float(p.z(5.3)) == pytest.approx(-0.05) and float(p.z(4.9)) == 0.0 and float(p.z(5.7)) == 0.0
    r = roads.Ramp(height=0.05, length=1.0, s0=5.0)
    assert [float(r.z(x)) for x in (4.0, 5.5, 9.0)] == pytest.approx([0.0, 0.025, 0.05])
    assert float(r.dz(5.5)) == pytest.approx(0.05)


def test_road_csv_named_columns(tmp_path):
    p = tmp_path / "road.csv"
    p.write_text("s,z_left,z_right\n0,0,0\n10,0.01,-0.01\n20,0,0\n")
    road = roads.road_from_csv(str(p))
    assert float(road.left.z(5.0)) == pytest.approx(0.005) and float(road.right.z(5.0)) == pytest.approx(-0.005)
    q = tmp_path / "time.csv"
    q.write_text("t,x_i\n0,0\n1,0.02\n")
    rt = roads.road_from_csv(str(q), speed=10.0)
    assert float(rt.left.z(5.0)) == pytest.approx(0.01)
    with pytest.raises(roads.RoadCsvError, match="speed"):
        roads.road_from_csv(str(q))
    bad = tmp_path / "bad.csv"
    bad.write_text("time,height\n0,0\n1,0.01\n")
    with pytest.raises(roads.RoadCsvError, match=r"found columns \['time', 'height'\].*'t'.*'x_i'.*'s'.*'z'"):
        roads.read_road_csv(str(bad))


# --------------------------------------------------------------------------- KPIs
# ISO 2631-1:1997 Table 3, principal weighting W_k (factor x 1000) at the nominal one-third-octave
# band centre frequencies 0.1-400 Hz
WK_TABLE = {0.1: 31.2, 0.125: 48.6, 0.16: 79.0, 0.2: 121, 0.25: 182, 0.315: 263, 0.4: 352, 0.5: 418, 0.63: 459,
            0.8: 477, 1.0: 482, 1.25: 484, 1.6: 494, 2.0: 531, 2.5: 631, 3.15: 804, 4.0: 967, 5.0: 1039,
            6.3: 1054, 8.0: 1036, 10.0: 988, 12.5: 902, 16.0: 768, 20.0: 636, 25.0: 513, 31.5: 405,
            40.0: 314, 50.0: 246, 63.0: 186, 80.0: 132, 100.0: 88.7, 125.0: 54.0, 160.0: 28.5, 200.0: 15.2,
            250.0: 7.90, 315.0: 3.98, 400.0: 1.95}


def test_wk_filter_matches_iso2631_table():
    f = np.array(list(WK_TABLE))
    w = np.array(list(WK_TABLE.values())) / 1000.0
    g = kpi.wk_gain(f)
    # table values have 3 significant digits (rounding up to 0.5 %); measured max 0.28 % (80 Hz)
    assert np.max(np.abs(g / w - 1)) < 0.005, dict(zip(f, g / w - 1))


@pytest.mark.parametrize("f", [0.5, 1.0, 4.0, 8.0, 16.0, 31.5])
def test_wk_digital_filter_on_sines(f):
    fs = 1000.0
    t = np.arange(0, 30, 1 / fs)
    y = kpi.weighted(np.sin(2 * np.pi * f * t), fs)
    gain = math.sqrt(2) * kpi.rms(y[int(15 * fs):])
    # bilinear transform prewarped at 5 Hz: measured 2e-4 at 12.5 Hz, 3.3e-3 at 31.5 Hz
    assert gain == pytest.approx(WK_TABLE[f] / 1000.0, rel=0.008)


def test_kpis_on_known_signals():
    """compute() on a synthetic result: sine body acceleration, a tyre load with known RMS and lift-off."""
    from types import SimpleNamespace
    car = FullCar()
    fs = 1000.0
    t = np.arange(0, 20, 1 / fs)
    nq = 7
    acc = np.zeros((len(t), nq))
    acc[:, 0] = 2.0 * np.sin(2 * np.pi * 4.0 * t)  # heave: 2 m/s^2 at 4 Hz
    acc[:, 1] = 0.5 * np.sin(2 * np.pi * 1.0 * t)
    acc[:, 2] = 0.3 * np.sin(2 * np.pi * 2.0 * t)
    fst = car.static_loads()
    ft = np.zeros((len(t), 4))
    ft[:, 0] = np.where(np.sin(2 * np.pi * 1.0 * t) > 0.5, -fst[0], 0.1 * fst[0])  # lift-off 1/3 of the time
    s = np.zeros((len(t), 4))
    s[:, 1] = 0.01 * np.sin(2 * np.pi * 1.5 * t)
    lp = np.zeros((len(t), 4))
    lp[:, 2] = 10.0
    res = SimpleNamespace(car=car, t=t, speed=20.0, acc=acc, f_tyre=ft, f_static=fst, s_rel=s, loss_power=lp,
                          corner_names=car.corner_names,
                          body_acc=lambda x, y: acc[:, 0] - x * acc[:, 1] + y * acc[:, 2])
    k = kpi.compute(res, t_start=5.0, t_end=t[-1])
    assert k["a_z_cg_rms"] == pytest.approx(2.0 / math.sqrt(2), rel=1e-3)
    assert k["pitch_acc_rms"] == pytest.approx(0.5 / math.sqrt(2), rel=1e-3)
    assert k["roll_acc_rms"] == pytest.approx(0.3 / math.sqrt(2), rel=1e-3)
    seat = acc[:, 0] - car.seat_x * acc[:, 1] + car.seat_y * acc[:, 2]
    assert k["a_z_rms"] == pytest.approx(kpi.rms(seat[t >= 5.0]), rel=1e-9)
    # W_k: three sines, weighted by the table's factors (4 Hz 0.967, 1 Hz 0.482, 2 Hz 0.531)
    aw = math.sqrt((2.0 * 0.967) ** 2 + (car.seat_x * 0.5 * 0.482) ** 2 + (car.seat_y * 0.3 * 0.531) ** 2) / math.sqrt(2)
    assert k["a_wz"] == pytest.approx(aw, rel=0.01)
    lift = np.sin(2 * np.pi * t[t >= 5.0]) > 0.5
    assert k["lift_off_frac_FL"] == pytest.approx(lift.mean(), abs=1e-9)
    assert k["lift_off_frac_FL"] == pytest.approx(1 / 3, abs=0.01)
    expected = math.sqrt(lift.mean() * 1.0 + (1 - lift.mean()) * 0.01)
    assert k["tyre_load_rms_rel_FL"] == pytest.approx(expected, rel=1e-6)
    assert k["travel_rms_FR"] == pytest.approx(0.01 / math.sqrt(2), rel=1e-3)
    assert k["travel_peak_FR"] == pytest.approx(0.01, rel=1e-4)
    assert k["damper_energy_RL"] == pytest.approx(10.0 * (t[-1] - 5.0), rel=1e-9)
