"""The plane distance between two sweep shapes at K poses: one search, two bound policies.

The distance of two polygons is attained at a vertex of one and an edge of the
other (or is 0 where edges cross or one lies inside the other), so
vertex-to-edge distances both ways plus crossing and inside tests are exact.
The search prunes with the shapes' two-level bounding circles:

1. **Inside** test for one profile lying wholly inside the other.
2. **Groups**: circle-to-circle distances of chunk groups give a lower bound per
   (pose, group pair); the policy *seeds* its upper bound(s) from a few of them,
   evaluated exactly.
3. **Chunks**: the (pose, chunk pair) triples under the surviving group triples
   whose lower bound is below the policy's bound, best first, in batches of
   ``BATCH``; exact segment distances fold into each pose's result and tighten
   the bound as the search goes.

0. **Broad phase** (before any of these): a lower bound per pose from circles
   about each profile that hold all its chunk and group circles
   (:func:`pose_lower_bounds`).  The policy keeps the poses whose bound can reach
   its result (:meth:`SharedBound.keep`, :meth:`PerPoseBound.keep`); no group or
   chunk bound at another pose is below that bound, so no step below would have
   looked at it: the search on the kept poses takes the same steps in the same
   order, and the others get the value the full search gives a pose it never
   reached.  The result is the same, bit for bit (tested against the search on
   every pose and against a brute force).

The two policies (:class:`SharedBound`, :class:`PerPoseBound`) decide the seeds,
the bound a triple is pruned against, and when to stop:

- **shared**: one bound for all poses (the best distance found at any pose), so
  the result is exact where it is at most ``max(global minimum, tol)``; the
  coarse sweep only needs the minimum over the poses.
- **per pose**: each pose keeps its own bound, so every pose is exact
  (clearance-against-angle curves).
"""
from __future__ import annotations

import math

import numpy as np

from export.interference.shapes import CHUNK, SweepShape
from export.parts.geometry import apply
from geargen.planar import point_edges_least_sq, points_inside, polylines_cross

#: Clearances above ``far`` are resolved to this fraction of their value (shared bound).
FAR_RELATIVE = 0.05
#: Group triples evaluated first to seed the shared upper bound.
SEED_GROUPS = 8
#: Candidate (pose, chunk pair) triples evaluated per batch.
BATCH = 4096
#: Slack of the broad phase's lower bounds (mm): far above the rounding of the
#: circle bounds (about 1e-12 of the coordinates), far below any clearance reported.
COVER_MARGIN = 1e-6


# --------------------------------------------------------------------- frames
def relative(TA: np.ndarray, TB: np.ndarray) -> np.ndarray:
    """Transforms taking A's frame into B's frame, (K, 3, 3)."""
    R = TB[..., :2, :2]
    Rt = np.swapaxes(R, -1, -2)
    inv = np.zeros_like(TB)
    inv[..., :2, :2] = Rt
    inv[..., :2, 2] = -np.einsum("...ij,...j->...i", Rt, TB[..., :2, 2])
    inv[..., 2, 2] = 1.0
    return inv @ TA


def invert(R: np.ndarray) -> np.ndarray:
    """Inverses of rigid transforms (K, 3, 3)."""
    return relative(np.broadcast_to(np.eye(3), R.shape), R)


