"""Co-simulation master: the vehicle is integrated here, the damper force comes from the FMU.

Coupling scheme (see docs/rig.md)
---------------------------------
The HydraulicDamper FMU is memoryless with direct feedthrough: ``f = F(s_rel, v_rel)``. The master
therefore evaluates the FMU at *every stage* of an embedded explicit Runge-Kutta step
(Dormand-Prince 5(4), FSAL): set ``s_rel, v_rel`` of the stage, get ``f``. After a step is
accepted by the error controller, ``fmi2DoStep(t, h)`` advances the FMU's communication point
(and its ``energy`` output, which then uses the inputs of the step end, i.e. a right-endpoint
rectangle rule). Rejected steps are never sent to the FMU; since the outputs depend only on the
current inputs, re-evaluating stages at the same communication point is exact.

The communication step is variable and chosen by the local-error controller (rtol/atol). The
damper is stiff (conventional damper: ∂f/∂v_rel = 2 c |v_rel| up to 1e5-1e6 N s/m in the bump);
the error controller automatically keeps the step inside the explicit stability region, and a
stiffness cap ``h <= safety * 3.3 / (|∂f/∂v| (1/m_s + 1/m_u))`` (estimated from the stage
evaluations themselves, no extra FMU calls) avoids repeated step rejections there.
Kinks of the road input (bump edges, table samples) are stepped onto exactly.
"""
from __future__ import annotations

import atexit
import ctypes
import math
import os
import shutil
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from . import damper_ref
from .damper_ref import DamperParams

# value references of docs/interface.md (used when no modelDescription lookup is possible)
VR = {"s_rel": 1, "v_rel": 2, "f": 10, "f_gas": 11, "f_damp": 12, "p12": 13, "p32": 14, "p30": 15,
      "beta": 16, "valve": 17, "lossPower": 18, "energy": 19}

DEFAULT_FMU = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                           "target", "fmu", "HydraulicDamper.fmu")


def default_fmu_path() -> str:
    """$HYDRAULIC_DAMPER_FMU, the repository's target/fmu/HydraulicDamper.fmu, or the same below the
    current directory or a parent (quartercar.locate.find_fmu; raises FmuNotFound saying how to fix it)."""
    from .locate import find_fmu
    return find_fmu()


# --------------------------------------------------------------------------- loading the FMU
# The one place that knows both standards: the couplings (FmuDamper here, the implicit coupling,
# the Model Exchange coupling, the full car) are written against fmpy's FMI 2.0 objects
# (FMU2Slave / FMU2Model: their high-level methods, ``component`` and the raw ctypes functions in
# ``_functions``). An FMI 3.0 archive (modelDescription fmiVersion "3.0") is loaded as fmpy's
# FMU3Slave / FMU3Model behind :class:`Fmi3As2`, which offers those same calls, each mapped to its
# FMI 3.0 counterpart (fmi2SetReal -> fmi3SetFloat64, fmi2DoStep -> fmi3DoStep, ...). Variable
# types are given in FMI 2.0 terms for both (Float64 -> Real, Int32 -> Integer).
_EXTRACTED: dict = {}


def _extract(path):
    from fmpy import extract, read_model_description
    from .fmu_params import fmi2_type_name
    key = os.path.abspath(path)
    if key not in _EXTRACTED:
        md = read_model_description(key)
        for v in md.modelVariables:
            v.type = fmi2_type_name(v.type)
        unzipdir = extract(key)
        atexit.register(shutil.rmtree, unzipdir, True)
        _EXTRACTED[key] = (md, unzipdir)
    return _EXTRACTED[key]


def fmi_major_version(path) -> int:
    """2 or 3, from the FMU's modelDescription.xml (fmiVersion)."""
    md, _ = _extract(path)
    return 3 if str(md.fmiVersion).startswith("3") else 2


