"""Independent work on both cores: ``fork_map`` and the build's job count (``--jobs``).

``fork_map(fn, items)`` returns ``[fn(x) for x in items]``, computed by the process
and ``jobs() - 1`` forked children that take the items one at a time from a shared
queue (the costs of the items differ by a hundred times: a static split would leave a
core idle).  The children inherit everything the caller has built (nothing is pickled
but the items' indices and the results), and the results are put back in the items'
order, so the outcome is the same whatever the job count or which process ran an
item: ``fn`` must depend on its item only (no shared state it updates; return what
the caller should add up).

A leaf module (anyone may import it).  Forked children run numpy and pure Python
only: manifold3d's thread pool does not survive a fork, so callers keep its calls in
the parent.  Inside a daemonic process (a Dask worker's) or with one job it runs in
the caller alone.
"""
from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import queue as queue_module
import traceback

_JOBS = [1]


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
    try:
        yield
    finally:
        _JOBS.pop()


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
        p.start()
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
