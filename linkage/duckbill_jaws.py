"""The duckbill's two jaws: their geometry in the beak frame, the angle a gap needs, and
their outlines in the machine frame (SPEC §1b; frames as in :mod:`linkage.duckbill`).

The closed beak is the wedge of ``[planter.beak]`` (tip at R, width w at length h from the
tip).  In the *beak frame* (origin at the tip, y along the axis towards the arm, x along the
axis turned 90 deg clockwise, :func:`beak_frame`) the left jaw is the half wedge at x > 0,
hinged at (+e, H); it opens by turning +delta about its hinge, the right jaw mirrors it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike

from linkage.duckbill_config import DuckbillSpec
from linkage.planter import DesignBatch, PlanterPose, planter_pose
from linkage.planter_case import PlanterCase, PlanterDesign


@dataclass(frozen=True)
class JawGeometry:
    """The two jaws in the beak frame (mm): tip at the origin, y up the axis, x to the left jaw."""
    width: float
    length: float
    hinge: tuple[float, float]     # left hinge (e, H); the right one is (-e, H)
    thickness: float

    @property
    def half_angle(self) -> float:
        return math.atan2(0.5 * self.width, self.length)

    def left_outline(self) -> np.ndarray:
        """Closed left jaw (outer outline of its half wedge): tip, rear corner, rear middle."""
        return np.array([[0.0, 0.0], [0.5 * self.width, self.length], [0.0, self.length]])

    def inner_face(self) -> np.ndarray:
        """Left jaw's inner face (sheet thickness inside the outer edge): two end points."""
        a = self.half_angle
        y0 = self.thickness / math.sin(a)
        return np.array([[0.0, y0], [(self.length - y0) * math.tan(a), self.length]])

    def open_left(self, pts: np.ndarray, delta: ArrayLike) -> np.ndarray:
        """Left-jaw points (n, 2) turned by ``delta`` (...) about the hinge -> (..., n, 2)."""
        delta = np.asarray(delta, float)[..., None]
        h = np.asarray(self.hinge)
        d = pts - h
        c, s = np.cos(delta), np.sin(delta)
        return np.stack([h[0] + c * d[:, 0] - s * d[:, 1], h[1] + s * d[:, 0] + c * d[:, 1]],
                        axis=-1)

    def tip_gap(self, delta: ArrayLike) -> np.ndarray:
        """Distance between the two jaws' tip points (mm)."""
        return 2.0 * self.open_left(np.zeros((1, 2)), delta)[..., 0, 0]

    def clear_opening(self, delta: ArrayLike) -> np.ndarray:
        """Narrowest passage between the inner faces (mm): the width the pot must pass.

        The inner faces are straight and mirror images, so the narrowest place
        is at one of their ends (tip end, or the rear once they open past parallel).
        """
        x = self.open_left(self.inner_face(), delta)[..., 0]
        return 2.0 * np.maximum(x.min(axis=-1), 0.0)


def jaw_angle_needed(jaws: JawGeometry, gap: float, max_angle: float,
                     opening: Callable[[np.ndarray], np.ndarray] | None = None) -> float:
    """Smallest jaw angle (rad) with ``opening(delta)`` (default: the clear opening over the
    whole inner faces) >= ``gap``; NaN if not within max_angle."""
    from scipy.optimize import brentq  # here: the validator imports the module
    opening = jaws.clear_opening if opening is None else opening
    f = lambda d: float(opening(np.array([d]))[0]) - gap      # noqa: E731
    grid = np.linspace(0.0, max_angle, 721)
    vals = opening(grid) - gap
    ok = np.nonzero(vals >= 0)[0]
    if not ok.size:
        return float("nan")
    k = ok[0]
    return 0.0 if k == 0 else brentq(f, grid[k - 1], grid[k], xtol=1e-14)


def jaw_geometry(spec: DuckbillSpec, case: PlanterCase) -> JawGeometry:
    b = case.beak
    # default hinge: inside each jaw's side flange, hinge_margin from its rear and outer edges
    H = spec.hinge_height if spec.hinge_height is not None else b.length - spec.hinge_margin
    a = math.atan2(0.5 * b.width, b.length)
    e = spec.hinge_offset if spec.hinge_offset is not None else \
        0.5 * b.width * H / b.length - spec.hinge_margin / math.cos(a)
    return JawGeometry(width=b.width, length=b.length, hinge=(e, H), thickness=spec.sheet_thickness)


def beak_frame(design: PlanterDesign, case: PlanterCase, arm_angle: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (..., 2) of the beak frame's x and y axes in the machine frame."""
    axis_angle = np.asarray(arm_angle) - math.radians(design.psi_b) + math.radians(case.beak.attitude)
    a = np.stack([np.cos(axis_angle), np.sin(axis_angle)], axis=-1)      # arm -> tip
    ey = -a
    ex = np.stack([-a[..., 1], a[..., 0]], axis=-1)                       # ey turned -90 deg
    return ex, ey


def jaw_polygons(design: PlanterDesign, case: PlanterCase, jaws: JawGeometry, chi: ArrayLike,
                 delta: ArrayLike) -> tuple[np.ndarray, np.ndarray, PlanterPose]:
    """Left and right jaw outlines (M, 3, 2) in the machine frame at idler angles ``chi``, and
    the planter pose there."""
    pose = planter_pose(DesignBatch.of(design), case.planting_point, np.atleast_1d(chi))
    tip = pose.tip[0]
    ex, ey = beak_frame(design, case, pose.arm_angle[0])
    left = jaws.open_left(jaws.left_outline(), delta)                      # (M, 3, 2)
    right = left * np.array([-1.0, 1.0])

    def world(p):
        return tip[:, None, :] + p[..., :1] * ex[:, None, :] + p[..., 1:] * ey[:, None, :]
    return world(left), world(right), pose