class Fmi3As2:
    """An fmpy FMU3Slave / FMU3Model with the FMI 2.0 calls of fmpy's FMU2Slave / FMU2Model that
    the rig's couplings use. Raw functions (``_functions["fmi2..."]``) keep the FMI 2.0 C
    signatures and return the FMI 3.0 status (the same values)."""

    def __init__(self, fmu3, interface: str):
        from ctypes import byref, c_bool, c_double
        self._f3 = fmu3
        self.interface = interface
        self._start, self._tol, self._stop = 0.0, None, None
        f = fmu3._functions
        set64, get64, geti = f["fmi3SetFloat64"], f["fmi3GetFloat64"], f["fmi3GetInt32"]
        fns = {
            "fmi2SetReal": lambda c, vr, n, v: set64(c, vr, n, v, n),
            "fmi2GetReal": lambda c, vr, n, v: get64(c, vr, n, v, n),
            "fmi2GetInteger": lambda c, vr, n, v: geti(c, vr, n, v, n),
        }
        dd = f["fmi3GetDirectionalDerivative"]
        # fmi2GetDirectionalDerivative(c, unknowns, nU, knowns, nK, dvKnown[nK], dvUnknown[nU])
        fns["fmi2GetDirectionalDerivative"] = lambda c, u, nu, k, nk, seed, out: dd(
            c, u, nu, k, nk, seed, nk, out, nu)
        if interface == "cs":
            step = f["fmi3DoStep"]
            ev, term, early, last = c_bool(), c_bool(), c_bool(), c_double()
            refs = (byref(ev), byref(term), byref(early), byref(last))
            self._step_flags = (ev, term, early, last)

            def do_step(c, t, h, no_set_prior):
                return step(c, t, h, no_set_prior, *refs)
            fns["fmi2DoStep"] = do_step
        else:
            fns.update({
                "fmi2SetTime": f["fmi3SetTime"],
                "fmi2SetContinuousStates": f["fmi3SetContinuousStates"],
                "fmi2GetContinuousStates": f["fmi3GetContinuousStates"],
                "fmi2GetDerivatives": f["fmi3GetContinuousStateDerivatives"],
                "fmi2GetEventIndicators": f["fmi3GetEventIndicators"],
            })
        self._functions = fns

    @property
    def component(self):
        return self._f3.component

    # high-level calls (fmpy raises on fmi3Error)
    def instantiate(self):
        self._f3.instantiate()

    def reset(self):
        self._f3.reset()

    def setReal(self, vr, values):
        self._f3.setFloat64(vr, values)

    def getReal(self, vr):
        return self._f3.getFloat64(vr)

    def setInteger(self, vr, values):
        self._f3.setInt32(vr, values)

    def getInteger(self, vr):
        return self._f3.getInt32(vr)

    def setBoolean(self, vr, values):
        self._f3.setBoolean(vr, values)

    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        # FMI 3.0 passes the experiment to fmi3EnterInitializationMode
        self._tol, self._start, self._stop = tolerance, startTime, stopTime

    def enterInitializationMode(self):
        self._f3.enterInitializationMode(tolerance=self._tol, startTime=self._start, stopTime=self._stop)

    def exitInitializationMode(self):
        self._f3.exitInitializationMode()

    def newDiscreteStates(self):
        # (discreteStatesNeedUpdate, terminateSimulation, nominalsChanged, valuesChanged,
        #  nextEventTimeDefined, nextEventTime): FMU2Model.newDiscreteStates' order
        return self._f3.updateDiscreteStates()

    def enterContinuousTimeMode(self):
        return self._f3.enterContinuousTimeMode()

    def fmi2EnterEventMode(self, c):
        return self._f3.fmi3EnterEventMode(c)

    def fmi2EnterContinuousTimeMode(self, c):
        return self._f3.fmi3EnterContinuousTimeMode(c)

    def terminate(self):
        self._f3.terminate()

    def freeInstance(self):
        self._f3.freeInstance()


def open_fmu(path: str, interface: str, instance_name: str):
    """(model description, instance) of the FMU at ``path`` for ``interface`` 'cs' or 'me',
    instantiated: an fmpy FMU2Slave / FMU2Model for an FMI 2.0 archive, an FMU3Slave /
    FMU3Model behind :class:`Fmi3As2` for an FMI 3.0 one."""
    md, unzipdir = _extract(path)
    part = md.coSimulation if interface == "cs" else md.modelExchange
    if part is None:
        raise ValueError(f"{path} does not declare {'Co-Simulation' if interface == 'cs' else 'Model Exchange'}")
    kw = dict(unzipDirectory=unzipdir, modelIdentifier=part.modelIdentifier, instanceName=instance_name)
    if fmi_major_version(path) == 3:
        from fmpy.fmi3 import FMU3Model, FMU3Slave
        cls = FMU3Slave if interface == "cs" else FMU3Model
        fmu = Fmi3As2(cls(guid=md.instantiationToken, **kw), interface)
    else:
        from fmpy.fmi2 import FMU2Model, FMU2Slave
        cls = FMU2Slave if interface == "cs" else FMU2Model
        fmu = cls(guid=md.guid, **kw)
    fmu.instantiate()
    return md, fmu


