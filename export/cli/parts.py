"""``geargen parts CONFIG -o OUT [--force] [--json]``: every part as STL, plates as DXF.

Writes ``OUT/planter/*.stl|dxf``, ``OUT/picker/*.stl|dxf`` and ``OUT/parts.json``
(dimensions, z layers, files) atomically: a failed run leaves no OUT behind.
"""
from __future__ import annotations

import json

from geargen.config import load_toml
from export.formats.folders import atomic_output_dir
from export.pipeline.parts import load_mechanisms, write_parts


def add_parser(sub):
    p = sub.add_parser("parts", help="write the part solids (STL) and plate profiles (DXF)")
    p.add_argument("config", metavar="CONFIG", help="TOML file with [planter] and/or [picker]")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output folder")
    p.add_argument("--force", action="store_true", help="replace a non-empty OUT folder")
    p.add_argument("--json", action="store_true", help="print the manifest as JSON")
    return p


def run(args) -> int:
    from export.config import build_config
    from export.formats.folders import check_output_dir
    data = load_toml(args.config)
    build_config(data)                              # every table, before any solid is built
    check_output_dir(args.output, args.force)
    mech = load_mechanisms(data)
    with atomic_output_dir(args.output, args.force) as tmp:
        manifest = write_parts(mech, tmp)
    if args.json:
        print(json.dumps(manifest, indent=2, sort_keys=True))
    else:
        for kind, entry in manifest["mechanisms"].items():
            files = sum(len(p["files"]) for p in entry["parts"])
            print(f"{kind}: {len(entry['parts'])} parts, {files} files in {args.output}/{kind}")
            for p in entry["parts"]:
                mark = "  (placeholder)" if p["placeholder"] else ""
                print(f"  {p['name']:24s} z {p['z'][0]:7.2f} .. {p['z'][1]:7.2f} mm  "
                      f"{', '.join(f.split('/')[-1] for f in p['files'])}{mark}")
    return 0
