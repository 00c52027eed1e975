"""``geargen check CONFIG [--json] [--poses N]``: full-cycle interference check.

Exit 0: clean; 1: interference found (parts collide, or a gear mesh fails its
check); 2: bad input.  ``--json`` prints ``clean``, ``pairs`` (``a``, ``b``,
``min_clearance`` mm, ``angle`` deg, ...), ``collisions`` (pairs with their
angle ranges and overlap volume), ``tight``, ``excluded`` (with reasons),
``checks`` (gear meshes) and ``sweeps`` (poses, timing).
"""
from __future__ import annotations

from .options import (add_common, add_config, add_poses, checked_jobs, checked_poses,
                      print_json, progress_lines)
from export import workers
from export.config import validated_config


def add_parser(sub):
    p = sub.add_parser("check", help="interference check of the assembly over a full cycle")
    add_config(p, "TOML file with [planter] and/or [picker]")
    add_common(p, json="print one JSON object")
    add_poses(p, "coarse poses per cycle (default [check].poses)")
    p.add_argument("--mechanism", choices=("all", "planter", "picker"), default="all")
    add_common(p, jobs=True)
    add_common(p, quiet="no progress lines (stderr)")
    return p


def run(args) -> int:
    poses = checked_poses(args)
    jobs = checked_jobs(args)
    data = validated_config(args.config, "any" if args.mechanism == "all" else args.mechanism)
    # the engines load only now: a user error or --help does not wait for them
    from export.pipeline.check import check
    from export.pipeline.mechanisms import load_checked
    context, progress = progress_lines(args.quiet)
    mech = load_checked(data, args.mechanism)
    with context, workers.using(jobs):
        report = check(mech, poses, progress=progress)
    if args.json:
        print_json(report.as_dict())
    else:
        print(report.text())
    return report.exit_code