def _centre_distances(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distances between points p and q (..., 2), broadcast together -> (...).

    On x and y apart, in place: an einsum of the (..., 2) differences over the axis of
    length 2 cost three times as much for the same bits (the two squares summed in the same
    order); the sweeps take every pose's group distances here."""
    dx = p[..., 0] - q[..., 0]
    dy = p[..., 1] - q[..., 1]
    dx *= dx
    dy *= dy
    dx += dy
    return np.sqrt(dx, out=dx)


# --------------------------------------------------------------------- the search
class _Search:
    """One search's state: A (moved by ``R`` into B's frame), B, and the per-pose result.

    ``exact`` (K,) holds the best distance found per pose (or the policy's start value).
    """

    def __init__(self, A: SweepShape, B: SweepShape, R: np.ndarray, exact: np.ndarray, counter):
        self.A, self.B, self.R = A, B, R
        self.Rinv = invert(R)
        self.exact = exact
        self.counter = counter

    def inside(self) -> np.ndarray:
        """(K,) bool: one profile wholly inside the other (tested where the circles overlap)."""
        A, B, R = self.A, self.B, self.R
        K = R.shape[0]
        out = np.zeros(K, bool)
        cA = apply(R, A.c_all[None])[:, 0]
        near = np.hypot(*(cA - B.c_all).T) < A.r_all + B.r_all
        if near.any():
            idx = np.nonzero(near)[0]
            inB = np.zeros(idx.size, bool)
            inA = np.zeros(idx.size, bool)
            for q in A.probe:
                inB |= points_inside(apply(R[idx], q[None])[:, 0], B.edges)
            for q in B.probe:
                inA |= points_inside(apply(self.Rinv[idx], q[None])[:, 0], A.edges)
            out[idx] = inB | inA
        return out

    def groups(self) -> tuple[np.ndarray, np.ndarray]:
        """Centre distances (K, ga, gb) of every (pose, group A, group B) and radius sums (1, ga, gb)."""
        gc = apply(self.R, self.A.g_centre)                        # (K, ga, 2)
        D = _centre_distances(gc[:, :, None, :], self.B.g_centre[None, None, :, :])
        return D, self.A.g_radius[None, :, None] + self.B.g_radius[None, None, :]

    def expand(self, kg, ig, jg, bound):
        """Chunk triples of group triples whose lower bound is at most ``bound``.

        ``bound`` is one number or one per group triple.  Returns (pose, chunk A,
        chunk B, lower bound) arrays.
        """
        A, B = self.A, self.B
        cc = apply(self.R[kg], A.centre[A.members[ig]])
        lbc = (_centre_distances(cc[:, :, None, :], B.centre[B.members[jg]][:, None, :, :])
               - A.radius[A.members[ig]][:, :, None] - B.radius[B.members[jg]][:, None, :])
        t, a_, b_ = np.nonzero(lbc <= np.reshape(bound, (-1, 1, 1)))
        return kg[t], A.members[ig[t], a_], B.members[jg[t], b_], lbc[t, a_, b_]

    def evaluate(self, k, i, j, lbs) -> float:
        """Exact distances of (pose, chunk A, chunk B) triples, folded into ``exact``; their least."""
        A, B = self.A, self.B
        least = math.inf
        for s in range(0, k.size, BATCH):
            kk, ii, jj, ll = k[s:s + BATCH], i[s:s + BATCH], j[s:s + BATCH], lbs[s:s + BATCH]
            pa = apply(self.R[kk], A.pts[ii])                       # A's vertices in B's frame
            pb = apply(self.Rinv[kk], B.pts[jj])                    # B's vertices in A's frame
            d2 = np.minimum(point_edges_least_sq(pa, B.pts[jj, :-1], B.ab[jj], B.L2[jj]),
                            point_edges_least_sq(pb, A.pts[ii, :-1], A.ab[ii], A.L2[ii]))
            dm = np.sqrt(d2)
            t = np.nonzero(ll <= 0.0)[0]                            # circles touch: edges may cross
            if t.size:
                dm[t[polylines_cross(pa[t], B.pts[jj[t]])]] = 0.0
            np.minimum.at(self.exact, kk, dm)
            if self.counter is not None:
                self.counter["segment_pairs"] += 2 * kk.size * CHUNK * (CHUNK + 1)
            least = min(least, float(dm.min()))
        return least


def pose_lower_bounds(A: SweepShape, B: SweepShape, R: np.ndarray) -> np.ndarray:
    """(K,) lower bounds of every group and chunk circle bound of A (moved by ``R``) and
    B: their covering circles' distance (``r_cover``), less ``COVER_MARGIN``."""
    cA = apply(R, A.c_all[None])[:, 0]
    return np.hypot(*(cA - B.c_all).T) - A.r_cover - B.r_cover - COVER_MARGIN


def distance(A: SweepShape, B: SweepShape, R: np.ndarray, policy, counter=None,
             cull: bool = True) -> np.ndarray:
    """Plane distance between A (moved by ``R`` (K, 3, 3) into B's frame) and B at K poses.

    ``policy`` (:class:`SharedBound` or :class:`PerPoseBound`) says which poses
    are exact; see there.  ``counter``: optional dict whose ``"segment_pairs"``
    counts the vertex-edge distances evaluated.  ``cull``: the broad phase (the
    same result without it, searched on every pose: the tests' reference).
    Returns (K,); 0 where the regions overlap.
    """
    K = R.shape[0]
    full = policy.start(K)
    keep = policy.keep(A, B, R, pose_lower_bounds(A, B, R)) if cull else None
    if keep is None or keep.all():
        keep = slice(None)
    else:
        R = R[keep]
        if R.shape[0] == 0:
            return policy.result(full)

    def done(finish):
        full[keep] = s.exact
        return finish(full)

    s = _Search(A, B, R, full[keep].copy(), counter)
    inside = s.inside()
    s.exact[inside] = 0.0
    if policy.after_inside(bool(inside.any())):
        return done(policy.stopped)
    D, rsum = s.groups()
    lbg = D - rsum                                                  # (K, ga, gb) lower bounds
    if policy.seed(s, D, rsum, lbg):
        return done(policy.stopped)
    kg, ig, jg = np.nonzero(lbg <= policy.group_bound(s))
    k, i, j, lbs = s.expand(kg, ig, jg, policy.triple_bound(s, kg))
    order = np.argsort(lbs, kind="stable")                          # best first
    k, i, j, lbs = k[order], i[order], j[order], lbs[order]
    pos = 0
    while (step := policy.window(s, k, lbs, pos)) is not None:
        take, pos = step
        policy.found(s.evaluate(k[take], i[take], j[take], lbs[take]))
    return done(policy.result)


# --------------------------------------------------------------------- bound policies
class SharedBound:
    """One upper bound ``U`` shared by all poses: exact only near the minimum over poses.

    Parameters
    ----------
    tol : float
        Poses at or below ``tol`` are always exact (contact detection).
    stop_at_zero : bool
        Stop as soon as an overlap is seen (only the minimum matters).
    far : float
        Distances above ``far`` are only resolved to ``FAR_RELATIVE`` of their
        value (the search stops once no candidate can beat the best by more).

    The result is exact where it is at most ``max(global minimum, tol)``;
    elsewhere a value above that (``max(U, tol) + 1e-9`` at poses never reached).
    A search stopped at zero returns 0 at the overlapping poses, inf elsewhere.
    """

    def __init__(self, tol: float, stop_at_zero: bool = False, far: float = math.inf):
        self.tol, self.stop_at_zero, self.far = tol, stop_at_zero, far
        self.U = math.inf

    def cut(self) -> float:
        """The bound a lower bound must not exceed to be worth evaluating."""
        U = self.U
        return max(U - (FAR_RELATIVE * U if U > self.far else 0.0), self.tol)

    def start(self, K: int) -> np.ndarray:
        return np.full(K, np.inf)

    def keep(self, A: SweepShape, B: SweepShape, R: np.ndarray, lb: np.ndarray):
        """Poses the search can touch: lower bound at most ``max(X, tol)``, X the
        ``SEED_GROUPS``-th least group upper bound at the poses of least lower bound.

        X is at least that order statistic over every pose, so every seed lies at a
        kept pose, the bound after seeding is at most X, and the cut never exceeds
        ``max(X, tol)``.  None: keep all.
        """
        K = R.shape[0]
        per_pose = A.g_radius.size * B.g_radius.size
        n_seed = min(SEED_GROUPS, per_pose * K)
        n_poses = -(-n_seed // per_pose)
        if n_poses >= K:
            return None
        near = np.argpartition(lb, n_poses - 1)[:n_poses]
        D, rsum = _Search(A, B, R[near], np.zeros(n_poses), None).groups()
        X = float(np.partition((D + rsum).reshape(-1), n_seed - 1)[n_seed - 1])
        return lb <= max(X, self.tol)

    def after_inside(self, any_inside: bool) -> bool:
        if any_inside:
            self.U = 0.0
        return any_inside and self.stop_at_zero

    def seed(self, s: _Search, D, rsum, lbg) -> bool:
        """The group triples of least upper bound, their best ``BATCH`` chunk triples exactly."""
        ubg = (D + rsum).reshape(-1)
        n_seed = min(SEED_GROUPS, ubg.size)
        seed = np.argpartition(ubg, n_seed - 1)[:n_seed]
        self.U = min(self.U, float(ubg[seed].min()))
        kg, ig, jg = np.unravel_index(seed, D.shape)
        k, i, j, lbs = s.expand(kg, ig, jg, np.inf)
        take = np.argsort(lbs)[:BATCH]
        self.found(s.evaluate(k[take], i[take], j[take], lbs[take]))
        return self.stop_at_zero and self.U == 0.0

    def group_bound(self, s: _Search):
        return self.cut()

    def triple_bound(self, s: _Search, kg):
        return self.cut()

    def window(self, s: _Search, k, lbs, pos):
        """The next run of candidates under the bound (sorted, so a prefix), or None: done."""
        bound = self.cut()
        if pos >= lbs.size or lbs[pos] > bound or (self.stop_at_zero and self.U == 0.0):
            return None
        end = max(pos + int(np.searchsorted(lbs[pos:pos + BATCH], bound, side="right")), pos + 1)
        return slice(pos, end), end

    def found(self, least: float) -> None:
        self.U = min(self.U, least)

    def stopped(self, exact: np.ndarray) -> np.ndarray:
        return np.where(exact == 0.0, 0.0, np.inf)

    def result(self, exact: np.ndarray) -> np.ndarray:
        if self.stop_at_zero and self.U == 0.0:        # stopped at an overlap seen in the loop
            return self.stopped(exact)
        return np.where(np.isfinite(exact), exact, max(self.U, self.tol) + 1e-9)


class PerPoseBound:
    """An upper bound per pose: the distance is exact at *every* pose.

    Each pose is seeded with the exact distance of its closest group pair, and a
    (pose, chunk pair) triple is evaluated only while its lower bound is below
    its own pose's best so far.  Use it where the whole clearance-against-angle
    curve matters, not only its minimum.

    Parameters
    ----------
    cap : ndarray (K,), optional
        Distances are only wanted below ``cap`` (poses whose distance is at
        least ``cap`` return ``cap``); it prunes like a known upper bound.
    seed_only : bool
        Stop after the inside tests and the seeds: an upper bound per pose.
    """

    def __init__(self, cap: np.ndarray | None = None, seed_only: bool = False):
        self.cap, self.seed_only = cap, seed_only

    def start(self, K: int) -> np.ndarray:
        return np.full(K, np.inf) if self.cap is None else np.array(self.cap, float)

    def keep(self, A: SweepShape, B: SweepShape, R: np.ndarray, lb: np.ndarray):
        """Poses whose lower bound is at most their cap (elsewhere nothing is evaluated:
        the cap is the result); None without a cap (every pose is seeded)."""
        return None if self.cap is None else lb <= self.start(R.shape[0])

    def after_inside(self, any_inside: bool) -> bool:
        return False

    def seed(self, s: _Search, D, rsum, lbg) -> bool:
        """Every chunk triple of each pose's group pair of least lower bound (marked done in lbg)."""
        K, ga, gb = lbg.shape
        ig, jg = np.unravel_index(lbg.reshape(K, -1).argmin(axis=1), (ga, gb))
        live = np.nonzero((s.exact > 0.0) & (lbg[np.arange(K), ig, jg] <= s.exact))[0]
        if live.size:
            ig, jg = ig[live], jg[live]
            s.evaluate(*s.expand(live, ig, jg, np.full(live.size, np.inf)))
            lbg[live, ig, jg] = np.inf
        return self.seed_only

    def group_bound(self, s: _Search):
        return s.exact[:, None, None]

    def triple_bound(self, s: _Search, kg):
        return s.exact[kg]

    def window(self, s: _Search, k, lbs, pos):
        """The next ``BATCH`` candidates, those still under their own pose's bound; None: done."""
        if pos >= lbs.size:
            return None
        sl = slice(pos, pos + BATCH)
        return np.nonzero(lbs[sl] <= s.exact[k[sl]])[0] + pos, pos + BATCH

    def found(self, least: float) -> None:
        pass

    def stopped(self, exact: np.ndarray) -> np.ndarray:
        return exact

    result = stopped
