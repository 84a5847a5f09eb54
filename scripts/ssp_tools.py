"""Runs the SSP packages target/ssp/QuarterCar.ssp (QuarterCarBody.fmu + HydraulicDamper.fmu) and
target/ssp/FullCar.ssp (FullCarBody.fmu + four HydraulicDamper.fmu, one per corner).

Used by tests/python/test_ssp.py, tests/python/test_ssp_fullcar.py and scripts/ssp_step_limits.py:

* :func:`ensure_built` rebuilds the FMUs and the package (``cargo run -p build-fmu --release``)
  when they are missing or older than their sources;
* :func:`variant` unpacks the package into a directory with the damper's (and the body's)
  parameter binding replaced by another ``resources/*.ssv`` (or removed: the FMU's defaults);
* :func:`run_libcosim` runs an unpacked package in libcosim's SSP loader at a fixed step,
  :func:`run_fmpy` runs a package file in fmpy's ``simulate_ssp`` (which does not read the
  .ssd's parameter bindings itself: they are read here with fmpy's ``read_ssv`` and passed as
  its ``parameter_set``);
* :func:`peaks` gives the bump peaks in the names of the rig (x_max, x_min, xd_absmax, x1_max);
* the full car: :func:`fullcar_variant` rebinds any component and can add system-level road
  inputs for fmpy, :func:`run_libcosim_fullcar` runs it in libcosim (a road fed to the body's
  inputs x_road_* by an override manipulator), :func:`run_fmpy` takes a road for it too.

:func:`parameter_set` (what :func:`run_fmpy` passes to fmpy) prints one line naming the bindings
it applies.
"""
from __future__ import annotations

import pathlib
import shutil
import subprocess
import zipfile
import xml.etree.ElementTree as ET

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
SSP = ROOT / "target" / "ssp" / "QuarterCar.ssp"
VEHICLE_FMU = ROOT / "target" / "fmu" / "QuarterCarBody.fmu"
FULLCAR_SSP = ROOT / "target" / "ssp" / "FullCar.ssp"
FULLCAR_FMU = ROOT / "target" / "fmu" / "FullCarBody.fmu"
CORNERS = ("FL", "FR", "RL", "RR")
SOURCES = ("fmi-layer", "fmu-src", "vehicle-fmu", "fullcar-fmu", "modelDescription", "build-fmu", "ssp", "presets", "docs/vehicle-fmu.md",
           "docs/model.md", "Cargo.toml", "Cargo.lock")
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon"}


def _newest(path: pathlib.Path) -> float:
    if not path.exists():
        return 0.0
    t = path.stat().st_mtime
    if path.is_dir():
        for p in path.rglob("*"):
            t = max(t, p.stat().st_mtime)
    return t


def ensure_built(package: pathlib.Path = SSP) -> pathlib.Path:
    """``package`` (target/ssp/QuarterCar.ssp by default, or FULLCAR_SSP), rebuilt with the other
    package and the FMUs when any of them is older than a source."""
    outputs = (SSP, VEHICLE_FMU, FULLCAR_SSP, FULLCAR_FMU)
    built = min(p.stat().st_mtime if p.is_file() else 0.0 for p in outputs)
    if any(_newest(ROOT / s) > built for s in SOURCES):
        subprocess.run(["cargo", "run", "-q", "-p", "build-fmu", "--release"], cwd=ROOT, check=True)
    assert all(p.is_file() for p in outputs)
    return package


def _rebind(ssd: ET.Element, component: str, ssv: str | None):
    for ET_ns, uri in NS.items():
        ET.register_namespace(ET_ns, uri)
    comp = ssd.find(f".//ssd:Component[@name='{component}']", NS)
    assert comp is not None, f"no component {component} in the .ssd"
    pb = comp.find("ssd:ParameterBindings", NS)
    if pb is not None:
        comp.remove(pb)
    if ssv is not None:
        pb = ET.SubElement(comp, f"{{{NS['ssd']}}}ParameterBindings")
        ET.SubElement(pb, f"{{{NS['ssd']}}}ParameterBinding", {"source": f"resources/{ssv}"})


