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

from geargen.config import ConfigError, load_toml
from export.formats.folders import atomic_output_file, check_output_file
from export.pipeline.parts import assemble, load_selected

FORMATS = (".glb", ".stl", ".3mf", ".gif")
#: deg: ten turns either way covers every pose; beyond, float turns lose precision.
MAX_ANGLE = 3600.0


def add_parser(sub):
    p = sub.add_parser("assemble", help="assembly mesh at an input angle (GLB/STL/3MF) or a GIF of a cycle")
    p.add_argument("config", metavar="CONFIG", help="TOML file with [planter] and/or [picker]")
    p.add_argument("--angle", type=float, default=0.0, metavar="DEG",
                   help="input angle (deg): planter carrier turn from target 1, picker crank "
                        "turn from the throw (default 0)")
    p.add_argument("-o", "--output", metavar="FILE", required=True,
                   help="output file: .glb, .stl, .3mf or .gif")
    p.add_argument("--force", action="store_true", help="replace an existing FILE")
    p.add_argument("--mechanism", choices=("all", "planter", "picker"), default="all")
    p.add_argument("--frames", type=int, default=36, help="GIF frames per cycle (default 36)")
    return p


def run(args) -> int:
    ext = Path(args.output).suffix.lower()
    if ext not in FORMATS:
        raise ConfigError("--output", args.output, "a file name ending in " + ", ".join(FORMATS))
    if not 2 <= args.frames <= 720:
        raise ConfigError("--frames", args.frames, "an integer in [2, 720]")
    if not (math.isfinite(args.angle) and abs(args.angle) <= MAX_ANGLE):
        raise ConfigError("--angle", args.angle, f"a finite angle in [-{MAX_ANGLE:g}, {MAX_ANGLE:g}] deg")
    check_output_file(args.output, force=args.force)
    from export.config import build_config
    data = load_toml(args.config)
    build_config(data, need="any" if args.mechanism == "all" else args.mechanism)
    mech = load_selected(data, args.mechanism)
    if ext == ".gif":
        from export.pipeline.animation import side_view_gif  # matplotlib loads only when drawing
        if len(mech.models) > 1:
            raise ConfigError("--mechanism", "all", "planter or picker for a GIF (one mechanism per animation)")
        with atomic_output_file(args.output, force=args.force) as tmp:
            n = side_view_gif(tmp, mech.models[0], args.frames, extra=mech.check_objects())
        print(f"{args.output}: side-view animation, {n} frames over one cycle")
        return 0
    from export.formats.assembly import write_assembly
    solids = assemble(mech, args.angle)
    with atomic_output_file(args.output, force=args.force) as tmp:
        fmt = write_assembly(tmp, solids, ext.lstrip("."))
    print(f"{args.output}: {fmt.upper()}, {len(solids)} parts at {args.angle:g} deg")
    return 0
