"""The planter as a pipeline step: the analysis of the design in use (``geargen analyze``)
and the build's planter stage (an optional synthesis first)."""
from __future__ import annotations

import sys

from export import progress, workers
from export.config import build_config
from export.errors import DesignFailure
from export.formats.json import write_json
from export.pipeline.context import BuildContext
from export.pipeline.records import PlanterResult
from export.pipeline.synth import (chosen_config, release_failure, summary as synthesis_summary,
                                   synthesise, write_synthesis)
from export.formats.folders import atomic_output_file, check_output_file
from export.pipeline.duckbill import duckbill_design
from export.report.duckbill import duckbill_summary
from export.report.planter import missed_text, planter_summary
from geargen.verdict import Verdict
from linkage.planter import DesignBatch
from linkage.planter_bounds import bound_rows
from linkage.planter_evaluation import evaluate_planter


def analyse(data: dict, plot: str | None = None) -> tuple[dict, bool]:
    """(summary with its ``duckbill`` section, every constraint met and the duckbill ok);
    with ``plot`` also draws trajectories, beak poses and ratio into that PNG."""
    config = build_config(data, need="planter")
    cfg = config.planter
    assert cfg is not None              # (need="planter": build_config refuses a config without)
    if plot:
        check_output_file(plot)
    summary = planter_summary(cfg)
    d, _, planting = duckbill_design(cfg, config.machine.forward_speed if config.machine else None)
    duck = duckbill_summary(d)                           # (ConfigError: contradictory windows)
    summary["duckbill"] = duck
    summary["planting"] = planting
    if plot:
        from export.plots import plot_planter            # matplotlib: loaded only to draw
        with atomic_output_file(plot) as tmp:
            plot_planter(tmp, cfg)
    constraints_met = all(r["met"] is not False for r in summary["requirements"])
    bounded = all(b["ok"] for b in summary["bounds"])
    return summary, constraints_met and bounded and duck["ok"] and summary["planting"]["ok"]


def _synthesise(ctx: BuildContext) -> tuple[dict, dict]:
    """Run the synthesis into ``planter/synthesis/``: (its summary, the config with the
    chosen design)."""
    stream = sys.stderr if progress.active() else None
    cfg, result = synthesise(ctx.config, {"seed": ctx.seed}, stream)
    # judged before anything is written: the files of an infeasible front name a chosen
    # design (its release timing) that such a front may not have
    if not result.feasible:                          # exit 1: the design fails, not the input
        raise DesignFailure("synthesis found no design that meets every requirement: " +
                            "; ".join(f"{n} (smallest violation {v:.4g})" for n, v in result.unmet()))
    failure = release_failure(result)
    if failure:
        raise DesignFailure(failure)
    write_synthesis(ctx.path("planter/synthesis/x").parent, ctx.config, cfg, result)
    # wall time would break byte-identity
    return synthesis_summary(result, seconds=False), chosen_config(ctx.config, result)


def constraint_verdicts(summary: dict, bounds) -> list[Verdict]:
    """One row for the constraints (objectives are minimised, never "met"; none without
    any constraint; its figure: how many are missed) and one per objective's sanity bound
    (``bounds``: :func:`linkage.planter_bounds.bound_rows`)."""
    constraints = [r for r in summary["requirements"] if r["role"] == "constraint"]
    n = len(constraints)
    out = []
    if n:                                # no row for nothing checked: "pass" would say too much
        missed = [r for r in constraints if not r["met"]]
        out.append(Verdict(
            "planter.constraints", not missed, f"planter constraints met ({n} constraint"
            f"{'' if n == 1 else 's'}; objectives are reported with their values)",
            float(len(missed)), 0.0, "constraints",
            why="; ".join(missed_text(r) for r in missed) or None))
    return out + [b.verdict() for b in bounds]


def stage_planter(ctx: BuildContext) -> PlanterResult | None:
    """Planter: optional synthesis, then the analysis of the design in use."""
    # runs only for a config with the tables export.build.STAGE_NEEDS names
    sections, verdicts, chosen = {}, [], None
    settings = ctx.settings if ctx.settings is not None else build_config(ctx.config)
    if ctx.synth:
        sections["synthesis"], chosen = _synthesise(ctx)
        settings = build_config(chosen)   # (an infeasible front is a DesignFailure: no row)
    cfg = settings.planter
    assert cfg is not None              # (the stage runs for a [planter] table: STAGE_NEEDS)
    metrics = evaluate_planter(cfg.case, DesignBatch.of(cfg.design))
    summary = planter_summary(cfg, metrics)
    from export.plots import plot_planter                # matplotlib: loaded only to draw
    write_json(ctx.register("planter/analysis.json"), summary)
    workers.in_background(plot_planter, ctx.register("planter/trajectory.png"), cfg)
    sections["planter"] = summary
    verdicts += constraint_verdicts(summary, bound_rows(cfg.case, cfg.bounds, metrics))
    return PlanterResult(sections=sections, verdicts=tuple(verdicts), design=cfg.design,
                         chosen=chosen, settings=settings if chosen is not None else None)
