"""Flat-pattern DXF of a bent sheet part: the part writer's outline and holes, plus the
bend lines as open LINE entities on their own layer ``BEND`` (never cut)."""
from __future__ import annotations

import io
from pathlib import Path

import ezdxf

from export.formats.dxf import read_contours
from export.formats.part_files import write_profile
from export.parts.geometry import Profile
from geargen.polyline import polygon_area

BEND_LAYER = "BEND"


def write_flat_pattern(path, profile: Profile, bends) -> Path:
    """Flat pattern DXF: the part writer's outline and holes, plus open bend LINEs on BEND."""
    path = Path(path)
    (written,) = write_profile(path, profile)
    saved = ezdxf.options.write_fixed_meta_data_for_testing
    try:
        ezdxf.options.write_fixed_meta_data_for_testing = True
        doc = ezdxf.readfile(str(written))
        if BEND_LAYER not in doc.layers:
            doc.layers.add(BEND_LAYER, color=5, linetype="DASHED" if "DASHED" in doc.linetypes
                           else "CONTINUOUS")
        msp = doc.modelspace()
        for p0, p1 in bends:
            msp.add_line((float(p0[0]), float(p0[1])), (float(p1[0]), float(p1[1])),
                         dxfattribs={"layer": BEND_LAYER})
        stream = io.StringIO()
        doc.write(stream)
        path.write_bytes(stream.getvalue().encode("utf-8"))
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = saved
    return path


def read_back_flat(path) -> dict:
    """What a flat-pattern DXF holds: outline area, hole count, bend lines (open, on BEND)."""
    doc, outlines, _ = read_contours(path, "OUTLINE")
    _, holes, _ = read_contours(path, "HOLES")
    lines = [((e.dxf.start.x, e.dxf.start.y), (e.dxf.end.x, e.dxf.end.y))
             for e in ezdxf.readfile(str(path)).modelspace().query(f'LINE[layer=="{BEND_LAYER}"]')]
    area = sum(abs(polygon_area(o)) for o in outlines) - sum(abs(polygon_area(h)) for h in holes)
    return {"area": area, "outlines": len(outlines), "holes": len(holes), "bends": lines}
