"""The planter as a pipeline step: the analysis of the design in use (``geargen analyze``)."""
from __future__ import annotations

from export.config import build_config
from export.formats.folders import atomic_output_file, check_output_file
from export.report.duckbill import duckbill_design, duckbill_summary
from export.report.planter import planter_summary


def analyse(data: dict, plot: str | None = None) -> tuple[dict, bool]:
    """(summary with its ``duckbill`` section, every constraint met and the duckbill ok);
    with ``plot`` also draws trajectories, beak poses and ratio into that PNG."""
    cfg = build_config(data, need="planter").planter
    if plot:
        check_output_file(plot)
    summary = planter_summary(cfg)
    duck = duckbill_summary(duckbill_design(cfg))       # ConfigError: contradictory windows
    summary["duckbill"] = duck
    if plot:
        from export.plots import plot_planter            # matplotlib: loaded only to draw
        with atomic_output_file(plot) as tmp:
            plot_planter(tmp, cfg)
    constraints_met = all(r["met"] is not False for r in summary["requirements"])
    return summary, constraints_met and duck["ok"]
