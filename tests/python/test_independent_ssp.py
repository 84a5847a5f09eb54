"""The SSP package target/ssp/QuarterCar.ssp as built, with its OWN parameter bindings (nothing
replaced), in libcosim's SSP loader and in fmpy, against an independent quarter-car reference
(independent_ride.QuarterCar: eq. (16) with the paper's car, bump and damper typed from the
README and presets/README.md, the damper formulas of fullcar_reference, scipy DOP853).

The package's documented structure (README, docs/vehicle-fmu.md) is read from its .ssd here:
body <- resources/quarter_car_bump.ssv, damper <- resources/paper_modified_nu1.0.ssv, the three
connections, the parameter sets as in ssp/ and presets/.

Both masters couple explicitly (Jacobi), so the time series converge to the reference at first
order in the step: measured at 0.1 ms over 3 s (largest error over the run / largest value of the
signal) in ERRORS_01; the first-order error is removed by Richardson extrapolation from the runs
at 0.1 and 0.05 ms, 2 y(h/2) - y(h), which leaves ERRORS_RICHARDSON (the signals with jumps at
the valve openings, f and a_s, keep a larger one). The bounds are 3x these. fmpy's simulate_ssp
gives the same run as libcosim to 1e-9 (its time label is one step earlier).
"""
import pathlib
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

import independent_damper as ID
import independent_ride as IR

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import ssp_tools as st  # noqa: E402

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
STEP = 1e-4
#: measured (2026-12-24) relative errors of the libcosim run at 0.1 ms against the reference
ERRORS_01 = {"x_s": 3.0e-3, "v_s": 2.7e-3, "x_u": 2.8e-3, "s_rel": 4.4e-3, "v_rel": 1.14e-2, "a_s": 1.96e-2,
             "F_tyre_dyn": 2.8e-3, "x_road": 1e-14, "f": 1.03e-2}
#: ... and of the Richardson extrapolation of the runs at 0.1 and 0.05 ms
ERRORS_RICHARDSON = {"x_s": 7.9e-6, "v_s": 2.2e-5, "x_u": 8.2e-6, "s_rel": 1.0e-5, "v_rel": 8.5e-5, "a_s": 1.5e-3,
                     "F_tyre_dyn": 8.2e-6, "x_road": 1e-14, "f": 7.4e-4}
ERRORS = ERRORS_01
#: quarter_car_bump.ssv as documented (README, docs/vehicle-fmu.md: the paper's quarter car over
#: its bump) and quarter_car_sine.ssv (the same car on a 1.86 mm, 1 Hz sine)
BUMP_SET = dict(m_s=240.0, m_u=36.0, k_s=16000.0, k_t=160000.0, road=1, bump_h=0.1524, bump_u0=-0.2524, speed=5.0)
SINE_SET = dict(m_s=240.0, m_u=36.0, k_s=16000.0, k_t=160000.0, road=2, sine_X=0.00186, sine_f=1.0)


@pytest.fixture(scope="module")
def ssp():
    return st.ensure_built()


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
    assert set(comps) == {"body", "damper"}
    assert comps["body"].get("source") == "resources/QuarterCarBody.fmu"
    assert comps["damper"].get("source") == "resources/HydraulicDamper.fmu"
    binds = {n: [b.get("source") for b in c.iter(f"{SSD}ParameterBinding")] for n, c in comps.items()}
    assert binds == {"body": ["resources/quarter_car_bump.ssv"], "damper": ["resources/paper_modified_nu1.0.ssv"]}
    conns = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in root.iter(f"{SSD}Connection")}
    assert conns == {("body", "s_rel", "damper", "s_rel"), ("body", "v_rel", "damper", "v_rel"),
                     ("damper", "f", "body", "f")}
    # the parameter sets as documented, and the same files as in ssp/ and presets/
    assert _values(files["resources/quarter_car_bump.ssv"]) == BUMP_SET
    assert _values(files["resources/quarter_car_sine.ssv"]) == SINE_SET
    assert _values(files["resources/paper_modified_nu1.0.ssv"]) == ID.PRESETS["paper_modified_nu1.0"]
    for n, data in files.items():
        if n.endswith(".ssv"):
            src = ROOT / ("ssp" if n.startswith("resources/quarter_car") else "presets") / n.split("/")[-1]
            assert data == src.read_bytes(), n
    assert files["resources/HydraulicDamper.fmu"] == (ROOT / "target/fmu/HydraulicDamper.fmu").read_bytes()
    assert files["resources/QuarterCarBody.fmu"] == (ROOT / "target/fmu/QuarterCarBody.fmu").read_bytes()


