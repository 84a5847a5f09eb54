"""Model Exchange coupling: the quarter car and the FMU's state integrated by one scipy integrator.

The HydraulicDamper FMU (FMI 2.0 Model Exchange interface of the same binary as the Co-Simulation
one) has one continuous state, ``energy`` (vr 19) with ``der(energy) = lossPower`` (vr 18), a
discrete state ``valve`` (vr 17) that changes only in ``fmi2NewDiscreteStates``, and two event
indicators ``z0 = v_rel - v_open``, ``z1 = v_rel + v_open`` (constant 1 without relief valves).
Between events the force is the formula of the current valve mode, smooth in the inputs.

Scheme (docs/me-coupling.md)
----------------------------
State ``Y = (x, x', x1, x1', energy)``. Right-hand side at (t, Y):
``fmi2SetTime(t)``, ``fmi2SetReal(s_rel = x - x1, v_rel = x' - x1')``,
``fmi2SetContinuousStates(energy)``, ``fmi2GetReal(f)``, ``fmi2GetDerivatives -> lossPower``;
vehicle eq. (16) with that f. Jacobian (optional, default on): ``fmi2GetDirectionalDerivative``
of f and der(energy) w.r.t. s_rel and v_rel, chained with ``model.jac``.

``scipy.integrate.solve_ivp`` (Radau by default) integrates Y with the event indicators (read
from the FMU at the interpolated states) as terminal events; each one watches the crossing away
from its sign at the segment start (direction-aware). At an event the time is moved just past
the root (the located root may lie on either side; the indicator must have changed sign, as
CVODE's root finder guarantees), then ``fmi2EnterEventMode``, inputs/state/time of that point,
``fmi2NewDiscreteStates`` until no new discrete states are needed, ``fmi2EnterContinuousTimeMode``
and the integrator restarts. The road's kinks (the bump's edges u = ±h, eq. 18-19) are time
events: the integrator stops and restarts there (with the same event update of the FMU).
"""
from __future__ import annotations

import ctypes
import math
import os
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .bump import TransientResult, peaks_of
from .damper_ref import DamperParams
from .fmu_master import FmuDamper, default_fmu_path, open_fmu, set_parameters
from .model import Bump, QuarterCar


#: Kept for older scripts: DamperParams itself now carries ``reliefSplit`` (docs/model.md D7).
SplitDamperParams = DamperParams


def case_params(case) -> DamperParams:
    """DamperParams of a case: DamperParams, a sweep/figures case with ``.damper``, or a dict."""
    if isinstance(case, DamperParams):
        return case
    if hasattr(case, "damper") and isinstance(case.damper, DamperParams):
        return case.damper
    if isinstance(case, dict):
        return DamperParams(**case)
    raise TypeError(f"cannot take damper parameters from {case!r}")


class FmuCallError(RuntimeError):
    pass


