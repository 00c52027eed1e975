"""Kinematic model of the single-row planetary non-circular gear planting mechanism.

SPEC §1 (seed 000, eq. 1-5 and 12, as corrected there).  The carrier turns
about the fixed hinge A0; in one row it carries the sun (fixed to the frame,
centre A0), an idler and a planet; the planet carries the planting arm of
length ``L2`` ending at the beak tip R::

    A0   = P1 - L1 u(psi_a) - L2 u(psi_b)
    R(x) = A0 + L1 u(psi_a + Phi(x)) + L2 u(psi_b + Phi(x) - beta(x))

Everything is vectorised over ``N`` designs (a :class:`DesignBatch`) and ``M``
idler angles.  Lengths are mm; the design dataclass holds degrees (the config's
units) and the batch radians (the maths' units).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from geargen.pitch import pair_convexity, turn_samples
from geargen.transmission import TWO_PI, within_turn, PeriodicSplineLaw, second_branch_chi  # noqa: F401 (re-exported)
from geargen.planar import point_segment_sq_xy

DEG = math.pi / 180.0


@dataclass(frozen=True)
class PlanterDesign:
    """One design, in the units of ``[planter.design]``.

    Attributes
    ----------
    L1, L2 : float
        Carrier arm A0 -> planet centre and planting arm planet centre -> tip (mm).
    psi_a, psi_b : float
        Carrier and planting-arm angles from +x at target 1 (deg).
    phi, chi : tuple of float
        Knots of the transmission function (deg), strictly increasing in (0, 360).
    """

    L1: float
    L2: float
    psi_a: float
    psi_b: float
    phi: tuple[float, ...]
    chi: tuple[float, ...]

    @property
    def center_distance(self) -> float:
        """Centre distance of both meshes, a = L1/2 (mm)."""
        return self.L1 / 2.0

    @property
    def knots(self) -> int:
        return len(self.phi)

    def law(self) -> PeriodicSplineLaw:
        """The transmission function phi(chi), radians."""
        return PeriodicSplineLaw(np.radians(self.chi), np.radians(self.phi))


@dataclass(frozen=True)
class DesignBatch:
    """``N`` designs with the same number of knots ``n``, in radians.

    Attributes
    ----------
    L1, L2, psi_a, psi_b : ndarray, shape (N,)
    phi, chi : ndarray, shape (N, n)
    """

    L1: np.ndarray
    L2: np.ndarray
    psi_a: np.ndarray
    psi_b: np.ndarray
    phi: np.ndarray
    chi: np.ndarray

    @classmethod
    def of(cls, *designs: PlanterDesign) -> "DesignBatch":
        return cls(L1=np.array([d.L1 for d in designs], float),
                   L2=np.array([d.L2 for d in designs], float),
                   psi_a=np.radians([d.psi_a for d in designs]),
                   psi_b=np.radians([d.psi_b for d in designs]),
                   phi=np.radians([d.phi for d in designs]),
                   chi=np.radians([d.chi for d in designs]))

    @property
    def size(self) -> int:
        return self.L1.shape[0]

    def design(self, k: int) -> PlanterDesign:
        """Design ``k`` back in config units."""
        return PlanterDesign(L1=float(self.L1[k]), L2=float(self.L2[k]),
                             psi_a=float(np.degrees(self.psi_a[k])),
                             psi_b=float(np.degrees(self.psi_b[k])),
                             phi=tuple(float(v) for v in np.degrees(self.phi[k])),
                             chi=tuple(float(v) for v in np.degrees(self.chi[k])))

    def law(self) -> PeriodicSplineLaw:
        return PeriodicSplineLaw(self.chi, self.phi)


# --------------------------------------------------------------------------- requirements
@dataclass(frozen=True)
class PositionTarget:
    """Tip at ``target`` should be at (x, y); in the soil frame x is shifted by the travel."""
    target: int
    x: float
    y: float
    frame: str = "machine"          # "machine" or "soil"
    role: str = "objective"         # "objective" (summed into the deviation) or "constraint"
    tolerance: float = 0.0          # mm, for a constraint
    lap: int | None = None          # revolution of the soil shift; None: from the in-soil segment


@dataclass(frozen=True)
class HeightTarget:
    """Tip at ``target`` must reach at least ``y_min`` (a one-sided constraint)."""
    target: int
    y_min: float


@dataclass(frozen=True)
class CoincideTarget:
    """Tips at two targets must coincide in the soil frame (a narrow hole)."""
    targets: tuple[int, int]
    role: str = "objective"
    tolerance: float = 0.0
    laps: tuple[int, int] | None = None


@dataclass(frozen=True)
class AttitudeTarget:
    """Beak axis direction at ``target`` (deg from +x)."""
    target: int
    angle: float
    role: str = "constraint"
    tolerance: float = 5.0          # deg, for a constraint


@dataclass(frozen=True)
class SwingLimit:
    """Range of the arm's absolute angle over a segment of targets (deg)."""
    segment: tuple[int, int]
    role: str = "objective"
    max: float = 180.0              # deg, for a constraint


