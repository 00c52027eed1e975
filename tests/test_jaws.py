"""The duckbill's jaws as sheet metal (export/parts/jaws.py): the shipped flat pattern read
back (bend lines, the press brake's note, flange widths, reliefs), folded by this file's
own inverse onto the bent STL, the hinge holes against the fixing plate's, and the bent
STL one watertight body."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from linkage.duckbill import design_duckbill
from linkage.duckbill_config import DuckbillSpec
from linkage.planter_config import planter_config


@pytest.fixture(scope="module")
def part_files(tmp_path_factory):
    """The seed duckbill's part files, as the build writes them (45 mm beak depth)."""
    from dataclasses import replace
    from export.parts.config import PlanterParts
    from export.parts.duckbill import duckbill_parts
    from tests.helpers import duckbill_layers_for_files
    from export.pipeline.parts import write_duckbill_parts
    from geargen.config import load_toml
    from tests.helpers import EXAMPLES
    cfg = planter_config(load_toml(EXAMPLES / "planter.toml"))
    cfg = replace(cfg, case=replace(cfg.case, carrier_sense="ccw"))
    d = design_duckbill(DuckbillSpec(), cfg.design, cfg.case)
    folder = tmp_path_factory.mktemp("jaw_parts")
    z = duckbill_layers_for_files(d)
    shapes = duckbill_parts(d, 14.0, 45.0, PlanterParts().material, z)
    return d, folder, write_duckbill_parts(shapes, d, folder, 45.0)


def test_jaw_flat_pattern_bend_lines_and_length(part_files):
    from export.formats.flat_pattern import BEND_LAYER, read_back_flat
    from export.parts.jaws import bend_allowance, bend_deduction, bend_note
    import ezdxf
    d, folder, _ = part_files
    back = read_back_flat(folder / "jaw_left_flat.dxf")
    assert back["outlines"] == 1 and back["holes"] == 3 and len(back["bends"]) == 2
    doc = ezdxf.readfile(str(folder / "jaw_left_flat.dxf"))
    bend = doc.modelspace().query(f'*[layer=="{BEND_LAYER}"]')
    # open lines (never cut) and, beside each, what the press brake needs
    assert sorted(e.dxftype() for e in bend) == ["LINE", "LINE", "TEXT", "TEXT"]
    assert back["notes"] == [bend_note(1.0)] * 2 and "R 1" in back["notes"][0]
    # face width between the bends = depth - 2 BD; BD of R = t = 1, K = 0.44: 4 - pi/2 * 1.44
    bd = bend_deduction(1.0)
    assert bd == pytest.approx(4.0 - 0.5 * math.pi * 1.44, abs=1e-12)
    (a0, _), (b0, _) = back["bends"]
    # the lines sit at the bend zones' centres: BA / 2 - (R + t) outside the face's flat ends
    ba = bend_allowance(1.0)
    assert b0[1] - a0[1] == pytest.approx(45.0 - 2 * bd - 2 * (0.5 * ba - 2.0), abs=1e-9)
    # the bend lines run where the flange is at least R + t = 2 wide and 0.05 mm more
    # (FLANGE_END_MARGIN): from the slit end (the edge meets the slit at the half angle a,
    # tan a = w / 2h) 2.05 / tan a along the edge, to 2.05 tan a short of the flange's top
    # (the hinge's height, 90 deg - a to the edge); seed 8.20 to 82.98 mm
    j = d.jaws
    g = 0.5 * d.spec.jaw_slit
    k = 2 * j.length / j.width
    tan_a = 0.5 * j.width / j.length
    to_top = math.hypot(j.hinge[1] / k - g, j.hinge[1] - g * k)
    (u0, _), (u1, _) = back["bends"][0]
    assert sorted((u0, u1)) == pytest.approx([2.05 / tan_a, to_top - 2.05 * tan_a], abs=1e-9)
    assert sorted((u0, u1)) == pytest.approx([8.2, 82.98], abs=0.005)


