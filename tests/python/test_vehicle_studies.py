"""The vehicle studies an engineer can trust (issue 21): case names and labels that say what a case
is, the car-sized case lists, the mean and spread over road seeds, and the provenance and units
every result file carries.

The references here are written independently: the expected names and labels are typed from the
presets' documented values (presets/README.md), the mean and standard deviation are numpy's on rows
typed here, the FMU's GUID is read from its modelDescription.xml with zipfile and ElementTree, the
seed mean of the kpi command is compared with the same command run once per seed.
"""
import csv
import io
import math
import pathlib
import re
import sys
import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from quartercar.cli import build_parser, main
from quartercar.vehicle_cli import _cases, _seeds, _vehicle_settings
from quartercar import vehicle_study as VS

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "scripts"))


@pytest.fixture(scope="module")
def fmu(hd_fmu_path):
    return str(hd_fmu_path)


def cases_of(fmu, *argv):
    a = build_parser().parse_args(["fullcar", "--fmu", fmu, *argv])
    st = _vehicle_settings(a)
    return [c for _, c in _cases(a, st, a.fmu)]


# --------------------------------------------------------------------------- names and labels
def test_the_cli_default_and_the_paper_form_get_different_names(fmu):
    """--case mod:n=2,nu=1.0 is the FMU's default split form (D7); with --set reliefSplit=false it is
    eq. (11) as printed: two dampers, two names, each saying its form."""
    (split,) = cases_of(fmu, "--case", "mod:n=2,nu=1.0")
    (eq11,) = cases_of(fmu, "--case", "mod:n=2,nu=1.0", "--set", "reliefSplit=false")
    assert split.name == "mod_n2_nu1_split" and split.label == "modified n=2, ν=1, split relief (D7)"
    assert eq11.name == "mod_n2_nu1_eq11" and eq11.label == "modified n=2, ν=1, paper eq. (11)"


def test_a_preset_set_by_force_names_the_preset_and_its_valve_forces_and_no_nu(fmu):
    """car_front sets its valves by force (reliefSetting = 3: 750 N rebound, 230 N compression):
    nu is not used, so neither name nor label mentions it."""
    (c,) = cases_of(fmu, "--preset", "car_front", "--case", "mod:n=2,nu=1.0")
    assert c.name == "car_front_mod_n2_F750-230_split"
    assert c.label == "preset car_front: modified n=2, valves open at 750/230 N, split relief (D7)"
    assert "nu" not in c.name and "ν" not in c.label


def test_presets_per_axle_name_both_presets_and_each_axles_forces(fmu):
    (c,) = cases_of(fmu, "--preset", "front=car_front,rear=car_rear")
    assert c.name == "car_front@front+car_rear@rear_mod_n2_F750-230@F+F700-210@R_split"
    assert c.label == ("presets front car_front, rear car_rear: modified n=2, valves open at 750/230 N (F), "
                       "700/210 N (R), split relief (D7)")
    (p,) = cases_of(fmu, "--preset", "front=car_front,rear=car_rear", "--set", "front.reliefSplit=false")
    assert p.name.endswith("_split@R+eq11@F") or p.name.endswith("_eq11@F+split@R")
    assert "paper eq. (11) (F)" in p.label and "split relief (D7) (R)" in p.label


def test_a_conventional_case_names_no_relief_parameter(fmu):
    (c,) = cases_of(fmu, "--case", "conv:n=4", "--set", "nu=1.3")
    assert c.name == "conv_n4" and c.label == "conventional n=4"
    (h,) = cases_of(fmu, "--half", "--case", "conv:n=4", "--set", "rear.n=6")
    assert h.name == "conv_n4@F+n6@R" and h.label == "conventional n=4 (F), n=6 (R)"


def test_a_pressure_setting_is_named_by_its_pressures(fmu):
    (c,) = cases_of(fmu, "--case", "mod:n=2", "--set", "reliefSetting=2", "--set", "p_relief_rebound=900000",
                    "--set", "p_relief_compression=300000")
    assert c.name == "mod_n2_p900k-300k_split" and "valves open at 900/300 kPa" in c.label


