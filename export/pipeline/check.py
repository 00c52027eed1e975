"""The interference check as a pipeline step: ``geargen check`` (and ``assemble``) load the
mechanisms here; the build's check stage."""
from __future__ import annotations

from dataclasses import dataclass

from export.config import build_config
from export.formats.json import write_json
from export.pipeline.context import BuildContext, StageResult
from export.pipeline.parts import Mechanisms, check, load_selected


def load_checked(data: dict, mechanism: str = "all") -> Mechanisms:
    """Validate the whole config, then build the selected mechanism(s) ("all", "planter", "picker")."""
    build_config(data, need="any" if mechanism == "all" else mechanism)
    return load_selected(data, mechanism)


def untimed(report) -> dict:
    """``report.as_dict()`` without the sweeps' wall times (the same config, the same bytes).

    CheckReport (export/pipeline/parts.py) records them for ``geargen check --json``.
    """
    data = report.as_dict()
    if "sweeps" in data:
        data["sweeps"] = [{k: v for k, v in s.items() if k != "seconds"} for s in data["sweeps"]]
    return data


@dataclass(frozen=True)
class CheckResult(StageResult):
    """The interference check: ``data`` is check/check.json (the report's tables)."""
    data: dict | None = None
    clean: bool = True


def stage_check(ctx: BuildContext) -> CheckResult:
    """Interference: every pair of parts not joined, over a full cycle of each mechanism."""
    from export.plots import plot_clearances            # matplotlib: loaded only to draw
    report = check(ctx.mechanisms, ctx.poses, curves=True, gear_verification=ctx.gear_verification)
    data = untimed(report)
    write_json(ctx.register("check/check.json"), data)
    plot_clearances(ctx.register("check/clearance.png"), report.results)
    section = {"clean": report.clean, "pairs": len(data["pairs"]),
               "collisions": data["collisions"], "tight": data["tight"],
               "excluded": len(data["excluded"]), "checks": data["checks"]}
    return CheckResult(sections={"check": section},
                       verdicts={"no interference over a full cycle": report.clean},
                       files=("check/check.json", "check/clearance.png"), data=data,
                       clean=report.clean)
