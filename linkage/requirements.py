"""Every requirement of a planter case judged on a batch's metrics, in one place.

A requirement (a target position, a height, two coinciding targets, an attitude at a target,
a swing limit, the planting depth) is a constraint (it must hold) or an objective (minimised;
judged against its limit where the user gave one).  :func:`requirement_checks` pairs each with
its metric column, its limit and which side of it passes; the synthesis's G columns
(:func:`linkage.synthesis_criteria.constraint_table`) are its :meth:`RequirementCheck.excess`
and the report's requirement rows (``export/report/planter.py``) render its
:func:`judge_requirements`.  Nothing else compares a requirement's figure with its limit.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

from linkage.planter_case import (AttitudeTarget, CoincideTarget, DepthTarget, HeightTarget,
                                  PlanterCase, PositionTarget, SwingLimit)
from linkage.planter_evaluation import PlanterMetrics

Requirement = Union[PositionTarget, HeightTarget, CoincideTarget, AttitudeTarget, SwingLimit,
                    DepthTarget]

def _depth_errors(m: PlanterMetrics) -> np.ndarray:
    if m.depth_errors is None:          # (evaluate_planter always fills it, (N, 0) without depths)
        raise ValueError("these metrics have no depth errors")
    return m.depth_errors


#: Each kind's metric, (N designs, n requirements of the kind): an error or a swing that
#: must stay at or below its limit, or (height) a margin that must stay at or above it.
_METRICS: dict[str, Callable[[PlanterMetrics], np.ndarray]] = {
    "position": lambda m: m.position_errors, "height": lambda m: m.height_margins,
    "coincide": lambda m: m.coincidence_errors, "attitude": lambda m: m.attitude_errors,
    "swing": lambda m: m.swings, "depth": _depth_errors}


@dataclass(frozen=True)
class RequirementCheck:
    """One requirement and how it is judged.

    ``limit`` is what the figure is compared with (mm or deg, ``unit``); ``at_least``: the
    figure passes at or above it (a height margin), else at or below it.  ``shown_limit`` is
    the limit a report states: None for an objective that has none (a position or coincide
    objective with tolerance 0, a swing objective with no limit under 180 deg).
    """
    kind: str
    index: int                      # its place among the case's requirements of its kind
    requirement: Requirement
    role: str                       # "constraint" or "objective"
    limit: float
    shown_limit: float | None
    unit: str
    at_least: bool = False

    def values(self, m: PlanterMetrics) -> np.ndarray:
        """The figure of every design of ``m`` (N,)."""
        return _METRICS[self.kind](m)[:, self.index]

    def within(self, value: float) -> bool:
        """The figure is on the passing side of (or at) the limit (NaN never is)."""
        return bool(value >= self.limit if self.at_least else value <= self.limit)

    def excess(self, m: PlanterMetrics, limit: float | None = None) -> np.ndarray:
        """How far each design's figure lies beyond ``limit`` (the check's own by default),
        (N,): within it where <= 0 (a G column of the synthesis)."""
        bound = self.limit if limit is None else limit
        v = self.values(m)
        return -(v - bound) if self.at_least else v - bound


@dataclass(frozen=True)
class Judgement:
    """A requirement judged for one design: its figure, the limit shown and the verdict."""
    check: RequirementCheck
    value: float
    ok: bool                        # the figure is within the check's limit

    @property
    def met(self) -> bool | None:
        """A constraint's verdict (None for an objective: it is minimised, not met)."""
        return self.ok if self.check.role == "constraint" else None

    @property
    def within_limit(self) -> bool | None:
        """An objective's verdict against its shown limit (None: a constraint, or no limit)."""
        if self.check.role == "constraint" or self.check.shown_limit is None:
            return None
        return self.ok


def requirement_checks(case: PlanterCase) -> list[RequirementCheck]:
    """Every requirement of ``case`` with its limit, in the report's order: positions,
    heights, coincidences, attitudes, swing limits, depths."""
    checks: list[RequirementCheck] = []
    for j, p in enumerate(case.positions):
        shown = p.tolerance if p.role == "constraint" or p.tolerance > 0 else None
        checks.append(RequirementCheck("position", j, p, p.role, p.tolerance, shown, "mm"))
    for j, h in enumerate(case.heights):
        checks.append(RequirementCheck("height", j, h, "constraint", 0.0, 0.0, "mm",
                                       at_least=True))
    for j, c in enumerate(case.coincidences):
        shown = c.tolerance if c.role == "constraint" or c.tolerance > 0 else None
        checks.append(RequirementCheck("coincide", j, c, c.role, c.tolerance, shown, "mm"))
    for j, a in enumerate(case.attitudes):
        checks.append(RequirementCheck("attitude", j, a, a.role, a.tolerance, a.tolerance, "deg"))
    for j, s in enumerate(case.swing_limits):
        shown = s.max if s.role == "constraint" or s.max < 180 else None
        checks.append(RequirementCheck("swing", j, s, s.role, s.max, shown, "deg"))
    for j, d in enumerate(case.depths):
        checks.append(RequirementCheck("depth", j, d, d.role, d.tolerance, d.tolerance, "mm"))
    return checks


def judge_requirements(case: PlanterCase, m: PlanterMetrics, k: int = 0) -> list[Judgement]:
    """Each requirement of ``case`` judged for design ``k`` of ``m``, in the report's order."""
    judged = []
    for check in requirement_checks(case):
        value = check.values(m)[k]
        judged.append(Judgement(check, value, check.within(value)))
    return judged
