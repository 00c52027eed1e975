"""The solid kernel's face (geargen/solid_kernel.py) on the installed manifold3d release:
every call the product makes, against closed forms (areas and volumes of squares and
boxes), so a release that changes a meaning fails here and not in a part file."""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from geargen import solid_kernel as kernel

ROOT = Path(__file__).resolve().parents[1]


def square(x0, y0, s, cw=False):
    r = np.array([[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]], float)
    return r[::-1] if cw else r


def test_fill_rules_read_windings_as_named():
    # two overlapping CCW squares (winding 2 in the 1 x 1 overlap) and a CW one inside
    a, b = square(0, 0, 2), square(1, 1, 2)
    assert kernel.section_area(kernel.section([a, b], "positive")) == pytest.approx(7.0)
    assert kernel.section_area(kernel.section([a, b], "non_zero")) == pytest.approx(7.0)
    assert kernel.section_area(kernel.section([a, b], "even_odd")) == pytest.approx(6.0)
    # a clockwise ring alone: nothing under the positive rule, a region under non-zero
    cw = square(0, 0, 2, cw=True)
    assert kernel.section_area(kernel.section([cw], "positive")) == pytest.approx(0.0)
    assert kernel.section_area(kernel.section([cw], "non_zero")) == pytest.approx(4.0)
    # a CW hole in a CCW plate: a hole under every rule
    plate = [square(0, 0, 4), square(1, 1, 2, cw=True)]
    for rule in kernel.FILL_RULES:
        assert kernel.section_area(kernel.section(plate, rule)) == pytest.approx(12.0), rule
    with pytest.raises(ValueError, match="fill rule"):
        kernel.section([a], "winding")


def test_sections_union_hull_rings_and_operators():
    a, b = kernel.section([square(0, 0, 2)]), kernel.section([square(1, 1, 2)])
    assert kernel.section_area(kernel.union_sections([a, b])) == pytest.approx(7.0)
    assert kernel.section_area(a + b) == pytest.approx(7.0)
    assert kernel.section_area(a - b) == pytest.approx(3.0)
    assert kernel.section_area(a ^ b) == pytest.approx(1.0)
    # hull of two unit squares 3 apart along x: a 4 x 1 rectangle
    h = kernel.hull_sections([kernel.section([square(0, 0, 1)]), kernel.section([square(3, 0, 1)])])
    assert kernel.section_area(h) == pytest.approx(4.0)
    rings = kernel.section_rings(kernel.section([square(0, 0, 4), square(1, 1, 2, cw=True)]))
    assert len(rings) == 2 and all(r.dtype == float and r.shape[1] == 2 for r in rings)
    signed = sorted(0.5 * float(np.sum(r[:, 0] * np.roll(r[:, 1], -1) - np.roll(r[:, 0], -1) * r[:, 1]))
                    for r in rings)
    assert signed == pytest.approx([-4.0, 16.0])          # hole clockwise, outline CCW


