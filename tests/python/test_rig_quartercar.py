"""Quarter-car rig around the HydraulicDamper FMU.

* accuracy: the FMU-coupled rig against the independent reference (quartercar.reference: its own
  vehicle equations, road inputs and damper formulas, scipy solve_ivp, periodic orbit by Newton
  shooting), to about 3x the accuracy README reports; a planted fault in the rig's vehicle
  equations (damper force on the sprung mass halved) is shown to be caught;
* the paper's claims, one test each, with the measured numbers in its assertion message; claims
  our model does not reproduce are strict xfails that only that claim's AssertionError satisfies;
  the sweeps have no failed points, and docs/claims.md is what the CLI computes;
* a Dask sweep gives the same numbers as the serial run; the CLI writes figures and CSVs.
"""
import argparse
import math
import os
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

from quartercar import claims as C
from quartercar import cli
from quartercar.bump import transient
from quartercar.fmu_master import FmuDamper
from quartercar.model import Bump, QuarterCar, SDOF
from quartercar.reference import BumpRoad, QuarterCarRef, SdofRef, reference_steady_state, reference_transient
from quartercar.sweep import by_case, conventional, failed_points, modified, problem_report, sweep, unsteady_points
from quartercar.figures import quartercar_cases, bump_cases
from quartercar.transmissibility import steady_state

# About 3x the accuracy README reports (measured by these tests, numbers in README "Quarter-car rig"):
TOL_TRANSMISSIBILITY = 2e-3  # README: within 7.2e-4 relative
TOL_SDOF = 2.5e-4  # README: SDOF transmissibility and p12 within 8.1e-5
TOL_BUMP = 1e-4  # README: bump peaks within 3.3e-5
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def fmu(hd_fmu_path):
    return str(hd_fmu_path)


@pytest.fixture(scope="module")
def damper(fmu):
    d = FmuDamper(fmu, instance_name="rig_test")
    yield d
    d.close()


def _rel(a, b):
    return abs(a / b - 1.0)


# --------------------------------------------------------------------------- accuracy
ACCURACY_POINTS = [
    # conventional: first peak, second (locked-suspension) peak, high-frequency band
    ("conventional n=2", conventional(2), 0.9),
    ("conventional n=2", conventional(2), 3.8),
    ("conventional n=2", conventional(2), 15.0),
    # modified: its first peak, the wheel-hop peak, high-frequency band
    ("modified n=2 nu=1", modified(2, 1.0), 1.4),
    ("modified n=2 nu=1", modified(2, 1.0), 11.0),
    ("modified n=2 nu=1", modified(2, 1.0), 18.0),
]
QC_KEYS = ("T_disp", "T_disp_peak", "T_vel", "T_vel_peak", "Tu_disp", "Tu_disp_peak")


@pytest.mark.parametrize("label,params,f_hz", ACCURACY_POINTS,
                         ids=[f"{l.split()[0]}-{f}Hz" for l, _, f in ACCURACY_POINTS])
def test_rig_transmissibility_matches_reference(damper, label, params, f_hz):
    damper.configure(params)
    rig = steady_state(QuarterCar(), damper, f_hz)
    ref = reference_steady_state(QuarterCarRef(), params, f_hz)
    assert ref["converged"], f"reference shooting did not converge at {f_hz} Hz"
    errs = {k: _rel(getattr(rig, k), ref[k]) for k in QC_KEYS}
    msg = ", ".join(f"{k}: rig {getattr(rig, k):.6g} ref {ref[k]:.6g} err {e:.2e}" for k, e in errs.items())
    print(f"{label} {f_hz} Hz: max err {max(errs.values()):.2e}")
    assert max(errs.values()) < TOL_TRANSMISSIBILITY, f"{label} at {f_hz} Hz: {msg}"
    assert rig.steady, f"rig not steady at {f_hz} Hz: {rig.status}"


@pytest.mark.parametrize("params,f_hz", [(conventional(2), 1.0), (modified(2, 1.0), 1.2), (modified(2, 0.7), 5.0)],
                         ids=["conv-1Hz", "mod1.0-1.2Hz", "mod0.7-5Hz"])