def test_bent_jaw_volume_equals_its_sheet(part_files):
    """Bent STL volume = face strip x depth less the four reliefs + two flanges x thickness
    (sharp-corner model)."""
    import trimesh
    from export.parts.jaws import _flange_section, _strip_section, relief_depth
    d, folder, _ = part_files
    t = d.jaws.thickness
    strip = _strip_section(d).area()
    flange = _flange_section(d).area()
    back = _flange_section(d, horn=True).area()           # with the drive's horn ear
    # the reliefs: t x t of the face's section, relief_depth (R + 2t = 3 mm) at each end;
    # to 1e-7 mm^2: manifold3d 3.0 puts the cut's corners on Clipper2's 1e-8 mm grid
    relieved = strip - _strip_section(d, relieved=True).area()
    assert relieved == pytest.approx(2 * t * t, abs=1e-7) and relief_depth(t) == 3.0 * t
    # flanges overlap the strip in the corners: count that overlap once
    overlap = (_strip_section(d) ^ _flange_section(d)).area()
    assert (_strip_section(d) ^ _flange_section(d, horn=True)).area() == pytest.approx(overlap)
    expected = strip * 45.0 - 2 * relief_depth(t) * relieved + t * (flange + back - 2 * overlap)
    mesh = trimesh.load_mesh(str(folder / "jaw_left.stl"), file_type="stl")
    assert mesh.volume == pytest.approx(expected, rel=1e-6)


def test_jaw_bent_from_its_flat_pattern_on_a_press_brake(part_files):
    """Bend the shipped flat pattern as a press brake does, from what the DXF states (lines
    at the bend zones' centres, R, K, t in the note): the bent jaw's outer depth and its
    hinge holes' distance from the face, against the bent STL and the fixing plate."""
    import re
    import trimesh
    from export.formats.dxf import read_contours
    from export.formats.flat_pattern import read_back_flat
    d, folder, _ = part_files
    back = read_back_flat(folder / "jaw_left_flat.dxf")
    m = re.search(r"INSIDE R ([0-9.]+), K ([0-9.]+), SHEET ([0-9.]+)", back["notes"][0])
    R, K, t = (float(v) for v in m.groups())
    ba = 0.5 * math.pi * (R + K * t)
    (a0, _), (b0, _) = back["bends"]
    y_lo, y_hi = a0[1], b0[1]
    # outer depth: the flat between the two zones' far edges, plus R + t each side
    depth = (y_hi - y_lo) - ba + 2.0 * (R + t)
    stl = trimesh.load_mesh(str(folder / "jaw_left.stl"))
    assert depth == pytest.approx(float(np.ptp(stl.vertices[:, 2])), abs=0.05)
    # the hinge hole of the lower flange: its centre's distance below the lower line, on the
    # flange bent up, is its distance from the face's outer surface
    _, holes, _ = read_contours(folder / "jaw_left_flat.dxf", "HOLES")
    # the hinge holes (the drive's 4 mm horn hole on the lower flange aside)
    hinge = [np.asarray(h, float) for h in holes
             if np.hypot(*(np.asarray(h, float) - np.asarray(h, float).mean(axis=0)).T).min()
             > 0.25 * (d.spec.pin_diameter + 4.0)]
    assert len(hinge) == 2
    centres = sorted((h.mean(axis=0) for h in hinge), key=lambda c: c[1])
    v_flat = (y_lo - 0.5 * ba) - centres[0][1] + (R + t)
    e, H = d.jaws.hinge
    a = d.jaws.half_angle
    # the hinge's distance from the face's outer line in the beak frame (the plate's hole)
    v_plate = abs(e * math.cos(a) - H * math.sin(a))
    assert v_flat == pytest.approx(v_plate, abs=0.05)


def _crossings(segments, origin, along, across, c):
    """u (along ``along`` from ``origin``) where 2D segments (n, 2, 2) cross the line at
    ``across`` distance c, sorted."""
    v = (segments - origin) @ across
    u = (segments - origin) @ along
    hit = (v[:, 0] - c) * (v[:, 1] - c) < 0
    f = (c - v[hit, 0]) / (v[hit, 1] - v[hit, 0])
    return np.sort(u[hit, 0] + f * (u[hit, 1] - u[hit, 0]))


def _ring_segments(ring):
    r = np.asarray(ring, float)
    return np.stack([r, np.roll(r, -1, axis=0)], axis=1)


