"""The records the build's stages return (:data:`export.build.STAGES`), in one place: a
stage returns one frozen record (its summary sections, its verdicts and what later stages
read), and a later stage takes the earlier records it needs as typed arguments.  No record
computes anything; the stage modules import their record from here, so none imports
another stage's module for its type.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from geargen.verdict import Verdict

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign
    from linkage.planter_case import PlanterDesign
    from export.config import BuildConfig


@dataclass(frozen=True)
class StageResult:
    """What a stage produced: its summary.json sections and its verdicts.

    ``verdicts`` (:class:`geargen.verdict.Verdict`, stable ids) are in the order the report
    lists them; a failed one says what failed in its ``why`` (e.g. "depth 62.1 mm <
    required 80 - 5 mm"), or its text reads as the failure (:attr:`Verdict.failure`).
    Wall-clock times never enter a result (the same config gives the same bytes).
    """
    sections: dict
    verdicts: tuple[Verdict, ...]


@dataclass(frozen=True)
class PlanterResult(StageResult):
    """The planter stage: ``synthesis`` (with ``--synth``) and ``planter`` sections."""
    design: PlanterDesign | None = None    # the design in use (the chosen one with --synth)
    chosen: dict | None = None             # --synth: the config with the chosen design
    settings: BuildConfig | None = None    # --synth: ``chosen`` validated and read


@dataclass(frozen=True)
class DuckbillResult(StageResult):
    """The duckbill stage: its design (cam, jaws, drive, timing), which the parts are cut to."""
    design: DuckbillDesign | None = None


@dataclass(frozen=True)
class HandoverResult:
    """The hand-over: its plan (placement, arrival, layout), its summary section and, when
    both mechanisms are checked, the combined sweep (clean, poses, tightest pairs)."""
    plan: dict
    summary: dict
    claws: int
    sweep: tuple | None = None                  # (clean, poses, tightest pairs)
    animation: bool = True                      # machine/handover.gif written
    distributor: dict | None = None             # the distributor's plan (its parts are shipped)
    combined: object = None                     # the combined sweep (SweepResult), in check/


@dataclass(frozen=True)
class MachineResult(StageResult):
    """The machine stage: ``analysis`` is :func:`analyse_machine`'s result (the report's figures)."""
    analysis: dict | None = None
    images: tuple[str, ...] = ()
    handover: HandoverResult | None = None

    @property
    def distributor(self) -> dict | None:
        """The distributor's plan, when the hand-over runs through one."""
        return None if self.handover is None else self.handover.distributor


@dataclass(frozen=True)
class PartsResult(StageResult):
    """The parts stage; ``entries`` are the parts manifest's file rows (the report's table),
    ``readback`` each shipped file compared with its design."""
    entries: tuple = ()
    readback: tuple = ()
    problems: tuple[str, ...] = ()
    check_ahead: dict | None = None      # the check's plane sweeps, started on a free job

    def read(self, path: str):
        """The read-back of ``parts/<path>`` (FileCheck), or None: the gears stage reuses it."""
        return next((f for f in self.readback if f.path == path), None)


@dataclass(frozen=True)
class GearsResult(StageResult):
    """The gears stage; ``verification``: the meshes checked on the shipped gear DXFs
    (tuple of MeshVerification), NotVerified (export.interference.checks) when they could
    not be read back as the gears, or None (no teeth shipped)."""
    verification: object = None


@dataclass(frozen=True)
class CheckResult(StageResult):
    """The interference check: ``data`` is check/check.json (the report's tables)."""
    data: dict | None = None
    clean: bool = True
