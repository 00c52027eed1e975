"""The basic rack a gear is cut with: :class:`RackCutter` (its checks need no numpy, so the
``[gears]`` reader validates a rack without loading the tooth generator, :mod:`geargen.teeth`)."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RackCutter:
    """A standard basic rack, as cutter for a gear of the given module.

    Parameters
    ----------
    module : float
        m (mm).
    pressure_angle : float
        alpha (degrees), default 20.
    addendum, dedendum, fillet : float
        Gear addendum, gear dedendum (= cutter addendum) and cutter tip-corner
        fillet radius, all as multiples of m (1.0, 1.25, 0.38).
    backlash : float
        Total circumferential backlash of a pair (mm, at the pitch curve); each
        gear's tooth is thinned by ``backlash / 2``.
    """

    module: float
    pressure_angle: float = 20.0
    addendum: float = 1.0
    dedendum: float = 1.25
    fillet: float = 0.38
    backlash: float = 0.0

    def __post_init__(self):
        if not self.module > 0:
            raise ValueError("module must be > 0")
        if not 0 < self.pressure_angle < 45:
            raise ValueError("pressure_angle must be in (0, 45) degrees")
        if self.fillet < 0 or self.dedendum <= self.fillet or self.addendum <= 0:
            raise ValueError("need addendum > 0 and dedendum > fillet >= 0")
        if self.fillet_center_u < 0:
            raise ValueError("fillet too large for the rack tooth tip "
                             f"(max {self.max_fillet:.4f} m)")
        if not 0 <= self.backlash < self.pitch / 2:
            raise ValueError("backlash must be in [0, p/2)")

    @property
    def alpha(self) -> float:
        return math.radians(self.pressure_angle)

    @property
    def pitch(self) -> float:
        return math.pi * self.module

    @property
    def half_width(self) -> float:
        """Half the cutter tooth width at the pitch line (mm) = half the gear gap."""
        return self.pitch / 4.0 + self.backlash / 4.0

    @property
    def fillet_center_v(self) -> float:
        return (-self.dedendum + self.fillet) * self.module

    @property
    def fillet_center_u(self) -> float:
        """u of the right tip-corner fillet centre, from the tooth centre (mm)."""
        a = self.alpha
        return self.half_width + (self.fillet_center_v * math.sin(a)
                                  - self.fillet * self.module) / math.cos(a)

    @property
    def max_fillet(self) -> float:
        a = self.alpha
        w_tip = self.half_width - self.dedendum * self.module * math.tan(a)
        return w_tip * math.cos(a) / (1 - math.sin(a)) / self.module

    @property
    def flank_bottom_v(self) -> float:
        """v where the straight flank meets the fillet (mm, negative)."""
        return self.fillet_center_v - self.fillet * self.module * math.sin(self.alpha)