@dataclass(frozen=True)
class DepthTarget:
    """Planting depth: the deepest point of the tip below the soil line should be ``depth`` (mm)."""
    depth: float
    role: str = "constraint"
    tolerance: float = 5.0          # mm, for a constraint


@dataclass(frozen=True)
class ReleaseRequirement:
    """The pot released at depth and left standing (SPEC §1c; judged by linkage.process).

    On whenever there is a duckbill (the case's ``release`` None means these defaults).
    ``depth``: the planting depth (tip depth at release) must be at least this (mm);
    None: the ``depth`` requirement's depth, or no depth limit without one.
    ``bottom_tolerance``: release at most this high above the path's lowest point (mm).
    ``clearance``: both jaws at least this far from the released pot (mm).
    ``max_tip_speed``: the tip's horizontal soil speed at release at most this (mm/s).
    """
    depth: float | None = None
    bottom_tolerance: float = 5.0
    clearance: float = 1.0
    max_tip_speed: float | None = None

    def required_depth(self, case: "PlanterCase") -> float | None:
        if self.depth is not None:
            return self.depth
        return max((r.depth for r in case.depths), default=None)


@dataclass(frozen=True)
class Beak:
    """Wedge in the plane of motion: tip at R, ``width`` across at ``length`` from the tip.

    ``attitude`` is the direction (deg from +x) from the arm towards the tip at
    target 1; the mounting angle to the arm follows from it.
    """
    width: float = 45.0
    length: float = 90.0
    attitude: float = -90.0


@dataclass(frozen=True)
class PlanterCase:
    """The working requirements: everything of ``[planter]`` except the design."""
    planting_point: tuple[float, float] = (65.5, -278.0)
    S0: float = 180.0
    travel_direction: tuple[float, float] = (-1.0, 0.0)
    soil_y: float = -198.0
    in_soil: tuple[int, int] = (4, 2)
    beak: Beak = field(default_factory=Beak)
    positions: tuple[PositionTarget, ...] = ()
    heights: tuple[HeightTarget, ...] = ()
    coincidences: tuple[CoincideTarget, ...] = ()
    attitudes: tuple[AttitudeTarget, ...] = ()
    swing_limits: tuple[SwingLimit, ...] = ()
    depths: tuple[DepthTarget, ...] = ()
    #: "cw" (seed 000 Table 1: enters at in_soil[1], leaves at in_soil[0]) or "ccw"
    #: (time runs with chi); the soil-frame curve is the same (linkage.process).
    carrier_sense: str = "cw"
    release: ReleaseRequirement | None = None     # None: the defaults (always judged)

    @property
    def plant_spacing(self) -> float:
        """Two beaks plant twice per revolution of the carrier."""
        return self.S0 / 2.0

    def soil_lap(self, target: int) -> int:
        """Revolution (0 or -1) of a target's soil-frame shift.

        Targets in the in-soil segment that come before the seam were reached
        in the previous revolution of the carrier, measured from target 1.
        """
        start, end = self.in_soil
        if start > end and target >= start and target != 1:
            return -1
        return 0


