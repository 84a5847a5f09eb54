"""Co-simulation master for the full/half car: one damper FMU instance per corner.

The coupling is the quarter car's (docs/rig.md), extended to several FMUs: the vehicle is
integrated here by an embedded Dormand-Prince 5(4) pair; at every stage each corner's FMU gets
that stage's ``s_rel, v_rel`` (``fmi2SetReal``) and returns ``f`` (``fmi2GetReal``, direct
feedthrough); after an accepted step every FMU gets ``fmi2DoStep(t, h)``. Rejected steps never
reach the FMUs. Steps end on the road's kinks (every wheel's, with its wheelbase delay) and on the
dampers' kinks (v_rel = 0 and the relief-valve opening velocities of any corner: the first
crossing in a trial step, located on the cubic Hermite interpolant of that corner's v_rel). A
stiffness cap ``h <= 0.9 * 3.3 / max_j(|df_j/dv_j| mu_j)`` with ``mu_j`` the corner's inverse
effective mass (wheel + body at the corner) keeps the explicit step stable.

With a semi-active ``control`` (:class:`quartercar.control.Control`, not passive) the master samples the
measured signals of every corner (body velocity at the corner, wheel velocity) at the controller's
ticks (a fixed period, on which the steps end, or every accepted step with period 0), sets each
damper's ``u_orifice`` (``fmi2SetReal`` of value reference 3) between steps, held until the next tick
(zero-order hold), recomputes the corners' kinks (the valve opening velocities move with u) and the
first stage of the next step (the force changed at the tick). A passive control is no controller:
the run is the one without control, bit for bit.

A run that cannot make progress stops with :class:`IntegrationError` after a bounded number of
steps: a step rejected at the smallest step size :data:`H_MIN` (the error controller cannot meet
the tolerance: an unstable model), a displacement beyond :data:`MAX_DISPLACEMENT` or a body angle
beyond :data:`MAX_ANGLE` (a diverging response; the equations hold for small angles), less than :data:`STALL_WINDOW` x :data:`STALL_MEAN_STEP` (1e-7 s) advanced in the last
:data:`STALL_WINDOW` trial steps, or more trial steps than ``max_steps`` (default
:func:`step_budget`).
"""
from __future__ import annotations

import ctypes
import math
import time
from dataclasses import dataclass

import numpy as np

from .fmu_master import _A, _C, _E, PythonDamper, _remember_inputs
from .vehicle import FullCar, VehicleEquations, WheelInputs

_AN = [np.array(a) for a in _A]
_EN = np.array(_E)


class _StageFailure(Exception):
    pass


class IntegrationError(RuntimeError):
    """The integration cannot make progress (see the module docstring)."""


#: smallest step size [s]; a step rejected at it ends the run
H_MIN = 1e-10
#: the model's domain: body and wheel displacements [m] and body angles [rad] (small angles)
MAX_DISPLACEMENT = 10.0
MAX_ANGLE = 1.0
#: trial steps over which at least STALL_WINDOW * STALL_MEAN_STEP seconds must be advanced
STALL_WINDOW = 2000
STALL_MEAN_STEP = 1e-7


def step_budget(t_span: float, h_max: float) -> int:
    """Default bound on the trial steps of a run over ``t_span`` seconds: 100 times the steps at
    ``h_max``, at least 200 000 (a random-road run at rtol 1e-5 takes about 800 per second)."""
    return int(max(200_000, 100 * t_span / h_max))


