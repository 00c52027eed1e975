"""Flat-pattern DXF of a bent sheet part: the part writer's outline and holes, plus the
bend lines as open LINE entities on their own layer ``BEND`` (never cut)."""
from __future__ import annotations

import io
from pathlib import Path

import ezdxf
import numpy as np

from export.formats.dxf import doc_bytes, fixed_metadata, read_contours
from export.formats.part_files import profile_dxf_pieces
from export.parts.geometry import Profile
from geargen.polyline import region_area

BEND_LAYER = "BEND"
#: Layer of the workshop's notes that are not bends (TEXT only, never cut).
NOTE_LAYER = "NOTES"


def flat_pattern_bytes(profile: Profile, bends, note: str = "", notes=()) -> bytes:
    """Flat pattern DXF bytes: the part writer's outline and holes (one piece), plus open
    bend LINEs on BEND with ``note`` (radius, K-factor, angle, direction) as TEXT beside each;
    ``notes``: (text, (x, y)) written as TEXT at (x, y) on NOTES (an edge to finish)."""
    (data,) = profile_dxf_pieces(_start_off_the_bends(profile, bends))
    with fixed_metadata():
        doc = ezdxf.read(io.StringIO(data.decode("utf-8")))
    if BEND_LAYER not in doc.layers:
        doc.layers.add(BEND_LAYER, color=5, linetype="DASHED" if "DASHED" in doc.linetypes
                       else "CONTINUOUS")
    msp = doc.modelspace()
    for p0, p1 in bends:
        msp.add_line((float(p0[0]), float(p0[1])), (float(p1[0]), float(p1[1])),
                     dxfattribs={"layer": BEND_LAYER})
        if note:
            mid = (0.5 * (float(p0[0]) + float(p1[0])), 0.5 * (float(p0[1]) + float(p1[1])) + 0.5)
            msp.add_text(note, height=1.5, dxfattribs={"layer": BEND_LAYER, "insert": mid})
    if notes and NOTE_LAYER not in doc.layers:
        doc.layers.add(NOTE_LAYER, color=2)
    for text, (x, y) in notes:
        msp.add_text(text, height=1.5, dxfattribs={"layer": NOTE_LAYER,
                                                   "insert": (float(x), float(y))})
    return doc_bytes(doc)


def _start_off_the_bends(profile: Profile, bends) -> Profile:
    """The profile with each ring starting at a vertex no bend line ends at.

    Why: the writer chains a ring's entities from its first vertex, so that vertex is an
    entity end; a bend LINE ending there would touch it, and a reader that joins touching
    entities into paths (OpenSCAD) would splice the bend into the cut outline.
    """
    ends = np.array([p for line in bends for p in line], dtype=float).reshape(-1, 2)
    rings = []
    for r in profile.rings:
        free = np.nonzero(np.min(np.hypot(*(r[:, None, :] - ends[None]).transpose(2, 0, 1)),
                                 axis=1) > 1e-6)[0] if len(ends) else np.array([0])
        rings.append(np.roll(r, -int(free[0]), axis=0) if free.size else r)
    return Profile(tuple(rings), profile.circles)


def write_flat_pattern(path, profile: Profile, bends, note: str = "", notes=()) -> Path:
    """Write :func:`flat_pattern_bytes` to ``path``."""
    path = Path(path)
    path.write_bytes(flat_pattern_bytes(profile, bends, note, notes))
    return path


def read_back_flat(path) -> dict:
    """What a flat-pattern DXF holds: outline area, hole count, bend lines (open, on BEND),
    the bend notes (TEXT on BEND) and the other notes (TEXT on NOTES)."""
    doc, outlines, _ = read_contours(path, "OUTLINE")         # the one read from disk
    _, holes, _ = read_contours(path, "HOLES", doc=doc)
    lines = [((e.dxf.start.x, e.dxf.start.y), (e.dxf.end.x, e.dxf.end.y))
             for e in doc.modelspace().query(f'LINE[layer=="{BEND_LAYER}"]')]
    notes = [e.dxf.text for e in doc.modelspace().query(f'TEXT[layer=="{BEND_LAYER}"]')]
    other = [e.dxf.text for e in doc.modelspace().query(f'TEXT[layer=="{NOTE_LAYER}"]')]
    area = region_area(outlines, holes)
    return {"area": area, "outlines": len(outlines), "holes": len(holes), "bends": lines,
            "notes": notes, "edge_notes": other}
