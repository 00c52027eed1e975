"""Keep freed heap memory for reuse while the synthesis runs (glibc only; else a no-op).

Why: every generation evaluates the population on (pop, 180) grids, a few dozen
arrays of about 0.6 MB each.  glibc hands such blocks back to the kernel when they
are freed (its trim threshold is a few MB), so the next generation takes every page
again as a fresh, zeroed page fault: a quarter of the evaluation's time on a 400
population (``bench/synth.py``).  Raising the mmap and trim thresholds keeps up to
:data:`KEEP_BYTES` of freed memory in the process for the next generation.  It does
not change any number, only where the memory comes from; the process keeps that
much more resident memory at most.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import platform

#: Freed memory kept for reuse (bytes); blocks up to this size come from the heap.
KEEP_BYTES = 32 * 1024 * 1024
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3          # glibc's <malloc.h>
_done: list[bool] = []


def keep_freed_memory() -> bool:
    """Raise glibc's trim and mmap thresholds to :data:`KEEP_BYTES`, once per process.

    Returns whether the allocator took the setting (False off glibc).  Process-wide
    and not undone: once set, glibc no longer adapts these thresholds itself, and
    the fixed ones are the faster for numpy's temporaries for the rest of the run.
    """
    if _done:
        return _done[0]
    ok = False
    if platform.libc_ver()[0] == "glibc":
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
            ok = bool(libc.mallopt(_M_MMAP_THRESHOLD, KEEP_BYTES)) and \
                bool(libc.mallopt(_M_TRIM_THRESHOLD, KEEP_BYTES))
        except (OSError, AttributeError):
            ok = False
    _done.append(ok)
    return ok