def test_rig_sdof_matches_reference(damper, params, f_hz):
    """Base-excited SDOF of Figs. 3-4: displacement transmissibility and p12 amplitude."""
    damper.configure(params)
    rig = steady_state(SDOF(), damper, f_hz)
    ref = reference_steady_state(SdofRef(), params, f_hz)
    assert rig.steady and ref["converged"]
    errs = {k: _rel(getattr(rig, k), ref[k]) for k in ("T_disp", "T_vel_peak", "p12_amp")}
    print(f"SDOF {params.label} {f_hz} Hz: max err {max(errs.values()):.2e}")
    for k, e in errs.items():
        assert e < TOL_SDOF, f"{k}: rig {getattr(rig, k):.6g} ref {ref[k]:.6g} err {e:.2e}"


BUMP_KEYS = ("x_max", "xd_absmax", "x1_max", "x_min")


@pytest.mark.parametrize("params", [conventional(2), modified(2, 1.0), modified(2, 1.0, reliefSplit=False)],
                         ids=["conventional", "modified", "modified-eq11"])
def test_rig_bump_peaks_match_reference(damper, params):
    """The modified damper in the FMU's default split relief form and with eq. (11) as printed
    (docs/model.md D7); the reference has its own formulas for both."""
    damper.configure(params)
    rig = transient(damper, Bump(), QuarterCar(), t_end=3.0)
    _, _, ref = reference_transient(QuarterCarRef(), params, BumpRoad(), 3.0)
    errs = {k: _rel(rig.peaks[k], ref[k]) for k in BUMP_KEYS}
    msg = ", ".join(f"{k}: rig {rig.peaks[k]:.7g} ref {ref[k]:.7g} err {errs[k]:.2e}" for k in BUMP_KEYS)
    print(f"bump {params.label}: max err {max(errs.values()):.2e}")
    assert max(errs.values()) < TOL_BUMP, msg


def _deriv_with_halved_sprung_damper_force(self, y, f, xi):
    """The planted fault: QuarterCar.deriv with the damper force on the sprung mass halved."""
    z = y[0] - y[2]
    return [y[1], (-self.k_s * z - 0.5 * f) / self.m_s, y[3], (self.k_s * z + f - self.k_t * y[2] + self.k_t * xi) / self.m_u]


@pytest.mark.parametrize("case", ["bump", "transmissibility-0.9Hz", "transmissibility-15Hz"])
def test_a_wrong_vehicle_force_in_the_rig_is_caught(damper, monkeypatch, case):
    """The rig-vs-reference tests above fail when the rig's eq. (16) is wrong: the reference does
    not share the rig's vehicle equations (issue 14: this mutation used to pass them all)."""
    monkeypatch.setattr(QuarterCar, "deriv", _deriv_with_halved_sprung_damper_force)
    with pytest.raises(AssertionError, match="err"):
        if case == "bump":
            test_rig_bump_peaks_match_reference(damper, conventional(2))
        else:
            f = float(case.split("-")[1][:-2])
            test_rig_transmissibility_matches_reference(damper, "conventional n=2", conventional(2), f)


# --------------------------------------------------------------------------- the paper's claims
# The claims are computed exactly as `python -m quartercar claims --out docs/claims.md` computes
# them (quartercar.claims.compute): the CLI's default frequency grid (61 log-spaced points 0.5-20 Hz
# plus the refined wheel-hop band), the same cases, the same bump, one column per relief form
# (claims.FORMS); so the docs can be checked against it (test_docs_claims_md...).
CLI_FREQS = cli._freqs(argparse.Namespace(freqs=None, fmin=0.5, fmax=20.0, nfreq=61, refine="10.9:11.4:0.05"))

#: The claim keys in the order of docs/claims.md.
CLAIM_KEYS = (
    "conventional_two_peaks_velocity", "conventional_two_peaks_displacement",
    "second_peak_is_unsprung_resonance", "modified_equals_conventional_at_low_frequency",
    "modified_lowers_second_peak", "modified_better_at_high_frequency", "n4_lowers_second_peak",
    "n4_raises_first_peak", "modified_controls_both_peaks", "low_nu_large_resonant_peak",
    "lower_nu_better_at_high_frequency", "velocity_vs_displacement",
    "bump_modified_lowers_sprung_displacement", "bump_modified_lowers_sprung_velocity",
    "bump_sprung_less_oscillatory", "bump_unsprung_slightly_larger", "bump_unsprung_fewer_oscillations",
    "bump_n6_conventional_better_than_n2", "bump_n6_modified_better_than_conventional",
)
_LOCKED = ("the n=2 orifice damping nearly locks the suspension: the conventional second peak is at "
           "3.80 Hz = sqrt(k_t/(m_s+m_u))/2π, not at the unsprung resonance sqrt((k_s+k_t)/m_u)/2π = 11.1 Hz")