# --------------------------------------------------------------------------- damper back-ends
def set_parameters(fmu, variables, params: DamperParams):
    """Sets every parameter of ``params`` on an instantiated FMU (fmpy's FMI 2.0-shaped calls,
    or :class:`Fmi3As2`), by type from the modelDescription's ``variables`` (name -> variable);
    the Reals in one call."""
    reals, rv = [], []
    for name, value in params.as_dict().items():
        var = variables[name]
        if var.type == "Real":
            reals.append(var.valueReference)
            rv.append(float(value))
        elif var.type == "Integer":
            fmu.setInteger([var.valueReference], [int(value)])
        elif var.type == "Boolean":
            fmu.setBoolean([var.valueReference], [bool(value)])
    fmu.setReal(reals, rv)


class FmuParameterError(ValueError):
    """The FMU refused a parameter set in :meth:`FmuDamper.configure`: ``function`` is the FMI call
    that failed, ``messages`` the FMU's own error messages (name, value, allowed range, unit)."""

    def __init__(self, function: str, messages: list, params):
        self.function, self.messages, self.params = function, list(messages), params
        super().__init__(f"{function} refused the parameters: " + ("; ".join(self.messages) or "no message"))


def _fmu_log_lines(text: str):
    """(error messages, other lines) of fmpy's printed log ('[ERROR] msg' per line)."""
    errors, other = [], []
    for line in text.splitlines():
        for tag in ("[ERROR] ", "[FATAL] ", "[DISCARD] "):
            if line.startswith(tag):
                errors.append(line[len(tag):])
                break
        else:
            other.append(line)
    return errors, other


