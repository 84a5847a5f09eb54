"""Quarter-car rig around the HydraulicDamper FMU.

* accuracy: the FMU-coupled rig against the independent reference (scipy solve_ivp, own damper
  formulas, periodic orbit by Newton shooting) - transmissibility and bump peaks within 0.5 %;
* the paper's claims, each with the measured numbers in its assertion message; claims our model
  does not reproduce are strict xfails (numbers also in docs/claims.md);
* a Dask sweep gives the same numbers as the serial run; the CLI writes figures and CSVs.

Coarse frequency sets keep the file fast (well under 5 minutes on 2 cores).
"""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from quartercar import claims as C
from quartercar.bump import transient, peaks_of
from quartercar.damper_ref import DamperParams
from quartercar.fmu_master import FmuDamper
from quartercar.model import Bump, QuarterCar, SDOF
from quartercar.reference import reference_steady_state, reference_transient
from quartercar.sweep import by_case, conventional, modified, sweep
from quartercar.figures import quartercar_cases, bump_cases
from quartercar.transmissibility import steady_state

TOL = 0.005  # 0.5 %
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


@pytest.mark.parametrize("label,params,f_hz", ACCURACY_POINTS,
                         ids=[f"{l.split()[0]}-{f}Hz" for l, _, f in ACCURACY_POINTS])
def test_rig_transmissibility_matches_reference(damper, label, params, f_hz):
    damper.configure(params)
    rig = steady_state(QuarterCar(), damper, f_hz)
    ref = reference_steady_state(QuarterCar(), params, f_hz)
    assert rig.steady, f"rig not steady at {f_hz} Hz: residual {rig.residual:.2e}, change {rig.amp_change:.2e}"
    assert ref["converged"], f"reference shooting did not converge at {f_hz} Hz"
    errs = {k: _rel(getattr(rig, k), ref[k]) for k in
            ("T_disp", "T_disp_peak", "T_vel", "T_vel_peak", "Tu_disp", "Tu_disp_peak")}
    msg = ", ".join(f"{k}: rig {getattr(rig, k):.6g} ref {ref[k]:.6g} err {e:.2e}" for k, e in errs.items())
    assert max(errs.values()) < TOL, f"{label} at {f_hz} Hz: {msg}"


@pytest.mark.parametrize("params,f_hz", [(conventional(2), 1.0), (modified(2, 1.0), 1.2), (modified(2, 0.7), 5.0)],
                         ids=["conv-1Hz", "mod1.0-1.2Hz", "mod0.7-5Hz"])
def test_rig_sdof_matches_reference(damper, params, f_hz):
    """Base-excited SDOF of Figs. 3-4: displacement transmissibility and p12 amplitude."""
    damper.configure(params)
    rig = steady_state(SDOF(), damper, f_hz)
    ref = reference_steady_state(SDOF(), params, f_hz)
    assert rig.steady and ref["converged"]
    for k in ("T_disp", "T_vel_peak", "p12_amp"):
        assert _rel(getattr(rig, k), ref[k]) < TOL, f"{k}: rig {getattr(rig, k):.6g} ref {ref[k]:.6g}"


@pytest.mark.parametrize("params", [conventional(2), modified(2, 1.0)], ids=["conventional", "modified"])
def test_rig_bump_peaks_match_reference(damper, params):
    damper.configure(params)
    rig = transient(damper, Bump(), QuarterCar(), t_end=3.0)
    t, Y = reference_transient(QuarterCar(), params, Bump(), 3.0)
    ref = peaks_of(t, Y.T)
    msg = ", ".join(f"{k}: rig {rig.peaks[k]:.6g} ref {ref[k]:.6g}" for k in ("x_max", "xd_absmax", "x1_max", "x_min"))
    for k in ("x_max", "xd_absmax", "x1_max", "x_min"):
        assert _rel(rig.peaks[k], ref[k]) < TOL, msg


# --------------------------------------------------------------------------- the paper's claims
# coarse log grid plus the frequencies where the curves have their narrow peaks
CLAIM_FREQS = np.union1d(np.geomspace(0.5, 20.0, 25), [0.92, 1.05, 1.26, 1.42, 3.8, 10.8, 11.2])


