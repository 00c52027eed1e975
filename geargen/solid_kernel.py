"""The solid kernel's face: the one module of geargen that imports manifold3d.

Everything the product asks of the kernel goes through here: plane
cross-sections with a fill rule, their union and hull, extrusion, solid
unions, rigid transforms, the mesh out, volumes, bodies, slices and gaps.  The
values it returns (:data:`Section`, :data:`Solid`) support the Python operators
``+`` (union), ``-`` (difference) and ``^`` (intersection) in every supported
manifold3d release; nothing else of their API is used outside this module, so
the next release that renames or drops a call is a change in this file
(``tests/test_solid_kernel.py`` pins the contract on the installed release).

Supported: manifold3d 3.x (``CrossSection(contours, FillRule.X)``) and 4.x
(``CrossSection(contours)`` is the positive rule, ``CrossSection.non_zero`` and
``CrossSection.even_odd`` the others).
"""
from __future__ import annotations

import functools
from importlib import metadata
from typing import TYPE_CHECKING, Iterable

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:                   # the annotations' names; at run time see __getattr__
    from manifold3d import CrossSection as Section, Manifold as Solid


@functools.cache
def _engine():
    # loaded on the first solid, not on import: the config validator reaches this module
    # through the gear settings, and a user error should not wait for the kernel
    import manifold3d
    return manifold3d


def __getattr__(name: str):
    # Section: a plane region (manifold3d ``CrossSection``); Solid: a closed oriented
    # solid (manifold3d ``Manifold``); both resolved on first use, like the engine
    if name == "Section":
        return _engine().CrossSection
    if name == "Solid":
        return _engine().Manifold
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

#: The fill rules :func:`section` reads contours by.
FILL_RULES = ("positive", "non_zero", "even_odd")


def kernel_version() -> str:
    """The installed manifold3d release (for the manifest)."""
    return metadata.version("manifold3d")


@functools.cache
def _section_builders():
    m3d = _engine()
    Section = m3d.CrossSection
    fill_rule = getattr(m3d, "FillRule", None)
    if fill_rule is not None:        # manifold3d 3.x: one constructor, the rule as an argument
        return {
            "positive": lambda rings: Section(rings, fill_rule.Positive),
            "non_zero": lambda rings: Section(rings, fill_rule.NonZero),
            "even_odd": lambda rings: Section(rings, fill_rule.EvenOdd),
        }
    return {                         # manifold3d 4.x: a named constructor per rule
        "positive": Section,
        "non_zero": Section.non_zero,
        "even_odd": Section.even_odd,
    }


def section(rings: Iterable[ArrayLike], fill: str = "positive") -> Section:
    """The region of closed ``rings`` ((n, 2) arrays, first vertex not repeated) by ``fill``.

    ``positive``: filled where the winding number is > 0; ``non_zero``: where it is
    not 0 (either orientation encloses); ``even_odd``: where it is odd.
    """
    try:
        build = _section_builders()[fill]
    except KeyError:
        raise ValueError(f"fill rule {fill!r}: one of {', '.join(FILL_RULES)}") from None
    return build([np.asarray(r, dtype=float) for r in rings])


def union_sections(sections: Iterable[Section]) -> Section:
    """The union of plane regions."""
    m3d = _engine()
    return m3d.CrossSection.batch_boolean(list(sections), m3d.OpType.Add)


def hull_sections(sections: Iterable[Section]) -> Section:
    """The convex hull of plane regions."""
    return _engine().CrossSection.batch_hull(list(sections))


#: Decimals (mm) ring vertices are rounded to: 0.1 nm, far below every tolerance.  It
#: takes most of the last-bit difference between releases out of the files (3.x returns
#: vertices on Clipper2's 1e-8 grid, 4.x returns them unrounded), not all: a vertex whose
#: two values straddle a rounding boundary still differs by one unit (README, "Versions").
RING_DECIMALS = 7


def section_rings(region: Section) -> list[np.ndarray]:
    """The region's boundary rings ((n, 2) float arrays; outer CCW, holes CW), in a
    canonical form: vertices rounded to :data:`RING_DECIMALS`, each ring starting at its
    lowest vertex (x, then y), the rings in the order of those vertices.

    Why: releases return the same boundary from a different start vertex and ring order
    (3.5 and 4.0 do), and the writers' arc fitting and file order follow both; in the
    canonical form most of a package's part files are the same bytes on either release.
    """
    rings = []
    for p in region.to_polygons():
        r = np.round(np.asarray(p, dtype=float), RING_DECIMALS) + 0.0   # + 0.0: no -0.0
        rings.append(np.roll(r, -int(np.lexsort((r[:, 1], r[:, 0]))[0]), axis=0))
    rings.sort(key=lambda r: (r[0, 0], r[0, 1]))
    return rings


def section_area(region: Section) -> float:
    """Area of a plane region (mm^2)."""
    return float(region.area())


def extrude(region: Section, height: float, z0: float = 0.0) -> Solid:
    """``region`` extruded along +z by ``height`` from ``z0`` (mm)."""
    return region.extrude(height).translate((0.0, 0.0, z0))


