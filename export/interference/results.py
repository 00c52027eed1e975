"""Results of an interference sweep: collisions, per-pair results, the sweep of one mechanism.

Mutable dataclasses: :func:`export.interference.sweeper.sweep` fills them in
stages (collision ranges, the manifold3d re-measure, extra checks such as the
gear meshes).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Collision:
    """A range of angles where two parts interfere."""

    start: float
    end: float
    overlap_volume: float          # mm^3, largest over the range (manifold3d intersection)
    angle_max: float               # angle of the largest overlap (deg)
    overlap_area_volume: float     # mm^3, the same from plane areas x z overlap

    def as_dict(self):
        return {"start": round(self.start, 4), "end": round(self.end, 4),
                "overlap_volume": round(self.overlap_volume, 4),
                "angle_max_overlap": round(self.angle_max, 4)}


@dataclass
class PairResult:
    a: str
    b: str
    min_clearance: float
    angle: float
    refined: bool = False
    z_gap: float = 0.0
    min_gap_3d: float | None = None      # manifold3d min_gap on the full solids at ``angle``
    collisions: list = field(default_factory=list)
    approximate: bool = False            # above refine_below: resolved to FAR_RELATIVE

    def as_dict(self):
        d = {"a": self.a, "b": self.b, "min_clearance": round(self.min_clearance, 4),
             "angle": round(self.angle, 4), "z_gap": round(self.z_gap, 4),
             "refined": self.refined}
        if self.approximate:
            d["approximate"] = True
        if self.min_gap_3d is not None:
            d["min_gap_3d"] = round(self.min_gap_3d, 4)
        if self.collisions:
            d["collisions"] = [c.as_dict() for c in self.collisions]
        return d


@dataclass
class SweepResult:
    """Outcome of the sweep of one mechanism over one cycle."""

    mechanism: str
    angle_name: str
    poses: int
    pairs: list
    excluded: list                      # (a, b, reason)
    contact_tolerance: float
    warn_clearance: float
    seconds: float = 0.0
    evaluations: int = 0                # poses evaluated (coarse + refinement)
    extra_checks: dict = field(default_factory=dict)   # e.g. gear meshes
    stats: dict = field(default_factory=dict)
    angles: np.ndarray | None = None    # (K,) angles of the curves (deg), a subset of the sweep's
    curves: dict = field(default_factory=dict)         # tightest same-layer pair -> (K,) mm
    resolution: str = ("exact (sweep outlines within sweep_tolerance) up to refine_below; "
                       "pairs marked approximate to 5 %")

    @property
    def collisions(self) -> list:
        return [p for p in self.pairs if p.collisions]

    @property
    def clean(self) -> bool:
        return not self.collisions and all(c.get("ok", True) for c in self.extra_checks.values())

    def tight(self) -> list:
        return [p for p in self.pairs if not p.collisions and p.min_clearance < self.warn_clearance]


def check_verdict(collisions: bool, extra_checks, swept: bool) -> str:
    """The interference check in a word: "INTERFERENCE" where parts collide or a gear
    check fails; "NOT verified" where a check could not run on what ships (nothing
    collides); "clean" only when something was swept and nothing of that."""
    failed = [v for v in extra_checks if not v.get("ok")]
    if collisions or any("not_verified" not in v for v in failed):
        return "INTERFERENCE"
    if failed:
        return "NOT verified"
    return "clean" if swept else "nothing checked"
