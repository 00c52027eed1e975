"""Hand-over from the picker to the planter (SPEC §4b): placement and timing.

The picker releases the seedling at its throwing dead point, where the claw
tip G is at rest; the seedling falls freely through the seedling guide by the
drop height h into the duckbill's opening at the receiving point (target 3).

- Placement: the picker frame (origin at its rocker pivot D) is translated so
  that G_throw is h above the beak opening (the centre of the wedge's rear,
  where the seedling enters) at target 3.
- Timing: the fall takes t_f = sqrt(2 h / g).  The planter must present the
  beak at target 3 when the seedling arrives; the drive phase is set so that
  the arrival is exact, and the check is that within a window of +-w seconds
  around the arrival (the scatter of release and fall) the opening stays
  within the capture radius of where it is at target 3, and -- when the
  duckbill's closed interval is known -- that the jaws are closed over the
  whole window.

Pure math: arrays and frozen dataclasses, no I/O.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from geargen.errors import ConfigError
from linkage.machine import GRAVITY
from linkage.planter import DesignBatch, beak_corners, planter_pose
from linkage.planter_case import PlanterCase, PlanterDesign


def fall_time(drop_height_mm: float, gravity: float = GRAVITY) -> float:
    """Free-fall time (s) over ``drop_height_mm`` from rest: sqrt(2 h / g)."""
    return math.sqrt(2.0 * drop_height_mm * 1e-3 / gravity)


def beak_opening(design: PlanterDesign, case: PlanterCase, Phi: ArrayLike) -> np.ndarray:
    """Centre of the beak's opening (rear of the wedge) of beak 1 at carrier turns Phi (rad), (K, 2)."""
    law = design.law()
    batch = DesignBatch.of(design)
    chi = law.inverse(np.atleast_1d(np.asarray(Phi, float)))
    pose = planter_pose(batch, case.planting_point, chi[None, :], law)
    tri = beak_corners(batch, case.beak, pose)[0]                 # (K, 3, 2)
    return 0.5 * (tri[:, 1] + tri[:, 2])


def receiving_turn(design: PlanterDesign, receive_target: int = 3) -> float:
    """Carrier turn Phi (rad) from target 1 at which beak 1 reaches ``receive_target``."""
    law = design.law()
    return float(law.phi(np.array([math.radians(design.chi[receive_target - 2])]))[0])


@dataclass(frozen=True)
class Placement:
    """Where the picker goes in the planter's frame (mm)."""

    receive_point: tuple        # beak opening at the receiving target
    drop_point: tuple           # claw tip at the throw, h above it
    picker_origin: tuple        # the picker's D in the planter frame
    drop_height: float


def place_picker(G_throw: Sequence[float], receive_point: Sequence[float], drop_height: float
                 ) -> Placement:
    """Translate the picker (D at its origin) so G_throw is ``drop_height`` above ``receive_point``."""
    drop = (float(receive_point[0]), float(receive_point[1]) + drop_height)
    D = (drop[0] - float(G_throw[0]), drop[1] - float(G_throw[1]))
    return Placement(receive_point=(float(receive_point[0]), float(receive_point[1])),
                     drop_point=drop, picker_origin=D, drop_height=drop_height)


def placed_at(placement: Placement, picker_D: Sequence[float] | None, tolerance: float, aim: str
              ) -> Placement:
    """``placement`` with the picker's D where ``[machine] picker_D`` fixes it (None: as
    designed), after checking that D puts the claws within ``tolerance`` (mm) of their
    throw point; ``aim`` says where that point is, for the error."""
    if picker_D is None:
        return placement
    D = placement.picker_origin
    off = math.hypot(picker_D[0] - D[0], picker_D[1] - D[1])
    if off > tolerance:
        drop = placement.drop_point
        raise ConfigError("machine.picker_D", list(picker_D),
                          f"puts the claws {off:.1f} mm from their throw point {aim} "
                          f"({drop[0]:.1f}, {drop[1]:.1f}); the picker cannot reach it (allowed "
                          f"{tolerance:g} mm): D = [{D[0]:.2f}, {D[1]:.2f}] or leave picker_D out")
    return replace(placement, picker_origin=tuple(float(v) for v in picker_D))


