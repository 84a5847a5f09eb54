"""The optional FMI 2.0 Co-Simulation capabilities that HydraulicDamper declares (issue 4).

Driven through fmpy's FMU2Slave (ctypes where fmpy has no wrapper):

1. FMU state: get / set (bit-identical rollback), serialize / deserialize in a fresh instance and
   in another process, and corrupt, truncated and foreign blobs refused with fmi2Error and a
   logged message.
2. Directional derivatives of the Real outputs w.r.t. s_rel and v_rel against central
   differences of the FMU's own outputs (away from the kinks), in both valve regimes, and against
   the paper's derivatives written out here; exactly 0 in v_rel where the relief valve caps the
   force.
3. Input interpolation: with fmi2SetRealInputDerivatives (orders 1 and 2) the energy over a step
   is the exact integral of lossPower along the interpolated velocity (scipy.integrate.quad of
   the paper's formulas, split at the kinks); fmi2GetRealOutputDerivatives follows the chain rule.
4. Variable communication step sizes; fmi2Reset brings the parameters back to their starts.

The independent physics below is written from docs/interface.md (paper eqs. (3)-(15), decisions of
docs/model.md); it does not use the FMU's code. The thread test is in Rust (tests/rust/threads.rs).
"""

from __future__ import annotations

import math
import pathlib
import shutil
import struct
import subprocess
import sys
import tempfile
import textwrap

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions
from scipy.integrate import quad

import fmu_ctypes

VR = dict(s_rel=1, v_rel=2, f=10, f_gas=11, f_damp=12, p12=13, p32=14, p30=15, beta=16, valve=17,
          lossPower=18, energy=19, rho=100, Cd1=101, Cd2=102, A_P=103, A_R=104, a1=105, a2=106,
          gamma=107, V0=108, p0=109, n=110, relief=111, nu=112, k=113, m=114, X_i=115, reliefSplit=116,
          **{"lambda": 200}, alpha=201, p12_limit=202)
