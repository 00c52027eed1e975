"""Build stage: design the duckbill (timing, cam, jaws) for the planter design in use."""
from __future__ import annotations

from export import workers
from export.formats.json import write_json
from export.pipeline.context import BuildContext, StageResult
from export.report.duckbill import duckbill_design, duckbill_summary

PLOTS = ("duckbill_opening.png", "duckbill_pressure.png", "duckbill_cam.png", "duckbill_drive.png")


def stage_duckbill(ctx: BuildContext) -> StageResult | None:
    """Duckbill: its JSON, plots and verdict rows (each with its figure).

    Runs after the planter stage, so with ``--synth`` it designs the duckbill of
    the chosen design; the design is handed to the parts (``ctx.duckbill``).
    """
    # runs only for a config with the tables export.build.STAGE_NEEDS names
    machine = ctx.design_settings.machine
    d, ps = duckbill_design(ctx.design_settings.planter,    # ConfigError: contradictory windows
                            machine.forward_speed if machine else None)
    ctx.duckbill = d
    s = duckbill_summary(d)
    write_json(ctx.register("planter/duckbill.json"), s)
    for name in PLOTS:
        ctx.register(f"planter/{name}")
    from export.plots.duckbill import plot_duckbill  # matplotlib: loaded only to draw
    workers.in_background(plot_duckbill, ctx.path("planter/x").parent, d)
    verdicts = {ch["check"]: ch["passed"] for ch in s["checks"]}
    verdicts.update({ch["check"]: ch["passed"] for ch in ps["checks"]})
    return StageResult(sections={"duckbill": s, "planting": ps}, verdicts=verdicts)
