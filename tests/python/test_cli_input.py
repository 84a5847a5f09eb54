"""The CLI checks its input before any simulation (issue 19, item 4).

Every bad input runs through the real entry point (`python -m quartercar ...` in a subprocess) and
must end with a non-zero exit status and exactly one line on stderr (never a traceback, never a
hang: each run has a timeout) that names the option or parameter, the value and what is allowed.
The expected texts are written here by hand (the allowed ranges as documented), not taken from
the code. Valid inputs still run. The integrator's no-progress guards and the FMU's refusals are
checked on the Python API too.
"""
import dataclasses
import math
import os
import pathlib
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TIMEOUT = 120


@pytest.fixture(scope="module")
def fmu(hd_fmu_path):
    return str(hd_fmu_path)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli_input")
    (d / "bad_value.csv").write_text("t,x_i\n0,0\n0.1,abc\n0.2,0\n")
    (d / "nan.csv").write_text("t,x_i\n0,0\n0.1,nan\n0.2,0\n")
    (d / "distance.csv").write_text("s,z\n0,0\n1,0.01\n2,0\n")
    (d / "not_a_zip.fmu").write_text("this is not an FMU\n")
    (d / "folder").mkdir()
    return d


def run(args, timeout=TIMEOUT, env_extra=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "rig"))
    env.pop("QUARTERCAR_TRACEBACK", None)
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "quartercar"] + [str(a) for a in args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def one_line_refusal(p, *expected):
    """Non-zero exit, one stderr line, no traceback, every expected text in the line."""
    lines = p.stderr.splitlines()
    assert p.returncode != 0, (p.returncode, p.stdout[-2000:], p.stderr[-2000:])
    assert "Traceback" not in p.stderr, p.stderr[-3000:]
    assert len(lines) == 1, p.stderr[-3000:]
    line = lines[0]
    for e in expected:
        assert e in line, f"{e!r} not in {line!r}"
    assert "[ERROR]" not in p.stdout, p.stdout  # the FMU's own log line is in the message, not beside it
    return line


# (args, expected texts); {fmu}, {d} are filled in. Every case is refused before any simulation.
CASES = {
    # ---- the cases of issue 19
    "misspelt corner prefix": (["fullcar", "--set", "FX.nu=5"],
                               ["--set FX.nu=5", "unknown prefix 'FX'", "front.", "rear.", "F.", "R.", "FL.", "FR.",
                                "RL.", "RR."]),
    "negative unsprung mass (hung)": (["fullcar", "--set", "m_uf=-45"], ["--set m_uf=-45", "m_uf = -45", "(0, inf)", "kg"]),
    "negative pitch inertia (ran)": (["fullcar", "--set", "I_y=-2520"], ["--set I_y=-2520", "I_y = -2520", "(0, inf)",
                                                                          "kg m2"]),
    "negative sprung mass (traceback on m)": (["fullcar", "--set", "m_s=-1400"],
                                              ["--set m_s=-1400", "m_s = -1400", "(0, inf)", "kg"]),
    "FMU refuses a1=0": (["fullcar", "--set", "a1=0"], ["--set a1=0", "a1 = 0", "(0, inf)", "m2"]),
    "FMU refuses A_R >= A_P": (["fullcar", "--set", "A_R=0.01"], ["--set A_R=0.01", "A_R = 0.01", "A_P", "(0, A_P)"]),
    "FMU refuses A_R (sweep)": (["sweep", "--case", "mod:n=2", "--set", "A_R=0.01", "--freqs", "2"],
                                ["--set A_R=0.01", "(0, A_P)"]),
    "FMU refuses a1 in a case spec (bump)": (["bump", "--case", "mod:n=2,a1=0"], ["case 'mod:n=2,a1=0'", "a1=0", "(0, inf)"]),
    "FMU refuses a corner's a1": (["fullcar", "--set", "RL.a1=0"], ["--set RL.a1=0", "(0, inf)", "m2"]),
    "FMU refuses a1 (claims)": (["claims", "--set", "a1=0", "--out", "{d}/c.md"], ["--set a1=0", "(0, inf)"]),
    "FMI 3.0 FMU refuses A_R": (["bump", "--fmu", "{fmu3}", "--case", "mod:n=2", "--set", "A_R=0.01"],
                                ["--set A_R=0.01", "fmi3ExitInitializationMode", "(0, A_P)"]),
    "missing road CSV": (["fullcar", "--road-csv", "{d}/absent.csv"], ["--road-csv", "absent.csv", "cannot be read"]),
    "missing road CSV (bump)": (["bump", "--case", "mod:n=2", "--road-csv", "{d}/absent.csv"], ["--road-csv", "absent.csv"]),
    "--fmu not a zip": (["fullcar", "--fmu", "{d}/not_a_zip.fmu"], ["--fmu", "not_a_zip.fmu", "not an FMU", "zip"]),
    "--fmu absent": (["sweep", "--case", "mod:n=2", "--fmu", "{d}/absent.fmu"], ["--fmu", "absent.fmu", "no such file"]),
    "--fmu another model": (["bump", "--case", "mod:n=2", "--fmu", "{body}"], ["--fmu", "QuarterCarBody", "not the HydraulicDamper FMU"]),
    "$HYDRAULIC_DAMPER_FMU not a zip": (["bump", "--case", "mod:n=2", "--fmu", ""], ["HYDRAULIC_DAMPER_FMU=", "not an FMU"]),
    "negative time": (["fullcar", "--time", "-1"], ["--time", "-1", "(0, 3600] s"]),
    "negative road length": (["road", "--length", "-5", "--out", "{d}/r.csv"], ["--length", "-5", "(0, 10000] m"]),
    "bad road-CSV value": (["fullcar", "--road-csv", "{d}/bad_value.csv"], ["--road-csv", "column 'x_i'", "line 3", "'abc'",
                                                                            "not a finite number"]),
    # ---- other bad values a new user tries
    "unknown --set name": (["bump", "--case", "mod:n=2", "--set", "nosuch=1"], ["--set nosuch=1", "unknown parameter",
                                                                                  "reliefSplit", "m_s"]),
    "unknown vehicle. name": (["fullcar", "--set", "vehicle.nu=1"], ["--set vehicle.nu=1", "unknown vehicle parameter", "m_s"]),
    "no KEY=VALUE": (["fullcar", "--set", "nu"], ["--set nu", "KEY=VALUE"]),
    "empty key": (["fullcar", "--set", "=1"], ["--set =1", "KEY=VALUE"]),
    "non-numeric vehicle value": (["fullcar", "--set", "m_s=heavy"], ["--set m_s=heavy", "m_s", "a number"]),
    "NaN vehicle value": (["fullcar", "--set", "k_sf=nan"], ["--set k_sf=nan", "not a finite number", "(0, inf)", "N/m"]),
    "inf vehicle value": (["bump", "--case", "mod:n=2", "--set", "m_s=inf"], ["--set m_s=inf", "not a finite number", "(0, inf)"]),
    "zero tyre stiffness": (["bump", "--case", "mod:n=2", "--set", "k_t=0"], ["--set k_t=0", "k_t = 0", "(0, inf)", "N/m"]),
    "negative anti-roll bar": (["fullcar", "--set", "k_arb_f=-1"], ["--set k_arb_f=-1", "[0, inf)", "N/m"]),
    "seat off the body": (["fullcar", "--set", "seat_x=3"], ["--set seat_x=3", "seat_x = 3", "[-b, a] = [-1.5, 1.2]", "m"]),
    "CG behind the seat": (["fullcar", "--set", "a=0.05"], ["--set a=0.05", "seat_x = 0.1", "[-b, a] = [-1.5, 0.05]"]),
    "SDOF mass": (["sweep", "--model", "sdof", "--case", "mod:n=2", "--set", "vehicle.m=-1", "--freqs", "2"],
                  ["--set vehicle.m=-1", "m = -1", "(0, inf)", "kg"]),
    "NaN FMU value": (["fullcar", "--set", "nu=nan"], ["--set nu=nan", "not a finite number", "[0, inf]"]),
    "FMU value below its min": (["fullcar", "--case", "mod:nu=-1"], ["case 'mod:nu=-1'", "nu = -1", "[0, inf]"]),
    "non-integer n": (["fullcar", "--set", "n=2.5"], ["--set n=2.5", "Integer", "[1, inf]"]),
    "bad Boolean": (["fullcar", "--set", "lift_off=maybe"], ["--set lift_off=maybe", "Boolean"]),
    "corner prefix on a vehicle parameter": (["fullcar", "--set", "FL.m_uf=30"], ["--set FL.m_uf=30", "m_uf"]),
    "corner prefix on the quarter car": (["bump", "--case", "mod:n=2", "--set", "FL.nu=1"], ["--set FL.nu=1", "full-car"]),
    "unknown preset": (["bump", "--case", "mod:n=2", "--preset", "nosuch"], ["preset 'nosuch'", "available", "paper_conventional_n2"]),
    "preset not XML": (["bump", "--case", "mod:n=2", "--preset", "{d}/bad_value.csv"], ["bad_value.csv", "not a readable XML"]),
    "empty case": (["fullcar", "--case", ""], ["case ''", "conv or mod"]),
    "case kind": (["bump", "--case", "stiff:n=2"], ["case 'stiff:n=2'", "conv or mod"]),
    "case without =": (["bump", "--case", "mod:n"], ["case 'mod:n'", "KEY=VALUE"]),
    "case with ;": (["bump", "--case", "mod:n=2;nu=1"], ["case 'mod:n=2;nu=1'", "Integer"]),
    "non-numeric time": (["fullcar", "--time", "abc"], ["--time", "'abc'", "(0, 3600] s"]),
    "NaN time": (["kpi", "--time", "nan"], ["--time", "nan", "(0, 3600] s"]),
    "zero speed": (["fullcar", "--speed", "0"], ["--speed", "0", "(0, 100] m/s"]),
    "huge speed": (["fullcar", "--speed", "1e9"], ["--speed", "1e9", "(0, 100] m/s"]),
    "zero rtol": (["fullcar", "--rtol", "0"], ["--rtol", "0", "[1e-10, 0.1]"]),
    "dt-out too long": (["fullcar", "--dt-out", "5"], ["--dt-out", "5", "(0, 1] s"]),
    "too many samples": (["fullcar", "--dt-out", "1e-9"], ["--time 5", "--dt-out 1e-09", "1000000"]),
    "negative seed": (["fullcar", "--seed", "-1"], ["--seed", "-1", "[0, inf)"]),
    "unknown road class": (["fullcar", "--road-class", "Z"], ["--road-class Z", "A, B, C, D, E, F, G, H"]),
    "left/right correlation": (["fullcar", "--lr", "2"], ["--lr 2", "[-1, 1]"]),
    "road too long": (["fullcar", "--speed", "100", "--time", "200"], ["--speed 100", "--time 200", "10000 m"]),
    "event value": (["fullcar", "--road", "bump", "--event", "h=abc"], ["--event h=abc", "h must be > 0"]),
    "event depth": (["fullcar", "--road", "pothole", "--event", "depth=-0.04"], ["--event depth=-0.04", "> 0"]),
    "event name": (["fullcar", "--road", "bump", "--event", "x=1"], ["--event x=1", "h, s0"]),
    "event beyond the run": (["fullcar", "--road", "pothole", "--event", "s0=500"], ["--event s0=500", "100 m", "--speed 20"]),
    "unknown road": (["fullcar", "--road", "cobbles"], ["--road", "'cobbles'", "iso", "pothole"]),
    "empty speeds": (["kpi", "--speeds", ""], ["--speeds", "(0, 100] m/s"]),
    "empty speed item": (["kpi", "--speeds", "10,,20"], ["--speeds 10,,20", "empty item"]),
    "non-numeric speed": (["kpi", "--speeds", "10,fast"], ["--speeds 10,fast", "'fast'", "(0, 100] m/s"]),
    "zero workers": (["kpi", "--workers", "0"], ["--workers", "0", "[1, 64]"]),
    "too many workers": (["sweep", "--case", "mod:n=2", "--workers", "1000"], ["--workers", "1000", "[1, 64]"]),
    "scheduler address": (["kpi", "--scheduler", "localhost"], ["--scheduler localhost", "tcp://HOST:PORT"]),
    "scheduler unreachable": (["kpi", "--scheduler", "tcp://127.0.0.1:1"], ["--scheduler tcp://127.0.0.1:1", "cannot connect"]),
    "empty freqs": (["sweep", "--case", "mod:n=2", "--freqs", ""], ["--freqs", "(0, 100] Hz"]),
    "zero frequency": (["sweep", "--case", "mod:n=2", "--freqs", "0,2"], ["--freqs 0,2", "0 is outside", "(0, 100] Hz"]),
    "fmin above fmax": (["sweep", "--case", "mod:n=2", "--fmin", "5", "--fmax", "1"], ["--fmin 5", "--fmax 1"]),
    "zero nfreq": (["sweep", "--case", "mod:n=2", "--nfreq", "0"], ["--nfreq", "0", "[1, 10000]"]),
    "zero tol": (["sweep", "--case", "mod:n=2", "--tol", "0"], ["--tol", "0", "(0, 1)"]),
    "negative t-max": (["sweep", "--case", "mod:n=2", "--t-max", "-1"], ["--t-max", "-1", "(0, 3600] s"]),
    "unknown model": (["sweep", "--case", "mod:n=2", "--model", "bike"], ["--model", "'bike'", "quartercar", "sdof"]),
    "no case": (["sweep"], ["--case"]),
    "too stiff to integrate": (["sweep", "--case", "mod:n=2", "--set", "m_u=1e-9", "--freqs", "2"],
                               ["--set m_u=1e-9", "explicit steps", "200000"]),
    "bump time": (["bump", "--case", "mod:n=2", "--bump-time", "0"], ["--bump-time", "0", "(0, 100] s"]),
    "bump height": (["bump", "--case", "mod:n=2", "--bump-h", "nan"], ["--bump-h", "nan", "(0, inf)"]),
    "quarter car needs a time-based CSV": (["bump", "--case", "mod:n=2", "--road-csv", "{d}/distance.csv"],
                                           ["--road-csv", "'t' [s]", "'x_i' [m]"]),
    "NaN in a road CSV": (["bump", "--case", "mod:n=2", "--road-csv", "{d}/nan.csv"], ["column 'x_i'", "line 3", "'nan'"]),
    "unknown figure": (["figures", "--only", "fig99", "--out", "{d}/fig"], ["--only fig99", "'fig99'", "fig03", "fig_fv"]),
    "bad refine": (["figures", "--refine", "11:10:0.05", "--out", "{d}/fig"], ["--refine 11:10:0.05", "a <= b"]),
    "refine syntax": (["claims", "--refine", "10.9-11.4", "--out", "{d}/c.md"], ["--refine 10.9-11.4", "a:b:step"]),
    "missing --rows": (["claims", "--rows", "{d}/absent.csv", "--out", "{d}/c.md"], ["--rows", "absent.csv", "no such file"]),
    "--rows not a sweep CSV": (["claims", "--rows", "{d}/distance.csv", "--freqs", "1", "--refine", "", "--out", "{d}/c.md"],
                               ["--rows", "distance.csv", "not a sweep CSV"]),
    "output is a folder": (["fullcar", "--out", "{d}/folder"], ["--out", "folder", "a folder"]),
    "output cannot be written": (["bump", "--case", "mod:n=2", "--out", "/proc/x/y.csv"], ["--out /proc/x/y.csv", "cannot be written"]),
    "half car with a corner": (["fullcar", "--half", "--set", "FL.nu=2"], ["FL", "half car", "F and R"]),
    "road length of the road command": (["road", "--road-length", "1e6", "--out", "{d}/r.csv"], ["--road-length", "(0, 10000] m"]),
    "road sampling": (["road", "--ds", "0", "--out", "{d}/r.csv"], ["--ds", "0", "(0, 10] m"]),
    "road too many terms": (["road", "--length", "10000", "--ds", "0.01", "--out", "{d}/r.csv"], ["--length 10000", "--ds 0.01"]),
    "vehicle-figures psd speed": (["vehicle-figures", "--psd-speed", "25", "--out", "{d}/vf"], ["--psd-speed 25", "--speeds"]),
    "vehicle-figures road class": (["vehicle-figures", "--road-class", "K", "--out", "{d}/vf"], ["--road-class K", "A, B"]),
}

# the semi-active control options (docs/vehicle.md "Semi-active control": gains in [0, 1e6] N*s/m,
# u_min <= u_max in the FMU's u_orifice range [0.05, 2], a sample period in [0, 0.1] s, 0 = every
# step); each on both commands that take them
CONTROL = {
    "unknown law": (["--control", "sky"], ["--control", "'sky'", "skyhook", "groundhook", "hybrid"]),
    "gain with passive": (["--control", "passive", "--sky-gain", "100"], ["--sky-gain", "--control passive"]),
    "limit without control": (["--u-min", "0.5"], ["--u-min", "no --control", "skyhook, groundhook or hybrid"]),
    "ground gain with skyhook": (["--control", "skyhook", "--ground-gain", "10"], ["--ground-gain", "--control skyhook"]),
    "sky gain with groundhook": (["--control", "groundhook", "--sky-gain", "10"], ["--sky-gain", "--control groundhook"]),
    "negative sky gain": (["--control", "skyhook", "--sky-gain", "-5"], ["--sky-gain", "-5", "[0, 1e+06]"]),
    "negative ground gain": (["--control", "hybrid", "--ground-gain", "-0.001"], ["--ground-gain", "-0.001", "[0, 1e+06]"]),
    "gain not a number": (["--control", "hybrid", "--ground-gain", "abc"], ["--ground-gain", "'abc'", "not a finite number"]),
    "u_min below the FMU's range": (["--control", "skyhook", "--u-min", "0.01"], ["--u-min", "0.01", "[0.05, 2]"]),
    "u_max above the FMU's range": (["--control", "skyhook", "--u-max", "2.5"], ["--u-max", "2.5", "[0.05, 2]"]),
    "u_min above u_max": (["--control", "skyhook", "--u-min", "1.5", "--u-max", "1"],
                          ["--u-min 1.5", "--u-max 1", "u_min <= u_max", "[0.05, 2]"]),
    "negative period": (["--control", "skyhook", "--control-period", "-0.001"], ["--control-period", "-0.001", "[0, 0.1]"]),
    "NaN period": (["--control", "skyhook", "--control-period", "nan"], ["--control-period", "nan", "[0, 0.1]"]),
    "period above 0.1 s": (["--control", "groundhook", "--control-period", "0.5"], ["--control-period", "0.5", "[0, 0.1]"]),
}
CASES.update({f"control: {name} ({cmd})": ([cmd, *args], expected) for name, (args, expected) in CONTROL.items()
              for cmd in ("fullcar", "kpi")})


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_input_is_one_clear_line(name, fmu, files):
    args, expected = CASES[name]
    fill = {"fmu": fmu, "fmu3": str(pathlib.Path(fmu).with_name("HydraulicDamper-fmi3.fmu")), "d": files,
            "body": str(pathlib.Path(fmu).with_name("QuarterCarBody.fmu"))}
    args = [a.format(**fill) for a in args]
    env = {}
    if "--fmu" in args and args[args.index("--fmu") + 1] == "":
        i = args.index("--fmu")
        del args[i:i + 2]
        env["HYDRAULIC_DAMPER_FMU"] = str(files / "not_a_zip.fmu")
    elif "--fmu" not in args and args[0] != "road":
        args += ["--fmu", fmu]
    for need in ("{fmu3}", "{body}"):
        if need in " ".join(CASES[name][0]) and not os.path.isfile(fill[need.strip("{}")]):
            pytest.skip(f"{fill[need.strip('{}')]} not built")
    out = None
    if "--out" not in args:
        out = files / ("out_" + "".join(c if c.isalnum() else "_" for c in name) + ".csv")
        args += ["--out", str(out)]
    if args[0] != "road":
        args.append("--no-progress")
    t0 = time.perf_counter()
    p = run(args, env_extra=env)
    one_line_refusal(p, *expected)
    assert p.returncode == 2, p.stderr  # refused as input, before any simulation
    assert out is None or not out.exists(), out  # and nothing written
    assert time.perf_counter() - t0 < 60
    if name == "bad road-CSV value":
        assert p.stderr.count("road CSV") == 1, p.stderr  # the prefix once
    if name.startswith("negative sprung mass"):
        assert "parameter m " not in p.stderr  # the CLI's own parameter, not the damper's m derived from it


def test_road_command_with_negative_length_writes_nothing(files):
    out = files / "neg.csv"
    p = run(["road", "--length", "-5", "--out", out])
    one_line_refusal(p, "--length", "-5")
    assert not out.exists()
    assert "invalid value" not in p.stderr


# --------------------------------------------------------------------------- valid inputs still run
def test_valid_runs(fmu, files):
    p = run(["road", "--length", "20", "--no-progress", "--out", files / "road.csv"])
    assert p.returncode == 0 and p.stderr == "", p.stderr
    rows = [r for r in (files / "road.csv").read_text().splitlines() if not r.startswith("#")]
    assert rows[0] == "s,z_left,z_right" and len(rows) == 1 + 401  # 0 to 20 m every 5 cm
    p = run(["fullcar", "--fmu", fmu, "--time", "0.05", "--set", "fl.nu=1.2", "--set", "m_s=1500",
             "--set", "HydraulicDamper.reliefSplit=false", "--no-progress", "--out", files / "fc.csv"])
    assert p.returncode == 0 and p.stderr == "", p.stderr
    header = [r for r in (files / "fc.csv").read_text().splitlines() if not r.startswith("#")][0]
    assert "mod_n2_nu1.2@FL+nu1@FR+nu1@RL+nu1@RR_eq11:FL:f" in header.split(",")
    p = run(["bump", "--fmu", fmu, "--case", "conv:n=4", "--set", "m_s=400", "--bump-time", "0.05", "--no-progress",
             "--out", files / "b.csv"])
    assert p.returncode == 0 and p.stderr == "", p.stderr


def test_help_lists_the_declared_ranges():
    from quartercar.model import SDOF, QuarterCar
    from quartercar.vehicle import FullCar
    from quartercar.vehicle_params import TABLES
    # one table per model, with exactly the model's fields
    for cls in (QuarterCar, SDOF, FullCar):
        assert list(TABLES[cls.__name__]) == [f.name for f in dataclasses.fields(cls)], cls
    p = run(["fullcar", "--help"])
    assert p.returncode == 0
    text = " ".join(p.stdout.split())
    for expect in ("I_y pitch inertia [kg m2], default 2520; allowed (0, inf)",
                   "k_arb_f front anti-roll bar rate [N/m], default 0; allowed [0, inf)",
                   "seat_x driver's seat forward of the CG (over the body) [m], default 0.1; allowed [-b, a]"):
        assert expect in text, expect
    p = run(["bump", "--help"])
    assert "m_u unsprung mass [kg], default 36; allowed (0, inf)" in " ".join(p.stdout.split())


# --------------------------------------------------------------------------- the Python API
def test_fullcar_refuses_out_of_range_parameters():
    from quartercar.vehicle import FullCar
    from quartercar.vehicle_params import VehicleParameterError
    for kw in ({"I_y": -2520.0}, {"m_uf": 0.0}, {"b": -1.0}, {"seat_y": 0.9}, {"k_tr": math.nan}):
        with pytest.raises(VehicleParameterError, match=list(kw)[0]):
            FullCar(**kw)
    assert FullCar(seat_y=0.775).seat_y == 0.775  # the edge of the track (track_f/2) is allowed


def test_fmu_refusal_names_the_parameter_and_the_instance_recovers(fmu):
    from quartercar.fmu_master import FmuDamper, FmuParameterError
    from quartercar.fmu_params import FmuParams
    d = FmuDamper(fmu, FmuParams.make())
    ref = d.force(0.01, 0.2)
    with pytest.raises(FmuParameterError) as e:
        d.configure(FmuParams.make(A_R=0.01))
    assert e.value.function == "fmi2ExitInitializationMode"
    assert any("A_R = 0.01" in m and "A_P" in m for m in e.value.messages), e.value.messages
    with pytest.raises(FmuParameterError, match="a1 = 0"):
        d.configure(FmuParams.make(a1=0.0))
    d.configure(FmuParams.make())  # reset after the refusal: the same instance works again
    assert d.force(0.01, 0.2) == ref
    d.close()


def _unchecked_car(**kw):
    """A FullCar that skips the range check (to drive the integrator into its guards)."""
    from quartercar.vehicle import FullCar
    car = FullCar.__new__(FullCar)
    for f in dataclasses.fields(FullCar):
        object.__setattr__(car, f.name, kw.get(f.name, f.default))
    return car


@pytest.mark.parametrize("kw,why", [
    ({"m_uf": -45.0}, "was rejected"),  # rejected at the smallest step (hung before)
    ({"I_y": -2520.0}, "diverged"),  # grows without bound (ran and printed nonsense before)
    ({"m_uf": 1e-5, "m_ur": 1e-5}, "trial steps advanced"),  # valid, but far too stiff: no progress
])
def test_vehicle_integrator_stops_when_it_cannot_progress(fmu, kw, why):
    from quartercar.fmu_master import FmuDamper
    from quartercar.roads import iso8608_road
    from quartercar.vehicle_master import IntegrationError, VehicleCoSimulation
    from quartercar.vehicle_study import VehicleCase
    car = _unchecked_car(**kw)
    dampers = [FmuDamper(fmu, p, instance_name=f"guard{j}")
               for j, p in enumerate(VehicleCase("x", (("n", 2), ("relief", True))).corner_params(car))]
    sim = VehicleCoSimulation(car, iso8608_road("C", 300.0, 0), 20.0, dampers, rtol=1e-5, atol_rel=1e-5)
    t0 = time.perf_counter()
    with pytest.raises(IntegrationError, match=why):
        sim.advance(5.0)
    assert time.perf_counter() - t0 < 30
    assert sim.t < 5.0
    for d in dampers:
        d.close()


def test_vehicle_integrator_step_budget(fmu):
    from quartercar.fmu_master import FmuDamper
    from quartercar.roads import iso8608_road
    from quartercar.vehicle import FullCar
    from quartercar.vehicle_master import IntegrationError, VehicleCoSimulation
    from quartercar.vehicle_study import VehicleCase
    car = FullCar()
    dampers = [FmuDamper(fmu, p, instance_name=f"budget{j}")
               for j, p in enumerate(VehicleCase("x", (("n", 2), ("relief", True))).corner_params(car))]
    sim = VehicleCoSimulation(car, iso8608_road("C", 300.0, 0), 20.0, dampers, max_steps=50)
    with pytest.raises(IntegrationError, match="50 trial steps"):
        sim.advance(1.0)
    for d in dampers:
        d.close()


def test_highest_frequency_of_the_quarter_car():
    """The a-priori stiffness estimate against the closed-form eigenvalues of the 2x2 problem."""
    from quartercar.cli_support import highest_frequency
    ms, mu, ks, kt, kg = 240.0, 36.0, 16000.0, 160000.0, 1000.0
    a, b, c = (ks + kg) / ms, (ks + kg + kt) / mu, (ks + kg) / math.sqrt(ms * mu)
    w2 = 0.5 * (a + b + math.sqrt((a - b) ** 2 + 4 * c * c))
    got = highest_frequency("QuarterCar", {"m_s": ms, "m_u": mu, "k_s": ks, "k_t": kt}, [kg])
    assert got == pytest.approx(math.sqrt(w2), rel=1e-12)
    assert highest_frequency("SDOF", {"m": 240.0, "k": 16000.0}, [1000.0]) == pytest.approx(math.sqrt(17000 / 240), rel=1e-15)


def test_claims_on_a_grid_whose_lowest_frequency_already_opens_the_valve(tmp_path):
    """A grid starting above the relief valves' opening (3 and 6 Hz: the modified damper differs
    from the conventional one already at 3 Hz) leaves no low-frequency band where the two agree:
    claim 4 says so and does not hold, instead of the command failing on the missing band."""
    out = tmp_path / "claims.md"
    # serial (--workers 1): the check is of claims' own messages, not of Dask's at shutdown
    p = run(["claims", "--freqs", "3,6", "--refine", "", "--bump-time", "0.5", "--no-progress", "--workers", "1",
             "--out", out])
    assert p.returncode == 0, p.stderr[-3000:]
    assert "Traceback" not in p.stderr
    row = next(line for line in out.read_text().splitlines() if line.startswith("| 4 |"))
    assert "not identical within 0.1 % even at the lowest frequency of the grid, 3 Hz" in row, row
    cells = [c.strip() for c in row.strip().strip("|").split("|")]
    assert cells[4] == "**no**", cells  # the default relief form's verdict
