"""Circular-arc fitting of polygon contours (the bulges of DXF LWPOLYLINEs), pure math.

A run of consecutive vertices ``P0 .. Pn`` is replaced by one arc through its
end points only if

- no interior vertex is a *corner* (the polygon turns there by more than
  :data:`geargen.tolerances.ARC_CORNER_ANGLE`), so an arc never rounds a corner;
- every vertex lies within ``tolerance`` of the arc, and so does the whole
  polygon between them: for each chord the largest radial deviation
  ``max(|R - dist(c, chord)|, |R - |P_i - c||)`` is bounded (``|x - c|`` is
  convex along a chord, so this is exact), which bounds the distance from the
  chord to the arc *and* from the arc back to the chord (every ray from the
  centre inside the arc's sweep crosses exactly one chord, angles being
  monotone);
- the arc is not practically straight (its sagitta above the tolerance):
  straight runs stay straight segments (bulge 0).

So the flattened result stays within ``tolerance`` of the input everywhere,
both ways (tested with hypothesis in ``tests/test_arcs.py``).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from geargen import tolerances as tol

#: A point: (x, y) as a pair or a (2,) array.
Point = np.ndarray | Sequence[float]

#: Largest arc sweep of one fitted arc (rad); keeps the centre estimate well posed.
MAX_SWEEP = 1.5 * math.pi


def turn_angles(pts: np.ndarray, closed: bool = True) -> np.ndarray:
    """Absolute turn (rad) of the polygon at each vertex (0 at the ends of an open run)."""
    pts = np.asarray(pts, dtype=float)
    if closed:
        d_in = pts - np.roll(pts, 1, axis=0)
        d_out = np.roll(pts, -1, axis=0) - pts
    else:
        d_in = np.diff(pts, axis=0)[:-1]
        d_out = np.diff(pts, axis=0)[1:]
    cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
    dot = np.einsum("ij,ij->i", d_in, d_out)
    t = np.abs(np.arctan2(cross, dot))
    return t if closed else np.concatenate([[0.0], t, [0.0]])


def circle3(p0: Point, p1: Point, p2: Point) -> tuple[np.ndarray, float] | None:
    """Centre and radius of the circle through three points (None if collinear)."""
    ax, ay = p0
    bx, by = p1
    cx, cy = p2
    d = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    scale = max(abs(ax - bx), abs(ay - by), abs(cx - bx), abs(cy - by), 1e-300)
    if abs(d) <= 1e-14 * scale * scale:
        return None
    a2, b2, c2 = ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy
    ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d
    uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d
    return np.array([ux, uy]), math.hypot(ax - ux, ay - uy)


def _seg_dist(c, a, b):
    """Distance from point ``c`` to each segment a[k]-b[k], shape (K,)."""
    ab = b - a
    L2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", c - a, ab) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    q = a + t[:, None] * ab
    return np.hypot(q[:, 0] - c[0], q[:, 1] - c[1])


def arc_deviation(pts: np.ndarray, centre: np.ndarray, R: float) -> float:
    """Largest distance between the polyline ``pts`` and the circle (c, R), both ways."""
    d_v = np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1])
    d_s = _seg_dist(np.asarray(centre), pts[:-1], pts[1:])
    return float(max(np.max(np.abs(d_v - R)), np.max(np.abs(R - d_s))))


def run_bulge(pts: np.ndarray, tolerance: float, max_radius: float) -> float | None:
    """Bulge of one arc through ``pts[0]`` and ``pts[-1]`` within ``tolerance`` of the
    whole polyline ``pts`` (K >= 3 vertices); 0.0 when the run is straight within
    ``tolerance`` (it stays segments); None when neither fits."""
    n = len(pts)
    if n < 3:
        return None
    # centre: on the bisector of the end points, through the vertex farthest from the chord
    p0, p1 = pts[0], pts[-1]
    ch = p1 - p0
    L = math.hypot(*ch)
    if L == 0.0:
        return None
    off = ((pts[:, 0] - p0[0]) * ch[1] - (pts[:, 1] - p0[1]) * ch[0]) / L
    k = int(np.argmax(np.abs(off[1:-1]))) + 1
    if abs(off[k]) <= tolerance:            # practically straight: stays straight segments
        return 0.0
    c = circle3(p0, pts[k], p1)
    if c is None:
        return None
    centre, R = c
    if R > max_radius:
        return None
    ang = np.unwrap(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
    step = np.diff(ang)
    if not (np.all(step > 0) or np.all(step < 0)) or np.max(np.abs(step)) >= math.pi:
        return None
    sweep = float(ang[-1] - ang[0])
    if abs(sweep) > MAX_SWEEP:
        return None
    if arc_deviation(pts, centre, R) > tolerance:
        return None
    return math.tan(sweep / 4.0)


def _may_start_arc(pts: np.ndarray, tolerance: float, max_radius: float) -> np.ndarray:
    """Per vertex i: False when no arc is tried from it (a vectorised pre-test).

    The circle through p_i, p_i+1, p_i+2 deviates from its two chords by their
    sagittas; when that exceeds the tolerance (by 1 %) and the three points are not
    straight, or its radius exceeds ``max_radius``, the fitter does not try longer
    arcs from p_i either.  This can only leave a few more straight segments (a
    missed arc); it never lets anything out of tolerance, every arc written still
    passes :func:`run_bulge`.
    """
    n = len(pts)
    ok = np.ones(n, bool)
    if n < 3:
        return ok
    a, b, c = pts[:-2], pts[1:-1], pts[2:]
    ab, bc, ca = (np.hypot(*(b - a).T), np.hypot(*(c - b).T), np.hypot(*(a - c).T))
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    off = np.abs(cross) / np.where(ca > 0, ca, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        R = ab * bc * ca / (2.0 * np.abs(cross))
        sag = np.maximum(R - np.sqrt(np.maximum(R * R - (ab / 2) ** 2, 0.0)),
                         R - np.sqrt(np.maximum(R * R - (bc / 2) ** 2, 0.0)))
    straight = off <= tolerance
    miss = ~straight & ((sag > 1.01 * tolerance) | (R > max_radius))
    ok[:-2] = ~miss
    return ok


def fit_arcs(outline: np.ndarray, fit_mask: np.ndarray | None = None,
             tolerance: float = tol.ARC_FIT_TOLERANCE, max_radius: float = 1e4,
             corner_angle: float = tol.ARC_CORNER_ANGLE, closed: bool = True
             ) -> tuple[np.ndarray, np.ndarray]:
    """Reduce a polygon to vertices with bulges (LWPOLYLINE format).

    Parameters
    ----------
    outline : ndarray (M, 2)
        The polygon (mm); closed with the first vertex not repeated, or an open run.
    fit_mask : ndarray (M,) bool, optional
        Vertices that may be interior to an arc (default all); corners never are.
    tolerance : float
        Largest distance (mm) between the input and the fitted contour, both ways.
    corner_angle : float
        A vertex where the polygon turns by more than this (rad) is a corner.

    Returns
    -------
    vertices : ndarray (K, 2)
        A subset of the input vertices, in order (K = M kept ends for an open run).
    bulges : ndarray (K,)
        Bulge of the segment from vertex k to k+1 (0 = straight); for an open
        run the last one is 0.
    """
    pts0 = np.asarray(outline, dtype=float)
    M = len(pts0)
    mask = np.ones(M, bool) if fit_mask is None else np.asarray(fit_mask, bool).copy()
    mask &= turn_angles(pts0, closed) <= corner_angle
    if closed:
        # start at a vertex that cannot be interior (a corner) so no arc wraps the seam
        start = int(np.argmin(mask)) if not mask.all() else 0
        order = np.r_[np.arange(start, M), np.arange(0, start)]
        pts = np.vstack([pts0[order], pts0[order[:1]]])
        mask = np.concatenate([mask[order], mask[order[:1]]])
        end = M
    else:
        order = np.arange(M)
        pts, end = pts0, M - 1
    may3 = _may_start_arc(pts, tolerance, max_radius)
    # the farthest end of a run from each vertex: the next vertex that may not be interior
    blocked = np.nonzero(~mask)[0]
    out_v, out_b = [], []
    i = 0
    while i < end:
        nxt = blocked[np.searchsorted(blocked, i + 1)] if blocked.size and blocked[-1] >= i + 1 \
            else end
        j_max = min(int(nxt), end)
        best_j, best_b = i + 1, 0.0
        if j_max < i + 2 or not may3[i]:          # no arc can start here: one straight segment
            out_v.append(pts[i])
            out_b.append(0.0)
            i += 1
            continue
        # a probe "fits" when an arc or a straight line is within tolerance; the
        # longest run i..j that an arc fits: exponential probes, then bisection
        lo, hi, j = None, None, i + 2
        while j <= j_max:
            b = run_bulge(pts[i:j + 1], tolerance, max_radius)
            if b is None:
                hi = j
                break
            if b != 0.0:
                best_j, best_b = j, b
            lo = j
            if j == j_max:
                break
            j = min(i + 2 * (j - i), j_max)
        if lo is not None and hi is not None:
            while lo + 1 < hi:
                mid = (lo + hi) // 2
                b = run_bulge(pts[i:mid + 1], tolerance, max_radius)
                if b is not None:
                    if b != 0.0:
                        best_j, best_b = mid, b
                    lo = mid
                else:
                    hi = mid
        out_v.append(pts[i])
        out_b.append(best_b)
        i = best_j
    if not closed:
        out_v.append(pts[end])
        out_b.append(0.0)
    return np.array(out_v), np.array(out_b)


def bulge_arc(p0: ArrayLike, p1: ArrayLike, b: float) -> tuple[np.ndarray, float, float]:
    """Centre, radius and included angle (rad, signed, CCW > 0) of a bulge segment."""
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    chord = p1 - p0
    c = float(np.hypot(*chord))
    theta = 4.0 * math.atan(b)
    R = c / (2.0 * math.sin(abs(theta) / 2.0))
    nrm = np.array([-chord[1], chord[0]]) / c
    centre = (p0 + p1) / 2.0 + nrm * (c / 2.0) / math.tan(theta / 2.0)   # left of the chord if CCW
    return centre, R, theta


def flatten(vertices: np.ndarray, bulges: np.ndarray, max_step: float = 0.01,
            closed: bool = True) -> np.ndarray:
    """Points of a bulged polyline, arcs sampled at most ``max_step`` mm apart.

    Closed: the first vertex is not repeated; open: the last vertex ends the run.
    """
    out = []
    K = len(vertices)
    n_seg = K if closed else K - 1
    for k in range(n_seg):
        p0, p1, b = vertices[k], vertices[(k + 1) % K], bulges[k]
        out.append(np.asarray(p0, dtype=float)[None, :])
        if b == 0:
            continue
        centre, R, theta = bulge_arc(p0, p1, b)
        a0 = math.atan2(p0[1] - centre[1], p0[0] - centre[0])
        n = max(int(math.ceil(abs(theta) * R / max_step)), 1)
        t = a0 + theta * np.arange(1, n) / n
        out.append(centre + R * np.stack([np.cos(t), np.sin(t)], axis=-1))
    if not closed:
        out.append(np.asarray(vertices[-1], dtype=float)[None, :])
    return np.concatenate(out)
