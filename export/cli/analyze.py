"""``geargen analyze CONFIG [--json] [--plot FILE.png]``: the planter's kinematics.

Exit 0 when every constraint is met, 1 when one is missed (objectives are
reported with their values; they have no pass/fail), 2 on bad input.
"""
from __future__ import annotations

import json

from geargen.config import load_toml
from export.config import build_config
from export.formats.folders import atomic_output_file, check_output_file
from export.report.planter import planter_summary, planter_text


def add_parser(sub):
    p = sub.add_parser("analyze", help="analyse the planter design of a config",
                       description="Analyse the planter design of a config: tips at the targets, "
                                   "each requirement's status, depth, swing, pitch-curve shape.")
    p.add_argument("config", metavar="CONFIG", help="TOML file with a [planter] table")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE.png", help="draw trajectories, beak poses and ratio")
    return p


def run(args) -> int:
    from export.report.duckbill import duckbill_design, duckbill_summary, duckbill_text
    cfg = build_config(load_toml(args.config), need="planter").planter
    if args.plot:
        check_output_file(args.plot)
    summary = planter_summary(cfg)
    duck = duckbill_summary(duckbill_design(cfg))       # ConfigError: contradictory windows
    summary["duckbill"] = duck
    if args.plot:
        from export.plots import plot_planter
        with atomic_output_file(args.plot) as tmp:
            plot_planter(tmp, cfg)
    print(json.dumps(summary, indent=2) if args.json else
          planter_text(summary) + "\n" + duckbill_text(duck))
    constraints_met = all(r["met"] is not False for r in summary["requirements"])
    return 0 if constraints_met and duck["ok"] else 1    # a missed constraint or a failing duckbill
