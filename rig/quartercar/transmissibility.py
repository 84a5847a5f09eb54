"""Steady-state harmonic response and transmissibility (definitions in docs/rig.md).

For excitation ``x_i = X_i sin(w t)`` (period T):

* the rig starts from a first-harmonic-balance estimate of the periodic state
  (:func:`quartercar.model.harmonic_balance_state`), so little transient is left;
* it integrates in windows of ``M`` whole periods (``M T >= window_min``) and declares the
  response *steady* when, over the last window,
    - the periodicity residual ``max|q(t) - q(t - T)| / A_q`` and
    - the relative change of the amplitudes between the last two successive windows
  are both below ``tol`` for the sprung displacement and velocity (q = x, xd);
  a slowly decaying free oscillation at the sprung-mass frequency (relief valves saturated)
  is not T-periodic and is caught by the residual;
* amplitudes over the last window:
    - fundamental: ``|2/(M T) ∫ q e^{-i w t} dt|`` (Fourier projection over whole periods),
    - peak: ``(max q - min q)/2``;
* transmissibilities: displacement ``A_x / X_i``, velocity ``A_xd / (w X_i)`` (both for the
  fundamental and for the peak amplitude); the same for the unsprung mass.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, asdict

import numpy as np

from .model import Harmonic, harmonic_balance_state
from .fmu_master import BottomedOut, CoSimulation, RejectedState

SAMPLES_PER_PERIOD = 256


def hermite(t, y, yd, tq):
    """Cubic Hermite interpolation of states (rows) at query times tq (sorted, inside t)."""
    t = np.asarray(t)
    i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    s = ((tq - t[i])[:, None]) / h
    y0, y1, d0, d1 = y[i], y[i + 1], yd[i] * h, yd[i + 1] * h
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * d1)


def fundamental(tq, q, omega):
    """Amplitude and phasor of the component at omega (tq uniform, covering whole periods, endpoint excl.)."""
    e = np.exp(-1j * omega * tq)
    c = 2.0 * np.mean(q * e[:, None], axis=0) if q.ndim == 2 else 2.0 * np.mean(q * e)
    return np.abs(c), c


def half_p2p(q):
    return 0.5 * (np.max(q, axis=0) - np.min(q, axis=0))


@dataclass
class SteadyResult:
    freq_hz: float
    steady: bool
    t_end: float
    window_periods: int
    T_disp: float  # sprung displacement transmissibility (fundamental)
    T_disp_peak: float  # sprung displacement transmissibility (peak amplitude)
    T_vel: float
    T_vel_peak: float
    Tu_disp: float  # unsprung (quarter car) / 0 (sdof)
    Tu_disp_peak: float
    z_amp: float  # peak |s_rel| [m]
    vrel_amp: float  # peak |v_rel| [m/s]
    p12_amp: float  # peak |p12| [Pa] (FMU output)
    fdamp_amp: float  # peak |f_damp| [N]
    beta_peak: float  # FMU beta at the instant of peak |v_rel|
    beta_eq: float  # equivalent viscous damping ratio from the dissipated energy per period
    valve_open_frac: float  # fraction of time a relief valve is open
    residual: float  # periodicity residual of the last window
    amp_change: float  # relative amplitude change between the last two windows
    n_extrapolations: int  # period-map fixed-point extrapolations used (accelerate)
    n_steps: int
    n_rejected: int
    n_evals: int
    wall_s: float
    # "steady", "not steady after t_max ... (<cause>)", "bottomed out at t = ... s: ..." (the response
    # grew until the gas volume closed: amplitudes of the last period before it) or "failed: <reason>"
    status: str = ""
    n_extrapolations_rejected: int = 0  # extrapolated states outside the model's domain, not used

    def as_dict(self):
        return asdict(self)


def _window_metrics(tr, t0, t1, omega, T):
    t, y, yd, _ = tr.arrays()
    M = int(round((t1 - t0) / T))
    N = SAMPLES_PER_PERIOD * M
    tq = t0 + (t1 - t0) * np.arange(N) / N
    Y = hermite(t, y, yd, tq)
    Yl = hermite(t, y, yd, tq - T)  # one period earlier
    return tq, Y, Yl


def mpe_extrapolate(samples, scales):
    """Minimal-polynomial extrapolation of the fixed point of the period map from stroboscopic
    samples y(t0 + kT), k = 0..K+1 (K = number of states). Exact for an affine period map."""
    S = np.asarray(samples) / scales
    D = np.diff(S, axis=0)  # K+1 differences
    K = D.shape[0] - 1
    U = D[:K].T
    c, *_ = np.linalg.lstsq(U, -D[K], rcond=1e-10)
    g = np.append(c, 1.0)
    den = g.sum()
    if not np.isfinite(den) or abs(den) < 1e-12:
        return None
    y = (g[:, None] * S[:K + 1]).sum(axis=0) / den
    return (y * scales).tolist() if np.all(np.isfinite(y)) else None


def steady_state(model, damper, f_hz: float, X: float = 1.86e-3, **kw) -> SteadyResult:
    """Steady-state harmonic response (see :func:`_steady_state`). If the response leaves the
    model's domain (the gas volume V0 + A_R s_rel closes: the damper bottoms out, e.g. in an almost
    undamped resonance growing without bound) the point is returned with steady=False, the
    amplitudes of the last period before it and ``status = "bottomed out at t = ... s: ..."``. Only
    a point that could not be computed for a numerical reason is ``"failed: <reason>"`` (NaN
    amplitudes)."""
    wall0 = time.perf_counter()
    try:
        r = _steady_state(model, damper, f_hz, X, **kw)
        if r.status.startswith("bottomed out") and r.n_extrapolations > 0:
            # the extrapolated fixed point is a guess: one that led out of the domain is rejected,
            # and the point is integrated again from the start without extrapolation
            first = r.status.split(":", 1)[0]
            n_ex = r.n_extrapolations
            r = _steady_state(model, damper, f_hz, X, **{**kw, "accelerate": False})
            r.status = (f"{r.status} (integrated without extrapolation: after {n_ex} extrapolated restart(s) "
                        f"the point had {first})")
            r.wall_s = time.perf_counter() - wall0
        return r
    except (RuntimeError, ValueError, ZeroDivisionError, OverflowError) as e:
        nan = float("nan")
        vals = {k: nan for k in SteadyResult.__dataclass_fields__}
        vals.update(freq_hz=f_hz, steady=False, status=f"failed: {e}", window_periods=0,
                    n_extrapolations=0, n_steps=0, n_rejected=0, n_evals=0,
                    wall_s=time.perf_counter() - wall0)
        return SteadyResult(**vals)


def _steady_state(model, damper, f_hz: float, X: float = 1.86e-3, *, tol: float = 1e-3,
                 window_min: float = 0.2, settle_periods: int = 3, settle_min: float = 0.3,
                 t_max: float = 60.0, rtol: float = 1e-6, atol_rel: float = 1e-6,
                 accelerate: bool = True, max_extrapolations: int = 8, y0=None) -> SteadyResult:
    """Integrate the harmonic response of ``model`` with ``damper`` until steady; return amplitudes.

    accelerate: when the stroboscopic samples y(kT) converge slowly (lightly damped free
    oscillations with the relief valves open), jump to the fixed point of the period map
    extrapolated from the last K+2 samples (:func:`mpe_extrapolate`) and continue integrating from
    there. The extrapolation only chooses a better initial state; steadiness is always verified
    afterwards by plain integration over two windows.
    """
    wall0 = time.perf_counter()
    road = Harmonic.from_hz(f_hz, X)
    omega, T = road.omega, 1.0 / f_hz
    y_hb, amps = harmonic_balance_state(model, damper.force, omega, X, return_amplitudes=True,
                                       z_max=0.5 * damper.params.V0 / damper.params.A_R)
    if y0 is None:
        y0 = y_hb
    nst = model.n_states
    floor = [X if i % 2 == 0 else X * omega for i in range(nst)]
    scales = np.array([max(a, 1e-2 * fl) for a, fl in zip(amps, floor)])
    atol = (atol_rel * scales).tolist()
    sim = CoSimulation(model, road, damper, y0=y0, rtol=rtol, atol=atol, h_max=T / 16)
    M = max(1, math.ceil(window_min / T - 1e-9))
    Tw = M * T
    n_settle = max(settle_periods, math.ceil(settle_min / T - 1e-9))
    k = n_settle
    strobe = []
    since = 0  # periods since the last (re)start
    n_extrap = 0
    n_extrap_rejected = 0
    qidx = [0, 1]  # sprung displacement, velocity
    steady = False
    residual = amp_change = math.inf
    K = nst
    bottom = None  # BottomedOut, if the response leaves the model's domain
    try:
        sim.advance(k * T)
        strobe.append(list(sim.y))
        while True:
            k += 1
            since += 1
            t_now = k * T
            sim.advance(t_now)
            strobe.append(list(sim.y))
            if since >= 2 * M:
                tq, Y, Yl = _window_metrics(sim.traj, t_now - Tw, t_now, omega, T)
                tq0, Y0, _ = _window_metrics(sim.traj, t_now - 2 * Tw, t_now - Tw, omega, T)
                amp, amp0 = half_p2p(Y), half_p2p(Y0)
                fa, _ = fundamental(tq, Y, omega)
                fa0, _ = fundamental(tq0, Y0, omega)
                sc = np.maximum(amp[qidx], 1e-300)
                residual = float(np.max(np.max(np.abs(Y[:, qidx] - Yl[:, qidx]), axis=0) / sc))
                cur = np.concatenate([amp[qidx], fa[qidx]])
                prev = np.concatenate([amp0[qidx], fa0[qidx]])
                amp_change = float(np.max(np.abs(cur - prev) / np.maximum(np.abs(cur), 1e-300)))
                if residual < tol and amp_change < tol:
                    steady = True
                    break
            if t_now + T > t_max + 1e-9:
                if since < 2 * M:  # make sure a window exists for the report
                    t_now = k * T + (2 * M - since) * T
                break
            if accelerate and n_extrap < max_extrapolations and len(strobe) >= K + 2:
                S = np.asarray(strobe[-(K + 2):])
                d = np.abs(np.diff(S, axis=0)) / scales
                slow = d[-1].max() > 0.2 * tol and d[-1].max() > 0.05 * d[0].max()
                if slow:
                    y_star = mpe_extrapolate(S, scales)
                    if y_star is not None and np.max(np.abs(np.asarray(y_star) - S[-1]) / scales) < 50.0:
                        try:
                            sim.restart(y_star)
                        except RejectedState:  # outside the domain: go on integrating without it
                            n_extrap_rejected += 1
                            n_extrap += 1  # counts against the budget, so it is not tried forever
                        else:
                            strobe = [list(y_star)]
                            since = 0
                            n_extrap += 1
    except BottomedOut as e:
        bottom = e
    if bottom is not None:
        # the amplitudes of the last whole period before the damper bottomed out (a lower bound of
        # the growing response); the point's status says what happened, and when
        t_first = sim.traj.t[0]
        t1 = math.floor((bottom.t + 1e-12) / T) * T
        if t1 - T < t_first:  # no whole period recorded since the last restart: what there is
            t1 = bottom.t
        M, Tw = 1, min(T, t1 - t_first)
        tq = t1 - Tw + Tw * np.arange(SAMPLES_PER_PERIOD) / SAMPLES_PER_PERIOD
        t_tr, y_tr, yd_tr, _ = sim.traj.arrays()
        Y = hermite(t_tr, y_tr, yd_tr, tq)
        amp = half_p2p(Y)
        fa, _ = fundamental(tq, Y, omega)
    elif not steady and since < 2 * M:
        sim.advance(t_now)
        tq, Y, Yl = _window_metrics(sim.traj, t_now - Tw, t_now, omega, T)
        amp = half_p2p(Y)
        fa, _ = fundamental(tq, Y, omega)

    # damper quantities over the last window, evaluated by the FMU on the dense grid
    rel = np.array([model.rel(Y[j], road.x(float(tq[j])), road.v(float(tq[j]))) for j in range(len(tq))])
    names = ("p12", "f_damp", "beta", "valve")
    reader = damper.make_reader(names)
    outs = np.empty((len(tq), len(names)))
    for j in range(len(tq)):
        damper.force(rel[j, 0], rel[j, 1])
        outs[j] = reader()
    jpk = int(np.argmax(np.abs(rel[:, 1])))
    vamp = float(np.abs(rel[jpk, 1]))
    energy = float(np.mean(outs[:, 1] * rel[:, 1]) * Tw) / M  # dissipated energy per period
    zf, _ = fundamental(tq, rel[:, 0], omega)
    crit = 2.0 * math.sqrt(damper.params.m * damper.params.k)
    beta_eq = energy / (math.pi * omega * zf ** 2) / crit if zf > 0 else 0.0
    # restore the FMU inputs to the final state (not needed further, but keeps it consistent)
    y_end = sim.y
    s_end, v_end = model.rel(y_end, road.x(sim.t), road.v(sim.t))
    damper.force(s_end, v_end)

    wX, wV = X, omega * X
    quarter = model.n_states == 4
    open_frac = float(np.mean(outs[:, 3] != 0))
    if steady:
        status = "steady"
    elif bottom is not None:
        status = (f"bottomed out at t = {bottom.t:.4g} s: the response grew until the gas volume closed "
                  f"(s_rel = {bottom.s_rel:.4g} m; V0 + A_R*s_rel -> 0), an unbounded resonance; amplitudes of "
                  f"the last period before it (sprung displacement {amp[0]:.3g} m)")
    else:
        status = (f"not steady after t_max = {t_max:g} s (periodicity residual {residual:.2g}, amplitude "
                  f"change {amp_change:.2g}, tolerance {tol:g})")
        if open_frac > 0.5:
            p = damper.params
            status += (f": relief valve open {open_frac:.0%} of the last window, the damping force is capped "
                       f"at nu*k*X_i = {p.nu * p.k * p.X_i:.3g} N, which leaves the resonance lightly damped")
    return SteadyResult(
        freq_hz=f_hz, steady=steady, t_end=sim.t, window_periods=M,
        T_disp=float(fa[0] / wX), T_disp_peak=float(amp[0] / wX),
        T_vel=float(fa[1] / wV), T_vel_peak=float(amp[1] / wV),
        Tu_disp=float(fa[2] / wX) if quarter else 0.0,
        Tu_disp_peak=float(amp[2] / wX) if quarter else 0.0,
        z_amp=float(np.max(np.abs(rel[:, 0]))), vrel_amp=vamp,
        p12_amp=float(np.max(np.abs(outs[:, 0]))), fdamp_amp=float(np.max(np.abs(outs[:, 1]))),
        beta_peak=float(abs(outs[jpk, 2])), beta_eq=float(beta_eq),
        valve_open_frac=open_frac,
        residual=residual, amp_change=amp_change, n_extrapolations=n_extrap - n_extrap_rejected,
        n_extrapolations_rejected=n_extrap_rejected,
        n_steps=sim.n_accepted, n_rejected=sim.n_rejected, n_evals=sim.n_evals,
        wall_s=time.perf_counter() - wall0,
        status=status)