@pytest.fixture(scope="module")
def claims(fmu):
    rows = sweep(quartercar_cases(), CLAIM_FREQS, fmu, n_workers=1, progress=False)
    bumps = {}
    for c in bump_cases():
        d = FmuDamper(fmu, c.damper, instance_name="bump")
        r = transient(d, Bump(), QuarterCar(), t_end=3.0)
        d.close()
        bumps[c.name] = (r.t, r.y[:, 0], r.y[:, 1], r.y[:, 2])
    out = {}
    for c in C.evaluate(by_case(rows), bumps):
        out.setdefault(c["test"], []).append(c)
    return out


def _check(claims, name):
    for c in claims[name]:
        assert c["holds"], f"{c['claim']} ({c['paper']}): {c['measured']}"


def test_claim_conventional_two_peaks(claims):
    _check(claims, "test_claim_conventional_two_peaks")


@pytest.mark.xfail(strict=True, reason="the n=2 orifice damping nearly locks the suspension: the second "
                   "peak is at sqrt(k_t/(m_s+m_u))/2π ≈ 3.8 Hz, not at the unsprung resonance (11 Hz)")
def test_claim_second_peak_is_unsprung_resonance(claims):
    _check(claims, "test_claim_second_peak_is_unsprung_resonance")


def test_claim_modified_equals_conventional_at_low_frequency(claims):
    _check(claims, "test_claim_modified_equals_conventional_at_low_frequency")


@pytest.mark.xfail(strict=True, reason="the modified damper's wheel-hop resonance (~11.2 Hz) is almost "
                   "undamped (relief limit ν·k_s·X_i ≈ 30 N): there the response grows far above the "
                   "conventional second peak and is not steady after t_max")
def test_claim_modified_lowers_second_peak(claims):
    _check(claims, "test_claim_modified_lowers_second_peak")


@pytest.mark.xfail(strict=True, reason="near 11 Hz the modified damper's own, almost undamped wheel-hop "
                   "peak exceeds the conventional transmissibility")
def test_claim_modified_better_at_high_frequency(claims):
    _check(claims, "test_claim_modified_better_at_high_frequency")


def test_claim_n4_lowers_second_raises_first(claims):
    _check(claims, "test_claim_n4_lowers_second_raises_first")


@pytest.mark.xfail(strict=True, reason="the modified damper's first displacement peak is slightly above "
                   "that of conventional n=4")
def test_claim_modified_controls_both_peaks(claims):
    _check(claims, "test_claim_modified_controls_both_peaks")


def test_claim_low_nu_large_resonant_peak(claims):
    _check(claims, "test_claim_low_nu_large_resonant_peak")


def test_claim_lower_nu_better_at_high_frequency(claims):
    _check(claims, "test_claim_lower_nu_better_at_high_frequency")


def test_claim_velocity_vs_displacement(claims):
    _check(claims, "test_claim_velocity_vs_displacement")


def test_claim_bump_modified_lowers_sprung_peaks(claims):
    _check(claims, "test_claim_bump_modified_lowers_sprung_peaks")


@pytest.mark.xfail(strict=True, reason="with the relief force limit ν·k_s·X_i ≈ 30 N the modified "
                   "suspension oscillates longer after the bump")
def test_claim_bump_sprung_less_oscillatory(claims):
    _check(claims, "test_claim_bump_sprung_less_oscillatory")


@pytest.mark.xfail(strict=True, reason="the modified unsprung peak is much (~60 %) larger, not slightly")
def test_claim_bump_unsprung_slightly_larger(claims):
    _check(claims, "test_claim_bump_unsprung_slightly_larger")


@pytest.mark.xfail(strict=True, reason="the wheel-hop mode is almost undamped with the 30 N relief limit")
def test_claim_bump_unsprung_fewer_oscillations(claims):
    _check(claims, "test_claim_bump_unsprung_fewer_oscillations")


@pytest.mark.xfail(strict=True, reason="n=6 part holds; the modified damper's sprung response has more "
                   "oscillations than conventional n=6")
def test_claim_bump_n6(claims):
    _check(claims, "test_claim_bump_n6")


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