#: Per tested relief form (claims.FORMS id): claim key -> why our model does not reproduce it, with
#: the measured numbers (a strict xfail that only an AssertionError of that one claim satisfies);
#: every other claim is asserted. "split" is the FMU's default, "eq11" eq. (11) as printed. The
#: k = k_t columns are checked as part of docs/claims.md only.
FAILS = {
    "split": {
        "second_peak_is_unsprung_resonance": _LOCKED,
        "modified_better_at_high_frequency":
            "modified lower at 25 of 38 frequencies >= 4 Hz; not at 10.81-11.50 Hz, around the modified "
            "damper's wheel-hop resonance, where the nearly locked conventional n=2 suspension transmits little",
        "bump_unsprung_slightly_larger":
            "the modified unsprung peak is 5 % smaller (0.1496 m vs 0.1568 m), not slightly larger",
        "bump_n6_modified_better_than_conventional":
            "the modified n=6 sprung peak is lower (0.0950 m vs 0.1397 m) but it has 6 extrema vs 5",
    },
    "eq11": {
        "second_peak_is_unsprung_resonance": _LOCKED,
        "modified_lowers_second_peak":
            "the relief limit ν·k_s·X_i = 29.8 N leaves the wheel-hop resonance almost undamped: "
            "modified 5.07 at 11.20 Hz (not steady after 60 s) vs conventional 2.73 at 3.80 Hz",
        "modified_better_at_high_frequency":
            "modified lower at 25 of 38 frequencies >= 4 Hz; not at 10.81-11.50 Hz (its own, almost undamped "
            "wheel-hop peak)",
        "modified_controls_both_peaks":
            "first displacement peak modified 2.24 vs n=4 2.15; second (wheel-hop) peak modified 25.3 vs n=2 2.73",
        "bump_sprung_less_oscillatory":
            "with the 29.8 N relief force limit the modified sprung response has 23 extrema vs 14",
        "bump_unsprung_slightly_larger": "the modified unsprung peak is 63 % larger (0.2554 m vs 0.1568 m)",
        "bump_unsprung_fewer_oscillations":
            "the wheel-hop mode is almost undamped with the 29.8 N relief limit: 65 extrema vs 14",
        "bump_n6_modified_better_than_conventional":
            "the modified sprung response has 23 extrema vs 5 of conventional n=6 (peak 0.0666 m vs 0.1397 m)",
    },
}


@pytest.fixture(scope="module")
def claims_data(fmu):
    """(sweep rows, bumps, {form id: claim list}) of the CLI's computation. Any failure here is
    re-raised as a RuntimeError, so that it can never pass for the AssertionError an xfail expects."""
    try:
        return C.compute(fmu, CLI_FREQS, n_workers=2, progress=False, report=False)
    except Exception as e:  # noqa: BLE001 - deliberately re-typed, see the docstring
        raise RuntimeError(f"computing the claims failed: {type(e).__name__}: {e}") from e


@pytest.fixture(scope="module")
def claims(claims_data):
    return {form: {c["key"]: c for c in cl} for form, cl in claims_data[2].items()}


def test_every_claim_has_exactly_one_test(claims_data):
    assert [f for f, _, _ in C.FORMS][:2] == list(FAILS) == ["split", "eq11"]
    for form, cl in claims_data[2].items():
        assert [c["key"] for c in cl] == list(CLAIM_KEYS), form
    for form, fails in FAILS.items():
        assert set(fails) <= set(CLAIM_KEYS), form


@pytest.mark.parametrize("form,key", [
    pytest.param(form, k, marks=[] if k not in fails else
                 pytest.mark.xfail(strict=True, raises=AssertionError, reason=fails[k]),
                 id=f"{form}-{i:02d}-{k}")
    for form, fails in FAILS.items() for i, k in enumerate(CLAIM_KEYS, 1)])
