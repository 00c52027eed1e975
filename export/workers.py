"""Independent work on both cores: ``fork_map``, ``in_background`` and the build's job count
(``--jobs``).

``fork_map(fn, items)`` returns ``[fn(x) for x in items]``, computed by the process
and ``jobs() - 1`` forked children that take the items one at a time from a shared
queue (the costs of the items differ by a hundred times: a static split would leave a
core idle).  The children inherit everything the caller has built (nothing is pickled
but the items' indices and the results), and the results are put back in the items'
order, so the outcome is the same whatever the job count or which process ran an
item: ``fn`` must depend on its item only (no shared state it updates; return what
the caller should add up).

``in_background(fn, ...)`` runs a task that only writes files (a plot, a GIF) in a
forked child while the build goes on, when a job is free, else at once; the build
waits for them (:func:`finish`) before its manifest hashes the files.

A leaf module (anyone may import it).  Forked children run numpy and pure Python
only: manifold3d's thread pool does not survive a fork, so callers keep its calls in
the parent.  Inside a daemonic process (a Dask worker's) or with one job it runs in
the caller alone.
"""
from __future__ import annotations

import contextlib
import gc
import multiprocessing
import os
import pickle
import queue as queue_module
import traceback

_JOBS = [1]
#: Per :func:`using` block: its background children (process, result pipe, label, start
#: number) and the errors (start number, exception) of those that ended.
_BACKGROUND: list[dict] = [{"running": [], "errors": [], "pending": []}]


def cpu_count() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:                        # not on Linux
        return max(1, os.cpu_count() or 1)


def jobs() -> int:
    """Processes the current build may use (1 outside :func:`using`)."""
    return _JOBS[-1]


@contextlib.contextmanager
def using(n: int | None):
    """Run the block with ``n`` jobs (None: the CPU count)."""
    _JOBS.append(cpu_count() if n is None else max(1, int(n)))
    _BACKGROUND.append({"running": [], "errors": [], "pending": []})
    ok = False
    try:
        yield
        ok = True
    finally:
        try:
            if ok:
                finish()
            else:                                 # an error or an interrupt: stop them
                block = _BACKGROUND[-1]
                for proc in [e[0] for e in block["running"]] + \
                        [p._proc for p in block["pending"] if p._proc is not None]:
                    proc.terminate()
                    proc.join()
        finally:
            _BACKGROUND.pop()
            _JOBS.pop()


def in_background(fn, *args, **kwargs) -> None:
    """Run ``fn(*args, **kwargs)`` (which writes files and returns nothing, e.g. a plot)
    in a forked child while this process goes on, when a job is free (at most
    ``jobs() - 1`` at a time); else here and now.  The same files either way;
    :func:`finish` (or the end of the :func:`using` block) waits for them and raises
    the first error.  Not for manifold3d's calls (see the module's note)."""
    block = _BACKGROUND[-1]
    _reap(block, wait=False)
    if jobs() <= 1 or _busy(block) >= jobs() - 1 or not _can_fork():
        fn(*args, **kwargs)
        return
    ctx = multiprocessing.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_background_child, args=(fn, args, kwargs, send), daemon=True)
    _start(proc)
    send.close()
    block["started"] = block.get("started", 0) + 1
    block["running"].append((proc, receive, getattr(fn, "__name__", "a background task"),
                             block["started"]))


class Pending:
    """The value of a :func:`submit`: :meth:`result` (once), from its child or computed
    at submission."""

    def __init__(self, value=None, proc=None, receive=None, label=""):
        self._value, self._proc, self._receive, self._label = value, proc, receive, label

    def running(self) -> bool:
        return self._proc is not None and self._proc.is_alive()

    def result(self):
        if self._proc is not None:
            block = _BACKGROUND[-1]
            try:
                ok, value = self._receive.recv()
            except EOFError:
                ok, value = False, RuntimeError(f"{self._label}: the process computing it died "
                                                f"(exit code {self._proc.exitcode})")
            self._proc.join()
            self._receive.close()
            if self in block["pending"]:
                block["pending"].remove(self)
            self._proc = self._receive = None
            if not ok:
                raise value
            self._value = value
        return self._value


def submit(fn, *args, **kwargs) -> Pending:
    """``fn(*args, **kwargs)`` computed in a forked child while this process goes on, when
    a job is free (as :func:`in_background`; its value pickled back), else here and now:
    ``.result()`` gives it, the same either way.  Not for manifold3d's calls."""
    block = _BACKGROUND[-1]
    _reap(block, wait=False)
    if jobs() <= 1 or _busy(block) >= jobs() - 1 or not _can_fork():
        return Pending(fn(*args, **kwargs))
    ctx = multiprocessing.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_value_child, args=(fn, args, kwargs, send), daemon=True)
    _start(proc)
    send.close()
    pending = Pending(proc=proc, receive=receive, label=getattr(fn, "__name__", "a task"))
    block["pending"].append(pending)
    return pending


