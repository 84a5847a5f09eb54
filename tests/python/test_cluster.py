"""Studies on a real Dask cluster: a scheduler and two workers started as separate processes (on
loopback), in a working directory that holds neither the FMU nor the rig, with no PYTHONPATH to
the rig: what the tasks need travels with them (quartercar.cluster). A frequency sweep and a
full-car KPI study give bit-identical rows to the serial run; a worker that lacks a Python
package is refused before any task with one line naming it and the package.
"""
import os
import socket
import subprocess
import sys
import time

import pytest

from quartercar import cluster
from quartercar import vehicle_study as VS
from quartercar.figures import quartercar_cases
from quartercar.sweep import sweep

TIMEOUT = 60  # seconds for the scheduler and workers to come up


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _env(extra_path=None):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if extra_path:
        env["PYTHONPATH"] = extra_path
    return env


def _start(args, cwd, env, log):
    return subprocess.Popen([sys.executable, "-m", *args], cwd=cwd, env=env, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL)


def _wait_for_workers(address, n):
    from dask.distributed import Client
    t0 = time.monotonic()
    with Client(address, timeout=TIMEOUT) as c:
        while len(c.scheduler_info(n_workers=-1)["workers"]) < n:
            if time.monotonic() - t0 > TIMEOUT:
                raise TimeoutError(f"{n} workers did not join {address} within {TIMEOUT} s")
            time.sleep(0.2)


@pytest.fixture(scope="module")
def cluster_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("cluster")


def _scheduler_and_workers(where, n_workers, worker_path=None):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(where / f"cluster-{port}.log", "w")
    procs = [_start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port),
                     "--no-dashboard"], where, _env(), log)]
    for i in range(n_workers):
        procs.append(_start(["distributed.cli.dask_worker", address, "--nthreads", "1", "--nworkers", "1",
                             "--no-dashboard", "--local-directory", str(where / f"w{port}-{i}")],
                            where, _env(worker_path), log))
    return address, procs, log


def _stop(procs, log):
    for p in reversed(procs):
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
    log.close()


@pytest.fixture(scope="module")
def scheduler(cluster_dir):
    address, procs, log = _scheduler_and_workers(cluster_dir, 2)
    try:
        _wait_for_workers(address, 2)
        yield address
    finally:
        _stop(procs, log)


def test_the_workers_cannot_import_the_rig_or_see_the_fmu_by_themselves(scheduler, cluster_dir, hd_fmu_path):
    from dask.distributed import Client

    def probe():
        import importlib.util
        return (importlib.util.find_spec("quartercar") is not None, os.getcwd(),
                os.path.exists("HydraulicDamper.fmu"))
    with Client(scheduler, timeout=TIMEOUT) as c:
        facts = c.run(probe)
    assert len(facts) == 2
    for has_rig, cwd, has_fmu in facts.values():
        assert not has_rig and not has_fmu and cwd == str(cluster_dir)


def test_a_sweep_on_the_cluster_equals_the_serial_run(scheduler, hd_fmu_path):
    cases = [c for c in quartercar_cases() if c.name in ("qc_conv_n2", "qc_mod_n2_nu1.0")]
    freqs = [1.0, 4.0, 12.0]
    serial = sweep(cases, freqs, str(hd_fmu_path), n_workers=1, progress=False, report=False)
    remote = sweep(cases, freqs, str(hd_fmu_path), scheduler=scheduler, progress=False, report=False)
    strip = ("wall_s",)
    assert [{k: v for k, v in r.items() if k not in strip} for r in remote] == \
        [{k: v for k, v in r.items() if k not in strip} for r in serial]


def test_a_kpi_study_with_a_road_file_on_the_cluster_equals_the_serial_run(scheduler, hd_fmu_path, tmp_path):
    from quartercar import roads
    csv = tmp_path / "road.csv"
    subprocess.run([sys.executable, "-m", "quartercar", "road", "--road-class", "B", "--length", "60", "--seed", "3",
                    "--out", str(csv)], check=True, capture_output=True,
                   env={**os.environ, "PYTHONPATH": os.path.join(os.path.dirname(roads.__file__), "..")})
    cases = [VS.VehicleCase("conv_n2", (("n", 2), ("relief", False))),
             VS.VehicleCase("mod_n2", (("n", 2), ("relief", True), ("nu", 1.0)))]
    points = [(c, rs, 15.0, 1.0, None, False) for c in cases
              for rs in ({"kind": "iso", "class": "C", "length": 60.0, "seed": 1}, {"kind": "csv", "path": str(csv)})]
    serial = VS.sweep(points, str(hd_fmu_path), n_workers=1, progress=False)
    remote = VS.sweep(points, str(hd_fmu_path), scheduler=scheduler, progress=False)
    strip = ("wall_s",)
    assert len(remote) == 4
    assert [{k: v for k, v in r.items() if k not in strip} for r in remote] == \
        [{k: v for k, v in r.items() if k not in strip} for r in serial]


def test_a_worker_without_a_package_is_refused_with_one_line(tmp_path, hd_fmu_path):
    """A worker whose fmpy cannot be imported (a broken fmpy first on its path) is named, before any task."""
    broken = tmp_path / "broken"
    (broken / "fmpy").mkdir(parents=True)
    (broken / "fmpy" / "__init__.py").write_text("raise ImportError('planted: no fmpy here')\n")
    address, procs, log = _scheduler_and_workers(tmp_path, 1, worker_path=str(broken))
    try:
        _wait_for_workers(address, 1)
        with pytest.raises(cluster.ClusterError, match=r"worker tcp://127\.0\.0\.1:\d+ cannot import the Python "
                                                        r"package fmpy \(install requirements\.txt"):
            sweep([c for c in quartercar_cases() if c.name == "qc_conv_n2"], [1.0], str(hd_fmu_path),
                  scheduler=address, progress=False, report=False)
    finally:
        _stop(procs, log)