def test_claim(claims, form, key):
    c = claims[form][key]
    assert c["holds"], f"{c['claim']} ({c['paper']}, {form}): {c['measured']}"


def test_paper_sweeps_have_no_failed_points(claims_data):
    """Every point of the paper's sweeps is computed; the not-steady ones are all relief-limited
    (valve open most of the time: the damping force is capped at ν·k·X_i), and say so."""
    rows = claims_data[0]
    shared = [c for c in quartercar_cases() if c.name in C.SHARED_CASES]  # conventional: one column for all
    n_cases = len(shared) + (len(quartercar_cases()) - len(shared)) * len(C.FORMS)
    assert len(rows) == n_cases * len(CLI_FREQS)
    assert failed_points(rows) == [], "\n".join(problem_report(rows))
    uns = unsteady_points(rows)
    for r in uns:
        assert r["relief"] and r["valve_open_frac"] > 0.5 and "relief valve open" in r["status"], r
        assert all(np.isfinite(r[k]) for k in C.CLAIM_KEYS), r
    # the conventional dampers are steady everywhere
    assert not [r for r in uns if not r["relief"]]
    report = problem_report(rows)
    assert len(report) == 1 + len(uns) and all(f"{r['freq_hz']:g} Hz" in "\n".join(report) for r in uns)


def test_claims_refuse_failed_points(claims_data):
    rows, bumps, _ = claims_data
    broken = [dict(r) for r in rows]
    i = next(i for i, r in enumerate(broken) if r["case"] == "qc_conv_n4" and r["freq_hz"] > 3.0)
    broken[i].update(status="failed: planted", steady=False, **{k: float("nan") for k in C.CLAIM_KEYS})
    assert "FAILED qc_conv_n4" in "\n".join(problem_report(broken))
    with pytest.raises(C.FailedPoints, match="qc_conv_n4 at .* Hz: failed: planted"):
        C.evaluate(C.form_view(by_case(broken), "split"), C.form_view(bumps, "split"))


def _table(lines):
    return [ln for ln in lines if re.match(r"\| (\d+ )?\|", ln)]


def test_docs_claims_md_matches_the_cli(claims_data):
    """docs/claims.md (header, the side-by-side table and every column's numbers) and the README's
    claims table and counts are what `python -m quartercar claims` writes."""
    results = claims_data[2]
    want = C.side_by_side(results, C.side_by_side_header(CLI_FREQS, {})).splitlines()
    docs = (pathlib.Path(ROOT) / "docs" / "claims.md").read_text().splitlines()
    assert docs[:len(want)] == want, "docs/claims.md differs from `python -m quartercar claims`; regenerate it"
    assert docs[len(want):len(want) + 2] == ["", C.NOTES_MARK], "the hand-written notes follow the generated part"
    readme = (pathlib.Path(ROOT) / "README.md").read_text()
    section = readme.split("### The paper's claims against our model", 1)[1].split("\n## ", 1)[0]
    summary = _table(want[:want.index(next(ln for ln in want if ln.startswith("## ")))])
    assert len(summary) == len(CLAIM_KEYS) + 1
    assert _table(section.splitlines()) == summary, "README's claims table differs from docs/claims.md"
    n = C.counts(results)
    prose = " ".join(section.split())
    for form, title, _ in C.FORMS:
        assert f"{title}: {n[form]} of {len(CLAIM_KEYS)}" in prose, (form, n[form])


@pytest.mark.parametrize("setting", ["reliefSplit=false", "k=160000", "relief=true"])
def test_claims_command_refuses_what_its_columns_set(fmu, setting):
    with pytest.raises(SystemExit, match=setting.split("=")[0] + "=.*the claims command sets"):
        cli.main(["claims", "--fmu", fmu, "--set", setting, "--out", os.devnull, "--no-progress"])


