"""geargen.planar: the planar distance kernels against independent computations.

The reference values come from dense sampling of the segments (a sampled
minimum is an upper bound of the true distance, and at most half a sample
spacing above it), exact rational arithmetic for orientations, and the
winding number (a sum of angles) for point-in-region tests.
"""
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from geargen import planar

coord = st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord).map(np.array)
N = 2001                        # samples per segment


def _samples(a, b, n=N):
    return a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)


def _dense_point_segment(p, a, b):
    """(sampled min distance, its bound on the error)."""
    d = np.hypot(*(_samples(a, b) - p).T).min()
    return d, np.hypot(*(b - a)) / (2 * (N - 1))


@settings(max_examples=150, deadline=None)
@given(point, point, point)
def test_point_segment_distance_matches_dense_sampling(p, a, b):
    d = planar.point_segment_distance(p, a, b)
    ref, err = _dense_point_segment(p, a, b)
    assert ref - err - 1e-9 <= d <= ref + 1e-9
    # the component kernel gives the same bits (squared)
    sq = planar.point_segment_sq_xy(p[0], p[1], a[0], a[1], b[0], b[1])
    assert math.sqrt(sq) == d


@settings(max_examples=60, deadline=None)
@given(point, point)
def test_zero_length_segment_is_a_point(p, a):
    assert planar.point_segment_distance(p, a, a.copy()) == pytest.approx(np.hypot(*(p - a)), abs=1e-12)
    assert planar.segment_distance(p, p.copy(), a, a.copy()) == pytest.approx(np.hypot(*(p - a)),
                                                                            abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(point, point, point, point)
def test_segment_distance_matches_dense_sampling(p0, p1, q0, q1):
    n = 601
    sp, sq = _samples(p0, p1, n), _samples(q0, q1, n)
    diff = sp[:, None, :] - sq[None, :, :]
    ref = np.sqrt(np.einsum("ijx,ijx->ij", diff, diff)).min()
    err = (np.hypot(*(p1 - p0)) + np.hypot(*(q1 - q0))) / (2 * (n - 1))
    d = planar.segment_distance(p0, p1, q0, q1)
    assert ref - err - 1e-9 <= d <= ref + 1e-9
    assert d == planar.segment_distance(q0, q1, p0, p1)                 # symmetric
    if planar.segments_cross(p0, p1, q0, q1):
        assert d == 0.0 and ref <= err + 1e-9


@settings(max_examples=150, deadline=None)
@given(*[st.integers(-1000, 1000)] * 6)
def test_orientation_sign_is_exact_on_integers(ox, oy, ax, ay, bx, by):
    exact = (Fraction(ax - ox) * (by - oy) - Fraction(ay - oy) * (bx - ox))
    o, a, b = (np.array(v, float) for v in ((ox, oy), (ax, ay), (bx, by)))
    got = planar.orientation(o, a, b)
    assert got == float(exact)
    assert planar.cross2(a - o, b - o) == float(exact)


@settings(max_examples=200, deadline=None)
@given(point, point, point, point)
def test_segment_intersection_matches_exact_rational_solution(a0, a1, b0, b1):
    r, s = a1 - a0, b1 - b0
    hit, ta, tb = planar.segment_intersection(a0, r, b0, s)
    F = [[Fraction(float(v)) for v in q] for q in (a0, a1, b0, b1)]
    rx, ry = F[1][0] - F[0][0], F[1][1] - F[0][1]
    sx, sy = F[3][0] - F[2][0], F[3][1] - F[2][1]
    wx, wy = F[2][0] - F[0][0], F[2][1] - F[0][1]
    den = rx * sy - ry * sx
    assume(abs(den) > Fraction(1, 10 ** 6))            # parallel: no single crossing
    ta_e, tb_e = (wx * sy - wy * sx) / den, (wx * ry - wy * rx) / den
    margin = Fraction(1, 10 ** 9)                      # rounding decides right at an end
    assume(all(abs(t - e) > margin for t in (ta_e, tb_e) for e in (0, 1)))
    assert bool(hit) == (0 <= ta_e <= 1 and 0 <= tb_e <= 1)
    # near-parallel segments give large fractions: their rounding is relative to their size
    assert ta == pytest.approx(float(ta_e), rel=1e-9, abs=1e-9)
    assert tb == pytest.approx(float(tb_e), rel=1e-9, abs=1e-9)
    if hit:
        assert np.hypot(*((a0 + ta * r) - (b0 + tb * s))) <= 1e-9 * 100


def _winding(p, ring):
    """Winding number of the closed ring about p (sum of the turned angles / 2 pi)."""
    v = ring - p
    w = np.roll(v, -1, axis=0)
    ang = np.arctan2(v[:, 0] * w[:, 1] - v[:, 1] * w[:, 0], np.einsum("ij,ij->i", v, w))
    return int(round(ang.sum() / (2 * math.pi)))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(10.0, 40.0), min_size=5, max_size=30), st.floats(2.0, 8.0),
       st.integers(0, 2 ** 31 - 1))
