"""``geargen assemble CONFIG --angle DEG -o FILE``: the assembly at one pose, or a cycle.

``FILE`` by extension: ``.glb`` (coloured parts), ``.stl`` (one merged binary
STL), ``.3mf`` (a real 3MF package, one object per part, mm), ``.gif``
(side-view animation over one cycle, ``--frames`` frames).  An existing FILE is
replaced only with ``--force`` (the same rule as output folders).  The input angle is the planter's carrier turn from
target 1 and the picker's crank turn from the throwing dead point (deg); with
both mechanisms in the config the picker is placed beside the planter.
"""
from __future__ import annotations

import math
from pathlib import Path

from .options import add_common, add_config
from export.config import validated_config
from export.formats import ASSEMBLY_FORMATS as FORMATS
from export.formats.folders import check_output_file
from geargen.errors import ConfigError

#: deg: ten turns either way covers every pose; beyond, float turns lose precision.
MAX_ANGLE = 3600.0


def add_parser(sub):
    p = sub.add_parser("assemble", help="assembly mesh at an input angle (GLB/STL/3MF) or a GIF of a cycle")
    add_config(p, "TOML file with [planter] and/or [picker]")
    p.add_argument("--angle", type=float, default=0.0, metavar="DEG",
                   help="input angle (deg): planter carrier turn from target 1, picker crank "
                        "turn from the throw (default 0)")
    add_common(p, output="output file: " + ", ".join(FORMATS[:-1]) + " or " + FORMATS[-1],
               metavar="FILE", force="replace an existing FILE")
    p.add_argument("--mechanism", choices=("all", "planter", "picker"), default="all")
    p.add_argument("--frames", type=int, default=36, help="GIF frames per cycle (default 36)")
    return p


def run(args) -> int:
    check_assemble_options(args.output, args.angle, args.frames, args.force)
    data = validated_config(args.config, "any" if args.mechanism == "all" else args.mechanism)
    # the engines load only now: a user error or --help does not wait for them
    from export.pipeline.assembly import assemble_file
    kind, n = assemble_file(data, args.output, args.angle, args.mechanism, args.frames, args.force)
    if kind == "gif":
        print(f"{args.output}: side-view animation, {n} frames over one cycle")
    else:
        print(f"{args.output}: {kind.upper()}, {n} parts at {args.angle:g} deg")
    return 0


def check_assemble_options(output, angle: float, frames: int, force: bool) -> None:
    """The command's own options, before the config is read."""
    ext = Path(output).suffix.lower()
    if ext not in FORMATS:
        raise ConfigError("--output", output, "a file name ending in " + ", ".join(FORMATS))
    if not 2 <= frames <= 720:
        raise ConfigError("--frames", frames, "an integer in [2, 720]")
    if not (math.isfinite(angle) and abs(angle) <= MAX_ANGLE):
        raise ConfigError("--angle", angle, f"a finite angle in [-{MAX_ANGLE:g}, {MAX_ANGLE:g}] deg")
    check_output_file(output, force=force)
