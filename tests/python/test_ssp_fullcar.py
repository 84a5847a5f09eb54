"""The SSP package target/ssp/FullCar.ssp (FullCarBody.fmu + four HydraulicDamper.fmu, one per
corner) as built, in libcosim's SSP loader and in fmpy's simulate_ssp (through
scripts/ssp_tools.py, which applies the .ssd's parameter bindings), against the rig's full car
(`quartercar.vehicle_study.run_case`: rig/quartercar/vehicle.py's equations integrated by the
rig's own Dormand-Prince master, rtol 1e-8, with the same damper FMU per corner and the same
presets: car_front on FL and FR, car_rear on RL and RR).

Roads: the package's own binding (a 50 mm half-round bump on the left track, centre 0.5 m ahead
of the front axle, 5 m/s) and an ISO 8608 class C road (seed 1, independent left/right tracks,
20 m/s) fed to the body's inputs x_road_* (body rebound to full_car_road_inputs.ssv): in libcosim
by an override manipulator before each step, in fmpy by system-level input connectors; the road
heights per wheel are the rig's (`WheelInputs.at_scalar`), so both sides see the same road.

Both masters couple explicitly (Jacobi: each FMU steps with the others' outputs of the last
communication point), so the co-simulation converges to the rig at first order in the step.
Measured (2026-12-24; largest error over the 2 s run / largest value of the rig's signal),
libcosim at 0.1 ms in ERRORS_01, and after Richardson extrapolation of the 0.1 and 0.05 ms runs
(2 y(h/2) - y(h), which removes the first-order coupling error) in ERRORS_RICHARDSON; what
Richardson leaves is the damper's kinks (relief valves, the bump's edges). The bounds are 1.5x.
fmpy's run is the same coupling (ERRORS_01 bound too) and agrees with libcosim's to 1e-9 of the
rig signal's peak (measured 2.7e-11).
"""
import pathlib
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
sys.path.insert(0, str(ROOT / "rig"))
import ssp_tools as st  # noqa: E402

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
CORNERS = ("FL", "FR", "RL", "RR")
SIGNALS = ("a_z", "a_theta", "a_phi") + tuple(f"s_rel_{c}" for c in CORNERS)
STEP = 1e-4
T_END = 2.0
ROADS = {"bump": ({"kind": "bump", "side": "left", "h": 0.05, "s0": 0.5}, 5.0),
         "iso": ({"kind": "iso", "class": "C", "seed": 1, "lr": "independent", "length": 100.0}, 20.0)}
#: measured relative errors of the libcosim run at 0.1 ms against the rig
ERRORS_01 = {
    "bump": {"a_z": 4.68e-2, "a_theta": 4.18e-2, "a_phi": 4.59e-2,
             "s_rel_FL": 3.72e-3, "s_rel_FR": 3.23e-3, "s_rel_RL": 3.74e-3, "s_rel_RR": 2.53e-3},
    "iso": {"a_z": 1.92e-2, "a_theta": 2.68e-2, "a_phi": 3.94e-2,
            "s_rel_FL": 2.56e-3, "s_rel_FR": 2.29e-3, "s_rel_RL": 2.84e-3, "s_rel_RR": 3.23e-3},
}
#: ... and of the Richardson extrapolation of the runs at 0.1 and 0.05 ms
ERRORS_RICHARDSON = {
    "bump": {"a_z": 5.13e-3, "a_theta": 4.40e-3, "a_phi": 5.04e-3,
             "s_rel_FL": 4.14e-4, "s_rel_FR": 2.95e-4, "s_rel_RL": 1.48e-4, "s_rel_RR": 3.10e-4},
    "iso": {"a_z": 4.67e-3, "a_theta": 3.99e-3, "a_phi": 7.75e-3,
            "s_rel_FL": 2.46e-5, "s_rel_FR": 1.48e-5, "s_rel_RL": 2.53e-5, "s_rel_RR": 1.40e-5},
}
MARGIN = 1.5
#: ssp/full_car_bump.ssv as documented (docs/ssp.md): the rig's FullCar defaults, the bump
CAR = dict(m_s=1400.0, I_x=500.0, I_y=2520.0, a=1.2, b=1.5, track_f=1.55, track_r=1.55, m_uf=45.0, m_ur=40.0,
           k_sf=25000.0, k_sr=27000.0, k_tf=200000.0, k_tr=200000.0, k_arb_f=0.0, k_arb_r=0.0, seat_x=0.1,
           seat_y=0.37, g=9.81, lift_off=True)
BUMP_SET = dict(CAR, road=1, road_side=1, speed=5.0, bump_h=0.05, bump_s0=0.5)
INPUTS_SET = dict(CAR, road=0)


