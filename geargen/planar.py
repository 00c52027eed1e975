"""Planar distance kernels: the one home of point/segment/triangle/polygon geometry.

Every kernel is vectorised with numpy and broadcasts over leading axes.  Two
calling conventions, one formula each:

- *stacked*: points are arrays of shape ``(..., 2)`` (x, y in the last axis);
- *component* (``*_xy``): x and y as separate arrays of the same shape.  The
  synthesis's hot path (``linkage.planter``) uses these: reductions over an
  axis of length 2 cost more there than the arithmetic itself.

The stacked kernels are written on the component ones, so both give the same
bits.  Zero-length segments are allowed everywhere (their distance is the
point distance): the projection parameter divides by ``max(|ab|^2, TINY)``,
whose numerator is then exactly 0.

Pure math: no I/O, imports nothing from ``linkage`` or ``export``.
"""
from __future__ import annotations

import numpy as np

#: Floor of a squared segment length in a projection (a zero-length segment projects to t = 0).
TINY = 1e-300
#: A component argument: an array of one coordinate (any shape; broadcast together).
Coord = np.ndarray


# ------------------------------------------------------------------ component kernels
def cross_xy(ox: Coord, oy: Coord, px: Coord, py: Coord, qx: Coord, qy: Coord) -> Coord:
    """Orientation ``(p - o) x (q - o)``: > 0 when o, p, q turn counter-clockwise."""
    return (px - ox) * (qy - oy) - (py - oy) * (qx - ox)


def point_segment_sq_xy(px: Coord, py: Coord, ax: Coord, ay: Coord, bx: Coord, by: Coord
                        ) -> Coord:
    """Squared distance from points p to segments a-b, all arrays broadcast together.

    Component arrays rather than (..., 2) stacks: reductions over an axis of length 2
    cost more than the arithmetic in the synthesis's hot path.  In place on its own
    temporaries where the shapes allow (a fresh array of a grid's size costs more, in
    page faults, than the arithmetic on it); the inputs are never written.
    """
    abx, aby = bx - ax, by - ay
    wx, wy = px - ax, py - ay
    full = np.broadcast_shapes(np.shape(wx), np.shape(abx))
    if not full:                     # scalars: numpy's out= wants arrays; the same arithmetic
        return point_segment_sq_xy(*(np.reshape(v, 1) for v in (px, py, ax, ay, bx, by)))[0]

    def into(a):
        return a if a.shape == full else None
    t = wx * abx
    tmp = wy * aby
    np.add(t, tmp, out=t)
    den = np.multiply(abx, abx, out=tmp)                 # t and tmp have the full shape
    np.add(den, aby * aby, out=den)
    np.maximum(den, TINY, out=den)
    np.divide(t, den, out=t)
    np.clip(t, 0.0, 1.0, out=t)
    wx = np.subtract(wx, np.multiply(t, abx, out=den), out=into(wx))
    wy = np.subtract(wy, np.multiply(t, aby, out=den), out=into(wy))  # p - a computed once
    np.multiply(wx, wx, out=wx)
    np.multiply(wy, wy, out=wy)
    return np.add(wx, wy, out=wx)


def triangle_segment_distance_xy(X: np.ndarray, Y: np.ndarray, ax: Coord, ay: Coord, bx: Coord,
                                 by: Coord) -> np.ndarray:
    """Distance between triangles and segments a-b; 0 where they meet.

    X, Y : (..., 3) vertex coordinates of the triangles (either orientation);
    ax, ay, bx, by : (...) segment ends.  Returns (...).  The distance is the least
    vertex-to-edge distance both ways unless an edge crosses the segment or an end
    of the segment lies inside the triangle (same side of all three edges).
    """
    d2 = point_segment_sq_xy(X[..., 0], Y[..., 0], ax, ay, bx, by)
    touching = np.zeros(d2.shape, dtype=bool)
    inside_a = inside_b = None
    for k in range(3):
        x0, y0, x1, y1 = X[..., k], Y[..., k], X[..., (k + 1) % 3], Y[..., (k + 1) % 3]
        d2 = np.minimum(d2, point_segment_sq_xy(x0, y0, ax, ay, bx, by))
        d2 = np.minimum(d2, point_segment_sq_xy(ax, ay, x0, y0, x1, y1))
        d2 = np.minimum(d2, point_segment_sq_xy(bx, by, x0, y0, x1, y1))
        sa, sb = cross_xy(x0, y0, x1, y1, ax, ay), cross_xy(x0, y0, x1, y1, bx, by)
        touching |= (sa * sb < 0) & (cross_xy(ax, ay, bx, by, x0, y0) *
                                     cross_xy(ax, ay, bx, by, x1, y1) < 0)
        ia, ib = np.sign(sa), np.sign(sb)
        inside_a = ia if inside_a is None else np.where(inside_a == ia, ia, 0)
        inside_b = ib if inside_b is None else np.where(inside_b == ib, ib, 0)
    touching |= (inside_a != 0) | (inside_b != 0)
    return np.where(touching, 0.0, np.sqrt(d2))


