"""``geargen assemble CONFIG --angle DEG -o FILE``: the assembly at one pose, or a cycle.

``FILE`` by extension: ``.glb`` (coloured parts), ``.stl`` (one merged binary
STL), ``.3mf`` (a real 3MF package, one object per part, mm), ``.gif``
(side-view animation over one cycle, ``--frames`` frames).  An existing FILE is
replaced only with ``--force`` (the same rule as output folders).  The input angle is the planter's carrier turn from
target 1 and the picker's crank turn from the throwing dead point (deg); with
both mechanisms in the config the picker is placed beside the planter.
"""
from __future__ import annotations

from .options import add_common, add_config
from export.formats import ASSEMBLY_FORMATS as FORMATS
from geargen.config import load_toml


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
    # the engines load here, not when the parser is built: a usage error or --help
    # does not wait for them
    from export.pipeline.assembly import assemble_file, check_assemble_options
    check_assemble_options(args.output, args.angle, args.frames, args.force)
    kind, n = assemble_file(load_toml(args.config), args.output, args.angle, args.mechanism,
                            args.frames, args.force)
    if kind == "gif":
        print(f"{args.output}: side-view animation, {n} frames over one cycle")
    else:
        print(f"{args.output}: {kind.upper()}, {n} parts at {args.angle:g} deg")
    return 0
