"""The rig's CLI: each gap of issue 13 closed with a test.

--set takes every FMU parameter from the modelDescription and the vehicle parameters; case specs
that contradict themselves are refused; options a subcommand cannot honour are rejected; output
CSVs carry force, travel, valve, acceleration and tyre load; a road CSV with other columns gets a
clear error; a non-editable install finds the FMU or says how; --preset reads SSP .ssv files; the
full-car, road and KPI subcommands run.
"""
import csv
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import fullcar_reference as R
from quartercar.cli import main
from quartercar.ssv import SsvError, read_ssv

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = pathlib.Path(__file__).resolve().parent / "data"
PAPER = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6, a2=3.1416e-6, gamma=1.4,
             V0=1.9e-4, p0=13.7e5, X_i=1.86e-3, k=16000.0, m=240.0)


@pytest.fixture(scope="module")
def fmu(hd_fmu_path):
    return str(hd_fmu_path)


def _read(path):
    with open(path, newline="") as fh:  # the provenance lines and the units row start with '#'
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    out = {}
    for k in rows[0]:
        try:
            out[k] = np.array([float(r[k]) for r in rows])
        except ValueError:
            out[k] = [r[k] for r in rows]
    return out


def _run(argv, capsys=None):
    try:
        rc = main(argv)
    except SystemExit as e:
        rc = e.code
    return rc


def test_set_reliefsplit_reaches_the_fmu_and_csv_has_signals(fmu, tmp_path):
    out = tmp_path / "b.csv"
    # the FMU's default is the split form (docs/model.md D7): --set switches it to eq. (11) as printed
    assert main(["bump", "--fmu", fmu, "--case", "mod:n=2,nu=1.0", "--set", "reliefSplit=false",
                 "--bump-time", "0.4", "--out", str(out), "--no-progress"]) == 0
    c = _read(out)
    for col in ("xdd", "s_rel", "v_rel", "f", "f_damp", "valve", "F_tyre"):
        assert f"mod_n2_nu1.0:{col}" in c
    s, v, f = c["mod_n2_nu1.0:s_rel"], c["mod_n2_nu1.0:v_rel"], c["mod_n2_nu1.0:f"]
    # the FMU's force is eq. (11) as printed (reference formulas), not the default split form
    split = np.array([R.damper_force(a, b, dict(PAPER, n=2, nu=1.0, relief=True, reliefSplit=True)) for a, b in zip(s, v)])
    paper = np.array([R.damper_force(a, b, dict(PAPER, n=2, nu=1.0, relief=True, reliefSplit=False)) for a, b in zip(s, v)])
    assert np.abs(f - paper).max() < 1e-6 * np.abs(f).max()
    assert np.abs(paper - split).max() > 1.0  # the two forms differ in this run
    # travel = x - x1; valve open where |v_rel| is above the opening velocity; tyre load = k_t (x_i - x1)
    assert np.allclose(s, c["mod_n2_nu1.0:x"] - c["mod_n2_nu1.0:x1"], atol=1e-12)
    assert set(np.unique(c["mod_n2_nu1.0:valve"])) <= {-1.0, 0.0, 1.0}
    assert (c["mod_n2_nu1.0:valve"] != 0).any()
    assert np.allclose(c["mod_n2_nu1.0:F_tyre"], 160000.0 * (c["x_i"] - c["mod_n2_nu1.0:x1"]), rtol=1e-8, atol=1e-4)


