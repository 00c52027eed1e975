"""Pin joints a workshop can assemble: ISO 286 fits, holes drawn at least their size, pins.

Every pin of the duckbill is a standard parallel pin, ISO 2338 m6 (ground, +4..+12 um at
6 mm), retained axially by circlips.  A hole that *holds* its pin (the part the pin is fixed
in: the fixing plates for the hinge pins, the arm for the follower pivot, the follower for the
roller axle) is H7: H7/m6 is a locational transition fit (Shigley's Mechanical Engineering
Design, Table 7-9: H7/k6 .. H7/n6).  A hole that *turns* on its pin (the jaws, the follower,
the roller) is E8: E8/m6 leaves 8..34 um of running clearance at 6 mm.  Deviations are
ISO 286-2's tables for nominal sizes over 3 up to 6, 10, 18, 30 and 50 mm.  E8/m6 is the
shaft-basis counterpart of the hole-basis running fits H7/f7 and H8/f7 (at 6 mm: E8/m6
+8..+34 um, H7/f7 +10..+34 um): one ground m6 pin is held H7 in one part and runs E8 in the
other, which a single f7 pin could not (H7/f7 does not hold).

Drawing: a hole is drawn at the middle of its tolerance band as a polygon whose *edges* are
tangent to that circle (vertices outside it), so the faceted STL or DXF hole is at least its
size and takes its pin; a pin is drawn at the middle of its band with its vertices on the
circle (inside it).  Fasteners: the fixing plates are bolted to the arm with ISO 4762 M5
socket head cap screws in 5.5 mm clearance holes (ISO 273, medium series).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from export.parts import geometry as g2
from geargen import solid_kernel as kernel

#: ISO 286-2 deviations (um): tolerance class -> ((upper size of the range, (lower, upper)), ...)
DEVIATIONS = {
    "H7": ((6.0, (0, 12)), (10.0, (0, 15)), (18.0, (0, 18)), (30.0, (0, 21)), (50.0, (0, 25))),
    "E8": ((6.0, (20, 38)), (10.0, (25, 47)), (18.0, (32, 59)), (30.0, (40, 73)),
           (50.0, (50, 89))),
    "m6": ((6.0, (4, 12)), (10.0, (6, 15)), (18.0, (7, 18)), (30.0, (8, 21)), (50.0, (9, 25))),
    "f7": ((6.0, (-22, -10)), (10.0, (-28, -13)), (18.0, (-34, -16)), (30.0, (-41, -20)),
           (50.0, (-50, -25))),
}
#: Nominal sizes the table covers (mm): over FIT_RANGE[0] up to FIT_RANGE[1].
FIT_RANGE = (3.0, 50.0)
#: The fits of the duckbill's joints (hole class, pin class) and what they are.
FITS = {"running": ("E8", "m6", "running clearance"),
        "fixed": ("H7", "m6", "locational transition")}


def deviation(cls: str, nominal: float) -> tuple[float, float]:
    """(lower, upper) deviation in mm of tolerance class ``cls`` at ``nominal`` mm (3 < d <= 50)."""
    if not FIT_RANGE[0] < nominal <= FIT_RANGE[1]:
        raise ValueError(f"no ISO 286-2 row here for {nominal} mm")
    for top, (lo, hi) in DEVIATIONS[cls]:
        if nominal <= top:
            return lo * 1e-3, hi * 1e-3
    raise AssertionError("unreachable")


@dataclass(frozen=True)
class Fit:
    """A pin of ``nominal`` mm in a hole, with the classes of both (ISO 286)."""
    nominal: float
    kind: str                  # "running" or "fixed"

    @property
    def hole_class(self) -> str:
        return FITS[self.kind][0]

    @property
    def pin_class(self) -> str:
        return FITS[self.kind][1]

    @property
    def hole_limits(self) -> tuple[float, float]:
        lo, hi = deviation(self.hole_class, self.nominal)
        return self.nominal + lo, self.nominal + hi

    @property
    def pin_limits(self) -> tuple[float, float]:
        lo, hi = deviation(self.pin_class, self.nominal)
        return self.nominal + lo, self.nominal + hi

    @property
    def clearance(self) -> tuple[float, float]:
        """(smallest, largest) diametral clearance, mm (negative: interference)."""
        (h0, h1), (p0, p1) = self.hole_limits, self.pin_limits
        return h0 - p1, h1 - p0

    @property
    def hole_diameter(self) -> float:
        """Drawn: the middle of the hole's band."""
        return 0.5 * sum(self.hole_limits)

    @property
    def pin_diameter(self) -> float:
        return 0.5 * sum(self.pin_limits)

    @property
    def label(self) -> str:
        c0, c1 = self.clearance
        return (f"{self.nominal:g} {self.hole_class}/{self.pin_class} ({FITS[self.kind][2]}, "
                f"{c0 * 1e3:+.0f}..{c1 * 1e3:+.0f} um)")


def hole_ring(center, diameter: float, tol: float = g2.ARC_TOLERANCE) -> np.ndarray:
    """A round hole as a polygon whose edges touch the circle of ``diameter`` from outside
    (vertices at r / cos(pi / n)): its inscribed circle is the hole, so a pin of that
    diameter passes through the faceted hole."""
    r = 0.5 * diameter
    n = g2.circle_segments(r, tol)
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.column_stack([np.cos(t), np.sin(t)]) * (r / math.cos(math.pi / n)) \
        + np.asarray(center, float)


def hole(center, diameter: float, tol: float = g2.ARC_TOLERANCE) -> kernel.Section:
    return kernel.section([hole_ring(center, diameter, tol)])


def pin_section(center, diameter: float, tol: float = g2.ARC_TOLERANCE) -> kernel.Section:
    """A pin's section: vertices on its circle (inside it)."""
    return g2.circle(center, 0.5 * diameter, tol)


def inscribed_radius(ring: np.ndarray, center) -> float:
    """Smallest distance from ``center`` to the edges of a closed ring (mm)."""
    p = np.asarray(ring, float) - np.asarray(center, float)
    q = np.roll(p, -1, axis=0)
    d = q - p
    t = np.clip(-np.einsum("ij,ij->i", p, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    return float(np.min(np.hypot(*(p + t[:, None] * d).T)))
