"""The arc fitter (geargen.arcs): within tolerance both ways, never across a corner.

The distances here are computed independently of the fitter's own bound: the
fitted contour is sampled densely (arcs by angle) and measured against the
input polygon's segments by brute force, and the input's segments are sampled
and measured against the fitted arcs/segments exactly (point-to-arc distance).
"""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from geargen import tolerances as tol
from geargen.arcs import bulge_arc, fit_arcs, flatten, turn_angles

TOL = tol.ARC_FIT_TOLERANCE


def _point_seg(p, a, b):
    """(N,) distances from points p (N, 2) to the nearest of segments a-b (S, 2)."""
    ab = b - a
    L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    best = np.full(len(p), np.inf)
    for k in range(0, len(p), 512):
        q = p[k:k + 512, None, :]
        t = np.clip(np.einsum("nsj,sj->ns", q - a[None], ab) / L2, 0, 1)
        proj = a[None] + t[..., None] * ab[None]
        best[k:k + 512] = np.min(np.hypot(*(q - proj).transpose(2, 0, 1)), axis=1)
    return best


def _point_arc(p, c, R, a0, theta):
    """Exact distances from points to one arc (centre c, radius R, from a0 sweeping theta)."""
    ang = np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0])
    rel = np.mod((ang - a0) * np.sign(theta), 2 * math.pi)
    inside = rel <= abs(theta)
    d_in = np.abs(np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) - R)
    e0 = c + R * np.array([math.cos(a0), math.sin(a0)])
    e1 = c + R * np.array([math.cos(a0 + theta), math.sin(a0 + theta)])
    d_end = np.minimum(np.hypot(*(p - e0).T), np.hypot(*(p - e1).T))
    return np.where(inside, d_in, d_end)


def hausdorff_fit(poly, v, b, closed=True):
    """(input -> fit, fit -> input) largest distances."""
    K = len(v)
    nseg = K if closed else K - 1
    ring = np.vstack([poly, poly[:1]]) if closed else poly
    a_in, b_in = ring[:-1], ring[1:]
    # fit -> input: dense samples of every fitted piece
    fit_pts = flatten(v, b, max_step=1e9, closed=closed)
    extra = []
    for k in range(nseg):
        if b[k] != 0:
            c, R, th = bulge_arc(v[k], v[(k + 1) % K], b[k])
            a0 = math.atan2(v[k][1] - c[1], v[k][0] - c[0])
            t = a0 + th * np.linspace(0, 1, 257)
            extra.append(c + R * np.stack([np.cos(t), np.sin(t)], -1))
    fit_pts = np.vstack([fit_pts] + extra)
    d_fit = _point_seg(fit_pts, a_in, b_in).max()
    # input -> fit: samples of the input's segments against the exact fitted pieces
    s = np.linspace(0, 1, 33)
    in_pts = (a_in[:, None, :] + s[None, :, None] * (b_in - a_in)[:, None, :]).reshape(-1, 2)
    best = np.full(len(in_pts), np.inf)
    for k in range(nseg):
        p0, p1 = v[k], v[(k + 1) % K]
        if b[k] == 0:
            d = _point_seg(in_pts, p0[None], p1[None])
        else:
            c, R, th = bulge_arc(p0, p1, b[k])
            d = _point_arc(in_pts, c, R, math.atan2(p0[1] - c[1], p0[0] - c[0]), th)
        best = np.minimum(best, d)
    return float(best.max()), float(d_fit)


def _check(poly, closed=True, mask=None):
    v, b = fit_arcs(poly, mask, closed=closed)
    d1, d2 = hausdorff_fit(poly, v, b, closed)
    assert d1 <= TOL * (1 + 1e-6) + 1e-9 and d2 <= TOL * (1 + 1e-6) + 1e-9, (d1, d2)
    # no arc spans a corner: every corner of the input is a vertex of the output
    corners = poly[turn_angles(poly, closed) > tol.ARC_CORNER_ANGLE]
    for q in corners:
        assert np.min(np.hypot(*(v - q).T)) == 0.0
    return v, b


def _arc_pts(c, R, a0, sweep, n):
    t = a0 + sweep * np.arange(n) / max(n - 1, 1)
    return np.asarray(c) + R * np.stack([np.cos(t), np.sin(t)], -1)


def _rot(pts, ang, shift):
    c, s = math.cos(ang), math.sin(ang)
    return pts @ np.array([[c, s], [-s, c]]) + np.asarray(shift)


coord = st.floats(-500, 500)
angle = st.floats(0, 2 * math.pi)
size = st.floats(0.5, 600)


@settings(max_examples=60, deadline=None)
@given(w=size, h=size, ang=angle, x=coord, y=coord)
def test_rectangles_stay_straight(w, h, ang, x, y):
    poly = _rot(np.array([[0, 0], [w, 0], [w, h], [0, h]], float), ang, (x, y))
    v, b = _check(poly)
    assert len(v) == 4 and np.all(b == 0)          # the "half-disc rail" cannot happen