def test_solids_extrude_union_transform_mesh_gap():
    box = kernel.extrude(kernel.section([square(0, 0, 2)]), 3.0, z0=1.0)
    assert kernel.volume(box) == pytest.approx(12.0)
    v, f = kernel.mesh_arrays(box)
    assert v.dtype == np.float64 and v.shape[1] == 3 and f.dtype == np.int64 and f.shape[1] == 3
    assert v[:, 2].min() == pytest.approx(1.0) and v[:, 2].max() == pytest.approx(4.0)
    # a turn of 90 deg about z and a shift of 10 along x
    M = np.array([[0.0, -1.0, 0.0, 10.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    moved = kernel.transformed(box, M)
    mv, _ = kernel.mesh_arrays(moved)
    assert mv[:, 0].min() == pytest.approx(8.0) and mv[:, 1].max() == pytest.approx(2.0)
    assert kernel.min_gap(box, moved, 100.0) == pytest.approx(6.0, abs=1e-6)
    assert kernel.min_gap(box, moved, 1.0) == pytest.approx(1.0)     # capped at the search length
    both = kernel.union_solids([box, moved])
    assert kernel.body_count(both) == 2 and kernel.volume(both) == pytest.approx(24.0)
    assert kernel.union_solids([box]) is box
    assert kernel.volume(box ^ kernel.transformed(box, np.hstack([np.eye(3), [[1.0], [0.0], [0.0]]]))) \
        == pytest.approx(6.0)
    assert kernel.is_solid(box) and not kernel.is_solid(v)
    assert kernel.kernel_version()[0].isdigit()


def test_the_face_is_the_only_importer_of_manifold3d():
    importers = []
    for room in ("geargen", "linkage", "export"):
        for path in sorted((ROOT / room).rglob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                         else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
                if any(n.split(".")[0] == "manifold3d" for n in names):
                    importers.append(path.relative_to(ROOT).as_posix())
    assert sorted(set(importers)) == ["geargen/solid_kernel.py"]


def test_mesh_faces_start_at_their_least_vertex_whatever_the_kernel_returns():
    """The mesh out is canonical per face (manifold3d 3.0 rotated some faces' vertices
    from run to run): each face starts at its lexicographically least vertex, with the
    winding of the kernel's face, and the triangles are the kernel's."""
    square = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    block = kernel.extrude(kernel.section([square]), 2.0)
    moved = np.hstack([np.eye(3), [[5.0], [5.0], [1.0]]])
    solid = kernel.union_solids([block, kernel.transformed(block, moved)])
    verts, faces = kernel.mesh_arrays(solid)
    raw = np.asarray(solid.to_mesh().tri_verts, dtype=np.int64)
    key = [tuple(v) for v in verts]
    for f, r in zip(faces, raw):
        assert key[f[0]] == min(key[i] for i in f)
        k = list(r).index(f[0])
        assert list(np.roll(r, -k)) == list(f)             # a rotation: the winding kept


TETRA = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
TETRA_FACES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])    # outward


def edge_faces(faces):
    from collections import Counter
    return Counter(tuple(sorted(e)) for f in faces for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])))


def split_apex(base=0):
    """A tetrahedron (vertices base..base+3) with vertex ``base`` split as manifold3d 3.0
    left a union's seam: face 2 uses a copy (index base+4) and the sliver (base, base+4,
    base+1) joins the two."""
    faces = TETRA_FACES + base
    faces[2, 0] = base + 4
    return np.vstack([TETRA, TETRA[:1]]), np.vstack([faces, [[base, base + 4, base + 1]]])


def test_vertices_of_one_position_are_welded_when_a_triangle_collapses():
    """What manifold3d 3.0 left on a seam of a union (a jaw's relieved face end on its
    middle): a vertex twice, under two indices, with a zero-area triangle between the
    copies.  Welded: the sliver is dropped, the copy's face takes vertex 0, the copy
    leaves the vertices and every edge has two faces again.  A mesh no triangle of
    which collapses is returned as it is."""
    verts, faces = split_apex()
    got_v, got_f = kernel._welded(verts, faces)
    assert got_v.tolist() == TETRA.tolist() and got_f.tolist() == TETRA_FACES.tolist()
    assert set(edge_faces(got_f).values()) == {2}
    v, f = TETRA.copy(), TETRA_FACES.copy()
    assert all(a is b for a, b in zip(kernel._welded(v, f), (v, f)))


@pytest.mark.parametrize("turn, shift, shared", [
    ((1, 1, 1), (0.0, 0.0, -1.0), 1),    # the second body's vertex 3 on the first's vertex 0
    ((1, -1, -1), (0.0, 0.0, 0.0), 2),   # turned half about x: its edge 0-1 on the first's
])
def test_a_weld_merges_only_what_a_collapsed_triangle_joins(turn, shift, shared):
    """Two bodies touching at a vertex, or along an edge, with a sliver in the first
    (its vertex 0 split): only the sliver's two copies are merged; the second body's
    vertices at the first's positions keep their own indices, so every edge (by index)
    has its two faces, none four, and each body is the closed tetrahedron it was."""
    v1, f1 = split_apex()
    second = TETRA * np.array(turn, float) + np.array(shift)
    verts, faces = np.vstack([v1, second]), np.vstack([f1, TETRA_FACES + 5])
    key = {tuple(x) for x in TETRA}
    assert sum(tuple(x) in key for x in second) == shared        # the bodies do touch there
    got_v, got_f = kernel._welded(verts, faces)
    assert got_v.tolist() == TETRA.tolist() + second.tolist()    # the copy out, order kept
    assert got_f.tolist() == TETRA_FACES.tolist() + (TETRA_FACES + 4).tolist()
    assert set(edge_faces(got_f).values()) == {2}
    # by position the meeting is the bodies' own: 2 + 2 faces on a shared edge, or none shared
    by_pos = edge_faces([[tuple(got_v[i]) for i in f] for f in got_f])
    assert max(by_pos.values()) == (4 if shared == 2 else 2)
