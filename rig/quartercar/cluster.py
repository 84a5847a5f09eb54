"""The Dask cluster of the studies: a local one, or one the user started on other hosts.

``with dask_client(n_workers, scheduler) as (client, fmu_arg)`` gives a client and what the tasks
get instead of the client's FMU path:

* no scheduler: a ``LocalCluster`` of ``n_workers`` single-threaded processes on this machine;
  the tasks get the FMU's path (the workers share this file system);
* ``scheduler="tcp://host:8786"``: the cluster of a ``dask scheduler`` and ``dask worker``
  processes started by the user (docs/rig.md, "Studies on a cluster"). What the tasks need travels
  with them, so a worker needs neither this checkout nor the FMU's path:
    - the rig itself, as a zip of the ``quartercar`` package uploaded to the scheduler and every
      worker (``Client.upload_file``; workers that join later get it too);
    - the FMU's bytes, broadcast once to every worker and written there to a file named by its
      SHA-256 under the worker's temporary directory (:func:`local_fmu`), and likewise the road
      CSV files of a vehicle study (the parameter sets and presets travel as values in the tasks);
  the Python packages the rig imports (numpy, scipy, fmpy, ...) must be installed on the workers
  (``pip install -r requirements.txt``): a worker that lacks one, or has another version of one
  than this client, is refused before any task with one line naming the worker and the package.
"""
from __future__ import annotations

import contextlib
import hashlib
import importlib
import os
import pathlib
import tempfile
import zipfile

#: Packages a worker imports for a study, with the version the client has to match.
WORKER_PACKAGES = ("numpy", "scipy", "fmpy")


class ClusterError(RuntimeError):
    """A cluster that cannot run the study: one line saying which worker lacks what."""


def _package_zip(dest_dir: str) -> str:
    """A zip of the quartercar package (its .py files), named by their hash, in dest_dir."""
    pkg = pathlib.Path(__file__).resolve().parent
    files = sorted(p for p in pkg.rglob("*.py") if "__pycache__" not in p.parts)
    h = hashlib.sha256()
    for p in files:
        h.update(str(p.relative_to(pkg)).encode() + b"\0" + p.read_bytes())
    path = os.path.join(dest_dir, f"quartercar-{h.hexdigest()[:16]}.zip")
    if not os.path.exists(path):
        with zipfile.ZipFile(path + ".tmp", "w", zipfile.ZIP_DEFLATED) as z:
            for p in files:
                z.write(p, "quartercar/" + str(p.relative_to(pkg)))
        os.replace(path + ".tmp", path)
    return path


def _worker_facts():
    """Run on every worker: the versions of WORKER_PACKAGES (None where missing) and whether the
    rig imports."""
    facts = {}
    for name in WORKER_PACKAGES:
        try:
            facts[name] = getattr(importlib.import_module(name), "__version__", "?")
        except Exception:  # noqa: BLE001 - a missing or broken package is what is reported
            facts[name] = None
    try:
        import quartercar.sweep  # noqa: F401 - the rig as shipped
        facts["quartercar"] = os.path.dirname(quartercar.sweep.__file__)
    except Exception as e:  # noqa: BLE001
        facts["quartercar"] = None
        facts["quartercar_error"] = f"{type(e).__name__}: {e}"
    return facts


def check_workers(client, scheduler: str):
    """Refuse a cluster without workers, or whose workers lack a package or the rig."""
    facts = client.run(_worker_facts)
    if not facts:
        raise ClusterError(f"--scheduler {scheduler}: the scheduler has no workers (start them with "
                           f"`dask worker {scheduler}`)")
    mine = {n: getattr(importlib.import_module(n), "__version__", "?") for n in WORKER_PACKAGES}
    for worker, f in sorted(facts.items()):
        for name in WORKER_PACKAGES:
            if f.get(name) is None:
                raise ClusterError(f"--scheduler {scheduler}: worker {worker} cannot import the Python package "
                                   f"{name} (install requirements.txt on every worker: {name}=={mine[name]})")
            if f[name] != mine[name]:
                raise ClusterError(f"--scheduler {scheduler}: worker {worker} has {name} {f[name]}, this client "
                                   f"{mine[name]} (install requirements.txt on every worker)")
        if f.get("quartercar") is None:
            raise ClusterError(f"--scheduler {scheduler}: worker {worker} cannot import the shipped rig "
                               f"({f.get('quartercar_error')})")


def file_blob(path: str, data=None):
    """A file to ship with the tasks: ("file-bytes", file name, sha256, bytes or their future)."""
    raw = pathlib.Path(path).read_bytes()
    return ("file-bytes", os.path.basename(path), hashlib.sha256(raw).hexdigest(), raw if data is None else data)


def fmu_blob(client, fmu_path: str):
    """The FMU's bytes broadcast once to every worker (a future in the blob, so that each task
    carries a reference, not the bytes)."""
    kind, name, sha, raw = file_blob(fmu_path)
    [fut] = client.scatter([raw], broadcast=True, hash=False)
    return (kind, name, sha, fut)


def local_fmu(fmu_arg) -> str:
    """On a worker: the path of the FMU a task got (a path as is; shipped bytes as :func:`local_file`)."""
    return fmu_arg if isinstance(fmu_arg, str) else local_file(fmu_arg)


def local_file(blob) -> str:
    """On a worker: a shipped file written once to <temporary directory>/hydraulic-damper-files/
    <sha256>/<name>, checked against its hash; its path."""
    _, name, sha, data = blob
    d = os.path.join(tempfile.gettempdir(), "hydraulic-damper-files", sha)
    path = os.path.join(d, name)
    if not os.path.exists(path):
        if hashlib.sha256(data).hexdigest() != sha:
            raise ClusterError(f"the file {name} arrived corrupted on this worker (SHA-256 mismatch)")
        os.makedirs(d, exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    return path


def _ensure_worker_path():
    """Local worker processes must import this package: put its parent on PYTHONPATH."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    pp = os.environ.get("PYTHONPATH", "")
    if here not in pp.split(os.pathsep):
        os.environ["PYTHONPATH"] = here + (os.pathsep + pp if pp else "")


@contextlib.contextmanager
def dask_client(n_workers: int, scheduler: str | None, fmu_path: str):
    """(client, what the tasks get for the FMU) of a local cluster or of the one at ``scheduler``."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        client = Client(scheduler, timeout=30)
        try:
            with tempfile.TemporaryDirectory() as tmp:
                client.upload_file(_package_zip(tmp))  # on sys.path of the scheduler and workers
            check_workers(client, scheduler)
            yield client, fmu_blob(client, fmu_path)
        finally:
            client.close()
        return
    _ensure_worker_path()
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    try:
        yield client, fmu_path
    finally:
        client.close()
        cluster.close()
