"""The exact check of a synthesised design's release: the process model on the planned timing.

For one design, the duckbill the synthesis planned (:func:`planned_spec`: the opening
that releases where :mod:`linkage.release_surrogate` placed it, in the carrier sense it
kept) is designed by :func:`linkage.duckbill.design_duckbill` and its planting process
judged by :func:`linkage.process.planting_process` and
:func:`linkage.process.process_checks`, as ``geargen build`` will judge the chosen design.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable, Iterable

from geargen.errors import ConfigError
from linkage.duckbill import design_duckbill
from linkage.duckbill_config import DuckbillSpec
from geargen.verdict import Limit, Verdict
from linkage.planter_case import PlanterCase, PlanterDesign, sense_sign
from linkage.process import PlantingProcess, planting_process, process_checks
from linkage.release_surrogate import (SENSE_COLUMNS, ReleasePlan, SampledRelease,
                                       drive_to_release, planned_timing)


@dataclass(frozen=True)
class ReleaseCheck:
    """One design's exact release: the process and its checks, or why there is none."""
    sense: str
    timing: tuple[float, float] | None          # open_start, fully_open (deg after target 1)
    process: PlantingProcess | None
    checks: tuple[Verdict, ...]
    duckbill_failures: tuple[str, ...]          # the duckbill's own checks that fail
    error: str | None = None                    # the planned timing cannot be realised

    @property
    def passes(self) -> bool:
        return self.error is None and not self.duckbill_failures and \
            all(c.passed for c in self.checks)

    def misses(self) -> list[tuple[str, float | None]]:
        """Each failing check and by how much it misses (None: no figure)."""
        if self.error is not None:
            return [(self.error, None)]
        out: list[tuple[str, float | None]] = [(text, None) for text in self.duckbill_failures]
        for c in self.checks:
            if not c.passed:
                out.append((c.text, _miss(c.figure, c.limit)))
        return out

    def figure(self, name: str) -> float:
        return float("nan") if self.process is None else float(getattr(self.process, name))


def planned_spec(spec: DuckbillSpec, timing: tuple[float, float], plan: ReleasePlan) -> DuckbillSpec:
    """The duckbill with the planned opening (numbers: deg of idler turn after target 1)
    and jaw angle; its closing events as configured."""
    return dataclasses.replace(spec, timing=(round(timing[0], 6), round(timing[1], 6)) +
                               tuple(spec.timing[2:]),
                               jaw_angle=round(math.degrees(plan.jaw_open), 6))


def check_release(plan: ReleasePlan, case: PlanterCase, design: PlanterDesign, sense: str,
                  chi_release: float,
                  forward_speed: float | None = None) -> ReleaseCheck:
    """The exact release of ``design`` in carrier ``sense``, released at ``chi_release``
    (rad) by the planned opening."""
    case = dataclasses.replace(case, carrier_sense=sense)
    try:
        lead = drive_to_release(plan, design, case)
    except ConfigError as e:
        return ReleaseCheck(sense, None, None, (), (), f"the duckbill's drive cannot be "
                            f"designed: {e}")
    try:
        timing = planned_timing(plan, design, sense, chi_release, lead)
    except ValueError:
        return ReleaseCheck(sense, None, None, (), (), "the planned opening has no instant "
                            "within half a turn of the release")
    try:
        duck = design_duckbill(planned_spec(plan.spec, timing, plan), design, case,
                               seedling=plan.pot, sense=sense_sign(sense), with_hole=False)
    except ConfigError as e:
        return ReleaseCheck(sense, timing, None, (), (), f"the planned duckbill timing cannot "
                            f"be met: {e}")
    process = planting_process(design, case, duck, plan.pot, forward_speed=forward_speed)
    failures = tuple(v.text for v in duck.checks if not v.passed)
    return ReleaseCheck(sense, timing, process, process_checks(process, case), failures)


def _miss(figure: float | None, limit: Limit) -> float | None:
    """By how much ``figure`` misses ``limit`` (a number, or a (low, high) range: the
    distance outside it); None without a finite figure or a limit."""
    if figure is None or limit is None or not math.isfinite(figure):
        return None
    if isinstance(limit, tuple):
        lo, hi = limit
        return max(lo - figure, figure - hi, 0.0)
    return abs(figure - limit)


def check_front(plan: ReleasePlan, case: PlanterCase, designs: list[PlanterDesign],
                sampled: SampledRelease, map_fn: Callable[..., Iterable] = map
                ) -> tuple[ReleaseCheck, ...]:
    """The exact check of each design in the carrier sense its sampled release kept,
    released where that planned, and in the other sense where that fails: the passing
    one (else the first) is kept.  ``map_fn(fn, items)``: how the designs are spread
    (the build passes its fork_map over both cores; each design's check is its own)."""
    def one(k: int) -> ReleaseCheck:
        first = int(sampled.best[k])
        kept: ReleaseCheck | None = None
        for e in (first, 1 - first):
            c = check_release(plan, case, designs[k], SENSE_COLUMNS[e], float(sampled.chi[k, e]))
            kept = c if kept is None or c.passes else kept
            if c.passes:
                break
        assert kept is not None                      # (both senses were tried)
        return kept
    return tuple(map_fn(one, range(len(designs))))


def least_missing(checks: Iterable[ReleaseCheck]) -> list[tuple[str, float | None]]:
    """What the design that misses least misses (fewest failing checks, then the smallest
    sum of misses; a check without a figure counts as large), each with by how much."""
    misses = [c.misses() for c in checks]
    best = min(range(len(misses)), key=lambda k: (len(misses[k]), sum(
        v if v is not None else 1e6 for _, v in misses[k]), k))
    return misses[best]
