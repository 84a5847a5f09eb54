"""Semi-active control (quartercar.control, issue 21 item 5): the law, the FMU's u_orifice, the wiring.

The references here are written from docs/model.md ("Control input u_orifice", D18) and the
vehicle's coordinates (rig/quartercar/vehicle.py's docstring: body point velocity z' - x theta' +
y phi'; states: 7 positions then 7 velocities, body z, theta, phi then the wheels FL, FR, RL, RR),
with the car presets' values typed in by hand: the expected u is found by bisection on the
closed-valve force, not with the controller's closed form.
"""
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from quartercar.control import Control, Controller
from quartercar.fmu_master import FmuDamper, PythonDamper
from quartercar.fmu_params import FmuParams

ROOT = pathlib.Path(__file__).resolve().parents[2]

# presets/car_front.ssv and car_rear.ssv (relief off: the conventional car damper), typed in
COMMON = dict(rho=850.0, Cd1=0.7, Cd2=0.7, A_P=0.00080425, A_R=0.00031416, a2=2.12e-05, gamma=1.4, V0=0.00012,
              p0=500000.0, n=2, relief=False, reliefSplit=True, nu=1.0, X_i=0.0272, reliefSetting=3,
              a1_scale_rebound=1.0, a2_scale_rebound=1.0, a2_scale_compression=1.22, c_hs_rebound=0.0,
              c_hs_compression=0.0)
FRONT = dict(COMMON, a1=4.39e-06, k=25000.0, m=400.0, a1_scale_compression=1.41, c_ls_rebound=5000.0,
             c_ls_compression=2000.0, F_relief_rebound=750.0, F_relief_compression=230.0)
REAR = dict(COMMON, a1=5.07e-06, k=22000.0, m=330.0, a1_scale_compression=1.47, c_ls_rebound=4000.0,
            c_ls_compression=1500.0, F_relief_rebound=700.0, F_relief_compression=210.0)
CORNERS = ("FL", "FR", "RL", "RR")
CORNER_PARAMS = (FRONT, FRONT, REAR, REAR)
# the default FullCar's corner positions (a = 1.2, b = 1.5, tracks 1.55 m): x forward, y left
CORNER_XY = ((1.2, 0.775), (1.2, -0.775), (-1.5, 0.775), (-1.5, -0.775))


def ref_damping_force(par, v, u):
    """Closed-valve f_damp of docs/model.md D18 / D16 at v_rel = v and u_orifice = u."""
    d = "rebound" if v > 0 else "compression"
    a1 = par["a1"] * par[f"a1_scale_{d}"] * u
    a2 = par["a2"] * par[f"a2_scale_{d}"]
    c = par["rho"] / (2 * par["n"] ** 2 * par["Cd1"] ** 2) * (par["A_P"] / a1) ** 2
    lam = (par["Cd1"] / par["Cd2"]) ** 2 * (par["n"] * a1 / a2) ** 2 * (par["A_R"] / par["A_P"]) ** 2
    alpha = par["A_P"] + lam * par["A_R"]
    return alpha * c * v * abs(v) + par[f"c_ls_{d}"] * v


def ref_gas_force(par, s):
    V = par["V0"] + par["A_R"] * s
    return par["A_R"] * par["p0"] * (1 - (par["V0"] / V) ** par["gamma"])


def ref_u(par, v_body, v_wheel, c_sky, c_ground, u_min, u_max):
    """The u the law must choose: the wanted force c_sky v_body - c_ground v_wheel where the damper can
    give it (same sign as v_rel), found by bisection on the decreasing force(u); u_max otherwise."""
    want = c_sky * v_body - c_ground * v_wheel
    v = v_body - v_wheel
    if want * v <= 0:
        return u_max, "soft"
    target = abs(want)
    if abs(ref_damping_force(par, v, u_max)) >= target:
        return u_max, "soft"
    if abs(ref_damping_force(par, v, u_min)) <= target:
        return u_min, "hard"
    lo, hi = math.log(u_min), math.log(u_max)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if abs(ref_damping_force(par, v, math.exp(mid))) > target:
            lo = mid
        else:
            hi = mid
    return math.exp(0.5 * (lo + hi)), "between"


