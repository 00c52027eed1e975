"""The sweep's Dask face: the ``--scheduler``/``--workers`` checks, the client (an existing
scheduler or a LocalCluster of worker processes) and running the cases on it.

Dask is imported here only inside functions: a sweep file's error is reported (exit 2)
before ``distributed`` loads, and without Dask the message says how to install it.
"""
from __future__ import annotations

import logging
import math
import os
import time
from pathlib import Path

from export.errors import EnvironmentProblem
from export.sweep.case import failed_row, remove_leftovers, run_case
from export.sweep.spec import SweepSpec
from geargen.errors import ConfigError

INSTALL_HINT = ('geargen sweep needs Dask: pip install "dask[distributed]" '
                '(or pip install -e ".[sweep]")')
#: Seconds a --scheduler address has to answer before the sweep gives up (exit 3): a
#: scheduler answers a connection in milliseconds; with start-up the command ends in 10 s.
SCHEDULER_TIMEOUT = 5
#: Address schemes Dask's comm layer speaks.
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")


def check_scheduler(address: str | None) -> None:
    """``--scheduler``: a Dask address ``SCHEME://HOST:PORT`` (exit 2 otherwise)."""
    if address is None:
        return
    from urllib.parse import urlsplit
    allowed = "a Dask scheduler address such as tcp://HOST:8786"
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError:
        raise ConfigError("--scheduler", address, allowed) from None
    if parts.scheme not in SCHEDULER_SCHEMES or not parts.hostname or (
            parts.scheme != "inproc" and port is None):
        raise ConfigError("--scheduler", address, allowed)


def check_workers(workers: int | None) -> None:
    """``--workers``: a local cluster of 1 to 1024 processes."""
    if workers is not None and not 1 <= workers <= 1024:
        raise ConfigError("--workers", workers, "an integer in [1, 1024]")


def dask_missing() -> str | None:
    """None when Dask's ``distributed`` imports, else how to install it."""
    try:
        import distributed  # noqa: F401  (optional: the sweep alone needs Dask)
    except ImportError:
        return INSTALL_HINT
    return None


def _client(workers: int | None, scheduler: str | None):
    """A Dask client: on ``scheduler``, or on a LocalCluster of worker processes."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise ModuleNotFoundError(INSTALL_HINT) from exc
    for name in ("distributed", "distributed.nanny", "distributed.scheduler", "distributed.worker"):
        logging.getLogger(name).setLevel(logging.ERROR)
    if scheduler:
        _reachable(scheduler)
        try:
            return Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT}s"), None
        except Exception as exc:    # refused, timed out, or something else answered: a web
            # server's reply read as a Dask frame length is a MemoryError of exabytes
            raise EnvironmentProblem(scheduler, f"no Dask scheduler answers there within "
                                     f"{SCHEDULER_TIMEOUT} s ({type(exc).__name__})") from None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _reachable(scheduler: str) -> None:
    """A TCP address takes a connection, else exit 3 at once: Dask retries a refused
    connection until its timeout (a scheduler may be starting), 10 s with start-up."""
    import socket
    from urllib.parse import urlsplit
    parts = urlsplit(scheduler)
    if parts.scheme not in ("tcp", "tls", "ws", "wss"):
        return
    try:
        socket.create_connection((parts.hostname, parts.port), timeout=SCHEDULER_TIMEOUT).close()
    except OSError as exc:
        raise EnvironmentProblem(scheduler, f"no Dask scheduler answers there within "
                                 f"{SCHEDULER_TIMEOUT} s ({exc.strerror or type(exc).__name__})"
                                 ) from None


def _worker_path():
    """Make spawned worker processes import this very geargen (not another install)."""
    root = str(Path(__file__).resolve().parents[2])      # export/sweep/cluster.py -> the root
    old = os.environ.get("PYTHONPATH")
    parts = [p for p in (old or "").split(os.pathsep) if p]
    if root not in parts:
        os.environ["PYTHONPATH"] = os.pathsep.join([root] + parts)
    return old


def _format_eta(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    return f"{seconds // 60} min {seconds % 60:02d} s" if seconds >= 60 else f"{seconds} s"


def run_on_dask(todo, spec: SweepSpec, cases_dir: Path, rows: dict, seconds: dict, n_reused: int,
                workers, scheduler, say) -> list[str]:
    """Run the cases ``todo`` on Dask, filling ``rows`` and ``seconds``; the names run."""
    total = len(spec.cases)
    ran = []
    old_path = _worker_path()
    client, cluster = _client(workers, scheduler)   # ModuleNotFoundError with the hint: no Dask
    try:
        from distributed import as_completed        # optional: the sweep alone needs Dask
        futures = {client.submit(run_case, c, spec.run, str(cases_dir.resolve()),
                                 key=f"geargen-case-{c.input_hash}", pure=False,
                                 retries=2): c for c in todo}
        start, done = time.perf_counter(), 0
        for fut in as_completed(futures):
            c = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:      # the task itself died (e.g. killed too often)
                row = {**failed_row(c, exc), "seconds": float("nan")}
            seconds[c.index] = row.pop("seconds")
            rows[c.index] = row
            ran.append(c.name)
            done += 1
            elapsed = time.perf_counter() - start
            eta = elapsed / done * (len(todo) - done)
            say(f"{done + n_reused}/{total} cases done (case {c.index}: {row['status']}"
                + (f", {row['error']}" if row.get("error") else "") +
                f"); ETA {_format_eta(eta)}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        if old_path is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old_path
        remove_leftovers(cases_dir)                   # no half-written case is left
    return ran
