"""The full-cycle interference sweep of an assembly of prismatic parts.

Every part is a union of prisms (a plane profile extruded along z), and both
mechanisms move in the xy plane.  For two prisms whose z ranges are ``dz``
apart (``dz = 0`` when they overlap) and whose profiles are ``d`` apart in the
plane, the 3D clearance is exactly ``sqrt(dz^2 + d^2)``; where the profiles
overlap by area ``S`` and the z ranges overlap by ``h`` the overlap volume is
``S h``.  So the sweep works on plane profiles, vectorised over poses with
numpy, and manifold3d confirms the answers on the real solids: ``min_gap`` at
each pair's worst angle and the intersection volume ``(A ^ B).volume()`` of
colliding pairs.

Per pair of prisms, at K poses:

1. **Prefilter** by z layer (``dz`` beyond ``search_length`` is never swept) and by
   *chunk circles*: every profile boundary is cut into chunks of
   ``CHUNK`` edges, each with a bounding circle; circle-to-circle distances give
   a lower bound per (pose, chunk pair), a vertex-to-vertex distance an upper
   bound.
2. **Exact** segment-to-segment distances only for (pose, chunk pair) triples
   whose lower bound is below the best upper bound (or the contact tolerance),
   processed best-first so the bound tightens as it goes; plus a point-in-region
   test for one profile lying wholly inside the other.
3. **Refinement** (pairs whose coarse minimum is below ``refine_below``): a
   bracketed grid search over the angle between the coarse neighbours of the
   minimum (``REFINE_ROUNDS`` rounds of ``REFINE_POINTS`` points each, all pairs
   at once), and bisection of the ends of every collision range.

Outlines are simplified (Douglas-Peucker, ``sweep_tolerance``) for the sweep:
reported clearances are within ``2 x sweep_tolerance`` of the exact outlines,
and the manifold3d check on the full solids is reported beside them.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import manifold3d as m3d
import numpy as np

from export.parts.geometry import Profile, apply, place

#: Boundary edges per chunk (bounding circle) of a sweep shape.
CHUNK = 8
#: Chunks per group (the upper level of the two-level bounding-circle tree).
GROUP = 4
#: Poses per block of the coarse sweep (bounds memory for large ``poses``).
POSE_BLOCK = 2048
#: Clearances above ``refine_below`` are resolved to this fraction of their value.
FAR_RELATIVE = 0.05
#: Group triples evaluated first to seed the upper bound.
SEED_GROUPS = 8
#: Edges longer than this are split for the sweep, so chunk circles stay tight (mm).
MAX_EDGE = 1.0
#: Candidate (pose, chunk pair) triples evaluated per batch.
BATCH = 4096
REFINE_ROUNDS = 3
REFINE_POINTS = 9
BISECT_STEPS = 8


# --------------------------------------------------------------------- shapes
def simplify_ring(xy: np.ndarray, tol: float) -> np.ndarray:
    """Douglas-Peucker simplification of a closed ring; deviation <= ``tol`` (mm)."""
    n = len(xy)
    if tol <= 0 or n <= 8:
        return xy
    i0 = 0
    i1 = int(np.argmax(np.hypot(*(xy - xy[0]).T)))
    keep = np.zeros(n, bool)
    keep[[i0, i1]] = True
    closed = np.vstack([xy, xy[:1]])
    stack = [(i0, i1), (i1, n)]
    while stack:
        s, e = stack.pop()
        if e - s < 2:
            continue
        p, q = closed[s], closed[e]
        seg = closed[s + 1:e]
        d = q - p
        L = math.hypot(*d)
        if L == 0:
            dist = np.hypot(*(seg - p).T)
        else:
            dist = np.abs(d[0] * (seg[:, 1] - p[1]) - d[1] * (seg[:, 0] - p[0])) / L
        k = int(np.argmax(dist))
        if dist[k] > tol:
            m = s + 1 + k
            keep[m % n] = True
            stack += [(s, m), (m, e)]
    out = xy[keep]
    return out if len(out) >= 3 else xy


def _split_long_edges(xy: np.ndarray, max_len: float) -> np.ndarray:
    """Insert vertices so no edge of the closed ring is longer than ``max_len``."""
    nxt = np.roll(xy, -1, axis=0)
    L = np.hypot(*(nxt - xy).T)
    n = np.maximum(1, np.ceil(L / max_len).astype(int))
    if n.max() == 1:
        return xy
    out = [xy[i] + (nxt[i] - xy[i]) * (np.arange(n[i])[:, None] / n[i]) for i in range(len(xy))]
    return np.concatenate(out)


@dataclass(frozen=True)
class SweepShape:
    """A profile prepared for the sweep: boundary chunks with bounding circles.

    Attributes
    ----------
    pts : ndarray (nc, CHUNK + 1, 2)
        Consecutive boundary vertices per chunk (its CHUNK edges join them;
        short chunks repeat their last vertex, giving zero-length edges).
    ab, L2 : ndarray (nc, CHUNK, 2), (nc, CHUNK)
        Edge vectors and squared lengths.
    centre, radius : ndarray (nc, 2), (nc,)
        Bounding circle per chunk.
    edges : ndarray (S, 2, 2)
        All edges (point-in-region tests).
    probe : ndarray (P, 2)
        One vertex of each outer ring (wholly-inside tests).
    c_all, r_all : bounding circle of the whole profile.
    """

    pts: np.ndarray
    ab: np.ndarray
    L2: np.ndarray
    centre: np.ndarray
    radius: np.ndarray
    edges: np.ndarray
    probe: np.ndarray
    c_all: np.ndarray
    r_all: float
    profile: Profile
    members: np.ndarray = None      # (ng, GROUP) chunk indices per group (padded by repeats)
    g_centre: np.ndarray = None     # (ng, 2)
    g_radius: np.ndarray = None     # (ng,)

    @classmethod
    def of(cls, profile: Profile, tol: float) -> "SweepShape":
        chunks, edges_all = [], []
        for ring in profile.rings:
            r = _split_long_edges(simplify_ring(ring, tol), MAX_EDGE)
            closed = np.vstack([r, r[:1]])
            edges_all.append(np.stack([closed[:-1], closed[1:]], axis=1))
            for s in range(0, len(r), CHUNK):
                c = closed[s:s + CHUNK + 1]
                if len(c) < CHUNK + 1:
                    c = np.concatenate([c, np.repeat(c[-1:], CHUNK + 1 - len(c), axis=0)])
                chunks.append(c)
        pts = np.stack(chunks)
        lo, hi = pts.min(axis=1), pts.max(axis=1)
        centre = 0.5 * (lo + hi)
        radius = np.hypot(*(pts - centre[:, None]).transpose(2, 0, 1)).max(axis=1)
        ab = pts[:, 1:] - pts[:, :-1]
        edges = np.concatenate(edges_all)
        v = edges[:, 0]
        c_all = 0.5 * (v.min(axis=0) + v.max(axis=0))
        nc = len(pts)
        members = np.minimum(np.arange(0, nc, GROUP)[:, None] + np.arange(GROUP)[None, :], nc - 1)
        gp = pts[members].reshape(len(members), -1, 2)
        glo, ghi = gp.min(axis=1), gp.max(axis=1)
        g_centre = 0.5 * (glo + ghi)
        g_radius = np.hypot(*(gp - g_centre[:, None]).transpose(2, 0, 1)).max(axis=1)
        probes = np.array([r[0] for r in profile.outer]) if profile.outer else edges[:1, 0]
        return cls(pts=pts, ab=ab, L2=np.einsum("nci,nci->nc", ab, ab), centre=centre,
                   radius=radius, edges=edges, probe=probes, c_all=c_all,
                   r_all=float(np.hypot(*(v - c_all).T).max()), profile=profile,
                   members=members, g_centre=g_centre, g_radius=g_radius)


def _relative(TA: np.ndarray, TB: np.ndarray) -> np.ndarray:
    """Transforms taking A's frame into B's frame, (K, 3, 3)."""
    R = TB[..., :2, :2]
    Rt = np.swapaxes(R, -1, -2)
    inv = np.zeros_like(TB)
    inv[..., :2, :2] = Rt
    inv[..., :2, 2] = -np.einsum("...ij,...j->...i", Rt, TB[..., :2, 2])
    inv[..., 2, 2] = 1.0
    return inv @ TA


def _invert(R: np.ndarray) -> np.ndarray:
    return _relative(np.broadcast_to(np.eye(3), R.shape), R)


def _point_seg(p, a, b):
    """Distance from points p to segments ab (broadcast, (..., 2))."""
    ab = b - a
    L2 = np.einsum("...i,...i->...", ab, ab)
    t = np.einsum("...i,...i->...", p - a, ab) / np.where(L2 > 0, L2, 1.0)
    t = np.clip(t, 0.0, 1.0)
    q = a + t[..., None] * ab
    return np.sqrt(np.einsum("...i,...i->...", p - q, p - q))


def _cross(o, a, b):
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def seg_seg_distance(p0, p1, q0, q1):
    """Distance between segments p0p1 and q0q1 (broadcast over leading axes)."""
    d = np.minimum(np.minimum(_point_seg(p0, q0, q1), _point_seg(p1, q0, q1)),
                   np.minimum(_point_seg(q0, p0, p1), _point_seg(q1, p0, p1)))
    d1, d2 = _cross(p0, p1, q0), _cross(p0, p1, q1)
    d3, d4 = _cross(q0, q1, p0), _cross(q0, q1, p1)
    hit = (d1 * d2 < 0) & (d3 * d4 < 0)
    return np.where(hit, 0.0, d)


def _vertex_edge(p, a, ab, L2):
    """Distances from chunk vertices p (T, V, 2) to chunk edges (T, E, 2) -> (T, V, E) squared."""
    w = p[:, :, None, :] - a[:, None, :, :]
    t = np.einsum("tvei,tei->tve", w, ab) / np.where(L2 > 0, L2, 1.0)[:, None, :]
    np.clip(t, 0.0, 1.0, out=t)
    q = w - t[..., None] * ab[:, None, :, :]
    return np.einsum("tvei,tvei->tve", q, q)


def _chunks_cross(pa, pb):
    """Do the polylines pa (T, V, 2) and pb (T, V, 2) cross? (T,) bool."""
    p0, p1 = pa[:, :-1, None], pa[:, 1:, None]
    q0, q1 = pb[:, None, :-1], pb[:, None, 1:]
    d1, d2 = _cross(p0, p1, q0), _cross(p0, p1, q1)
    d3, d4 = _cross(q0, q1, p0), _cross(q0, q1, p1)
    return ((d1 * d2 < 0) & (d3 * d4 < 0)).any(axis=(1, 2))


def _inside(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Crossing-number test of points (K, 2) against a region's edges (S, 2, 2)."""
    a, b = edges[None, :, 0], edges[None, :, 1]
    px, py = points[:, None, 0], points[:, None, 1]
    straddle = (a[..., 1] > py) != (b[..., 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[..., 0] + (py - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    return (np.count_nonzero(straddle & (px < x), axis=1) % 2) == 1


def profile_distance(A: SweepShape, B: SweepShape, R: np.ndarray, tol: float,
                     stop_at_zero: bool = False, counter=None, far: float = math.inf) -> np.ndarray:
    """Plane distance between A (moved by ``R`` into B's frame) and B at K poses.

    The distance of two polygons is attained at a vertex of one and an edge of
    the other (or is 0 where edges cross or one lies inside the other), so
    vertex-to-edge distances both ways plus crossing and inside tests are exact.

    Distances above ``far`` are only resolved to ``FAR_RELATIVE`` of their value
    (the search stops once no candidate can beat the best by more than that).

    Returns
    -------
    ndarray (K,)
        Exact distance where it is at most ``max(global minimum, tol)``; elsewhere
        a value above that.  0 where the regions overlap.
    """

    def cut(U):
        return max(U - (FAR_RELATIVE * U if U > far else 0.0), tol)

    K = R.shape[0]
    Rinv = _invert(R)
    exact = np.full(K, np.inf)
    U = math.inf
    # wholly inside: A's probe in B or B's probe in A (poses where the circles overlap)
    cA = apply(R, A.c_all[None])[:, 0]
    near = np.hypot(*(cA - B.c_all).T) < A.r_all + B.r_all
    if near.any():
        idx = np.nonzero(near)[0]
        inB = np.zeros(idx.size, bool)
        inA = np.zeros(idx.size, bool)
        for q in A.probe:
            inB |= _inside(apply(R[idx], q[None])[:, 0], B.edges)
        for q in B.probe:
            inA |= _inside(apply(Rinv[idx], q[None])[:, 0], A.edges)
        exact[idx[inB | inA]] = 0.0
        if (inB | inA).any():
            U = 0.0
            if stop_at_zero:
                return np.where(exact == 0.0, 0.0, np.inf)
    def evaluate(k, i, j, lbs):
        """Exact distances of (pose, chunk A, chunk B) triples, folded into ``exact``."""
        pa = apply(R[k], A.pts[i])                             # A's vertices in B's frame
        pb = apply(Rinv[k], B.pts[j])                          # B's vertices in A's frame
        d2 = np.minimum(_vertex_edge(pa, B.pts[j, :-1], B.ab[j], B.L2[j]).min(axis=(1, 2)),
                        _vertex_edge(pb, A.pts[i, :-1], A.ab[i], A.L2[i]).min(axis=(1, 2)))
        dm = np.sqrt(d2)
        touching = lbs <= 0.0
        if touching.any():
            t = np.nonzero(touching)[0]
            dm[t[_chunks_cross(pa[t], B.pts[j[t]])]] = 0.0
        np.minimum.at(exact, k, dm)
        if counter is not None:
            counter["segment_pairs"] += 2 * k.size * CHUNK * (CHUNK + 1)
        return float(dm.min())

    def expand(kg, ig, jg, bound):
        """Chunk triples inside group triples whose bound is below ``bound``, best first."""
        ci = A.members[ig][:, :, None]
        cj = B.members[jg][:, None, :]
        cc = apply(R[kg], A.centre[A.members[ig]])
        diff = cc[:, :, None, :] - B.centre[B.members[jg]][:, None, :, :]
        lbc = np.sqrt(np.einsum("tijx,tijx->tij", diff, diff)) - A.radius[ci] - B.radius[cj]
        t, a_, b_ = np.nonzero(lbc <= bound)
        return kg[t], A.members[ig[t], a_], B.members[jg[t], b_], lbc[t, a_, b_]

    # level 1: groups of chunks
    gc = apply(R, A.g_centre)                                   # (K, ga, 2)
    diff = gc[:, :, None, :] - B.g_centre[None, None, :, :]
    Dg = np.sqrt(np.einsum("kijx,kijx->kij", diff, diff))
    rsum = A.g_radius[None, :, None] + B.g_radius[None, None, :]
    lbg = (Dg - rsum).reshape(-1)
    # seed the upper bound with the group triples of smallest upper bound, evaluated exactly
    ubg = (Dg + rsum).reshape(-1)
    n_seed = min(SEED_GROUPS, lbg.size)
    seed = np.argpartition(ubg, n_seed - 1)[:n_seed]
    U = min(U, float(ubg[seed].min()))
    kg, ig, jg = np.unravel_index(seed, Dg.shape)
    k, i, j, lbs = expand(kg, ig, jg, np.inf)
    take = np.argsort(lbs)[:BATCH]
    U = min(U, evaluate(k[take], i[take], j[take], lbs[take]))
    if stop_at_zero and U == 0.0:
        return np.where(exact == 0.0, 0.0, np.inf)
    kg, ig, jg = np.unravel_index(np.nonzero(lbg <= cut(U))[0], Dg.shape)
    k, i, j, lbs = expand(kg, ig, jg, cut(U))
    keep = np.nonzero(lbs <= cut(U))[0]
    keep = keep[np.argsort(lbs[keep], kind="stable")]          # best first
    k, i, j, lbs = k[keep], i[keep], j[keep], lbs[keep]
    pos = 0
    while pos < k.size:
        bound = cut(U)
        if lbs[pos] > bound or (stop_at_zero and U == 0.0):
            break
        end = pos + int(np.searchsorted(lbs[pos:pos + BATCH], bound, side="right"))
        sl = slice(pos, max(end, pos + 1))
        U = min(U, evaluate(k[sl], i[sl], j[sl], lbs[sl]))
        pos = sl.stop
    return np.where(np.isfinite(exact), exact, max(U, tol) + 1e-9)


def profile_distance_per_pose(A: SweepShape, B: SweepShape, R: np.ndarray, counter=None,
                              cap: np.ndarray | None = None,
                              seed_only: bool = False) -> np.ndarray:
    """Exact plane distance between A (moved by ``R`` into B's frame) and B at *every* pose.

    :func:`profile_distance` prunes with one bound shared by all poses (the
    best distance found at any pose), so it is exact only at poses within
    ``max(global minimum, tol)``; elsewhere it returns that bound.  This variant
    keeps an upper bound per pose: each pose is seeded with the exact distance
    of its closest group pair, and a (pose, chunk pair) triple is evaluated only
    while its lower bound is below its own pose's best so far.  Use it where the
    whole clearance-against-angle curve matters, not only its minimum.

    Parameters
    ----------
    cap : ndarray (K,), optional
        Distances are only wanted below ``cap`` (poses whose distance is at
        least ``cap`` return ``cap``); it prunes like a known upper bound.
    seed_only : bool
        Stop after the inside tests and the seeds: an upper bound per pose.

    Returns
    -------
    ndarray (K,)
        The exact distance at every pose, or ``cap`` where that is smaller;
        0 where the regions overlap.
    """
    K = R.shape[0]
    Rinv = _invert(R)
    exact = np.full(K, np.inf) if cap is None else np.array(cap, float)
    cA = apply(R, A.c_all[None])[:, 0]
    near = np.hypot(*(cA - B.c_all).T) < A.r_all + B.r_all
    if near.any():                      # one profile wholly inside the other
        idx = np.nonzero(near)[0]
        inside = np.zeros(idx.size, bool)
        for q in A.probe:
            inside |= _inside(apply(R[idx], q[None])[:, 0], B.edges)
        for q in B.probe:
            inside |= _inside(apply(Rinv[idx], q[None])[:, 0], A.edges)
        exact[idx[inside]] = 0.0

    def evaluate(k, i, j, lbs):
        for s in range(0, k.size, BATCH):
            kk, ii, jj, ll = k[s:s + BATCH], i[s:s + BATCH], j[s:s + BATCH], lbs[s:s + BATCH]
            pa = apply(R[kk], A.pts[ii])
            pb = apply(Rinv[kk], B.pts[jj])
            d2 = np.minimum(_vertex_edge(pa, B.pts[jj, :-1], B.ab[jj], B.L2[jj]).min(axis=(1, 2)),
                            _vertex_edge(pb, A.pts[ii, :-1], A.ab[ii], A.L2[ii]).min(axis=(1, 2)))
            dm = np.sqrt(d2)
            t = np.nonzero(ll <= 0.0)[0]
            if t.size:
                dm[t[_chunks_cross(pa[t], B.pts[jj[t]])]] = 0.0
            np.minimum.at(exact, kk, dm)
            if counter is not None:
                counter["segment_pairs"] += 2 * kk.size * CHUNK * (CHUNK + 1)

    def expand(kg, ig, jg, bound):
        """Chunk triples of group triples whose lower bound is at most ``bound`` (per triple)."""
        cc = apply(R[kg], A.centre[A.members[ig]])
        diff = cc[:, :, None, :] - B.centre[B.members[jg]][:, None, :, :]
        lbc = (np.sqrt(np.einsum("tijx,tijx->tij", diff, diff))
               - A.radius[A.members[ig]][:, :, None] - B.radius[B.members[jg]][:, None, :])
        t, a_, b_ = np.nonzero(lbc <= bound[:, None, None])
        return kg[t], A.members[ig[t], a_], B.members[jg[t], b_], lbc[t, a_, b_]

    gc = apply(R, A.g_centre)                                   # (K, ga, 2)
    diff = gc[:, :, None, :] - B.g_centre[None, None, :, :]
    lbg = (np.sqrt(np.einsum("kijx,kijx->kij", diff, diff))
           - A.g_radius[None, :, None] - B.g_radius[None, None, :])
    ga, gb = lbg.shape[1:]
    # seed: every chunk triple of each pose's group pair of least lower bound
    g = lbg.reshape(K, -1).argmin(axis=1)
    ig, jg = np.unravel_index(g, (ga, gb))
    live = np.nonzero((exact > 0.0) & (lbg[np.arange(K), ig, jg] <= exact))[0]
    if live.size:
        ig, jg = ig[live], jg[live]
        evaluate(*expand(live, ig, jg, np.full(live.size, np.inf)))
        lbg[live, ig, jg] = np.inf                              # done
    if seed_only:
        return exact
    # the rest, best first, each triple against its own pose's bound
    kg, ig, jg = np.nonzero(lbg <= exact[:, None, None])
    k, i, j, lbs = expand(kg, ig, jg, exact[kg])
    order = np.argsort(lbs, kind="stable")
    k, i, j, lbs = k[order], i[order], j[order], lbs[order]
    for s in range(0, k.size, BATCH):
        sl = slice(s, s + BATCH)
        keep = np.nonzero(lbs[sl] <= exact[k[sl]])[0] + s
        if keep.size:
            evaluate(k[keep], i[keep], j[keep], lbs[keep])
    return exact


# --------------------------------------------------------------------- results
@dataclass
class Collision:
    """A range of angles where two parts interfere."""

    start: float
    end: float
    overlap_volume: float          # mm^3, largest over the range (manifold3d intersection)
    angle_max: float               # angle of the largest overlap (deg)
    overlap_area_volume: float     # mm^3, the same from plane areas x z overlap

    def as_dict(self):
        return {"start": round(self.start, 4), "end": round(self.end, 4),
                "overlap_volume": round(self.overlap_volume, 4),
                "angle_max_overlap": round(self.angle_max, 4)}


@dataclass
class PairResult:
    a: str
    b: str
    min_clearance: float
    angle: float
    refined: bool = False
    z_gap: float = 0.0
    min_gap_3d: float | None = None      # manifold3d min_gap on the full solids at ``angle``
    collisions: list = field(default_factory=list)
    approximate: bool = False            # above refine_below: resolved to FAR_RELATIVE

    def as_dict(self):
        d = {"a": self.a, "b": self.b, "min_clearance": round(self.min_clearance, 4),
             "angle": round(self.angle, 4), "z_gap": round(self.z_gap, 4),
             "refined": self.refined}
        if self.approximate:
            d["approximate"] = True
        if self.min_gap_3d is not None:
            d["min_gap_3d"] = round(self.min_gap_3d, 4)
        if self.collisions:
            d["collisions"] = [c.as_dict() for c in self.collisions]
        return d


@dataclass
class SweepResult:
    """Outcome of the sweep of one mechanism over one cycle."""

    mechanism: str
    angle_name: str
    poses: int
    pairs: list
    excluded: list                      # (a, b, reason)
    contact_tolerance: float
    warn_clearance: float
    seconds: float = 0.0
    evaluations: int = 0                # poses evaluated (coarse + refinement)
    extra_checks: dict = field(default_factory=dict)   # e.g. gear meshes
    stats: dict = field(default_factory=dict)
    angles: np.ndarray | None = None    # (K,) angles of the curves (deg), a subset of the sweep's
    curves: dict = field(default_factory=dict)         # tightest same-layer pair -> (K,) mm

    @property
    def collisions(self) -> list:
        return [p for p in self.pairs if p.collisions]

    @property
    def clean(self) -> bool:
        return not self.collisions and all(c.get("ok", True) for c in self.extra_checks.values())

    def tight(self) -> list:
        return [p for p in self.pairs if not p.collisions and p.min_clearance < self.warn_clearance]


# --------------------------------------------------------------------- sweep
@dataclass(frozen=True)
class _PrismTask:
    ia: int
    ib: int
    pa: int
    pb: int
    dz: float
    zover: float


class Sweeper:
    """Sweeps a set of parts over the angles of a pose function.

    Parameters
    ----------
    parts : list of Part
    pose_fn : callable ``angles_deg (K,) -> {name: (K, 3, 3)}``
    pairs : list of (name_a, name_b)
        The pairs to sweep.
    """

    def __init__(self, parts, pose_fn, pairs, *, sweep_tolerance=0.02, contact_tolerance=0.05,
                 search_length=1000.0, far=math.inf, per_pose=False):
        self.far = far
        self.per_pose = per_pose
        self.parts = list(parts)
        self.index = {p.name: k for k, p in enumerate(self.parts)}
        self.pose_fn = pose_fn
        self.pairs = list(pairs)
        self.tol = contact_tolerance
        self.search = search_length
        self.shapes = [[SweepShape.of(pr.profile, sweep_tolerance) for pr in p.prisms]
                       for p in self.parts]
        self.tasks = {}
        for a, b in self.pairs:
            ia, ib = self.index[a], self.index[b]
            lst = []
            for pa, A in enumerate(self.parts[ia].prisms):
                for pb, B in enumerate(self.parts[ib].prisms):
                    dz = max(0.0, max(A.z0, B.z0) - min(A.z1, B.z1))
                    zover = max(0.0, min(A.z1, B.z1) - max(A.z0, B.z0))
                    if dz <= self.search:
                        lst.append(_PrismTask(ia, ib, pa, pb, dz, zover))
            self.tasks[(a, b)] = sorted(lst, key=lambda t: t.dz)
        self.counter = {"segment_pairs": 0, "poses": 0}

    def clearance(self, pair, T: dict) -> np.ndarray:
        """3D clearance of a pair at the poses of ``T`` (K,), capped at search_length.

        With ``per_pose=False`` (the coarse sweep) only the minimum over the poses
        is exact, and every pose at or below ``contact_tolerance``; elsewhere the
        value is only known to be above the minimum (``profile_distance`` shares
        one bound between all poses).  With ``per_pose=True`` every pose is exact
        (clearance-against-angle curves).

        Poses are processed in blocks of ``POSE_BLOCK`` to bound memory.
        """
        K = next(iter(T.values())).shape[0]
        if K > POSE_BLOCK:
            return np.concatenate([self.clearance(pair, {n: v[s:s + POSE_BLOCK] for n, v in T.items()
                                                         if n in pair})
                                   for s in range(0, K, POSE_BLOCK)])
        a, b = pair
        R = _relative(T[a], T[b])
        rigid = K > 1 and float(np.abs(R - R[:1]).max()) < 1e-9
        if rigid:                       # same rigid body: one pose tells it all
            R = R[:1]
        best = np.full(R.shape[0], self.search)
        if self.per_pose:
            # cheap upper bounds first (overlap in another layer, nearest group pair),
            # so the exact pass can prune against every pose's final neighbourhood
            for task in self.tasks[pair]:
                u = profile_distance_per_pose(self.shapes[task.ia][task.pa],
                                              self.shapes[task.ib][task.pb], R,
                                              counter=self.counter, seed_only=True)
                best = np.minimum(best, np.sqrt(task.dz ** 2 + u ** 2))
        for task in self.tasks[pair]:          # sorted by z gap
            A = self.shapes[task.ia][task.pa]
            B = self.shapes[task.ib][task.pb]
            if self.per_pose:
                live = np.nonzero(best > task.dz)[0]
                if live.size == 0:
                    break               # no pose can get closer than this layer gap
                # only plane distances that would lower a pose's clearance are resolved
                cap = np.sqrt(best[live] ** 2 - task.dz ** 2)
                d = profile_distance_per_pose(A, B, R[live], counter=self.counter, cap=cap)
                best[live] = np.minimum(best[live], np.sqrt(task.dz ** 2 + d ** 2))
                continue
            if task.dz > self.tol and task.dz >= best.min():
                break                   # cannot lower the minimum nor collide
            if task.dz > self.tol:
                # only the minimum over poses matters: stop as soon as overlap is seen
                d = profile_distance(A, B, R, 0.0, stop_at_zero=True, counter=self.counter,
                                     far=self.far)
            else:
                d = profile_distance(A, B, R, self.tol, counter=self.counter, far=self.far)
            best = np.minimum(best, np.sqrt(task.dz ** 2 + d ** 2))
        return np.broadcast_to(np.minimum(best, self.search), (K,)).copy()

    def run(self, angles: np.ndarray, refine: bool = True, refine_below: float = 25.0,
            period: float = 360.0):
        """Coarse sweep, refinement; returns {pair: (min, angle, refined, coarse curve)}."""
        K = angles.size
        T = self.pose_fn(angles)
        self.counter["poses"] += K
        from export.progress import tick
        curves = {}
        for n, pair in enumerate(self.pairs):           # the long loop: report the time left
            curves[pair] = self.clearance(pair, T)
            tick(f"sweeping {len(self.pairs)} part pairs over {K} poses", n + 1, len(self.pairs))
        step = period / K
        out = {}
        todo = []
        for pair, c in curves.items():
            k = int(np.argmin(c))
            out[pair] = [float(c[k]), float(angles[k]), False]
            if refine and c[k] < refine_below and c[k] > self.tol:
                todo.append(pair)
        if todo:
            lo = {p: out[p][1] - step for p in todo}
            width = 2 * step
            for _ in range(REFINE_ROUNDS):
                grid = np.linspace(0.0, 1.0, REFINE_POINTS)
                angs = np.concatenate([lo[p] + width * grid for p in todo])
                T2 = self.pose_fn(angs)
                self.counter["poses"] += angs.size
                for n, p in enumerate(todo):
                    sl = slice(n * REFINE_POINTS, (n + 1) * REFINE_POINTS)
                    Tp = {k: v[sl] for k, v in T2.items()}
                    c = self.clearance(p, Tp)
                    k = int(np.argmin(c))
                    if c[k] < out[p][0]:
                        out[p][0], out[p][1] = float(c[k]), float(angs[sl][k])
                    out[p][2] = True
                    lo[p] = out[p][1] - width / (REFINE_POINTS - 1)
                width = 2 * width / (REFINE_POINTS - 1)
        return out, curves, T

    def bisect_edge(self, pair, clean_angle: float, hit_angle: float) -> float:
        """Angle where the pair starts to interfere, between a clean and a hitting angle."""
        lo, hi = clean_angle, hit_angle
        for _ in range(BISECT_STEPS):
            mid = 0.5 * (lo + hi)
            c = self.clearance(pair, self.pose_fn(np.array([mid])))[0]
            self.counter["poses"] += 1
            if c <= self.tol:
                hi = mid
            else:
                lo = mid
        return hi


def _ranges(mask: np.ndarray) -> list[tuple[int, int]]:
    """Runs of True in a cyclic mask as (first, last) index pairs (may wrap)."""
    K = mask.size
    if mask.all():
        return [(0, K - 1)]
    if not mask.any():
        return []
    start = int(np.argmin(mask))          # a False index: runs cannot wrap past it
    m = np.roll(mask, -start)
    runs, k = [], 0
    while k < K:
        if m[k]:
            j = k
            while j + 1 < K and m[j + 1]:
                j += 1
            runs.append(((k + start) % K, (j + start) % K))
            k = j + 1
        else:
            k += 1
    return runs


def overlap_volume(parts_by_name, a: str, b: str, Ta: np.ndarray, Tb: np.ndarray):
    """(manifold3d intersection volume, plane area x z-overlap volume) at one pose (mm^3)."""
    A, B = parts_by_name[a], parts_by_name[b]
    vol3d = (place(A.solid(), Ta) ^ place(B.solid(), Tb)).volume()
    vol2d = 0.0
    for pa in A.prisms:
        for pb in B.prisms:
            h = min(pa.z1, pb.z1) - max(pa.z0, pb.z0)
            if h <= 0:
                continue
            sa = _moved_section(pa.profile, Ta)
            sb = _moved_section(pb.profile, Tb)
            vol2d += (sa ^ sb).area() * h
    return float(vol3d), float(vol2d)


#: How many of the tightest same-layer pairs get an exact clearance curve.
CURVE_PAIRS = 6
CURVE_POSES = 180
CURVE_MAX_CLEARANCE = 100.0   # mm


def _moved_section(profile: Profile, T: np.ndarray) -> m3d.CrossSection:
    return m3d.CrossSection([apply(T, r) for r in profile.rings], m3d.FillRule.NonZero)


def sweep(mechanism: str, parts, pose_fn, pairs, excluded, angles, *, check, period=360.0,
          angle_name="deg", verify_3d: bool = True, refine_below: float = 25.0,
          curves: bool = False) -> SweepResult:
    """Sweep ``pairs`` over ``angles`` (deg) and collect a :class:`SweepResult`.

    Parameters
    ----------
    parts : list of Part
        Assembly parts plus check objects (seedling, tray) that appear in ``pairs``.
    pose_fn : callable
        Angles (deg, (K,)) -> {name: (K, 3, 3)}.
    check : export.parts.config.CheckConfig
    verify_3d : bool
        Also measure each pair's clearance at its worst angle with manifold3d
        ``min_gap`` on the full solids (pairs closer than ``refine_below``).
    """
    t0 = time.perf_counter()
    sw = Sweeper(parts, pose_fn, pairs, sweep_tolerance=check.sweep_tolerance,
                 contact_tolerance=check.contact_tolerance, search_length=check.search_length,
                 far=refine_below)
    best, curves, T = sw.run(np.asarray(angles, float), refine=check.refine,
                             refine_below=refine_below, period=period)
    by_name = {p.name: p for p in parts}
    results = []
    for pair in pairs:
        a, b = pair
        mn, ang, refined = best[pair]
        zg = min((t.dz for t in sw.tasks[pair]), default=check.search_length)
        res = PairResult(a=a, b=b, min_clearance=mn, angle=ang, refined=refined, z_gap=zg,
                         approximate=mn > refine_below and mn > zg + 1e-9)
        mask = curves[pair] <= check.contact_tolerance
        for first, last in _ranges(mask):
            K = angles.size
            start, end = float(angles[first]), float(angles[last])
            if check.refine and not mask.all():
                start = sw.bisect_edge(pair, float(angles[(first - 1) % K]) if first > 0 else
                                       float(angles[-1]) - period, start)
                end = sw.bisect_edge(pair, float(angles[(last + 1) % K]) if last < K - 1 else
                                     float(angles[0]) + period, end)
            idx = np.arange(first, first + ((last - first) % K) + 1) % K
            pick = idx[np.linspace(0, idx.size - 1, min(idx.size, 12)).round().astype(int)]
            vols = [overlap_volume(by_name, a, b, T[a][k], T[b][k]) for k in pick]
            kmax = int(np.argmax([v[0] for v in vols]))
            res.collisions.append(Collision(start=start, end=end, overlap_volume=vols[kmax][0],
                                            angle_max=float(angles[pick[kmax]]),
                                            overlap_area_volume=vols[kmax][1]))
        if res.collisions:
            res.min_clearance = 0.0
        results.append(res)
    # Exact clearance-against-angle curves for the tightest pairs that share a layer.
    # The coarse sweep's curves are exact only at their minimum (profile_distance shares
    # one bound between all poses, and clearance() stops at the minimum's layer gap),
    # so these use the per-pose search (Sweeper(per_pose=True)).
    # They are drawn, not judged: at most CURVE_POSES poses, pairs within CURVE_MAX_CLEARANCE.
    # Only computed when asked (``curves=True``: the build's report plots them).
    curve_angles, curve_data = None, {}
    if curves:
        tight = sorted((r for r in results if r.z_gap <= 1e-9 and
                        r.min_clearance <= CURVE_MAX_CLEARANCE), key=lambda r: r.min_clearance)
        tight_pairs = [(r.a, r.b) for r in tight[:CURVE_PAIRS]]
        exact = Sweeper(parts, pose_fn, tight_pairs, sweep_tolerance=check.sweep_tolerance,
                        contact_tolerance=check.contact_tolerance,
                        search_length=check.search_length, per_pose=True)
        every = max(1, int(np.ceil(np.asarray(angles).size / CURVE_POSES)))
        curve_angles = np.asarray(angles, float)[::every]
        curve_data = {pair: exact.clearance(pair, {n: T[n][::every] for n in pair})
                      for pair in tight_pairs}
    seconds = time.perf_counter() - t0
    if verify_3d:
        # in-plane clearances (not a pure axial gap) are re-measured on the full solids;
        # min_gap's search length is kept just above the expected answer (it is slow when large)
        close = [r for r in results if r.min_clearance < refine_below and not r.collisions
                 and r.min_clearance > r.z_gap + 1e-9]
        if close:
            Tv = pose_fn(np.array([r.angle for r in close]))
            for n, r in enumerate(close):
                sa = place(by_name[r.a].solid(), Tv[r.a][n])
                sb = place(by_name[r.b].solid(), Tv[r.b][n])
                r.min_gap_3d = float(sa.min_gap(sb, r.min_clearance + 1.0))
    return SweepResult(mechanism=mechanism, angle_name=angle_name, poses=int(angles.size),
                       pairs=results, excluded=list(excluded),
                       contact_tolerance=check.contact_tolerance,
                       warn_clearance=check.warn_clearance, seconds=seconds,
                       evaluations=sw.counter["poses"],
                       stats={"segment_pairs": sw.counter["segment_pairs"],
                              "prism_pairs": sum(len(v) for v in sw.tasks.values())},
                       angles=curve_angles, curves=curve_data)