def test_jaw_flat_pattern_has_bend_reliefs_and_flanges_a_brake_can_form(part_files):
    """From the shipped flat pattern (R, K, t from its BEND note): every flange is at least
    R + t wide all along its bend line; at each end of each line a relief, no sheet one
    thickness wide from the flange's tangent line to one thickness past the face's; and the
    flat folded up (its u along the face edge kept) matches the bent STL: the flange's span
    and the reliefs' edges (sliced through the back flange) within 0.05 mm."""
    import re
    import trimesh
    from matplotlib.path import Path as MPath
    from export.formats.dxf import read_contours
    from export.formats.flat_pattern import read_back_flat
    d, folder, _ = part_files
    path = folder / "jaw_left_flat.dxf"
    back = read_back_flat(path)
    m = re.search(r"INSIDE R ([0-9.]+), K ([0-9.]+), SHEET ([0-9.]+)", back["notes"][0])
    R, K, t = (float(v) for v in m.groups())
    ba = 0.5 * math.pi * (R + K * t)
    _, outlines, _ = read_contours(path, "OUTLINE")
    assert len(outlines) == 1
    ring = np.asarray(outlines[0], float)
    inside = MPath(ring).contains_points
    lines = sorted(back["bends"], key=lambda ln: ln[0][1])
    edges = []
    for (p0, p1), s in zip(lines, (-1.0, 1.0)):         # the lower flange lies below its line
        assert p0[1] == pytest.approx(p1[1], abs=1e-12)
        u0, u1 = sorted((p0[0], p1[0]))
        yb = p0[1]
        y_flange, y_face = yb + s * 0.5 * ba, yb - s * 0.5 * ba        # the tangent lines
        mould = y_flange - s * (R + t)                   # the face's outer mould line
        # the flange: sheet from the mould line out to R + t all along the line
        uu = np.linspace(u0 + 1e-3, u1 - 1e-3, 400)
        rr = np.linspace(1e-3, R + t - 1e-3, 40)
        pts = np.array([(u, mould + s * r) for u in uu for r in rr])
        assert inside(pts).all(), "a flange narrower than R + t"
        # the reliefs: beside each end, through the bend zone and t into the face
        for a, b in ((u0 - t, u0), (u1, u1 + t)):
            ua = np.linspace(a + 1e-3, b - 1e-3, 20)
            ya = np.linspace(y_flange - s * 1e-3, y_face - s * (t - 1e-3), 40)
            assert not inside(np.array([(u, y) for u in ua for y in ya])).any(), (a, b)
        edges.append(_crossings(_ring_segments(ring), np.zeros(2), np.array([1.0, 0.0]),
                                np.array([0.0, 1.0]), yb))
    # both flanges alike; in the flat, along the bend line: tab, relief, flange, relief, tab
    assert len(edges[0]) == 6 and np.allclose(edges[0], edges[1], atol=1e-9)
    flat_edges = edges[0][1:-1]
    # the bent STL sliced through the back flange (z = t/2), in the beak frame: along the
    # face edge from its slit end (the design's edge; the flat's u is this length)
    j = d.jaws
    E = np.array([0.5 * d.spec.jaw_slit, 0.5 * d.spec.jaw_slit * 2.0 * j.length / j.width])
    B = np.array([0.5 * j.width, j.length])
    e_hat = (B - E) / np.linalg.norm(B - E)
    n_in = np.array([-e_hat[1], e_hat[0]])
    mesh = trimesh.load_mesh(str(folder / "jaw_left.stl"))
    seg = trimesh.intersections.mesh_plane(mesh, [0, 0, 1.0], [0, 0, 0.5 * t])[:, :, :2]
    # inside the face's thickness: the face, cut by the two reliefs
    in_face = _crossings(seg, E, e_hat, n_in, 0.5 * t)
    assert len(in_face) == 6
    assert np.allclose(in_face[1:-1], flat_edges, atol=0.05), (in_face, flat_edges)
    # in the bend zone beyond the face: the flange alone, from line end to line end
    in_bend = _crossings(seg, E, e_hat, n_in, t + 0.5 * R)
    assert len(in_bend) == 2
    assert np.allclose(in_bend, sorted((lines[0][0][0], lines[0][1][0])), atol=0.05), in_bend



# --------------------------------------------------------------- the flat folded by hand
NOTE = re.compile(r"BEND (UP|DOWN) ([0-9.]+) DEG, INSIDE R ([0-9.]+), K ([0-9.]+), SHEET ([0-9.]+)"
                  r" \(LINE AT THE BEND ZONE CENTRE")


