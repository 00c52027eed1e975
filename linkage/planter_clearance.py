"""The branch clearance of the planting mechanism: one beak's wedge against the other
branch's planting arm over a carrier turn, for ``N`` designs at once.

Both arms turn in one plane; a beak that sweeps through the other arm collides.  The
other branch is branch 1 half a carrier turn later, so the distance is sampled on the
evaluation's grid (every CLEARANCE_STRIDE-th sample, branch 2 interpolated), screened by
a bounding circle of the wedge and refined by exact states about the best samples
(:func:`planter_branch_clearance`; called by
:func:`linkage.planter_evaluation.evaluate_planter`).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from geargen.planar import point_segment_sq_xy
from geargen.transmission import TWO_PI, TransmissionLaw
from linkage.planter import DesignBatch, beak_axis_angle, cos_sin, wrap_angle
from linkage.planter_case import Beak, PlanterCase


def _grid_states_half_a_carrier_turn_later(Phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each grid sample, where branch 1 will be half a carrier turn later.

    ``Phi`` (N, M) is Phi on the uniform grid over [0, 2 pi).  Returns ``J`` (N, M),
    flat indices into the grid closed periodically to (N, M + 1) (see :func:`_closed`),
    and fractions ``f`` such that Phi at ``J + f`` equals ``Phi + pi`` (wrapping):
    branch 2's state by linear interpolation.
    """
    N, M = Phi.shape
    ext = _closed(Phi, TWO_PI)                                          # (N, M + 1), increasing
    # ... for a valid law.  An invalid one's (ratio <= 0 somewhere) is not, and one
    # unsorted row spoils the search of every later row of the flat array: so a
    # design's clearance would depend on its neighbours in the batch.  Each row is
    # searched in its increasing envelope, kept within its turn (valid rows unchanged).
    # (In place: a fresh array of the grid's size costs more than the arithmetic.)
    end = ext[:, -1:].copy()                                           # Phi(0) + 2 pi
    np.maximum.accumulate(ext, axis=1, out=ext)
    np.minimum(ext, end, out=ext)
    target = Phi + math.pi
    target -= TWO_PI * (target >= TWO_PI)
    np.clip(target, 0.0, TWO_PI, out=target)
    span = 2.0 * TWO_PI + 1.0                                          # rows never overlap
    offset = (np.arange(N) * span)[:, None]
    # The flat index of the interval holding each target.  np.interp finds it as a
    # fractional index; on increasing queries it searches from its last answer, a third
    # of the time of np.searchsorted.  The fraction itself is recomputed below, exactly.
    keys = np.add(ext, offset).ravel()
    q = np.interp(np.add(target, offset).ravel(), keys, _float_range(keys.size))
    base = np.arange(N)[:, None] * (M + 1)
    J = q.astype(np.intp).reshape(N, M)
    np.clip(J, base, base + (M - 1), out=J)
    flat = ext.ravel()
    lo, hi = flat.take(J), flat[1:].take(J)                            # J and J + 1
    with np.errstate(divide="ignore", invalid="ignore"):     # NaN: no valid mechanism
        np.subtract(target, lo, out=target)
        np.subtract(hi, lo, out=hi)
        return J, np.divide(target, hi, out=target)


@functools.lru_cache(maxsize=4)
def _float_range(size: int) -> np.ndarray:
    """0., 1., ... size - 1 as floats (read-only, made once per size)."""
    r = np.arange(size, dtype=float)
    r.flags.writeable = False
    return r


def _closed(v: np.ndarray, lap: float = 0.0) -> np.ndarray:
    """(N, M) samples over a turn -> (N, M + 1), the first sample repeated at the end
    (plus ``lap``), so interpolation between the last sample and the first needs no wrap."""
    return np.concatenate([v, v[:, :1] + lap if lap else v[:, :1]], axis=1)


