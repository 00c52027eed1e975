"""The planting plan search's cheap estimates (:mod:`linkage.duckbill_timing`), for many
candidate timings of one jaw angle at once: each candidate's cam program evaluated on
(candidates, samples) arrays.

Public API
----------
``Grid(design, case, jaws, sense)``: the design's poses on a 0.5 deg grid of time after
target 1, shared by every candidate.
``evaluate_programs(programs, theta) -> (s, s', s'')``: C programs sharing their laws at
cam angles ``theta`` (M,), each (C, M).
``cam_margins(spec, programs, cam, samples) -> (C,)``: each program's smallest cam margin (deg
of pressure angle under its limit, mm of the pitch curve's convex radius over roller + margin).
``release_indices(grid, programs, cam, drive, t_os, need, opening) -> (delta, k)``: jaw angles
(C, poses) and the first pose at or after each opening start where ``opening(delta)`` takes
``need`` (-1: none).
``soil_exits(grid, jaws, case, delta, k) -> (C,)``: the index past each candidate's first pose
after its release where the jaws are out of the soil.
``released_clearances(grid, spec, jaws, case, seedling, delta, k, first, end) -> (C,)``: each
candidate's estimated released-pot clearance (mm), the smallest over its poses ``first`` to
``end`` (excluded), by :func:`linkage.process.pot_clearances` (a pot per pose).

The arithmetic is :class:`linkage.cam_laws.CamProgram`'s and
:class:`linkage.duckbill_cam.CamGeometry`'s, element by element (tests compare them).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np

from geargen.planar import rotate
from linkage.cam_laws import TWO_PI, motion_law

if TYPE_CHECKING:
    from linkage.cam_laws import CamProgram
    from linkage.duckbill_cam import CamGeometry
    from linkage.duckbill_config import DuckbillSpec
    from linkage.duckbill_drive import DuckbillDrive
    from linkage.duckbill_jaws import JawGeometry
    from linkage.planter_case import PlanterCase
    from linkage.seedling_config import Seedling


class Grid:
    """Poses of one design on a grid of time after target 1 (shared by every candidate)."""

    def __init__(self, design, case, jaws, sense, step_deg=0.5, span_deg=240.0):
        from linkage.duckbill_jaws import beak_frame
        from linkage.planter import DesignBatch, planter_pose, soil_frame
        self.tau = np.radians(np.arange(0.0, span_deg + 1e-9, step_deg))
        chi = sense * self.tau
        self.law = design.law()
        pose = planter_pose(DesignBatch.of(design), case.planting_point, chi, self.law)
        self.tip = pose.tip[0]
        self.soil_tip = soil_frame(self.tip, pose.Phi[0], case.S0, case.travel_direction)
        self.ex, self.ey = beak_frame(design, case, pose.arm_angle[0])
        self.beta = self.law.beta(chi)
        self.sense = sense


def evaluate_programs(programs: Sequence[CamProgram], theta: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, s', s'') (C, M) of C programs sharing their laws at cam angles ``theta`` (M,):
    CamProgram.evaluate's arithmetic per element."""
    p0 = programs[0]
    col = lambda f: np.array([getattr(p, f) for p in programs])[:, None]  # noqa: E731
    rs, re_, ts, te, h = (col(f) for f in ("rise_start", "rise_end", "return_start",
                                           "return_end", "lift"))
    t = (np.asarray(theta, float) - rs) % TWO_PI                       # 0 at the rise's start
    r_end, f0, f1, fall = re_ - rs, ts - rs, te - rs, te - ts
    full = lambda v: np.broadcast_to(v, t.shape)                          # noqa: E731
    out = [np.where((t >= r_end) & (t <= f0), full(h), 0.0), np.zeros(t.shape), np.zeros(t.shape)]
    rising = t < r_end
    L, H = full(r_end)[rising], full(h)[rising]
    for p, val in enumerate(motion_law(p0.rise_law, t[rising] / L)[:3]):
        out[p][rising] = H * val / L ** p
    falling = (t > f0) & (t < f1)
    L, H = full(fall)[falling], full(h)[falling]
    for p, val in enumerate(motion_law(p0.return_law, (t[falling] - full(f0)[falling]) / L)[:3]):
        out[p][falling] = (H if p == 0 else 0.0) - H * val / L ** p
    return out[0], out[1], out[2]


