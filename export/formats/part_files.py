"""Writing plate profiles of parts as DXF: one file per separate piece.

The files themselves are written by the gear engine's writer
(:func:`export.formats.dxf.write_profile_dxf`: R2010, mm, layers OUTLINE / HOLES /
MARKS / REFERENCE, fitted arcs, fixed metadata) and checked by ``check_dxf``;
solids go through :func:`export.formats.stl.write_stl`.  This module adds what
plate *parts* need on top: profiles with several outer contours become one DXF
per piece (the writer takes one outline).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from export.formats.dxf import CircleHole, profile_dxf_bytes
from export.parts.geometry import Profile
from geargen.planar import points_inside, ring_edges


def profile_pieces(profile: Profile) -> list[tuple[np.ndarray, list]]:
    """(outer ring, its holes) for each outer contour of a profile."""
    outers = list(profile.outer)
    holes = list(profile.holes)
    pieces: list[tuple[np.ndarray, list]] = [(o, []) for o in outers]
    for h in holes:
        for o, hs in pieces:
            if points_inside(h[:1], ring_edges(o))[0]:
                hs.append(h[::-1])
                break
    return pieces


def _drawn_hole(profile: Profile, ring):
    """A contour as the drawing gives it: a CIRCLE when the profile says it is round."""
    c = profile.round_hole(ring)
    return ring if c is None else CircleHole((c[0], c[1]), c[2])


def profile_dxf_pieces(profile: Profile, reference=()) -> list[bytes]:
    """The DXF bytes of each separate piece of a plate profile (the gear engine's writer;
    ``reference`` curves go with the first piece); round contours (``profile.circles``)
    are CIRCLE entities."""
    return [profile_dxf_bytes(_drawn_hole(profile, outer), holes=[_drawn_hole(profile, h) for h in holes],
                              reference=reference if k == 0 else ())
            for k, (outer, holes) in enumerate(profile_pieces(profile))]


def write_profile(path, profile: Profile, reference=()) -> list[Path]:
    """Write a plate profile with the gear engine's DXF writer: one file per piece.

    Returns the paths written (``path``; or ``stem_1.dxf``, ``stem_2.dxf``... when the
    profile has several separate pieces).
    """
    path = Path(path)
    pieces = profile_dxf_pieces(profile, reference)
    out = []
    for k, data in enumerate(pieces):
        p = path if len(pieces) == 1 else path.with_name(f"{path.stem}_{k + 1}{path.suffix}")
        p.write_bytes(data)
        out.append(p)
    return out
