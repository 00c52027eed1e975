"""The seedling picker as a pipeline step: design, one crank cycle, its files.

Used by ``geargen picker`` and by the build's picker stage.
"""
from __future__ import annotations

from pathlib import Path

from export import workers
from export.formats.folders import atomic_output_dir, check_output_dir
from export.formats.json import write_json
from export.pipeline.context import BuildContext
from export.pipeline.records import StageResult
from export.pipeline.picker_criteria import (criteria_rows, criteria_summary, criteria_verdicts,
                                             picker_criteria)
from export.report.picker import picker_summary, write_motion_csv
from geargen.errors import ConfigError
from geargen.verdict import Verdict
from linkage.errors import BranchError
from linkage.picker import cycle_crank_angles, design_picker, picker_kinematics
from linkage.picker_config import picker_config

#: What :func:`write_picker_files` writes, in order.
PICKER_FILES = ("picker.json", "motion.csv", "path.png", "speed_accel.png", "transmission_angle.png")


def motion_of(design, samples: int):
    """One cycle of motion of a design."""
    try:
        return picker_kinematics(design, cycle_crank_angles(design, samples))
    except BranchError as exc:  # cannot happen for a design that passed the Grashof check
        raise ConfigError("picker", "(design)", str(exc)) from None


def solve(data: dict):
    """(config, design, motion) from a whole parsed config file."""
    cfg = picker_config(data)
    design = design_picker(cfg)
    return cfg, design, motion_of(design, cfg.samples)


def write_picker_files(folder: Path, design, motion, summary: dict) -> None:
    """picker.json, motion.csv and the three plots into ``folder``."""
    write_json(folder / "picker.json", summary)
    write_motion_csv(motion, folder / "motion.csv")
    from export.plots.picker import write_picker_plots  # matplotlib loads only when drawing
    workers.in_background(write_picker_plots, design, motion, folder)


def picker_package(data: dict, out=None, force: bool = False) -> dict:
    """Solve the picker and, with ``out``, write its files there atomically; returns the summary."""
    if out:
        check_output_dir(out, force)
    _, design, motion = solve(data)
    summary = picker_summary(design, motion)
    if out:
        with atomic_output_dir(out, force) as tmp:
            write_picker_files(tmp, design, motion, summary)
    return summary


#: Below this claw speed (mm/s) at a dead point the claw is at rest (the verdict says 1e-9).
REST_SPEED = 1e-9
#: deg: the smallest transmission angle a crank-rocker may have over its cycle when the
#: config asks for none (a, b, c, d given): 40 deg, the usual floor for linkages
#: (Hartenberg and Denavit, Kinematic Synthesis of Linkages, 1964: gamma >= 40 deg; SPEC
#: §1b asks the same of the duckbill's links).
TRANSMISSION_ANGLE_MIN = 40.0
#: deg: rounding allowed between the closed-form minimum, the sampled one and gamma_min.
GAMMA_SLACK = 1e-6


def transmission_verdict(summary: dict, required: float | None) -> Verdict:
    """The transmission-angle row: the closed-form minimum over the cycle against the
    config's gamma_min when one is required (c, psi, K, gamma_min given); with a, b, c, d
    given directly nothing is required, and the row says what it checks instead (the
    sampled cycle never dips below the closed-form minimum)."""
    gmin, _ = summary["transmission_angle"]
    sampled = summary["transmission_angle_sampled"][0]
    consistent = sampled >= gmin - GAMMA_SLACK       # the sampled cycle agrees with the closed form
    # with a, b, c, d given nothing was required at synthesis, and a gamma_min below the
    # documented floor does not lower it: the floor holds
    limit, source = ((required, "gamma_min") if required is not None
                     and required >= TRANSMISSION_ANGLE_MIN else
                     (TRANSMISSION_ANGLE_MIN, "the transmission-angle floor"))
    name = (f"picker transmission angle: minimum {gmin:.2f} deg over the cycle (sampled "
            f"{sampled:.2f}) >= {source} {limit:g} deg")
    ok = consistent and gmin >= limit - GAMMA_SLACK
    why = None if ok else (f"picker transmission angle {gmin:.1f} deg < {source} {limit:g} deg"
                           if consistent else f"picker transmission angle sampled "
                           f"{sampled:.2f} deg below its closed-form minimum {gmin:.2f} deg")
    return Verdict("picker.transmission_angle", ok, name, gmin, limit, "deg", why=why)


def stage_picker(ctx: BuildContext) -> StageResult | None:
    """Picker: crank-rocker + rail design, motion table and plots."""
    # runs only for a config with the tables export.build.STAGE_NEEDS names
    if ctx.settings is not None and ctx.settings.picker_design is not None:
        cfg, design = ctx.settings.picker, ctx.settings.picker_design  # designed once, in validation
        assert cfg is not None          # (export.config.design_config designs it from this)
        motion = motion_of(design, cfg.samples)
    else:
        cfg, design, motion = solve(ctx.config)
    summary = picker_summary(design, motion)
    crit = picker_criteria(design, cfg.criteria, ctx.design_settings.check)
    rows = criteria_rows(crit)
    summary["criteria"] = criteria_summary(crit, rows)
    folder = ctx.path("picker/x").parent
    ctx.register("picker/picker.json")
    write_picker_files(folder, design, motion, summary)
    rest = max(p["speed_G"] for p in summary["dead_points"].values())
    verdicts = (Verdict("picker.claw_at_rest", rest < REST_SPEED, "picker claw at rest at both "
                        "dead points (|v_G| < 1e-9 mm/s)", rest, REST_SPEED, "mm/s"),
                transmission_verdict(summary, cfg.gamma_min)) + criteria_verdicts(rows)
    return StageResult(sections={"picker": summary}, verdicts=verdicts)
