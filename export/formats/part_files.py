"""Writing part files: STL solids and DXF plate profiles, and checking them.

The files themselves are written by the gear engine's writers
(:func:`export.formats.dxf.write_profile_dxf`: R2010, mm, layers OUTLINE / HOLES /
MARKS / REFERENCE, fitted arcs, fixed metadata; :func:`export.formats.stl.write_stl`:
binary, deterministic) and checked by their checkers (``check_dxf``,
``check_stl``).  This module adds what plate *parts* need on top: profiles
with several outer contours become one DXF per piece (the writer takes one
outline), and ``stl_bytes`` for the merged assembly STL.
"""
from __future__ import annotations

from pathlib import Path

import manifold3d as m3d
import numpy as np
import trimesh

from export.parts.geometry import Profile
from export.parts.solids import to_trimesh
from geargen.planar import points_inside, ring_edges


def stl_bytes(solid: m3d.Manifold) -> bytes:
    """Binary STL of a solid (deterministic: fixed header, no timestamp)."""
    mesh = to_trimesh(solid)
    data = trimesh.exchange.stl.export_stl(mesh)
    return b"geargen binary STL, mm".ljust(80, b" ") + data[80:]


# ------------------------------------------------------------------ the gear engine's writers
def profile_pieces(profile: Profile) -> list[tuple[np.ndarray, list]]:
    """(outer ring, its holes) for each outer contour of a profile."""
    outers = list(profile.outer)
    holes = list(profile.holes)
    pieces = [(o, []) for o in outers]
    for h in holes:
        for o, hs in pieces:
            if points_inside(h[:1], ring_edges(o))[0]:
                hs.append(h[::-1])
                break
    return pieces


def write_profile(path, profile: Profile, reference=()) -> list[Path]:
    """Write a plate profile with the gear engine's DXF writer: one file per piece.

    Returns the paths written (``path``; or ``stem_1.dxf``, ``stem_2.dxf``... when the
    profile has several separate pieces).
    """
    from export.formats.dxf import write_profile_dxf
    path = Path(path)
    pieces = profile_pieces(profile)
    out = []
    for k, (outer, holes) in enumerate(pieces):
        p = path if len(pieces) == 1 else path.with_name(f"{path.stem}_{k + 1}{path.suffix}")
        write_profile_dxf(p, outer, holes=holes, reference=reference if k == 0 else ())
        out.append(p)
    return out


def write_solid_stl(path, solid: m3d.Manifold) -> Path:
    """Binary STL of a solid with the gear engine's writer."""
    from export.parts.solids import to_trimesh
    from export.formats.stl import write_stl as engine_write_stl
    return engine_write_stl(path, to_trimesh(solid))