def union_solids(solids: Iterable[Solid]) -> Solid:
    """The union of solids (one call, whatever their number)."""
    solids = list(solids)
    if len(solids) == 1:
        return solids[0]
    m3d = _engine()
    return m3d.Manifold.batch_boolean(solids, m3d.OpType.Add)


def transformed(solid: Solid, M: np.ndarray) -> Solid:
    """``solid`` moved by the affine map ``M`` (3, 4): x -> M[:, :3] x + M[:, 3]."""
    return solid.transform(np.asarray(M, dtype=float)[:3, :4])


def mesh_arrays(solid: Solid) -> tuple[np.ndarray, np.ndarray]:
    """The solid's triangle mesh: vertices (N, 3) float64 and faces (M, 3) int64, each
    face starting at its lexicographically least vertex (x, then y, then z; the winding
    kept).

    Why: manifold3d 3.0's parallel booleans return the same triangles, in the same order,
    but some of them from another start vertex from run to run (193 of the seed
    assembly's 76276), so the STL bytes changed between two builds of one config.

    A triangle with two corners at one position under two indices (no area) is welded
    away (:func:`_welded`): the same solid, as its STL reads back.
    """
    mesh = solid.to_mesh()
    verts = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
    faces = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    verts, faces = _welded(verts, faces)
    if len(faces):
        rank = np.empty(len(verts), dtype=np.int64)
        rank[np.lexsort((verts[:, 2], verts[:, 1], verts[:, 0]))] = np.arange(len(verts))
        first = np.argmin(rank[faces], axis=1)
        faces = np.take_along_axis(faces, (np.arange(3) + first[:, None]) % 3, axis=1)
    return verts, faces


def _welded(verts: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(verts, faces)`` with the vertices a collapsed triangle joins made one: a
    triangle with two (or three) corners at one position under different indices has no
    area; the indices it joins so are merged (into the least of them, through chains of
    such triangles), the collapsed triangles dropped and the vertices no face uses left
    out (the rest keep their order).  Vertices at one position that no collapsed
    triangle joins (two bodies touching at a point or along an edge) stay apart.  The
    arrays themselves are returned when no triangle collapses.

    Why: where two operands' faces meet on a seam (a prism's end on another's side, the
    relieved end of a jaw's face on its middle), manifold3d 3.0's union leaves vertices at
    one position under two indices with zero-area triangles between them (4.0 merges
    them).  Manifold by its indices, the mesh is not by its positions, and an STL holds
    positions only: read back (vertices merged), those triangles made edges of four faces
    and the part's STL was not watertight.  With those copies merged and the collapsed
    triangles dropped every edge of the jaws has its two faces again on 3.0
    (tests/test_jaws.py), the surface and the volume the same.
    """
    if not len(faces):
        return verts, faces
    p = verts[faces]
    same = np.stack([(p[:, 0] == p[:, 1]).all(axis=1), (p[:, 1] == p[:, 2]).all(axis=1),
                     (p[:, 2] == p[:, 0]).all(axis=1)], axis=1)       # corners (0,1), (1,2), (2,0)
    collapsed = same.any(axis=1)
    if not collapsed.any():
        return verts, faces                                # 4.0, and 3.0 off such seams
    root = np.arange(len(verts))

    def find(i: int) -> int:
        while root[i] != i:
            root[i] = root[root[i]]
            i = int(root[i])
        return i

    for t, c in zip(*np.nonzero(same)):                     # the pairs collapsed triangles join
        a, b = find(int(faces[t, c])), find(int(faces[t, (c + 1) % 3]))
        if a != b:
            root[max(a, b)] = min(a, b)                    # each class keeps its least index
    while (root[root] != root).any():                      # every index to its class's least
        root = root[root]
    one = root[faces[~collapsed]]
    kept = np.unique(one)                                  # the vertices left, in index order
    return verts[kept], np.searchsorted(kept, one).astype(np.int64)


def solid_of_mesh(verts: ArrayLike, faces: ArrayLike) -> Solid:
    """The solid a closed triangle mesh bounds (vertices (N, 3) mm, faces (M, 3) indices,
    outward wound): a file's mesh read back, for booleans on what the file holds."""
    m3d = _engine()
    mesh = m3d.Mesh(vert_properties=np.asarray(verts, dtype=np.float32),
                    tri_verts=np.asarray(faces, dtype=np.uint32))
    return m3d.Manifold(mesh)


def volume(solid: Solid) -> float:
    """Volume (mm^3)."""
    return float(solid.volume())


def body_count(solid: Solid) -> int:
    """How many disjoint bodies the solid is."""
    return len(solid.decompose())


def min_gap(a: Solid, b: Solid, search_length: float) -> float:
    """Smallest distance between two solids, capped at ``search_length`` (mm)."""
    return float(a.min_gap(b, search_length))


def is_solid(obj: object) -> bool:
    return isinstance(obj, _engine().Manifold)
