"""Quarter-car rig around the HydraulicDamper FMU.

* accuracy: the FMU-coupled rig against the independent reference (quartercar.reference: its own
  vehicle equations, road inputs and damper formulas, scipy solve_ivp, periodic orbit by Newton
  shooting), to about 3x the accuracy docs/results.md reports; a planted fault in the rig's vehicle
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
from quartercar.sweep import (bottomed_out_points, by_case, conventional, failed_points, modified, problem_report,
                              sweep, unsteady_points)
from quartercar.figures import quartercar_cases, bump_cases
from quartercar.transmissibility import steady_state

# About 3x the accuracy docs/results.md reports (measured by these tests, numbers in its "The quarter-car rig"):
TOL_TRANSMISSIBILITY = 2e-3  # docs/results.md: within 7.2e-4 relative
TOL_SDOF = 2.5e-4  # docs/results.md: SDOF transmissibility and p12 within 8.1e-5
TOL_BUMP = 1e-4  # docs/results.md: bump peaks within 3.3e-5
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


# --------------------------------------------------------------------------- the model's domain
def test_a_restart_outside_the_domain_is_rejected_and_changes_nothing(damper):
    """An extrapolated state with the gas volume closed (s_rel <= -V0/A_R) is refused before the
    FMU sees it; the integration goes on from where it was."""
    from quartercar.fmu_master import CoSimulation, RejectedState
    from quartercar.model import Harmonic
    p = modified(2, 1.0)
    damper.configure(p)
    sim = CoSimulation(QuarterCar(), Harmonic.from_hz(3.0, p.X_i), damper)
    sim.advance(0.1)
    before = (sim.t, list(sim.y), len(sim.traj.t), sim.n_evals)
    s_closed = -1.01 * p.V0 / p.A_R
    with pytest.raises(RejectedState, match="outside the model's domain"):
        sim.restart([s_closed, 0.0, 0.0, 0.0])  # x - x1 = s_rel below the closed gas volume
    assert (sim.t, list(sim.y), len(sim.traj.t), sim.n_evals) == before
    sim.advance(0.2)
    assert sim.t == pytest.approx(0.2, abs=1e-12)


def test_a_response_growing_until_the_gas_volume_closes_is_bottomed_out_not_failed(damper):
    """Eq. (11) as printed caps the damping force at 29.8 N; a 50 mm harmonic input at the body
    resonance (k_s*X = 800 N) drives s_rel to the closed gas volume (-V0/A_R = -0.6 m) within
    seconds: a physical outcome with its own status (time, s_rel), finite amplitudes of the last
    period, never a failure."""
    p = modified(2, 1.0, reliefSplit=False)
    damper.configure(p)
    r = steady_state(QuarterCar(), damper, 1.3, 0.05).as_dict()
    m = re.match(r"bottomed out at t = ([0-9.e+-]+) s: .*s_rel = ([0-9.e+-]+) m", r["status"])
    assert m, r["status"]
    t_b, s_b = float(m.group(1)), float(m.group(2))
    assert 0.0 < t_b < 60.0 and r["t_end"] == pytest.approx(t_b, rel=1e-3)
    assert -p.V0 / p.A_R < s_b < -0.9 * p.V0 / p.A_R  # at the closing gas volume
    assert not r["steady"] and all(np.isfinite(r[k]) for k in C.CLAIM_KEYS)
    assert bottomed_out_points([r]) == [r] and failed_points([r]) == [] and unsteady_points([r]) == []
    assert C.has_no_steady_state(r) and math.isinf(C.bounded([r])[0]["T_vel_peak"])


def test_an_integration_that_cannot_make_progress_stops_with_a_message(damper):
    """A step size pinned at 1e-10 s (h_max) advances 1e-6 s in 10,000 attempts: the integration
    stops with a message instead of running for hours."""
    import time as _time
    from quartercar.fmu_master import CoSimulation
    from quartercar.model import Harmonic
    p = modified(2, 1.0)
    damper.configure(p)
    sim = CoSimulation(QuarterCar(), Harmonic.from_hz(3.0, p.X_i), damper, h_max=1e-10)
    t0 = _time.monotonic()
    with pytest.raises(RuntimeError, match=r"no progress at t = .* 10000 step attempts advanced"):
        sim.advance(1.0)
    assert _time.monotonic() - t0 < 60 and 0.9e-6 < sim.t < 1.1e-6
    sim2 = CoSimulation(QuarterCar(), Harmonic.from_hz(3.0, p.X_i), damper)
    sim2.advance(1.0)  # an ordinary run is not stopped
    assert sim2.t == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("nu,f_hz", [(0.7, 11.2), (1.0, 11.2), (1.5, 11.15)])
def test_the_printed_forms_wheel_hop_points_end_with_a_status(fmu, nu, f_hz, tmp_path):
    """The three eq. (11) wheel-hop points that raised or failed on some CPUs: each ends with rc 0 and
    a status (not steady, or bottomed out), never a traceback or a failure."""
    out = tmp_path / "rows.csv"
    p = subprocess.run([sys.executable, "-m", "quartercar", "sweep", "--fmu", fmu, "--case", f"mod:n=2,nu={nu}",
                        "--set", "reliefSplit=false", "--freqs", str(f_hz), "--workers", "1", "--no-progress",
                        "--out", str(out)], capture_output=True, text=True, timeout=300,
                       env={**os.environ, "PYTHONPATH": os.path.join(ROOT, "rig")})
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    from quartercar.sweep import read_csv
    (row,) = read_csv(str(out))
    assert row["status"].startswith(("not steady after t_max", "bottomed out at t = ")), row["status"]
    assert row["case"] in p.stderr and row["status"] in p.stderr


def test_the_claims_take_a_point_without_a_steady_state_as_unbounded_and_mark_the_claim(claims_data):
    """A relief point that is not steady, or bottomed out, enters the claims as unbounded: the verdicts
    of eq. (11)'s column are the same whichever of the two it is (its fate near the wheel hop
    depends on the CPU's last bits), and the claims that rest on it are marked."""
    rows, bumps, results = claims_data
    eq11 = C.form_view(by_case(rows), "eq11")
    base = C.evaluate(eq11, C.form_view(bumps, "eq11"))
    assert [c["holds"] for c in base] == [c["holds"] for c in results["eq11"]]
    marked = {c["key"] for c in base if c["unsteady"]}
    assert {"modified_lowers_second_peak", "modified_better_at_high_frequency",
            "modified_controls_both_peaks"} <= marked
    assert not [c for c in results["split"] if c["unsteady"]], "the split form is steady at every point"
    for status in ("bottomed out at t = 3.2 s: planted", "not steady after t_max = 60 s (planted)"):
        flipped = {n: [dict(r) for r in rr] for n, rr in eq11.items()}
        for r in flipped["qc_mod_n2_nu1.0"]:
            if 10.9 <= r["freq_hz"] <= 11.4:
                r.update(steady=False, status=status, T_vel_peak=0.5, T_disp_peak=0.5, T_vel=0.5, T_disp=0.5)
        got = C.evaluate(flipped, C.form_view(bumps, "eq11"))
        assert [c["holds"] for c in got] == [c["holds"] for c in base], status
        assert "unbounded" in next(c for c in got if c["key"] == "modified_lowers_second_peak")["measured"]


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
            "the relief limit ν·k_s·X_i = 29.8 N leaves the wheel-hop resonance almost undamped: no steady "
            "response (unbounded) around 11.1-11.3 Hz vs the conventional peak 2.73 at 3.80 Hz",
        "modified_better_at_high_frequency":
            "not lower at 10.81-11.50 Hz (its own, almost undamped wheel-hop peak, with no steady response "
            "around 11.1-11.3 Hz)",
        "modified_controls_both_peaks":
            "second (wheel-hop) displacement peak unbounded (no steady response) vs conventional n=2 2.73",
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
    """Every point of the paper's sweeps is computed; the points without a steady response are all
    relief-limited, in eq. (11) as printed (its 29.8 N cap leaves the wheel hop almost undamped):
    not steady after t_max with the valve open most of the time, or bottomed out (the response grew
    until the gas volume closed), each saying so; the split form is steady everywhere."""
    rows = claims_data[0]
    shared = [c for c in quartercar_cases() if c.name in C.SHARED_CASES]  # conventional: one column for all
    n_cases = len(shared) + (len(quartercar_cases()) - len(shared)) * len(C.FORMS)
    assert len(rows) == n_cases * len(CLI_FREQS)
    assert failed_points(rows) == [], "\n".join(problem_report(rows))
    uns, bot = unsteady_points(rows), bottomed_out_points(rows)
    for r in uns:
        assert r["relief"] and r["valve_open_frac"] > 0.5 and "relief valve open" in r["status"], r
        assert all(np.isfinite(r[k]) for k in C.CLAIM_KEYS), r
    for r in bot:
        assert r["relief"] and not r["steady"] and re.match(r"bottomed out at t = [0-9.e+-]+ s: ", r["status"]), r
        assert all(np.isfinite(r[k]) for k in C.CLAIM_KEYS), r
    # the conventional dampers and the split form are steady everywhere
    assert not [r for r in uns + bot if not r["relief"] or not r["case"].startswith(("eq11:", "eq11_kt:"))]
    report = problem_report(rows)
    assert len(report) == 1 + len(uns) + len(bot)
    assert all(f"{r['case']} at {r['freq_hz']:g} Hz" in "\n".join(report) for r in uns + bot)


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


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _same_up_to_last_digit(a: str, b: str) -> bool:
    """The same text, each number with decimals the same within one unit of its last printed digit
    (a value on a rounding boundary may print one digit apart on another CPU); whole numbers
    (counts) exactly."""
    if _NUMBER.sub("#", a) != _NUMBER.sub("#", b):
        return False
    for x, y in zip(_NUMBER.findall(a), _NUMBER.findall(b)):
        if not any(ch in x + y for ch in ".e"):
            if x != y:
                return False
            continue
        digits = len(x.split("e")[0].split(".")[1]) if "." in x.split("e")[0] else 0
        exp = int(x.split("e")[1]) if "e" in x else 0
        if abs(float(x) - float(y)) > 1.0001 * 10.0 ** (exp - digits):
            return False
    return True