# --------------------------------------------------------------------------- kinematics
def _u(theta):
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def hinge_A0(designs: DesignBatch, planting_point) -> np.ndarray:
    """Fixed hinge A0 (mm), shape (N, 2) (seed eq. 4)."""
    p1 = np.asarray(planting_point, float)
    return p1 - designs.L1[:, None] * _u(designs.psi_a) - designs.L2[:, None] * _u(designs.psi_b)


@dataclass(frozen=True)
class PlanterPose:
    """State of every design at idler angles ``chi`` (arrays (N, M) unless noted).

    Attributes
    ----------
    chi : idler angle relative to the carrier (rad).
    Phi : carrier turn from target 1 (rad); the carrier angle is psi_a + Phi.
    beta : planet turn relative to the carrier (rad).
    arm_angle : absolute angle of the planting arm, psi_b + Phi - beta (rad).
    planet : planet centre (mm), (N, M, 2).
    tip : beak tip R (mm), (N, M, 2).
    """
    chi: np.ndarray
    Phi: np.ndarray
    beta: np.ndarray
    arm_angle: np.ndarray
    planet: np.ndarray
    tip: np.ndarray


def _carrier_and_arm(designs: DesignBatch, chi, law):
    """(chi, Phi, beta, carrier angle, arm angle), each (N, M): angles only, no positions."""
    chi = np.broadcast_to(np.asarray(chi, float), (designs.size,) + np.shape(chi)[-1:]) \
        if np.ndim(chi) <= 1 else np.asarray(chi, float)
    # one law evaluation for Phi(chi), Phi(chi + pi) and omega = Phi(pi): beta
    M = chi.shape[-1]
    both = law.phi(np.concatenate([chi, chi + math.pi, np.full(chi.shape[:-1] + (1,), math.pi)],
                                  axis=-1))
    Phi = both[..., :M]
    beta = both[..., M:2 * M] - both[..., 2 * M:]
    carrier = designs.psi_a[:, None] + Phi
    arm = designs.psi_b[:, None] + Phi - beta
    return chi, Phi, beta, carrier, arm


def planter_pose(designs: DesignBatch, planting_point, chi, law=None) -> PlanterPose:
    """Branch-1 pose at idler angles ``chi`` (rad), shape (M,) or (N, M) (seed eq. 5)."""
    law = law if law is not None else designs.law()
    chi, Phi, beta, carrier, arm = _carrier_and_arm(designs, chi, law)
    a0 = hinge_A0(designs, planting_point)[:, None, :]
    planet = a0 + designs.L1[:, None, None] * _u(carrier)
    tip = planet + designs.L2[:, None, None] * _u(arm)
    return PlanterPose(chi=chi, Phi=Phi, beta=beta, arm_angle=arm, planet=planet, tip=tip)


def soil_frame(points, Phi, S0, travel_direction) -> np.ndarray:
    """Machine-frame points (..., 2) at carrier turns Phi (...) seen from the soil."""
    d = np.asarray(travel_direction, float)
    d = d / np.linalg.norm(d)
    return points + (S0 * np.asarray(Phi)[..., None] / TWO_PI) * d


def segment_chi(designs: DesignBatch, segment, samples: int) -> np.ndarray:
    """Idler angles (N, samples) running from one target to another.

    Targets are numbered 1..n+1 with target 1 at chi = 0 and target j at knot
    j-1; a segment from a later to an earlier target runs through the seam.
    """
    start, end = segment
    N = designs.size
    knots = np.concatenate([np.zeros((N, 1)), designs.chi], axis=1)
    lo, hi = knots[:, start - 1], knots[:, end - 1]
    lo = np.where(start > end, lo - TWO_PI, lo) if start != end else lo
    if start == end:
        hi = lo + TWO_PI
    s = np.linspace(0.0, 1.0, samples)
    return lo[:, None] + (hi - lo)[:, None] * s