def test_points_inside_matches_winding_number(radii, hole_r, seed):
    n = len(radii)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    outer = np.column_stack([np.array(radii) * np.cos(t), np.array(radii) * np.sin(t)])
    th = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    hole = np.column_stack([hole_r * np.cos(th), hole_r * np.sin(th)])[::-1]     # a hole: CW
    edges = np.concatenate([planar.ring_edges(outer), planar.ring_edges(hole)])
    pts = np.random.default_rng(seed).uniform(-45, 45, (200, 2))
    # points on (or within rounding of) an edge may go either way: leave them out
    dist = planar.point_segment_distance(pts[:, None], edges[None, :, 0], edges[None, :, 1]).min(axis=1)
    pts = pts[dist > 1e-6]
    ref = np.array([(_winding(p, outer) + _winding(p, hole)) % 2 == 1 for p in pts])
    assert np.array_equal(planar.points_inside(pts, edges), ref)
    assert ref.any() and not ref.all()


def _dense_triangle_segment(tri, a, b, n=801):
    """Distance from the filled triangle to the segment by sampling the segment and the edges."""
    s = _samples(a, b, n)
    # barycentric inside test of every sample
    v0, v1 = tri[1] - tri[0], tri[2] - tri[0]
    det = v0[0] * v1[1] - v0[1] * v1[0]
    w = s - tri[0]
    u = (w[:, 0] * v1[1] - w[:, 1] * v1[0]) / det
    v = (v0[0] * w[:, 1] - v0[1] * w[:, 0]) / det
    if np.any((u >= 0) & (v >= 0) & (u + v <= 1)):
        return 0.0, np.hypot(*(b - a)) / (n - 1)
    edge = np.concatenate([_samples(tri[k], tri[(k + 1) % 3], n) for k in range(3)])
    diff = s[:, None, :] - edge[None, :, :]
    d = np.sqrt(np.einsum("ijx,ijx->ij", diff, diff)).min()
    longest = max(np.hypot(*(b - a)), *(np.hypot(*(tri[k] - tri[(k + 1) % 3])) for k in range(3)))
    return d, longest / (n - 1)


@settings(max_examples=60, deadline=None)
@given(point, point, point, point, point)
def test_triangle_segment_distance_matches_dense_sampling(t0, t1, t2, a, b):
    tri = np.stack([t0, t1, t2])
    area = abs(planar.orientation(t0, t1, t2))
    assume(area > 1.0)                                  # not degenerate
    d = planar.triangle_segment_distance(tri, a, b)
    ref, err = _dense_triangle_segment(tri, a, b)
    assert ref - err - 1e-9 <= d <= ref + 1e-9
    # either orientation of the triangle (the same up to rounding: another order of
    # minima), and the component kernel (the same bits)
    assert planar.triangle_segment_distance(tri[::-1].copy(), a, b) == pytest.approx(d, rel=1e-12,
                                                                                    abs=1e-12)
    assert planar.triangle_segment_distance_xy(tri[:, 0], tri[:, 1], a[0], a[1], b[0], b[1]) == d