def _edge(d):
    """The left face's outer edge in the beak frame, from the design's wedge (width w,
    length h, slit g): its start at the slit E, its direction and the normal into the jaw."""
    j = d.jaws
    g = 0.5 * d.spec.jaw_slit
    E = np.array([g, g * 2.0 * j.length / j.width])
    B = np.array([0.5 * j.width, j.length])
    e_hat = (B - E) / np.linalg.norm(B - E)
    n_in = np.array([-e_hat[1], e_hat[0]])
    assert np.dot(n_in, np.array([0.0, j.length]) - E) > 0          # towards the axis
    return E, e_hat, n_in


class _Fold:
    """A press brake's bend of the flat (u along the face edge, y across it), from what the
    DXF states: a 90 deg bend up about each BEND line, the line at its zone's centre, the
    zone BA = pi/2 (R + K t) long on the neutral fibre; the flange side of a line is the
    side away from the face.  ``at(u, y, w)``: the point w into the sheet from its outer
    side (the bend's outside) in the beak frame.  The punch is as long as the line: across
    a zone but outside the line's span (the tabs beyond the reliefs) nothing bends; beyond
    a zone everything is flange (the ear past the span too)."""

    def __init__(self, lines, R, K, t, edge):
        (lo, hi) = sorted(lines, key=lambda ln: ln[0][1])
        self.R, self.K, self.t = R, K, t
        self.span = sorted((lo[0][0], lo[1][0]))
        assert self.span == pytest.approx(sorted((hi[0][0], hi[1][0])), abs=1e-9)
        ba = 0.5 * math.pi * (R + K * t)
        self.lo_flange, self.lo_face = lo[0][1] - 0.5 * ba, lo[0][1] + 0.5 * ba
        self.hi_face, self.hi_flange = hi[0][1] - 0.5 * ba, hi[0][1] + 0.5 * ba
        self.off = (R + t) - self.lo_face              # on the face: z = y + off
        self.depth = self.hi_face + self.off + (R + t)  # the bent jaw's outer depth
        self.E, self.e, self.n = edge

    def at(self, u, y, w):
        u, y = np.asarray(u, float), np.asarray(y, float)
        R, K, t = self.R, self.K, self.t
        c, rho = R + t, R + t - w                        # zone centre (v = z = R + t), radius
        bent = (u >= self.span[0] - 1e-9) & (u <= self.span[1] + 1e-9)
        v, z = np.full_like(y, w), y + self.off          # the face (and the unbent tabs)
        phi_lo = np.clip((y - self.lo_flange) / (R + K * t), 0.0, 0.5 * math.pi)
        phi_hi = np.clip((self.hi_flange - y) / (R + K * t), 0.0, 0.5 * math.pi)
        for beyond, zone, phi, past, lower in (
                (y <= self.lo_flange, y < self.lo_face, phi_lo, self.lo_flange - y, True),
                (y >= self.hi_flange, y > self.hi_face, phi_hi, y - self.hi_flange, False)):
            moved = beyond | (zone & bent)
            vz = np.where(beyond, c + past, c - rho * np.sin(phi))
            zz = np.where(beyond, w, c - rho * np.cos(phi))
            v = np.where(moved, vz, v)
            z = np.where(moved, zz if lower else self.depth - zz, z)
        xy = self.E + u[:, None] * self.e + v[:, None] * self.n
        return np.column_stack([xy, z])

    def in_zone(self, u, y):
        bent = (u >= self.span[0] - 1e-9) & (u <= self.span[1] + 1e-9)
        return bent & (((y > self.lo_flange) & (y < self.lo_face))
                       | ((y > self.hi_face) & (y < self.hi_flange)))

    def unfold(self, p):
        """Inverse of :meth:`at` off the bend zones: (u, y) of beak-frame points on the face
        or a flange; NaN for points in a bend's corner (the STL's sharp mould-line corner)."""
        r = p[:, :2] - self.E
        u, v, z = r @ self.e, r @ self.n, p[:, 2]
        R, t, tol = self.R, self.t, 1e-6
        bent = (u >= self.span[0] - tol) & (u <= self.span[1] + tol)
        y = np.full(len(p), np.nan)
        face = (v <= t + tol) & (~bent | ((z >= R + t - tol) & (z <= self.depth - R - t + tol)))
        y[face] = z[face] - self.off
        low = ~face & (v >= R + t - tol) & (z <= t + tol)
        high = ~face & (v >= R + t - tol) & (z >= self.depth - t - tol)
        y[low] = self.lo_flange - (v[low] - (R + t))
        y[high] = self.hi_flange + (v[high] - (R + t))
        return u, y