def beak_corners(designs: DesignBatch, beak: Beak, pose: PlanterPose) -> np.ndarray:
    """Wedge vertices (tip, two rear corners), shape (N, M, 3, 2)."""
    axis = _u(beak_axis_angle(designs, beak, pose.arm_angle))       # from arm towards tip
    normal = np.stack([-axis[..., 1], axis[..., 0]], axis=-1)
    rear = pose.tip - beak.length * axis
    half = 0.5 * beak.width * normal
    return np.stack([pose.tip, rear + half, rear - half], axis=-2)


def beak_axis_angle(designs: DesignBatch, beak: Beak, arm_angle) -> np.ndarray:
    """Direction (rad) from the arm towards the tip; equals ``beak.attitude`` at target 1."""
    return arm_angle - designs.psi_b[:, None] + beak.attitude * np.pi / 180.0


def hole_width(designs: DesignBatch, case: PlanterCase, samples: int = 1440, law=None) -> np.ndarray:
    """Span along the soil line, in the soil frame, of all the beak cuts below it (mm), (N,).

    The wedge is clipped against the half-plane below the soil line at each
    sample; the soil-frame x extent of all clipped pieces is the hole.
    """
    law = law if law is not None else designs.law()
    # One turn centred on the in-soil segment, so the travel shift is continuous
    # while the beak is in the soil (it passes the seam at target 1).
    seg = segment_chi(designs, case.in_soil, 2)
    centre = seg.mean(axis=-1, keepdims=True)
    chi = centre - np.pi + turn_samples(samples)[None, :]
    pose = planter_pose(designs, case.planting_point, chi, law)
    tri = beak_corners(designs, case.beak, pose)                      # (N, M, 3, 2)
    tri = soil_frame(tri, pose.Phi[..., None], case.S0, case.travel_direction)
    x, y = tri[..., 0], tri[..., 1]
    below = y < case.soil_y
    cand_lo = np.where(below, x, np.inf).min(axis=-1)
    cand_hi = np.where(below, x, -np.inf).max(axis=-1)
    x2, y2 = np.roll(x, -1, axis=-1), np.roll(y, -1, axis=-1)
    crosses = (y - case.soil_y) * (y2 - case.soil_y) < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (case.soil_y - y) / (y2 - y)
    xc = x + t * (x2 - x)
    cand_lo = np.minimum(cand_lo, np.where(crosses, xc, np.inf).min(axis=-1))
    cand_hi = np.maximum(cand_hi, np.where(crosses, xc, -np.inf).max(axis=-1))
    lo, hi = cand_lo.min(axis=-1), cand_hi.max(axis=-1)
    return np.where(np.isfinite(lo) & np.isfinite(hi), hi - lo, 0.0)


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
    e2 = ex * ex
    e2 += ey * ey
    np.maximum(e2, 1e-300, out=e2)
    sides = []
    for vx, vy in ((0.0, 0.0), (L, hw), (L, -hw)):       # each corner to the segment
        wx, wy = vx - a_xi, vy - a_eta
        side = ex * wy
        side -= ey * wx
        sides.append(side)
        t = wx * ex
        t += wy * ey
        t /= e2
        np.clip(t, 0.0, 1.0, out=t)
        wx -= t * ex
        wy -= t * ey
        wx *= wx
        wy *= wy
        wx += wy
        np.minimum(d2, wx, out=d2)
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

    def ends(self, rho1, D):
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
    l0, l2 = l1 + _wrap(l0 - l1), l1 + _wrap(l2 - l1)    # samples were wrapped into [0, 2 pi)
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
    cands = (centre, l1, lead_slope, lead_curve)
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
    step = 0.5 / (CLEARANCE_FIRST - 1)
    d = at(np.concatenate([s + o * step for o in (-2.0, -1.0, 1.0, 2.0)], axis=1),
           tuple(np.tile(v, 4) for v in cands)).reshape(N, 4, C)
    row = np.concatenate([d[:, :2], best[:, None], d[:, 2:]], axis=1)   # by s, step apart
    centre = _row_estimates(row, s, step)[0]
    step /= CLEARANCE_NARROWING
    row = at(np.concatenate([centre + o * step for o in (-2.0, -1.0, 0.0, 1.0, 2.0)], axis=1),
             tuple(np.tile(v, 5) for v in cands)).reshape(N, 5, C)
    found = np.minimum(found, np.minimum(d.min(axis=(1, 2)), row.min(axis=(1, 2))))
    last = np.concatenate(_row_estimates(row, centre, step), axis=1)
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