def test_per_corner_differences_are_named_per_corner(fmu):
    (c,) = cases_of(fmu, "--case", "mod:n=2", "--set", "fl.nu=1.2")
    assert c.name == "mod_n2_nu1.2@FL+nu1@FR+nu1@RL+nu1@RR_split"


def test_the_same_damper_twice_is_refused_and_other_parameters_are_told_apart(fmu, capsys):
    with pytest.raises(SystemExit):
        cases_of(fmu, "--case", "mod:n=2,nu=1.0", "--case", "mod:nu=1")
    a, b = cases_of(fmu, "--case", "mod:n=2", "--case", "mod:n=2,a1=4e-6")
    assert a.name != b.name and "a1=4e-6" in b.label


def test_every_case_list_has_names_and_labels_unique_per_form():
    corners = VS.preset_corners()
    for cases in (VS.car_cases(corners), VS.car_tradeoff_cases(corners), VS.paper_tradeoff_cases()):
        names = [c.name for c in cases]
        labels = [c.label for c in cases]
        forms = [VS.describe(c)[0] for c in cases]
        assert len(set(names)) == len(names) == len(set(labels)) == len(set(forms))
    # the car lists use the car presets and say so; the paper's dampers say they are the paper's
    for c in VS.car_cases(corners) + VS.car_tradeoff_cases(corners):
        assert c.label.startswith("car_front/car_rear: ") and c.preset == "front=car_front,rear=car_rear"
        assert VS.describe(c)[0].startswith("car_front@front+car_rear@rear_")
    assert all(c.label.startswith("paper's damper: ") and not c.corners for c in VS.paper_tradeoff_cases())


def test_the_car_cases_reach_every_corner_with_its_preset(fmu):
    """What the FMU of each corner gets: the front corners car_front's valve forces (750/230 N),
    the rear corners car_rear's (700/210 N), the relief switched as the case says, the trade-off's
    scale applied to each axle's own forces."""
    corners = VS.preset_corners()
    by = {c.name: c for c in VS.car_cases(corners) + VS.car_tradeoff_cases(corners)}
    want = {"FL": (750.0, 230.0), "FR": (750.0, 230.0), "RL": (700.0, 210.0), "RR": (700.0, 210.0)}
    for name, relief, split, scale in (("car_conv", False, None, 1.0), ("car_mod_split", True, True, 1.0),
                                       ("car_mod_eq11", True, False, 1.0), ("car_mod_split_F0.5x", True, True, 0.5),
                                       ("car_mod_eq11_F1.4x", True, False, 1.4)):
        case = by[name]
        car = case.make_car()
        for corner, p in zip(car.corner_names, case.corner_params(car)):
            assert p.get("relief") is relief, (name, corner)
            assert p.get("reliefSetting") == 3
            if split is not None:
                assert p.get("reliefSplit") is split, (name, corner)
            assert (p.get("F_relief_rebound"), p.get("F_relief_compression")) == pytest.approx(
                tuple(scale * x for x in want[corner]), rel=1e-12), (name, corner)
            assert p.get("c_ls_rebound") == (5000.0 if corner[0] == "F" else 4000.0), (name, corner)