def _closest_on_triangles(p, tri):
    """Distance from each point of ``p`` (n, 3) to the nearest of the triangles ``tri``
    (m, 3, 3) (Ericson, Real-Time Collision Detection, 5.1.5, all regions)."""
    a, b, c = (tri[None, :, k, :] for k in range(3))
    p = p[:, None, :]
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = (ab * ap).sum(-1), (ac * ap).sum(-1)
    bp, cp = p - b, p - c
    d3, d4 = (ab * bp).sum(-1), (ac * bp).sum(-1)
    d5, d6 = (ab * cp).sum(-1), (ac * cp).sum(-1)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        den = va + vb + vc
        v_in, w_in = vb / den, vc / den
        s_ab = d1 / (d1 - d3)
        s_ac = d2 / (d2 - d6)
        s_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    q = a + v_in[..., None] * ab + w_in[..., None] * ac                     # inside the face
    q = np.where(((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0))[..., None],
                 b + s_bc[..., None] * (c - b), q)                          # edge bc
    q = np.where(((vb <= 0) & (d2 >= 0) & (d6 <= 0))[..., None], a + s_ac[..., None] * ac, q)
    q = np.where(((vc <= 0) & (d1 >= 0) & (d3 <= 0))[..., None], a + s_ab[..., None] * ab, q)
    q = np.where(((d6 >= 0) & (d5 <= d6))[..., None], c, q)                  # vertex c
    q = np.where(((d3 >= 0) & (d4 <= d3))[..., None], b, q)                  # vertex b
    q = np.where(((d1 <= 0) & (d2 <= 0))[..., None], a, q)                   # vertex a
    return np.sqrt(((q - p) ** 2).sum(-1)).min(axis=1)


def _nearest_on_triangles(p, tri, chunk=128, cell=5.0):
    """:func:`_closest_on_triangles`, the same numbers, with the triangles that cannot be
    nearest left out.  Each point's distance to the triangle of the nearest centroid
    bounds its distance to the nearest triangle; the points go in chunks of neighbours
    (sorted by ``cell`` mm cubes), and a chunk is measured against only the triangles whose
    bounding box comes within ``U`` of the chunk's, ``U`` the chunk's largest bound: a
    triangle farther than ``U`` from the whole chunk is nearer to none of its points than
    the bound, so the minimum is the brute force's (test below: equal on random points)."""
    from scipy.spatial import cKDTree
    p, tri = np.asarray(p, float), np.asarray(tri, float)
    _, j = cKDTree(tri.mean(axis=1)).query(p)
    bound = np.empty(len(p))
    for t in np.unique(j):
        bound[j == t] = _closest_on_triangles(p[j == t], tri[t:t + 1])
    order = np.lexsort(np.floor(p / cell).T[::-1])
    tlo, thi = tri.min(axis=1), tri.max(axis=1)
    out = np.empty(len(p))
    for k in range(0, len(p), chunk):
        idx = order[k:k + chunk]
        q = p[idx]
        lo, hi, U = q.min(axis=0), q.max(axis=0), bound[idx].max()
        gap = np.maximum(np.maximum(tlo - hi, lo - thi), 0.0)        # box to box, per axis
        near = np.sqrt((gap ** 2).sum(axis=1)) <= U + 1e-9            # (more is only slower)
        out[idx] = _closest_on_triangles(q, tri[near])
    return out


def test_nearest_on_triangles_is_the_brute_force():
    rng = np.random.default_rng(5)
    centres = rng.uniform(-50, 50, (300, 1, 3))
    tri = centres + rng.normal(0, 4, (300, 3, 3))
    p = rng.uniform(-60, 60, (2000, 3))
    p = p[np.lexsort(np.round(p[:, :2] / 10).T)]          # neighbours in chunks, as a grid
    assert np.array_equal(_nearest_on_triangles(p, tri, chunk=64), _closest_on_triangles(p, tri))


def test_closest_on_triangles_against_hand_values():
    tri = np.array([[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]])
    p = np.array([[0.5, 0.5, 3.0],      # over the face: its height
                  [-1.0, -1.0, 0.0],    # beyond vertex a
                  [1.0, -2.0, 0.0],     # beyond edge ab
                  [2.0, 2.0, 1.0],      # beyond edge bc: (1, 1, 0) is nearest
                  [4.0, -1.0, 0.0]])    # beyond vertex b
    got = _closest_on_triangles(p, tri)
    assert got == pytest.approx([3.0, math.sqrt(2.0), 2.0, math.sqrt(3.0), math.sqrt(5.0)],
                                abs=1e-12)