def test_kernels_broadcast_over_leading_axes():
    rng = np.random.default_rng(7)
    p, a, b = rng.uniform(-10, 10, (3, 4, 5, 2))
    d = planar.point_segment_distance(p, a, b)
    assert d.shape == (4, 5)
    for i in range(4):
        for j in range(5):
            assert d[i, j] == planar.point_segment_distance(p[i, j], a[i, j], b[i, j])
    tri = rng.uniform(-10, 10, (4, 5, 3, 2))
    assert planar.triangle_segment_distance(tri, a, b).shape == (4, 5)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_points_inside_equals_the_every_pair_crossing_count(seed):
    """The crossings counted only where an edge straddles the point's height give the
    answer of the count over every (point, edge) pair, point for point: a ring of 60
    vertices on a 0.5 grid (horizontal edges, points level with vertices and on edges)
    and a hole, points on the same grid and off it."""
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, 60))
    ring = np.round(np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(4, 10, (60, 1)) * 2) / 2
    hole = np.round(np.c_[np.cos(ang[::6]), np.sin(ang[::6])] * 4) / 2
    edges = np.concatenate([planar.ring_edges(ring), planar.ring_edges(hole[::-1])])
    pts = np.concatenate([np.round(rng.uniform(-11, 11, (200, 2)) * 2) / 2,
                          rng.uniform(-11, 11, (200, 2)), ring[:20], 0.5 * (ring[:20] + ring[1:21])])
    a, b = edges[None, :, 0], edges[None, :, 1]
    px, py = pts[:, None, 0], pts[:, None, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[..., 0] + (py - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    ref = (np.count_nonzero(((a[..., 1] > py) != (b[..., 1] > py)) & (px < x), axis=1) % 2) == 1
    got = planar.points_inside(pts, edges)
    assert got.dtype == bool and 0 < got.sum() < len(pts)
    np.testing.assert_array_equal(got, ref)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_batched_vertex_edge_kernel_equals_point_segment(seed):
    rng = np.random.default_rng(seed)
    T, V, E = 3, 5, 4
    p = rng.uniform(-20, 20, (T, V, 2))
    a = rng.uniform(-20, 20, (T, E, 2))
    b = rng.uniform(-20, 20, (T, E, 2))
    b[0, 0] = a[0, 0]                                   # one zero-length edge
    ab = b - a
    got = planar.point_edges_sq(p, a, ab, np.einsum("tei,tei->te", ab, ab))
    ref = planar.point_segment_distance(p[:, :, None], a[:, None], b[:, None]) ** 2
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2 ** 31 - 1), st.integers(1, 3 * planar.LEAST_BLOCK + 7))
def test_blocked_least_vertex_edge_equals_the_whole_batch_least(seed, T):
    """The blocked least is the whole batch's least bit for bit (T over one, two and
    three blocks and a ragged end; one zero-length edge, one row of nan)."""
    rng = np.random.default_rng(seed)
    V, E = 9, 8
    p = rng.uniform(-20, 20, (T, V, 2))
    a = rng.uniform(-20, 20, (T, E, 2))
    ab = rng.uniform(-20, 20, (T, E, 2))
    ab[0, 0] = 0.0
    p[T // 2, 3, 0] = np.nan
    L2 = np.einsum("tei,tei->te", ab, ab)
    got = planar.point_edges_least_sq(p, a, ab, L2)
    ref = planar.point_edges_sq(p, a, ab, L2).min(axis=(1, 2))
    assert got.shape == (T,) and np.isnan(got[T // 2])
    np.testing.assert_array_equal(got, ref)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_polylines_cross_is_any_segment_crossing(seed):
    rng = np.random.default_rng(seed)
    pa, pb = rng.uniform(-10, 10, (2, 2, 4, 2))
    got = planar.polylines_cross(pa, pb)
    for t in range(2):
        ref = any(planar.segments_cross(pa[t, i], pa[t, i + 1], pb[t, j], pb[t, j + 1])
                  for i in range(3) for j in range(3))
        assert got[t] == ref
        if ref:                                         # crossing polylines are 0 apart
            dmin = min(planar.segment_distance(pa[t, i], pa[t, i + 1], pb[t, j], pb[t, j + 1])
                       for i in range(3) for j in range(3))
            assert dmin == 0.0