# --------------------------------------------------------------------------- mean and spread over seeds
def test_the_seed_mean_and_std_are_numpys_on_known_rows():
    rows = [{"case": "c", "label": "l", "speed": 20.0, "t_start": 1.4, "t_end": 20.0, "n": 2, "a_wz": a,
             "tyre_load_rms_FL": f, "n_steps": k, "wall_s": w, "_seed": s,
             "_psd": (np.array([0.0, 0.1]), np.array([p, 2 * p]))}
            for a, f, k, w, s, p in ((0.70, 800.0, 100, 1.0, 1, 1.0), (0.74, 820.0, 110, 1.5, 2, 3.0),
                                     (0.81, 845.0, 90, 0.5, 3, 5.0))]
    out = VS.seed_mean(rows)
    a = np.array([0.70, 0.74, 0.81])
    assert out["a_wz"] == pytest.approx(float(np.mean(a)), rel=1e-15)
    assert out["a_wz_std"] == pytest.approx(float(np.std(a, ddof=1)), rel=1e-14)
    assert out["a_wz_std"] == pytest.approx(math.sqrt(((a - a.mean()) ** 2).sum() / 2), rel=1e-14)
    f = np.array([800.0, 820.0, 845.0])
    assert out["tyre_load_rms_FL"] == pytest.approx(f.mean()) and out["tyre_load_rms_FL_std"] == pytest.approx(
        f.std(ddof=1))
    # the run's description is not averaged; the cost is summed; the PSD averaged
    assert (out["speed"], out["t_start"], out["t_end"], out["n"]) == (20.0, 1.4, 20.0, 2)
    assert "speed_std" not in out and "t_end_std" not in out
    assert out["n_steps"] == 300 and out["wall_s"] == pytest.approx(3.0)
    assert out["n_seeds"] == 3 and out["seeds"] == "1 2 3"
    assert out["_psd"][1].tolist() == pytest.approx([3.0, 6.0])
    one = VS.seed_mean(rows[:1])
    assert one["a_wz"] == 0.70 and math.isnan(one["a_wz_std"]) and one["n_seeds"] == 1


def test_seed_lists():
    assert _seeds("1-4") == [1, 2, 3, 4] and _seeds("0,3,7") == [0, 3, 7] and _seeds("1-2,5") == [1, 2, 5]
    for bad in ("4-1", "a", "1,1", "-1", "1-", ""):
        with pytest.raises(SystemExit):
            _seeds(bad)


def _meta_and_rows(path):
    text = open(path).read().splitlines()
    meta = {}
    for line in text:
        if not line.startswith("# "):
            break
        k, sep, v = line[2:].partition(": ")
        meta[k if sep else "command"] = v if sep else k
    data = [line for line in text if not line.startswith("#")]
    header = data[0].split(",")
    units_line = text[text.index(data[0]) + 1]
    rows = list(csv.DictReader(io.StringIO("\n".join(data))))
    return meta, header, next(csv.reader([units_line])), rows