OUTS = ["f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "lossPower"]
REAL_OUTPUTS = OUTS + ["energy"]
LAST_SUCCESSFUL_TIME = 2  # fmi2StatusKind fmi2LastSuccessfulTime

# Parameter starts of docs/interface.md.
DEFAULTS = dict(rho=797.18, Cd1=0.7, Cd2=0.7, A_P=2.513e-3, A_R=3.1416e-4, a1=3.1416e-6,
                a2=3.1416e-6, gamma=1.4, V0=1.9e-4, p0=13.7e5, n=2, relief=True, nu=1.0,
                k=16000.0, m=240.0, X_i=1.86e-3)
REAL_PARAMS = [k for k, v in DEFAULTS.items() if isinstance(v, float)]


# ---- the paper's model, written out independently --------------------------------------------


class Paper:
    def __init__(self, **kw):
        p = dict(DEFAULTS, **kw)
        self.p = p
        n = float(p["n"])
        self.lam = (p["Cd1"] / p["Cd2"]) ** 2 * (n * p["a1"] / p["a2"]) ** 2 * (p["A_R"] / p["A_P"]) ** 2
        self.alpha = p["A_P"] + self.lam * p["A_R"]
        self.limit = p["nu"] * p["k"] * p["X_i"] / self.alpha
        self.c = p["rho"] / (2 * n * n * p["Cd1"] ** 2) * (p["A_P"] / p["a1"]) ** 2
        self.crit = 2 * math.sqrt(p["m"] * p["k"])
        self.v_open = math.sqrt(self.limit / self.c)

    def is_open(self, v):
        return self.p["relief"] and abs(self.c * v * abs(v)) >= self.limit

    def p12(self, v):
        return math.copysign(self.limit, v) if self.is_open(v) else self.c * v * abs(v)

    def loss(self, v):
        return self.alpha * self.p12(v) * v

    def outputs(self, s, v):
        p = self.p
        vol = p["V0"] + p["A_R"] * s
        p30 = -((vol ** p["gamma"] - p["V0"] ** p["gamma"]) / vol ** p["gamma"]) * p["p0"]
        f_gas = -p30 * p["A_R"]
        p12 = self.p12(v)
        f_damp = self.alpha * p12
        return dict(f=f_gas + f_damp, f_gas=f_gas, f_damp=f_damp, p12=p12, p32=self.lam * p12,
                    p30=p30, beta=0.0 if v == 0 else f_damp / (self.crit * v),
                    lossPower=f_damp * v)

    def partials(self, s, v):
        """{name: (d/ds, d/dv)} away from the kinks, differentiated by hand."""
        p = self.p
        vol = p["V0"] + p["A_R"] * s
        dp30 = -p["p0"] * p["gamma"] * (p["V0"] / vol) ** p["gamma"] * p["A_R"] / vol
        dfgas = -dp30 * p["A_R"]
        if self.is_open(v):
            dp12 = 0.0
            dbeta = -self.alpha * self.limit * math.copysign(1.0, v) / (self.crit * v * v)
            dloss = self.alpha * self.limit * math.copysign(1.0, v)
        else:
            dp12 = 2 * self.c * abs(v)
            dbeta = self.alpha * self.c * math.copysign(1.0, v) / self.crit
            dloss = 3 * self.alpha * self.c * v * abs(v)
        return dict(f=(dfgas, self.alpha * dp12), f_gas=(dfgas, 0.0), f_damp=(0.0, self.alpha * dp12),
                    p12=(0.0, dp12), p32=(0.0, self.lam * dp12), p30=(dp30, 0.0),
                    beta=(0.0, dbeta), lossPower=(0.0, dloss))

    def kinks(self, v0, v1, v2, h):
        """Times in (0, h) where v0 + v1·t + v2·t²/2 crosses 0 or ±v_open."""
        out = []
        for target in (0.0, self.v_open, -self.v_open):
            a, b, c = 0.5 * v2, v1, v0 - target
            if a == 0:
                roots = [-c / b] if b != 0 else []
            else:
                disc = b * b - 4 * a * c
                roots = [] if disc < 0 else [(-b + sg * math.sqrt(disc)) / (2 * a) for sg in (1, -1)]
            out += [t for t in roots if 0 < t < h]
        return sorted(out)

    def energy(self, v0, v1, v2, h):
        """∫0^h lossPower(v(τ)) dτ by adaptive quadrature, split at the kinks."""
        vel = lambda t: v0 + v1 * t + 0.5 * v2 * t * t
        edges = [0.0] + self.kinks(v0, v1, v2, h) + [h]
        return sum(quad(lambda t: self.loss(vel(t)), a, b, epsabs=0, epsrel=1e-13, limit=200)[0]
                   for a, b in zip(edges, edges[1:]))


PAPER = Paper()


def bits(x):
    return struct.pack("<d", x)


# ---- fixtures --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def unzipped(hd_fmu_path):
    d = pathlib.Path(tempfile.mkdtemp(prefix="hd_cap_"))
    fmu_ctypes.extract_fmu(hd_fmu_path, d)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="module")
def md(hd_fmu_path):
    return read_model_description(str(hd_fmu_path))


