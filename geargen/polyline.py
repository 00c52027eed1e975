"""Small vectorised polyline tools: adaptive sampling, intersections, loops."""
from __future__ import annotations
from typing import Callable, Iterable

import numpy as np

from geargen.planar import segment_intersection


def adaptive_sample(f: Callable[[np.ndarray, np.ndarray], np.ndarray], lo: np.ndarray,
                    hi: np.ndarray, tol: float, n0: int = 8, max_rounds: int = 40
                    ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Sample a batch of parametric curves so every chord is within ``tol``.

    Parameters
    ----------
    f : callable ``f(b, t) -> (M, 2)``
        Curve ``b`` (int array, shape ``(M,)``) at parameters ``t`` (shape ``(M,)``).
    lo, hi : ndarray, shape (B,)
        Parameter range of each curve (``lo < hi`` or ``lo > hi``; order is kept).
    tol : float
        Chordal tolerance (mm): the curve midpoint of every final interval is
        within ``tol`` of its chord.

    Returns
    -------
    list of (t, xy)
        Per curve: parameters ``(K,)`` in traversal order and points ``(K, 2)``.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    B = lo.size
    u = np.linspace(0.0, 1.0, n0 + 1)
    b = np.repeat(np.arange(B), n0 + 1)
    w = np.tile(u, B)                              # normalised parameter in [0, 1]
    t = lo[b] + (hi - lo)[b] * w
    xy = f(b, t)
    for _ in range(max_rounds):
        order = np.lexsort((w, b))
        b, w, t, xy = b[order], w[order], t[order], xy[order]
        same = b[1:] == b[:-1]
        i = np.nonzero(same)[0]
        wm = 0.5 * (w[i] + w[i + 1])
        tm = lo[b[i]] + (hi - lo)[b[i]] * wm
        pm = f(b[i], tm)
        p0, p1 = xy[i], xy[i + 1]
        d = p1 - p0
        L = np.hypot(d[:, 0], d[:, 1])
        q = pm - p0
        cross = np.abs(d[:, 0] * q[:, 1] - d[:, 1] * q[:, 0])
        dev = np.where(L > 0, cross / np.where(L > 0, L, 1.0), np.hypot(q[:, 0], q[:, 1]))
        split = dev > tol
        if not np.any(split):
            break
        b = np.concatenate([b, b[i][split]])
        w = np.concatenate([w, wm[split]])
        t = np.concatenate([t, tm[split]])
        xy = np.concatenate([xy, pm[split]])
    order = np.lexsort((w, b))
    b, t, xy = b[order], t[order], xy[order]
    cuts = np.searchsorted(b, np.arange(B + 1))
    return [(t[cuts[k]:cuts[k + 1]], xy[cuts[k]:cuts[k + 1]]) for k in range(B)]


def segment_intersections(A: np.ndarray, B: np.ndarray, chunk: int = 256
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """All crossings of polyline ``A`` (n, 2) with polyline ``B`` (m, 2).

    Consecutive segments of ``A`` are tested in chunks against the segments of
    ``B`` whose bounding boxes meet the chunk's box, so long, spatially
    coherent outlines cost about O(n + m) rather than O(n m).

    Returns
    -------
    i, j : int arrays
        Segment indices (``A[i]->A[i+1]``, ``B[j]->B[j+1]``).
    ta, tb : float arrays
        Fractions along those segments, in ``[0, 1]``.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    bmin, bmax = np.minimum(B[:-1], B[1:]), np.maximum(B[:-1], B[1:])
    out: tuple[list[np.ndarray], ...] = ([], [], [], [])
    for start in range(0, max(len(A) - 1, 0), chunk):
        a = A[start:start + chunk + 1]
        amin, amax = np.minimum(a[:-1], a[1:]), np.maximum(a[:-1], a[1:])
        lo, hi = amin.min(axis=0), amax.max(axis=0)
        cand = np.nonzero((bmin[:, 0] <= hi[0]) & (bmax[:, 0] >= lo[0])
                          & (bmin[:, 1] <= hi[1]) & (bmax[:, 1] >= lo[1]))[0]
        if cand.size == 0:
            continue
        ok = ((amin[:, None, 0] <= bmax[None, cand, 0]) & (bmin[None, cand, 0] <= amax[:, None, 0])
              & (amin[:, None, 1] <= bmax[None, cand, 1]) & (bmin[None, cand, 1] <= amax[:, None, 1]))
        ii, jj = np.nonzero(ok)
        if ii.size == 0:
            continue
        jj = cand[jj]
        hit, ta, tb = segment_intersection(a[ii], a[ii + 1] - a[ii], B[jj], B[jj + 1] - B[jj])
        for lst, val in zip(out, (ii[hit] + start, jj[hit], ta[hit], tb[hit])):
            lst.append(val)
    if not out[0]:
        e = np.zeros(0, dtype=int)
        return e, e, np.zeros(0), np.zeros(0)
    i, j, ta, tb = (np.concatenate(v) for v in out)
    return i, j, ta, tb


def remove_loops(xy: np.ndarray, *extra: np.ndarray) -> tuple:
    """Cut the loops out of an open polyline (e.g. the swallowtail of an undercut).

    Wherever segment ``i`` crosses a later, non-adjacent segment ``j``, the
    vertices ``i+1..j`` are replaced by the crossing point.  ``extra`` per-vertex
    arrays are carried along (the crossing takes the values of vertex ``j``).

    Returns
    -------
    xy : ndarray (K, 2), extras..., and the indices of the inserted crossing
    points (a list, one per loop removed).
    """
    inserted: list[int] = []
    extras = list(extra)
    while True:
        i, j, ta, _ = segment_intersections(xy, xy)
        keep = j > i + 1
        i, j, ta = i[keep], j[keep], ta[keep]
        if i.size == 0:
            return (xy, *extras, inserted)
        k = np.argmin(i * (len(xy) + 1) - j)       # earliest start, widest loop
        i0, j0, t0 = i[k], j[k], ta[k]
        p = xy[i0] + t0 * (xy[i0 + 1] - xy[i0])
        xy = np.concatenate([xy[:i0 + 1], p[None], xy[j0 + 1:]])
        extras = [np.concatenate([e[:i0 + 1], e[j0:j0 + 1], e[j0 + 1:]]) for e in extras]
        inserted = [q if q <= i0 else q - (j0 - i0 - 1) for q in inserted if not i0 < q <= j0]
        inserted.append(i0 + 1)


def short_edge_mask(xy: np.ndarray, min_edge: float, fixed: np.ndarray | None = None) -> np.ndarray:
    """Which vertices of the closed ring ``xy`` (K, 2) to keep so that no edge is shorter
    than ``min_edge``: of two vertices closer than that, the one not ``fixed`` (e.g. an
    exact intersection point beside a sample) goes, else the later one.  The outline
    moves by less than ``min_edge``.  Short edges are rare: one pass per round."""
    keep = np.ones(len(xy), bool)
    fixed = np.zeros(len(xy), bool) if fixed is None else np.asarray(fixed, bool)
    while keep.sum() > 3:
        idx = np.nonzero(keep)[0]
        nxt = np.roll(idx, -1)
        short = np.hypot(*(xy[nxt] - xy[idx]).T) < min_edge
        if not short.any():
            break
        k = int(np.argmax(short))                      # one edge per round: chains stay exact
        a, b = idx[k], nxt[k]
        keep[a if fixed[b] and not fixed[a] else b] = False
    return keep


def polygon_area(xy: np.ndarray) -> float:
    """Signed area (positive when CCW) of a closed polygon given without repeat."""
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def region_area(outlines: Iterable[np.ndarray], holes: Iterable[np.ndarray]) -> float:
    """Area of a region: its outlines' areas less its holes' (orientation ignored)."""
    return sum(abs(polygon_area(c)) for c in outlines) - sum(abs(polygon_area(c)) for c in holes)


def is_simple(xy: np.ndarray) -> bool:
    """True when the closed polygon ``xy`` (K, 2) has no self-crossing."""
    closed = np.vstack([xy, xy[:1]])
    i, j, _, _ = segment_intersections(closed, closed)
    n = len(xy)
    adjacent = (j == i) | (j == i + 1) | (i == j + 1) | ((i == 0) & (j == n - 1)) | ((j == 0) & (i == n - 1))
    return not np.any(~adjacent)
