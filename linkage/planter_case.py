"""The planter's design (:class:`PlanterDesign`, ``[planter.design]``'s units) and its case
(:class:`PlanterCase`: the requirements, everything of ``[planter]`` but the design).

Plain numbers and frozen dataclasses, no numpy at import: the config readers
(:mod:`linkage.planter_config`) build them before any computation, so a user error costs no
numeric import. The kinematics are :mod:`linkage.planter`; every name here is imported from
this module, its one home.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from geargen.transmission import PeriodicSplineLaw

DEG = math.pi / 180.0
#: The carrier's turn: "ccw" (+1: time runs with the idler angle chi; the beak enters the
#: soil at target ``in_soil[0]`` and leaves at ``in_soil[1]``) or "cw" (-1: time runs
#: against chi; it enters at ``in_soil[1]`` and leaves at ``in_soil[0]``: seed 000's
#: Table 1, target 2 entry, target 4 exit).  The soil-frame curve R + S0 Phi / 2 pi d is
#: the same set of points either way (the machine travels along ``d`` for "ccw" and along
#: -d for "cw"); only its order in time differs (linkage.process).
SENSES = ("cw", "ccw")


def sense_sign(sense: str) -> int:
    """+1 for "ccw" (time runs with chi), -1 for "cw"."""
    if sense not in SENSES:
        raise ValueError(f"carrier sense {sense!r}: one of {SENSES}")
    return 1 if sense == "ccw" else -1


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
        """The transmission function phi(chi), radians (numpy, imported here: the config
        readers load it only for the rules that evaluate the law)."""
        import numpy as np
        from geargen.transmission import PeriodicSplineLaw
        return PeriodicSplineLaw(np.radians(self.chi), np.radians(self.phi))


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