def test_claims_command_refuses_rows_of_another_sweep(fmu, tmp_path):
    """--rows re-evaluates an earlier run's sweep rows; rows of other cases or frequencies are refused."""
    from quartercar.sweep import write_csv
    rows = sweep([c for c in quartercar_cases() if c.name == "qc_conv_n2"], [1.0, 4.0], fmu, n_workers=1,
                 progress=False, report=False)
    write_csv(rows, str(tmp_path / "rows.csv"))
    with pytest.raises(SystemExit, match="do not match the claims' cases and frequencies"):
        cli.main(["claims", "--fmu", fmu, "--rows", str(tmp_path / "rows.csv"), "--freqs", "1.0,4.0",
                  "--refine", "", "--out", str(tmp_path / "c.md"), "--no-progress"])


# --------------------------------------------------------------------------- Dask, CLI
def test_dask_sweep_equals_serial(fmu):
    cases = [c for c in quartercar_cases() if c.name in ("qc_conv_n2", "qc_mod_n2_nu1.0")]
    freqs = [1.0, 4.0, 12.0]
    serial = sweep(cases, freqs, fmu, n_workers=1, progress=False)
    par = sweep(cases, freqs, fmu, n_workers=2, progress=False)
    assert [(r["case"], r["freq_hz"]) for r in serial] == [(r["case"], r["freq_hz"]) for r in par]
    for a, b in zip(serial, par):
        for k in ("T_disp", "T_disp_peak", "T_vel", "T_vel_peak", "p12_amp", "n_steps"):
            assert a[k] == pytest.approx(b[k], rel=1e-12, abs=0), f"{a['case']} {a['freq_hz']} Hz {k}: {a[k]} vs {b[k]}"


def test_cli_writes_figures_and_csv(fmu, tmp_path):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "rig"))
    cmd = [sys.executable, "-m", "quartercar", "figures", "--out", str(tmp_path), "--only", "fig03,fig06,fig_fv",
           "--freqs", "1.0,6.0", "--refine", "", "--workers", "1", "--no-progress", "--fmu", fmu]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    for name in ("fig03_p12_sdof.png", "fig06_velocity_transmissibility.png", "fig_force_velocity.png",
                 "sweep_sdof.csv", "sweep_quartercar.csv", "force_velocity.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    header = (tmp_path / "sweep_quartercar.csv").read_text().splitlines()[0]
    assert header.startswith("case,label,model,n,relief,nu,k,X_i,freq_hz,steady,T_disp")
    # the CSV's numbers are the rig's: check a few against the independent reference
    from quartercar.sweep import read_csv
    rows = {(r["case"], r["freq_hz"]): r for r in read_csv(str(tmp_path / "sweep_quartercar.csv"))}
    assert set(rows) == {(c, f) for c in ("qc_conv_n2", "qc_mod_n2_nu1.0") for f in (1.0, 6.0)}
    for (case, f), r in rows.items():
        p = conventional(2) if case == "qc_conv_n2" else modified(2, 1.0)
        ref = reference_steady_state(QuarterCarRef(), p, f)
        for k in ("T_vel_peak", "T_disp", "Tu_disp_peak"):
            assert r["steady"] and _rel(r[k], ref[k]) < TOL_TRANSMISSIBILITY, (case, f, k, r[k], ref[k])
    sd = {(r["case"], r["freq_hz"]): r for r in read_csv(str(tmp_path / "sweep_sdof.csv"))}
    ref = reference_steady_state(SdofRef(), conventional(2), 1.0)
    assert _rel(sd[("sdof_conv_n2", 1.0)]["p12_amp"], ref["p12_amp"]) < TOL_SDOF
    # force-velocity CSV (10 significant digits) against the reference damper formulas
    import csv
    from quartercar import damper_ref as dr
    with open(tmp_path / "force_velocity.csv", newline="") as fh:
        fv = list(csv.DictReader(fh))
    assert len(fv) > 800
    for r in fv:
        v = float(r["v_rel"])
        for lab, p in (("conventional n=2", conventional(2)), ("modified n=2, ν=1.0", modified(2, 1.0))):
            want = float(dr.f_damp(v, p))
            # the CSV holds v_rel to 10 significant digits as well: its rounding (<= 5e-10 |v|)
            # moves the force by up to |df/dv|·5e-10|v| (2·5e-10|f| on the v|v| branches)
            tol = 1e-9 * abs(want) + 5e-10 * abs(v * float(dr.dfdzd(v, p))) + 1e-12
            assert abs(float(r[lab]) - want) <= tol, (lab, v, r[lab], want)
