"""Every CSV the quarter-car commands write (sweep, bump, claims --csv, figures, dyno) says what made
it, as the vehicle commands' files do (tests/python/test_vehicle_studies.py): '#' lines before the
header naming the command, the rig's version and git commit, the damper FMU (its GUID, model, FMI
version), the preset and every --set, the cases and the excitation, then a '#' units row with one
unit per column.

The references here are independent of quartercar.provenance: the file is split by hand (leading
'#' lines, the header, the units row), the FMU's GUID is read from its modelDescription.xml with
zipfile and ElementTree, the commit with `git rev-parse HEAD`, the expected settings and units are
typed here, and a column whose every value is a number must have a unit (not '[]').
"""
import csv
import io
import math
import pathlib
import re
import subprocess
import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from quartercar import __version__
from quartercar.cli import main

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def fmu(hd_fmu_path):
    return str(hd_fmu_path)


def _guid(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml")).get("guid")


def _head_commit():
    return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True,
                          check=True).stdout.strip()


def _split(path):
    """(meta {key: value} with 'command' for the first line, header, units cells, rows as dicts)."""
    lines = pathlib.Path(path).read_text().splitlines()
    n = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
    meta = {"command": lines[0][2:]}
    for ln in lines[1:n]:
        key, _, val = ln[2:].partition(": ")
        meta[key] = val
    header = next(csv.reader([lines[n]]))
    units = next(csv.reader([lines[n + 1]]))
    rows = list(csv.DictReader(io.StringIO("\n".join([lines[n]] + lines[n + 2:]))))
    return meta, header, units, rows


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


def _says_what_made_it(path, fmu, command, preset="none", sets="none"):
    """The checks every file shares; returns (meta, {column: unit}, rows)."""
    meta, header, units, rows = _split(path)
    assert meta["command"] == f"quartercar {command}", path
    m = re.fullmatch(rf"quartercar {re.escape(__version__)}, git ([0-9a-f]{{7,40}})( \(modified\))?", meta["rig"])
    assert m and _head_commit().startswith(m.group(1)), (path, meta["rig"])
    assert f"guid {_guid(fmu)}" in meta["fmu"] and "model HydraulicDamper" in meta["fmu"] and "FMI 2.0" in meta["fmu"]
    assert meta["fmu"].startswith(fmu), path
    assert meta["preset"] == preset and meta["set"] == sets, path
    # one unit per column, '[...]' each, the first cell after a '#'
    assert len(units) == len(header) and units[0].startswith("#"), path
    units[0] = units[0][1:]
    assert all(re.fullmatch(r"\[[^\[\]]*\]", u) for u in units), (path, units)
    u = dict(zip(header, (x[1:-1] for x in units)))
    assert rows, path
    for col in header:
        numeric = all(_is_number(r[col]) for r in rows)
        assert (u[col] != "") == numeric, (path, col, u[col], rows[0][col])
    return meta, u, rows


def test_sweep_file_says_what_made_it(fmu, tmp_path):
    out = tmp_path / "s.csv"
    assert main(["sweep", "--fmu", fmu, "--preset", "paper_modified_nu1.0", "--set", "k=20000", "--set", "m_s=300",
                 "--case", "mod:n=2", "--case", "mod:n=2,nu=1.2", "--freqs", "2,5", "--tol", "2e-3",
                 "--t-max", "20", "--workers", "1", "--no-progress", "--out", str(out)]) == 0
    meta, u, rows = _says_what_made_it(out, fmu, "sweep", "paper_modified_nu1.0", "k=20000; m_s=300")
    assert meta["cases"] == "model quartercar; mod_n2 = mod:n=2; mod_n2_nu1.2 = mod:n=2,nu=1.2"
    assert meta["frequencies"] == "2 [Hz]: 2 5"
    assert meta["steady state"] == "tolerance 0.002, at most 20 s simulated per frequency"
    assert "X_i sin(2 pi f t)" in meta["excitation"]
    assert (u["freq_hz"], u["k"], u["X_i"], u["T_vel"], u["z_amp"], u["vrel_amp"], u["p12_amp"], u["fdamp_amp"],
            u["t_end"], u["wall_s"], u["relief"], u["status"]) == (
        "Hz", "N/m", "m", "-", "m", "m/s", "Pa", "N", "s", "s", "", "")
    assert {float(r["k"]) for r in rows} == {20000.0}
    # the rig's reader and numpy's (comments="#" skips the units row) read the rows after the header
    from quartercar.sweep import read_csv
    got = read_csv(str(out))
    assert [(r["case"], r["freq_hz"]) for r in got] == [(c, f) for c in ("mod_n2", "mod_n2_nu1.2") for f in (2., 5.)]
    n_meta = len([ln for ln in out.read_text().splitlines() if ln.startswith("#")]) - 1
    f = np.loadtxt(out, delimiter=",", comments="#", skiprows=n_meta + 1, usecols=[8])
    assert list(f) == [2.0, 5.0, 2.0, 5.0]


