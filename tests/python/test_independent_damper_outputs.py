"""Every output and calculated parameter of the damper FMU (FMI 2.0 and 3.0), read and checked
against docs/model.md's formulas written again in independent_damper.py, for every preset's
documented parameter record (typed from presets/README.md there, not read from the .ssv files):
the symmetric paper dampers, the car-sized ones, per-direction orifice scales and relief valves
set by their opening forces (car_front), at points on both sides of each valve's opening velocity
and with the gas spring compressed and extended; energy as the integral of lossPower over held
inputs.
"""
import numpy as np
import pytest

import independent_damper as ID

OUTPUTS = ("f", "f_gas", "f_damp", "p12", "p32", "p30", "beta", "valve", "lossPower", "f_rod", "f_fric", "f_stop",
           "energy")
CALCULATED = ("lambda", "alpha", "p12_limit", "f_preload", "lambda_compression", "alpha_compression",
              "p12_limit_compression")


#: the optional terms switched on (D16 friction, D17 end stops within the test's travels) on car_front
TERMS_ON = dict(ID.PRESETS["car_front"], F_friction=35.0, v_friction=0.02, stops=True, s_rebound_stop=0.015,
                s_bump_stop=0.025, k_stop=2e5, k3_stop=3e8)
RECORDS = dict(ID.PRESETS, defaults=ID.DEFAULTS, terms_on=TERMS_ON,
               eq11_terms=dict(ID.PRESETS["car_rear"], reliefSplit=False, F_friction=20.0))


def points(p):
    """(s_rel, v_rel, u_orifice): both sides of each valve's opening velocity (at u = 1 and at the
    other u), the gas spring (and the stops) compressed and extended."""
    vs = [0.0, 0.003, -0.003, 0.02, -0.02, 0.1, -0.1, 0.3, -0.3, 1.0, -1.0]
    out = []
    for u in (1.0, 0.8, 1.15):
        vu = list(vs)
        if p["relief"]:
            for d, sg in (("rebound", 1.0), ("compression", -1.0)):
                vo = ID.v_open(p, d, u)
                vu += [sg * vo * 1.001, sg * vo * 0.999]
        out += [(s, v, u) for v in vu for s in (0.0, 0.021, -0.034)]
    return out


class Fmi2:
    def __init__(self, path, tmp):
        import fmpy
        from fmpy.fmi2 import FMU2Slave
        self.md = fmpy.read_model_description(path)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=fmpy.extract(path, str(tmp)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="ind2")
        self.vr = {v.name: v for v in self.md.modelVariables}
        self.fmu.instantiate()

    def start(self, p):
        f = self.fmu
        for k, v in p.items():
            var = self.vr[k]
            if var.type == "Real":
                f.setReal([var.valueReference], [v])
            elif var.type == "Integer":
                f.setInteger([var.valueReference], [v])
            else:
                f.setBoolean([var.valueReference], [v])
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()

    def set_inputs(self, s, v, u):
        self.fmu.setReal([self.vr[k].valueReference for k in ("s_rel", "v_rel", "u_orifice")], [s, v, u])

    def get(self, name):
        var = self.vr[name]
        return float(self.fmu.getInteger([var.valueReference])[0] if var.type == "Integer"
                     else self.fmu.getReal([var.valueReference])[0])

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def reset(self):
        self.fmu.reset()

    def close(self):  # after reset(): Instantiated, where terminate is not allowed
        self.fmu.freeInstance()