# --------------------------------------------------------------------------- metrics
@dataclass(frozen=True)
class PlanterMetrics:
    """Everything the analysis and the synthesis judge a design by (arrays over N designs).

    Attributes
    ----------
    A0 : (N, 2) fixed hinge (mm).
    tips : (N, n+1, 2) tip at each target's knot, target 1 first (mm).
    deviations : (N, n+1) distance of each tip from its position target (mm); NaN where none.
    deviation_sum : (N,) sum of the position and coincidence errors that are objectives (mm).
    position_errors, coincidence_errors : (N, P), (N, C) per requirement (mm).
    height_margins : (N, H) tip y minus the required y_min (mm); negative is a violation.
    attitude_errors : (N, A) |beak axis - required| (deg).
    swing : (N,) range of the arm's absolute angle over the in-soil segment (deg).
    swings : (N, S) the same over each swing requirement's segment (deg).
    height : (N,) or None, vertical extent of the static trajectory (mm).
    convexity_sun, convexity_idler : (N,) convexity value k of each pitch curve.
    rho_min_sun, rho_min_idler : (N,) or None, smallest convex radius of curvature (mm).
    min_ratio : (N,) smallest phi'(chi) over the turn; the design is valid only if > 0.
    hole_width : (N,) or None, hole span in the soil frame (mm).
    housing_clearance : (N,) lowest point of the planet centres' circle above the soil line
        (mm); the gearbox must stay out of the soil.
    branch_clearance : (N,) smallest distance over the cycle between one beak's wedge and
        the other branch's planting arm (its centreline, planet centre to beak mount), mm.
        Both arms turn in one plane; a beak that sweeps through the other arm collides.
    """
    A0: np.ndarray
    tips: np.ndarray
    deviations: np.ndarray
    deviation_sum: np.ndarray
    position_errors: np.ndarray
    coincidence_errors: np.ndarray
    height_margins: np.ndarray
    attitude_errors: np.ndarray
    swing: np.ndarray
    swings: np.ndarray
    height: np.ndarray | None
    convexity_sun: np.ndarray
    convexity_idler: np.ndarray
    rho_min_sun: np.ndarray | None
    rho_min_idler: np.ndarray | None
    min_ratio: np.ndarray
    hole_width: np.ndarray | None
    housing_clearance: np.ndarray
    branch_clearance: np.ndarray
    depth: np.ndarray | None = None          # (N,) deepest tip point below the soil line (mm)
    depth_errors: np.ndarray | None = None   # (N, D) |depth - required| per depth requirement
    grid: tuple | None = None                # Phi, arm angle (N, GRID_SAMPLES) from chi 0; the law

    @property
    def convexity(self) -> np.ndarray:
        """The worse of the two pitch curves' convexity values, (N,)."""
        return np.minimum(self.convexity_sun, self.convexity_idler)