def _busy(block: dict) -> int:
    """Children of the block still working (background tasks, submitted values)."""
    return len(block["running"]) + sum(p.running() for p in block["pending"])


def finish() -> None:
    """Wait for this block's background children; raise the first error (in the order
    they were started)."""
    block = _BACKGROUND[-1]
    _reap(block, wait=True)
    for pending in block["pending"]:              # values nobody asked for: not needed
        pending._proc.terminate()
        pending._proc.join()
    block["pending"] = []
    errors, block["errors"] = sorted(block["errors"], key=lambda e: e[0]), []
    if errors:
        raise errors[0][1]


def _reap(block: dict, wait: bool) -> None:
    """Collect the children that have ended (all of them with ``wait``); keep their errors."""
    still = []
    for proc, receive, label, order in block["running"]:
        if wait or not proc.is_alive():
            try:
                ok, exc = receive.recv()
            except EOFError:
                ok, exc = False, RuntimeError(f"{label}: the background process died "
                                              f"(exit code {proc.exitcode})")
            proc.join()
            receive.close()
            if not ok:
                block["errors"].append((order, exc))
        else:
            still.append((proc, receive, label, order))
    block["running"] = still


def _value_child(fn, args, kwargs, send) -> None:
    try:
        try:
            value = (True, fn(*args, **kwargs))
        except BaseException as exc:              # noqa: BLE001 -- re-raised by the parent
            value = (False, _portable(exc))
        send.send(value)
        send.close()
    finally:
        os._exit(0)


def _background_child(fn, args, kwargs, send) -> None:
    try:
        try:
            fn(*args, **kwargs)
            send.send((True, None))
        except BaseException as exc:              # noqa: BLE001 -- re-raised by the parent
            send.send((False, _portable(exc)))
        send.close()
    finally:
        os._exit(0)


def _start(proc) -> None:
    """Fork ``proc`` with the collector's objects frozen: the child's collections then
    never walk (and so never copy) the pages of the objects it inherited."""
    gc.freeze()
    try:
        proc.start()
    finally:
        gc.unfreeze()


def _can_fork() -> bool:
    return hasattr(os, "fork") and not multiprocessing.current_process().daemon


def fork_map(fn, items, *, after_each=None) -> list:
    """``[fn(x) for x in items]`` on up to :func:`jobs` processes, in the items' order.

    ``after_each(done, total)``: called in this process after each item it finishes
    (progress lines).  An exception in any item is raised here (the first by item order).
    """
    items = list(items)
    n = min(jobs(), len(items))
    if n <= 1 or not _can_fork():
        out = []
        for k, x in enumerate(items):
            out.append(fn(x))
            if after_each is not None:
                after_each(k + 1, len(items))
        return out
    ctx = multiprocessing.get_context("fork")
    queue = ctx.SimpleQueue()
    for k in range(len(items)):
        queue.put(k)
    for _ in range(n):
        queue.put(None)                           # one stop mark per process
    results = ctx.Queue()

    def work(report):
        done = 0
        while (k := queue.get()) is not None:
            try:
                value = (k, True, fn(items[k]))
            except BaseException as exc:          # noqa: BLE001 -- re-raised by the parent
                value = (k, False, _portable(exc))
            report(value)
            done += 1

    children = []
    for _ in range(n - 1):
        p = ctx.Process(target=_child, args=(work, results), daemon=True)
        _start(p)
        children.append(p)
    got = {}
    finished = [0]

    def keep(value):
        got[value[0]] = value
        finished[0] += 1
        if after_each is not None:
            after_each(finished[0], len(items))
    work(keep)
    ended = 0
    while len(got) < len(items) and ended < len(children):
        try:
            value = results.get(timeout=1.0)
        except queue_module.Empty:
            if all(not c.is_alive() for c in children) and results.empty():
                break                             # killed: no end mark will come
            continue
        if value is None:
            ended += 1
        else:
            keep(value)
    for c in children:
        c.join()
    missing = [k for k in range(len(items)) if k not in got]
    if missing:
        raise RuntimeError(f"fork_map: a worker process died before items {missing[:5]}")
    for k in range(len(items)):
        if not got[k][1]:
            raise got[k][2]
    return [got[k][2] for k in range(len(items))]


def _child(work, results) -> None:
    try:
        work(results.put)
    finally:
        results.put(None)
        results.close()
        results.join_thread()                     # the results are in the pipe
        os._exit(0)                               # no atexit handlers, no flushing of
        #                                           the parent's inherited buffers


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it pickles, else a RuntimeError carrying its text and traceback."""
    try:
        pickle.dumps(exc)
        return exc
    except Exception:                             # noqa: BLE001
        return RuntimeError("".join(traceback.format_exception(exc)))
