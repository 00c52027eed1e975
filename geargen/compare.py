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

from geargen.planar import point_segment_sq_xy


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


class _Near:
    """The B side of a directed distance: its segments by component and a tree of points
    along them (every <= 0.5 mm) that finds each point's candidate B segments."""

    def __init__(self, B: np.ndarray, k: int):
        pieces = _split(B, 0.5)
        L = np.hypot(*(B[:, 1] - B[:, 0]).T)
        self.owner = np.repeat(np.arange(len(B)), np.maximum(np.ceil(L / 0.5).astype(int), 1))
        self.tree = cKDTree(0.5 * (pieces[:, 0] + pieces[:, 1]))
        self.k = min(k, len(self.owner))
        self.b = [np.ascontiguousarray(B[:, e, c]) for e in (0, 1) for c in (0, 1)]

    def candidates(self, pts: np.ndarray) -> np.ndarray:
        """(N, k) B segments near each point (the owners of its k nearest pieces)."""
        return self.owner[self.tree.query(pts, self.k)[1].reshape(len(pts), -1)]

    def dist(self, pts: np.ndarray, cand: np.ndarray) -> np.ndarray:
        """(N, k) distances from each point to its row of candidate segments."""
        bx0, by0, bx1, by1 = (c[cand] for c in self.b)
        return np.sqrt(point_segment_sq_xy(pts[:, 0, None], pts[:, 1, None], bx0, by0, bx1, by1))


def _cover(near: _Near, a0, a1, i0, i1, e00, e11):
    """Per A segment: (bound on its largest distance to B, its ends' distances).

    ``i0``/``i1``: each end's candidate B segments; ``e00``/``e11``: each end's distances
    to its own candidates (kept from the level that found them).  Each end is measured
    against both ends' candidates."""
    e01, e10 = near.dist(a0, i1), near.dist(a1, i0)
    # distance to one segment is convex along a segment: both ends within d of
    # the same B segment put the whole A segment within d of B
    bound = np.minimum(np.maximum(e00, e10).min(axis=1), np.maximum(e01, e11).min(axis=1))
    ends = np.maximum(np.minimum(e00.min(axis=1), e01.min(axis=1)),
                      np.minimum(e10.min(axis=1), e11.min(axis=1)))
    return bound, ends


def _first_level(near: _Near, a0, a1):
    """Candidates and own distances of both ends of every A segment; an end that is the
    next segment's start (the segments of a ring) is looked up once."""
    i0 = near.candidates(a0)
    e00 = near.dist(a0, i0)
    same = np.zeros(len(a0), bool)
    same[:-1] = np.all(a1[:-1] == a0[1:], axis=1)
    i1 = np.empty_like(i0)
    e11 = np.empty_like(e00)
    i1[same], e11[same] = i0[1:][same[:-1]], e00[1:][same[:-1]]
    rest = ~same
    if np.any(rest):
        i1[rest] = near.candidates(a1[rest])
        e11[rest] = near.dist(a1[rest], i1[rest])
    return i0, i1, e00, e11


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
    near = _Near(B, k)
    attained, upper = 0.0, 0.0      # largest end distance seen; largest settled bound
    a0, a1 = A[:, 0], A[:, 1]
    i0, i1, e00, e11 = _first_level(near, a0, a1)
    for _ in range(max_depth):
        bound, ends = _cover(near, a0, a1, i0, i1, e00, e11)
        attained = max(attained, float(ends.max()))
        open_ = bound > attained + resolution
        if np.any(~open_):
            upper = max(upper, float(bound[~open_].max()))
        if not np.any(open_):
            return max(attained, upper)
        a0, a1, i0, i1 = a0[open_], a1[open_], i0[open_], i1[open_]
        e00, e11 = e00[open_], e11[open_]
        m = 0.5 * (a0 + a1)        # halves: only the midpoints are new ends
        im = near.candidates(m)
        emm = near.dist(m, im)
        a0, a1 = np.concatenate([a0, m]), np.concatenate([m, a1])
        i0, i1 = np.concatenate([i0, im]), np.concatenate([im, i1])
        e00, e11 = np.concatenate([e00, emm]), np.concatenate([emm, e11])
    bound, _ = _cover(near, a0, a1, i0, i1, e00, e11)
    return float(max(attained, upper, bound.max()))


def boundary_distance(rings_a: Sequence[np.ndarray], rings_b: Sequence[np.ndarray], resolution: float = 1e-4) -> float:
    """Hausdorff distance between two boundaries (both ways), upper bound to ``resolution``."""
    return segment_set_distance(_segments(rings_a), _segments(rings_b), resolution)


def segment_set_distance(A: np.ndarray, B: np.ndarray, resolution: float = 1e-4) -> float:
    """Hausdorff distance between two segment sets (both ways), upper bound to ``resolution``."""
    return max(directed_segment_distance(A, B, resolution),
               directed_segment_distance(B, A, resolution))
