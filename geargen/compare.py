"""How far apart two plane boundaries are: a certified Hausdorff distance (pure math).

Boundaries are sets of closed rings (polygons, first vertex not repeated).  The
directed distance from boundary A to boundary B, ``max_{a in A} min_{b in B} |a - b|``,
is bounded from above segment by segment: the distance to a fixed segment of B is
convex along a segment of A, so if both ends of an A segment lie within ``d`` of
one B segment, all of it does.  A segments not covered within the wanted
resolution are halved and tried again.  The result is an upper bound that is
within ``resolution`` of the true value (or the true value, when it is larger),
so a pass is never a false pass.
"""
from __future__ import annotations
from typing import Sequence

import numpy as np
from scipy.spatial import cKDTree

from geargen.planar import point_segment_distance


def _segments(rings) -> np.ndarray:
    segs = [np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in rings if len(r) >= 2]
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))


def _split(segs: np.ndarray, max_len: float) -> np.ndarray:
    """Cut segments into equal pieces no longer than ``max_len`` (same geometry)."""
    L = np.hypot(*(segs[:, 1] - segs[:, 0]).T)
    n = np.maximum(np.ceil(L / max_len).astype(int), 1)
    rep = np.repeat(np.arange(len(segs)), n)
    k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    t0 = (k / n[rep])[:, None]
    t1 = ((k + 1) / n[rep])[:, None]
    a, d = segs[rep, 0], segs[rep, 1] - segs[rep, 0]
    return np.stack([a + t0 * d, a + t1 * d], axis=1)


def _cover(a0, a1, B, tree, owner, k):
    """Per A segment: (bound on its largest distance to B, its ends' distances)."""
    kk = min(k, len(owner))
    i0 = owner[tree.query(a0, kk)[1].reshape(len(a0), -1)]
    i1 = owner[tree.query(a1, kk)[1].reshape(len(a1), -1)]
    cand = np.concatenate([i0, i1], axis=1)                          # (N, 2k) B segments
    d0 = point_segment_distance(a0[:, None, :], B[cand, 0], B[cand, 1])
    d1 = point_segment_distance(a1[:, None, :], B[cand, 0], B[cand, 1])
    # distance to one segment is convex along a segment: both ends within d of
    # the same B segment put the whole A segment within d of B
    bound = np.min(np.maximum(d0, d1), axis=1)
    ends = np.maximum(d0.min(axis=1), d1.min(axis=1))
    return bound, ends


def directed_distance(rings_a: Sequence[np.ndarray], rings_b: Sequence[np.ndarray], resolution: float = 1e-4, k: int = 8,
                      max_depth: int = 48) -> float:
    """Upper bound of ``max_{a in A} dist(a, B)`` (mm), within ``resolution`` of it."""
    return directed_segment_distance(_segments(rings_a), _segments(rings_b), resolution, k,
                                     max_depth)


def directed_segment_distance(A: np.ndarray, B: np.ndarray, resolution: float = 1e-4,
                              k: int = 8, max_depth: int = 48) -> float:
    """As :func:`directed_distance` for segment sets ``(N, 2, 2)`` (any order)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if len(A) == 0 or len(B) == 0:
        return float("inf")
    # candidate B segments are found through points along them (every <= 0.5 mm)
    pieces = _split(B, 0.5)
    L = np.hypot(*(B[:, 1] - B[:, 0]).T)
    owner = np.repeat(np.arange(len(B)), np.maximum(np.ceil(L / 0.5).astype(int), 1))
    tree = cKDTree(0.5 * (pieces[:, 0] + pieces[:, 1]))
    attained, upper = 0.0, 0.0      # largest end distance seen; largest settled bound
    a0, a1 = A[:, 0], A[:, 1]
    for _ in range(max_depth):
        bound, ends = _cover(a0, a1, B, tree, owner, k)
        attained = max(attained, float(ends.max()))
        open_ = bound > attained + resolution
        if np.any(~open_):
            upper = max(upper, float(bound[~open_].max()))
        if not np.any(open_):
            return max(attained, upper)
        a0, a1 = a0[open_], a1[open_]
        m = 0.5 * (a0 + a1)
        a0, a1 = np.concatenate([a0, m]), np.concatenate([m, a1])
    bound, _ = _cover(a0, a1, B, tree, owner, k)
    return float(max(attained, upper, bound.max()))


def boundary_distance(rings_a: Sequence[np.ndarray], rings_b: Sequence[np.ndarray], resolution: float = 1e-4) -> float:
    """Hausdorff distance between two boundaries (both ways), upper bound to ``resolution``."""
    return segment_set_distance(_segments(rings_a), _segments(rings_b), resolution)


def segment_set_distance(A: np.ndarray, B: np.ndarray, resolution: float = 1e-4) -> float:
    """Hausdorff distance between two segment sets (both ways), upper bound to ``resolution``."""
    return max(directed_segment_distance(A, B, resolution),
               directed_segment_distance(B, A, resolution))
