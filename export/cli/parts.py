"""``geargen parts CONFIG -o OUT [--force] [--json]``: every part as STL, plates as DXF.

Writes ``OUT/planter/*.stl|dxf``, ``OUT/picker/*.stl|dxf`` and ``OUT/parts.json``
(dimensions, z layers, files) atomically: a failed run leaves no OUT behind.
"""
from __future__ import annotations

from .options import add_common, add_config, print_json
from export.config import validated_config
from export.formats.folders import check_output_dir


def add_parser(sub):
    p = sub.add_parser("parts", help="write the part solids (STL) and plate profiles (DXF)")
    add_config(p, "TOML file with [planter] and/or [picker]")
    add_common(p, output="output folder", force="replace a non-empty OUT folder",
               json="print the manifest as JSON")
    return p


def run(args) -> int:
    data = validated_config(args.config)
    check_output_dir(args.output, args.force)
    # the engines load only now: a user error or --help does not wait for them
    from export.pipeline.parts import parts_package
    manifest = parts_package(data, args.output, args.force)
    if args.json:
        print_json(manifest)
        return 0
    for kind, entry in manifest["mechanisms"].items():
        files = sum(len(p["files"]) for p in entry["parts"])
        print(f"{kind}: {len(entry['parts'])} parts, {files} files in {args.output}/{kind}")
        for p in entry["parts"]:
            mark = "  (placeholder)" if p["placeholder"] else ""
            print(f"  {p['name']:24s} z {p['z'][0]:7.2f} .. {p['z'][1]:7.2f} mm  "
                  f"{', '.join(f.split('/')[-1] for f in p['files'])}{mark}")
    return 0