def wedge_circle(length: float, width: float) -> tuple[float, float]:
    """Smallest circle holding the wedge: (its centre's distance from the tip along the
    axis, its radius), mm.  The wedge is isosceles: tip, and two corners ``width``
    apart at ``length`` behind it."""
    hw = 0.5 * width
    if hw >= length:                       # right or obtuse at the tip: the base's midpoint
        return length, hw
    s = (length * length + hw * hw) / (2.0 * length)   # circumcentre, on the axis
    return s, s


def _wedge_frame_values(a_xi, a_eta, b_xi, b_eta, length, width):
    """Smallest wedge-segment distance along axis 1, per design (N,), and (N, M) values
    that are the exact distance wherever it could be the minimum and a lower bound of it
    elsewhere; the segments' ends in the wedges' frames, (N, M) each.

    The wedge lies in a circle of fixed radius R about a point c on its axis, so
    ``d(wedge, seg) >= d(c, seg) - R``.  The exact distance at each design's sample of
    smallest ``d(c, seg)`` is an upper bound of the minimum; exact distances are then
    needed only at samples whose lower bound is below it -- about one in ten -- and
    the wedge's corners only there.  The minimum is the exact minimum over the samples.
    """
    s, R = wedge_circle(length, width)
    d = point_segment_sq_xy(s, 0.0, a_xi, a_eta, b_xi, b_eta)   # c = (s, 0) in the frame
    np.sqrt(d, out=d)
    N, M = d.shape
    ends = (a_xi.ravel(), a_eta.ravel(), b_xi.ravel(), b_eta.ravel())

    def exact(rows, cols):                               # flat takes: cheaper than [rows, cols]
        at = rows * M + cols
        return _wedge_frame_distance(*(v.take(at) for v in ends), length, width)
    first = np.argmin(d, axis=-1)
    best = exact(np.arange(N), first)
    values = np.subtract(d, R, out=d)
    values[np.arange(N), first] = best
    rows, cols = np.nonzero(values < best[:, None])     # NaN rows (invalid designs) stay NaN
    if rows.size:
        dist = exact(rows, cols)
        values[rows, cols] = dist
        # rows come sorted (row-major nonzero): one reduction per design that has any
        starts = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
        r = rows[starts]
        best[r] = np.minimum(best[r], np.minimum.reduceat(dist, starts))
    return best, values


def _wedge_frame_distance(a_xi, a_eta, b_xi, b_eta, length, width):
    """Exact distance from the wedge to the segment a-b given in the wedge's frame (tip
    at 0, xi along the axis towards the arm, the corners at (length, +-width/2)), all
    arrays of one shape.

    There the wedge is one fixed, symmetric triangle: the segment's ends' distances to
    it need one edge and half the base (by |eta|), the corners' distances to the
    segment share their offsets, and a segment that crosses the wedge with both ends
    outside crosses an edge between two corners it separates.  A third fewer
    operations than the general triangle-segment distance
    (:func:`geargen.planar.triangle_segment_distance`, which the tests compare it with).
    """
    L, hw = float(length), 0.5 * float(width)
    k = 1.0 / (L * L + hw * hw)

    def to_wedge(xi, eta):
        """Squared distance from the point to the wedge, and whether it is inside."""
        e = np.abs(eta)
        t = xi * (L * k)
        t += e * (hw * k)
        np.clip(t, 0.0, 1.0, out=t)
        dx = xi - t * L                                  # to the edge tip -> (L, hw)
        t *= hw
        dy = np.subtract(e, t, out=t)
        dx *= dx
        dy *= dy
        dx += dy
        base = np.subtract(e, hw, out=dy)                # to the base's half (L, 0..hw)
        np.maximum(base, 0.0, out=base)
        base *= base
        off = xi - L
        off *= off
        base += off
        inside = (xi <= L) & (e * L <= hw * xi)
        return np.minimum(dx, base, out=dx), inside

    d2, touching = to_wedge(a_xi, a_eta)
    db, inside_b = to_wedge(b_xi, b_eta)
    np.minimum(d2, db, out=d2)
    touching |= inside_b
    ex, ey = b_xi - a_xi, b_eta - a_eta                  # the segment
    corners = ((0.0, 0.0), (L, hw), (L, -hw))
    sides = []
    for vx, vy in corners:                               # which side of the segment
        side = ex * (vy - a_eta)
        side -= ey * (vx - a_xi)
        sides.append(side)
    cx, cy = (np.reshape([v[k] for v in corners], (3,) + (1,) * d2.ndim) for k in (0, 1))
    np.minimum(d2, point_segment_sq_xy(cx, cy, a_xi, a_eta, b_xi, b_eta).min(axis=0), out=d2)
    c0, c1, c2 = sides
    # both ends outside: the segment crosses the edge between two corners it separates
    # when its ends lie on either side of that edge (tip -> upper, base, lower -> tip)
    touching |= (c0 * c1 < 0) & ((hw * a_xi - L * a_eta) * (hw * b_xi - L * b_eta) < 0)
    touching |= (c1 * c2 < 0) & ((a_xi - L) * (b_xi - L) < 0)
    touching |= (c2 * c0 < 0) & ((hw * a_xi + L * a_eta) * (hw * b_xi + L * b_eta) < 0)
    np.sqrt(d2, out=d2)
    d2[touching] = 0.0
    return d2


