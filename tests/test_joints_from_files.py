"""Every duckbill joint from the shipped assembly file alone: the GLB's posed parts (one node
per part) at several carrier turns; each pin's axis and both its holes found in the meshes,
concentric within 0.01 mm, and the pin in each hole with the fit it states (ISO 286)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from export.cli import main
from export.parts.joints import FITS, Fit, inscribed_radius
from tests.helpers import EXAMPLES

SEED = EXAMPLES / "seed.toml"
ANGLES = (0.0, 30.0, 200.0)
# (pin, [(part, fit kind)]) per branch; the fixing plate's bolts: both holes, no pin
JOINTS = [("pivot_pin{k}", [("arm{k}", "fixed"), ("follower{k}", "running")]),
          ("roller_axle{k}", [("follower{k}", "fixed"), ("roller{k}", "running")])] + [
    (f"hinge_pin_{s}_{p}{{k}}", [(f"fixing_plate_{p}{{k}}", "fixed"), (f"jaw_{s}{{k}}", "running")])
    for s in ("left", "right") for p in ("back", "front")]
#: The drive's pins (export.parts.drive): the part that holds each, the part that turns on it.
DRIVE_JOINTS = [("horn_pin{k}", [("follower{k}", "fixed"), ("push_rod{k}", "running")]),
                ("rod_pin{k}", [("yoke{k}", "fixed"), ("push_rod{k}", "running")])] + [
    (f"{pin}_{s}{{k}}", [(held, "fixed"), (turns, "running")])
    for s in ("left", "right")
    for pin, held, turns in (("link_pin", "yoke{k}", f"link_{s}{{k}}"),
                             ("jaw_horn_pin", f"link_{s}{{k}}", f"jaw_{s}{{k}}"))] + [
    (f"guide_stud_{s}{{k}}", [("yoke{k}", "fixed")]) for s in ("left", "right")]


@pytest.fixture(scope="module")
def scene_files(tmp_path_factory):
    out = {}
    base = tmp_path_factory.mktemp("joints")
    for a in ANGLES:
        glb = base / f"seed_{a:g}.glb"
        assert main(["assemble", str(SEED), "--angle", f"{a:g}", "-o", str(glb)]) == 0
        out[a] = glb
    return out


@pytest.fixture(scope="module")
def scenes(scene_files):
    return {a: _posed_vertices(glb) for a, glb in scene_files.items()}


def _posed_vertices(glb):
    """{node: vertices (mm)} of a GLB, each mesh posed by its node's transform."""
    sc = trimesh.load(str(glb))
    out = {}
    for node in sc.graph.nodes_geometry:
        T, geom = sc.graph[node]
        v = np.asarray(sc.geometry[geom].vertices, float)
        out[node] = (v @ T[:3, :3].T + T[:3, 3]) * 1e3         # glTF metres -> mm
    return out


def _pin(v):
    """Axis (centre in x, y) and radius of a posed pin's mesh (a prism along z)."""
    c = v[:, :2].mean(axis=0)
    return c, float(np.hypot(*(v[:, :2] - c).T).max())


def _hole(v, axis, r_max):
    """The ring of a hole about ``axis``: its vertices within r_max; (centre, inscribed radius)."""
    d = np.hypot(*(v[:, :2] - axis).T)
    ring = v[d < r_max]
    assert len(ring) >= 24, f"no hole round {axis}"
    z = ring[:, 2]
    face = ring[np.abs(z - z.min()) < 1e-3][:, :2]
    c = face.mean(axis=0)
    order = np.argsort(np.arctan2(*(face - c).T[::-1]))
    return c, inscribed_radius(face[order], c)


