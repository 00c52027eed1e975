"""``geargen build [CONFIG] [-o OUT]``: the whole fabrication package (the main job)."""
from __future__ import annotations

import json

from export.build import DEFAULT_OUTPUT, build
from geargen.config import ConfigError


def add_parser(sub):
    p = sub.add_parser("build", help="write the complete fabrication package (default: the seed case)",
                       description="Write the complete fabrication package: planter analysis, "
                                   "gears, picker, parts (DXF/STL), assembly, interference check, "
                                   "report.md. The whole config is validated before any work.")
    p.add_argument("config", metavar="CONFIG", nargs="?",
                   help="TOML config (default: the built-in seed case, `geargen example seed`)")
    p.add_argument("-o", "--output", metavar="OUT", default=DEFAULT_OUTPUT,
                   help=f"output folder (default: {DEFAULT_OUTPUT})")
    p.add_argument("--synth", action="store_true", help="synthesise the planter design first")
    p.add_argument("--seed", type=int, help="random seed of the synthesis")
    p.add_argument("--poses", type=int, default=None,
                   help="interference-check poses per cycle (default [check].poses); fewer is cheaper")
    p.add_argument("--no-animation", action="store_true",
                   help="skip the assembly's side-view GIFs (a cheaper build)")
    p.add_argument("--force", action="store_true", help="replace a non-empty OUT")
    p.add_argument("--quiet", action="store_true", help="no progress lines (stderr)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    return p


def run(args) -> int:
    if args.poses is not None and not 36 <= args.poses <= 100000:
        raise ConfigError("--poses", args.poses, "an integer in [36, 100000]")
    import contextlib
    from export.progress import reporting, stderr_line
    quiet = args.quiet or args.json
    progress = None if quiet else stderr_line
    with (contextlib.nullcontext() if quiet else reporting(stderr_line)):
        result = build(args.config, args.output, synth=args.synth, seed=args.seed,
                       force=args.force, progress=progress, poses=args.poses,
                       animation=not args.no_animation)
    if args.json:
        print(json.dumps({"out": str(result.out), "clean": result.clean,
                          "verdicts": result.summary["verdicts"],
                          "files": [e.as_dict() for e in result.files]}, indent=2))
    else:
        failed = [k for k, ok in result.summary["verdicts"].items() if not ok]
        print(f"wrote {len(result.files) + 1} files to {result.out}/ "
              f"(report.md, manifest.json, summary.json); verdict: "
              + ("clean" if result.clean else "NOT CLEAN: " + "; ".join(failed)))
    return result.exit_code