def _flat(folder):
    """The shipped flat pattern: its note's (direction, angle, R, K, t), bend lines, outline
    and holes as read back."""
    from export.formats.dxf import read_contours
    from export.formats.flat_pattern import read_back_flat
    path = folder / "jaw_left_flat.dxf"
    back = read_back_flat(path)
    m = NOTE.search(back["notes"][0])
    assert m and all(n == back["notes"][0] for n in back["notes"])
    doc, outlines, open_out = read_contours(path, "OUTLINE")
    _, holes, open_holes = read_contours(path, "HOLES", doc=doc)
    # two hinge holes and the drive's horn hole (the back flange's)
    assert len(outlines) == 1 and len(holes) == 3 and open_out == open_holes == 0
    return (m.group(1), float(m.group(2)), *(float(v) for v in m.groups()[2:])), \
        back["bends"], np.asarray(outlines[0], float), [np.asarray(h, float) for h in holes]


def _tip_bevel(folder):
    """(angle off square deg, angle to the outside face deg, length off the inside mm) of
    the tip end's grinding, from the flat's NOTES."""
    from export.formats.flat_pattern import read_back_flat
    (text,) = read_back_flat(folder / "jaw_left_flat.dxf")["edge_notes"]
    m = re.search(r"TIP END: GRIND TO THE SLIT PLANE, BEVEL ([0-9.]+) DEG OFF SQUARE "
                  r"\(([0-9.]+) DEG TO THE OUTSIDE FACE\), ([0-9.]+) OFF THE INSIDE", text)
    assert m, text
    return float(m.group(1)), float(m.group(2)), float(m.group(3))


def _stl_tip(mesh):
    """The bent STL's tip end, measured from its section at half depth (the face strip
    alone: a quadrilateral, the flanges lie at the ends of the depth): (outside corner P0,
    inside corner P1, unit vector along the outside face from P0, unit normal into the
    sheet).  P0 is the sharp corner (the smallest angle); of its two edges the long one is
    the outside face, the short one the tip end."""
    import trimesh
    zs = mesh.vertices[:, 2]
    seg = trimesh.intersections.mesh_plane(mesh, [0, 0, 1.0], [0, 0, 0.5 * (zs.min() + zs.max())])
    pts = np.unique(np.round(np.asarray(seg, float)[:, :, :2].reshape(-1, 2), 9), axis=0)
    from scipy.spatial import ConvexHull
    hull = pts[ConvexHull(pts).vertices]
    # drop hull points on a straight edge: the corners are where the direction turns
    prev, nxt = np.roll(hull, 1, axis=0) - hull, np.roll(hull, -1, axis=0) - hull
    cross = np.abs(prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0])
    corners = hull[cross > 1e-6 * np.hypot(*prev.T) * np.hypot(*nxt.T)]
    assert len(corners) == 4, corners
    a, b = np.roll(corners, 1, axis=0) - corners, np.roll(corners, -1, axis=0) - corners
    ang = np.arccos(np.clip((a * b).sum(1) / np.hypot(*a.T) / np.hypot(*b.T), -1, 1))
    i = int(np.argmin(ang))
    p0, q, r = corners[i], corners[i - 1], corners[(i + 1) % 4]
    (far, p1) = (q, r) if np.hypot(*(q - p0)) > np.hypot(*(r - p0)) else (r, q)
    e = (far - p0) / np.hypot(*(far - p0))
    n = np.array([-e[1], e[0]])
    return p0, p1, e, (n if (p1 - p0) @ n > 0 else -n)


def _in_sheet(ring, holes, pts, tol):
    """Points inside the outline and outside the holes, or within ``tol`` of a boundary;
    and each point's distance to the boundary, measured only where it decides (the points
    not inside; nan for the others)."""
    from matplotlib.path import Path as MPath
    inside = MPath(ring).contains_points(pts)
    for h in holes:
        inside &= ~MPath(h).contains_points(pts)
    segs = [np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in [ring, *holes]]
    s = np.concatenate(segs)
    s = s[np.hypot(*(s[:, 1] - s[:, 0]).T) > 0]           # a ring's repeated closing point
    a, b = s[None, :, 0], s[None, :, 1]
    out = pts[~inside][:, None]
    f = np.clip((((out - a) * (b - a)).sum(-1)) / ((b - a) ** 2).sum(-1), 0.0, 1.0)
    near = np.full(len(pts), np.nan)
    near[~inside] = np.sqrt(((a + f[..., None] * (b - a) - out) ** 2).sum(-1)).min(axis=1)
    return inside | (near <= tol), near