@dataclass(frozen=True)
class ArrivalCheck:
    """The seedling's arrival at the beak, and whether the beak is there (and closed)."""

    fall_time: float            # s
    arrival_turn: float         # carrier turn from target 1 at the arrival (deg)
    window: float               # +- s around the arrival
    window_turn: tuple          # (start, end) carrier turn (deg) of the window
    drift: float                # largest distance of the opening from its arrival point in the window (mm)
    capture_radius: float       # mm
    closed_ok: bool | None      # jaws closed over the window (None: closed interval not given)
    closed_miss: float | None   # deg of the window outside the closed interval (0 when inside)

    @property
    def ok(self) -> bool:
        return self.drift <= self.capture_radius and self.closed_ok is not False

    @property
    def miss(self) -> float:
        """mm by which the opening leaves the capture radius within the window (0 if not)."""
        return max(0.0, self.drift - self.capture_radius)


def _outside_interval(start: float, end: float, lo: float, hi: float) -> float:
    """Degrees of [start, end] outside the closed interval [lo, hi] (both mod 360, hi after lo)."""
    span = (hi - lo) % 360.0 or 360.0
    base = lo + 360.0 * math.floor((start - lo) / 360.0)        # the copy at or before start
    inside = sum(max(0.0, min(end, base + k * 360.0 + span) - max(start, base + k * 360.0))
                 for k in range(-1, 3))
    return (end - start) - inside


def arrival_check(design: PlanterDesign, case: PlanterCase, carrier_rpm: float, drop_height: float,
                  *, window: float = 0.05, capture_radius: float | None = None,
                  closed: tuple[float, float] | None = None, receive_target: int = 3,
                  samples: int = 41, gravity: float = GRAVITY) -> ArrivalCheck:
    """Check the beak against the seedling's arrival at the receiving target.

    Parameters
    ----------
    carrier_rpm : carrier speed (r/min).
    drop_height : free fall from the claw to the beak opening (mm).
    window : +- seconds around the arrival the beak must stay under the guide.
    capture_radius : how far the opening may move (mm); default half the beak width.
    closed : optional (start, end) carrier turns (deg, from target 1, may wrap) over which the
        duckbill is closed (from the duckbill's cam design); the window must lie inside.
    """
    tf = fall_time(drop_height, gravity)
    w = carrier_rpm * 360.0 / 60.0                     # deg/s
    phi3 = math.degrees(receiving_turn(design, receive_target))
    lo, hi = phi3 - w * window, phi3 + w * window
    turns = np.radians(np.linspace(lo, hi, samples))
    pts = beak_opening(design, case, turns)
    p3 = beak_opening(design, case, np.array([math.radians(phi3)]))[0]
    drift = float(np.linalg.norm(pts - p3, axis=1).max())
    cap = 0.5 * case.beak.width if capture_radius is None else capture_radius
    closed_ok = closed_miss = None
    if closed is not None:
        closed_miss = _outside_interval(lo, hi, float(closed[0]), float(closed[1]))
        closed_ok = closed_miss <= 1e-9
    return ArrivalCheck(fall_time=tf, arrival_turn=phi3, window=window, window_turn=(lo, hi),
                        drift=drift, capture_radius=cap, closed_ok=closed_ok,
                        closed_miss=closed_miss)


def carrier_turn_at(crank_turn_deg: ArrayLike, *, ratio: float, arrival_turn: float, fall_time_s: float,
                    carrier_rpm: float) -> np.ndarray:
    """Carrier turn (deg) when the crank has turned ``crank_turn_deg`` from the throw.

    The drive is phased so the seedling thrown at crank turn 0 reaches the beak at
    the receiving target: Phi(t_f) = arrival_turn; ``ratio`` = carrier r/min / crank r/min.
    """
    return arrival_turn - carrier_rpm * 6.0 * fall_time_s + ratio * np.asarray(crank_turn_deg, float)