def test_every_duckbill_joint_is_concentric_and_fits(scenes):
    """Every pin of the duckbill and its drive, concentric with both its holes at three
    poses, each with its stated fit; the guide studs in the yoke (their slots below)."""
    checked = 0
    for a, parts in scenes.items():
        for k in (1, 2):
            for pin, holes in JOINTS + DRIVE_JOINTS:
                pin = f"planter.{pin.format(k=k)}"
                axis, r_pin = _pin(parts[pin])
                for part, kind in holes:
                    fit = Fit(2.0 * round(r_pin, 1), kind)
                    centre, r_hole = _hole(parts[f"planter.{part.format(k=k)}"], axis,
                                           0.5 * fit.hole_limits[1] / math.cos(math.pi / 12) + 0.05)
                    assert np.hypot(*(centre - axis)) < 0.01, (a, pin, part)
                    clearance = 2.0 * (r_hole - r_pin)
                    lo, hi = fit.clearance
                    # the meshes are float32 metres: 1 um of play either side
                    assert lo - 1e-3 <= clearance <= hi + 1e-3, (a, pin, part, clearance, fit.label)
                    checked += 1
    assert checked == len(ANGLES) * 2 * (2 + 2 + 4 * 2 + 2 * 2 + 2 * 2 * 2 + 2)