class MeDamper:
    """The HydraulicDamper FMU instantiated for Model Exchange (fmpy FMU2Model or, for an FMI 3.0
    archive, FMU3Model through :func:`quartercar.fmu_master.open_fmu`; raw ctypes calls)."""

    kind = "fmu-me"

    def __init__(self, fmu_path: str | None = None, params: DamperParams | None = None,
                 instance_name: str = "damper_me"):
        self.path = os.path.abspath(fmu_path or default_fmu_path())
        md, self.fmu = open_fmu(self.path, "me", instance_name)  # FMI 2.0 or 3.0
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.nx = len(md.derivatives)
        self.nz = len(md.eventIndicators) if md.numberOfEventIndicators is None else int(md.numberOfEventIndicators)
        fn = self.fmu._functions
        self._c = self.fmu.component
        self._f_set_time = fn["fmi2SetTime"]
        self._f_set_real = fn["fmi2SetReal"]
        self._f_get_real = fn["fmi2GetReal"]
        self._f_get_int = fn["fmi2GetInteger"]
        self._f_set_x = fn["fmi2SetContinuousStates"]
        self._f_get_x = fn["fmi2GetContinuousStates"]
        self._f_get_dx = fn["fmi2GetDerivatives"]
        self._f_get_z = fn["fmi2GetEventIndicators"]
        self._f_dd = fn["fmi2GetDirectionalDerivative"]
        self._vr_in = (ctypes.c_uint * 2)(self.vr("s_rel"), self.vr("v_rel"))
        self._val_in = (ctypes.c_double * 2)()
        self._vr_f = (ctypes.c_uint * 1)(self.vr("f"))
        self._val_f = (ctypes.c_double * 1)()
        self._vr_valve = (ctypes.c_uint * 1)(self.vr("valve"))
        self._val_valve = (ctypes.c_int * 1)()
        self._x = (ctypes.c_double * max(self.nx, 1))()
        self._dx = (ctypes.c_double * max(self.nx, 1))()
        self._z = (ctypes.c_double * max(self.nz, 1))()
        # directional derivatives: unknowns f, der(energy); knowns s_rel resp. v_rel
        der_vr = self.vr("lossPower")
        self._vr_unk = (ctypes.c_uint * 2)(self.vr("f"), der_vr)
        self._vr_s = (ctypes.c_uint * 1)(self.vr("s_rel"))
        self._vr_v = (ctypes.c_uint * 1)(self.vr("v_rel"))
        self._seed = (ctypes.c_double * 1)(1.0)
        self._dd_s = (ctypes.c_double * 2)()
        self._dd_v = (ctypes.c_double * 2)()
        self._time = ctypes.c_double()
        self._initialized = False
        self.params = None
        self.n_rhs = self.n_jac = self.n_z = 0
        self.configure(params or DamperParams())

    def vr(self, name):
        return self.vars[name].valueReference

    def _chk(self, status, what):
        if status > 1:  # fmi2Error / fmi2Fatal
            raise FmuCallError(f"{what} returned status {status}")

    # ---------------------------------------------------------------- life cycle
    def configure(self, params: DamperParams, start_time: float = 0.0, s_rel: float = 0.0,
                  v_rel: float = 0.0):
        """(Re)initialise with these parameters and initial inputs; ends in continuous-time mode."""
        fmu = self.fmu
        if self._initialized:
            fmu.reset()
        set_parameters(fmu, self.vars, params)
        fmu.setupExperiment(startTime=start_time)
        fmu.enterInitializationMode()
        fmu.setReal([self.vr("s_rel"), self.vr("v_rel")], [s_rel, v_rel])
        fmu.exitInitializationMode()  # -> event mode
        self._event_iteration()
        fmu.enterContinuousTimeMode()
        self._initialized = True
        self.params = params
        self.n_rhs = self.n_jac = self.n_z = 0

    def _event_iteration(self):
        for _ in range(100):
            needed, terminate, *_ = self.fmu.newDiscreteStates()
            if terminate:
                raise FmuCallError("the FMU asked to terminate the simulation")
            if not needed:
                return
        raise FmuCallError("fmi2NewDiscreteStates: no fixed point after 100 iterations")

    def close(self):
        """fmi2Terminate (refused, and skipped, after an fmi2Error) and fmi2FreeInstance."""
        from fmpy.fmi1 import FMICallException
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        finally:
            self.fmu.freeInstance()

    # ---------------------------------------------------------------- continuous time
    def set_point(self, t: float, s: float, v: float, x) -> None:
        """fmi2SetTime, fmi2SetReal(inputs), fmi2SetContinuousStates."""
        c = self._c
        self._time.value = t
        self._chk(self._f_set_time(c, self._time), "fmi2SetTime")
        vi = self._val_in
        vi[0] = s
        vi[1] = v
        self._chk(self._f_set_real(c, self._vr_in, 2, vi), f"fmi2SetReal(s_rel={s}, v_rel={v})")
        xs = self._x
        for i in range(self.nx):
            xs[i] = x[i]
        self._chk(self._f_set_x(c, xs, self.nx), "fmi2SetContinuousStates")

    def force_and_derivatives(self):
        """(f, [der(x_i)]) at the point last set."""
        c = self._c
        self._chk(self._f_get_real(c, self._vr_f, 1, self._val_f), "fmi2GetReal(f)")
        self._chk(self._f_get_dx(c, self._dx, self.nx), "fmi2GetDerivatives")
        self.n_rhs += 1
        return self._val_f[0], self._dx[:self.nx]

    def event_indicators(self):
        self._chk(self._f_get_z(self._c, self._z, self.nz), "fmi2GetEventIndicators")
        self.n_z += 1
        return self._z[:self.nz]

    def partials(self):
        """(df/ds_rel, df/dv_rel, dder/ds_rel, dder/dv_rel) by fmi2GetDirectionalDerivative."""
        c = self._c
        self._chk(self._f_dd(c, self._vr_unk, 2, self._vr_s, 1, self._seed, self._dd_s),
                  "fmi2GetDirectionalDerivative(s_rel)")
        self._chk(self._f_dd(c, self._vr_unk, 2, self._vr_v, 1, self._seed, self._dd_v),
                  "fmi2GetDirectionalDerivative(v_rel)")
        self.n_jac += 1
        return self._dd_s[0], self._dd_v[0], self._dd_s[1], self._dd_v[1]

    def valve(self) -> int:
        self._chk(self._f_get_int(self._c, self._vr_valve, 1, self._val_valve), "fmi2GetInteger(valve)")
        return int(self._val_valve[0])

    def continuous_states(self):
        self._chk(self._f_get_x(self._c, self._x, self.nx), "fmi2GetContinuousStates")
        return self._x[:self.nx]

    def energy_output(self) -> float:
        return float(self.fmu.getReal([self.vr("energy")])[0])

    # ---------------------------------------------------------------- events
    def event_update(self, t: float, s: float, v: float, x) -> None:
        """The point (t, inputs, states) in continuous-time mode (fmi2SetContinuousStates is only
        allowed there), fmi2EnterEventMode, event iteration, fmi2EnterContinuousTimeMode."""
        self.set_point(t, s, v, x)
        self._chk(self.fmu.fmi2EnterEventMode(self._c), "fmi2EnterEventMode")
        self._event_iteration()
        self._chk(self.fmu.fmi2EnterContinuousTimeMode(self._c), "fmi2EnterContinuousTimeMode")