def cam_margins(spec: DuckbillSpec, programs: Sequence[CamProgram], cam: CamGeometry,
                samples: int) -> np.ndarray:
    """(C,) smallest cam margin of each program with ``cam``'s follower (its program aside)
    on ``samples`` cam angles: min(pressure angle limit - max pressure angle (deg),
    1 / max curvature of the pitch curve - roller radius - curvature margin (mm))."""
    g = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
    s, v, a = evaluate_programs(programs, g)
    al, d1, d2 = cam.alpha_closed - s, -v, -a
    u = np.stack([np.cos(al), np.sin(al)], axis=-1)                      # (C, M, 2)
    P = np.asarray(cam.pivot)
    along = cam.lever * d1 - cam.lever - u @ P
    across = u @ np.array([-P[1], P[0]])
    pressure = np.arctan2(np.abs(along), np.abs(across)).max(axis=-1)
    J = lambda w: np.stack([-w[..., 1], w[..., 0]], axis=-1)              # noqa: E731
    Ju = J(u)
    C = np.stack([cam.pivot[0] + cam.lever * np.cos(al), cam.pivot[1] + cam.lever * np.sin(al)],
                 axis=-1)
    Cp = cam.lever * d1[..., None] * Ju
    Cpp = cam.lever * (d2[..., None] * Ju - (d1 ** 2)[..., None] * u)
    Qp, Qpp = rotate(Cp - J(C), -g), rotate(Cpp - 2.0 * J(Cp) - C, -g)
    cross = Qp[..., 0] * Qpp[..., 1] - Qp[..., 1] * Qpp[..., 0]
    kmax = (-cross / np.hypot(Qp[..., 0], Qp[..., 1]) ** 3).max(axis=-1)
    out = np.empty(len(programs))
    for i, (mu, k) in enumerate(zip(pressure, kmax)):
        rho = 1.0 / float(k) if k > 0 else 1e9
        out[i] = min(spec.pressure_angle_limit - math.degrees(float(mu)),
                     rho - spec.roller_radius - spec.curvature_margin)
    return out


def release_indices(grid: Grid, programs: Sequence[CamProgram], cam: CamGeometry,
                    drive: DuckbillDrive, t_os: np.ndarray, need: float,
                    opening: Callable[[np.ndarray], np.ndarray]
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(jaw angles (C, poses), (C,) index of the estimated release, -1 where none): the
    first pose at or after the opening start ``t_os`` (C,) where the clear opening
    ``opening(delta)`` takes ``need``."""
    s, _, _ = evaluate_programs(programs, grid.beta)
    # the dwells' swings repeat: each distinct one through the drive once
    swing, back = np.unique(s, return_inverse=True)
    at = drive.jaw_angle(cam.alpha_closed - swing)[0]
    delta, wide = at[back].reshape(s.shape), (opening(at) >= need)[back].reshape(s.shape)
    open_ = wide & (grid.tau >= t_os[:, None] - 1e-12)
    return delta, np.where(open_.any(axis=-1), np.argmax(open_, axis=-1), -1)


def soil_exits(grid: Grid, jaws: JawGeometry, case: PlanterCase, delta: np.ndarray,
               k: np.ndarray) -> np.ndarray:
    """(C,) index past the first pose after the release ``k`` (C,) where the jaws, at
    ``delta`` (C, poses), are out of the soil (the grid's size where they never are)."""
    n = grid.tau.size
    every = np.arange(n)
    outline = jaws.open_left(jaws.left_outline(), delta)                   # (C, n, 3, 2)
    low = np.minimum(_world(grid, outline, grid.tip, every)[..., 1].min(-1),
                     _world(grid, outline * _MIRROR, grid.tip, every)[..., 1].min(-1))
    out = (low >= case.soil_y) & (every > k[:, None])
    return np.where(out.any(axis=-1), np.argmax(out, axis=-1) + 1, n)


def released_clearances(grid: Grid, spec: DuckbillSpec, jaws: JawGeometry, case: PlanterCase,
                        seedling: Seedling, delta: np.ndarray, k: np.ndarray,
                        first: np.ndarray, end: np.ndarray) -> np.ndarray:
    """(C,) cheap estimate of the released pot's clearance (mm) of C candidates: jaws at
    ``delta`` (C, poses), the pot released (landed) at grid index ``k``; the smallest over
    the poses ``first`` to ``end`` (excluded) of each, inf where there are none; every
    candidate's poses in one :func:`pot_clearances`."""
    from linkage.process import face_sheet, pot_clearances, pot_outline
    count = np.maximum(end - first, 0)
    out = np.full(k.size, math.inf)
    if not count.any():
        return out
    row = np.repeat(np.arange(k.size), count)                           # (candidate, pose)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    at = np.arange(row.size) - start[row] + first[row]
    left = jaws.open_left(face_sheet(jaws, spec.jaw_slit), delta[row, at])  # (R, 4, 2)
    pots = np.stack([pot_outline(seedling, grid.soil_tip[i]) for i in k])
    clear = pot_clearances(_world(grid, left, grid.soil_tip, at),
                           _world(grid, left * _MIRROR, grid.soil_tip, at), pots[row])
    some = count > 0
    out[some] = np.minimum.reduceat(clear, start[some])
    return out


_MIRROR = np.array([-1.0, 1.0])


def _world(grid, q, base, at):
    """Beak-frame points q (..., poses, n, 2) at grid poses ``at`` on ``base``'s tips."""
    return base[at, None, :] + q[..., :1] * grid.ex[at, None, :] \
        + q[..., 1:] * grid.ey[at, None, :]
