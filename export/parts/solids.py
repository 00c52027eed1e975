"""Extruded plate solids (manifold3d) and their conversion to trimesh.

Generic: any closed outline with holes and optional engraved marks; the gear
writer, plates and arms all use it.
"""
from __future__ import annotations

import math

import manifold3d
import numpy as np
import trimesh

from geargen.polyline import polygon_area


def _ccw(xy) -> np.ndarray:
    xy = np.asarray(xy, dtype=float)
    return xy if polygon_area(xy) > 0 else xy[::-1]


def circle_polygon(center, radius: float, chordal_tolerance: float = 0.002) -> np.ndarray:
    """A circle as a CCW polygon whose chords stay within ``chordal_tolerance`` (mm)."""
    step = 2.0 * math.acos(max(1.0 - chordal_tolerance / radius, -1.0))
    n = max(int(math.ceil(2.0 * math.pi / step)), 12)
    t = np.arange(n) * (2.0 * math.pi / n)
    return np.asarray(center, dtype=float) + radius * np.stack([np.cos(t), np.sin(t)], axis=-1)


def extrude_profile(outline, holes=(), height: float = 10.0, marks=(),
                    mark_depth: float = 0.0) -> manifold3d.Manifold:
    """Extrude a closed outline (minus holes) to ``height`` along +z.

    Parameters
    ----------
    outline : ndarray (M, 2)
        Outer contour (mm), either orientation.
    holes : sequence of ndarray (K, 2)
        Through holes.
    height : float
        Plate thickness (mm).
    marks : sequence of ndarray (K, 2)
        Closed contours engraved ``mark_depth`` deep into the top face.
    """
    if not height > 0:
        raise ValueError("height must be > 0")
    section = manifold3d.CrossSection([_ccw(outline)], manifold3d.FillRule.Positive)
    for h in holes:
        section = section - manifold3d.CrossSection([_ccw(h)], manifold3d.FillRule.Positive)
    solid = section.extrude(height)
    if marks and mark_depth > 0:
        cut = manifold3d.CrossSection([_ccw(m) for m in marks], manifold3d.FillRule.Positive)
        pocket = cut.extrude(mark_depth + 1.0).translate((0.0, 0.0, height - mark_depth))
        solid = solid - pocket
    return solid


def to_trimesh(solid: manifold3d.Manifold) -> trimesh.Trimesh:
    """A trimesh copy of a manifold (no merging or reordering)."""
    mesh = solid.to_mesh()
    verts = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
    faces = np.asarray(mesh.tri_verts, dtype=np.int64)
    return trimesh.Trimesh(vertices=verts, faces=faces, process=False)