class FmuDamper:
    """The HydraulicDamper FMU (FMI 2.0 or 3.0, see :func:`open_fmu`) driven through fmpy's
    FMU2Slave / FMU3Slave, with a low-overhead fast path."""

    kind = "fmu"

    def __init__(self, fmu_path: str | None = None, params: DamperParams | None = None,
                 instance_name: str = "damper"):
        self.path = os.path.abspath(fmu_path or default_fmu_path())
        md, self.fmu = open_fmu(self.path, "cs", instance_name)  # FMI 2.0 or 3.0
        self.md = md
        self.fmi_version = fmi_major_version(self.path)
        self.vars = {v.name: v for v in md.modelVariables}
        self._initialized = False
        fn = self.fmu._functions
        self._set = fn["fmi2SetReal"]
        self._get = fn["fmi2GetReal"]
        self._dostep = fn["fmi2DoStep"]
        self._c = self.fmu.component
        self._vr_in = (ctypes.c_uint * 2)(self.vr("s_rel"), self.vr("v_rel"))
        self._val_in = (ctypes.c_double * 2)()
        self._vr_f = (ctypes.c_uint * 1)(self.vr("f"))
        self._val_f = (ctypes.c_double * 1)()
        self.params = None
        self.configure(params or DamperParams())

    def vr(self, name):
        return self.vars[name].valueReference

    def configure(self, params: DamperParams, start_time: float = 0.0):
        """(Re)initialise the FMU with the given parameters. A parameter set the FMU refuses (a value
        outside its range, an inconsistent set) raises :class:`FmuParameterError` with the FMU's
        own messages (fmpy's logger prints them; they are collected here instead), and the next
        call starts from fmi2Reset."""
        import contextlib
        import io
        import sys
        from fmpy.fmi1 import FMICallException
        fmu = self.fmu
        log = io.StringIO()
        try:
            with contextlib.redirect_stdout(log):
                if self._initialized:
                    fmu.reset()
                self._initialized = True  # from here on the instance needs a reset before the next set-up
                set_parameters(fmu, self.vars, params)
                fmu.setupExperiment(startTime=start_time)
                fmu.enterInitializationMode()
                fmu.exitInitializationMode()
        except FMICallException as e:
            self.params = None
            self._kinks_cache = None
            errors, _ = _fmu_log_lines(log.getvalue())
            raise FmuParameterError(e.function, errors, params) from None
        if log.getvalue():  # what the FMU logged while accepting the parameters goes out as before
            sys.stdout.write(log.getvalue())
        self.params = params
        self._kinks_cache = None

    def force(self, s: float, v: float) -> float:
        vi = self._val_in
        vi[0] = s
        vi[1] = v
        if self._set(self._c, self._vr_in, 2, vi) > 1 or self._get(self._c, self._vr_f, 1, self._val_f) > 1:
            raise RuntimeError(f"FMU error evaluating f at s_rel={s}, v_rel={v}")
        return self._val_f[0]

    def make_reader(self, names: Sequence[str]):
        """Return a function reading the given outputs (at the inputs last set)."""
        n = len(names)
        vrs = (ctypes.c_uint * n)(*[self.vr(nm) for nm in names])
        vals = (ctypes.c_double * n)()
        ints = [i for i, nm in enumerate(names) if self.vars[nm].type != "Real"]
        if ints:  # integer outputs (valve) are read separately
            from fmpy.fmi2 import fmi2Integer
            rnames = [nm for nm in names if self.vars[nm].type == "Real"]
            rvrs = [self.vr(nm) for nm in rnames]

            def read():
                r = dict(zip(rnames, self.fmu.getReal(rvrs))) if rvrs else {}
                out = []
                for nm in names:
                    out.append(r[nm] if nm in r else float(self.fmu.getInteger([self.vr(nm)])[0]))
                return out
            return read

        def read():
            if self._get(self._c, vrs, n, vals) > 1:
                raise RuntimeError("FMU error in fmi2GetReal")
            return list(vals)
        return read

    def kinks(self):
        """v_rel values where the relief valves open, found from the FMU's valve output."""
        if self._kinks_cache is None:
            read = self.make_reader(("valve",))
            out = []
            for sign in (1.0, -1.0):
                self.force(0.0, sign * 100.0)
                if read()[0] == 0:
                    continue
                lo, hi = 0.0, 100.0
                for _ in range(80):
                    mid = 0.5 * (lo + hi)
                    self.force(0.0, sign * mid)
                    if read()[0] == 0:
                        lo = mid
                    else:
                        hi = mid
                    if hi - lo <= 1e-15 * hi:
                        break
                out.append(sign * hi)
            self.force(0.0, 0.0)
            # v_rel = 0: the orifice law zd|zd| is not twice differentiable there
            self._kinks_cache = sorted(out + [0.0])
        return self._kinks_cache

    def set_u(self, u: float):
        """Set the control input u_orifice (docs/model.md D18; held over the next communication steps).
        The relief valves' opening velocities move with u: :meth:`kinks` recomputes them. A value the
        FMU refuses raises RuntimeError with the FMU's message (the instance then needs :meth:`configure`)."""
        import contextlib
        import io
        if not hasattr(self, "_vr_u"):
            self._vr_u = (ctypes.c_uint * 1)(self.vr("u_orifice") if "u_orifice" in self.vars else 3)
            self._val_u = (ctypes.c_double * 1)()
        self._val_u[0] = u
        log = io.StringIO()
        with contextlib.redirect_stdout(log):
            status = self._set(self._c, self._vr_u, 1, self._val_u)
        if status > 1:  # the instance is in the error state: configure() starts again from fmi2Reset
            self.params = None
            errors, _ = _fmu_log_lines(log.getvalue())
            raise RuntimeError(f"fmi2SetReal refused u_orifice = {u:g}: " + ("; ".join(errors) or "no message"))
        self._kinks_cache = None

    def do_step(self, t: float, h: float):
        if self._dostep(self._c, ctypes.c_double(t), ctypes.c_double(h), 1) > 1:
            raise RuntimeError(f"FMU doStep failed at t={t}, h={h}")

    def close(self):
        try:
            if self.params is not None:  # not after a refused configuration (the instance is in the error state)
                self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