@dataclass
class MeTransientResult(TransientResult):
    """TransientResult plus the FMU's state and the events of the Model Exchange run."""

    energy: np.ndarray = None  # FMU continuous state `energy` on the grid t [J]
    events: list = field(default_factory=list)  # (t, indicator, valve before, valve after)
    n_valve_events: int = 0  # state events at which the valve changed
    n_state_events: int = 0  # terminal indicator crossings located
    n_time_events: int = 0  # road kinks (integrator restarts)
    n_rhs: int = 0  # right-hand-side evaluations (FMU f + der(energy))
    n_jac: int = 0  # Jacobians (2 fmi2GetDirectionalDerivative calls each)
    n_z: int = 0  # fmi2GetEventIndicators calls
    energy_end: float = 0.0  # FMU output `energy` at t_end (after the run)
    segments: list = field(default_factory=list)  # [(ta, tb, OdeSolution)] dense output


def _sign(x):
    return 1 if x > 0 else (-1 if x < 0 else 0)


class MeSimulation:
    """The quarter car (or SDOF) and the FMU state integrated by one solve_ivp, with valve events."""

    def __init__(self, model, road, damper: MeDamper, y0=None, t0: float = 0.0, rtol: float = 1e-8,
                 atol_rel: float = 1e-8, method: str = "LSODA", jacobian: bool = True,
                 max_step: float = np.inf):
        self.model, self.road, self.damper = model, road, damper
        self.n = model.n_states
        self.nx = damper.nx
        self.method, self.rtol, self.max_step = method, rtol, max_step
        self._needs_v = model.name == "sdof"
        y = list(y0) if y0 is not None else [0.0] * self.n
        xi, vi = road.x(t0), (road.v(t0) if self._needs_v else 0.0)
        s, v = model.rel(y, xi, vi)
        damper.configure(damper.params, start_time=t0, s_rel=s, v_rel=v)
        self.t = float(t0)
        self.Y = np.array(y + list(damper.continuous_states()), dtype=float)
        w = max(road.omega or 2 * math.pi * 2.0, 2 * math.pi)
        sc = atol_rel * road.scale
        m_ref = getattr(model, "m_s", getattr(model, "m", 1.0))
        e_scale = m_ref * (w * road.scale) ** 2  # J, kinetic energy of the road motion
        self.atol = np.array([sc if i % 2 == 0 else sc * w for i in range(self.n)]
                             + [atol_rel * e_scale] * self.nx)
        self.jac = self._jac if jacobian else None
        self.segments = []
        self.events = []
        self.n_state_events = self.n_time_events = 0
        self.nfev = self.njev = 0
        self._z_key, self._z_val = None, None

    # ---------------------------------------------------------------- the ODE
    def _point(self, t, Y):
        road, model = self.road, self.model
        xi = road.x(t)
        vi = road.v(t) if self._needs_v else 0.0
        s, v = model.rel(Y, xi, vi)
        self.damper.set_point(t, s, v, Y[self.n:])
        return xi, s, v

    def rhs(self, t, Y):
        xi, _, _ = self._point(t, Y)
        f, dx = self.damper.force_and_derivatives()
        return self.model.deriv(Y, f, xi) + dx

    def _jac(self, t, Y):
        self._point(t, Y)
        fs, fv, ds, dv = self.damper.partials()
        n, nx = self.n, self.nx
        J = np.zeros((n + nx, n + nx))
        J[:n, :n] = self.model.jac(fs, fv)
        if nx:
            # der(energy) = lossPower(s_rel, v_rel); s_rel = x - x1, v_rel = x' - x1' (quarter car)
            if n == 4:
                J[n, :4] = [ds, dv, -ds, -dv]
            else:
                J[n, :2] = [ds, dv]
        return J

    def indicators(self, t, Y):
        # solve_ivp calls each event function separately at the same point: evaluate once
        key = (t, Y.tobytes()) if isinstance(Y, np.ndarray) else (t, tuple(Y))
        if key != self._z_key:
            self._point(t, Y)
            self._z_val = self.damper.event_indicators()
            self._z_key = key
        return self._z_val

    # ---------------------------------------------------------------- integration
    def _events(self, sigma):
        evs = []
        for i, sg in enumerate(sigma):
            def g(t, Y, i=i):
                return self.indicators(t, Y)[i]
            g.terminal = True
            g.direction = -sg  # away from the sign at the segment start (0: either way)
            evs.append(g)
        return evs

    def _past_root(self, sol, t_e, i, sg, t_stop):
        """Smallest t >= t_e (doubling from 2 ulp) where indicator i has the sign opposite to sg.

        Strictly opposite: z = 0 exactly is the boundary, where a valve decision computed apart
        from the indicator may go either way by rounding (docs/me-coupling.md)."""
        y = sol(t_e)
        if sg == 0 or _sign(self.indicators(t_e, y)[i]) == -sg:
            return t_e, y
        d = 2.0 * math.ulp(max(abs(t_e), 1e-300))
        for _ in range(200):
            tt = min(t_e + d, t_stop)
            y = sol(tt)
            if _sign(self.indicators(tt, y)[i]) == -sg or tt >= t_stop:
                return tt, y
            d *= 2.0
        raise RuntimeError(f"indicator {i} did not change sign after the event located at t={t_e}")

    def _record_event(self, t, Y, kind, which):
        xi, s, v = self._point(t, Y)
        before = self.damper.valve()
        self.damper.event_update(t, s, v, Y[self.n:])
        after = self.damper.valve()
        self.events.append((t, kind if which is None else which, before, after))

    def advance(self, t_end: float):
        stops = [b for b in self.road.breakpoints if self.t < b < t_end] + [t_end]
        for t_stop in stops:
            first_step = None
            while self.t < t_stop:
                sigma = [_sign(z) for z in self.indicators(self.t, self.Y)]
                fs = min(first_step, t_stop - self.t) if first_step else None
                sol = solve_ivp(self.rhs, (self.t, t_stop), self.Y, method=self.method, jac=self.jac,
                                rtol=self.rtol, atol=self.atol, events=self._events(sigma),
                                dense_output=True, max_step=self.max_step, first_step=fs)
                if sol.status < 0:
                    raise RuntimeError(f"solve_ivp failed at t={sol.t[-1]}: {sol.message}")
                self.nfev += sol.nfev
                self.njev += sol.njev
                if sol.status == 1:  # a terminal event: the first located indicator crossing
                    hits = [(float(te[0]), i) for i, te in enumerate(sol.t_events) if len(te)]
                    t_e, i = min(hits)
                    t_new, y_new = self._past_root(sol.sol, t_e, i, sigma[i], t_stop)
                    self.segments.append((self.t, t_new, sol.sol))
                    self.t, self.Y = t_new, np.asarray(y_new, dtype=float)
                    self.n_state_events += 1
                    self._record_event(self.t, self.Y, "state", i)
                    # restart with the last full step (solve_ivp would start from a guess)
                    if len(sol.t) > 2:
                        first_step = max(float(sol.t[-2] - sol.t[-3]), 1e-12)
                else:
                    self.segments.append((self.t, t_stop, sol.sol))
                    self.t, self.Y = t_stop, sol.y[:, -1].copy()
            if t_stop < t_end:  # road kink: a time event
                self.n_time_events += 1
                self._record_event(self.t, self.Y, "time", None)
        return self

    def evaluate(self, tq):
        tq = np.asarray(tq, dtype=float)
        out = np.full((len(self.Y), len(tq)), np.nan)
        for ta, tb, sol in self.segments:
            m = (tq >= ta) & (tq <= tb)
            if m.any():
                out[:, m] = sol(tq[m])
        return out


