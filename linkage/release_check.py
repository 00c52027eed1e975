"""The release of one design checked densely: the reference the surrogate is judged by.

The same process as :mod:`linkage.release_surrogate` (release at the path's lowest
point, the jaws opening with the rise law over the plan's rise of cam angle, the pot
standing at its landing point), computed independently of it for one design at a
time: the lowest point by a bounded scalar search, the window by a root of the tip's
height, ``WINDOW_SAMPLES`` poses per exit and the exact distance between the pot's
outline and both jaws' face sheets (:func:`geargen.planar.triangle_segment_distance`,
0 where they meet).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from geargen.planar import triangle_segment_distance
from geargen.transmission import TWO_PI
from linkage.cam_laws import motion_law
from linkage.duckbill import beak_frame
from linkage.planter import DesignBatch, PlanterCase, PlanterDesign, planter_pose, soil_frame
from linkage.release_surrogate import SENSES, TOP_MARGIN, ReleasePlan

WINDOW_SAMPLES = 801
TURN_SAMPLES = 2880


@dataclass(frozen=True)
class ReleaseCheck:
    """One design's release (mm, rad); clearance per exit in SENSES order."""
    chi: float
    depth: float
    above_bottom: float
    clearance: tuple[float, float]

    @property
    def sense(self) -> int:
        return SENSES[0] if self.clearance[0] >= self.clearance[1] else SENSES[1]

    @property
    def best_clearance(self) -> float:
        return max(self.clearance)

    def misses(self, plan: ReleasePlan) -> dict[str, float]:
        """Requirement -> how much it is missed by (mm; <= 0 met)."""
        r = plan.requirement
        return {"depth": r.depth - self.depth,
                "bottom": self.above_bottom - r.bottom_tolerance,
                "clearance": r.margin - self.best_clearance}

    def passes(self, plan: ReleasePlan) -> bool:
        return all(v <= 1e-9 for v in self.misses(plan).values())


def check_release(plan: ReleasePlan, case: PlanterCase, design: PlanterDesign) -> ReleaseCheck:
    """The release of ``design``, densely."""
    batch = DesignBatch.of(design)
    law = batch.law()

    def pose(c):
        return planter_pose(batch, case.planting_point, np.atleast_1d(c), law)

    def tip_y(c):
        return pose(c).tip[0, :, 1]
    grid = np.linspace(0.0, TWO_PI, TURN_SAMPLES, endpoint=False)
    y = tip_y(grid)
    k = int(np.argmin(y))
    step = grid[1]
    low = minimize_scalar(lambda c: float(tip_y(c)[0]), bounds=(grid[k] - step, grid[k] + step),
                          method="bounded", options={"xatol": 1e-10})
    chi_r = float(low.x) if low.fun <= y[k] else float(grid[k])
    y_r = float(tip_y(chi_r)[0])
    top = y_r + plan.pot.height + TOP_MARGIN
    clearances = []
    for s in SENSES:
        # first chi in this sense where the tip is above the pot (half a turn at most)
        far = chi_r + s * np.linspace(0.0, math.pi, 1441)
        above = np.nonzero(tip_y(far) >= top)[0]
        if above.size:
            j = above[0]
            end = brentq(lambda c: float(tip_y(c)[0]) - top, far[j - 1], far[j], xtol=1e-10)
        else:
            end = far[-1]
        clearances.append(_window_clearance(plan, case, design, pose(np.linspace(
            chi_r, end, WINDOW_SAMPLES)), s))
    return ReleaseCheck(chi=chi_r, depth=case.soil_y - y_r, above_bottom=0.0,
                        clearance=tuple(clearances))


def _window_clearance(plan, case, design, pose, sense) -> float:
    """Smallest distance between the pot, standing where the tip is at the first pose, and
    both jaws' face sheets over the poses."""
    beta = pose.beta[0]
    u = plan.release_fraction + sense * (beta - beta[0]) / plan.rise
    delta = plan.jaw_open * motion_law(plan.rise_law, u)[0]
    jaws = plan.jaws
    ex, ey = beak_frame(design, case, pose.arm_angle[0])
    inner = jaws.inner_face()
    face = np.array([[0.0, 0.0], [0.5 * jaws.width, jaws.length], inner[1], inner[0]])
    left = jaws.open_left(face, delta)
    tips = soil_frame(pose.tip[0], pose.Phi[0], case.S0, case.travel_direction)
    tris = []
    for q in (left, left * np.array([-1.0, 1.0])):
        w = tips[:, None, :] + q[..., :1] * ex[:, None, :] + q[..., 1:] * ey[:, None, :]
        tris += [w[:, [0, 1, 2]], w[:, [0, 2, 3]]]
    tri = np.concatenate(tris, axis=0)
    land = tips[0]
    p = plan.pot
    box = land + np.array([[-0.5 * p.bottom, 0.0], [0.5 * p.bottom, 0.0],
                           [0.5 * p.top, p.height], [-0.5 * p.top, p.height]])
    best = math.inf
    for k in range(4):
        a = np.broadcast_to(box[k], (tri.shape[0], 2))
        b = np.broadcast_to(box[(k + 1) % 4], (tri.shape[0], 2))
        best = min(best, float(triangle_segment_distance(tri, a, b).min()))
    return best