class PythonDamper:
    """Stand-in with the same interface as FmuDamper, computed with :mod:`damper_ref`.

    Only for development and for running the rig where no FMU is available; the rig's published
    numbers and all rig-vs-reference tests use :class:`FmuDamper`.
    """

    kind = "python"

    def __init__(self, params: DamperParams | None = None):
        self.configure(params or DamperParams())

    def configure(self, params: DamperParams, start_time: float = 0.0):
        self.params = params
        self._sd = damper_ref.ScalarDamper(params)  # both relief forms (docs/model.md D7)

    def set_u(self, u: float):
        """The control input u_orifice (D18): the piston orifice area a1 times u, for the force, the
        kinks and the outputs of :meth:`make_reader` (the paper's parameters only: DamperParams)."""
        if not (0.05 <= u <= 2.0):
            raise RuntimeError(f"u_orifice = {u:g} is outside [0.05, 2]")
        self.u = u
        self._sd = damper_ref.ScalarDamper(self.params.with_(a1=self.params.a1 * u) if u != 1.0 else self.params)

    def kinks(self):
        p = self._sd.p
        return [-p.v_relief, 0.0, p.v_relief] if p.relief else [0.0]

    def force(self, s, v):
        return self._sd.f(s, v)

    def make_reader(self, names):
        fns = {"f": lambda s, v, p: float(damper_ref.f_total(s, v, p)),
               "f_gas": lambda s, v, p: float(damper_ref.f_gas(s, p)),
               "f_damp": lambda s, v, p: float(damper_ref.f_damp(v, p)),
               "p12": lambda s, v, p: float(damper_ref.p12(v, p)),
               "p32": lambda s, v, p: float(damper_ref.p32(v, p)),
               "p30": lambda s, v, p: float(damper_ref.p30(s, p)),
               "beta": lambda s, v, p: float(damper_ref.beta(v, p)),
               "valve": lambda s, v, p: float(damper_ref.valve(v, p)),
               "lossPower": lambda s, v, p: float(damper_ref.f_damp(v, p) * v)}

        def read():  # the parameters in force (a1 times u_orifice, see set_u)
            return [fns[nm](*self._last, self._sd.p) for nm in names]
        return read

    def do_step(self, t, h):
        pass

    def close(self):
        pass


def _remember_inputs(damper):
    """PythonDamper needs the last inputs for its reader; wrap force once."""
    if isinstance(damper, PythonDamper) and not hasattr(damper, "_wrapped"):
        raw = damper.force

        def force(s, v):
            damper._last = (s, v)
            return raw(s, v)
        damper.force = force
        damper._wrapped = True
        damper._last = (0.0, 0.0)