@dataclass(frozen=True)
class _ArmFrame:
    """Per-design constants (N, 1) that put the other arm into the beak's wedge frame.

    In branch 1's carrier frame (the carrier arm along +x) the tip is t = (L1, 0) +
    L2 (cos, sin) rho1 and the beak axis u = (cos, sin)(rho1 + turn); the other arm runs
    from a = (-L1, 0) to b = a - R(rho2) m, m = (L2 - l cos turn, -l sin turn) the beak
    mount from the planet with the arm along +x (l the beak's length).  In the wedge's
    frame (xi = -(p - t).u, eta = (p - t) x u) the rotations cancel: a is (2 L1 u_x +
    L2 cos turn, -2 L1 u_y - L2 sin turn), and b is a plus m turned by D = rho1 - rho2
    and projected, (cD A + sD B, cD B - sD A), with A = m.(cos, sin) turn = L2 cos turn
    - l and B = (cos, sin) turn x m = -L2 sin turn: one cosine and sine each of
    rho1 + turn and D (tests: against the world-frame positions).
    """
    kappa: np.ndarray           # psi_b - psi_a + Phi(pi): rho = kappa - Phi(chi + pi)
    turn: np.ndarray            # the beak axis from the arm
    two_L1: np.ndarray
    L2_cos: np.ndarray
    L2_sin: np.ndarray
    mount_a: np.ndarray
    mount_b: np.ndarray

    @classmethod
    def of(cls, designs: DesignBatch, beak: Beak, kappa) -> "_ArmFrame":
        turn = beak_axis_angle(designs, beak, np.zeros((designs.size, 1)))
        L2 = designs.L2[:, None]
        L2_cos, L2_sin = L2 * np.cos(turn), L2 * np.sin(turn)
        return cls(kappa=kappa, turn=turn, two_L1=2.0 * designs.L1[:, None], L2_cos=L2_cos,
                   L2_sin=L2_sin, mount_a=L2_cos - beak.length, mount_b=-L2_sin)

    def ends(self, rho1: np.ndarray, D: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The other arm's ends a, b in the wedge's frame, (a_xi, a_eta, b_xi, b_eta), at
        arm angles rho1 (branch 1) and D = rho1 - rho2, (N, P) each."""
        P_ = rho1.shape[1]
        cu, su = cos_sin(np.concatenate([rho1 + self.turn, D], axis=1))
        ux, uy, cD, sD = cu[:, :P_], su[:, :P_], cu[:, P_:], su[:, P_:]
        a_xi = ux * self.two_L1
        a_xi += self.L2_cos
        a_eta = uy * -self.two_L1
        a_eta -= self.L2_sin
        b_xi = cD * self.mount_a
        b_xi += sD * self.mount_b
        b_xi += a_xi
        b_eta = cD * self.mount_b
        b_eta -= sD * self.mount_a
        b_eta += a_eta
        return a_xi, a_eta, b_xi, b_eta


#: The branch clearance is sampled on every CLEARANCE_STRIDE-th sample of the grid
#: (60 of 180, 6 deg apart) and refined around this many of each design's best
#: samples (by value less half the larger step to a neighbour; at least two samples
#: apart): exact states at half a clearance-grid step either side of each (the grid's
#: own values steer the search there); then, for the CLEARANCE_DESCENTS candidates
#: best so far, from the best of those five: four states an eighth of a step apart
#: either side of it; five states CLEARANCE_NARROWING times closer about the vertex of
#: their parabola; and last the vertex and the kink (a V's corner) those five point
#: at.  Branch 2 is solved by two Newton steps from the parabola through the
#: interpolated leads of the three samples.  The grid's best sample is always the
#: first candidate.  Against a 5760-sample exact reference refined 64x around its
#: minimum, on random designs (tests/test_planter_clearance_refined.py, seeds 3, 100,
#: 101, 102): -0.00007 to +0.0103 mm.
CLEARANCE_CANDIDATES = 3
CLEARANCE_FIRST = 5
CLEARANCE_NARROWING = 4
CLEARANCE_STRIDE = 3
CLEARANCE_DESCENTS = 2
_NEIGHBOURS = np.arange(-2, 3)          # a candidate's samples, taken out once picked


def _refined_clearance(case: PlanterCase, law, grid, values, lead, frame) -> np.ndarray:
    """Smallest wedge-to-other-arm distance on exact states near the grid's minima, (N,).

    ``values`` (N, M) are the grid's distances (exact where they could be the minimum,
    lower bounds elsewhere); ``lead(rows, cols)`` gives chi2 - chi in [0, 2 pi) at grid
    samples, branch 2's idler state ahead of branch 1's (by interpolation); ``frame`` is
    the designs' :class:`_ArmFrame`.  Around each
    candidate sample k the distance is taken at grid[k] +- h/2 (with the grid's values at
    grid[k] and grid[k] +- h, the five steer the search) and then, for the
    CLEARANCE_DESCENTS candidates best so far, from the best of those in two stages of
    finer states about where the last stage's states put the minimum, ending at the
    vertex of their parabola and at their kink (see :func:`_row_estimates`): it finds
    the continuum's minimum where the distance has one minimum within the window (near
    a minimum the closest features move smoothly, or change at a kink).  At each state
    branch 2 is solved from Phi(chi2) = Phi(chi) + pi by two Newton steps from the
    interpolated lead, and both poses come from the law.  Only these exact states
    count: every value is an exact distance at a real pair of states, so the result never reads
    less than the continuum's minimum (to the second Newton step's square, and to
    :func:`cos_sin`'s single precision: 1e-4 mm).

    Distances do not change under a rotation, so each state is taken in branch 1's
    carrier frame (the carrier arm A0 -> planet along +x): both planets are fixed there,
    at (+-L1, 0), and an arm's direction relative to its carrier arm is
    rho(x) = psi_b - psi_a + omega - Phi(x + pi); the other arm in the beak's wedge frame
    needs only rho1 and rho1 - rho2 (see :class:`_ArmFrame`).  Branch 2 is branch 1's
    frame at chi2 turned by pi, exactly: Phi(chi2) = Phi(chi) + pi.
    """
    N, M = values.shape
    h = TWO_PI / M
    kappa = frame.kappa
    rows = np.arange(N)[:, None]
    work = np.where(np.isnan(values), np.inf, values)
    grid_best = np.argmin(work, axis=-1)
    # A sample's score is its value less half its larger step to a neighbour: where the
    # other arm sweeps fast past the beak the distance dips steeply between samples.
    # (In place, periodic differences by slices: the grid's arrays are the hot path.)
    back = np.empty_like(work)                           # |work[k] - work[k - 1]|
    with np.errstate(invalid="ignore"):                  # inf - inf: no valid mechanism
        np.subtract(work[:, 1:], work[:, :-1], out=back[:, 1:])
        np.subtract(work[:, :1], work[:, -1:], out=back[:, :1])
    np.abs(back, out=back)
    step = np.empty_like(work)                           # ... and the one ahead
    np.maximum(back[:, :-1], back[:, 1:], out=step[:, :-1])
    np.maximum(back[:, -1:], back[:, :1], out=step[:, -1:])
    np.copyto(step, 0.0, where=~np.isfinite(step))
    step *= 0.5
    work -= step
    # The grid's own best sample is always a candidate: next to a lower bound (d - R) an
    # exact value shows a large step that is not the distance's, and outscores it.
    work[rows[:, 0], grid_best] = -np.inf
    picks = []
    for _ in range(CLEARANCE_CANDIDATES):
        k = np.argmin(work, axis=-1)
        picks.append(k)
        work[rows, (k[:, None] + _NEIGHBOURS) % M] = np.inf    # the next is another minimum
    k = np.stack(picks, axis=1)                          # (N, C)
    centre = grid[k]
    # lead at chi = centre + h s, s in [-1, 1]: interpolated at the three samples
    around = (k[:, None, :] + np.array([-1, 0, 1])[:, None]) % M       # (N, 3, C)
    l0, l1, l2 = np.moveaxis(lead(np.broadcast_to(rows[:, :, None], around.shape), around), 1, 0)
    l0, l2 = l1 + wrap_angle(l0 - l1), l1 + wrap_angle(l2 - l1)    # samples were wrapped into [0, 2 pi)
    # Newton starts from the parabola through the three leads (the linear lead was
    # farther off); on steep laws one step is still not enough (see `at` below).
    lead_slope, lead_curve = 0.5 * (l2 - l0), 0.5 * (l0 - 2.0 * l1 + l2)
    def at(s, cands):
        """Exact distances at chi = centre + h s, s (N, P), with ``cands`` = (centre, lead,
        its slope and curvature in s) of the same shape: each state's candidate."""
        c, b, slope, curve = cands
        chi = c + h * s
        chi2 = chi + (b + s * (slope + s * curve))       # the lead's parabola in s
        P_ = chi.shape[1]
        # one call of the law for branch 1 (Phi, Phi(chi + pi)) and Newton's first step
        Phi, ratio = law.derivatives(np.concatenate([chi, chi + math.pi, chi2], axis=1), (0, 1))
        target, Phi1h, Phi2 = Phi[:, :P_] + math.pi, Phi[:, P_:2 * P_], Phi[:, 2 * P_:]
        chi2 = np.clip(chi2 - (Phi2 - target) / ratio[:, 2 * P_:], chi, chi + TWO_PI)
        # A second Newton step shares its law evaluation with Phi(chi2 + pi), which
        # follows the step to first order (an error of the step's square): where the
        # law is steep the first step alone left branch 2 off its state (by up to
        # 0.24 mm of clearance, read too small, in 2000 designs of a run).
        Q, dQ = law.derivatives(np.concatenate([chi2, chi2 + math.pi], axis=1), (0, 1))
        shift = (target - Q[:, :P_]) / dQ[:, :P_]
        Phi2h = Q[:, P_:] + dQ[:, P_:] * shift
        # rho1 = kappa - Phi1h, and rho1 - rho2 = Phi2h - Phi1h
        return _wedge_frame_distance(*frame.ends(kappa - Phi1h, Phi2h - Phi1h),
                                     case.beak.length, case.beak.width)

    C = k.shape[1]
    cands: tuple[np.ndarray, ...] = (centre, l1, lead_slope, lead_curve)
    first = np.linspace(-1.0, 1.0, CLEARANCE_FIRST)
    # The grid's own samples (s = -1, 0, 1) steer the search with their values
    # (branch 2 interpolated there, or lower bounds); the states between are exact.
    new_s = first[1::2]
    d_new = at(np.repeat(new_s, C)[None, :],
               tuple(np.tile(v, new_s.size) for v in cands)).reshape(N, new_s.size, C)
    found = d_new.min(axis=(1, 2))                       # the best exact value so far
    d0 = np.empty((N, first.size, C))
    d0[:, 1::2] = d_new
    d0[:, 0::2] = values[rows[:, :, None], around]
    np.copyto(d0, np.inf, where=np.isnan(d0))
    j = np.argmin(d0, axis=1)                            # (N, C)
    best = np.take_along_axis(d0, j[:, None], axis=1)[:, 0]
    s = first[j]
    if CLEARANCE_DESCENTS < C:                           # descend from the best ones only
        keep = np.argsort(best, axis=1, kind="stable")[:, :CLEARANCE_DESCENTS]
        best, s = (np.take_along_axis(v, keep, axis=1) for v in (best, s))
        cands = tuple(np.take_along_axis(v, keep, axis=1) for v in cands)
        C = CLEARANCE_DESCENTS
    # Stage 1: the best state so far and four more, an eighth of a step apart.  Stage 2:
    # five states a 32nd apart about the vertex of stage 1's parabola (where a smooth
    # minimum is; the best state may sit at the edge of a narrower window about
    # itself).  Last: the vertex and the kink that stage 2's five states point at.
    # (Few calls of `at`, each with more states: a call's fixed cost is as large as
    # its states'.)
    ds = 0.5 / (CLEARANCE_FIRST - 1)
    d = at(np.concatenate([s + o * ds for o in (-2.0, -1.0, 1.0, 2.0)], axis=1),
           tuple(np.tile(v, 4) for v in cands)).reshape(N, 4, C)
    row = np.concatenate([d[:, :2], best[:, None], d[:, 2:]], axis=1)   # by s, ds apart
    centre = _row_estimates(row, s, ds)[0]
    ds /= CLEARANCE_NARROWING
    row = at(np.concatenate([centre + o * ds for o in (-2.0, -1.0, 0.0, 1.0, 2.0)], axis=1),
             tuple(np.tile(v, 5) for v in cands)).reshape(N, 5, C)
    found = np.minimum(found, np.minimum(d.min(axis=(1, 2)), row.min(axis=(1, 2))))
    last = np.concatenate(_row_estimates(row, centre, ds), axis=1)
    return np.minimum(found, at(last, tuple(np.tile(v, 2) for v in cands)).min(axis=-1))