def variant(directory: pathlib.Path, damper_ssv: str | None = "paper_modified_nu1.0.ssv",
            body_ssv: str = "quarter_car_bump.ssv", ssp: pathlib.Path = SSP) -> pathlib.Path:
    """The package unpacked into ``directory`` with the damper bound to ``resources/<damper_ssv>``
    (None: no binding, the damper FMU's defaults) and the body to ``resources/<body_ssv>``;
    also zipped as ``directory.with_suffix('.ssp')``. Returns the directory."""
    if directory.exists():
        shutil.rmtree(directory)
    with zipfile.ZipFile(ssp) as z:
        z.extractall(directory)
    path = directory / "SystemStructure.ssd"
    for prefix, uri in NS.items():
        ET.register_namespace(prefix, uri)
    tree = ET.parse(path)
    root = tree.getroot()
    _rebind(root, "damper", damper_ssv)
    _rebind(root, "body", body_ssv)
    tree.write(path, xml_declaration=True, encoding="UTF-8")
    with zipfile.ZipFile(directory.with_suffix(".ssp"), "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(directory.rglob("*")):
            if p.is_file():
                z.write(p, p.relative_to(directory).as_posix())
    return directory


BODY_OUT = ("x_s", "v_s", "x_u", "s_rel", "v_rel", "a_s", "F_tyre_dyn", "x_road")


def run_libcosim(directory: pathlib.Path, step: float, t_end: float = 3.0):
    """Fixed-step run of an unpacked package in libcosim (``CosimExecution.from_ssp_file``).
    Returns (t, {body output: array}, {damper output: array}, {component: {name: vr}}) after
    each step; a run that fails or leaves |x_s| < 10 m stops there (shorter arrays)."""
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    step_ns = int(round(step * 1e9))
    ex = CosimExecution.from_ssp_file(str(directory), step_size=step_ns)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(observer=obs)
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    vr = {k: {d.name.decode(): d.reference for d in ex.slave_variables(i)} for k, i in idx.items()}
    body = [vr["body"][n] for n in BODY_OUT]
    damper = [vr["damper"]["f"], vr["damper"]["energy"]]
    n = int(round(t_end / step))
    rows_b, rows_d = np.empty((n, len(body))), np.empty((n, 2))
    for k in range(n):
        if not ex.step():
            rows_b, rows_d, n = rows_b[:k], rows_d[:k], k
            break
        rows_b[k] = obs.last_real_values(idx["body"], body)
        rows_d[k] = obs.last_real_values(idx["damper"], damper)
        if not np.all(np.isfinite(rows_b[k])) or abs(rows_b[k, 0]) > 10.0:
            rows_b, rows_d, n = rows_b[:k + 1], rows_d[:k + 1], k + 1
            break
    t = step * np.arange(1, n + 1)
    return (t, {name: rows_b[:, i] for i, name in enumerate(BODY_OUT)},
            {"f": rows_d[:, 0], "energy": rows_d[:, 1]}, {k: v for k, v in vr.items()})


def bindings(ssp: pathlib.Path):
    """{component: ssv resource} of a package's .ssd (what fmpy's simulate_ssp leaves out)."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    out = {}
    for comp in root.iterfind(".//ssd:Component", NS):
        pb = comp.find("ssd:ParameterBindings/ssd:ParameterBinding", NS)
        if pb is not None:
            out[comp.get("name")] = pb.get("source")
    return out


def parameter_set(ssp: pathlib.Path, quiet: bool = False):
    """The package's parameter bindings as one fmpy ParameterSet (names prefixed with the
    component, values converted to Python types: fmpy's set_value would take the text
    'false' for a true Boolean). Prints which bindings it applies (unless ``quiet``)."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssv

    ps = ParameterSet(name="bindings")
    binds = bindings(ssp)
    if not quiet:
        print(f"ssp_tools: applying the parameter bindings of {pathlib.Path(ssp).name} for fmpy (its simulate_ssp "
              "ignores them): " + ", ".join(f"{c} <- {s}" for c, s in binds.items()), flush=True)
    for comp, source in binds.items():
        for p in read_ssv(str(ssp), resource=source).parameters:
            value = {"Real": float, "Integer": int}.get(p.type, lambda s: s.strip().lower() == "true")(p.value)
            q = Parameter(name=f"{comp}.{p.name}")
            q.type, q.value = p.type, value
            ps.parameters.append(q)
    return ps


def run_fmpy(ssp: pathlib.Path, step: float, t_end: float = 3.0, road=None, quiet: bool = False):
    """fmpy.ssp.simulate.simulate_ssp of a package file with its parameter bindings.

    ``road`` (FullCar.ssp only): a function t -> the four road heights (FL, FR, RL, RR) fed to the
    body's inputs x_road_* through system-level input connectors added to a copy of the package.
    fmpy's loop hands a system input to the components one step late (it propagates the
    connections after the steps), so the input is evaluated at t + step: the body steps from t
    with the road at t, as in libcosim."""
    import tempfile

    from fmpy.ssp.simulation import simulate_ssp

    if road is None:
        return simulate_ssp(str(ssp), stop_time=t_end, step_size=step, parameter_set=parameter_set(ssp, quiet))
    with tempfile.TemporaryDirectory() as tmp:
        d = fullcar_variant(pathlib.Path(tmp) / "road", ssp=ssp, road_inputs=True)
        pkg = d.with_suffix(".ssp")
        inputs = {f"x_road_{c}": (lambda t, j=j: float(road(t + step)[j])) for j, c in enumerate(CORNERS)}
        return simulate_ssp(str(pkg), stop_time=t_end, step_size=step, parameter_set=parameter_set(pkg, quiet),
                            input=inputs)