@pytest.fixture(scope="module")
def ssp():
    return st.ensure_built(st.FULLCAR_SSP)


def _values(data):
    out = {}
    for p in ET.fromstring(data).iter(f"{SSV}Parameter"):
        (e,) = list(p)
        kind = e.tag[len(SSV):]
        out[p.get("name")] = {"Real": float, "Integer": int, "Boolean": lambda x: x == "true"}[kind](e.get("value"))
    return out


def test_the_package_is_what_the_docs_describe(ssp):
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        files = {n: z.read(n) for n in z.namelist()}
    comps = {c.get("name"): c for c in root.iter(f"{SSD}Component")}
    assert set(comps) == {"body"} | {f"damper_{c}" for c in CORNERS}
    assert comps["body"].get("source") == "resources/FullCarBody.fmu"
    binds = {n: [b.get("source") for b in c.iter(f"{SSD}ParameterBinding")] for n, c in comps.items()}
    assert binds == {"body": ["resources/full_car_bump.ssv"],
                     "damper_FL": ["resources/car_front.ssv"], "damper_FR": ["resources/car_front.ssv"],
                     "damper_RL": ["resources/car_rear.ssv"], "damper_RR": ["resources/car_rear.ssv"]}
    for c in CORNERS:
        assert comps[f"damper_{c}"].get("source") == "resources/HydraulicDamper.fmu"
    conns = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in root.iter(f"{SSD}Connection")}
    want = set()
    for c in CORNERS:
        want |= {("body", f"s_rel_{c}", f"damper_{c}", "s_rel"), ("body", f"v_rel_{c}", f"damper_{c}", "v_rel"),
                 (f"damper_{c}", "f", "body", f"f_{c}")}
    assert conns == want
    # no unconnected input connector (fmpy's simulate_ssp would wire it to the previous connection's source)
    for comp in comps.values():
        for con in comp.iter(f"{SSD}Connector"):
            if con.get("kind") == "input":
                assert (comp.get("name"), con.get("name")) in {(e, n) for _, _, e, n in conns}, con.get("name")
    assert _values(files["resources/full_car_bump.ssv"]) == BUMP_SET
    assert _values(files["resources/full_car_road_inputs.ssv"]) == INPUTS_SET
    for n, data in files.items():
        if n.endswith(".ssv"):
            src = ROOT / ("ssp" if n.startswith("resources/full_car") else "presets") / n.split("/")[-1]
            assert data == src.read_bytes(), n
    assert files["resources/HydraulicDamper.fmu"] == (ROOT / "target/fmu/HydraulicDamper.fmu").read_bytes()
    assert files["resources/FullCarBody.fmu"] == (ROOT / "target/fmu/FullCarBody.fmu").read_bytes()


def _rig(road):
    from quartercar import vehicle_study as vs
    from quartercar.presets import load_preset
    from quartercar.vehicle import WheelInputs

    spec, speed = ROADS[road]
    case = vs.VehicleCase(name="car_presets", corners=(("front", tuple(load_preset("car_front").items())),
                                                       ("rear", tuple(load_preset("car_rear").items()))))
    r = vs.run_case(case, spec, speed, T_END, str(ROOT / "target/fmu/HydraulicDamper.fmu"),
                    options={"rtol": 1e-8, "h_max": 5e-4})
    ref = {"a_z": r.acc[:, 0], "a_theta": r.acc[:, 1], "a_phi": r.acc[:, 2]}
    for j, c in enumerate(CORNERS):
        ref[f"s_rel_{c}"] = r.s_rel[:, j]
    wheels = WheelInputs(r.car, vs.make_road(spec, speed), speed)
    return r.t, ref, (None if road == "bump" else (lambda t: wheels.at_scalar(t)[0]))


def _at(t_rig, t, series, step):
    """The co-simulation's samples at the rig's grid times (t = step, 2 step, ...)."""
    k = np.round(t_rig / step).astype(int) - 1
    assert np.allclose(t[k], t_rig, rtol=0, atol=1e-9)
    return {n: series[n][k] for n in SIGNALS}


def _errors(got, ref):
    return {n: float(np.max(np.abs(got[n] - ref[n])) / np.max(np.abs(ref[n]))) for n in SIGNALS}