LAWS = {"skyhook": (9000.0, 0.0), "groundhook": (0.0, 7000.0), "hybrid": (9000.0, 7000.0)}


@pytest.mark.parametrize("law", sorted(LAWS))
def test_law_against_an_independent_computation_every_corner_both_signs(law):
    c_sky, c_ground = LAWS[law]
    ctl = Control(law, sky_gain=c_sky if law != "groundhook" else 0.0,
                  ground_gain=c_ground if law != "skyhook" else 0.0, u_min=0.2, u_max=1.8)
    params = [FmuParams.make(**p) for p in CORNER_PARAMS]
    con = Controller(ctl, params)
    rng = np.random.default_rng(5)
    seen = {c: set() for c in CORNERS}
    for _ in range(2000):
        vb = rng.uniform(-0.6, 0.6, 4) * rng.choice([1.0, 0.05], 4)
        vw = rng.uniform(-0.8, 0.8, 4) * rng.choice([1.0, 0.05], 4)
        got = con.u(list(vb), list(vw))
        for j, c in enumerate(CORNERS):
            want, kind = ref_u(CORNER_PARAMS[j], vb[j], vw[j], c_sky, c_ground, 0.2, 1.8)
            assert got[j] == pytest.approx(want, rel=1e-9), (c, vb[j], vw[j])
            seen[c].add((kind, np.sign(vb[j] - vw[j]), np.sign(vb[j] if law != "groundhook" else -vw[j])))
    for c in CORNERS:  # every outcome with both signs of v_rel occurred at every corner
        for kind in ("soft", "between", "hard"):
            for sv in (1.0, -1.0):
                assert any(k == kind and s == sv for k, s, _ in seen[c]), (c, kind, sv, seen[c])


def test_passive_law_and_bad_limits():
    import pickle
    from quartercar.vehicle_study import VehicleCase
    assert not Control("passive").active
    case = VehicleCase("x", (("n", 2),), control=Control("skyhook", sky_gain=2000.0))
    assert pickle.loads(pickle.dumps(case)) == case and hash(case) == hash(pickle.loads(pickle.dumps(case)))
    with pytest.raises(ValueError, match="u_min"):
        Control("skyhook", u_min=1.5, u_max=1.0)
    with pytest.raises(ValueError, match="law"):
        Control("sky")


@pytest.fixture(scope="module")
def fmu(hd_fmu_path):
    return str(hd_fmu_path)


@pytest.mark.parametrize("which", ["front", "rear"])
def test_fmu_takes_u_orifice_and_its_force_follows_d18(fmu, which):
    par = FRONT if which == "front" else REAR
    d = FmuDamper(fmu, FmuParams.make(**par), instance_name=f"u_{which}")
    try:
        for u in (0.05, 0.3, 1.0, 1.37, 2.0):
            d.set_u(u)
            assert d.fmu.getReal([3]) == [u]
            for v in (0.4, 0.05, -0.05, -0.4):
                assert d.force(0.0, v) == pytest.approx(ref_damping_force(par, v, u), rel=1e-10)
        with pytest.raises(RuntimeError, match=r"u_orifice = 0\.01.*\[0\.05, 2\]"):
            d.set_u(0.01)
        d.configure(d.md and FmuParams.make(**par))  # a refusal leaves the instance to fmi2Reset
        assert d.fmu.getReal([3]) == [1.0]
    finally:
        d.close()


def test_python_damper_takes_u_orifice():
    from quartercar.damper_ref import DamperParams
    par = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6, a2=3.1416e-6, n=2,
               a1_scale_rebound=1.0, a1_scale_compression=1.0, a2_scale_rebound=1.0, a2_scale_compression=1.0,
               c_ls_rebound=0.0, c_ls_compression=0.0)
    d = PythonDamper(DamperParams(relief=False))
    for u in (0.5, 2.0):
        d.set_u(u)
        assert d.force(0.0, 0.1) == pytest.approx(ref_damping_force(par, 0.1, u), rel=1e-12)
        assert d.make_reader(("f_damp",))  # reader exists
    with pytest.raises(RuntimeError, match="outside"):
        d.set_u(3.0)


