"""Build stage: design the duckbill (timing, cam, jaws) for the planter design in use."""
from __future__ import annotations

from export import workers
from export.formats.json import write_json
from export.pipeline.context import BuildContext
from export.pipeline.records import DuckbillResult
from export.report.duckbill import duckbill_summary
from export.report.planting import planting_summary
from geargen.verdict import Verdict
from linkage.duckbill import DuckbillDesign
from linkage.planter_config import PlanterConfig

PLOTS = ("duckbill_opening.png", "duckbill_pressure.png", "duckbill_cam.png", "duckbill_drive.png")


def duckbill_design(cfg: PlanterConfig, forward_speed=None) -> tuple[DuckbillDesign, tuple[Verdict, ...], dict]:
    """The duckbill of a planter config, its timing designed for the planting process unless
    the config fixes it: (design, the planting process's verdicts, summary.json's
    ``planting`` section); ConfigError for contradictory inputs."""
    from linkage.duckbill_timing import plan_planting
    from linkage.planter_case import ReleaseRequirement
    d, p, checks = plan_planting(cfg.duckbill, cfg.design, cfg.case, cfg.seedling,
                                 forward_speed=forward_speed)
    req = cfg.case.release if cfg.case.release is not None else ReleaseRequirement()
    return d, checks, planting_summary(p, checks, req.required_depth(cfg.case))


def stage_duckbill(ctx: BuildContext) -> DuckbillResult | None:
    """Duckbill: its JSON, plots and verdict rows (each with its figure).

    Runs after the planter stage, so with ``--synth`` it designs the duckbill of
    the chosen design; its record hands the design to the parts.
    """
    # runs only for a config with the tables export.build.STAGE_NEEDS names
    machine = ctx.design_settings.machine
    planter = ctx.design_settings.planter
    assert planter is not None          # (the stage runs for a [planter] table: STAGE_NEEDS)
    d, planting, ps = duckbill_design(planter,                      # ConfigError: contradictory
                                      machine.forward_speed if machine else None)  # windows
    s = duckbill_summary(d)
    write_json(ctx.register("planter/duckbill.json"), s)
    for name in PLOTS:
        ctx.register(f"planter/{name}")
    from export.plots.duckbill import plot_duckbill  # matplotlib: loaded only to draw
    workers.in_background(plot_duckbill, ctx.path("planter/x").parent, d)
    return DuckbillResult(sections={"duckbill": s, "planting": ps}, verdicts=d.checks + planting,
                          design=d)