class Sim:
    """An fmpy FMU2Slave with a logger that collects (status, category, message)."""

    def __init__(self, md, unzipped, name="cap", params=None, integers=None, booleans=None,
                 start=0.0, init=True):
        cb, self.log = fmu_ctypes.make_callbacks()
        self._cb = cb  # keeps the native logger proxy's environment alive
        self.callbacks = fmi2CallbackFunctions.from_buffer_copy(cb)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks)
        self.t = start
        if init:
            self.initialize(params, integers, booleans, start)

    def initialize(self, params=None, integers=None, booleans=None, start=0.0):
        # `Paper` above is eq. (11) as printed: pinned explicitly (the FMU's default is the split
        # form of docs/model.md D7, which tests/python/test_fmu_conformance.py and test_fmu_me.py check)
        booleans = {"reliefSplit": False, **(booleans or {})}
        f = self.fmu
        f.setupExperiment(startTime=start)
        if params:
            f.setReal([VR[k] for k in params], list(params.values()))
        if integers:
            f.setInteger([VR[k] for k in integers], list(integers.values()))
        if booleans:
            f.setBoolean([VR[k] for k in booleans], list(booleans.values()))
        f.enterInitializationMode()
        f.exitInitializationMode()
        self.t = start

    def set(self, s, v):
        self.fmu.setReal([VR["s_rel"], VR["v_rel"]], [s, v])

    def out(self, names=REAL_OUTPUTS):
        return dict(zip(names, self.fmu.getReal([VR[n] for n in names])))

    def valve(self):
        return self.fmu.getInteger([VR["valve"]])[0]

    def snapshot(self):
        """All outputs as bytes, for bit-identical comparisons."""
        return [bits(x) for x in self.out().values()] + [self.valve()]

    def step(self, h):
        self.fmu.doStep(self.t, h)
        self.t += h

    def errors(self):
        return [m for (st, cat, m, _n) in self.log if st >= fmu_ctypes.ERROR]

    def free(self):
        self.fmu.freeInstance()


@pytest.fixture
def sim(md, unzipped):
    made = []

    def make(**kw):
        s = Sim(md, unzipped, **kw)
        made.append(s)
        return s

    yield make
    for s in made:
        s.free()


# An input history that crosses both valve regimes and moves the gas spring.
def inputs(k):
    s = 0.03 * math.sin(0.7 * k) - 0.01
    v = 0.04 * math.sin(1.3 * k + 0.2)
    return s, v


def drive(sm, ks, h=1e-3):
    out = []
    for k in ks:
        sm.set(*inputs(k))
        sm.step(h)
        out.append(sm.snapshot())
    return out


# ---- 1. FMU state ----------------------------------------------------------------------------


def test_get_set_state_rolls_back_bit_identically(sim):
    a = sim()
    drive(a, range(5))
    state = a.fmu.getFMUstate()
    t0 = a.t
    first = drive(a, range(5, 12))
    a.fmu.setFMUstate(state)
    a.t = t0
    assert a.fmu.getRealStatus(LAST_SUCCESSFUL_TIME) == t0
    again = drive(a, range(5, 12))
    assert again == first
    # The same state can be restored twice; after freeing it, not at all.
    a.fmu.setFMUstate(state)
    a.t = t0
    assert drive(a, range(5, 12)) == first
    a.fmu.freeFMUstate(state)


def test_serialized_state_restores_in_a_fresh_instance(sim):
    a = sim(name="a")
    drive(a, range(7))
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    t0 = a.t
    want = drive(a, range(7, 15))

    b = sim(name="b")
    drive(b, range(3))  # somewhere else entirely
    st = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(st)
    b.t = t0
    assert b.fmu.getRealStatus(LAST_SUCCESSFUL_TIME) == t0
    assert drive(b, range(7, 15)) == want
    b.fmu.freeFMUstate(st)


CHILD = textwrap.dedent(
    """
    import sys, json, struct
    sys.path.insert(0, {tests!r})
    import test_capabilities as tc
    from fmpy import read_model_description
    md = read_model_description({fmu!r})
    a = tc.Sim(md, {unzipped!r}, name="child")
    tc.drive(a, range(6))
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    t0 = a.t
    out = tc.drive(a, range(6, 13))
    open({blob_path!r}, "wb").write(blob)
    rows = [[x.hex() if isinstance(x, bytes) else x for x in r] for r in out]
    json.dump(dict(t0=t0.hex(), rows=rows), open({json_path!r}, "w"))
    a.free()
    """
)