def _slot_walls(v, faces, axis):
    """Distance from ``axis`` to the walls of the slot a pin stands in: the least distance
    to the edges of the posed plate's back-face triangles (the slot is empty of them, so the
    nearest edge point is on its wall; edges, not vertices: a straight wall has vertices at
    its ends only)."""
    z = v[:, 2]
    tri = faces[np.all(np.abs(z[faces] - z.min()) < 1e-3, axis=1)]
    a = v[tri][:, :, :2].reshape(-1, 2)
    b = v[np.roll(tri, -1, axis=1)][:, :, :2].reshape(-1, 2)
    ab, ap = b - a, axis - a
    t = np.clip(np.einsum("ij,ij->i", ap, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return float(np.hypot(*(a + t[:, None] * ab - axis).T).min())


def test_guide_studs_and_jaw_horn_pins_stand_clear_in_their_slots(scenes, scene_files):
    """The back fixing plate from the GLB: each guide stud in its straight slot with the
    running fit's play at least (E8/m6 across it), each jaw horn pin in its arc slot with the
    arc slot's play (export.parts.drive.ARC_SLOT_PLAY) at three poses, never touching."""
    from export.parts.drive import ARC_SLOT_PLAY
    lo = Fit(4.0, "running").clearance[0]
    for a, parts in scenes.items():
        sc = trimesh.load(str(scene_files[a]))
        for k in (1, 2):
            plate = parts[f"planter.fixing_plate_back{k}"]
            faces = np.asarray(sc.geometry[sc.graph[f"planter.fixing_plate_back{k}"][1]].faces)
            for s in ("left", "right"):
                for pin, play in ((f"guide_stud_{s}{k}", 0.5 * lo),
                                  (f"jaw_horn_pin_{s}{k}", ARC_SLOT_PLAY)):
                    axis, r_pin = _pin(parts[f"planter.{pin}"])
                    wall = _slot_walls(plate, faces, axis)
                    # the slots are drawn about the pin's nominal 4 mm (float32 metres: 1 um)
                    assert wall - 2.0 >= play - 1e-3, (a, pin, wall - 2.0)
                    assert wall > r_pin, (a, pin)          # the m6 pin never touches


def test_every_picker_joint_is_concentric_and_fits(scenes):
    """The picker's six pins (A .. F) in the same GLBs: each concentric with the hole of the
    part that holds it (H7/m6) and of the part that turns on it (E8/m6)."""
    from export.parts.assembly import PIN_JOINTS
    checked = 0
    for a, parts in scenes.items():
        for j, (held, turns) in PIN_JOINTS.items():
            axis, r_pin = _pin(parts[f"picker.pin_{j}"])
            for part, kind in ((held, "fixed"), (turns, "running")):
                fit = Fit(2.0 * round(r_pin, 1), kind)
                centre, r_hole = _hole(parts[f"picker.{part}"], axis,
                                       0.5 * fit.hole_limits[1] / math.cos(math.pi / 24) + 0.05)
                assert np.hypot(*(centre - axis)) < 0.01, (a, j, part)
                lo, hi = fit.clearance
                assert lo - 1e-3 <= 2.0 * (r_hole - r_pin) <= hi + 1e-3, (a, j, part, fit.label)
                checked += 1
    assert checked == len(ANGLES) * 6 * 2


def test_fixing_plate_bolt_holes_line_up_with_the_arm(scenes):
    """The design says only where to look (its transforms); each hole's centre and size are
    measured in the arm's and the plate's meshes and compared with each other."""
    from export.parts.assembly import planter_transforms
    from export.parts.drive import TAP_DRILL_M5
    from export.parts.duckbill import bolt_centres
    from export.pipeline.mechanisms import load_mechanisms
    from geargen.config import load_toml
    model = load_mechanisms(load_toml(SEED)).planter
    dia = model.duckbill.spec.fixing_hole_diameter
    r = 0.5 * dia / math.cos(math.pi / 12) + 0.05
    T = planter_transforms(model, np.array(ANGLES))
    for i, (a, parts) in enumerate(scenes.items()):
        for k in (1, 2):
            for x, y in bolt_centres(model.duckbill):
                seed = (T[f"planter.fixing_plate_back{k}"][i] @ np.array([x, y, 1.0]))[:2]
                c_arm, r_arm = _hole(parts[f"planter.arm{k}"], seed, r)
                c_plate, r_plate = _hole(parts[f"planter.fixing_plate_back{k}"], seed, r)
                assert np.hypot(*(c_arm - c_plate)) < 0.01, (a, k, x, y)
                # the arm's: clearance holes for M5 (ISO 273 medium 5.5 mm), at least their
                # size; the back plate's: tapped M5, the 4.2 mm tap drill (ISO 2306)
                assert r_arm >= 0.5 * dia - 1e-3 and r_plate >= 0.5 * TAP_DRILL_M5 - 1e-3
                assert r_plate < 0.5 * 4.5                     # M5's major diameter: it holds


def _free_spans(span, taken, gap=0.0):
    """Parts of the interval ``span`` outside every interval of ``taken`` (widened by gap)."""
    free = [span]
    for lo, hi in taken:
        lo, hi = lo - gap, hi + gap
        free = [q for a, b in free for q in ((a, min(b, lo)), (max(a, hi), b)) if q[1] > q[0]]
    return free


def _spring_room(scenes, spring):
    """The longest stretch of each beak's follower pivot pin (GLB) that no other part (the
    spring itself aside) comes within the spring's outer radius of, at every pose (mm), the
    pin's diameter, and each spring node's (axis offset from the pin's, z span, inside and
    outside radii) with the free stretch it lies in."""
    outer = 0.5 * (spring["mean_diameter_mm"] + spring["wire_diameter_mm"])
    room, pin_d, coils = [], [], []
    for parts in scenes.values():
        for k in (1, 2):
            v = parts[f"planter.pivot_pin{k}"]
            axis, r_pin = _pin(v)
            pin_d.append(2.0 * r_pin)
            taken = []
            for name, w in parts.items():
                if name in (f"planter.pivot_pin{k}", f"planter.return_spring{k}"):
                    continue
                near = w[np.hypot(*(w[:, :2] - axis).T) < outer]
                if len(near):
                    taken.append((near[:, 2].min(), near[:, 2].max()))
            free = _free_spans((v[:, 2].min(), v[:, 2].max()), taken)
            room.append(max((b - a for a, b in free), default=0.0))
            c = parts.get(f"planter.return_spring{k}")
            if c is not None:
                r = np.hypot(*(c[:, :2] - axis).T)
                span = (c[:, 2].min(), c[:, 2].max())
                home = [f for f in free if f[0] <= span[0] + 1e-6 and span[1] <= f[1] + 1e-6]
                coils.append((float(np.hypot(*(c[:, :2].mean(axis=0) - axis))), span,
                              float(r.min()), float(r.max()), home))
    return min(room), max(pin_d), coils


def test_return_spring_wound_clears_its_pin(scenes, seed_package):
    """The torsion spring of summary.json on the pivot pin of the GLB: its inside diameter at
    the full wind-up (preload + stroke; Shigley eq. 10-53 from the file's figures) clears the
    pin as posed (seed: 6.75 mm on the 6.0 mm pin)."""
    import json
    out, _ = seed_package
    sp = json.loads((out / "summary.json").read_text())["duckbill_spring"]["spring"]
    _, pin_d, _ = _spring_room(scenes, sp)
    turns = (sp["preload_angle_deg"] + sp["stroke_deg"]) / 360.0
    wound = sp["body_turns"] * sp["mean_diameter_mm"] / (sp["body_turns"] + turns) \
        - sp["wire_diameter_mm"]
    assert wound == pytest.approx(sp["inner_diameter_wound_mm"], abs=1e-3)
    assert wound > pin_d + 0.5, (wound, pin_d)


def test_return_spring_has_room_on_the_pivot_pin(scenes, seed_package):
    """A stretch of the pivot pin as long as the spring's close-wound body (summary.json) plus
    0.5 mm each end, with no other part of the GLB within the coil's outer radius of the
    pin's axis at any pose; and the spring's own node (its body) on that stretch: concentric
    with the pin within 0.01 mm, as long as the file's body, its inside clear of the pin."""
    import json
    out, _ = seed_package
    sp = json.loads((out / "summary.json").read_text())["duckbill_spring"]["spring"]
    room, pin_d, coils = _spring_room(scenes, sp)
    assert room >= sp["body_length_mm"] + 1.0, (room, sp["body_length_mm"])
    assert len(coils) == 2 * len(ANGLES)
    D, d = sp["mean_diameter_mm"], sp["wire_diameter_mm"]
    for off, (z0, z1), r_in, r_out, home in coils:
        assert off < 0.01
        assert z1 - z0 == pytest.approx(sp["body_length_mm"], abs=1e-3)
        # float32 metres: 1 um; the tube's inside is faceted inside its circle (0.01 mm chords)
        assert r_out <= 0.5 * (D + d) + 1e-3 and r_in >= 0.5 * (D - d) - 0.011
        assert r_in > 0.5 * pin_d and home, (r_in, pin_d, home)


# ------------------------------------------------------------------- holes in the part files
#: ISO 286-2 deviations at nominal sizes over 3 up to 6 mm (um), the table's own numbers:
#: the drawn size of a hole or pin is the middle of its band.
ISO286_3_6 = {"H7": (0, 12), "E8": (20, 38), "m6": (4, 12)}
MID = {k: 6.0 + 0.5e-3 * (lo + hi) for k, (lo, hi) in ISO286_3_6.items()}
#: Round holes of the duckbill's plate drawings and the arm: (file stem, diameters drawn):
#: pins held H7, turning E8, the fixing plate's M5 bolts in 5.5 mm (ISO 273 medium).
#: The drive's (export.parts.drive) at 4 mm: "H7/4", "E8/4"; the back fixing plate's screws
#: in tapped M5 holes (4.2 mm tap drill, ISO 2306).
ROUND_HOLES = {"arm1": ["H7", 5.5, 5.5], "fixing_plate": ["H7", "H7", 5.5, 5.5],
               "fixing_plate_back": ["H7", "H7", 4.2, 4.2],
               "follower": ["E8", "H7", "H7/4"], "roller": ["E8"],
               "jaw_left_flat": ["E8", "E8", "E8/4"], "jaw_right_flat": ["E8", "E8", "E8/4"],
               "cam": [5.5, 5.5, 5.5], "push_rod": ["E8/4", "E8/4"], "link": ["E8/4", "H7/4"],
               "yoke": ["H7/4"] * 5}


#: Drawings with slots on the HOLES layer besides their round holes (closed outlines).
SLOTS = {"fixing_plate_back": 4}


def _drawn(w):
    """A hole's drawn diameter: its class's band middle ("E8", at 6 mm; "E8/4" at 4 mm, the
    same ISO 286-2 row) or a plain size."""
    if not isinstance(w, str):
        return w
    cls, _, nominal = w.partition("/")
    return MID[cls] - 6.0 + float(nominal or 6.0)


def _circles(path, layer):
    import ezdxf
    doc = ezdxf.readfile(str(path))
    ents = list(doc.modelspace().query(f'*[layer=="{layer}"]'))
    return ents, [(np.array([e.dxf.center.x, e.dxf.center.y]), 2.0 * e.dxf.radius)
                  for e in ents if e.dxftype() == "CIRCLE"]


def _stl_ring(mesh_v, centre, d):
    """The STL's vertices of the round hole of diameter d about ``centre`` (part frame, on
    one face): (distances from the centre, inscribed radius of the faceted ring)."""
    r = np.hypot(*(mesh_v[:, :2] - centre).T)
    ring = mesh_v[r < 0.5 * d + 0.2]
    face = ring[np.abs(ring[:, 2] - ring[:, 2].min()) < 1e-4][:, :2]
    order = np.argsort(np.arctan2(*(face - centre).T[::-1]))
    return np.hypot(*(face - centre).T), inscribed_radius(face[order], centre)


def test_round_holes_are_circles_in_the_dxf_and_at_least_their_size_in_the_stl(seed_package):
    """Every hole of the duckbill's drawings and the arm's pin and bolt holes is one CIRCLE of
    its drawn size (ISO 286-2's band middle); the part's STL facets it with every vertex
    outside the circle and its edges touching it (a pin of the hole's size passes)."""
    out, _ = seed_package
    folder = out / "parts" / "planter"
    for stem, want in ROUND_HOLES.items():
        ents, circles = _circles(folder / f"{stem}.dxf", "HOLES")
        sizes = sorted(_drawn(w) for w in want)
        if stem in ("arm1", "cam"):          # and the planet shaft's bore / its clearance bore
            assert len(circles) == len(want) + 1, stem
            circles = [c for c in circles if np.hypot(*c[0]) > 1e-9]
        # the back fixing plate's four slots (two straight, two arcs) are not round holes
        assert sum(e.dxftype() != "CIRCLE" for e in ents) == SLOTS.get(stem, 0), stem
        assert sorted(round(d, 6) for _, d in circles) == pytest.approx(sizes, abs=1e-9), stem
        if stem.endswith("_flat"):
            continue                          # the STL is the bent jaw (its hinge below)
        mesh = trimesh.load_mesh(str(folder / f"{stem}.stl"))
        v = np.asarray(mesh.vertices, float)
        for c, d in circles:
            dist, inscribed = _stl_ring(v, c, d)
            # float32 STL: 1e-5 mm on these sizes
            assert dist.min() >= 0.5 * d - 1e-5 and inscribed >= 0.5 * d - 1e-5, (stem, d)
            assert inscribed <= 0.5 * d + 1e-5, (stem, d)   # and no larger than drawn
    # the jaws' hinge holes in the bent STL: E8, faceted outside the circle
    from export.parts.duckbill import fits
    from export.pipeline.mechanisms import load_mechanisms
    from geargen.config import load_toml
    duck = load_mechanisms(load_toml(SEED)).planter.duckbill
    assert fits(duck)["running"].hole_diameter == pytest.approx(MID["E8"], abs=1e-12)
    assert fits(duck)["fixed"].hole_diameter == pytest.approx(MID["H7"], abs=1e-12)
    assert fits(duck)["fixed"].pin_diameter == pytest.approx(MID["m6"], abs=1e-12)
    e, H = duck.jaws.hinge
    v = np.asarray(trimesh.load_mesh(str(folder / "jaw_left.stl")).vertices, float)
    dist, inscribed = _stl_ring(v, np.array([e, H]), MID["E8"])
    assert dist.min() >= 0.5 * MID["E8"] - 1e-5
    assert inscribed == pytest.approx(0.5 * MID["E8"], abs=1e-5)


def test_pins_are_their_iso_2338_m6_size_and_the_roller_runs_on_a_circle(seed_package):
    """The pins' STLs: vertices on the m6 band's middle (the pin's faceting inside its
    circle); the roller's drawing is one CIRCLE outline, its STL within the part's chord
    tolerance of it (0.002 mm)."""
    from export.parts.duckbill import ROLLER_TOLERANCE
    from export.pipeline.mechanisms import load_mechanisms
    from geargen.config import load_toml
    out, _ = seed_package
    folder = out / "parts" / "planter"
    for stem, nominal in (("pivot_pin", 6.0), ("roller_axle", 6.0), ("hinge_pin", 6.0),
                          ("horn_pin", 4.0), ("rod_pin", 4.0), ("link_pin", 4.0),
                          ("guide_stud", 4.0), ("jaw_horn_pin", 4.0)):
        v = np.asarray(trimesh.load_mesh(str(folder / f"{stem}.stl")).vertices, float)
        r = np.hypot(*v[:, :2].T)
        assert r.max() == pytest.approx(0.5 * (MID["m6"] - 6.0 + nominal), abs=1e-5), stem
    ents, circles = _circles(folder / "roller.dxf", "OUTLINE")
    assert len(ents) == 1 and len(circles) == 1
    (c, d), = circles
    R = load_mechanisms(load_toml(SEED)).planter.duckbill.spec.roller_radius
    assert np.hypot(*c) < 1e-12 and d == pytest.approx(2.0 * R, abs=1e-12)
    v = np.asarray(trimesh.load_mesh(str(folder / "roller.stl")).vertices, float)
    r = np.hypot(*v[:, :2].T)
    outer = r[r > 0.5 * R + 1.0]
    assert outer.max() <= R + 1e-5 and outer.min() >= R - ROLLER_TOLERANCE - 1e-5


def test_the_yoke_slides_without_rocking(scenes):
    """The yoke's slide from the GLB: the slide runs square to the line of the two hinge
    pins (the beak axis), the yoke's rod pin moves along it relative to them, and its two
    guide studs sit apart along it, so the studs' running play (E8/m6, 0.017 mm a side at
    most) lets the yoke turn 2 x 0.017 / spacing at most: under 0.2 deg.  Studs side by side
    (no spacing along the slide) would let it rock freely."""
    lo, hi = Fit(4.0, "running").clearance
    for k in (1, 2):
        rel = []
        for parts in scenes.values():
            hl = _pin(parts[f"planter.hinge_pin_left_back{k}"])[0]
            hr = _pin(parts[f"planter.hinge_pin_right_back{k}"])[0]
            ex = (hl - hr) / np.hypot(*(hl - hr))
            ey = np.array([-ex[1], ex[0]])
            s = _pin(parts[f"planter.rod_pin{k}"])[0] - 0.5 * (hl + hr)
            rel.append((float(s @ ex), float(s @ ey)))
            left = _pin(parts[f"planter.guide_stud_left{k}"])[0]
            right = _pin(parts[f"planter.guide_stud_right{k}"])[0]
            spacing = abs(float((left - right) @ ey))
            rock = math.degrees(2.0 * 0.5 * hi / spacing)
            assert spacing >= 10.0 and rock < 0.2, (k, spacing, rock)
        x, y = np.array(rel).T
        # on the axis at every pose, and it moved along it (the poses open the jaws apart)
        assert np.abs(x).max() < 1e-3 and np.ptp(y) > 0.1, (k, x, y)
