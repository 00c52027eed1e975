"""The duckbill's plate cam and its oscillating roller follower, in the plate frame (mm, rad;
frames as in :mod:`linkage.duckbill`), and the follower's program from the events.

Follower: a lever pivoted at P on the plate, length ``l`` to the roller centre
C = P + l u(alpha).  ``alpha = alpha_c - s(gamma)``: s is the follower's swing from closed
(the motion law, :mod:`linkage.cam_laws`), positive when the roller moves away from O (the
cam's lobe pushes it out against the spring).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import rotate
from linkage.cam_laws import CamProgram
from linkage.duckbill_config import DuckbillSpec
from linkage.duckbill_events import DuckbillTiming


@dataclass(frozen=True)
class CamGeometry:
    """Plate cam with an oscillating roller follower, in the plate frame (mm, rad)."""
    program: CamProgram
    pivot: tuple[float, float]
    lever: float
    base_radius: float
    roller_radius: float
    alpha_closed: float

    def follower(self, gamma: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(alpha, alpha', alpha'') of the lever at cam angles ``gamma``."""
        s, v, a, _ = self.program.evaluate(gamma)
        return self.alpha_closed - s, -v, -a

    def roller_centre(self, alpha: ArrayLike) -> np.ndarray:
        """Roller centre in the plate frame, (..., 2)."""
        alpha = np.asarray(alpha, float)
        return np.stack([self.pivot[0] + self.lever * np.cos(alpha),
                         self.pivot[1] + self.lever * np.sin(alpha)], axis=-1)

    def pitch(self, gamma: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pitch curve point, first and second derivative in the cam frame, each (M, 2)."""
        gamma = np.asarray(gamma, float)
        al, d1, d2 = self.follower(gamma)
        u = np.stack([np.cos(al), np.sin(al)], axis=-1)
        Ju = np.stack([-u[:, 1], u[:, 0]], axis=-1)
        C = self.roller_centre(al)
        Cp = self.lever * d1[:, None] * Ju
        Cpp = self.lever * (d2[:, None] * Ju - (d1 ** 2)[:, None] * u)
        J = lambda v: np.stack([-v[:, 1], v[:, 0]], axis=-1)     # noqa: E731
        # Q = R(-g) C:  Q' = R(-g)(C' - J C),  Q'' = R(-g)(C'' - 2 J C' - C)
        Q, Qp, Qpp = (rotate(v, -gamma) for v in (C, Cp - J(C), Cpp - 2.0 * J(Cp) - C))
        return Q, Qp, Qpp

    def profile(self, gamma: ArrayLike) -> np.ndarray:
        """Cam profile (roller-radius inner offset of the pitch curve), cam frame, (M, 2)."""
        Q, Qp, _ = self.pitch(gamma)
        return Q - self.roller_radius * _outward(Qp)

    def pressure_angle(self, gamma: ArrayLike) -> np.ndarray:
        """From the law's derivative: tan mu = |l alpha' - l - P.u| / |(J P).u| (rad)."""
        al, d1, _ = self.follower(gamma)
        u = np.stack([np.cos(al), np.sin(al)], axis=-1)
        P = np.asarray(self.pivot)
        along = self.lever * d1 - self.lever - u @ P
        across = u @ np.array([-P[1], P[0]])
        return np.arctan2(np.abs(along), np.abs(across))

    def pitch_curvature(self, gamma: ArrayLike) -> np.ndarray:
        """Signed curvature of the pitch curve (1/mm), positive where convex."""
        _, Qp, Qpp = self.pitch(gamma)
        cross = Qp[:, 0] * Qpp[:, 1] - Qp[:, 1] * Qpp[:, 0]
        # the pitch curve runs clockwise in the cam frame: convex is a negative turn
        return -cross / np.hypot(Qp[:, 0], Qp[:, 1]) ** 3


def _outward(Qp: np.ndarray) -> np.ndarray:
    """Outward unit normal of a clockwise curve from its tangent: J t."""
    t = Qp / np.hypot(Qp[:, 0], Qp[:, 1])[:, None]
    return np.stack([-t[:, 1], t[:, 0]], axis=-1)


def follower_pivot(spec: DuckbillSpec) -> tuple[tuple[float, float], float]:
    """The follower lever's pivot (arm frame, mm) and its closed angle alpha_c (rad, NaN
    where the lever cannot reach the base circle)."""
    a = math.radians(spec.pivot_angle)
    pivot = (spec.pivot_distance * math.cos(a), spec.pivot_distance * math.sin(a))
    return pivot, closed_lever_angle(pivot, spec.lever_length, spec.base_radius)


def closed_lever_angle(pivot: tuple[float, float], lever: float, base_radius: float) -> float:
    """alpha_c in (0, pi) placing the roller centre on the base circle; NaN if it cannot."""
    d = math.hypot(*pivot)
    c = (base_radius ** 2 - d ** 2 - lever ** 2) / (2.0 * d * lever)
    if not -1.0 < c < 1.0:
        return float("nan")
    return math.atan2(pivot[1], pivot[0]) + math.acos(c)


def cam_program(timing: DuckbillTiming, swing: float, spec: DuckbillSpec) -> CamProgram:
    """The follower's program in increasing cam angle: for a carrier turning against chi
    the cam turns backwards, so its geometric rise is the jaws' closing in time."""
    g = timing.gamma
    if timing.sense > 0:
        return CamProgram(g[0], g[1], g[2], g[3], swing, spec.rise_law, spec.return_law)
    return CamProgram(g[3], g[2], g[1], g[0], swing, spec.return_law, spec.rise_law)