@pytest.fixture(scope="module", params=list(ROADS))
def runs(request, ssp, tmp_path_factory):
    road = request.param
    t_rig, ref, road_fn = _rig(road)
    t_rig, ref = t_rig[1:], {n: v[1:] for n, v in ref.items()}  # t = 0: before the first step
    d = tmp_path_factory.mktemp(road) / "pkg"
    if road == "bump":
        with zipfile.ZipFile(ssp) as z:
            z.extractall(d)
    else:
        st.fullcar_variant(d, rebind={"body": "full_car_road_inputs.ssv"})
    cos = []
    for step in (STEP, STEP / 2):
        t, body, _ = st.run_libcosim_fullcar(d, step, T_END, road=road_fn)
        assert len(t) == round(T_END / step)
        cos.append(_at(t_rig, t, body, step))
    res = st.run_fmpy(ssp if road == "bump" else d.with_suffix(".ssp"), STEP, T_END, road=road_fn)
    t_f = res["time"] + STEP  # fmpy labels a step's outputs with its start time
    fm = _at(t_rig, t_f, {n: res[f"body.{n}"] for n in SIGNALS}, STEP)
    return road, ref, cos, fm


def test_libcosim_agrees_with_the_rig_on_every_corner(runs):
    road, ref, (h1, h2), _ = runs
    err = _errors(h1, ref)
    rich = _errors({n: 2 * h2[n] - h1[n] for n in SIGNALS}, ref)
    print(road, "0.1 ms", {n: f"{e:.2e}" for n, e in err.items()})
    print(road, "Richardson", {n: f"{e:.2e}" for n, e in rich.items()})
    for n in SIGNALS:
        assert err[n] <= MARGIN * ERRORS_01[road][n], (n, err[n])
        assert rich[n] <= MARGIN * ERRORS_RICHARDSON[road][n], (n, rich[n])
    # first order: halving the step halves the error
    err2 = _errors(h2, ref)
    for n in SIGNALS:
        assert 0.4 < err2[n] / err[n] < 0.6, (n, err[n], err2[n])


def test_fmpy_through_ssp_tools_agrees_with_the_rig_and_with_libcosim(runs):
    road, ref, (h1, _), fm = runs
    err = _errors(fm, ref)
    print(road, "fmpy 0.1 ms", {n: f"{e:.2e}" for n, e in err.items()})
    for n in SIGNALS:
        assert err[n] <= MARGIN * ERRORS_01[road][n], (n, err[n])
    same = {n: float(np.max(np.abs(fm[n] - h1[n])) / np.max(np.abs(ref[n]))) for n in SIGNALS}
    print(road, "fmpy vs libcosim", {n: f"{e:.1e}" for n, e in same.items()})
    assert max(same.values()) < 1e-9, same


def test_ssp_tools_says_it_applies_the_bindings(ssp, capsys):
    ps = st.parameter_set(ssp)
    out = capsys.readouterr().out
    assert "applying the parameter bindings of FullCar.ssp" in out
    for c in CORNERS:
        assert f"damper_{c} <- resources/car_{'front' if c[0] == 'F' else 'rear'}.ssv" in out
    names = {p.name: p.value for p in ps.parameters}
    assert names["body.road"] == 1 and names["damper_RR.F_relief_rebound"] > 0


@pytest.mark.parametrize("doc", ["README.md", "docs/ssp.md"])
def test_the_libcosim_snippet_of_the_docs_runs_quietly(ssp, doc, tmp_path):
    """The documented libcosim example (QuarterCar.ssp, 3 s at 0.1 ms) runs and prints nothing
    (libcosim's default log level traced every FMI call: 270,147 lines)."""
    import subprocess

    text = (ROOT / doc).read_text()
    (block,) = [b.split("```")[0] for b in text.split("```python")[1:] if "CosimExecution.from_ssp_file" in b]
    assert "log_output_level(CosimLogLevel.ERROR)" in block
    script = tmp_path / "snippet.py"
    script.write_text(block + "\nassert len(x_s) == 30000 and max(x_s) > 0.01, max(x_s)\n")
    out = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert len((out.stdout + out.stderr).splitlines()) == 0, (out.stdout + out.stderr)[:2000]


def test_the_documented_step_limits_of_the_bump(ssp, tmp_path):
    """docs/ssp-step-limits.md (scripts/ssp_step_limits.py): on its bump the package as built
    keeps its peaks within 2 % of the 0.02 ms run up to 1.86 ms (not at 2 ms) and stays bounded
    at 7 ms, not at 10 ms."""
    import ssp_step_limits as sl

    d = st.fullcar_variant(tmp_path / "bump")
    _, b, _ = st.run_libcosim_fullcar(d, sl.SMALL, sl.FULLCAR_T)
    ref = {k: float(max(abs(b[k]))) for k in sl.FULLCAR_PEAKS}
    assert sl.fullcar_judge(d, 1.86e-3, ref, None)[0]
    ok, err = sl.fullcar_judge(d, 2e-3, ref, None)
    assert not ok and np.isfinite(err)
    assert np.isfinite(sl.fullcar_judge(d, 7e-3, ref, None)[1])
    assert not np.isfinite(sl.fullcar_judge(d, 1e-2, ref, None)[1])