def _guid(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml")).get("guid")


def test_kpi_rows_are_the_mean_over_seeds_with_provenance_and_units(fmu, tmp_path):
    """kpi --seeds 1,2 against the same command run for seed 1 and for seed 2 (the mean and the
    sample standard deviation of the two, numpy); the file says what made it."""
    common = ["kpi", "--fmu", fmu, "--preset", "front=car_front,rear=car_rear", "--set", "rear.c_ls_rebound=4200",
              "--case", "mod:n=2", "--speeds", "20", "--time", "1.5", "--road-class", "D", "--workers", "1",
              "--no-progress"]
    assert main(common + ["--seeds", "1,2", "--out", str(tmp_path / "k.csv")]) == 0
    for s in (1, 2):
        assert main(common + ["--seed", str(s), "--out", str(tmp_path / f"k{s}.csv")]) == 0
    meta, header, units, rows = _meta_and_rows(tmp_path / "k.csv")
    (row,) = rows
    singles = [_meta_and_rows(tmp_path / f"k{s}.csv")[3][0] for s in (1, 2)]
    assert all(r["n_seeds"] == "1" and r["a_wz_std"] == "nan" for r in singles)
    assert row["n_seeds"] == "2" and row["seeds"] == "1 2"
    corners = ("FL", "FR", "RL", "RR")
    keys = ["a_wz", "vdv_z", "tyre_load_rms_max"] + [f"{k}_{c}" for c in corners for k in
                                                      ("travel_rms", "travel_peak", "tyre_load_rms")]
    for k in keys:
        x = np.array([float(r[k]) for r in singles])
        assert float(row[k]) == pytest.approx(float(np.mean(x)), rel=1e-9), k
        assert float(row[f"{k}_std"]) == pytest.approx(float(np.std(x, ddof=1)), rel=1e-8), k
        assert float(row[f"{k}_std"]) > 0, k
    # provenance: the FMU's GUID from its modelDescription.xml, the presets, every --set, the road
    assert meta["command"] == "quartercar kpi"
    assert f"guid {_guid(fmu)}" in meta["fmu"]
    assert meta["preset"] == "front=car_front,rear=car_rear" and meta["set"] == "rear.c_ls_rebound=4200"
    assert meta["road"].startswith("ISO 8608 class D, seed(s) 1 2, left/right independent")
    assert meta["speed"] == "20 m/s" and meta["duration"] == "1.5 s per run"
    assert "t_start, t_end" in meta["window"] and "ddof = 1" in meta["statistics"]
    assert meta["rig"].startswith("quartercar ")
    # units, one per column
    u = dict(zip(header, units))
    assert units[0].startswith("#")
    assert (u["a_wz"], u["vdv_z"], u["tyre_load_rms_max"], u["t_start"], u["speed"]) == (
        "[m/s^2]", "[m/s^1.75]", "[N]", "[s]", "[m/s]")
    for c in corners:
        assert (u[f"travel_rms_{c}"], u[f"travel_peak_{c}"], u[f"tyre_load_rms_{c}"], u[f"tyre_load_rms_rel_{c}"],
                u[f"travel_rms_{c}_std"], u[f"damper_energy_{c}"]) == ("[m]", "[m]", "[N]", "[-]", "[m]", "[J]"), c


def test_fullcar_files_say_what_made_them(fmu, tmp_path):
    out, kp = tmp_path / "fc.csv", tmp_path / "k.csv"
    assert main(["fullcar", "--fmu", fmu, "--preset", "car_rear", "--set", "m_s=1450", "--set", "FL.c_ls_rebound=4100",
                 "--time", "0.3", "--speed", "12", "--seed", "5", "--road-class", "B", "--out", str(out),
                 "--kpi-out", str(kp), "--no-progress"]) == 0
    for path in (out, kp):
        meta, header, units, rows = _meta_and_rows(path)
        assert f"guid {_guid(fmu)}" in meta["fmu"], path
        assert meta["preset"] == "car_rear" and meta["set"] == "m_s=1450; FL.c_ls_rebound=4100", path
        assert meta["road"].startswith("ISO 8608 class B, seed(s) 5,"), path
        assert meta["speed"] == "12 m/s" and meta["duration"] == "0.3 s per run", path
        assert len(units) == len(header)
    meta, header, units, rows = _meta_and_rows(out)
    u = dict(zip(header, units))
    name = header[1].split(":")[0]
    assert header[0] == "t" and units[0] == "#[s]"
    for c in ("FL", "FR", "RL", "RR"):
        assert (u[f"{name}:{c}:s_rel"], u[f"{name}:{c}:v_rel"], u[f"{name}:{c}:f"], u[f"{name}:{c}:valve"]) == (
            "[m]", "[m/s]", "[N]", "[-]")
    assert u[f"{name}:a_z_seat"] == "[m/s^2]" and u[f"{name}:theta"] == "[rad]"
    assert "cases" in meta and name in meta["cases"]


def test_a_written_road_says_what_made_it_and_reads_back(tmp_path):
    from quartercar import roads
    p = tmp_path / "road.csv"
    assert main(["road", "--road-class", "E", "--seed", "9", "--lr", "0.5", "--length", "30", "--out", str(p)]) == 0
    meta, header, units, rows = _meta_and_rows(p)
    assert meta["command"] == "quartercar road" and "fmu" not in meta
    assert meta["road"].startswith("ISO 8608 class E, seed(s) 9, left/right 0.5")
    assert header == ["s", "z_left", "z_right"] and units == ["#[m]", "[m]", "[m]"]
    road = roads.road_from_csv(str(p))
    # numpy's loadtxt with comments="#" reads the data after the header
    g = np.loadtxt(p, delimiter=",", comments="#", skiprows=[i for i, x in enumerate(p.read_text().splitlines())
                                                               if not x.startswith("#")][0] + 1)
    assert g.shape == (len(rows), 3)
    s = np.array([float(r["s"]) for r in rows])
    zl = np.array([float(r["z_left"]) for r in rows])
    assert np.asarray(road.left.z(s[::50])) == pytest.approx(zl[::50], abs=1e-12)
    # an error names the line of the file
    lines = p.read_text().splitlines()
    bad = len(lines) - 1
    lines[bad] = "x,0,0"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(roads.RoadCsvError, match=f"line {bad + 1}:"):
        roads.road_from_csv(str(p))


# --------------------------------------------------------------------------- docs/vehicle.md "How much road"
SPREAD = pathlib.Path(__file__).resolve().parent / "data" / "seed_spread_per_seed.csv"
DOCS = pathlib.Path(__file__).resolve().parents[2] / "docs" / "vehicle.md"


def _spread_rows():
    with open(SPREAD, newline="") as fh:
        return [{k: (v if k == "relief" else float(v)) for k, v in r.items()} for r in csv.DictReader(fh)]


def test_the_seed_spread_table_of_docs_vehicle_md_is_the_kept_run():
    """The relative sample standard deviation of one seed's KPI (numpy, ddof = 1) and of a mean over
    4 seeds, from the KPIs of every seed kept from scripts/seed_spread.py's run, as printed."""
    rows = _spread_rows()
    assert sorted({r["seed"] for r in rows}) == list(range(1, 17))
    text = DOCS.read_text()
    table = {}
    for line in text.splitlines():
        m = re.match(r"\| (\d+) \| `(\w+)` \| ([\d.]+) % \| ([\d.]+) % \| ([\d.]+) % \| ([\d.]+) % \|$", line)
        if m:
            table[(float(m[1]), m[2])] = [float(x) for x in m.groups()[2:]]
    assert len(table) == 12
    for (T, key), printed in table.items():
        got = []
        for relief in ("False", "True"):
            x = np.array([r[key] for r in rows if r["relief"] == relief and r["T"] == T])
            assert len(x) == 16
            rel = np.std(x, ddof=1) / np.mean(x)
            got += [100 * rel, 100 * rel / 2]
        for g, p in zip(got, printed):
            assert abs(g - p) <= 0.05 + 1e-9, (T, key, g, p)
    # the choice the text states: 20 s x 4 seeds keeps every headline KPI's mean within 1.6 % (<= 3 %)
    worst = max(max(v[1], v[3]) for (T, _), v in table.items() if T == 20)
    assert worst == 1.6 and "at most 1.6 %" in text and "`--time 20 --seeds 1-4`" in text


def test_two_seeds_of_the_kept_run_are_reproduced(fmu):
    """Seeds 3 and 11 (relief valves on) rerun as scripts/seed_spread.py runs them: the kept KPIs
    for every T within 1e-6 (the integrator's last digits may differ by CPU)."""
    import seed_spread
    rows = _spread_rows()
    got = seed_spread.seed_kpis([3, 11], fmu, relief=True)
    for (seed, T), k in got.items():
        (want,) = [r for r in rows if r["relief"] == "True" and r["seed"] == seed and r["T"] == T]
        for key in seed_spread.KPIS:
            assert k[key] == pytest.approx(want[key], rel=1e-6), (seed, T, key)


# --------------------------------------------------------------------------- the car-sized results quoted
def _within(x, printed, digits):
    """x rounds to the printed value (half a unit of its last digit, a 1e-4 margin)."""
    return abs(x - printed) <= 0.5 * 10.0 ** -digits * (1 + 1e-4) + 1e-12


def test_the_car_results_of_docs_vehicle_md_and_the_readme(fmu):
    """docs/vehicle.md "What the figures show" and README's headline: the vehicle-figures settings
    (class C, independent tracks, 20 m/s, 20 s, seeds 1-4, rtol 1e-5, h <= 4 ms), the car presets."""
    corners = VS.preset_corners()
    by = {c.name: c for c in VS.car_cases(corners) + VS.car_tradeoff_cases(corners)}
    road = {"kind": "iso", "class": "C", "lr": "independent", "length": 650.0}
    opts = {"rtol": 1e-5, "atol_rel": 1e-5, "kinks": False, "h_max": 4e-3}
    names = ["car_conv", "car_mod_split", "car_mod_eq11", "car_mod_split_F0.5x", "car_mod_split_F2x"]
    pts = [(by[n], road, 20.0, 20.0, opts, False) for n in names]
    rows = dict(zip(names, VS.seed_sweep(pts, [1, 2, 3, 4], fmu, n_workers=1, progress=False)))
    conv, split, eq11 = rows["car_conv"], rows["car_mod_split"], rows["car_mod_eq11"]
    assert all(r["n_seeds"] == 4 for r in rows.values())
    assert _within(split["a_wz"], 0.76, 2) and _within(split["a_wz_std"], 0.02, 2)
    assert _within(conv["a_wz"], 1.03, 2) and _within(conv["a_wz_std"], 0.04, 2)
    assert _within(split["tyre_load_rms_rel_max"], 0.234, 3) and _within(conv["tyre_load_rms_rel_max"], 0.224, 3)
    assert _within(1e3 * split["travel_rms_max"], 13.6, 1) and _within(1e3 * conv["travel_rms_max"], 10.8, 1)
    assert _within(eq11["a_wz"], 0.75, 2) and _within(eq11["tyre_load_rms_rel_max"], 0.238, 3)
    half, double = rows["car_mod_split_F0.5x"], rows["car_mod_split_F2x"]
    assert _within(half["a_wz"], 0.64, 2) and _within(half["tyre_load_rms_rel_max"], 0.274, 3)
    assert _within(double["a_wz"], 0.95, 2) and _within(double["tyre_load_rms_rel_max"], 0.224, 3)
    # the split form's unlimited foot-orifice part with the presets' a2 (presets/README.md values)
    rho, A_R, Cd1, a2 = 850.0, 3.1416e-4, 0.7, 2.12e-5
    assert rho * A_R ** 3 / (2 * Cd1 ** 2 * a2 ** 2) == pytest.approx(60, abs=0.5)
    text = DOCS.read_text()
    for quoted in ("a_wz 0.76 ± 0.02 against\n1.03 ± 0.04 m/s²", "ratio 0.234 against 0.224",
                   "13.6 against 10.8 mm RMS", "a_wz 0.75 against 0.76 m/s², ratio 0.238 against 0.234", "≈ 60 N s²/m²",
                   "0.64 m/s² at a tyre-load ratio of 0.274, twice the forces 0.95 m/s² at 0.224"):
        assert quoted in text, quoted
    readme = (DOCS.parents[1] / "README.md").read_text()
    assert "relief valves on give a_wz 0.76 m/s² against 1.03 m/s²\n  with them off, at a dynamic tyre-load ratio of " \
           "0.234 against 0.224" in readme


@pytest.mark.parametrize("argv,words", [
    (["--seeds", "3-1"], ["--seeds 3-1", "A <= B"]),
    (["--seeds", "1,x"], ["--seeds 1,x", "'x'"]),
    (["--seeds", "1-2", "--seed", "4"], ["--seed and --seeds exclude each other"]),
    (["--seeds", "1-2", "--road", "bump"], ["--seeds cannot be used with --road bump"]),
])
def test_bad_seeds_get_one_line(fmu, capsys, argv, words):
    try:
        rc = main(["kpi", "--fmu", fmu, "--speeds", "20", "--time", "1", "--workers", "1", "--no-progress", *argv])
    except SystemExit as e:
        rc = e.code
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)
