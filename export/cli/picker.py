"""``geargen picker CONFIG [-o OUT] [--json]``: crank-rocker + guide-rail picker.

Reads only the ``[picker]`` table of CONFIG (other known tables belong to other
commands and are not read; unknown top-level tables are errors).  Prints a short summary, or one JSON object with
``--json``; ``-o OUT`` writes ``picker.json``, ``motion.csv`` and the plots
``path.png``, ``speed_accel.png``, ``transmission_angle.png`` atomically.
"""
from __future__ import annotations

import json

from geargen.config import ConfigError, Table, load_toml
from linkage.crank_rocker import BranchError
from linkage.picker import (cycle_crank_angles, design_picker, picker_config_from_table,
                            picker_kinematics)

from export.formats.folders import atomic_output_dir
from export.report.picker import picker_summary, summary_text, write_motion_csv


def add_parser(sub):
    p = sub.add_parser("picker", help="crank-rocker + guide-rail seedling picker (seed 001)",
                       description="Synthesise the crank-rocker and rail of a seedling picker "
                                   "from the [picker] table and analyse a crank revolution.")
    p.add_argument("config", metavar="CONFIG", help="TOML file with a [picker] table")
    p.add_argument("-o", "--output", metavar="OUT", help="write picker.json, motion.csv and plots here")
    p.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    p.add_argument("--force", action="store_true", help="replace a non-empty OUT folder")
    return p


def solve(data: dict):
    """Design and one cycle of motion from a whole parsed config file."""
    if "picker" not in data:
        raise ConfigError("picker", None, "a [picker] table is required (see: geargen example picker)")
    cfg = picker_config_from_table(Table(data["picker"], "picker"))
    design = design_picker(cfg)
    try:
        motion = picker_kinematics(design, cycle_crank_angles(design, cfg.samples))
    except BranchError as exc:  # cannot happen for a design that passed the Grashof check
        raise ConfigError("picker", "(design)", str(exc)) from None
    return cfg, design, motion


def run(args) -> int:
    from export.config import check_tables
    data = load_toml(args.config)
    check_tables(data)                         # [pickr] for [picker] is an error, not ignored
    if args.output:
        from export.formats.folders import check_output_dir
        check_output_dir(args.output, args.force)
    _, design, motion = solve(data)
    summary = picker_summary(design, motion)
    if args.output:
        from export.plots.picker import write_picker_plots  # matplotlib loads only when drawing
        with atomic_output_dir(args.output, args.force) as tmp:
            (tmp / "picker.json").write_text(
                json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")
            write_motion_csv(motion, tmp / "motion.csv")
            write_picker_plots(design, motion, tmp)
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    else:
        print(summary_text(summary))
        if args.output:
            print(f"wrote {args.output}/: picker.json, motion.csv, path.png, speed_accel.png, "
                  "transmission_angle.png")
    return 0