# --------------------------------------------------------------------------- integrator
# Dormand-Prince 5(4) coefficients
_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_A = ((),
      (1 / 5,),
      (3 / 40, 9 / 40),
      (44 / 45, -56 / 15, 32 / 9),
      (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
      (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
      (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
_E = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)  # b5 - b4


class _StageFailure(Exception):
    """A stage state outside the model's domain (``domain=True``: the gas volume V0 + A_R*s_rel
    closes) or with a non-finite relative velocity (``domain=False``)."""

    def __init__(self, domain: bool = True):
        super().__init__()
        self.domain = domain


class BottomedOut(RuntimeError):
    """The response left the model's domain: the gas volume V0 + A_R*s_rel closes (the damper
    bottoms out; erratum 5), at time ``t`` with relative displacement ``s_rel`` (the last accepted
    state's). A physical outcome, e.g. of an almost undamped resonance growing without bound, not
    a numerical failure."""

    def __init__(self, t: float, s_rel: float, s_min: float):
        super().__init__(f"the damper bottoms out at t = {t:.4g} s: s_rel = {s_rel:.4g} m, the gas volume "
                         f"closes at s_rel = {s_min:.4g} m (V0 + A_R*s_rel -> 0)")
        self.t, self.s_rel, self.s_min = t, s_rel, s_min


class RejectedState(ValueError):
    """A state given to :meth:`CoSimulation.restart` lies outside the model's domain."""


@dataclass
class Trajectory:
    """Accepted communication points: times, states, state derivatives, recorded FMU outputs."""

    t: list = field(default_factory=list)
    y: list = field(default_factory=list)
    yd: list = field(default_factory=list)
    out: list = field(default_factory=list)
    out_names: tuple = ()

    def arrays(self, start: int = 0):
        t = np.asarray(self.t[start:])
        y = np.asarray(self.y[start:])
        yd = np.asarray(self.yd[start:])
        out = np.asarray(self.out[start:]) if self.out_names else np.zeros((len(t), 0))
        return t, y, yd, out


class CoSimulation:
    """Integrate ``model`` driven by ``road`` with the damper force from ``damper``.

    Parameters
    ----------
    rtol, atol : local error tolerances of the embedded RK pair (atol per state component;
        default: ``atol_rel`` times the road's characteristic displacement, times a
        characteristic frequency for velocities).
    h_max : maximal communication step.
    record : FMU output names read at every accepted communication point.
    """

    def __init__(self, model, road, damper, y0=None, t0: float = 0.0, rtol: float = 1e-6,
                 atol=None, atol_rel: float = 1e-5, h0: float | None = None, h_max: float | None = None,
                 record: Sequence[str] = (), stiffness_cap: bool = True, kinks: bool = True,
                 reset_damper: bool = True):
        self.model, self.road, self.damper = model, road, damper
        if reset_damper:  # fresh FMU instance state with communication time t0
            damper.configure(damper.params, start_time=t0)
        _remember_inputs(damper)
        n = model.n_states
        self.n = n
        self.t = float(t0)
        self.y = list(y0) if y0 is not None else [0.0] * n
        w = road.omega or 2 * math.pi * 2.0
        w = max(w, 2 * math.pi * 1.0)
        if atol is None:
            s = atol_rel * road.scale
            atol = [s if i % 2 == 0 else s * w for i in range(n)]
        self.atol = list(atol)
        self.rtol = rtol
        if h_max is None:
            h_max = (2 * math.pi / road.omega) / 16 if road.omega else 5e-3
        self.h_max = h_max
        self.h = h0 or min(h_max, 1e-4)
        self.stiffness_cap = stiffness_cap
        self._mu_inv = (1 / model.m_s + 1 / model.m_u) if hasattr(model, "m_u") else 1 / model.m
        self._bps = [b for b in road.breakpoints if b > self.t]
        self._needs_v = model.name == "sdof"
        # eq. (5) is defined only while V0 + A_R*s_rel > 0 (erratum 5): stage states beyond that are
        # treated as a failed step (never sent to the FMU)
        dp = getattr(damper, "params", None)
        self._s_min = -0.999 * dp.V0 / dp.A_R if dp is not None else -math.inf
        self.record_names = tuple(record)
        self._reader = damper.make_reader(self.record_names) if record else None
        self.traj = Trajectory(out_names=self.record_names)
        self.n_accepted = self.n_rejected = self.n_evals = self.n_kinks = 0
        self._domain_failure = False  # whether the last failed stage left the gas volume's domain
        # v_rel values where the damper force is not smooth (relief valves opening): stepped onto
        self._kinks = sorted(damper.kinks()) if (kinks and hasattr(damper, "kinks")) else []
        self._k1 = self._deriv(self.t, self.y)
        self._append()

    # one damper evaluation + model derivative
    def _deriv(self, t, y):
        road = self.road
        xi = road.x(t)
        vi = road.v(t) if self._needs_v else 0.0
        s, v = self.model.rel(y, xi, vi)
        if not (s > self._s_min):
            raise _StageFailure(domain=True)
        if not math.isfinite(v):
            raise _StageFailure(domain=False)
        f = self.damper.force(s, v)
        self.n_evals += 1
        self._last_sv = (s, v, f)
        return self.model.deriv(y, f, xi)

    def _append(self):
        tr = self.traj
        tr.t.append(self.t)
        tr.y.append(list(self.y))
        tr.yd.append(list(self._k1))
        if self._reader is not None:
            tr.out.append(self._reader())

    def _attempt(self, t, y, k1, h):
        """One Dormand-Prince step; returns (stages, y_new, err, c_max) or None if a stage failed."""
        n, rtol, atol = self.n, self.rtol, self.atol
        rn = range(n)
        A, C, E = _A, _C, _E
        ks = [k1]
        s0, v0, f0 = self._sv0
        cmax = 0.0
        cap = self.stiffness_cap
        yi = y
        for i in range(1, 7):
            a = A[i]
            yi = [y[j] + h * sum(a[m] * ks[m][j] for m in range(i)) for j in rn]
            try:
                ks.append(self._deriv(t + C[i] * h, yi))
            except _StageFailure as e:
                self._domain_failure = e.domain
                return None
            if cap:
                s1, v1, f1 = self._last_sv
                dv = v1 - v0
                if dv > 1e-12 or dv < -1e-12:
                    c = abs((f1 - f0) / dv)
                    if c > cmax:
                        cmax = c
        err = 0.0
        for j in rn:
            e = h * sum(E[m] * ks[m][j] for m in range(7))
            sc = atol[j] + rtol * max(abs(y[j]), abs(yi[j]))
            err += (e / sc) ** 2
        return ks, yi, math.sqrt(err / n), cmax

    def _region(self, v):
        r = 0
        for kv in self._kinks:
            if v >= kv:
                r += 1
        return r

    def _rel_rate(self, t, yd):
        if self._needs_v:
            e = 1e-6
            ai = (self.road.v(t + e) - self.road.v(t - e)) / (2 * e)
            return yd[1] - ai
        return yd[1] - yd[3]

    def _locate(self, t, h, v0, a0, v1, a1, kv):
        """theta in (0,1) where the cubic Hermite of v_rel over the step reaches kv."""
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

    #: No-progress guard of :meth:`advance`: this many step attempts in a row that advance the time by
    #: less than NO_PROGRESS_DT in all stop the integration (a step size pinned at its floor).
    NO_PROGRESS_ATTEMPTS = 10000
    NO_PROGRESS_DT = 1e-5

    def advance(self, t_end: float):
        """Integrate up to exactly t_end (stepping onto road kinks and damper kinks). Raises
        RuntimeError when NO_PROGRESS_ATTEMPTS attempts advance less than NO_PROGRESS_DT."""
        attempts, t_mark = 0, self.t
        while self.t < t_end - 1e-14 * max(1.0, abs(t_end)):
            attempts += 1
            if attempts >= self.NO_PROGRESS_ATTEMPTS:
                if self.t - t_mark < self.NO_PROGRESS_DT:
                    raise RuntimeError(f"no progress at t = {self.t:.6g} s: {attempts} step attempts advanced "
                                       f"{self.t - t_mark:.3g} s (step size {self.h:.3g} s; too stiff a set-up?)")
                attempts, t_mark = 0, self.t
            t, y, k1 = self.t, self.y, self._k1
            target = t_end
            while self._bps and self._bps[0] <= t + 1e-14:
                self._bps.pop(0)
            if self._bps and self._bps[0] < target:
                target = self._bps[0]
            h = min(self.h, self.h_max)
            last = False
            if t + h >= target - 1e-12 * max(1.0, target):
                h = target - t
                last = True
            self._sv0 = self._last_sv
            res = self._attempt(t, y, k1, h)
            landing = False
            if res is not None and self._kinks:
                v0 = self._sv0[1]
                v1 = self._last_sv[1]
                r0, r1 = self._region(v0), self._region(v1)
                if r0 != r1:
                    kv = self._kinks[r0] if r1 > r0 else self._kinks[r0 - 1]
                    th = self._locate(t, h, v0, self._rel_rate(t, k1), v1, self._rel_rate(t + h, res[0][6]), kv)
                    if th * h > 1e-9 and th < 0.999:
                        h = th * h
                        last = False
                        landing = True
                        self.n_kinks += 1
                        res = self._attempt(t, y, k1, h)
            if res is None:
                self.n_rejected += 1
                self.h = 0.25 * h
                self._last_sv = self._sv0
                if self.h < 1e-12:
                    if self._domain_failure:
                        s_now = self.model.rel(y, self.road.x(t), 0.0)[0]
                        raise BottomedOut(t, s_now, self._s_min)
                    raise RuntimeError(f"step size underflow at t={t}: a stage's relative velocity is not finite")
                continue
            ks, y_new, err, cmax = res
            if err <= 1.0:
                self.damper.do_step(t, h)
                self.t = target if last else t + h
                self.y = y_new
                self._k1 = ks[6]
                self.n_accepted += 1
                self._append()
                fac = 0.9 * err ** -0.2 if err > 0 else 5.0
                fac = min(5.0, max(0.2, fac))
                if not (last or landing) or h >= self.h:
                    self.h = h * fac
            else:
                self.n_rejected += 1
                self.h = h * max(0.2, 0.9 * err ** -0.2)
                self._last_sv = self._sv0
            if self.stiffness_cap and cmax > 0:
                hcap = 0.9 * 3.3 / (cmax * self._mu_inv)
                if self.h > hcap:
                    self.h = hcap
            self.h = min(max(self.h, 1e-10), self.h_max)
        return self

    def restart(self, y):
        """Continue from state y at the current time (new trajectory; the FMU time is unchanged).
        A state outside the model's domain raises :class:`RejectedState` and changes nothing (the
        domain is checked before the FMU sees the state)."""
        try:
            k1 = self._deriv(self.t, list(y))
        except _StageFailure as e:
            raise RejectedState("restart state outside the model's domain"
                                + (" (gas volume closed)" if e.domain else " (non-finite velocity)")) from None
        self.y = list(y)
        self.traj = Trajectory(out_names=self.record_names)
        self._k1 = k1
        self._append()

    def close(self):
        pass