def fullcar_variant(directory: pathlib.Path, rebind: dict | None = None, ssp: pathlib.Path = FULLCAR_SSP,
                    road_inputs: bool = False, connections=None) -> pathlib.Path:
    """FullCar.ssp unpacked into ``directory`` with the components of ``rebind`` ({component: ssv
    resource name, or None for no binding}) bound anew; ``road_inputs``: system-level input
    connectors x_road_FL..RR connected to the body's inputs (for fmpy's ``input``); ``connections``:
    replaces the connections by these (startElement, startConnector, endElement, endConnector).
    Also zipped as ``directory.with_suffix('.ssp')``. Returns the directory."""
    if directory.exists():
        shutil.rmtree(directory)
    with zipfile.ZipFile(ssp) as z:
        z.extractall(directory)
    path = directory / "SystemStructure.ssd"
    for prefix, uri in NS.items():
        ET.register_namespace(prefix, uri)
    tree = ET.parse(path)
    root = tree.getroot()
    for comp, ssv in (rebind or {}).items():
        _rebind(root, comp, ssv)
    system = root.find("ssd:System", NS)
    conns = system.find("ssd:Connections", NS)
    if connections is not None:
        for c in list(conns):
            conns.remove(c)
        for a, b, c, d in connections:
            ET.SubElement(conns, f"{{{NS['ssd']}}}Connection",
                          {"startElement": a, "startConnector": b, "endElement": c, "endConnector": d})
    if road_inputs:
        body = system.find("ssd:Elements/ssd:Component[@name='body']/ssd:Connectors", NS)
        sys_conns = ET.Element(f"{{{NS['ssd']}}}Connectors")
        for c in CORNERS:
            for parent in (body, sys_conns):
                e = ET.SubElement(parent, f"{{{NS['ssd']}}}Connector", {"name": f"x_road_{c}", "kind": "input"})
                ET.SubElement(e, f"{{{NS['ssc']}}}Real")
            ET.SubElement(conns, f"{{{NS['ssd']}}}Connection",
                          {"startConnector": f"x_road_{c}", "endElement": "body", "endConnector": f"x_road_{c}"})
        system.insert(0, sys_conns)
    tree.write(path, xml_declaration=True, encoding="UTF-8")
    with zipfile.ZipFile(directory.with_suffix(".ssp"), "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(directory.rglob("*")):
            if p.is_file():
                z.write(p, p.relative_to(directory).as_posix())
    return directory


#: the full-car body's outputs that run_libcosim_fullcar records
FULLCAR_OUT = (("z", "theta", "phi", "a_z", "a_theta", "a_phi", "a_z_seat")
               + tuple(f"{q}_{c}" for q in ("s_rel", "v_rel", "z_u", "F_tyre_dyn", "z_r") for c in CORNERS))


def run_libcosim_fullcar(directory: pathlib.Path, step: float, t_end: float = 2.0, road=None):
    """Fixed-step run of an unpacked FullCar package in libcosim. ``road``: a function t -> the four
    road heights (FL, FR, RL, RR), set on the body's inputs x_road_* before each step (an override
    manipulator; the body steps from t with the road at t). Returns (t, {body output: array},
    {corner: damper force f array}) after each step; a run that fails or leaves |z| < 10 m stops
    there (shorter arrays)."""
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    ex = CosimExecution.from_ssp_file(str(directory), step_size=int(round(step * 1e9)))
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(observer=obs)
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    vr = {k: {d.name.decode(): d.reference for d in ex.slave_variables(i)} for k, i in idx.items()}
    body = [vr["body"][n] for n in FULLCAR_OUT]
    road_vr = [vr["body"][f"x_road_{c}"] for c in CORNERS]
    man = None
    if road is not None:
        man = CosimManipulator.create_override()
        assert ex.add_manipulator(manipulator=man)
    n = int(round(t_end / step))
    rows_b, rows_d = np.empty((n, len(body))), np.empty((n, 4))
    for k in range(n):
        if man is not None:
            man.slave_real_values(idx["body"], road_vr, [float(x) for x in road(k * step)])
        if not ex.step():
            rows_b, rows_d, n = rows_b[:k], rows_d[:k], k
            break
        rows_b[k] = obs.last_real_values(idx["body"], body)
        for j, c in enumerate(CORNERS):
            rows_d[k, j] = obs.last_real_values(idx[f"damper_{c}"], [vr[f"damper_{c}"]["f"]])[0]
        if not np.all(np.isfinite(rows_b[k])) or abs(rows_b[k, 0]) > 10.0:
            rows_b, rows_d, n = rows_b[:k + 1], rows_d[:k + 1], k + 1
            break
    t = step * np.arange(1, n + 1)
    return (t, {name: rows_b[:, i] for i, name in enumerate(FULLCAR_OUT)},
            {c: rows_d[:, j] for j, c in enumerate(CORNERS)})


def peaks(x_s, v_s, x_u):
    """The bump peaks in the rig's names."""
    return {"x_max": float(np.max(x_s)), "x_min": float(np.min(x_s)),
            "xd_absmax": float(np.max(np.abs(v_s))), "x1_max": float(np.max(x_u))}