def fast_output_reader(damper, names=("f", "f_damp", "valve", "lossPower")):
    """Read Real and Integer outputs of an FmuDamper with raw ctypes calls (at the inputs last set)."""
    if isinstance(damper, PythonDamper):
        return damper.make_reader(names)
    reals = [nm for nm in names if damper.vars[nm].type == "Real"]
    ints = [nm for nm in names if damper.vars[nm].type != "Real"]
    vr_r = (ctypes.c_uint * max(1, len(reals)))(*[damper.vr(n) for n in reals])
    val_r = (ctypes.c_double * max(1, len(reals)))()
    vr_i = (ctypes.c_uint * max(1, len(ints)))(*[damper.vr(n) for n in ints])
    val_i = (ctypes.c_int * max(1, len(ints)))()
    get_r = damper.fmu._functions["fmi2GetReal"]
    get_i = damper.fmu._functions["fmi2GetInteger"]
    c = damper.fmu.component
    pos = [(True, reals.index(n)) if n in reals else (False, ints.index(n)) for n in names]

    def read():
        if reals and get_r(c, vr_r, len(reals), val_r) > 1:
            raise RuntimeError("FMU error in fmi2GetReal")
        if ints and get_i(c, vr_i, len(ints), val_i) > 1:
            raise RuntimeError("FMU error in fmi2GetInteger")
        return [float(val_r[k]) if isr else float(val_i[k]) for isr, k in pos]
    return read


@dataclass
class VehicleTrajectory:
    t: np.ndarray
    y: np.ndarray
    yd: np.ndarray  # derivative at the start of the step that follows each point
    yd_end: np.ndarray | None = None  # with control: at the end of the step that reaches each point
    u_t: np.ndarray | None = None  # with control: the ticks [s] ...
    u: np.ndarray | None = None  # ... and the u_orifice per corner set at each (held until the next)