def _cells(line, n_head, n_tail):
    """A table row -> (first n_head cells, the middle text, last n_tail cells); the middle text (a
    measured number's text) may itself hold '|' (as in |T_vel/T_disp - 1|)."""
    c = line.strip().split("|")[1:-1]
    mid = len(c) - n_tail
    return [x.strip() for x in c[:n_head]], "|".join(c[n_head:mid]).strip(), [x.strip() for x in c[mid:]]


def test_same_up_to_last_digit_compares_what_it_should():
    assert _same_up_to_last_digit("peak 0.1496 m at 3.80 Hz", "peak 0.1497 m at 3.80 Hz")
    assert not _same_up_to_last_digit("peak 0.1496 m at 3.80 Hz", "peak 0.1498 m at 3.80 Hz")
    assert not _same_up_to_last_digit("peak 0.1496 m", "peak 0.1496 s")
    assert not _same_up_to_last_digit("25 of 38", "24 of 38")
    assert _same_up_to_last_digit("1.2e-05", "1.3e-05") and not _same_up_to_last_digit("1.2e-05", "1.4e-05")


def test_docs_claims_md_matches_the_cli(claims_data):
    """docs/claims.md (header, the side-by-side table and every column's numbers), the claims table
    and counts of docs/results.md and the counts in README.md's headline results are what
    `python -m quartercar claims` writes: every verdict (and its mark of a claim resting on points
    without a steady response) exactly, every number of the other claims within one unit of its
    last digit; the marked claims' numbers are the last window
    of a response that is not steady, which differ between CPUs, so only their verdicts are compared."""
    results = claims_data[2]
    want = C.side_by_side(results, C.side_by_side_header(CLI_FREQS, {})).splitlines()
    docs = (pathlib.Path(ROOT) / "docs" / "claims.md").read_text().splitlines()
    regen = "docs/claims.md differs from `python -m quartercar claims`; regenerate it"
    assert len(docs) > len(want) and docs[:2] == want[:2], regen
    ids = [f for f, _, _ in C.FORMS]
    marked = {(f, i) for f in ids for i, c in enumerate(results[f], 1) if c["unsteady"]}
    section, main = ids[0], True  # the side-by-side table first, then one section per other form
    for n, (d, w) in enumerate(zip(docs[:len(want)], want)):
        if w.startswith("## "):
            section, main = next(f for f, t, _ in C.FORMS if w == f"## {t}: our numbers"), False
        if not re.match(r"\| \d+ \|", w):
            assert d == w, f"{regen} (line {n + 1})"
            continue
        head, tail = (3, len(ids)) if main else (1, 1)
        (dh, dm, dt), (wh, wm, wt) = _cells(d, head, tail), _cells(w, head, tail)
        i = int(wh[0])
        assert dh == wh and dt == wt, f"{regen}: claim {i}, {section} (its verdicts)"
        assert (section, i) in marked or _same_up_to_last_digit(dm, wm), f"{regen}: claim {i}, {section}"
    assert docs[len(want):len(want) + 2] == ["", C.NOTES_MARK], "the hand-written notes follow the generated part"
    results_md = (pathlib.Path(ROOT) / "docs" / "results.md").read_text()
    section = results_md.split("## The paper's claims against our model", 1)[1].split("\n## ", 1)[0]
    summary = _table(docs[:docs.index(next(ln for ln in docs if ln.startswith("## ")))])
    assert len(summary) == len(CLAIM_KEYS) + 1
    assert _table(section.splitlines()) == summary, "docs/results.md's claims table differs from docs/claims.md"
    n = C.counts(results)
    prose = " ".join(section.split())
    readme = (pathlib.Path(ROOT) / "README.md").read_text()
    headline = " ".join(readme.split("## Headline results", 1)[1].split("\n## ", 1)[0].split())
    for form, title, _ in C.FORMS:
        assert f"{title}: {n[form]} of {len(CLAIM_KEYS)}" in prose, (form, n[form])
        assert f"{title}: {n[form]} of {len(CLAIM_KEYS)}" in headline, ("README", form, n[form])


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
    # the header is the first line after the '#' provenance lines (tests/python/test_rig_provenance.py)
    header = next(ln for ln in (tmp_path / "sweep_quartercar.csv").read_text().splitlines() if not ln.startswith("#"))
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
        fv = list(csv.DictReader(ln for ln in fh if not ln.startswith("#")))
    assert len(fv) > 800
    for r in fv:
        v = float(r["v_rel"])
        for lab, p in (("conventional n=2", conventional(2)), ("modified n=2, ν=1.0", modified(2, 1.0))):
            want = float(dr.f_damp(v, p))
            # the CSV holds v_rel to 10 significant digits as well: its rounding (<= 5e-10 |v|)
            # moves the force by up to |df/dv|·5e-10|v| (2·5e-10|f| on the v|v| branches)
            tol = 1e-9 * abs(want) + 5e-10 * abs(v * float(dr.dfdzd(v, p))) + 1e-12
            assert abs(float(r[lab]) - want) <= tol, (lab, v, r[lab], want)