def test_bump_file_says_what_made_it(fmu, tmp_path):
    out = tmp_path / "b.csv"
    assert main(["bump", "--fmu", fmu, "--case", "mod:n=2,nu=1.0", "--set", "reliefSplit=false", "--bump-h", "0.1",
                 "--bump-speed", "4", "--bump-time", "0.3", "--no-progress", "--out", str(out)]) == 0
    meta, u, rows = _says_what_made_it(out, fmu, "bump", sets="reliefSplit=false")
    assert meta["cases"] == "mod_n2_nu1.0 = mod:n=2,nu=1.0"
    assert meta["road"] == "half-round bump, h 0.1 m, u0 -0.2524 m, speed 4 m/s"
    assert meta["duration"] == "0.3 s per case, from rest"
    assert "rtol 1e-07" in meta["integration"]
    c = "mod_n2_nu1.0"
    assert (u["t"], u["x_i"], u[f"{c}:x"], u[f"{c}:xd"], u[f"{c}:x1"], u[f"{c}:x1d"], u[f"{c}:xdd"],
            u[f"{c}:s_rel"], u[f"{c}:v_rel"], u[f"{c}:f"], u[f"{c}:f_damp"], u[f"{c}:valve"],
            u[f"{c}:F_tyre"]) == ("s", "m", "m", "m/s", "m", "m/s", "m/s^2", "m", "m/s", "N", "N", "-", "N")
    assert float(rows[-1]["t"]) == pytest.approx(0.3, abs=1e-12)


def test_bump_over_a_road_csv_names_the_csv(fmu, tmp_path):
    road = tmp_path / "road.csv"
    road.write_text("t,x_i\n0,0\n0.1,0.01\n0.2,0\n")
    out = tmp_path / "b.csv"
    assert main(["bump", "--fmu", fmu, "--case", "conv:n=2", "--road-csv", str(road), "--bump-time", "0.2",
                 "--no-progress", "--out", str(out)]) == 0
    meta, u, _ = _says_what_made_it(out, fmu, "bump")
    assert meta["road"] == f"CSV {road} (time-based, columns t, x_i)"
    assert meta["duration"] == "0.2 s per case, from rest"


def test_claims_csv_says_what_made_it_and_reads_back(fmu, tmp_path):
    rows_csv = tmp_path / "c.csv"
    common = ["claims", "--fmu", fmu, "--freqs", "0.5,1,2,5,11,15", "--refine", "", "--bump-time", "0.3",
              "--set", "m_s=260", "--workers", "1", "--no-progress"]
    assert main(common + ["--out", str(tmp_path / "c.md"), "--csv", str(rows_csv)]) == 0
    meta, u, rows = _says_what_made_it(rows_csv, fmu, "claims --csv", sets="m_s=260")
    assert meta["frequencies"] == "6 [Hz]: 0.5 1 2 5 11 15" and meta["rows"] == "swept by this run"
    assert "steady state" in meta and all(f in meta["cases"] for f in ("split", "eq11", "split_kt", "eq11_kt"))
    assert u["T_disp_peak"] == "-" and u["freq_hz"] == "Hz"
    # --rows reads the file back (its '#' lines skipped): the same claims
    assert main(common + ["--out", str(tmp_path / "c2.md"), "--rows", str(rows_csv)]) == 0
    body = [(tmp_path / n).read_text().split("\n", 3)[-1] for n in ("c.md", "c2.md")]
    assert body[0] == body[1]


def test_figures_files_say_what_made_them(fmu, tmp_path):
    assert main(["figures", "--fmu", fmu, "--only", "fig03,fig10,fig_fv", "--freqs", "1,6", "--refine", "",
                 "--t-max", "20", "--bump-time", "0.3", "--set", "m_s=260", "--workers", "1",
                 "--no-progress", "--out", str(tmp_path)]) == 0
    meta, u, _ = _says_what_made_it(tmp_path / "sweep_sdof.csv", fmu, "figures (SDOF sweeps)", sets="m_s=260")
    assert meta["frequencies"] == "2 [Hz]: 1 6" and "sdof_conv_n2" in meta["cases"]
    for name, what in (("bump.csv", "bump"), ("bump_peaks.csv", "bump peaks")):
        meta, u, _ = _says_what_made_it(tmp_path / name, fmu, f"figures ({what})", sets="m_s=260")
        assert meta["road"] == "half-round bump, h 0.1524 m, u0 -0.2524 m, speed 5 m/s", name
        assert meta["duration"] == "0.3 s per case, from rest", name
    assert (u["x_max"], u["xd_absmax"], u["t_x_max"], u["label"]) == ("m", "m/s", "s", "")
    meta, u, _ = _says_what_made_it(tmp_path / "force_velocity.csv", fmu, "figures (force-velocity)",
                                    sets="m_s=260")
    assert u == {"v_rel": "m/s", "conventional n=2": "N", "modified n=2, ν=0.7": "N", "modified n=2, ν=1.0": "N",
                 "modified n=2, ν=1.5": "N"}


def test_dyno_files_say_what_made_them(fmu, tmp_path):
    out = tmp_path / "dyno.csv"
    assert main(["dyno", "--fmu", fmu, "--preset", "car_rear", "--set", "c_ls_rebound=4000", "--set", "F_relief_rebound=900",
                 "--velocities", "0.1,0.4", "--points", "40", "--out", str(out)]) == 0
    meta, u, rows = _says_what_made_it(out, fmu, "dyno", "car_rear", "c_ls_rebound=4000; F_relief_rebound=900")
    assert meta["peak velocities [m/s]"] == "0.1,0.4" and meta["stroke amplitude"].startswith("0.025 m")
    assert u == {"v_peak": "m/s", "freq": "Hz", "f_rebound": "N", "f_compression": "N", "f_max": "N", "f_min": "N",
                 "work": "J", "energy": "J"}
    # the frequency of a peak velocity v at stroke amplitude X is v / (2 pi X)
    assert [float(r["freq"]) for r in rows] == pytest.approx([v / (2 * math.pi * 0.025) for v in (0.1, 0.4)],
                                                             rel=1e-9)
    meta, u, rows = _says_what_made_it(tmp_path / "dyno_loops.csv", fmu, "dyno", "car_rear",
                                       "c_ls_rebound=4000; F_relief_rebound=900")
    assert u == {"v_peak": "m/s", "s_rel": "m", "v_rel": "m/s", "f": "N"} and len(rows) == 2 * 41