def _row_estimates(row, centre, step):
    """Where the minimum is, from five distances ``row`` (N, 5, C) at centre + (-2..2)
    step (centre (N, C)): two estimates, (N, C) each.

    The vertex of the parabola through the squared distances of the best state and its
    neighbours (of the three outermost where the best is outermost), at most half a
    step beyond them: nearly the minimum where the closest features pass each other
    smoothly.  And the kink where they change (a V, its slopes unequal), which a
    parabola misses: of the two gaps next to the best, where two states lie either
    side, the corner of the lines through them where they make a V within the gap (the
    lower one where both do).  Where there is none of either, the best state.
    """
    N, R, C = row.shape
    j = np.argmin(row, axis=1)                                       # (N, C)
    flat = row.ravel()
    base = np.arange(N)[:, None] * (R * C) + np.arange(C)            # row[n, 0, c]
    y = [flat.take(base + np.minimum(np.maximum(j + o, 0), R - 1) * C) for o in range(-2, 3)]
    m = R // 2                                                       # the centre's index
    best_s = (j - m).astype(float)
    # the vertex, of the three about c = j moved inside
    c = np.minimum(np.maximum(j, 1), R - 2)
    fl, f0, fr = (np.square(flat.take(base + (c + o) * C)) for o in (-1, 0, 1))
    den = fl - 2.0 * f0 + fr
    mid = (c - m).astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = mid + 0.5 * (fl - fr) / den
    v = np.minimum(np.maximum(v, mid - 1.5), mid + 1.5)
    vertex = np.where((den > 0) & np.isfinite(v), v, best_s)
    # the kink, in the gap between states g and g + 1 (g = j - 1, then j)
    kink, low = best_s, np.full(j.shape, np.inf)
    for g, (y0, y1, y2, y3) in ((j - 1, y[0:4]), (j, y[1:5])):
        kl, kr = y1 - y0, y3 - y2                        # the lines' slopes, per step
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (y2 - y1 - kr) / (kl - kr)               # the corner, in steps from state g
            at_corner = y1 + kl * u
        ok = (g >= 1) & (g <= R - 3) & (kl < 0) & (kr > 0) & (u >= 0) & (u <= 1) & \
            (at_corner < low)
        kink = np.where(ok, g - m + u, kink)
        low = np.where(ok, at_corner, low)
    return centre + vertex * step, centre + kink * step