def test_state_serialized_in_another_process_restores_here(sim, hd_fmu_path, unzipped, tmp_path):
    import json

    blob_path, json_path = tmp_path / "state.bin", tmp_path / "child.json"
    code = CHILD.format(tests=str(pathlib.Path(__file__).parent), fmu=str(hd_fmu_path),
                        unzipped=str(unzipped), blob_path=str(blob_path), json_path=str(json_path))
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    child = json.loads(json_path.read_text())
    want = [[bytes.fromhex(x) if isinstance(x, str) else x for x in r] for r in child["rows"]]

    b = sim(name="parent")
    st = b.fmu.deSerializeFMUstate(blob_path.read_bytes())
    b.fmu.setFMUstate(st)
    b.t = float.fromhex(child["t0"])
    assert drive(b, range(6, 13)) == want


def _bad_blob_is_refused(sim, blob, what):
    b = sim(name="victim")
    with pytest.raises(FMICallException, match="fmi2DeSerializeFMUstate"):
        b.fmu.deSerializeFMUstate(blob)
    errs = b.errors()
    assert errs, f"{what}: fmi2Error without a logged message"
    assert any("fmi2DeSerializeFMUstate" in m for m in errs), errs
    return errs[-1]


def test_corrupt_truncated_and_foreign_blobs_are_refused(sim):
    a = sim(name="a")
    drive(a, range(4))
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    n = len(blob)
    # A flipped byte anywhere: in the header, in the data, in the checksum.
    for i in sorted({0, 9, 20, n // 2, n - 20, n - 1}):
        bad = bytearray(blob)
        bad[i] ^= 0x01
        _bad_blob_is_refused(sim, bytes(bad), f"byte {i} flipped")
    for m in (n - 1, n // 2, 1):
        _bad_blob_is_refused(sim, blob[:m], f"truncated to {m}")
    _bad_blob_is_refused(sim, blob + b"\0", "one byte too long")
    # Foreign: the right size, but not ours (zeros; another FMU's bytes; text).
    _bad_blob_is_refused(sim, bytes(n), "zeros")
    _bad_blob_is_refused(sim, (b"FMUSTATE" * (n // 8 + 1))[:n], "another FMU's magic")
    # The source instance is unaffected and its state still works.
    st = a.fmu.deSerializeFMUstate(blob)
    a.fmu.setFMUstate(st)


# ---- 2. directional derivatives --------------------------------------------------------------

# (s, v) away from the kinks (v = 0, |v| = v_open ≈ 9.5e-3 m/s): closed and open valve regimes.
CLOSED = [(0.01, 0.004), (-0.02, -0.006), (0.0, 0.002)]
OPEN = [(0.015, 0.05), (-0.01, -0.3), (0.03, 0.02)]


def _central(sm, s, v, which, h):
    names = OUTS
    ds, dv = (h, 0.0) if which == "s" else (0.0, h)
    sm.set(s + ds, v + dv)
    hi = sm.out(names)
    sm.set(s - ds, v - dv)
    lo = sm.out(names)
    sm.set(s, v)
    return {n: (hi[n] - lo[n]) / (2 * h) for n in names}


def _close(a, b, rtol, atol):
    return abs(a - b) <= atol + rtol * abs(b)


@pytest.mark.parametrize("s,v", CLOSED + OPEN)
def test_directional_derivatives_match_central_differences(sim, s, v):
    assert all(abs(abs(x) - PAPER.v_open) > 1e-3 for x in (v,)), "test point too close to a kink"
    sm = sim()
    sm.set(s, v)
    vrs = [VR[n] for n in OUTS]
    d_s = dict(zip(OUTS, sm.fmu.getDirectionalDerivative(vrs, [VR["s_rel"]], [1.0])))
    d_v = dict(zip(OUTS, sm.fmu.getDirectionalDerivative(vrs, [VR["v_rel"]], [1.0])))
    fd_s = _central(sm, s, v, "s", 1e-6)
    fd_v = _central(sm, s, v, "v", 1e-5 * abs(v))
    paper = PAPER.partials(s, v)
    for n in OUTS:
        scale_s = max(abs(paper[n][0]), 1e-300)
        scale_v = max(abs(paper[n][1]), 1e-300)
        assert _close(d_s[n], fd_s[n], 1e-6, 1e-9 * scale_s + 1e-12), (n, "s", d_s[n], fd_s[n])
        assert _close(d_v[n], fd_v[n], 1e-6, 1e-9 * scale_v + 1e-12), (n, "v", d_v[n], fd_v[n])
        assert _close(d_s[n], paper[n][0], 1e-10, 0.0), (n, "s", d_s[n], paper[n][0])
        assert _close(d_v[n], paper[n][1], 1e-10, 0.0), (n, "v", d_v[n], paper[n][1])
    # A combined seed is the linear combination.
    a, b = 0.7, -1.9
    comb = dict(zip(OUTS, sm.fmu.getDirectionalDerivative(vrs, [VR["s_rel"], VR["v_rel"]], [a, b])))
    for n in OUTS:
        want = a * paper[n][0] + b * paper[n][1]
        assert _close(comb[n], want, 1e-10, 1e-12 * (abs(paper[n][0]) + abs(paper[n][1]))), n


@pytest.mark.parametrize("s,v", OPEN)
def test_derivatives_in_v_are_exactly_zero_where_the_relief_valve_caps_the_force(sim, s, v):
    sm = sim()
    sm.set(s, v)
    assert sm.valve() == (1 if v > 0 else -1)
    capped = ["f_damp", "p12", "p32"]
    d_v = sm.fmu.getDirectionalDerivative([VR[n] for n in capped + ["f"]], [VR["v_rel"]], [1.0])
    assert d_v == [0.0, 0.0, 0.0, 0.0]
    fd = _central(sm, s, v, "v", 1e-5 * abs(v))
    assert [fd[n] for n in capped] == [0.0, 0.0, 0.0]


def test_conventional_damper_has_no_cap(sim):
    sm = sim(booleans=dict(relief=False))
    conv = Paper(relief=False)
    s, v = 0.01, 0.3
    sm.set(s, v)
    assert sm.valve() == 0
    d = sm.fmu.getDirectionalDerivative([VR["f_damp"]], [VR["v_rel"]], [1.0])[0]
    assert _close(d, conv.partials(s, v)["f_damp"][1], 1e-10, 0.0)
    assert d > 0


# ---- 3. input interpolation ------------------------------------------------------------------


@pytest.mark.parametrize(
    "v0,v1,v2,h",
    [
        (-0.02, 0.5, -3.0, 0.05),  # crosses −v_open, 0 (order 1 and 2)
        (0.004, 0.3, 0.0, 0.05),  # order 1 only: closed → rebound relief
        (0.03, -1.2, 8.0, 0.04),  # open → closed → compression → back (order 2)
        (-0.05, 0.0, 40.0, 0.05),  # order 2 only
    ],
)
def test_energy_over_a_step_integrates_the_interpolated_input(sim, v0, v1, v2, h):
    sm = sim()
    s0 = 0.01
    sm.set(s0, v0)
    vrs, orders, vals = [], [], []
    for order, x in ((1, v1), (2, v2)):
        if x != 0.0:
            vrs.append(VR["v_rel"])
            orders.append(order)
            vals.append(x)
    vrs += [VR["s_rel"]]
    orders += [1]
    vals += [0.2]  # a moving displacement does not change the dissipated energy
    sm.fmu.setRealInputDerivatives(vrs, orders, vals)
    e0 = sm.out(["energy"])["energy"]
    sm.step(h)
    de = sm.out(["energy"])["energy"] - e0
    exact = PAPER.energy(v0, v1, v2, h)
    held = PAPER.loss(v0) * h
    assert PAPER.kinks(v0, v1, v2, h), "the case should cross at least one kink"
    assert _close(de, exact, 1e-9, 1e-15), (de, exact)
    assert abs(held - exact) > 1e-3 * abs(exact), "held-input energy should differ visibly"
    assert not _close(de, held, 1e-6, 0.0)


def test_held_inputs_integrate_as_zero_order_hold(sim):
    sm = sim()
    sm.set(0.0, 0.006)
    sm.step(0.01)
    assert _close(sm.out(["energy"])["energy"], PAPER.loss(0.006) * 0.01, 1e-13, 0.0)


@pytest.mark.parametrize("s,v", CLOSED + OPEN)
def test_output_derivatives_follow_the_chain_rule(sim, s, v):
    sm = sim()
    sm.set(s, v)
    sdot, vdot = 0.35, -2.5
    sm.fmu.setRealInputDerivatives([VR["s_rel"], VR["v_rel"]], [1, 1], [sdot, vdot])
    names = OUTS + ["energy"]
    got = dict(zip(names, sm.fmu.getRealOutputDerivatives([VR[n] for n in names], [1] * len(names))))
    paper = PAPER.partials(s, v)
    for n in OUTS:
        ps, pv = paper[n]
        want = ps * sdot + pv * vdot
        assert _close(got[n], want, 1e-10, 1e-12 * (abs(ps * sdot) + abs(pv * vdot))), (n, got[n], want)
    # d(energy)/dt is the loss power.
    assert _close(got["energy"], PAPER.outputs(s, v)["lossPower"], 1e-12, 0.0)


# ---- 4. variable step sizes; reset -----------------------------------------------------------


def test_variable_communication_step_sizes(sim):
    sm = sim()
    hs = [1e-4, 3e-3, 5e-4, 0.02, 1e-6, 7.5e-3, 0.0, 2e-3]
    energy, t = 0.0, 0.0
    for k, h in enumerate(hs):
        s, v = inputs(k)
        sm.set(s, v)
        got = sm.out()
        want = PAPER.outputs(s, v)
        for n in OUTS:
            assert _close(got[n], want[n], 1e-12, 1e-9), (k, n)
        sm.step(h)
        energy += want["lossPower"] * h
        t += h
        assert _close(sm.out(["energy"])["energy"], energy, 1e-12, 1e-18), k
        assert _close(sm.fmu.getRealStatus(LAST_SUCCESSFUL_TIME), t, 1e-12, 1e-15), k


def test_reset_returns_parameters_to_their_starts(sim):
    changed = dict(rho=850.0, Cd1=0.6, Cd2=0.65, A_P=2.0e-3, A_R=2.5e-4, a1=2.0e-6, a2=4.0e-6,
                   gamma=1.3, V0=2.0e-4, p0=1.2e6, nu=0.7, k=20000.0, m=300.0, X_i=2.0e-3)
    sm = sim(params=changed, integers=dict(n=4), booleans=dict(relief=False))
    assert sm.fmu.getReal([VR[k] for k in changed]) == list(changed.values())
    sm.set(0.01, 0.2)
    sm.step(1e-3)
    assert sm.out(["energy"])["energy"] > 0
    sm.fmu.reset()
    sm.fmu.setupExperiment(startTime=0.0)
    sm.fmu.enterInitializationMode()
    assert sm.fmu.getReal([VR[k] for k in REAL_PARAMS]) == [DEFAULTS[k] for k in REAL_PARAMS]
    assert sm.fmu.getInteger([VR["n"]]) == [DEFAULTS["n"]]
    assert sm.fmu.getBoolean([VR["relief"]]) == [DEFAULTS["relief"]]
    # reliefSplit's start is true (docs/model.md D7); Sim pinned it to false, reset restores it
    assert sm.fmu.getBoolean([VR["reliefSplit"]]) == [True]
    assert sm.fmu.getReal([VR["s_rel"], VR["v_rel"]]) == [0.0, 0.0]
    sm.fmu.setBoolean([VR["reliefSplit"]], [False])  # `Paper` is eq. (11) as printed
    sm.fmu.exitInitializationMode()
    sm.t = 0.0
    assert sm.out(["energy"])["energy"] == 0.0
    assert _close(sm.fmu.getReal([VR["p12_limit"]])[0], PAPER.limit, 1e-12, 0.0)
    sm.set(0.01, 0.2)
    for n, x in PAPER.outputs(0.01, 0.2).items():
        assert _close(sm.out([n])[n], x, 1e-12, 1e-9), n
