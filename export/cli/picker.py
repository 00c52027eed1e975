"""``geargen picker CONFIG [-o OUT] [--json]``: crank-rocker + guide-rail picker.

Reads only the ``[picker]`` table of CONFIG (other known tables belong to other
commands and are not read; unknown top-level tables are errors).  Prints a short summary, or one JSON object with
``--json``; ``-o OUT`` writes ``picker.json``, ``motion.csv`` and the plots
``path.png``, ``speed_accel.png``, ``transmission_angle.png`` atomically.
"""
from __future__ import annotations

from .options import add_common, add_config, print_json
from export.config import check_tables
from export.formats.folders import check_output_dir
from geargen.config import load_toml
from linkage.picker_config import picker_config


def add_parser(sub):
    p = sub.add_parser("picker", help="crank-rocker + guide-rail seedling picker (seed 001)",
                       description="Synthesise the crank-rocker and rail of a seedling picker "
                                   "from the [picker] table and analyse a crank revolution.")
    add_config(p, "TOML file with a [picker] table")
    add_common(p, output="write picker.json, motion.csv and plots here", required=False,
               json="print one JSON object to stdout", force="replace a non-empty OUT folder")
    return p


def run(args) -> int:
    data = load_toml(args.config)
    check_tables(data)                         # [pickr] for [picker] is an error, not ignored
    picker_config(data)                        # the [picker] keys, before the solver loads
    if args.output:
        check_output_dir(args.output, args.force)
    # the engines load only now: a user error or --help does not wait for them
    from export.pipeline.picker import PICKER_FILES, picker_package
    from export.report.picker import summary_text
    summary = picker_package(data, args.output, args.force)
    if args.json:
        print_json(summary)
    else:
        print(summary_text(summary))
        if args.output:
            print(f"wrote {args.output}/: {', '.join(PICKER_FILES)}")
    return 0
