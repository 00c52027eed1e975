"""``geargen build [CONFIG] [-o OUT]``: the whole fabrication package (the main job)."""
from __future__ import annotations

from export.build import DEFAULT_OUTPUT, build
from .options import (add_common, add_config, add_poses, checked_jobs, checked_poses,
                      print_json, progress_lines)


def add_parser(sub):
    p = sub.add_parser("build", help="write the complete fabrication package (default: the seed case)",
                       description="Write the complete fabrication package: planter analysis, "
                                   "gears, picker, parts (DXF/STL), assembly, interference check, "
                                   "report.md. The whole config is validated before any work.")
    add_config(p, "TOML config (default: the built-in seed case, `geargen example seed`)", nargs="?")
    add_common(p, output=f"output folder (default: {DEFAULT_OUTPUT})", default=DEFAULT_OUTPUT)
    p.add_argument("--synth", action="store_true", help="synthesise the planter design first")
    p.add_argument("--seed", type=int, help="random seed of the synthesis")
    add_poses(p, "interference-check poses per cycle (default [check].poses); fewer is cheaper")
    p.add_argument("--no-animation", action="store_true",
                   help="skip the assembly's side-view GIFs (a cheaper build)")
    add_common(p, jobs=True)
    add_common(p, force="replace a non-empty OUT", quiet="no progress lines (stderr)",
               json="print the summary as JSON")
    return p


def run(args) -> int:
    poses = checked_poses(args)
    jobs = checked_jobs(args)
    context, progress = progress_lines(args.quiet or args.json)
    with context:
        result = build(args.config, args.output, synth=args.synth, seed=args.seed,
                       force=args.force, progress=progress, poses=poses,
                       animation=not args.no_animation, jobs=jobs)
    from export.report.build import verdict_line       # loaded after the config's checks
    if args.json:
        print_json({"out": str(result.out), "clean": result.clean,
                    "verdicts": result.summary["verdicts"],
                    "files": [e.as_dict() for e in result.files]})
    else:
        print(f"wrote {len(result.files) + 1} files to {result.out}/ "
              f"(report.md, manifest.json, summary.json); verdict: "
              + verdict_line(result.summary.get("failed", ())))
    return result.exit_code