# ------------------------------------------------------------------ stacked kernels
def perp(v: np.ndarray) -> np.ndarray:
    """Vectors (..., 2) turned by +90 degrees."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def rotate(v: np.ndarray, angle: float | np.ndarray) -> np.ndarray:
    """Points or vectors (..., 2) turned by ``angle`` (rad) about the origin; ``angle``
    broadcasts against ``v[..., 0]`` (one angle per point, or one for all)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """z component of the cross product of vectors u, v (..., 2) -> (...)."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def orientation(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(a - o) x (b - o)`` for points (..., 2) -> (...); > 0 counter-clockwise."""
    return cross_xy(o[..., 0], o[..., 1], a[..., 0], a[..., 1], b[..., 0], b[..., 1])


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points p to segments a-b, (..., 2) broadcast -> (...)."""
    return np.sqrt(point_segment_sq_xy(p[..., 0], p[..., 1], a[..., 0], a[..., 1],
                                       b[..., 0], b[..., 1]))


def segments_cross(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Do segments p0-p1 and q0-q1 cross properly (each strictly splits the other)? (...) bool."""
    d1, d2 = orientation(p0, p1, q0), orientation(p0, p1, q1)
    d3, d4 = orientation(q0, q1, p0), orientation(q0, q1, p1)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


def segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
                     ) -> np.ndarray:
    """Distance between segments p0-p1 and q0-q1, (..., 2) broadcast -> (...); 0 where they cross."""
    d = np.minimum(np.minimum(point_segment_distance(p0, q0, q1), point_segment_distance(p1, q0, q1)),
                   np.minimum(point_segment_distance(q0, p0, p1), point_segment_distance(q1, p0, p1)))
    return np.where(segments_cross(p0, p1, q0, q1), 0.0, d)