def _reference(t, body_set, damper):
    car = dict(m_s=body_set["m_s"], m_u=body_set["m_u"], k_s=body_set["k_s"], k_t=body_set["k_t"])
    if body_set["road"] == 1:
        road = ("bump", dict(h=body_set["bump_h"], u0=body_set["bump_u0"], speed=body_set["speed"]))
    else:
        road = ("sine", dict(X=body_set["sine_X"], f=body_set["sine_f"]))
    qc = IR.QuarterCar(damper, car=car, road=road)
    Y = qc.run(t)
    xs, vs, xu, vu = Y.T
    xr = np.array([qc.road(tt) for tt in t])
    f = np.array([qc.force(a - b, c - d) for a, b, c, d in zip(xs, xu, vs, vu)])
    return {"x_s": xs, "v_s": vs, "x_u": xu, "s_rel": xs - xu, "v_rel": vs - vu, "x_road": xr, "f": f,
            "a_s": (-car["k_s"] * (xs - xu) - f) / car["m_s"], "F_tyre_dyn": car["k_t"] * (xr - xu)}


def _errors(got, ref):
    return {k: float(np.max(np.abs(got[k] - ref[k])) / np.max(np.abs(ref[k]))) for k in ERRORS}


@pytest.fixture(scope="module")
def as_built(ssp, tmp_path_factory):
    """The package unpacked as it is; libcosim runs at 0.1 and 0.05 ms; the reference."""
    d = tmp_path_factory.mktemp("as_built")
    with zipfile.ZipFile(ssp) as z:
        z.extractall(d)
    runs = []
    for step in (STEP, STEP / 2):
        t, body, damper, _ = st.run_libcosim(d, step, t_end=3.0)
        runs.append((t, dict(body, f=damper["f"], energy=damper["energy"])))
    (t, got), (t2, got2) = runs
    assert len(t) == 30000 and np.allclose(t2[1::2], t, rtol=0, atol=1e-12)
    rich = {k: 2 * got2[k][1::2] - got[k] for k in got}
    ref = _reference(t, BUMP_SET, ID.PRESETS["paper_modified_nu1.0"])
    return t, got, rich, ref


def test_libcosim_runs_the_package_with_its_own_bindings_like_the_reference(as_built):
    t, got, rich, ref = as_built
    for what, run, measured in (("0.1 ms", got, ERRORS_01), ("Richardson", rich, ERRORS_RICHARDSON)):
        errs = _errors(run, ref)
        print(what, {k: f"{e:.2e}" for k, e in errs.items()})
        bad = {k: e for k, e in errs.items() if not e < 3 * measured[k]}
        assert not bad, (what, bad)
    # energy: the FMU's integral of lossPower over held inputs; the reference's f_damp v_rel
    lp = np.array([ID.outputs(ID.PRESETS["paper_modified_nu1.0"], 0.0, v)["lossPower"] for v in ref["v_rel"]])
    e_ref = np.concatenate([[0.0], np.cumsum(0.5 * (lp[1:] + lp[:-1]) * np.diff(t))])
    e_ref += 0.5 * lp[0] * t[0]
    for what, run, tol in (("0.1 ms", got, 7e-3), ("Richardson", rich, 7e-5)):  # measured 2.2e-3, 2.3e-5
        err = float(np.max(np.abs(run["energy"] - e_ref)) / e_ref[-1])
        print(what, f"energy {err:.2e}")
        assert err < tol, (what, err)


def test_fmpy_runs_the_package_with_its_own_bindings_like_libcosim(ssp, as_built):
    t, got, _, _ = as_built
    r = st.run_fmpy(ssp, STEP)  # the .ssd's bindings, read by ssp_tools into fmpy's parameter_set
    n = len(t)
    assert len(r["time"]) == n
    for k in ("x_s", "v_s", "x_u", "a_s", "F_tyre_dyn", "x_road"):
        # fmpy's row i (labelled i*step) holds libcosim's row i (after the step to (i+1)*step)
        assert np.max(np.abs(r[f"body.{k}"][:n] - got[k])) <= 1e-9 * np.max(np.abs(got[k])), k
    assert np.max(np.abs(r["damper.f"][:n] - got["f"])) <= 1e-9 * np.max(np.abs(got["f"]))


def test_the_sine_parameter_set_runs_like_the_reference(ssp, tmp_path):
    """The package's other body set, quarter_car_sine.ssv (bound here to the body in place of the
    bump), with the damper's own binding kept."""
    d = st.variant(tmp_path / "sine", damper_ssv="paper_modified_nu1.0.ssv", body_ssv="quarter_car_sine.ssv", ssp=ssp)
    t, body, damper, _ = st.run_libcosim(d, STEP, t_end=3.0)
    ref = _reference(t, SINE_SET, ID.PRESETS["paper_modified_nu1.0"])
    errs = _errors(dict(body, f=damper["f"]), ref)
    print({k: f"{e:.2e}" for k, e in errs.items()})
    # measured 4.2e-4, 2.6e-4, 8.5e-4 (first order in the step)
    assert errs["x_road"] < 1e-12 and errs["x_s"] < 1.3e-3 and errs["x_u"] < 8e-4 and errs["s_rel"] < 2.6e-3, errs
