"""The planting mechanism's vectorised evaluation: ``N`` designs judged against a case's
requirements in one pass (:func:`evaluate_planter`, the synthesis's hot path).

The tips at the targets come from the kinematics (:mod:`linkage.planter`); the swing,
the path's height and depth, the pitch curves' convexity and radii and the branch
clearance (:mod:`linkage.planter_clearance`) from one evaluation of the law on a shared
grid of idler angles.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geargen.pitch import pair_convexity, turn_samples
from geargen.transmission import TWO_PI
from linkage.planter import (DesignBatch, beak_axis_angle, hinge_A0, hole_width, planter_pose,
                             soil_frame, wrap_angle)
from linkage.planter_case import PlanterCase
from linkage.planter_clearance import planter_branch_clearance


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
    samples = flat.ravel()
    y0, y1, y2 = (sign * samples.take(base + j) for j in (lo, k, hi))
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
    for k, pair in enumerate(case.coincidences):
        laps = pair.laps or (None, None)
        p = soil_tip(pair.targets[0], laps[0])
        q = soil_tip(pair.targets[1], laps[1])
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
        attitude_errors[:, k] = np.degrees(np.abs(wrap_angle(axis[:, 0] - np.radians(req.angle))))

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

    # The other branch's arm against this one's beak, on every CLEARANCE_STRIDE-th
    # grid sample and refined about its minima (linkage.planter_clearance).
    branch_clearance = planter_branch_clearance(case, designs, law, grid, Phi, Phi_half)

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
        if case.depths and depth is not None else np.zeros((N, 0))   # (depths: y_low found)
    return PlanterMetrics(
        depth=depth, depth_errors=depth_errors, grid=(Phi, arm, law), A0=A0, tips=tips, housing_clearance=A0[:, 1] - designs.L1 - case.soil_y,
        branch_clearance=branch_clearance, deviations=deviations,
        deviation_sum=deviation_sum, position_errors=position_errors,
        coincidence_errors=coincidence_errors, height_margins=height_margins,
        attitude_errors=attitude_errors, swing=swing, swings=swings, height=height,
        convexity_sun=k_sun, convexity_idler=k_idler, rho_min_sun=rho_sun,
        rho_min_idler=rho_idler, min_ratio=min_ratio,
        hole_width=hole_width(designs, case, HOLE_SAMPLES, law) if with_hole else None)
