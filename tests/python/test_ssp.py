"""The SSP package target/ssp/QuarterCar.ssp (ssp/QuarterCar.ssd: QuarterCarBody.fmu +
HydraulicDamper.fmu on the paper's bump) in fmpy's SSP support and in libcosim's SSP loader,
with the damper bound to other parameter sets, against an independent reference of the quarter
car (independent_ride.QuarterCar: scipy DOP853 with the damper formulas of fullcar_reference and
the damper records typed in independent_damper, nothing from the rig; the package with its own
bindings: test_independent_ssp.py).

Both masters couple explicitly (Jacobi, inputs of the last communication point), so the
co-simulation converges to the reference at first order in the step. Measured at 0.1 ms (the
largest relative error of the four bump peaks x_max, x_min, max|v_s|, x1_max): 2.9e-4 for the
conventional n = 2 damper, 1.84e-3 for the modified damper with the FMU's defaults (valves
saturating at 9.5 mm/s make the coupling error larger); the tolerances are 3x these. fmpy and
libcosim give the same peaks (to 1e-9: the same scheme).
"""
import pathlib
import sys
import zipfile

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import ssp_tools as st  # noqa: E402

import independent_damper as ID  # noqa: E402
import independent_ride as IR  # noqa: E402

STEP = 1e-4
#: README and docs/vehicle-fmu.md: "at 0.1 ms the bump peaks of both masters agree with the
#: independent reference to 2.9e-4 (conventional n = 2) and 1.8e-3 (modified)"
DOCUMENTED = {"conventional n=2": 2.9e-4, "modified (FMU defaults)": 1.8e-3}
CASES = {
    "conventional n=2": ("paper_conventional_n2.ssv", ID.PRESETS["paper_conventional_n2"], 9e-4),
    "modified (FMU defaults)": (None, ID.DEFAULTS, 4e-3),
}


@pytest.fixture(scope="module")
def ssp():
    return st.ensure_built()


def reference_peaks(damper):
    """The bump peaks of the independent quarter car, on a 0.01 ms grid."""
    t = np.linspace(0.0, 3.0, 300001)
    xs, vs, xu, _ = IR.QuarterCar(damper).run(t).T
    return st.peaks(xs, vs, xu)


@pytest.fixture(scope="module")
def references():
    return {k: reference_peaks(p) for k, (_, p, _) in CASES.items()}


def peak_errors(p, ref):
    return {k: abs(p[k] / ref[k] - 1) for k in p}


def test_the_package_holds_the_ssd_both_fmus_and_the_parameter_sets(ssp):
    from fmpy.ssp.ssd import read_ssd, read_ssv

    names = set(zipfile.ZipFile(ssp).namelist())
    assert {"SystemStructure.ssd", "resources/HydraulicDamper.fmu", "resources/QuarterCarBody.fmu",
            "resources/quarter_car_bump.ssv", "resources/paper_conventional_n2.ssv"} <= names
    ssd = read_ssd(str(ssp), validate=True)  # against the SSP 1.0 schema
    assert sorted(c.name for c in ssd.system.elements) == ["body", "damper"]
    for n in names:
        if n.endswith(".ssv"):
            read_ssv(str(ssp), resource=n, validate=True)
    # every binding names a parameter set in the package
    assert set(st.bindings(ssp).values()) <= names


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_libcosim_runs_the_package_and_matches_the_rig_reference(ssp, references, tmp_path, case):
    ssv, _, tol = CASES[case]
    d = st.variant(tmp_path / "pkg", damper_ssv=ssv, ssp=ssp)
    t, body, damper, _ = st.run_libcosim(d, STEP)
    assert len(t) == 30000 and abs(t[-1] - 3.0) < 1e-9
    errs = peak_errors(st.peaks(body["x_s"], body["v_s"], body["x_u"]), references[case])
    print(case, {k: f"{e:.2e}" for k, e in errs.items()})
    assert max(errs.values()) < tol, errs
    assert max(errs.values()) <= 1.05 * DOCUMENTED[case], (errs, "the documented agreement")
    # the coupling: the body's travel is the damper's input, the force the damper's output
    assert np.all(np.isfinite(damper["f"])) and np.max(np.abs(damper["f"])) > 100.0
    assert damper["energy"][-1] > 0.0


def test_fmpy_simulate_ssp_runs_the_package_and_agrees_with_libcosim(ssp, references, tmp_path):
    case = "modified (FMU defaults)"
    ssv, _, tol = CASES[case]
    d = st.variant(tmp_path / "pkg", damper_ssv=ssv, ssp=ssp)
    r = st.run_fmpy(d.with_suffix(".ssp"), STEP)
    p = st.peaks(r["body.x_s"], r["body.v_s"], r["body.x_u"])
    errs = peak_errors(p, references[case])
    assert max(errs.values()) < tol, errs
    _, body, _, _ = st.run_libcosim(d, STEP)
    q = st.peaks(body["x_s"], body["v_s"], body["x_u"])
    assert p == pytest.approx(q, rel=1e-9)


def test_the_package_as_built_runs_with_its_own_bindings(ssp, tmp_path):
    """The package unchanged (the paper's modified damper nu = 1 and the bump, from its own
    bindings): the road reaches the bump's height 0.1524 m and the body follows it."""
    d = tmp_path / "as_built"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(d)
    t, body, damper, _ = st.run_libcosim(d, 2e-4, t_end=0.5)
    assert len(t) == 2500
    assert np.max(body["x_road"]) == pytest.approx(0.1524, rel=1e-4)
    assert 0.05 < np.max(body["x_s"]) < 0.2
    assert np.all(np.isfinite(damper["f"]))
