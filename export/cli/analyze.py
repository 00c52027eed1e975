"""``geargen analyze CONFIG [--json] [--plot FILE.png]``: the planter's kinematics.

Exit 0 when every constraint is met, 1 when one is missed (objectives are
reported with their values; they have no pass/fail), 2 on bad input.
"""
from __future__ import annotations

from .options import add_common, add_config, print_json
from export.config import validated_config


def add_parser(sub):
    p = sub.add_parser("analyze", help="analyse the planter design of a config",
                       description="Analyse the planter design of a config: tips at the targets, "
                                   "each requirement's status, depth, swing, pitch-curve shape.")
    add_config(p, "TOML file with a [planter] table")
    add_common(p, json="print one JSON object")
    p.add_argument("--plot", metavar="FILE.png", help="draw trajectories, beak poses and ratio")
    return p


def run(args) -> int:
    data = validated_config(args.config, "planter")
    # the engines load only now: a user error or --help does not wait for them
    from export.pipeline.planter import analyse
    from export.report.duckbill import duckbill_text
    from export.report.planter import planter_text
    from export.report.planting import planting_text
    summary, ok = analyse(data, args.plot)
    if args.json:
        print_json(summary)
    else:
        print(planter_text(summary) + "\n" + duckbill_text(summary["duckbill"]) + "\n"
              + planting_text(summary["planting"]))
    return 0 if ok else 1                # a missed constraint or a failing duckbill
