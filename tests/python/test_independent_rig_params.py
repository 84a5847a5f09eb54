"""The rig's own parameter records against the values typed from the documents, and the quarter-car
rig run with them against the independent reference, so that a mistake made alike in the rig and
in its reference (rig/quartercar/reference.py uses the rig's DamperParams; FmuParams subclasses
it) cannot pass.

* the paper's damper: DamperParams(), FmuParams.make() (what the rig sets on the FMU when a case
  leaves a parameter out), the FMU's own start values (modelDescription.xml, read here) and the
  paper's list (independent_damper.DEFAULTS, typed from the README);
* the paper's quarter car and bump in the rig (model.QuarterCar, model.Bump) and in its
  reference (reference.QuarterCarRef, BumpRoad);
* the rig's bump run with its default damper records (conventional n = 2, modified) against the
  independent quarter car (independent_ride.QuarterCar): the whole 3 s time series of x, xd, x1
  (rig at rtol 1e-9; measured 2026-12-24: 4.7e-8 conventional, 1.4e-7 modified, the largest
  error relative to each signal's range; bound 5e-7).
"""
import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

import independent_damper as ID
import independent_ride as IR
from quartercar.bump import transient
from quartercar.damper_ref import DamperParams
from quartercar.fmu_master import FmuDamper
from quartercar.fmu_params import FmuParams
from quartercar.model import Bump, QuarterCar
from quartercar.reference import BumpRoad, QuarterCarRef

PAPER_KEYS = ("rho", "Cd1", "Cd2", "A_P", "A_R", "a1", "a2", "gamma", "V0", "p0", "n", "relief", "reliefSplit", "nu",
              "k", "m", "X_i")


def _fmu_starts(path):
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out = {}
    for sv in root.iter("ScalarVariable"):
        if sv.get("causality") != "parameter":
            continue
        (e,) = [c for c in sv if c.tag in ("Real", "Integer", "Boolean")]
        out[sv.get("name")] = {"Real": float, "Integer": int, "Boolean": lambda x: x == "true"}[e.tag](e.get("start"))
    return out


def test_the_fmus_start_values_are_the_papers(hd_fmu_path):
    assert _fmu_starts(hd_fmu_path) == ID.DEFAULTS


def test_the_rigs_damper_records_are_the_papers():
    want = {k: ID.DEFAULTS[k] for k in PAPER_KEYS}
    dp = DamperParams()
    assert {k: getattr(dp, k) for k in PAPER_KEYS} == want
    assert FmuParams.make().as_dict() == want
    fp = FmuParams.make(relief=False, n=4)
    assert fp.as_dict() == dict(want, relief=False, n=4)


def test_the_rigs_quarter_car_and_bump_are_the_papers():
    q = QuarterCar()
    assert (q.m_s, q.m_u, q.k_s, q.k_t) == tuple(IR.QUARTER_CAR[k] for k in ("m_s", "m_u", "k_s", "k_t"))
    r = QuarterCarRef()
    assert (r.m_s, r.m_u, r.k_s, r.k_t) == tuple(IR.QUARTER_CAR[k] for k in ("m_s", "m_u", "k_s", "k_t"))
    b, br = Bump(), BumpRoad()
    assert (br.h, br.u0, br.speed) == (IR.BUMP["h"], IR.BUMP["u0"], IR.BUMP["speed"])
    # the rig's bump input: x_i = sqrt(h^2 - u^2) on |u| < h, u = u0 + V t (eqs. 18-19)
    t = np.linspace(0.0, 0.2, 2001)
    u = IR.BUMP["u0"] + IR.BUMP["speed"] * t
    want = np.where(np.abs(u) < IR.BUMP["h"], np.sqrt(np.clip(IR.BUMP["h"] ** 2 - u ** 2, 0, None)), 0.0)
    assert np.max(np.abs(b.x_array(t) - want)) < 1e-12


@pytest.mark.parametrize("case", ["conventional", "modified"])
def test_the_rigs_bump_with_its_default_records_matches_the_independent_reference(hd_fmu_path, case):
    """What test_rig_quartercar runs (DamperParams(relief=False) and DamperParams()), compared
    with the reference that has its own records."""
    params = DamperParams(relief=False) if case == "conventional" else DamperParams()
    damper = FmuDamper(str(hd_fmu_path), params, instance_name=f"ind_{case}")
    try:
        rig = transient(damper, Bump(), QuarterCar(), t_end=3.0, rtol=1e-9, atol_rel=1e-9)
    finally:
        damper.close()
    want = ID.PRESETS["paper_conventional_n2"] if case == "conventional" else ID.DEFAULTS
    Y = IR.QuarterCar(want).run(rig.t)
    errs = {}
    for k, (i, j) in {"x": (0, 0), "xd": (1, 1), "x1": (2, 2)}.items():
        errs[k] = float(np.max(np.abs(rig.y[:, i] - Y[:, j])) / np.max(np.abs(Y[:, j])))
    print(case, {k: f"{e:.1e}" for k, e in errs.items()})
    assert max(errs.values()) < 5e-7, errs
    assert math.isfinite(rig.peaks["x_max"])