class VehicleCoSimulation:
    """Integrate a :class:`FullCar` over a road at constant speed with one damper per corner."""

    def __init__(self, car: FullCar, road, speed: float, dampers, rtol: float = 1e-6, atol_rel: float = 1e-5,
                 h_max: float = 2e-3, y0=None, kinks: bool = True, reset_dampers: bool = True,
                 max_steps: int | None = None, control=None):
        self.car = car
        self.max_steps = max_steps
        self.eq = VehicleEquations(car)
        self.inputs = WheelInputs(car, road, speed)
        if len(dampers) != self.eq.nc:
            raise ValueError(f"{car.name} needs {self.eq.nc} dampers, got {len(dampers)}")
        self.dampers = list(dampers)
        for d in self.dampers:
            if reset_dampers:
                d.configure(d.params, start_time=0.0)
            _remember_inputs(d)
        self._force = [d.force for d in self.dampers]
        n = self.eq.n_states
        self.n = n
        self.t = 0.0
        self.y = np.array(y0, dtype=float) if y0 is not None else np.zeros(n)
        sc = atol_rel * max(self.inputs.scale, 1e-3)
        w = 2 * math.pi * 2.0
        nq = self.eq.nq
        self.atol = np.array([sc] * nq + [sc * w] * nq)
        self.atol[1:self.eq.nb] /= max(car.wheelbase, 1.0)  # angles
        self.atol[nq + 1:nq + self.eq.nb] /= max(car.wheelbase, 1.0)
        self.rtol = rtol
        self.h_max = h_max
        self.h = min(h_max, 1e-4)
        self._bps = [b for b in self.inputs.breakpoints if b > 0]
        self._s_min = [-0.999 * d.params.V0 / d.params.A_R for d in self.dampers]
        self._use_kinks = kinks
        self._kinks = [sorted(d.kinks()) if kinks else [] for d in self.dampers]
        self.n_accepted = self.n_rejected = self.n_evals = self.n_kinks = 0
        self.ts, self.ys, self.yds = [], [], []
        self._k1 = self._deriv(self.t, self.y)
        self._sv0 = self._last
        self.control = control if (control is not None and control.active) else None
        if self.control is not None:
            from .control import Controller
            self._ctl = Controller(self.control, [d.params for d in self.dampers])
            self._u = [None] * self.eq.nc
            self.u_t, self.u_log, self.yd_end = [], [], []
            self._tick_k = 0
            self._next_tick = self.t
            self._control_tick()
        self._append()

    def _measured(self, y):
        """(body vertical velocity at each corner, wheel velocity) of state y."""
        eq = self.eq
        nq, nb = eq.nq, eq.nb
        zd, thd = y[nq], y[nq + 1]
        phd = y[nq + 2] if nb == 3 else 0.0
        vb = [zd - eq.x[j] * thd + eq.y[j] * phd for j in range(eq.nc)]
        vw = [y[nq + nb + j] for j in range(eq.nc)]
        return vb, vw

    def _control_tick(self):
        """At a controller tick (self.t): new u per corner from the measured signals, set on the dampers;
        kinks and the first stage of the next step recomputed if any u changed."""
        u = self._ctl.u(*self._measured(self.y))
        changed = False
        for j, d in enumerate(self.dampers):
            if u[j] != self._u[j]:
                d.set_u(u[j])
                changed = True
                if self._use_kinks:
                    self._kinks[j] = sorted(d.kinks())
        self._u = u
        self.u_t.append(self.t)
        self.u_log.append(list(u))
        if changed:
            self._k1 = self._deriv(self.t, self.y)
            self._sv0 = self._last
        self._tick_k += 1
        self._next_tick = self._tick_k * self.control.period

    # one stage: road, travels, four FMU evaluations, vehicle equations
    def _deriv(self, t, y):
        zr, _ = self.inputs.at_scalar(t)
        s, v = self.eq.rel(y)
        f = []
        for j, force in enumerate(self._force):
            if not (s[j] > self._s_min[j]) or not math.isfinite(v[j]):
                raise _StageFailure
            f.append(force(s[j], v[j]))
        self.n_evals += 1
        self._last = (v, f)
        return self.eq.deriv(y, s, f, zr)

    def _append(self, yd_end=None):
        self.ts.append(self.t)
        self.ys.append(self.y.copy())
        self.yds.append(self._k1.copy())
        if self.control is not None:
            self.yd_end.append(self._k1.copy() if yd_end is None else yd_end)

    def _attempt(self, t, y, k1, h):
        K = np.empty((7, self.n))
        K[0] = k1
        v0, f0 = self._sv0
        nc = self.eq.nc
        cmax = [0.0] * nc
        yi = y
        for i in range(1, 7):
            yi = y + h * (_AN[i] @ K[:i])
            try:
                K[i] = self._deriv(t + _C[i] * h, yi)
            except _StageFailure:
                return None
            v1, f1 = self._last
            for j in range(nc):
                dv = v1[j] - v0[j]
                if dv > 1e-12 or dv < -1e-12:
                    c = abs((f1[j] - f0[j]) / dv)
                    if c > cmax[j]:
                        cmax[j] = c
        e = h * (_EN @ K)
        sc = self.atol + self.rtol * np.maximum(np.abs(y), np.abs(yi))
        err = math.sqrt(float(np.mean((e / sc) ** 2)))
        return K, yi, err, cmax

    @staticmethod
    def _region(kinks, v):
        r = 0
        for kv in kinks:
            if v >= kv:
                r += 1
        return r

    def _rel_acc(self, yd, j):
        """d v_rel/dt of corner j from a state derivative."""
        eq = self.eq
        nq, nb = eq.nq, eq.nb
        a = yd[nq] - eq.x[j] * yd[nq + 1] - yd[nq + nb + j]
        if nb == 3:
            a += eq.y[j] * yd[nq + 2]
        return a

    @staticmethod
    def _locate(h, v0, a0, v1, a1, kv):
        d0, d1 = a0 * h, a1 * h

        def p(s):
            s2 = s * s
            s3 = s2 * s
            return (2 * s3 - 3 * s2 + 1) * v0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * v1 + (s3 - s2) * d1 - kv
        lo, hi = 0.0, 1.0
        plo = p(lo)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            pm = p(mid)
            if (pm > 0) == (plo > 0):
                lo, plo = mid, pm
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def _no_progress(self, why):
        return IntegrationError(f"{self.car.name}: no progress at t = {self.t:.6g} s after {self.n_accepted} "
                                f"accepted and {self.n_rejected} rejected steps: {why}; the parameters make the "
                                "model unstable or too stiff for the explicit integrator")

    def _check_domain(self, y):
        nb, nq = self.eq.nb, self.eq.nq
        q = np.abs(y[:nq])
        ang = float(q[1:nb].max())
        disp = max(float(q[0]), float(q[nb:].max()))
        if not (ang <= MAX_ANGLE and disp <= MAX_DISPLACEMENT):
            raise self._no_progress(f"the response diverged (largest displacement {disp:.3g} m, body angle "
                                    f"{ang:.3g} rad; the model holds up to {MAX_DISPLACEMENT:g} m and "
                                    f"{MAX_ANGLE:g} rad)")

    def advance(self, t_end: float, progress=None):
        """Integrate up to exactly t_end. ``progress``: optional callable(t) after accepted steps.
        Raises :class:`IntegrationError` if the run cannot make progress (module docstring)."""
        budget = self.max_steps or step_budget(t_end - self.t, self.h_max)
        n_try0 = self.n_accepted + self.n_rejected
        mark_n, mark_t = n_try0, self.t
        while self.t < t_end - 1e-14 * max(1.0, abs(t_end)):
            n_try = self.n_accepted + self.n_rejected
            if n_try - n_try0 >= budget:
                raise self._no_progress(f"{budget} trial steps (the step budget) did not reach t = {t_end:g} s")
            if n_try - mark_n >= STALL_WINDOW:
                if self.t - mark_t < STALL_WINDOW * STALL_MEAN_STEP:
                    raise self._no_progress(f"the last {n_try - mark_n} trial steps advanced {self.t - mark_t:.3g} s")
                mark_n, mark_t = n_try, self.t
            t, y, k1 = self.t, self.y, self._k1
            target = t_end
            while self._bps and self._bps[0] <= t + 1e-14:
                self._bps.pop(0)
            if self._bps and self._bps[0] < target:
                target = self._bps[0]
            ctl = self.control
            if ctl is not None and ctl.period > 0 and self._next_tick < target:
                target = self._next_tick
            h = min(self.h, self.h_max)
            last = False
            if t + h >= target - 1e-12 * max(1.0, target):
                h = target - t
                last = True
            self._sv0 = self._last
            res = self._attempt(t, y, k1, h)
            landing = False
            if res is not None and any(self._kinks):
                v0 = self._sv0[0]
                v1 = self._last[0]
                th_min = 1.0
                for j, kinks in enumerate(self._kinks):
                    r0, r1 = self._region(kinks, v0[j]), self._region(kinks, v1[j])
                    if r0 != r1:
                        kv = kinks[r0] if r1 > r0 else kinks[r0 - 1]
                        th = self._locate(h, v0[j], self._rel_acc(k1, j), v1[j], self._rel_acc(res[0][6], j), kv)
                        th_min = min(th_min, th)
                if th_min < 0.999 and th_min * h > 1e-9:
                    h = th_min * h
                    last = False
                    landing = True
                    self.n_kinks += 1
                    self._last = self._sv0
                    res = self._attempt(t, y, k1, h)
            if res is None:
                self.n_rejected += 1
                self.h = 0.25 * h
                self._last = self._sv0
                if self.h < 1e-12:
                    raise IntegrationError(f"step size underflow at t={t}: gas volume V0 + A_R*s_rel <= 0?")
                continue
            K, y_new, err, cmax = res
            if err <= 1.0:
                for d in self.dampers:
                    d.do_step(t, h)
                self.t = target if last else t + h
                self.y = y_new
                self._k1 = K[6]
                self.n_accepted += 1
                if ctl is not None and (ctl.period == 0
                                        or self.t >= self._next_tick - 1e-12 * max(1.0, self._next_tick)):
                    self._control_tick()
                    self._append(K[6])
                else:
                    self._append()
                self._check_domain(y_new)
                if progress is not None:
                    progress(self.t)
                fac = 0.9 * err ** -0.2 if err > 0 else 5.0
                fac = min(5.0, max(0.2, fac))
                if not (last or landing) or h >= self.h:
                    self.h = h * fac
            else:
                self.n_rejected += 1
                if h <= H_MIN * (1 + 1e-9):
                    raise self._no_progress(f"a step of {h:.3g} s (the smallest) was rejected with a local error "
                                            f"{err:.3g} times the tolerance")
                self.h = h * max(0.2, 0.9 * err ** -0.2)
                self._last = self._sv0
            cm = max(c * mu for c, mu in zip(cmax, self.eq.mu_inv))
            if cm > 0:
                self.h = min(self.h, 0.9 * 3.3 / cm)
            self.h = min(max(self.h, H_MIN), self.h_max)
        return self

    def trajectory(self):
        if self.control is None:
            return VehicleTrajectory(np.array(self.ts), np.array(self.ys), np.array(self.yds))
        return VehicleTrajectory(np.array(self.ts), np.array(self.ys), np.array(self.yds), np.array(self.yd_end),
                                 np.array(self.u_t), np.array(self.u_log))