def segment_intersection(a0: np.ndarray, r: np.ndarray, b0: np.ndarray, s: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where segments ``a0 + ta r`` and ``b0 + tb s`` (ta, tb in [0, 1]) meet, (..., 2) -> (...).

    Returns ``(hit, ta, tb)``: ``hit`` where the segments are not parallel and
    meet (ends included); ``ta``, ``tb`` the fractions along each (meaningful
    where ``hit``).
    """
    w = b0 - a0
    den = cross2(r, s)
    good = np.abs(den) > TINY
    den = np.where(good, den, 1.0)
    ta = cross2(w, s) / den
    tb = cross2(w, r) / den
    return good & (ta >= 0) & (ta <= 1) & (tb >= 0) & (tb <= 1), ta, tb


def triangle_segment_distance(tri: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance between triangles (..., 3, 2) and segments a-b (..., 2); 0 where they meet."""
    return triangle_segment_distance_xy(tri[..., 0], tri[..., 1], a[..., 0], a[..., 1],
                                        b[..., 0], b[..., 1])


# ------------------------------------------------------------------ batched and polygon kernels
def point_edges_sq(p: np.ndarray, a: np.ndarray, ab: np.ndarray, L2: np.ndarray) -> np.ndarray:
    """Squared distances from every vertex to every edge of a batch, (T, V, E).

    p : (T, V, 2) points; a, ab : (T, E, 2) edge starts and edge vectors; L2 : (T, E)
    squared edge lengths.  The batched form of :func:`point_segment_sq_xy` with the
    edges precomputed (the interference sweep's inner loop).  On x and y apart and in
    place: an einsum over the axis of length 2 cost twice as much, for the same bits
    (two products summed in the same order).
    """
    abx, aby = ab[:, None, :, 0], ab[:, None, :, 1]
    wx = p[:, :, 0, None] - a[:, None, :, 0]
    wy = p[:, :, 1, None] - a[:, None, :, 1]
    t = wx * abx
    t += wy * aby
    t /= np.maximum(L2, TINY)[:, None, :]
    np.clip(t, 0.0, 1.0, out=t)
    wx -= t * abx
    wy -= t * aby
    wx *= wx
    wy *= wy
    wx += wy
    return wx


#: Rows of :func:`point_edges_least_sq` per pass: the temporaries of a block stay in the cache.
LEAST_BLOCK = 1024


def point_edges_least_sq(p: np.ndarray, a: np.ndarray, ab: np.ndarray,
                         L2: np.ndarray) -> np.ndarray:
    """The least of :func:`point_edges_sq` per batch row, (T,): the same numbers.

    Each element's arithmetic is that of :func:`point_edges_sq` (the same operations in
    the same order; the clip as a maximum then a minimum) and the least is exact, but the
    batch axis is innermost, (V, E, T), so that numpy's loops run along it (over the
    edge axis, of length 8, they were mostly loop overhead), ``LEAST_BLOCK`` rows at a
    time (the temporaries stay in the cache).
    """
    T = p.shape[0]
    if T <= LEAST_BLOCK:
        return _least_block(p, a, ab, L2)
    out = np.empty(T)
    for s in range(0, T, LEAST_BLOCK):
        e = s + LEAST_BLOCK
        out[s:e] = _least_block(p[s:e], a[s:e], ab[s:e], L2[s:e])
    return out


def _least_block(p, a, ab, L2) -> np.ndarray:
    px = np.ascontiguousarray(p[:, :, 0].T)[:, None, :]            # (V, 1, T)
    py = np.ascontiguousarray(p[:, :, 1].T)[:, None, :]
    abx = np.ascontiguousarray(ab[:, :, 0].T)                      # (E, T)
    aby = np.ascontiguousarray(ab[:, :, 1].T)
    wx = px - np.ascontiguousarray(a[:, :, 0].T)                   # (V, E, T)
    wy = py - np.ascontiguousarray(a[:, :, 1].T)
    t = wx * abx
    t += wy * aby
    t /= np.maximum(L2, TINY).T
    np.maximum(t, 0.0, out=t)
    np.minimum(t, 1.0, out=t)
    wx -= t * abx
    wy -= t * aby
    wx *= wx
    wy *= wy
    wx += wy
    return wx.reshape(-1, wx.shape[2]).min(axis=0)


def polylines_cross(pa: np.ndarray, pb: np.ndarray) -> np.ndarray:
    """Does any segment of polyline pa (T, V, 2) cross one of pb (T, W, 2)? (T,) bool."""
    return np.asarray(segments_cross(pa[:, :-1, None], pa[:, 1:, None],     # (an array: a no-op)
                                     pb[:, None, :-1], pb[:, None, 1:]).any(axis=(1, 2)))


def points_inside(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Crossing-number test of points (K, 2) against a region bounded by edges (S, 2, 2) -> (K,).

    The region is the even-odd union of its closed rings (edges in any order and
    orientation: holes are edges too).  Points exactly on an edge may go either way.
    """
    a, b = edges[:, 0], edges[:, 1]
    # the crossing's x only for the (point, edge) pairs that straddle the point's height
    # (a few edges of each ring): the same arithmetic per pair as over every pair
    k, s = np.nonzero((a[None, :, 1] > points[:, None, 1]) != (b[None, :, 1] > points[:, None, 1]))
    a, b = a[s], b[s]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[:, 0] + (points[k, 1] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (np.bincount(k[points[k, 0] < x], minlength=len(points)) % 2) == 1


def ring_edges(ring: np.ndarray) -> np.ndarray:
    """Edges (n, 2, 2) of a closed ring (n, 2) given without its first vertex repeated."""
    return np.stack([ring, np.roll(ring, -1, axis=0)], axis=1)


def convex_signed_distance(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Signed distance between convex polygons P (..., n, 2) and Q (..., m, 2), broadcast.

    Disjoint: the smallest distance between their boundaries (a vertex of one to an
    edge of the other, both ways).  Overlapping: minus the penetration depth, the
    shortest translation that separates them (separating-axis theorem: the smallest
    overlap of their projections on the edge normals of both).
    """
    P, Q = np.broadcast_arrays(np.asarray(P, float)[..., :, None, :],
                               np.asarray(Q, float)[..., None, :, :])
    P, Q = P[..., :, 0, :], Q[..., 0, :, :]                 # (..., n, 2), (..., m, 2)
    Pn, Qn = np.roll(P, -1, axis=-2), np.roll(Q, -1, axis=-2)
    d_pq = point_segment_distance(P[..., :, None, :], Q[..., None, :, :], Qn[..., None, :, :])
    d_qp = point_segment_distance(Q[..., :, None, :], P[..., None, :, :], Pn[..., None, :, :])
    gap = np.minimum(d_pq.min(axis=(-2, -1)), d_qp.min(axis=(-2, -1)))
    axes = perp(np.concatenate([Pn - P, Qn - Q], axis=-2))          # (..., n + m, 2)
    axes = axes / np.maximum(np.linalg.norm(axes, axis=-1, keepdims=True), 1e-300)
    p = np.einsum("...vk,...ak->...av", P, axes)
    q = np.einsum("...vk,...ak->...av", Q, axes)
    overlap = np.minimum(p.max(-1), q.max(-1)) - np.maximum(p.min(-1), q.min(-1))
    depth = overlap.min(axis=-1)
    return np.where(depth > 0.0, -depth, gap)
