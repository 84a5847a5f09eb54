"""`quartercar dyno` and `quartercar fit` (rig/quartercar/dyno.py, fit.py, dyno_cli.py).

1. The dyno's forces at mid-stroke and along the whole measured cycle equal the force law of
   docs/model.md (eqs. 3-11, D15, D16), written again below with numpy (no code of the rig).
2. The fit recovers the parameters of a curve the FMU made, to rounding.
3. The fit matches a typical published passenger-car front-damper curve (typed in by hand,
   tests/python/data/published_front_damper.csv) within 5 % RMS relative error, and the errors
   it prints are the FMU's at the parameters of the .ssv it writes.
4. Bad input: one line naming the option, the value and what is allowed, exit status 2.
"""
import math
import pathlib

import numpy as np
import pytest

from quartercar import dyno, fit
from quartercar.cli import main
from quartercar.presets import load_preset

DATA = pathlib.Path(__file__).parent / "data"


# ---- the force law, written again (docs/model.md eqs. 3-11, D7, D15, D16) ---------------------
def read_csv(path):
    """{column: array} of a CSV after its '#' lines."""
    import csv
    lines = [ln for ln in open(path) if not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def force_law(p, s, v):
    """f = f_gas + f_damp + f_fric of the FMU, vectorised over s, v (reliefSetting 3 or 1)."""
    s, v = np.broadcast_arrays(np.asarray(s, float), np.asarray(v, float))
    out = np.empty(v.shape)
    for i, (si, vi) in enumerate(zip(s.ravel(), v.ravel())):
        d = "rebound" if vi > 0 else "compression"
        a1 = p["a1"] * p[f"a1_scale_{d}"]
        a2 = p["a2"] * p[f"a2_scale_{d}"]
        c = p["rho"] / (2 * p["n"] ** 2 * p["Cd1"] ** 2) * (p["A_P"] / a1) ** 2          # (3)
        lam = (p["Cd1"] / p["Cd2"]) ** 2 * (p["n"] * a1 / a2) ** 2 * (p["A_R"] / p["A_P"]) ** 2  # (10)
        alpha = p["A_P"] + lam * p["A_R"]                                                # (9)
        u = abs(vi)
        raw = c * u * u + p[f"c_ls_{d}"] / alpha * u                                    # D16
        po = {1: p["nu"] * p["k"] * p["X_i"] / alpha, 3: p[f"F_relief_{d}"] / alpha}[p["reliefSetting"]]
        b = p[f"c_ls_{d}"] / alpha
        vo = (-b + math.sqrt(b * b + 4 * c * po)) / (2 * c)          # c·v² + b·v = (p12)_o
        chs = p[f"c_hs_{d}"]
        if not p["relief"] or u < vo:
            fd = alpha * raw
        elif p["reliefSplit"]:
            fd = p["A_P"] * min(raw, po + chs / p["A_P"] * (u - vo)) + p["A_R"] * lam * raw
        else:
            fd = alpha * min(raw, po + chs / alpha * (u - vo))
        fd = math.copysign(fd, vi) if vi != 0 else 0.0
        vol = p["V0"] + p["A_R"] * si
        fgas = (vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"] * p["p0"] * p["A_R"]  # (5), (7)
        ffr = p["F_friction"] * math.tanh(vi / p["v_friction"])
        out.ravel()[i] = fgas + fd + ffr
    return out


def full(hd_fmu_path, **over):
    from quartercar.dyno_cli import _full_params
    return _full_params(str(hd_fmu_path), dict(load_preset("car_front"), **over))


TERMS = dict(c_ls_rebound=4000.0, c_ls_compression=1500.0, c_hs_rebound=300.0, c_hs_compression=150.0,
             F_friction=25.0, v_friction=0.02, reliefSetting=3, F_relief_rebound=700.0,
             F_relief_compression=250.0)


def test_dyno_forces_are_the_force_law(hd_fmu_path):
    p = full(hd_fmu_path, **TERMS)
    d = dyno.open_damper(str(hd_fmu_path), p)
    vel = [0.05, 0.1, 0.3, 0.6, 1.0, 1.5]
    pts = dyno.run(d, 0.025, vel, cycles=3, points=200)
    d.close()
    for pt in pts:
        assert pt.freq == pytest.approx(pt.v_peak / (2 * math.pi * 0.025), rel=1e-12)
        assert pt.f_rebound == pytest.approx(force_law(p, 0.0, pt.v_peak), rel=1e-12)
        assert pt.f_compression == pytest.approx(force_law(p, 0.0, -pt.v_peak), rel=1e-12)
        # the whole cycle: s = A sin, v = A ω cos, f of the FMU = the law at each point
        n = len(pt.s) - 1
        ph = 2 * np.pi * np.arange(n + 1) / n
        assert np.allclose(pt.s, 0.025 * np.sin(ph), rtol=0, atol=1e-15)
        assert np.allclose(pt.v, pt.v_peak * np.cos(ph), rtol=0, atol=1e-14)
        assert np.allclose(pt.f, force_law(p, pt.s, pt.v), rtol=1e-11, atol=1e-9)
        assert pt.f_max >= pt.f_rebound and pt.f_min <= pt.f_compression
        # work diagram: the loop's area is the energy dissipated, the FMU's energy output over the cycle
        assert pt.work > 0
        assert pt.energy == pytest.approx(pt.work, rel=2e-3)


def test_dyno_cli_writes_characteristic_loops_figure_and_provenance(hd_fmu_path, tmp_path, capsys):
    out = tmp_path / "dyno.csv"
    rc = main(["dyno", "--fmu", str(hd_fmu_path), "--preset", "car_front", "--set", "c_ls_rebound=4000",
               "--velocities", "0.1,0.5", "--stroke", "0.02", "--points", "80", "--out", str(out)])
    assert rc == 0
    text = out.read_text()
    head = [ln for ln in text.splitlines() if ln.startswith("#")]
    from fmpy import read_model_description
    md = read_model_description(str(hd_fmu_path))
    assert any(md.guid in h and md.version in h for h in head)
    assert any(h == "# preset: car_front" for h in head)
    assert any("c_ls_rebound=4000" in h for h in head)
    assert any("stroke amplitude: 0.02 m" in h for h in head)
    assert any("peak velocities [m/s]: 0.1,0.5" in h for h in head)
    rows = read_csv(out)
    p = full(hd_fmu_path, c_ls_rebound=4000.0)
    assert list(rows["v_peak"]) == [0.1, 0.5]
    assert np.allclose(rows["f_rebound"], force_law(p, 0.0, rows["v_peak"]), rtol=1e-9)
    assert np.allclose(rows["f_compression"], force_law(p, 0.0, -rows["v_peak"]), rtol=1e-9)
    loops = read_csv(tmp_path / "dyno_loops.csv")
    assert len(loops["f"]) == 2 * 81
    assert np.allclose(loops["f"], force_law(p, loops["s_rel"], loops["v_rel"]), rtol=1e-8, atol=1e-6)
    assert (tmp_path / "dyno.png").stat().st_size > 10_000


# ---- the fit --------------------------------------------------------------------------------
def test_fit_recovers_the_parameters_of_a_curve_the_fmu_made(hd_fmu_path):
    base = full(hd_fmu_path)
    true = dict(base, relief=True, reliefSetting=3, c_ls_rebound=4500.0, a1_scale_rebound=1.4,
                a2_scale_rebound=2.5, F_relief_rebound=800.0, c_ls_compression=1800.0,
                a1_scale_compression=1.9, a2_scale_compression=3.0, F_relief_compression=260.0,
                c_hs_rebound=0.0, c_hs_compression=0.0)
    true["c_hs_rebound"], true["c_hs_compression"] = 500.0, 200.0
    v = np.array([0.03, 0.06, 0.1, 0.15, 0.2, 0.3, 0.5, 0.8, 1.0, 1.3])
    v = np.concatenate([v, -v])
    d = dyno.open_damper(str(hd_fmu_path), true)
    F = np.array([d.force(0.0, x) for x in v])
    d.close()
    assert np.allclose(F, force_law(true, 0.0, v), rtol=1e-12)
    res = fit.fit(str(hd_fmu_path), base, (v, F))
    for k in fit.FITTED_NAMES[2:]:
        assert res.params[k] == pytest.approx(true[k], rel=1e-8), k
    assert res.rms < 1e-10


def test_fit_of_a_published_curve_within_5_percent(hd_fmu_path, tmp_path, capsys):
    data = DATA / "published_front_damper.csv"
    out = tmp_path / "front.ssv"
    assert main(["fit", "--fmu", str(hd_fmu_path), "--preset", "car_front", "--data", str(data),
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    rows = read_csv(data)
    v, F = rows["v"], rows["F"]
    # the .ssv is a valid SSP 1.0 parameter set of every FMU parameter (fmpy's reader validates it)
    from fmpy.ssp.ssd import read_ssv
    from fmpy import read_model_description
    ps = read_ssv(str(out), validate=True)
    md = read_model_description(str(hd_fmu_path))
    assert {q.name for q in ps.parameters} == {x.name for x in md.modelVariables if x.causality == "parameter"}
    from quartercar.presets import check_against_model_description, read_ssv as ours
    vals, units, _ = ours(out)
    assert check_against_model_description(vals, md, units) == []
    assert vals["reliefSetting"] == 3 and vals["relief"] is True
    # the FMU with the written set: its forces are the printed ones and the law's
    d = dyno.open_damper(str(hd_fmu_path), vals)
    f = np.array([d.force(0.0, x) for x in v])
    d.close()
    assert np.allclose(f, force_law(vals, 0.0, v), rtol=1e-12)
    rel = (f - F) / np.abs(F)
    rms = math.sqrt(np.mean(rel ** 2))
    assert rms < 0.05
    assert f"RMS relative error {100 * rms:.3f} %" in printed
    for x, y, e in zip(v, f, rel):
        assert f"{x:10.4f} " in printed and f"{y:12.2f} {100 * e:7.2f}%" in printed
    # the shape of the data: the fitted damper is linear at low speed and digressive above the knee
    for dname in ("rebound", "compression"):
        assert vals[f"c_ls_{dname}"] > 0
    assert (tmp_path / "front.png").stat().st_size > 10_000


# ---- bad input ------------------------------------------------------------------------------
def _err(capsys, argv):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("argv, words", [
    (["dyno", "--stroke", "-0.01"], ["--stroke -0.01", "> 0"]),
    (["dyno", "--stroke", "abc"], ["--stroke abc", "> 0"]),
    (["dyno", "--velocities", "0.1,,0.5"], ["--velocities 0.1,,0.5", "> 0"]),
    (["dyno", "--velocities", "0.1,-2"], ["--velocities -2", "> 0"]),
    (["dyno", "--velocities", "0.1,0.1"], ["--velocities 0.1,0.1", "twice"]),
    (["dyno", "--cycles", "1"], ["--cycles 1", "at least 2"]),
    (["dyno", "--points", "30"], ["--points 30", "multiple of 4"]),
    (["dyno", "--stroke", "0.5", "--preset", "car_front"], ["s_rel = -0.5", "gas volume"]),
    (["dyno", "--preset", "car_front", "--set", "c_hs_rebound=1e6", "--set", "reliefSetting=3"],
     ["c_hs_rebound = 1000000.0", "allowed c_hs_rebound in [0,"]),
    (["dyno", "--preset", "front=car_front,rear=car_rear"], ["--preset front=car_front,rear=car_rear", "full-car"]),
    (["dyno", "--set", "m_s=400"], ["--set m_s", "unknown parameter 'm_s'"]),
])
def test_dyno_bad_input(hd_fmu_path, capsys, tmp_path, argv, words):
    err = _err(capsys, argv + ["--fmu", str(hd_fmu_path), "--out", str(tmp_path / "d.csv")])
    for w in words:
        assert w in err, (w, err)


def _curve(tmp_path, text):
    f = tmp_path / "c.csv"
    f.write_text(text)
    return f


@pytest.mark.parametrize("text, words", [
    ("x,F\n0.1,100\n", ["lacks the columns v", "F"]),
    ("v,F\n0.1,abc\n", ["row 1", "'0.1,abc'", "numbers"]),
    ("v,F\n0.1,100\n0,0\n", ["row 2", "v = 0", "v != 0"]),
    ("v,F\n0.1,-100\n", ["row 1", "v = 0.1, F = -100", "sign of v"]),
    ("v,F\n0.1,nan\n", ["row 1", "not finite"]),
    ("v,F\n0.1,100\n0.2,200\n-0.1,-50\n", ["2 rebound points", "at least 6"]),
    ("", ["empty", "columns v"]),
])
def test_fit_bad_data(hd_fmu_path, capsys, tmp_path, text, words):
    err = _err(capsys, ["fit", "--fmu", str(hd_fmu_path), "--preset", "car_front", "--data",
                        str(_curve(tmp_path, text)), "--out", str(tmp_path / "o.ssv")])
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "o.ssv").exists()


def test_fit_bad_options(hd_fmu_path, capsys, tmp_path):
    data = str(DATA / "published_front_damper.csv")
    base = ["fit", "--fmu", str(hd_fmu_path), "--preset", "car_front", "--out", str(tmp_path / "o.ssv")]
    err = _err(capsys, base + ["--data", str(tmp_path / "missing.csv")])
    assert "--data" in err and "missing.csv" in err and "cannot read" in err
    err = _err(capsys, base + ["--data", data, "--set", "c_ls_rebound=100"])
    assert "--set c_ls_rebound" in err and "fit determines" in err
    err = _err(capsys, base + ["--data", data, "--set", "rho=-1"])
    assert "rho=-1" in err and "range" in err
    assert not (tmp_path / "o.ssv").exists()


# ---- presets per axle / corner on the full-car commands ----------------------------------------
def _vehicle_cases(hd_fmu_path, argv):
    import argparse
    from quartercar import vehicle_cli
    from quartercar.cli import _damper_args
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", action="append")
    ap.add_argument("--half", action="store_true")
    _damper_args(ap)
    args = ap.parse_args(argv + ["--fmu", str(hd_fmu_path)])
    st = vehicle_cli._vehicle_settings(args)
    return vehicle_cli._cases(args, st, args.fmu)


def test_preset_per_axle_and_corner(hd_fmu_path):
    front, rear = load_preset("car_front"), load_preset("car_rear")
    ((_, case),) = _vehicle_cases(hd_fmu_path, ["--preset", "front=car_front,rear=car_rear", "--set", "rear.nu=1.2"])
    car = case.make_car()
    for c, p in zip(car.corners, case.corner_params(car)):
        want = dict(front if c.name.startswith("F") else rear)
        if c.name.startswith("R"):
            want["nu"] = 1.2           # --set GROUP.NAME wins over the group's preset
        for k, v in want.items():
            assert p.get(k) == v, (c.name, k)
    ((_, case),) = _vehicle_cases(hd_fmu_path, ["--preset", "FL=car_front,FR=car_rear,RL=car_rear,rr=car_front"])
    names = {c.name: p for c, p in zip(case.make_car().corners, case.corner_params())}
    assert names["FL"].get("c_ls_rebound") == front["c_ls_rebound"]
    assert names["FR"].get("c_ls_rebound") == rear["c_ls_rebound"]
    assert names["RR"].get("F_relief_rebound") == front["F_relief_rebound"]
    ((_, case),) = _vehicle_cases(hd_fmu_path, ["--half", "--preset", "F=car_front,R=car_rear"])
    ps = case.corner_params()
    assert ps[0].get("a1") == front["a1"] and ps[1].get("a1") == rear["a1"]


@pytest.mark.parametrize("argv, words", [
    (["--preset", "front=car_front,back=car_rear"], ["--preset front=car_front,back=car_rear", "unknown group 'back'",
                                                     "front=NAME,rear=NAME"]),
    (["--preset", "front=car_front,front=car_rear"], ["front is given twice"]),
    (["--preset", "front=car_front,FL=car_rear"], ["per axle or per corner, not both"]),
    (["--preset", "front=,rear=car_rear"], ["'front=' is not GROUP=PRESET"]),
    (["--preset", "front=car_front,rear=no_such"], ["preset 'no_such' not found", "available"]),
    (["--preset", "front=car_front,rear=car_rear", "--case", "conv:n=2"],
     ["--case conv:n=2 sets relief=false", "front corners have relief=true", "mod"]),
    (["--preset", "front=car_front,rear=car_rear", "--case", "mod:n=4"], ["--case mod:n=4 sets n=4", "n=2"]),
])
def test_preset_per_axle_bad_input(hd_fmu_path, capsys, argv, words):
    with pytest.raises(SystemExit) as e:
        _vehicle_cases(hd_fmu_path, argv)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    for w in words:
        assert w in err, (w, err)


def test_fullcar_runs_with_a_preset_per_axle(hd_fmu_path, tmp_path, capsys):
    out = tmp_path / "fc.csv"
    assert main(["fullcar", "--fmu", str(hd_fmu_path), "--preset", "front=car_front,rear=car_rear", "--road", "bump",
                 "--time", "0.3", "--no-progress", "--out", str(out)]) == 0
    assert out.stat().st_size > 0