def hermite(t, y, yd, tq, yd_end=None):
    """Cubic Hermite interpolation of states y (with derivatives yd) at times tq; ``yd_end``: the
    derivatives at the end of the interval reaching each point where they differ from those of the
    next interval's start (a controller tick)."""
    t = np.asarray(t)
    tq = np.asarray(tq)
    yd1 = yd if yd_end is None else yd_end
    i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    s = ((tq - t[i]) / (t[i + 1] - t[i]))[:, None]
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * y[i] + (s3 - 2 * s2 + s) * h * yd[i]
            + (-2 * s3 + 3 * s2) * y[i + 1] + (s3 - s2) * h * yd1[i + 1])


@dataclass
class VehicleResult:
    """Signals on a uniform time grid (see :func:`simulate`)."""

    car: FullCar
    speed: float
    t: np.ndarray
    y: np.ndarray  # states (positions then velocities, FullCar.dof_names)
    acc: np.ndarray  # accelerations of the DOFs
    zr: np.ndarray  # road height per wheel
    s_rel: np.ndarray  # suspension travel per corner
    v_rel: np.ndarray
    f: np.ndarray  # damper force per corner (FMU output f)
    f_damp: np.ndarray
    valve: np.ndarray
    loss_power: np.ndarray
    f_tyre: np.ndarray  # dynamic tyre force per corner (deviation from static) [N]
    f_static: np.ndarray  # static tyre load per corner [N]
    energy_fmu: np.ndarray  # the FMUs' energy outputs at the end
    n_steps: int
    n_rejected: int
    n_evals: int
    wall_s: float
    u: np.ndarray | None = None  # with control: u_orifice per corner in force at each sample


    @property
    def corner_names(self):
        return self.car.corner_names

    def body_acc(self, x: float = 0.0, y: float = 0.0):
        """Vertical acceleration of the body point (x, y) [m/s^2]."""
        a = self.acc[:, 0] - x * self.acc[:, 1]
        if not self.car.half:
            a = a + y * self.acc[:, 2]
        return a

    def columns(self):
        """Time-series columns for a CSV."""
        cols = {"t": self.t}
        names = self.car.dof_names
        nq = len(names)
        for k, nm in enumerate(names):
            cols[nm] = self.y[:, k]
        for k, nm in enumerate(names):
            cols[f"{nm}_dot"] = self.y[:, nq + k]
        cols["a_z_cg"] = self.acc[:, 0]
        cols["a_theta"] = self.acc[:, 1]
        if not self.car.half:
            cols["a_phi"] = self.acc[:, 2]
        cols["a_z_seat"] = self.body_acc(self.car.seat_x, 0.0 if self.car.half else self.car.seat_y)
        for j, c in enumerate(self.corner_names):
            cols[f"{c}:z_r"] = self.zr[:, j]
            cols[f"{c}:s_rel"] = self.s_rel[:, j]
            cols[f"{c}:v_rel"] = self.v_rel[:, j]
            cols[f"{c}:f"] = self.f[:, j]
            cols[f"{c}:f_damp"] = self.f_damp[:, j]
            cols[f"{c}:valve"] = self.valve[:, j]
            cols[f"{c}:F_tyre"] = self.f_static[j] + self.f_tyre[:, j]
            cols[f"{c}:F_tyre_dyn"] = self.f_tyre[:, j]
            if self.u is not None:
                cols[f"{c}:u_orifice"] = self.u[:, j]
        return cols