def test_jaw_flat_pattern_folded_by_hand_is_the_bent_stl(part_files):
    """The shipped flat pattern bent from what its DXF states (the note's R, K, sheet,
    90 deg up about lines at the zones' centres; :class:`_Fold`, this test's own inverse
    of the unfolding): every point of the sheet off the bend zones, on both of its sides,
    lies on the bent STL's surface within 0.05 mm; and every vertex of the STL but the
    sharp corners of its bends (the mould lines the STL draws there) unfolds onto the
    sheet of the flat within 0.05 mm.  The outer depth too.  The tip end ground as its
    NOTES say off the inside (:func:`test_jaw_tip_note_is_the_stl_tip` checks the note)."""
    import trimesh
    d, folder, _ = part_files
    (way, angle, R, K, t), lines, ring, holes = _flat(folder)
    assert (way, angle) == ("UP", 90.0)
    _, _, off = _tip_bevel(folder)
    fold = _Fold(lines, R, K, t, _edge(d))
    mesh = trimesh.load_mesh(str(folder / "jaw_left.stl"), file_type="stl")
    assert fold.depth == pytest.approx(float(np.ptp(mesh.vertices[:, 2])), abs=0.05)
    # the sheet of the flat, every 0.5 mm, off the bend zones
    lo, hi = ring.min(axis=0), ring.max(axis=0)
    uu, yy = np.meshgrid(np.arange(lo[0], hi[0], 0.5) + 0.13, np.arange(lo[1], hi[1], 0.5) + 0.07)
    pts = np.column_stack([uu.ravel(), yy.ravel()])
    sheet, _ = _in_sheet(ring, holes, pts, 0.0)
    pts = pts[sheet & ~fold.in_zone(pts[:, 0], pts[:, 1])]
    assert len(pts) > 1500
    tri = np.asarray(mesh.triangles, float)
    tip = ring[:, 0].min()                    # the tip end, ground off the inside
    worst = max(float(_nearest_on_triangles(fold.at(p[:, 0], p[:, 1], w), tri).max())
                for w, p in ((0.0, pts), (t, pts[pts[:, 0] >= tip + off])))
    assert worst <= 0.05, worst
    # the converse: the STL's vertices unfolded onto the flat's sheet
    u, y = fold.unfold(np.asarray(mesh.vertices, float))
    corner = np.isnan(y)
    r = np.asarray(mesh.vertices, float)[corner, :2] - fold.E
    vc, zc = r @ fold.n, np.asarray(mesh.vertices, float)[corner, 2]
    assert ((vc <= R + t + 1e-6) & (np.minimum(zc, fold.depth - zc) <= R + t + 1e-6)).all()
    ok, near = _in_sheet(ring, holes, np.column_stack([u[~corner], y[~corner]]), 0.05)
    assert ok.all(), float(near[~ok].max())
    assert (~corner).sum() > 0.8 * len(mesh.vertices)