#: One grid of idler angles over the turn serves the pitch curves, the path, the
#: swing (the half-turn shift of beta is a roll of the grid, so it must be even) and,
#: on every CLEARANCE_STRIDE-th sample, the branch clearance.
#: Sampled extremes of smooth curves are refined by a parabola through the three
#: samples around them; curvature minima also look at both sides of
#: each knot, where it jumps.
GRID_SAMPLES = 180
HOLE_SAMPLES = 1440
PITCH_STRIDE = 2   # the pitch curves' curvature on every second grid sample
KNOT_SIDE = 1e-9   # rad: evaluates the left-hand piece at a knot


def refined_extreme(values: np.ndarray, kind: str = "max", periodic: bool = True,
                    mask: np.ndarray | None = None, refine: np.ndarray | None = None
                    ) -> np.ndarray:
    """Extreme of uniformly sampled smooth curves along the last axis, (N, M) -> (N,).

    A parabola through the extreme sample and its neighbours gives the
    continuum's extreme to third order in the spacing.  With ``mask`` only the
    samples where it is true count, and only neighbours inside it refine;
    ``refine`` (same shape) says at which samples the curve is smooth enough to.
    """
    # Only the three samples around the extreme are gathered (flat takes; the
    # sign flip of a minimum is applied to them, not to the whole array).
    sign = 1.0 if kind == "max" else -1.0
    if mask is not None:
        values = np.where(mask, values, -np.inf if kind == "max" else np.inf)
    m = values.shape[-1]
    flat = values.reshape(-1, m)
    k = np.argmax(flat, axis=-1) if kind == "max" else np.argmin(flat, axis=-1)
    if periodic:
        lo, hi = k - 1, k + 1
        lo[lo < 0] += m
        hi[hi >= m] -= m
    else:
        lo, hi = np.maximum(k - 1, 0), np.minimum(k + 1, m - 1)
    base = np.arange(flat.shape[0]) * m
    flat = flat.ravel()
    y0, y1, y2 = (sign * flat.take(base + j) for j in (lo, k, hi))
    curv = y0 - 2.0 * y1 + y2
    interior = (curv < 0) & np.isfinite(curv) & (lo != k) & (hi != k)
    if refine is not None:
        interior &= refine.reshape(-1, m).ravel().take(base + k)
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(interior, 0.5 * (y0 - y2) / np.where(interior, curv, 1.0), 0.0)
        best = np.where(interior, y1 - 0.25 * (y0 - y2) * delta, y1)
    best = np.maximum(best, y1).reshape(values.shape[:-1])
    return best if kind == "max" else -best


def _min_convex_radius(grid_curvature, knot_curvature, smooth) -> np.ndarray:
    """1 / largest curvature (mm), from the refined grid and both sides of the knots."""
    kmax = np.maximum(refined_extreme(grid_curvature, "max", refine=smooth),
                      knot_curvature.max(axis=-1))
    with np.errstate(divide="ignore"):
        return np.where(kmax > 0, 1.0 / np.where(kmax > 0, kmax, 1.0), np.inf)


def _wrap(angle):
    return (angle + np.pi) % TWO_PI - np.pi


def cos_sin(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin (float64 arrays) taken in single precision after a double-precision
    reduction into one turn: within 3e-7 (tested), 1e-4 mm on a 300 mm arm, at a
    seventh (the refinement's small arrays) to a third (the grid's) of double
    precision's cost here (numpy's float64 sine is not vectorised on this build); for
    the clearance's geometry only, where millimetres are judged."""
    a = within_turn(angle).astype(np.float32)
    return np.cos(a).astype(float), np.sin(a, out=a).astype(float)