def _sim(fmu, ctl, params=CORNER_PARAMS, t_end=1.5, kinks=False):
    from quartercar.vehicle import FullCar
    from quartercar.vehicle_master import VehicleCoSimulation
    from quartercar.vehicle_study import corner_dampers, make_road
    ds = corner_dampers(fmu, [FmuParams.make(**p) for p in params])
    road = make_road({"kind": "iso", "class": "C", "seed": 3, "lr": "independent", "length": 300}, 20.0)
    sim = VehicleCoSimulation(FullCar(), road, 20.0, ds, rtol=1e-5, atol_rel=1e-5, kinks=kinks, control=ctl)
    sim.advance(t_end)
    return sim, ds


def test_master_ticks_measure_the_right_corner_and_set_u_on_every_fmu(fmu):
    """At every tick (1 ms, on which the steps end) each corner's u is the law's for that corner's
    measured body and wheel velocities (computed here from the state); the FMU holds the last one."""
    ctl = Control("hybrid", sky_gain=3000.0, ground_gain=1500.0, u_min=0.25, u_max=2.0, period=1e-3)
    sim, ds = _sim(fmu, ctl)
    ts = np.array(sim.ts)
    ys = np.array(sim.ys)
    ut = np.array(sim.u_t)
    ul = np.array(sim.u_log)
    assert len(ut) == 1501 and np.allclose(ut, np.arange(1501) * 1e-3, atol=1e-12, rtol=0)
    idx = np.searchsorted(ts, ut - 1e-13)
    assert np.allclose(ts[idx], ut, atol=1e-12, rtol=0)  # the steps end on the ticks
    kinds = {c: set() for c in CORNERS}
    for k, i in enumerate(idx):
        y = ys[i]
        for j, c in enumerate(CORNERS):
            x, yy = CORNER_XY[j]
            vb = y[7] - x * y[8] + yy * y[9]
            vw = y[10 + j]
            want, kind = ref_u(CORNER_PARAMS[j], vb, vw, 3000.0, 1500.0, 0.25, 2.0)
            assert ul[k, j] == pytest.approx(want, rel=1e-9), (c, ut[k])
            kinds[c].add(kind)
    for j, c in enumerate(CORNERS):
        assert kinds[c] == {"soft", "between", "hard"}, (c, kinds[c])
        assert ds[j].fmu.getReal([3]) == [ul[-1, j]]


def test_output_forces_follow_the_u_in_force_every_corner(fmu):
    from quartercar.vehicle import FullCar
    from quartercar.vehicle_master import simulate
    from quartercar.vehicle_study import corner_dampers, make_road
    ctl = Control("skyhook", sky_gain=4000.0, u_min=0.3, u_max=2.0)
    ds = corner_dampers(fmu, [FmuParams.make(**p) for p in CORNER_PARAMS])
    road = make_road({"kind": "iso", "class": "C", "seed": 3, "lr": "independent", "length": 300}, 20.0)
    r = simulate(FullCar(), road, 20.0, ds, 1.5, rtol=1e-5, atol_rel=1e-5, kinks=False, control=ctl)
    assert r.u is not None and r.u.shape == (len(r.t), 4)
    for j, c in enumerate(CORNERS):
        u = r.u[:, j]
        assert u.min() == 0.3 and u.max() == 2.0 and np.mean((u > 0.3) & (u < 2.0)) > 0.02, c
        want = [ref_gas_force(CORNER_PARAMS[j], s) + ref_damping_force(CORNER_PARAMS[j], v, uu)
                for s, v, uu in zip(r.s_rel[:, j], r.v_rel[:, j], u)]
        assert np.allclose(r.f[:, j], want, rtol=1e-9, atol=1e-6), c
        assert f"{c}:u_orifice" in r.columns()


