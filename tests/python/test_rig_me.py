"""Model Exchange coupling of the quarter car to the FMU (quartercar.me_coupling, docs/me-coupling.md).

The vehicle states and the FMU's continuous state `energy` are integrated by one solve_ivp
(LSODA) with the FMU's event indicators as terminal events. Checked, for the bump of eqs. (18)-(19)
and the conventional (n=2), the modified (n=2, ν=1) damper with eq. (11) as printed and in the split
relief form (docs/model.md D7, the FMU's default):

* bump peaks equal those of the independent reference (scipy, own damper formulas, restarted at
  every kink; for reliefSplit a split-form damper written below from docs/model.md D7) and of the rig's
  Co-Simulation coupling (quartercar.bump.transient);
* the valve events the FMU reports (valve output changed in fmi2NewDiscreteStates) are as many as
  the crossings of |v_rel| = v_open in the reference solution, at the same times;
* the FMU's `energy` state equals the integral of the loss power f_damp·v_rel over the reference
  trajectory.
"""
import math

import numpy as np
import pytest

from quartercar import damper_ref as dr
from quartercar.bump import peaks_of, transient
from quartercar.fmu_master import FmuDamper
from quartercar.me_coupling import MeDamper, transient_me
from quartercar.model import Bump, QuarterCar
from quartercar.reference import BumpRoad, QuarterCarRef, Reference
from quartercar.sweep import conventional, modified

T_END = 3.0
KEYS = ("x_max", "x_min", "xd_absmax", "x1_max", "x1_min")
CASES = {
    "conventional": conventional(2),
    "modified-eq11": modified(2, 1.0, reliefSplit=False),  # eq. (11) as printed (docs/model.md D7)
    "modified-split": modified(2, 1.0),  # the FMU's default relief form
}
# Measured (docs/me-coupling.md; LSODA, rtol = atol_rel = 1e-8, this machine), worst of the three
# dampers: peaks vs the reference 4.6e-7, whole trajectory vs the reference 1.5e-6 of each state's
# range, peaks vs the CS coupling 3.2e-5 (the CS coupling's own error: CS vs reference 3.2e-5),
# energy vs ∫ loss power 1.2e-6, valve event times vs the reference's crossings 1.25e-6 s.
# Tolerances ~3x those (all far inside the rig's 0.5 %).
TOL_REF = 1.5e-6
TOL_TRAJ = 5e-6
TOL_CS = 1e-4
TOL_ENERGY = 4e-6
TOL_EVENT_T = 4e-6

class SplitScalarDamper:
    """docs/model.md D7's split form of eq. (11), written from the decision (not from the FMU's sources):
    with a relief valve open the piston pressure is capped at p12_limit, but the foot orifice
    still carries the rod's flow, so f_damp = A_P·p12_limit·sgn(ż) + A_R·λ·c12·ż|ż|; closed:
    f_damp = α·c12·ż|ż| (α = A_P + λ A_R)."""

    def __init__(self, p):
        self.p = p
        self.c12, self.lam, self.lim = p.c12, p.lam, p.p12_limit

    def f_damp(self, zd):
        p = self.p
        raw = self.c12 * zd * abs(zd)
        if abs(raw) >= self.lim:
            return p.A_P * math.copysign(self.lim, zd) + p.A_R * self.lam * raw
        return (p.A_P + self.lam * p.A_R) * raw

    def f(self, z, zd):
        return float(dr.f_gas(z, self.p)) + self.f_damp(zd)

    def dfdz(self, z):
        return float(dr.dfdz(z, self.p))

    def dfdzd(self, zd):
        p = self.p
        q = p.A_R * self.lam if abs(self.c12 * zd * zd) >= self.lim else p.A_P + self.lam * p.A_R
        return 2.0 * q * self.c12 * abs(zd)


_trapz = getattr(np, "trapezoid", None) or np.trapz


def _f_damp_ref(p):
    if p.relief and p.reliefSplit:  # the relief valves in the split form (D7, the default)
        return np.vectorize(SplitScalarDamper(p).f_damp)
    return lambda v: dr.f_damp(v, p)


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def case(request, hd_fmu_path):
    """For one damper: the reference solution, the ME and the CS coupling's bump transients."""
    name = request.param
    p = CASES[name]
    ref = Reference(QuarterCarRef(), p, BumpRoad())
    if p.relief and p.reliefSplit:  # the relief valves in the split form (D7, the default)
        ref.sd = SplitScalarDamper(p)
    _, segs = ref.integrate(0.0, T_END, np.zeros(4), dense=True)
    t = np.linspace(0.0, T_END, 30001)
    # the reference's own state order is (x, x1, x', x1'); the rig's (x, x', x1, x1')
    Y = ref.evaluate(segs, t)[[0, 2, 1, 3]]
    me = MeDamper(str(hd_fmu_path), p, instance_name="me_test")
    rme = transient_me(me)
    me.close()
    cs = FmuDamper(str(hd_fmu_path), p, instance_name="cs_test")
    rcs = transient(cs, Bump(), QuarterCar(), t_end=T_END)
    cs.close()
    return dict(name=name, p=p, ref=ref, segs=segs, t=t, Y=Y, me=rme, cs=rcs)