def planter_branch_clearance(case: PlanterCase, designs: DesignBatch, law: TransmissionLaw,
                             grid: np.ndarray,
                             Phi: np.ndarray, Phi_half: np.ndarray) -> np.ndarray:
    """Smallest distance over the cycle between one beak's wedge and the other branch's
    planting arm (its centreline, planet centre to beak mount), mm, (N,).

    ``grid`` (M,) is the evaluation's uniform grid of idler angles over [0, 2 pi) (M
    even, a multiple of CLEARANCE_STRIDE), ``Phi`` and ``Phi_half`` (N, M) the law's
    Phi(chi) and Phi(chi + pi) on it.  Sampled on every CLEARANCE_STRIDE-th sample,
    screened (:func:`_wedge_frame_values`) and refined about the best samples
    (:func:`_refined_clearance`).
    """
    # The other branch is branch 1 half a carrier turn later: interpolate on the grid.
    # Distances do not change under a rotation: each sample is taken in its carrier's
    # frame (A0 at 0, the carrier arm along +x), where both planets are fixed, at
    # (+-L1, 0), the arm points along rho = arm - carrier = psi_b - psi_a + omega
    # - Phi(chi + pi) and the other branch is this one at its own state, turned by pi.
    # Every CLEARANCE_STRIDE-th grid sample (see there).
    S = CLEARANCE_STRIDE
    half = grid.size // 2
    cgrid, cPhi = grid[::S], np.ascontiguousarray(Phi[:, ::S])        # the clearance's grid
    kappa = designs.psi_b[:, None] - designs.psi_a[:, None] + Phi[:, half:half + 1]  # grid[half] = pi
    rho = np.subtract(kappa, Phi_half[:, ::S])
    arm_frame = _ArmFrame.of(designs, case.beak, kappa)
    j0, f = _grid_states_half_a_carrier_turn_later(cPhi)
    # the other arm's angle half a carrier turn later, interpolated (rho falls by 2 pi a turn)
    flat = _closed(rho, -TWO_PI).ravel()
    later = flat[1:].take(j0)
    r0 = flat.take(j0)
    later -= r0
    later *= f
    later += r0
    coarse, values = _wedge_frame_values(*arm_frame.ends(rho, np.subtract(rho, later, out=later)),
                                         case.beak.length, case.beak.width)
    # The grid's minimum misses the continuum's (a kink where the closest features
    # change) by up to millimetres: refine it exactly around the best samples.
    grid_closed = np.append(cgrid, TWO_PI)
    M = cgrid.size

    def lead(r, c):
        """chi2 - chi in [0, 2 pi) at grid samples (r, c), branch 2 interpolated linearly."""
        j = j0[r, c] - r * (M + 1)                     # column in the closed grid
        chi2 = grid_closed[j] + f[r, c] * (grid_closed[j + 1] - grid_closed[j])
        return np.mod(chi2 - cgrid[c], TWO_PI)
    return np.minimum(coarse, _refined_clearance(case, law, cgrid, values, lead, arm_frame))