def test_kinks_move_with_u(fmu):
    """With the relief valves on, a tick recomputes each corner's valve opening velocities:
    k(u) v^2 + c_ls v = F_relief (reliefSetting 3) per direction."""
    params = [dict(p, relief=True) for p in CORNER_PARAMS]
    ctl = Control("skyhook", sky_gain=4000.0, u_min=0.3, u_max=2.0)
    sim, _ = _sim(fmu, ctl, params=params, t_end=0.3, kinks=True)
    for j, c in enumerate(CORNERS):
        u = sim.u_log[-1][j]
        par = params[j]
        want = []
        for d, sg in (("compression", -1.0), ("rebound", 1.0)):
            k2 = ref_damping_force(dict(par, **{f"c_ls_{d}": 0.0}), sg, u) * sg  # k(u) at |v| = 1
            cls, F = par[f"c_ls_{d}"], par[f"F_relief_{d}"]
            want.append(sg * (-cls + math.sqrt(cls * cls + 4 * k2 * F)) / (2 * k2))
        got = sim._kinks[j]
        assert got[1] == 0.0 and got[0] == pytest.approx(want[0], rel=1e-9) and got[2] == pytest.approx(want[1], rel=1e-9), c


def run_cli(args, timeout=300):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "rig"))
    env.pop("QUARTERCAR_TRACEBACK", None)
    return subprocess.run([sys.executable, "-m", "quartercar"] + [str(a) for a in args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


CAR = ["--case", "conv:n=2", "--preset", "front=car_front,rear=car_rear", "--set", "front.relief=false",
       "--set", "rear.relief=false"]


def test_passive_control_is_bit_for_bit_no_control(fmu, tmp_path):
    outs = []
    for extra in ([], ["--control", "passive"]):
        tag = "p" if extra else "n"
        p = run_cli(["fullcar", "--fmu", fmu, *CAR, "--time", "2", "--no-progress", "--out", tmp_path / f"{tag}.csv",
                     "--kpi-out", tmp_path / f"{tag}_kpi.csv", *extra])
        assert p.returncode == 0, p.stderr[-2000:]
        outs.append(((tmp_path / f"{tag}.csv").read_bytes(), (tmp_path / f"{tag}_kpi.csv").read_text()))
    assert outs[0][0] == outs[1][0]
    drop = lambda t: [ln.rsplit(",", 1)[0] for ln in t.splitlines()]  # noqa: E731 - the wall time differs
    assert drop(outs[0][1]) == drop(outs[1][1])
    # and skyhook does change the run (the comparison can fail)
    p = run_cli(["fullcar", "--fmu", fmu, *CAR, "--time", "2", "--no-progress", "--out", tmp_path / "s.csv",
                 "--control", "skyhook"])
    assert p.returncode == 0, p.stderr[-2000:]
    assert (tmp_path / "s.csv").read_bytes() != outs[0][0]
    header = next(ln for ln in (tmp_path / "s.csv").read_text().splitlines() if not ln.startswith("#"))
    assert "FL:u_orifice" in header


# the bad values of the control options (--control, --sky-gain, --ground-gain, --u-min, --u-max,
# --control-period on fullcar and kpi) are in tests/python/test_cli_input.py's table (CONTROL)


# --------------------------------------------------------------------------- the study of docs/vehicle.md
RUNS_CSV = ROOT / "docs" / "semiactive_runs.csv"
STUDY_DAMPERS = ("conventional", "modified", "skyhook", "skyhook_orifice", "hybrid_orifice", "skyhook_modified")
#: the table's columns: (CSV KPI, scale to the printed unit)
TABLE_KPIS = (("a_wz", 1.0), ("vdv_z", 1.0), ("tyre_load_rms_max", 1.0), ("travel_rms_max", 1000.0))


def _runs():
    import csv
    with open(RUNS_CSV) as fh:
        return list(csv.DictReader(fh))


def _groups():
    g = {}
    for r in _runs():
        g.setdefault((r["road_class"], float(r["speed"]), r["damper"]), []).append(r)
    return g


def _mean_std(rows, key, scale=1.0):
    x = np.array([float(r[key]) * scale for r in rows])
    return float(x.mean()), float(x.std(ddof=1))


def _study_section():
    text = (ROOT / "docs" / "vehicle.md").read_text()
    start = text.index("### Semi-active against the modified damper")
    end = text.find("\n## ", start)
    return text[start:end]


def _printed(cell):
    """'0.741 ± 0.012' -> (0.741, 0.012, 3 digits)."""
    m, s = [x.strip() for x in cell.split("±")]
    digits = len(m.split(".")[1]) if "." in m else 0
    return float(m), float(s), digits


def _rounds_to(x, printed, digits):
    return abs(x - printed) <= 0.5 * 10.0 ** -digits * (1 + 1e-6) + 1e-12


def test_the_study_csv_is_complete():
    g = _groups()
    assert set(g) == {(c, v, d) for c in ("C", "D") for v in (10.0, 20.0, 30.0) for d in STUDY_DAMPERS}
    for k, rows in g.items():
        assert sorted(int(r["seed"]) for r in rows) == [1, 2, 3] and {float(r["time"]) for r in rows} == {20.0}, k


def test_docs_vehicle_md_semiactive_table_is_the_study_csv():
    g = _groups()
    rows = [ln for ln in _study_section().splitlines() if ln.startswith("| C |") or ln.startswith("| D |")]
    assert len(rows) == len(g) == 36
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        key = (cells[0], float(cells[1]), cells[2])
        for (kpi, scale), cell in zip(TABLE_KPIS, cells[3:]):
            m, s, dig = _printed(cell)
            mean, std = _mean_std(g[key], kpi, scale)
            assert _rounds_to(mean, m, dig) and _rounds_to(std, s, dig), (key, kpi, mean, std, cell)


def _reduction(g, damper, kpi, against="conventional"):
    """Mean over the six road/speed points of the relative change of the seed-mean KPI [%]."""
    out = []
    for c in ("C", "D"):
        for v in (10.0, 20.0, 30.0):
            out.append(100 * (_mean_std(g[(c, v, damper)], kpi)[0] / _mean_std(g[(c, v, against)], kpi)[0] - 1))
    return float(np.mean(out))


def test_a_row_of_the_study_csv_recomputes(fmu, tmp_path):
    """Class C, seed 1, 20 m/s, every damper of the study, through the same kpi command lines (the
    road as long as the study's: 30 m/s x 20 s + 50 m)."""
    import csv
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import semiactive_study as S
    finally:
        sys.path.pop(0)
    g = _groups()
    assert [d[0] for d in S.DAMPERS] == list(STUDY_DAMPERS)
    for name, dargs, _ in S.DAMPERS:
        out = tmp_path / f"{name}.csv"
        p = run_cli([*S.kpi_args(dargs, "C", 1, speeds="20", out=out), "--fmu", fmu, "--road-length", "650",
                     "--workers", "1"], timeout=600)
        assert p.returncode == 0, p.stderr[-2000:]
        with open(out) as fh:  # the provenance lines and the units row start with '#'
            (row,) = list(csv.DictReader(ln for ln in fh if not ln.startswith("#")))
        (want,) = [r for r in g[("C", 20.0, name)] if r["seed"] == "1"]
        for k in S.KPIS:
            assert float(row[k]) == pytest.approx(float(want[k]), rel=1e-6), (name, k)


def test_the_sample_period_numbers_of_docs_vehicle_md(fmu, tmp_path):
    """docs/vehicle.md: skyhook_orifice, class C, seed 1, 20 m/s: a_wz at 0.5 ms and after every step
    (the 1 ms value is the study CSV's)."""
    import csv
    import re
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import semiactive_study as S
    finally:
        sys.path.pop(0)
    text = _study_section()
    m = re.search(r"a_wz ([0-9.]+) m/s² at 1 ms, ([0-9.]+) at 0\.5 ms and ([0-9.]+) sampled after every", text)
    assert m, "the sample-period sentence"
    (one_ms,) = [r for r in _groups()[("C", 20.0, "skyhook_orifice")] if r["seed"] == "1"]
    got = [float(one_ms["a_wz"])]
    dargs = dict((n, d) for n, d, _ in S.DAMPERS)["skyhook_orifice"]
    for per in ("0.0005", "0"):
        out = tmp_path / f"p{per}.csv"
        p = run_cli([*S.kpi_args(dargs, "C", 1, speeds="20", out=out), "--fmu", fmu, "--road-length", "650",
                     "--workers", "1", "--control-period", per], timeout=600)
        assert p.returncode == 0, p.stderr[-2000:]
        with open(out) as fh:  # the provenance lines and the units row start with '#'
            got.append(float(list(csv.DictReader(ln for ln in fh if not ln.startswith("#")))[0]["a_wz"]))
    for x, printed in zip(got, m.groups()):
        assert _rounds_to(x, float(printed), len(printed.split(".")[1])), (got, m.groups())


SUMMARY_KPIS = ("a_wz", "vdv_z", "tyre_load_rms_max", "travel_rms_max")


def test_docs_vehicle_md_semiactive_summary_is_the_study_csv():
    """The summary table (mean change against the conventional damper over the six road/speed
    points, in %), the modified damper's share of the bleed-less skyhook's a_wz reduction, the
    seed-to-seed spread and the wall times, all from docs/semiactive_runs.csv."""
    import re
    g = _groups()
    text = _study_section()
    flat = " ".join(text.split())
    rows = [ln for ln in text.splitlines()
            if re.match(r"\| (modified|skyhook|skyhook_orifice|hybrid_orifice|skyhook_modified) \| [+−-]", ln)]
    assert len(rows) == 5
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        for kpi, cell in zip(SUMMARY_KPIS, cells[1:]):
            printed = float(cell.replace("−", "-").replace("%", "").strip())
            assert _rounds_to(_reduction(g, cells[0], kpi), printed, 0), (cells[0], kpi, cell)
    m = re.search(r"gets ([0-9.]+) % of the bleed-less skyhook's a_wz reduction", flat)
    assert m, "the share sentence"
    share = 100 * _reduction(g, "modified", "a_wz") / _reduction(g, "skyhook_orifice", "a_wz")
    assert _rounds_to(share, float(m.group(1)), 0), share
    m = re.search(r"seed-to-seed standard deviation of a_wz is ([0-9.]+) % of the mean on average, at most ([0-9.]+) %",
                  flat)
    assert m, "the spread sentence"
    rel = [100 * s / mu for mu, s in (_mean_std(rows_, "a_wz") for rows_ in g.values())]
    assert _rounds_to(float(np.mean(rel)), float(m.group(1)), 1) and _rounds_to(max(rel), float(m.group(2)), 1), rel
    m = re.search(r"wall time per 20 s run: ([0-9.]+) s \(conventional\), ([0-9.]+) s \(modified\), ([0-9.]+) s "
                  r"\(skyhook\), ([0-9.]+) s \(skyhook_orifice\), ([0-9.]+) s \(hybrid_orifice\), ([0-9.]+) s "
                  r"\(skyhook_modified\)", flat)
    assert m, "the wall-time sentence"
    for d, printed in zip(STUDY_DAMPERS, m.groups()):
        w = np.mean([float(r["wall_s"]) for k, rs in g.items() if k[2] == d for r in rs])
        assert _rounds_to(w, float(printed), len(printed.split(".")[1])), (d, w, printed)
    walls = {d: np.mean([float(r["wall_s"]) for k, rs in g.items() if k[2] == d for r in rs]) for d in STUDY_DAMPERS}
    m = re.search(r"The controlled runs take ([0-9.]+)–([0-9.]+) times longer", flat)
    assert m, "the controlled runs' wall-time ratio"
    ratios = [walls[d] / walls[b] for d in ("skyhook", "skyhook_orifice", "hybrid_orifice", "skyhook_modified")
              for b in ("conventional", "modified")]
    assert _rounds_to(min(ratios), float(m.group(1)), 1) and _rounds_to(max(ratios), float(m.group(2)), 1), ratios
    # the bullets repeat the summary table's changes
    for pat, keys in ((r"gains little\*\* \(a_wz −(\d+) %\)", [("skyhook", "a_wz")]),
                      (r"does much better \(a_wz −(\d+) %, VDV −(\d+) %\) at the cost of (\d+) % more suspension travel",
                       [("modified", "a_wz"), ("modified", "vdv_z"), ("modified", "travel_rms_max")]),
                      (r"most comfortable \(a_wz −(\d+) %\), at the price of the tyre load \(\+(\d+) %",
                       [("skyhook_orifice", "a_wz"), ("skyhook_orifice", "tyre_load_rms_max")]),
                      (r"keeps most of the comfort \(−(\d+) %\) with \+(\d+) % tyre load",
                       [("hybrid_orifice", "a_wz"), ("hybrid_orifice", "tyre_load_rms_max")]),
                      (r"like the conventional damper's \(\+(\d+) %\)", [("modified", "tyre_load_rms_max")]),
                      (r"adds nothing to comfort\*\* \(a_wz −(\d+) % against the modified damper's −(\d+) %",
                       [("skyhook_modified", "a_wz"), ("modified", "a_wz")]),
                      (r"travel \(\+(\d+) % against \+(\d+) %\)",
                       [("skyhook_modified", "travel_rms_max"), ("modified", "travel_rms_max")])):
        m = re.search(pat, flat)
        assert m, pat
        for (d, kpi), printed in zip(keys, m.groups()):
            assert _rounds_to(abs(_reduction(g, d, kpi)), float(printed), 0), (d, kpi, printed)
    # skyhook on the modified damper: its a_wz within a few per cent of the modified damper's (seed means)
    m = re.search(r"within ([0-9.]+) % of the modified damper's at every road and speed point", flat)
    assert m, "skyhook_modified against modified"
    worst = max(abs(100 * (_mean_std(g[(c, v, "skyhook_modified")], "a_wz")[0]
                           / _mean_std(g[(c, v, "modified")], "a_wz")[0] - 1))
                for c in ("C", "D") for v in (10.0, 20.0, 30.0))
    assert _rounds_to(worst, float(m.group(1)), 1), worst
    m = re.search(r"lower at only (\d+) of the 18 seed points", flat)
    assert m, "skyhook_modified's seed points"
    seeds = [r for r in _runs() if r["damper"] == "modified"]
    aw = {(r["road_class"], r["speed"], r["seed"], r["damper"]): float(r["a_wz"]) for r in _runs()}
    lower = sum(aw[(r["road_class"], r["speed"], r["seed"], "skyhook_modified")] < float(r["a_wz"]) for r in seeds)
    assert len(seeds) == 18 and lower == int(m.group(1)), lower
    # the ranking for every seed, and the closest pairs on the same road
    order = ("skyhook_orifice", "hybrid_orifice", "modified", "skyhook", "conventional")
    a = {(r["road_class"], float(r["speed"]), r["seed"], r["damper"]): float(r["a_wz"]) for r in _runs()}
    points = {k[:3] for k in a}
    assert len(points) == 18 and "18 of 18" in flat
    for pt in points:
        vals = [a[pt + (d,)] for d in order]
        assert vals == sorted(vals), pt
    m = re.search(r"hybrid_orifice against skyhook_orifice, differs by at least ([0-9.]+) %, skyhook against "
                  r"conventional by at least ([0-9.]+) %", flat)
    assert m, "the closest pairs"
    for (lo, hi), printed in ((("skyhook_orifice", "hybrid_orifice"), m.group(1)),
                              (("skyhook", "conventional"), m.group(2))):
        least = min(100 * (a[pt + (hi,)] / a[pt + (lo,)] - 1) for pt in points)
        assert _rounds_to(least, float(printed), 1), (lo, hi, least)
    # the set-up's numbers: the window start (2.7 m wheelbase + 5 m fade-in) / v + 1 s at 30 and 10 m/s,
    # the body corner's critical damping 2 sqrt(k_s m_c) of the default car
    assert "1.3–1.8 s" in flat and round((2.7 + 5) / 30 + 1, 1) == 1.3 and round((2.7 + 5) / 10 + 1, 1) == 1.8
    m_cf, m_cr = 1400 * 1.5 / 2.7 / 2, 1400 * 1.2 / 2.7 / 2
    assert "≈ 6200 / 5800 N·s/m" in flat
    assert round(2 * math.sqrt(25000 * m_cf), -2) == 6200 and round(2 * math.sqrt(27000 * m_cr), -2) == 5800