class Fmi3(Fmi2):
    def __init__(self, path, tmp):
        import fmpy
        from fmpy.fmi3 import FMU3Slave
        self.md = fmpy.read_model_description(path)
        self.fmu = FMU3Slave(guid=self.md.instantiationToken, unzipDirectory=fmpy.extract(path, str(tmp)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="ind3")
        self.vr = {v.name: v for v in self.md.modelVariables}
        self.fmu.instantiate()

    def start(self, p):
        f = self.fmu
        for k, v in p.items():
            var = self.vr[k]
            {"Float64": f.setFloat64, "Int32": f.setInt32, "Boolean": f.setBoolean}[var.type]([var.valueReference], [v])
        f.enterInitializationMode(startTime=0.0)
        f.exitInitializationMode()

    def set_inputs(self, s, v, u):
        self.fmu.setFloat64([self.vr[k].valueReference for k in ("s_rel", "v_rel", "u_orifice")], [s, v, u])

    def get(self, name):
        var = self.vr[name]
        return float(self.fmu.getInt32([var.valueReference])[0] if var.type == "Int32"
                     else self.fmu.getFloat64([var.valueReference])[0])


@pytest.fixture(scope="module", params=["fmi2", "fmi3"])
def damper(request, hd_fmu_path, tmp_path_factory):
    if request.param == "fmi2":
        d = Fmi2(str(hd_fmu_path), tmp_path_factory.mktemp("d2"))
    else:
        d = Fmi3(str(hd_fmu_path).replace(".fmu", "-fmi3.fmu"), tmp_path_factory.mktemp("d3"))
    yield d
    d.close()


def test_the_interface_is_what_is_checked(damper):
    outs = {v.name for v in damper.md.modelVariables if v.causality == "output"}
    calc = {v.name for v in damper.md.modelVariables if v.causality == "calculatedParameter"}
    assert outs == set(OUTPUTS) and calc == set(CALCULATED)
    assert {v.name for v in damper.md.modelVariables if v.causality == "input"} == {"s_rel", "v_rel", "u_orifice"}
    params = {v.name for v in damper.md.modelVariables if v.causality == "parameter"}
    assert params == set(ID.DEFAULTS)


@pytest.mark.parametrize("name", list(RECORDS))
def test_every_output_and_calculated_parameter(damper, name):
    p = RECORDS[name]
    damper.reset()
    damper.start(p)
    try:
        for k, want in ID.calculated(p).items():
            assert damper.get(k) == pytest.approx(want, rel=1e-12), (name, k)
        energy, t, h = 0.0, 0.0, 1e-3
        bad = []
        for s, v, u in points(p):
            damper.set_inputs(s, v, u)
            want = ID.outputs(p, s, v, u)
            for k in OUTPUTS:
                if k == "energy":
                    continue
                got = damper.get(k)
                if not got == pytest.approx(want[k], rel=1e-10, abs=1e-9 * (1 + abs(want["f"]))):
                    bad.append((s, v, u, k, got, want[k]))
            damper.step(t, h)  # inputs held over the step: energy grows by lossPower * h
            t += h
            energy += want["lossPower"] * h
            got = damper.get("energy")
            if not got == pytest.approx(energy, rel=1e-10, abs=1e-12):
                bad.append((s, v, u, "energy", got, energy))
        assert not bad, bad[:8]
    finally:
        damper.reset()


def test_valve_opens_on_both_sides_and_the_forms_differ():
    """The points of the test above cover what they should: both valves open and closed, the
    split form and eq. (11) as printed giving different forces."""
    p = ID.PRESETS["car_front"]
    got = {ID.outputs(p, 0.0, v, u)["valve"] for _, v, u in points(p)}
    assert got == {-1, 0, 1}
    t = {k: {ID.outputs(TERMS_ON, s, v)[k] != 0 for s, v, _ in points(TERMS_ON)} for k in ("f_fric", "f_stop")}
    assert t == {"f_fric": {True, False}, "f_stop": {True, False}}
    q = dict(ID.PRESETS["paper_modified_nu1.0"])
    assert ID.f_damp(q, 0.5) == pytest.approx(668.4, rel=1e-3)
    assert ID.f_damp(dict(q, reliefSplit=False), 0.5) == pytest.approx(29.76, rel=1e-3)
    assert ID.outputs(q, 0.0, 0.0)["beta"] == 0.0
    # the gas column is a spring: the gas force restores (f_gas has the sign of the travel)
    assert [np.sign(ID.outputs(q, s, 0.0)["f_gas"]) for s in (0.02, -0.02)] == [1, -1]
