"""``geargen gears CONFIG -o OUT``: non-circular gears from the ``[gears]`` table.

With ``law = "planter"`` the five-gear train of ``[planter.design]`` is built
(sun = planet shape, idler), with installation angles and all four meshes
verified; otherwise a single pair (sun = driven, idler = driver).
Exit code 0 when every mesh is clean and every gear file passes its check, 1 when a
mesh overlaps or a file fails, 2 on bad input.
"""
from __future__ import annotations

import sys
from pathlib import Path

from .options import add_common, add_config, print_json
from export.config import check_tables, gears_planter_design
from export.formats.folders import check_output_dir
from geargen.config import load_toml
from geargen.gear_config import gears_of


def add_parser(sub):
    p = sub.add_parser("gears", help="generate, verify and write non-circular gears ([gears] table)")
    add_config(p, "TOML file with a [gears] table")
    add_common(p, output="output folder", force="replace a non-empty output folder",
               json="print machine-readable results")
    return p


def _progress(msg: str) -> None:
    print(f"geargen gears: {msg}", file=sys.stderr, flush=True)


def run(args) -> int:
    data = load_toml(args.config)
    check_tables(data)
    cfg = gears_of(data)
    if cfg.law == "planter":
        gears_planter_design(data)                   # its errors before any cutting
    check_output_dir(args.output, args.force)        # a bad -o before 2 s of cutting
    # the engines load only now: a user error or --help does not wait for them
    from export.pipeline.gears import write_gear_package
    from export.report.gears import report_text
    res = write_gear_package(data, cfg, args.output, args.force, _progress)
    if args.json:
        print_json(res)
    else:
        print(report_text(res), end="")
        print(f"  written to {Path(args.output)}")
    return 0 if res["clean"] else 1