def simulate(car: FullCar, road, speed: float, dampers, t_end: float, dt_out: float = 1e-3,
             rtol: float = 1e-6, atol_rel: float = 1e-5, h_max: float = 2e-3, progress: bool = False,
             desc: str = "vehicle", kinks: bool = True, control=None) -> VehicleResult:
    """Run the co-simulation from rest and return the signals on a uniform grid of step dt_out.

    Damper outputs on the grid are the FMUs' direct-feedthrough outputs for the interpolated
    inputs (``s_rel``, ``v_rel`` of the grid point), evaluated after the run (with ``control``: at the
    u_orifice in force at the grid point, the one set at the last tick at or before it)."""
    wall0 = time.perf_counter()
    sim = VehicleCoSimulation(car, road, speed, dampers, rtol=rtol, atol_rel=atol_rel, h_max=h_max, kinks=kinks,
                              control=control)
    if progress:
        import sys
        from tqdm.auto import tqdm
        with tqdm(total=round(t_end, 6), desc=desc, unit="s sim", file=sys.stderr,
                  bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]") as bar:
            last = [0.0]

            def tick(t):
                if t - last[0] >= 0.02 * t_end or t >= t_end:
                    bar.update(t - last[0])
                    last[0] = t
            sim.advance(t_end, tick)
    else:
        sim.advance(t_end)
    energy = []
    for d in dampers:
        if hasattr(d, "vars") and "energy" in d.vars:
            energy.append(d.fmu.getReal([d.vr("energy")])[0])
        else:
            energy.append(float("nan"))
    tr = sim.trajectory()
    tq = np.linspace(0.0, t_end, int(round(t_end / dt_out)) + 1)
    Y = hermite(tr.t, tr.y, tr.yd, tq, tr.yd_end)
    Y[-1] = tr.y[-1]
    eq = sim.eq
    zr, _ = sim.inputs.at(tq)
    nc = eq.nc
    S = np.empty((len(tq), nc))
    V = np.empty((len(tq), nc))
    out = np.empty((len(tq), nc, 4))
    A = np.empty((len(tq), eq.nq))
    FT = np.empty((len(tq), nc))
    readers = [fast_output_reader(d) for d in dampers]
    U = None
    if tr.u is not None:
        U = tr.u[np.clip(np.searchsorted(tr.u_t, tq, side="right") - 1, 0, len(tr.u_t) - 1)]
        u_now = [None] * nc
    for k in range(len(tq)):
        if U is not None:
            for j, d in enumerate(dampers):
                if U[k, j] != u_now[j]:
                    d.set_u(float(U[k, j]))
                    u_now[j] = U[k, j]
        s, v = eq.rel(Y[k])
        S[k], V[k] = s, v
        f = []
        for j, d in enumerate(dampers):
            f.append(d.force(s[j], v[j]))
            out[k, j] = readers[j]()
        zk = zr[k].tolist()
        A[k] = eq.deriv(Y[k], s, f, zk)[eq.nq:]
        FT[k] = eq.tyre(Y[k], zk)
    return VehicleResult(car=car, speed=speed, t=tq, y=Y, acc=A, zr=zr, s_rel=S, v_rel=V, f=out[:, :, 0],
                         f_damp=out[:, :, 1], valve=out[:, :, 2], loss_power=out[:, :, 3], f_tyre=FT,
                         f_static=car.static_loads(), energy_fmu=np.array(energy), n_steps=sim.n_accepted,
                         n_rejected=sim.n_rejected, n_evals=sim.n_evals, wall_s=time.perf_counter() - wall0, u=U)