def test_set_vehicle_parameter(fmu, tmp_path):
    out = tmp_path / "b.csv"
    assert main(["bump", "--fmu", fmu, "--case", "conv:n=4", "--set", "m_s=400", "--bump-time", "0.3",
                 "--out", str(out), "--no-progress"]) == 0
    c = _read(out)
    z, f, xdd = c["conv_n4:s_rel"], c["conv_n4:f"], c["conv_n4:xdd"]
    # eq. (16): m_s xdd = -k_s z - f with m_s = 400 (not the default 240)
    assert np.allclose(xdd, (-16000.0 * z - f) / 400.0, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("spec,msg", [
    ("conv:n=2,relief=true", "contradictory"),
    ("mod:relief=false", "contradictory"),
    ("mod:n=2,n=4", "given twice"),
    ("conv:reliefSplit=true", "contradictory"),
    ("mod:nu=abc", "is a Real"),
    ("mod:reliefSplit=maybe", "Boolean"),
    ("stiff:n=2", "kind must be conv or mod"),
    ("mod:foo=1", "unknown damper parameter"),
])
def test_contradictory_or_bad_case_refused(fmu, tmp_path, capsys, spec, msg):
    assert _run(["bump", "--fmu", fmu, "--case", spec, "--out", str(tmp_path / "x.csv")]) == 2
    assert msg in capsys.readouterr().err


def test_set_relief_against_case_kind_refused(fmu, tmp_path, capsys):
    assert _run(["bump", "--fmu", fmu, "--case", "conv:n=2", "--set", "relief=true",
                 "--out", str(tmp_path / "x.csv")]) == 2
    assert "contradicts --set relief=true" in capsys.readouterr().err


@pytest.mark.parametrize("opt", [["--workers", "2"], ["--scheduler", "tcp://x:1"], ["--tol", "1e-3"], ["--t-max", "5"]])
def test_bump_rejects_options_it_cannot_honour(fmu, opt, capsys):
    assert _run(["bump", "--fmu", fmu, "--case", "mod:n=2"] + opt) == 2
    assert "unrecognized arguments" in capsys.readouterr().err


def test_bump_rejects_bump_geometry_with_road_csv(fmu, tmp_path, capsys):
    p = tmp_path / "r.csv"
    p.write_text("t,x_i\n0,0\n1,0.01\n")
    assert _run(["bump", "--fmu", fmu, "--case", "mod:n=2", "--road-csv", str(p), "--bump-h", "0.1"]) == 2
    assert "--bump-h cannot be used with --road-csv" in capsys.readouterr().err


def test_road_csv_with_other_columns_gets_a_clear_error(fmu, tmp_path, capsys):
    p = tmp_path / "r.csv"
    p.write_text("time,height\n0,0\n1,0.01\n")
    assert _run(["bump", "--fmu", fmu, "--case", "mod:n=2", "--road-csv", str(p)]) == 2
    err = capsys.readouterr().err
    assert "found columns ['time', 'height']" in err and "'t' [s] with 'x_i' [m]" in err
    assert "KeyError" not in err


def test_road_csv_named_columns_run(fmu, tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("t,x_i\n0,0\n0.1,0.01\n0.2,0\n")
    assert main(["bump", "--fmu", fmu, "--case", "mod:n=2", "--road-csv", str(p), "--bump-time", "0.3",
                 "--out", str(tmp_path / "o.csv"), "--no-progress"]) == 0
    c = _read(tmp_path / "o.csv")
    assert c["x_i"][np.argmin(np.abs(c["t"] - 0.05))] == pytest.approx(0.005)


def test_unknown_set_lists_fmu_parameters(fmu, capsys):
    assert _run(["bump", "--fmu", fmu, "--case", "mod:n=2", "--set", "nosuch=1"]) == 2
    err = capsys.readouterr().err
    assert "reliefSplit" in err and "m_s" in err


# --------------------------------------------------------------------------- presets (SSP .ssv)
def test_ssv_reader():
    vals = read_ssv(str(DATA / "preset_test.ssv"))
    assert vals == {"nu": 1.25, "n": 4, "relief": True, "reliefSplit": True, "damper.k": 16000.0}
    assert isinstance(vals["n"], int) and isinstance(vals["relief"], bool)


def test_ssv_reader_lenient_and_errors(tmp_path):
    p = tmp_path / "a.ssv"
    p.write_text('<ParameterSet version="1.0" name="x"><Parameters>'
                 '<Real name="nu" value="0.8"/><Boolean name="relief" value="0"/></Parameters></ParameterSet>')
    assert read_ssv(str(p)) == {"nu": 0.8, "relief": False}
    bad = tmp_path / "b.ssv"
    bad.write_text('<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">'
                   '<ssv:Parameters><ssv:Parameter name="n"><ssv:Integer value="2.5"/></ssv:Parameter>'
                   '</ssv:Parameters></ssv:ParameterSet>')
    with pytest.raises(SsvError, match="'2.5' is not a valid Integer"):
        read_ssv(str(bad))
    notssv = tmp_path / "c.ssv"
    notssv.write_text("<SystemStructureDescription/>")
    with pytest.raises(SsvError, match="expected <ssv:ParameterSet>"):
        read_ssv(str(notssv))


def test_preset_by_name_applies_and_set_wins(fmu, tmp_path, monkeypatch):
    from quartercar.cli_support import resolve
    import types
    d = tmp_path / "presets"
    d.mkdir()
    (d / "mine.ssv").write_text((DATA / "preset_test.ssv").read_text())
    monkeypatch.setenv("HYDRAULIC_DAMPER_PRESETS", str(d))
    st = resolve(types.SimpleNamespace(preset="mine", set=["nu=0.9"]), fmu)
    assert st.damper == {"nu": 0.9, "n": 4, "relief": True, "reliefSplit": True, "k": 16000.0}
    # the preset's relief=true contradicts a conventional case
    assert _run(["bump", "--fmu", fmu, "--preset", "mine", "--case", "conv:n=2", "--out", str(tmp_path / "x.csv")]) == 2
    # a unit that does not match the FMU's is refused
    (d / "unit.ssv").write_text((DATA / "preset_test.ssv").read_text().replace('unit="N/m"', 'unit="kN/m"'))
    with pytest.raises(SystemExit):
        resolve(types.SimpleNamespace(preset="unit", set=None), fmu)
    with pytest.raises(SystemExit):
        resolve(types.SimpleNamespace(preset="absent", set=None), fmu)


def test_preset_file_runs(fmu, tmp_path):
    out = tmp_path / "b.csv"
    assert main(["bump", "--fmu", fmu, "--preset", str(DATA / "preset_test.ssv"), "--case", "mod:", "--bump-time",
                 "0.3", "--out", str(out), "--no-progress"]) == 0
    c = _read(out)
    s, v, f = c["mod_:s_rel"], c["mod_:v_rel"], c["mod_:f"]
    ref = np.array([R.damper_force(a, b, dict(PAPER, n=4, nu=1.25, relief=True, reliefSplit=True)) for a, b in zip(s, v)])
    assert np.abs(f - ref).max() < 1e-6 * np.abs(f).max()


# --------------------------------------------------------------------------- installed rig
def test_installed_rig_finds_fmu_or_says_how(fmu, tmp_path):
    import shutil
    target = tmp_path / "site"
    src = tmp_path / "rig-src"  # a copy: setuptools writes build/ and *.egg-info next to the sources
    shutil.copytree(ROOT / "rig", src, ignore=shutil.ignore_patterns("__pycache__", "build", "*.egg-info"))
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                        "--target", str(target), str(src)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert not (target / "quartercar" / "__init__.py").is_symlink()
    env = {k: v for k, v in os.environ.items() if k not in ("HYDRAULIC_DAMPER_FMU", "PYTHONPATH")}
    env["PYTHONPATH"] = str(target)
    work = tmp_path / "elsewhere"
    work.mkdir()
    cmd = [sys.executable, "-m", "quartercar", "bump", "--case", "mod:n=2", "--bump-time", "0.1", "--no-progress",
           "--out", str(work / "b.csv")]
    r = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
    assert r.returncode == 2
    assert "HydraulicDamper.fmu not found" in r.stderr and "HYDRAULIC_DAMPER_FMU" in r.stderr and "--fmu" in r.stderr
    r = subprocess.run(cmd, cwd=work, env={**env, "HYDRAULIC_DAMPER_FMU": fmu}, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run(cmd + ["--fmu", fmu], cwd=work, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    # run from inside the clone, the installed rig finds target/fmu/HydraulicDamper.fmu itself
    if os.path.abspath(fmu) == str(ROOT / "target" / "fmu" / "HydraulicDamper.fmu"):
        r = subprocess.run(cmd, cwd=ROOT / "docs", env=env, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr


# --------------------------------------------------------------------------- new subcommands
def test_fullcar_subcommand(fmu, tmp_path):
    out, kp = tmp_path / "fc.csv", tmp_path / "k.csv"
    # eq. (11) as printed (not the default split form), whose relief force is exactly nu k X_i
    assert main(["fullcar", "--fmu", fmu, "--case", "mod:n=2,nu=1.0", "--set", "reliefSplit=false",
                 "--set", "front.nu=1.5", "--set", "m_s=1500",
                 "--time", "1.5", "--speed", "15", "--out", str(out), "--kpi-out", str(kp), "--no-progress"]) == 0
    c = _read(out)
    for corner in ("FL", "FR", "RL", "RR"):
        for col in ("s_rel", "f", "valve", "F_tyre"):
            assert f"mod_n2_nu1.5@F+nu1@R_eq11:{corner}:{col}" in c
    assert "mod_n2_nu1.5@F+nu1@R_eq11:a_z_seat" in c
    k = _read(kp)
    assert k["a_wz"][0] > 0 and k["tyre_load_rms_rel_max"][0] > 0
    # front relief limit nu k X_i with nu = 1.5, k = k_sf; the rear keeps nu = 1
    fd = c["mod_n2_nu1.5@F+nu1@R_eq11:FL:f_damp"]
    assert np.abs(fd).max() == pytest.approx(1.5 * 25000.0 * 1.86e-3, rel=1e-6)
    assert np.abs(c["mod_n2_nu1.5@F+nu1@R_eq11:RL:f_damp"]).max() == pytest.approx(27000.0 * 1.86e-3, rel=1e-6)


def test_fullcar_rejects_foreign_road_options(fmu, capsys):
    assert _run(["fullcar", "--fmu", fmu, "--road", "pothole", "--road-class", "D"]) == 2
    assert "--road-class cannot be used with --road pothole" in capsys.readouterr().err
    assert _run(["fullcar", "--fmu", fmu, "--half", "--set", "FL.nu=2"]) == 2
    assert "half car" in capsys.readouterr().err


def test_road_subcommand_and_kpi_sweep(fmu, tmp_path):
    out = tmp_path / "road.csv"
    assert main(["road", "--road-class", "D", "--seed", "3", "--length", "100", "--out", str(out)]) == 0
    c = _read(out)
    assert list(c) == ["s", "z_left", "z_right"] and c["s"][-1] == pytest.approx(100.0)
    kp = tmp_path / "kpi.csv"
    assert main(["kpi", "--fmu", fmu, "--case", "conv:n=6", "--speeds", "10,20", "--time", "2.5",
                 "--road-csv", str(out), "--workers", "1", "--out", str(kp), "--no-progress"]) == 0
    k = _read(kp)
    assert k["speed"].tolist() == [10.0, 20.0]
    assert (k["a_wz"] > 0).all()


def test_vehicle_figures_quick_on_dask(fmu, tmp_path):
    """The demo's vehicle-figures on a small subset, through a local Dask cluster of 2 workers."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "rig"))
    cmd = [sys.executable, "-m", "quartercar", "vehicle-figures", "--quick", "--out", str(tmp_path), "--time", "2",
           "--speeds", "10,20", "--seeds", "1", "--workers", "2", "--no-progress", "--fmu", fmu]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    for name in ("vehicle_accel_psd.png", "vehicle_kpi_speed.png", "vehicle_tradeoff.png", "vehicle_pothole.png"):
        assert (tmp_path / name).stat().st_size > 10000, name
    rows = _read(tmp_path / "vehicle_tradeoff.csv")
    assert len(rows["case"]) == 3 and (rows["a_wz"] > 0).all()
    assert rows["case"] == ["car_conv", "car_mod_split_F2x", "car_mod_eq11_F2x"]
    assert (rows["n_seeds"] == 1).all() and rows["seeds"].tolist() == [1.0] * 3
    speed = _read(tmp_path / "vehicle_kpi_speed.csv")
    assert sorted(set(speed["speed"])) == [10.0, 20.0]
    # the car presets, relief valves off and on
    assert speed["case"] == ["car_conv", "car_conv", "car_mod_split", "car_mod_split"]
    assert all("car_front/car_rear" in lab for lab in speed["label"])
    # vehicle-figures varies the relief settings itself
    p = subprocess.run(cmd[:-2] + ["--fmu", fmu, "--set", "front.relief=false"], env=env, capture_output=True, text=True)
    assert p.returncode == 2 and "varies relief itself" in p.stderr, p.stderr
    # and needs dampers set by valve force
    p = subprocess.run(cmd[:-2] + ["--fmu", fmu, "--preset", "paper_modified_nu1.0"], env=env, capture_output=True,
                       text=True)
    assert p.returncode == 2 and "reliefSetting = 3" in p.stderr, p.stderr