@settings(max_examples=60, deadline=None)
@given(L=st.floats(1, 500), r=st.floats(0.5, 100), n=st.integers(3, 200), ang=angle,
       x=coord, y=coord)
def test_stadiums_and_slots(L, r, n, ang, x, y):
    right = _arc_pts((L, 0), r, -math.pi / 2, math.pi, n)
    left = _arc_pts((0, 0), r, math.pi / 2, math.pi, n)
    poly = _rot(np.vstack([right, left]), ang, (x, y))
    v, b = _check(poly)
    # the two straight sides stay single straight segments (their ends are corners or
    # arc ends, so they are output vertices)
    for a_end, b_start in ((n - 1, n), (2 * n - 1, 0)):
        k = int(np.nonzero(np.all(v == poly[a_end], axis=1))[0][0])
        assert b[k] == 0 and np.array_equal(v[(k + 1) % len(v)], poly[b_start])


@settings(max_examples=60, deadline=None)
@given(R=st.floats(0.5, 5000), sweep=st.floats(0.05, 1.4 * math.pi), n=st.integers(3, 400),
       a0=angle, ccw=st.booleans(), x=coord, y=coord)
def test_arcs_of_any_radius(R, sweep, n, a0, ccw, x, y):
    pts = _arc_pts((x, y), R, a0, sweep if ccw else -sweep, n)
    v, b = _check(pts, closed=False)
    # when the chords are within a fifth of the tolerance of the arc, one arc is found
    sag = R * (1 - math.cos(sweep / (n - 1) / 2))
    if sag < TOL / 5 and R < 1e4 and R * (1 - math.cos(sweep / 2)) > TOL and sweep < 1.5 * math.pi:
        assert len(v) == 2 and b[0] != 0
        assert abs(4 * math.atan(b[0]) - (sweep if ccw else -sweep)) < 1e-6


@settings(max_examples=60, deadline=None)
@given(L1=st.floats(10, 300), L2=st.floats(10, 300), R=st.floats(0.5, 500),
       sweep=st.floats(0.1, math.pi), n=st.integers(3, 300), ang=angle)
def test_tangent_line_arc_line(L1, L2, R, sweep, n, ang):
    arc = _arc_pts((0, R), R, -math.pi / 2, sweep, n)            # tangent to +x at the origin
    end = arc[-1]
    tdir = np.array([math.cos(sweep), math.sin(sweep)])
    run = np.vstack([[[-L1, 0.0]], arc, [end + L2 * tdir]])
    v, b = _check(_rot(run, ang, (3.0, -7.0)), closed=False)
    # the lines stay lines: no arc of radius <= 1e4 mm spans a 10 mm chord within
    # 0.5 um (its sagitta is >= 1.25 um)
    assert b[0] == 0 and b[-2] == 0


@settings(max_examples=80, deadline=None)
@given(p=st.lists(st.tuples(coord, coord), min_size=3, max_size=3, unique=True))
def test_three_vertex_runs(p):
    _check(np.array(p, float), closed=False)


@settings(max_examples=60, deadline=None)
@given(w=size, h=size, cw=st.floats(0.05, 0.95), ch=st.floats(0.05, 0.95), r=st.floats(0.5, 50),
       n=st.integers(3, 100), ang=angle)
def test_concave_corners_with_rounded_outer_corner(w, h, cw, ch, r, n, ang):
    # an L plate: one concave corner, one rounded convex corner (sampled arc)
    r = min(r, 0.45 * min(w, h))
    fillet = _arc_pts((w - r, h - r), r, 0.0, math.pi / 2, n)
    poly = np.vstack([[[0, 0], [w, 0]], fillet, [[cw * w, h], [cw * w, ch * h], [0, ch * h]]])
    # drop coincident neighbours that the construction may produce
    keep = np.hypot(*(poly - np.roll(poly, 1, 0)).T) > 1e-9
    _check(_rot(poly[keep], ang, (1.0, 2.0)))


def test_fine_circle_becomes_few_arcs():
    R = 12.0
    n = int(math.ceil(math.pi / math.acos(1 - TOL / 8 / R)))
    t = np.arange(n) * 2 * math.pi / n
    circle = R * np.stack([np.cos(t), np.sin(t)], -1)
    v, b = _check(circle)
    assert len(v) <= 3 and np.all(b != 0)


def test_corner_mask_is_respected():
    R = 5.0
    t = np.linspace(0, math.pi / 2, 400)
    run = R * np.stack([np.cos(t), np.sin(t)], -1)
    mask = np.ones(len(run), bool)
    mask[200] = False
    v, b = fit_arcs(run, mask, closed=False)
    assert any(np.array_equal(q, run[200]) for q in v)
    assert len(v) == 3 and np.all(b[:2] != 0)
