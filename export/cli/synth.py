"""``geargen synth CONFIG -o OUT``: optimise the planter design under the config's requirements."""
from __future__ import annotations

import sys

from .options import add_common, add_config, print_json
from export.config import validated_config


def add_parser(sub):
    p = sub.add_parser("synth", help="synthesise the planter design (multi-objective GA)")
    add_config(p, "TOML file with a [planter] table")
    add_common(p, output="output folder")
    p.add_argument("--seed", type=int, help="random seed (default: planter.synthesis.seed)")
    p.add_argument("--pop", type=int, help="population size (default 400)")
    p.add_argument("--gens", type=int, help="maximum generations (default 150)")
    add_common(p, force="replace a non-empty OUT", quiet="no progress lines", json="print a JSON summary")
    return p


def run(args) -> int:
    data = validated_config(args.config, "planter", synthesis=True)
    # the engines load only now: a user error or --help does not wait for them
    from export.pipeline.synth import SYNTH_FILES, synth_package
    from export.report.synthesis import synth_text, unmet_lines
    overrides = {"seed": args.seed, "pop": args.pop, "gens": args.gens}
    out, s = synth_package(data, args.output, overrides, force=args.force,
                           stream=None if args.quiet else sys.stderr)
    if args.json:
        print_json(s)
    else:
        print(synth_text(s))
        print(f"wrote {out}/{', '.join(SYNTH_FILES)}")
    for line in unmet_lines(s):
        print(line, file=sys.stderr)
    return 0 if s["feasible"] and s.get("release", {}).get("passed", 1) else 1
