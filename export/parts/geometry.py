"""Plane geometry and solids of parts: rings, profiles, prisms, extrusion, planar transforms.

Every part of both mechanisms is a union of *prisms*: a plane profile (outer
boundary plus holes, in the part's own frame, mm) extruded along z between
``z0`` and ``z1``.  A profile is built with the solid kernel's cross-section
booleans and kept as vertex arrays, so one source feeds the DXF outline, the
STL solid and the interference sweep.  The gear writer's plates (outline,
bore, engraved phase mark) are extruded here too (:func:`extrude_profile`).

Ring convention: each ring is an ``(n, 2)`` float array, first vertex not
repeated; outer rings counter-clockwise, holes clockwise (Clipper's output).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from geargen import solid_kernel as kernel
from geargen.polyline import polygon_area
from geargen.teeth import GearProfile

#: Default chordal tolerance of arcs in part profiles (mm).
ARC_TOLERANCE = 0.05


# ---------------------------------------------------------------------- rings and sections
def ccw(xy) -> np.ndarray:
    """One ring, counter-clockwise (the one orientation rule: reversed when its area is < 0)."""
    xy = np.asarray(xy, float)
    return xy[::-1] if polygon_area(xy) < 0 else xy


def circle_segments(radius: float, tol: float = ARC_TOLERANCE) -> int:
    """Segments for a circle of ``radius`` so the chord error is below ``tol`` (>= 12)."""
    if radius <= tol:
        return 12
    return max(12, int(math.ceil(math.pi / math.acos(1.0 - tol / radius))))


def circle_ring(center, radius: float, tol: float = ARC_TOLERANCE) -> np.ndarray:
    """A circle as a CCW ring (n, 2) whose chords stay within ``tol`` (mm) of it."""
    t = np.linspace(0.0, 2 * math.pi, circle_segments(radius, tol), endpoint=False)
    return np.column_stack([np.cos(t), np.sin(t)]) * radius + np.asarray(center, float)


def circle(center, radius: float, tol: float = ARC_TOLERANCE) -> kernel.Section:
    """A circle (polygon with chord error <= tol) centred at ``center``."""
    return kernel.section([circle_ring(center, radius, tol)])


def round_hole_of(ring, circles, tol: float = 1e-6) -> tuple | None:
    """The circle (cx, cy, r) among ``circles`` that ``ring`` (a hole, or a round part's
    outline) facets: its vertex mean at the
    centre and every vertex between r and r / cos(pi / n) from it (a polygon of n edges
    touching the circle from outside, or of n vertices on it), else None."""
    v = np.asarray(ring, float)
    m = v.mean(axis=0)
    for cx, cy, r in circles:
        if math.hypot(m[0] - cx, m[1] - cy) > tol:
            continue
        d = np.hypot(v[:, 0] - cx, v[:, 1] - cy)
        if d.min() >= r - tol and d.max() <= r / math.cos(math.pi / len(v)) + tol:
            return (cx, cy, r)
    return None


def polygon(xy) -> kernel.Section:
    """A cross-section from one ring (any orientation)."""
    return kernel.section([ccw(xy)])


def hull_circles(centers, radii, tol: float = ARC_TOLERANCE) -> kernel.Section:
    """Convex hull of circles: a link bar, a rounded plate."""
    return kernel.hull_sections([circle(c, r, tol) for c, r in zip(centers, radii)])


def union(sections) -> kernel.Section:
    return kernel.union_sections(sections)


@dataclass(frozen=True)
class Profile:
    """A plane region: outer rings and holes (mm), in a part frame.

    Attributes
    ----------
    rings : tuple of ndarray, each (n, 2)
        Closed rings, first vertex not repeated; CCW = material on the left.
    circles : tuple of (cx, cy, r)
        The round holes as drawn (mm): a hole ring faceted about one of them
        (:func:`round_hole_of`) is a true circle in the drawing (a DXF CIRCLE) and in
        the drawing's read-back; the ring is the solid's faceting of it.
    """

    rings: tuple
    circles: tuple = field(default=(), compare=False, repr=False)

    @classmethod
    def of(cls, section: kernel.Section, circles=()) -> "Profile":
        rings = tuple(r for r in kernel.section_rings(section) if len(r) >= 3)
        if not rings:
            raise ValueError("empty profile")
        return cls(rings, tuple((float(x), float(y), float(r)) for x, y, r in circles))

    def round_hole(self, ring) -> tuple | None:
        """The circle (cx, cy, r) of :attr:`circles` that ``ring`` facets, else None."""
        return round_hole_of(ring, self.circles)

    def drawn_rings(self, tol: float = 1e-4) -> tuple:
        """The rings as drawn: each round contour its true circle (chords within ``tol`` mm,
        the ring's orientation), the other rings as they are."""
        out = []
        for r in self.rings:
            hole = self.round_hole(r)
            c = None
            if hole is not None:
                c = circle_ring(hole[:2], hole[2], tol)
                c = c[::-1] if polygon_area(r) < 0 else c
            out.append(r if c is None else c)
        return tuple(out)

    def section(self) -> kernel.Section:
        return kernel.section(self.rings, "non_zero")

    @property
    def outer(self) -> tuple:
        return tuple(r for r in self.rings if polygon_area(r) > 0)

    @property
    def holes(self) -> tuple:
        return tuple(r for r in self.rings if polygon_area(r) < 0)

    @property
    def area(self) -> float:
        return sum(polygon_area(r) for r in self.rings)

    @property
    def vertices(self) -> np.ndarray:
        return np.concatenate(self.rings)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        v = self.vertices
        return v.min(axis=0), v.max(axis=0)

    def segments(self) -> np.ndarray:
        """All boundary edges, shape (S, 2, 2)."""
        return np.concatenate([np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in self.rings])


# ---------------------------------------------------------------------- solids
def extrude(section: kernel.Section, height: float, z0: float = 0.0) -> kernel.Solid:
    """``section`` extruded along +z by ``height`` from ``z0`` (mm)."""
    return kernel.extrude(section, height, z0)


def extrude_profile(outline, holes=(), height: float = 10.0, marks=(),
                    mark_depth: float = 0.0) -> kernel.Solid:
    """Extrude a closed outline (minus holes) to ``height`` along +z (the gear plates).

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
    section = kernel.section([ccw(outline)])
    for h in holes:
        section = section - kernel.section([ccw(h)])
    solid = extrude(section, height)
    if marks and mark_depth > 0:
        cut = kernel.section([ccw(m) for m in marks])
        solid = solid - extrude(cut, mark_depth + 1.0, height - mark_depth)
    return solid


def to_trimesh(solid: kernel.Solid) -> trimesh.Trimesh:
    """A trimesh copy of a kernel solid (no merging or reordering)."""
    verts, faces = kernel.mesh_arrays(solid)
    return trimesh.Trimesh(vertices=verts, faces=faces, process=False)


@dataclass(frozen=True)
class Prism:
    """``profile`` extruded from ``z0`` to ``z1`` (mm) in the part frame."""

    profile: Profile
    z0: float
    z1: float
    label: str = ""

    def solid(self) -> kernel.Solid:
        return extrude(self.profile.section(), self.z1 - self.z0, self.z0)


@dataclass(frozen=True)
class Part:
    """One part: prisms in its own frame plus what the workshop and the writers need.

    Attributes
    ----------
    name : str
        Unique id, e.g. ``"planter.arm1"``.
    prisms : tuple of Prism
    plate : bool
        True when the part is one plate of uniform thickness (a DXF profile is written).
    plate_stack : bool
        True when the part is a stack of plates (the housing, the picker's block):
        one DXF per plate.
    role : str
        Its material role, the key of ``[parts.<mechanism>.materials]`` (e.g. ``"shaft"``).
    material, note : str
        ``material`` is the name in the material table the role resolved to.
    color : tuple of 4 int
        RGBA for the assembly view.
    placeholder : bool
        True when the shape stands in for geometry not generated yet (e.g. gears from pitch curves).
    reference : tuple of ndarray (n, 2)
        Construction curves the plate's DXF draws on REFERENCE (pitch curves).
    gear : GearProfile or None
        A cut gear: its DXF is written by the gear writer (CIRCLE bore of ``bore`` mm).
    bore : float
        The gear's bore diameter (mm), with ``gear``.
    files : bool
        False for a posed instance whose files are written from its ``shape`` elsewhere.
    shape : str
        The part whose shape a posed instance is (its files' part), else "".
    quantity : int
        How many of this shape one machine needs (the manifest's count of its files).
    """

    name: str
    prisms: tuple
    plate: bool = True
    material: str = "steel"
    note: str = ""
    color: tuple = (160, 160, 170, 255)
    placeholder: bool = False
    plate_stack: bool = False
    role: str = ""
    reference: tuple = field(default=(), compare=False, repr=False)
    gear: GearProfile | None = field(default=None, compare=False, repr=False)
    bore: float = 0.0
    files: bool = True
    quantity: int = 1
    shape: str = ""

    def solid(self) -> kernel.Solid:
        return kernel.union_solids(p.solid() for p in self.prisms)

    @property
    def z_range(self) -> tuple[float, float]:
        return min(p.z0 for p in self.prisms), max(p.z1 for p in self.prisms)

    @property
    def thickness(self) -> float:
        z0, z1 = self.z_range
        return z1 - z0


# ---------------------------------------------------------------------- transforms
def rigid(angle, tx, ty) -> np.ndarray:
    """Planar rigid transforms, shape (..., 3, 3): rotate by ``angle`` (rad) then translate."""
    angle, tx, ty = np.broadcast_arrays(np.asarray(angle, float), np.asarray(tx, float),
                                        np.asarray(ty, float))
    c, s = np.cos(angle), np.sin(angle)
    T = np.zeros(angle.shape + (3, 3))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 2] = c, -s, tx
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2] = s, c, ty
    T[..., 2, 2] = 1.0
    return T


def rigid_about(angle, center) -> np.ndarray:
    """Planar rigid transforms (..., 3, 3): rotations by ``angle`` (rad) about the fixed
    point ``center`` (x, y)."""
    angle = np.asarray(angle, float)
    c, s = np.cos(angle), np.sin(angle)
    cx, cy = float(center[0]), float(center[1])
    return rigid(angle, cx - (c * cx - s * cy), cy - (s * cx + c * cy))


def apply(T: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Points ``xy`` (n, 2) under transforms ``T`` (..., 3, 3) -> (..., n, 2)."""
    return xy @ np.swapaxes(T[..., :2, :2], -1, -2) + T[..., None, :2, 2]


def matrix4(T: np.ndarray) -> np.ndarray:
    """A planar transform (3, 3) as a 4x4 homogeneous matrix about z."""
    M = np.eye(4)
    M[:2, :2] = T[:2, :2]
    M[:2, 3] = T[:2, 2]
    return M


def place(solid: kernel.Solid, T: np.ndarray) -> kernel.Solid:
    """A part solid moved by planar transform ``T`` (3, 3)."""
    return kernel.transformed(solid, matrix4(T)[:3, :4])


class PartSet:
    """Lookup of a mechanism model's parts by name (mixed into the models)."""

    parts: tuple

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(name)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parts]
