"""``geargen check CONFIG [--json] [--poses N]``: full-cycle interference check.

Exit 0: clean; 1: interference found (parts collide, or a gear mesh fails its
check); 2: bad input.  ``--json`` prints ``clean``, ``pairs`` (``a``, ``b``,
``min_clearance`` mm, ``angle`` deg, ...), ``collisions`` (pairs with their
angle ranges and overlap volume), ``tight``, ``excluded`` (with reasons),
``checks`` (gear meshes) and ``sweeps`` (poses, timing).
"""
from __future__ import annotations

import json

from geargen.config import ConfigError, load_toml
from export.pipeline.parts import check, load_selected


def add_parser(sub):
    p = sub.add_parser("check", help="interference check of the assembly over a full cycle")
    p.add_argument("config", metavar="CONFIG", help="TOML file with [planter] and/or [picker]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--poses", type=int, default=None, help="coarse poses per cycle (default [check].poses)")
    p.add_argument("--mechanism", choices=("all", "planter", "picker"), default="all")
    p.add_argument("--quiet", action="store_true", help="no progress lines (stderr)")
    return p


def run(args) -> int:
    if args.poses is not None and not 36 <= args.poses <= 100000:
        raise ConfigError("--poses", args.poses, "an integer in [36, 100000]")
    import contextlib
    from export.config import build_config
    from export.progress import reporting, stderr_line
    data = load_toml(args.config)
    build_config(data, need="any" if args.mechanism == "all" else args.mechanism)
    mech = load_selected(data, args.mechanism)
    with (contextlib.nullcontext() if args.quiet else reporting(stderr_line)):
        report = check(mech, args.poses,
                       progress=None if args.quiet else stderr_line)
    print(json.dumps(report.as_dict(), indent=2) if args.json else report.text())
    return report.exit_code