def _errs(a, b):
    return {k: a[k] / b[k] - 1.0 for k in KEYS}


def _fmt(errs, a, b, na, nb):
    return ", ".join(f"{k}: {na} {a[k]:.8g} {nb} {b[k]:.8g} err {e:+.2e}" for k, e in errs.items())


def test_me_bump_peaks_match_reference(case):
    ref = peaks_of(case["t"], case["Y"].T)
    me = case["me"].peaks
    errs = _errs(me, ref)
    assert max(abs(e) for e in errs.values()) < TOL_REF, f"{case['name']}: {_fmt(errs, me, ref, 'ME', 'ref')}"
    # the whole trajectory, not only the peaks (same 0.1 ms grid, relative to each state's range)
    d = np.max(np.abs(case["me"].y - case["Y"].T), axis=0) / np.ptp(case["Y"], axis=1)
    assert np.max(d) < TOL_TRAJ, f"{case['name']}: max state deviation / range {d}"


def test_me_bump_peaks_match_cs_coupling(case):
    me, cs = case["me"].peaks, case["cs"].peaks
    errs = _errs(me, cs)
    assert max(abs(e) for e in errs.values()) < TOL_CS, f"{case['name']}: {_fmt(errs, me, cs, 'ME', 'CS')}"


def _reference_crossings(case):
    """Times where |v_rel| crosses v_open: the reference stops at every |v_rel| = v_relief (± 1e-12)."""
    p = case["p"]
    if not p.relief:
        return []
    out = []
    for ta, tb, sol in case["segs"][:-1]:
        y = sol(tb)
        v = y[2] - y[3]
        if abs(abs(v) - p.v_relief) < 1e-6 * p.v_relief:
            out.append(tb)
    return out


def test_valve_events_equal_reference_crossings(case):
    r = case["me"]
    crossings = _reference_crossings(case)
    valve_events = [e for e in r.events if e[2] != e[3]]
    # a located indicator crossing that does not change the valve would be a missed event
    assert r.n_state_events == len(valve_events), f"{r.n_state_events} state events, {len(valve_events)} changed the valve"
    assert len(valve_events) == len(crossings), (
        f"{case['name']}: {len(valve_events)} valve events, reference: {len(crossings)} crossings of |v_rel| = v_open")
    if crossings:
        dt = np.abs(np.array([e[0] for e in valve_events]) - np.array(crossings))
        assert dt.max() < TOL_EVENT_T, f"event times differ from the reference's crossings by up to {dt.max():.2e} s"
        # each event opens or closes the valve of the side of v_rel (never jumps -1 <-> +1)
        for (te, _, before, after) in valve_events:
            y = case["ref"].evaluate(case["segs"], [te])[:, 0]
            side = 1 if y[2] - y[3] > 0 else -1
            assert (before, after) in ((0, side), (side, 0)), (te, before, after, side)
    else:
        assert case["p"].relief is False and r.n_state_events == 0


def test_energy_equals_integral_of_loss_power(case):
    r = case["me"]
    # ∫ f_damp(v_rel) v_rel dt over the reference trajectory: trapezoid on a 10 µs grid, per
    # reference segment (the integrand is smooth inside each)
    fd = _f_damp_ref(case["p"])
    E = 0.0
    for ta, tb, sol in case["segs"]:
        n = max(int(math.ceil((tb - ta) / 1e-5)), 8)
        tt = np.linspace(ta, tb, n + 1)
        y = sol(tt)
        v = y[2] - y[3]
        E += _trapz(fd(v) * v, tt)
    assert r.energy_end == r.energy[-1]  # the FMU's `energy` output is its continuous state
    assert abs(r.energy_end / E - 1.0) < TOL_ENERGY, f"{case['name']}: FMU energy {r.energy_end:.9g} J, ∫ loss power {E:.9g} J"
    # and it is monotone (loss power >= 0)
    assert np.all(np.diff(r.energy) >= -1e-9 * E)
