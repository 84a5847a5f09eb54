"""Runs the SSP package target/ssp/QuarterCar.ssp (QuarterCarBody.fmu + HydraulicDamper.fmu).

Used by tests/python/test_ssp.py and scripts/ssp_step_limits.py:

* :func:`ensure_built` rebuilds the FMUs and the package (``cargo run -p build-fmu --release``)
  when they are missing or older than their sources;
* :func:`variant` unpacks the package into a directory with the damper's (and the body's)
  parameter binding replaced by another ``resources/*.ssv`` (or removed: the FMU's defaults);
* :func:`run_libcosim` runs an unpacked package in libcosim's SSP loader at a fixed step,
  :func:`run_fmpy` runs a package file in fmpy's ``simulate_ssp`` (which does not read the
  .ssd's parameter bindings itself: they are read here with fmpy's ``read_ssv`` and passed as
  its ``parameter_set``);
* :func:`peaks` gives the bump peaks in the names of the rig (x_max, x_min, xd_absmax, x1_max).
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
SOURCES = ("fmi-layer", "fmu-src", "vehicle-fmu", "modelDescription", "build-fmu", "ssp", "presets", "docs/vehicle-fmu.md",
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


def ensure_built() -> pathlib.Path:
    """target/ssp/QuarterCar.ssp, rebuilt when it or the vehicle FMU is older than a source."""
    built = min(SSP.stat().st_mtime if SSP.is_file() else 0.0,
                VEHICLE_FMU.stat().st_mtime if VEHICLE_FMU.is_file() else 0.0)
    if any(_newest(ROOT / s) > built for s in SOURCES):
        subprocess.run(["cargo", "run", "-q", "-p", "build-fmu", "--release"], cwd=ROOT, check=True)
    assert SSP.is_file() and VEHICLE_FMU.is_file()
    return SSP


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


def parameter_set(ssp: pathlib.Path):
    """The package's parameter bindings as one fmpy ParameterSet (names prefixed with the
    component, values converted to Python types: fmpy's set_value would take the text
    'false' for a true Boolean)."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssv

    ps = ParameterSet(name="bindings")
    for comp, source in bindings(ssp).items():
        for p in read_ssv(str(ssp), resource=source).parameters:
            value = {"Real": float, "Integer": int}.get(p.type, lambda s: s.strip().lower() == "true")(p.value)
            q = Parameter(name=f"{comp}.{p.name}")
            q.type, q.value = p.type, value
            ps.parameters.append(q)
    return ps


def run_fmpy(ssp: pathlib.Path, step: float, t_end: float = 3.0):
    """fmpy.ssp.simulate.simulate_ssp of a package file with its parameter bindings."""
    from fmpy.ssp.simulation import simulate_ssp

    return simulate_ssp(str(ssp), stop_time=t_end, step_size=step, parameter_set=parameter_set(ssp))


def peaks(x_s, v_s, x_u):
    """The bump peaks in the rig's names."""
    return {"x_max": float(np.max(x_s)), "x_min": float(np.min(x_s)),
            "xd_absmax": float(np.max(np.abs(v_s))), "x1_max": float(np.max(x_u))}
