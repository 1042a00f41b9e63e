"""A multi-route study on a Dask distributed cluster (the optional extra ``tcsim[dask]``).

Design: the client, the process that runs ``python -m tcsim.study run STUDY --scheduler ...``,
runs every route's optimization itself, each in a thread of its own, exactly as on one machine,
and sends only the simulations to the cluster: one task per simulation (evaluation batches of
one). Everything a study writes (resolved.yaml, runs/*, evaluations.jsonl, best.json, figures,
report) is written by the client, as each result comes back:

- nothing is lost when a worker dies: a task is one self-contained simulation, which the
  scheduler gives to another worker (Dask retries a task whose worker died, up to its
  ``distributed.scheduler.allowed-failures``); every evaluation finished is already in the
  client's journal, so a worker's death costs the simulation it was running (and a result it
  held that the client had not fetched yet). If the client itself stops, the same command
  continues from its journal, as on one machine.
- no shared file system is needed: a task carries the route, the vehicle and track parameters
  (read from the study's files by the client) and the settings, and returns the
  SimulationResult; for a reference run also the files the simulation wrote (timeseries.csv,
  summary.json, the Exudyn solution file), which the client writes into runs/<label>/. Workers
  need tcsim installed, nothing else.
- it pays against one task per route: Powell asks for one point at a time, so a route has one
  simulation in flight either way and the parallelism (routes side by side) is the same, while
  a route task would need a channel shipping journal records to the client, a resubmission that
  resumes from them, and the reference runs' files brought back all the same. A task costs a
  few milliseconds of scheduling and a few MB of time series against seconds to minutes of
  simulation.

Routes start while fewer are running than the cluster has worker threads (counted again every
few seconds, so workers that join later, e.g. from a SLURM queue, are used). Ctrl-C stops the
study after the simulations under way, as on one machine.
"""

from __future__ import annotations

import re
import signal
import tempfile
import threading
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from contextlib import contextmanager
from pathlib import Path

INSTALL = 'pip install -e ".[dask]"'
POLL = 5.0  # s between looks at the cluster's size while routes run
CONNECT_TIMEOUT = "30s"


def scheduler_address(text: str) -> str:
    """A Dask scheduler address (SCHEME://HOST:PORT) or ``local``; raises ValueError."""
    if text == "local" or re.fullmatch(r"[a-z][a-z0-9+.-]*://[^\s/]+:\d+", text or ""):
        return text
    raise ValueError(f"{text!r} is not a Dask scheduler address: expected tcp://HOST:PORT "
                     "(e.g. tcp://10.0.0.5:8786) or local")


class ClusterError(RuntimeError):
    """No dask.distributed installed, or no scheduler at the address."""


def _distributed():
    try:
        import distributed
    except ImportError:
        raise ClusterError("running on a Dask scheduler needs dask.distributed, the optional "
                           f"extra tcsim[dask]: {INSTALL}") from None
    return distributed


@contextmanager
def connect(address: str, workers: int = 1):
    """A distributed.Client of the scheduler at ``address`` (tcp://HOST:PORT), or of a
    LocalCluster of ``workers`` processes with one thread each for ``local`` (the contact
    code is Python under the GIL: threads would not run side by side)."""
    scheduler_address(address)
    distributed = _distributed()
    if address == "local":
        with _workers_ignore_ctrl_c():
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                               processes=True, dashboard_address=None)
        with cluster, distributed.Client(cluster) as client:
            yield client
        return
    try:
        client = distributed.Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise ClusterError(f"no Dask scheduler answers at {address}: {exc}") from None
    with client:
        yield client


@contextmanager
def _workers_ignore_ctrl_c():
    """Start a LocalCluster's worker processes with SIGINT ignored (inherited by them and the
    workers their nannies restart): Ctrl-C reaches the whole process group, and workers killed
    by it would leave the client waiting for them; the client stops the study instead (after
    the simulations under way, see tcsim.study.processes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _simulate_task(function, route, vehicle, track, speed, settings, keep_files: bool):
    """On a worker: one simulation; (result, {relative path: bytes} of the files it wrote)."""
    if not keep_files:
        return function(route, vehicle, track, speed, settings=settings, out_dir=None), {}
    with tempfile.TemporaryDirectory(prefix="tcsim-") as folder:
        result = function(route, vehicle, track, speed, settings=settings, out_dir=folder)
        files = {p.relative_to(folder).as_posix(): p.read_bytes()
                 for p in Path(folder).rglob("*") if p.is_file()}
    return result, files


class RemoteSimulation:
    """A simulator for tcsim.study.evaluator.Evaluator (the signature of evaluator.simulate)
    that runs each simulation as one task on the cluster of ``client``: ``function``
    (evaluator.simulate, or a stand-in in tests) is what the worker calls."""

    def __init__(self, client, function):
        self.client = client
        self.function = function

    def __call__(self, route, vehicle, track, speed, settings=None, out_dir=None):
        future = self.client.submit(_simulate_task, self.function, route, vehicle, track, speed,
                                    settings, out_dir is not None, pure=False)
        try:
            result, files = future.result()
        finally:
            future.release()
        for name, data in files.items():
            path = Path(out_dir) / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        return result


def worker_threads(client) -> int:
    """Threads of the cluster's workers now (at least 1)."""
    return max(1, sum(client.nthreads().values()))


def run_routes(multi, address: str, run_route, function, workers: int = 1,
               progress=print) -> dict:
    """Run the routes of a multi-route study, each by ``run_route(study, simulator)`` in a
    thread of its own, with their simulations (``function``) on the Dask cluster at
    ``address`` (or ``local``: a LocalCluster of ``workers`` processes); returns {route name:
    what run_route returned}. The first error of a route stops new routes from starting and
    is raised once the running ones are done (a Ctrl-C after their current simulation)."""
    results, error = {}, None
    with connect(address, workers) as client:
        simulator = RemoteSimulation(client, function)
        progress(f"[{multi.name}] {len(multi.studies)} routes on the Dask scheduler "
                 f"{client.scheduler.address} ({worker_threads(client)} worker threads)")
        waiting, running = list(multi.studies), {}
        with ThreadPoolExecutor(max_workers=len(multi.studies)) as pool:
            while running or (waiting and error is None):
                while waiting and error is None and len(running) < worker_threads(client):
                    study = waiting.pop(0)
                    running[pool.submit(run_route, study, simulator)] = study.name
                done, _ = wait(running, timeout=POLL, return_when=FIRST_COMPLETED)
                for future in done:
                    name = running.pop(future)
                    try:
                        results[name] = future.result()
                    except BaseException as exc:  # KeyboardInterrupt from a stopped route too
                        error = error or exc
                        continue
                    progress(f"[{multi.name}] {len(results)}/{len(multi.studies)} routes done")
    if error is not None:
        raise error
    return results