def _peaks(t, y):
    if y.shape[1] >= 4:
        return peaks_of(t, y)
    return {"x_max": float(np.max(y[:, 0])), "x_min": float(np.min(y[:, 0])),
            "xd_absmax": float(np.max(np.abs(y[:, 1]))), "t_x_max": float(t[int(np.argmax(y[:, 0]))])}


def _me_damper(damper, fmu_path=None):
    """MeDamper from an MeDamper, an FmuDamper (its FMU and parameters) or damper parameters."""
    if isinstance(damper, MeDamper):
        return damper, False
    if isinstance(damper, FmuDamper):
        return MeDamper(damper.path, damper.params, instance_name="damper_me"), True
    return MeDamper(fmu_path, case_params(damper), instance_name="damper_me"), True


def transient_me(damper, road=None, model=None, t_end: float = 3.0, dt_out: float = 1e-4,
                 rtol: float = 1e-8, atol_rel: float = 1e-8, y0=None, method: str = "LSODA",
                 jacobian: bool = True, fmu_path: str | None = None) -> MeTransientResult:
    """Bump (or any road) transient through the FMU's Model Exchange interface.

    Same arguments and result as :func:`quartercar.bump.transient` (states sampled every dt_out,
    here from the integrator's dense output), plus the FMU's energy and the events.
    ``damper``: an :class:`MeDamper`, an :class:`~quartercar.fmu_master.FmuDamper` (its FMU file and
    parameters are used) or damper parameters (DamperParams, a case with
    ``.damper``, a dict); a temporary instance is made and freed for the last two.
    """
    wall0 = time.perf_counter()
    road = road or Bump()
    model = model or QuarterCar()
    me, own = _me_damper(damper, fmu_path)
    try:
        sim = MeSimulation(model, road, me, y0=y0, rtol=rtol, atol_rel=atol_rel, method=method,
                           jacobian=jacobian)
        sim.advance(t_end)
        tq = np.linspace(0.0, t_end, int(round(t_end / dt_out)) + 1)
        Yq = sim.evaluate(tq)
        Yq[:, -1] = sim.Y
        Y = Yq[:model.n_states].T
        energy_end = me.energy_output()
        n_valve = sum(1 for e in sim.events if e[2] != e[3])
        res = MeTransientResult(
            t=tq, x_i=road.x_array(tq), y=Y, peaks=_peaks(tq, Y), n_steps=sum(len(s.ts) - 1 for _, _, s in
                                                                                 sim.segments),
            n_rejected=0, wall_s=0.0, energy=Yq[model.n_states] if me.nx else None, events=sim.events,
            n_valve_events=n_valve, n_state_events=sim.n_state_events, n_time_events=sim.n_time_events,
            n_rhs=me.n_rhs, n_jac=me.n_jac, n_z=me.n_z, energy_end=energy_end, segments=sim.segments)
    finally:
        if own:
            me.close()
    res.wall_s = time.perf_counter() - wall0
    return res