def test_jaw_hinge_holes_fold_onto_the_fixing_plates(part_files):
    """The flat's two hinge holes (both flanges), folded by :class:`_Fold` on both sides of
    the sheet, on the fixing plate's hinge hole (its DXF, beak frame) and on the bent STL's
    hole (sliced through each flange) within 0.05 mm."""
    import trimesh
    from export.formats.dxf import read_contours
    d, folder, _ = part_files
    (_, _, R, K, t), lines, _, holes = _flat(folder)
    fold = _Fold(lines, R, K, t, _edge(d))
    _, plate_holes, _ = read_contours(folder / "fixing_plate.dxf", "HOLES")
    plate = [np.asarray(h, float).mean(axis=0) for h in plate_holes]
    mesh = trimesh.load_mesh(str(folder / "jaw_left.stl"), file_type="stl")
    from export.parts.drive import jaw_horn
    PIN_DIAMETER = d.spec.drive.pin_diameter
    horns = 0
    for h in holes:
        c = h.mean(axis=0)
        ends = np.vstack([fold.at([c[0]], [c[1]], w) for w in (0.0, t)])
        assert np.ptp(ends[:, 2]) == pytest.approx(t, abs=1e-9)      # across a flange
        xy = ends[0, :2]
        assert np.allclose(ends[1, :2], xy, atol=1e-9)
        size = 2.0 * float(np.hypot(*(h - c).T).min())
        if size < 0.5 * (PIN_DIAMETER + d.spec.pin_diameter):
            # the drive's horn hole: on the back flange (z = 0 side), at the jaw horn pin
            horns += 1
            assert ends[:, 2].max() <= t + 1e-9
            assert float(np.hypot(*(np.asarray(jaw_horn(d)) - xy))) <= 0.05, (jaw_horn(d), xy)
            r_look = 0.5 * PIN_DIAMETER + 1.0
        else:
            # the plate's hole on this side (the left jaw's: x > 0)
            target = min(plate, key=lambda p: float(np.hypot(*(p - xy))))
            assert target[0] > 0 and float(np.hypot(*(target - xy))) <= 0.05, (target, xy)
            r_look = 0.5 * d.spec.pin_diameter + 1.0
        # the STL's hole through this flange
        seg = trimesh.intersections.mesh_plane(mesh, [0, 0, 1.0], [0, 0, ends[:, 2].mean()])
        pts = np.asarray(seg, float)[:, :, :2].reshape(-1, 2)
        ring = pts[np.hypot(*(pts - xy).T) < r_look]
        assert len(ring) >= 24
        assert float(np.hypot(*(ring.mean(axis=0) - xy))) <= 0.05
    assert horns == 1 and len(holes) == 3


def test_jaw_tip_note_is_the_stl_tip(part_files):
    """The flat's tip-end note against the bent STL's tip, measured from its mesh
    (:func:`_stl_tip`): the ground end lies on the slit plane (x = jaw_slit / 2, beak
    frame); its angle off square (off the outside face's normal) and to the outside face,
    and how far its inside corner lies along the face from the square end through the
    outside corner, are the note's (written to 0.01 deg and 0.001 mm: abs 0.005 deg,
    0.0005 mm); the flanges bend to the side the note calls the inside.  Seed: the end
    runs from (0.25, 1.0) to (0.25, 5.123), 4.000 mm along the face (slope 4) and 1.000 mm
    across it: atan(4) = 75.96 deg off square, 14.04 deg to the outside face."""
    import trimesh
    d, folder, _ = part_files
    (_, _, _, _, t), _, _, _ = _flat(folder)
    bevel, to_face, off = _tip_bevel(folder)
    mesh = trimesh.load_mesh(str(folder / "jaw_left.stl"), file_type="stl")
    p0, p1, e, n = _stl_tip(mesh)
    g = 0.5 * d.spec.jaw_slit
    assert p0[0] == pytest.approx(g, abs=1e-6) and p1[0] == pytest.approx(g, abs=1e-6)
    along, across = float((p1 - p0) @ e), float((p1 - p0) @ n)
    assert across == pytest.approx(t, abs=1e-6)                 # the sheet, square to its face
    assert bevel == pytest.approx(math.degrees(math.atan2(along, across)), abs=0.005)
    assert to_face == pytest.approx(math.degrees(math.atan2(across, along)), abs=0.005)
    assert off == pytest.approx(along, abs=0.0005)
    assert (bevel, to_face, off) == pytest.approx((75.96, 14.04, 4.0), abs=1e-9)
    # the inside: the flanges (the STL's vertices in the first and last t of the depth, the
    # tip's tab aside) lie on the n side of the outside face
    v = np.asarray(mesh.vertices, float)
    z = v[:, 2] - v[:, 2].min()
    fl = v[(np.minimum(z, np.ptp(v[:, 2]) - z) <= t + 1e-9) & ((v[:, :2] - p0) @ e > off + t), :2]
    assert len(fl) > 20 and float(((fl - p0) @ n).max()) > 2.0 * t
    assert float(((fl - p0) @ n).min()) >= -1e-6


@pytest.mark.parametrize("stem", ["jaw_left", "jaw_right"])
def test_jaw_stl_is_one_watertight_body(part_files, stem):
    """Each shipped jaw STL (read back as a workshop's slicer reads it: vertices merged)
    is one closed, consistently wound body, on the installed manifold3d release."""
    import trimesh
    _, folder, _ = part_files
    mesh = trimesh.load_mesh(str(folder / f"{stem}.stl"), file_type="stl", process=True)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    assert len(mesh.split(only_watertight=False)) == 1