def evaluate_planter(case: PlanterCase, designs: DesignBatch, with_hole: bool = True,
                     with_path: bool = True, with_radius: bool = True) -> PlanterMetrics:
    """Judge ``N`` designs against the case's requirements in one vectorised pass.

    The metrics no requirement needs are optional (None when not asked for): the hole
    width, the path's height (the depth is computed whenever the case requires one)
    and the pitch curves' smallest radii of curvature.  The synthesis asks only for
    what its objectives and constraints read: on its hot path each costs as much as
    a tenth of the evaluation.
    """
    law = designs.law()
    N, n = designs.chi.shape
    targets = n + 1
    for req in case.positions + case.heights + case.attitudes:
        if not 1 <= req.target <= targets:
            raise ValueError(f"target {req.target} outside 1..{targets}")
    knots = np.concatenate([np.zeros((N, 1)), designs.chi], axis=1)
    at_knots = planter_pose(designs, case.planting_point, knots, law)
    tips = at_knots.tip

    def soil_tip(target, lap):
        lap = case.soil_lap(target) if lap is None else lap
        Phi = at_knots.Phi[:, target - 1] + lap * TWO_PI
        return soil_frame(tips[:, target - 1], Phi, case.S0, case.travel_direction)

    deviations = np.full((N, targets), np.nan)
    deviations[:, 0] = np.linalg.norm(tips[:, 0] - np.asarray(case.planting_point), axis=-1)
    position_errors = np.zeros((N, len(case.positions)))
    for k, req in enumerate(case.positions):
        where = soil_tip(req.target, req.lap) if req.frame == "soil" else tips[:, req.target - 1]
        position_errors[:, k] = np.linalg.norm(where - np.array([req.x, req.y]), axis=-1)
        deviations[:, req.target - 1] = position_errors[:, k]
    coincidence_errors = np.zeros((N, len(case.coincidences)))
    for k, req in enumerate(case.coincidences):
        laps = req.laps or (None, None)
        p = soil_tip(req.targets[0], laps[0])
        q = soil_tip(req.targets[1], laps[1])
        coincidence_errors[:, k] = np.linalg.norm(p - q, axis=-1)
    deviation_sum = sum((position_errors[:, k] for k, r in enumerate(case.positions)
                         if r.role == "objective"), np.zeros(N))
    deviation_sum = deviation_sum + sum((coincidence_errors[:, k] for k, r in
                                         enumerate(case.coincidences) if r.role == "objective"),
                                        np.zeros(N))
    height_margins = np.stack([tips[:, r.target - 1, 1] - r.y_min for r in case.heights],
                              axis=-1) if case.heights else np.zeros((N, 0))
    attitude_errors = np.zeros((N, len(case.attitudes)))
    for k, req in enumerate(case.attitudes):
        axis = beak_axis_angle(designs, case.beak, at_knots.arm_angle[:, req.target - 1:req.target])
        attitude_errors[:, k] = np.degrees(np.abs(_wrap(axis[:, 0] - np.radians(req.angle))))

    # Everything else from one evaluation of the law on a shared grid.
    grid = turn_samples(GRID_SAMPLES)
    half = GRID_SAMPLES // 2
    Phi, i, di, ddi = law.derivatives(grid, (0, 1, 2, 3))
    Phi_half = np.concatenate([Phi[:, half:], Phi[:, :half] + TWO_PI], axis=1)  # Phi(chi + pi)
    arm = designs.psi_b[:, None] + Phi - (Phi_half - Phi[:, half:half + 1])     # grid[half] = pi

    def swing_over(segment):
        start, end = segment
        lo, hi = knots[:, start - 1:start], knots[:, end - 1:end]
        inside = ((grid >= lo) | (grid <= hi)) if start > end else ((grid >= lo) & (grid <= hi))
        ends = at_knots.arm_angle[:, [start - 1, end - 1]]
        top = np.maximum(refined_extreme(arm, "max", mask=inside), ends.max(axis=1))
        bottom = np.minimum(refined_extreme(arm, "min", mask=inside), ends.min(axis=1))
        return np.degrees(top - bottom)

    swing = swing_over(case.in_soil)
    swings = np.stack([swing if tuple(s.segment) == tuple(case.in_soil) else swing_over(s.segment)
                       for s in case.swing_limits], axis=-1) if case.swing_limits \
        else np.zeros((N, 0))
    # The path's height needs only the sines of both arms on the grid (in place: the
    # grid's arrays are the synthesis's hot path, and a sine costs as much as a dozen
    # multiplications).
    L1, L2 = designs.L1[:, None], designs.L2[:, None]
    height = y_low = None
    if with_path or case.depths:
        y = np.add(designs.psi_a[:, None], Phi)
        np.sin(y, out=y)
        y *= L1
        y += L2 * np.sin(arm)
        y_low = refined_extreme(y, "min")
        height = refined_extreme(y, "max") - y_low                    # A0's y cancels

    # The other branch is branch 1 half a carrier turn later: interpolate on the grid.
    # Distances do not change under a rotation: each sample is taken in its carrier's
    # frame (A0 at 0, the carrier arm along +x), where both planets are fixed, at
    # (+-L1, 0), the arm points along rho = arm - carrier = psi_b - psi_a + omega
    # - Phi(chi + pi) and the other branch is this one at its own state, turned by pi.
    # Every CLEARANCE_STRIDE-th grid sample (see there).
    S = CLEARANCE_STRIDE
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
    branch_clearance = np.minimum(coarse, _refined_clearance(
        case, law, cgrid, values, lead, arm_frame))

    with np.errstate(divide="ignore", invalid="ignore"):
        # The curvatures are smooth between knots (whose both sides are taken exactly
        # below) and their extremes refined: every second sample suffices.
        e = slice(None, None, PITCH_STRIDE)
        sun, idler = pair_convexity(i[:, e], di[:, e], ddi[:, e])
        # r'' involves the spline's third derivative, which jumps at its knots: the
        # curvature jumps there, so both one-sided values count.
        sides = np.concatenate([knots, knots - KNOT_SIDE], axis=1)
        i_k = law.derivatives(sides, (1, 2, 3))
        sun_k, idler_k = pair_convexity(*i_k)
        # Refine grid minima only where the three samples lie on one spline piece.
        piece = np.zeros(sun.shape, dtype=np.int8)
        for j in range(n):
            piece += grid[e] >= designs.chi[:, j:j + 1]
        smooth = np.roll(piece, 1, axis=1) == np.roll(piece, -1, axis=1)
        k_sun = np.minimum(refined_extreme(sun, "min", refine=smooth), sun_k.min(axis=-1))
        k_idler = np.minimum(refined_extreme(idler, "min", refine=smooth),
                             idler_k.min(axis=-1))
        rho_sun = rho_idler = None
        if with_radius:                                  # curvature = 2 k / a, a = L1 / 2
            to_curvature = (4.0 / designs.L1)[:, None]
            rho_sun = _min_convex_radius(sun * to_curvature, sun_k * to_curvature, smooth)
            rho_idler = _min_convex_radius(idler * to_curvature, idler_k * to_curvature,
                                           smooth)
    min_ratio = np.minimum(i.min(axis=-1), i_k[0].min(axis=-1))
    A0 = hinge_A0(designs, case.planting_point)
    # planting depth: the lowest tip below the soil
    depth = None if y_low is None else case.soil_y - (A0[:, 1] + y_low)
    depth_errors = np.stack([np.abs(depth - r.depth) for r in case.depths], axis=-1) \
        if case.depths else np.zeros((N, 0))
    return PlanterMetrics(
        depth=depth, depth_errors=depth_errors, grid=(Phi, arm, law), A0=A0, tips=tips, housing_clearance=A0[:, 1] - designs.L1 - case.soil_y,
        branch_clearance=branch_clearance, deviations=deviations,
        deviation_sum=deviation_sum, position_errors=position_errors,
        coincidence_errors=coincidence_errors, height_margins=height_margins,
        attitude_errors=attitude_errors, swing=swing, swings=swings, height=height,
        convexity_sun=k_sun, convexity_idler=k_idler, rho_min_sun=rho_sun,
        rho_min_idler=rho_idler, min_ratio=min_ratio,
        hole_width=hole_width(designs, case, HOLE_SAMPLES, law) if with_hole else None)
