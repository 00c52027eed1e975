"""What is cut is what was designed: the shipped package read back from disk.

The package is the session's seed package (tests/conftest.py), built once for every
test that reads it.  The comparisons here are independent of the
build's own verification (export.formats.fidelity / geargen.compare): the DXF is read
with ezdxf and flattened by ezdxf's own path tools, and boundaries are compared
through dense point samples and a k-d tree.
"""
import functools
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import ezdxf
import ezdxf.path
import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from export.build import build, default_config
from export.formats.tables import dumps
from geargen import tolerances as tol

ROOT = Path(__file__).resolve().parent.parent
STEP = 0.004          # boundary sample spacing (mm): point distances over-estimate by <= STEP / 2


def _config(gears=True, picker=True):
    cfg = default_config()
    cfg["check"]["poses"] = 72          # the sweep only; no part file depends on it
    if not gears:
        del cfg["gears"]
    if not picker:
        del cfg["picker"]
    return cfg


@pytest.fixture(scope="module")
def package(seed_package):
    return seed_package


def _dense(rings):
    """Points every <= STEP mm along closed rings."""
    pts = []
    for r in rings:
        a, b = r, np.roll(r, -1, axis=0)
        L = np.hypot(*(b - a).T)
        n = np.maximum(np.ceil(L / STEP).astype(int), 1)
        rep = np.repeat(np.arange(len(a)), n)
        t = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / n[rep]
        pts.append(a[rep] + t[:, None] * (b - a)[rep])
    return np.concatenate(pts)


@functools.lru_cache(maxsize=8)
def _read_dxf(path: str):
    """The file, read once for its layers (the package's files are not changed)."""
    return ezdxf.readfile(path)


def _ezdxf_rings(path, layer):
    """Closed contours of a layer via ezdxf's own flattening (each entity closed here).

    ARCs by the entity's own flattening (points on the true circle): ezdxf's path tools
    approximate an arc by cubic Beziers, 2.7e-4 r off the circle on a quarter turn
    (10 um at r = 39 mm), an error of the reader's approximation, not of the file."""
    doc = _read_dxf(str(path))
    pieces = []
    for e in doc.modelspace().query(f'*[layer=="{layer}"]'):
        points = e.flattening(1e-5) if e.dxftype() == "ARC" else ezdxf.path.make_path(e).flattening(1e-5)
        pieces.append(np.array([(v.x, v.y) for v in points]))
    # chain open pieces end to end (the writer joins arcs and polylines exactly)
    rings = []
    while pieces:
        cur = pieces.pop(0)
        while np.hypot(*(cur[-1] - cur[0])) > 1e-6:
            for k, q in enumerate(pieces):
                if np.hypot(*(q[0] - cur[-1])) <= 1e-6:
                    cur = np.vstack([cur, q[1:]])
                elif np.hypot(*(q[-1] - cur[-1])) <= 1e-6:
                    cur = np.vstack([cur, q[::-1][1:]])
                else:
                    continue
                pieces.pop(k)
                break
            else:
                raise AssertionError(f"{path}: open piece on {layer}")
        rings.append(cur[:-1])
    return rings


def _hausdorff(rings_a, rings_b):
    pa, pb = _dense(rings_a), _dense(rings_b)
    return max(cKDTree(pb).query(pa)[0].max(), cKDTree(pa).query(pb)[0].max())


def _area(ring):
    x, y = ring.T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _duckbill_designs(mech):
    """Stem -> rings of the duckbill's plate shapes and the jaws' flat patterns, as drawn
    (round holes their true circles)."""
    from export.parts.duckbill import duckbill_parts
    from export.parts.jaws import jaw_flat_pattern
    pm = mech.planter
    shapes = duckbill_parts(pm.duckbill, pm.dims.run_bore_d, pm.dims.beak_depth, pm.settings.material,
                            pm.dims.z)
    out = {p.name.split(".", 1)[1]: list(p.prisms[0].profile.drawn_rings()) for p in shapes
           if p.plate}
    flat, _ = jaw_flat_pattern(pm.duckbill, pm.dims.beak_depth)
    out["jaw_left_flat"] = list(flat.drawn_rings())
    out["jaw_right_flat"] = [r[::-1] * np.array([-1.0, 1.0]) for r in flat.drawn_rings()]
    return out


def _distributor_parts(mech):
    """The seed's distributor parts, designed as the build's machine stage does."""
    from export.config import build_config
    from export.pipeline.machine import analyse_machine, handover_plan
    settings = build_config(_config())
    res = analyse_machine(settings, mech)
    ho, _, _ = handover_plan(settings, mech, res["config"], res["chain"])
    return ho["plan"]["parts"]


def _part_designs(mech):
    """What the DXFs claim to be: (the duckbill's rings by stem, every other part); the
    distributor's parts need the machine stage's analysis, so this is computed once."""
    parts = [p for m in mech.models for p in m.parts] + list(_distributor_parts(mech))
    return _duckbill_designs(mech), parts


def _design_rings(mech, entry, designs=None):
    """The profile rings a DXF entry of parts.json claims to be, round holes as drawn
    (``designs``: from :func:`_part_designs`, for many entries)."""
    from export.formats.part_files import profile_pieces
    from export.parts.geometry import Profile
    stem = Path(entry["path"]).stem
    duck, parts = _part_designs(mech) if designs is None else designs
    if stem in duck:
        return duck[stem]
    part = next(p for p in parts if p.name == entry["part"])
    base = part.name.split(".", 1)[1]
    prism = part.prisms[0]
    suffix = stem[len(base):].lstrip("_")
    for pr in part.prisms:
        label = pr.label.replace(" ", "_")
        if label and suffix.startswith(label):
            prism, suffix = pr, suffix[len(label):].lstrip("_")
    pieces = profile_pieces(prism.profile)
    k = int(suffix) - 1 if suffix.isdigit() else 0
    outer, holes = pieces[k]
    return list(Profile((outer, *holes), prism.profile.circles).drawn_rings())


def test_every_dxf_region_is_its_part_profile(package):
    from export.pipeline.mechanisms import load_mechanisms
    out, res = package
    from tests.helpers import SEED_CODE
    assert res.clean == (SEED_CODE == 0)        # the seed's planting rows (README)
    mech = load_mechanisms(_config())
    parts = json.loads((out / "parts" / "parts.json").read_text(encoding="utf-8"))
    dxfs = [e for e in parts["files"] if e["kind"] == "dxf"]
    # 21 plates of the mechanisms + the duckbill's cam, follower, roller, two fixing plates
    # (front, back), the drive's rod, yoke and link and the two jaws' flat patterns + the
    # distributor's turntable, floor and frame
    assert len(dxfs) == len(list((out / "parts").rglob("*.dxf"))) == 34
    worst = 0.0
    designs = _part_designs(mech)
    for e in dxfs:
        path = out / "parts" / e["path"]
        outline, holes = _ezdxf_rings(path, "OUTLINE"), _ezdxf_rings(path, "HOLES")
        design = _design_rings(mech, e, designs)
        assert len(outline) == 1 and len(holes) == len(design) - 1, e["path"]
        d = _hausdorff(outline + holes, design)
        worst = max(worst, d)
        assert d <= tol.DXF_FIDELITY_TOLERANCE + STEP / 2, (e["path"], d)
        area = abs(_area(outline[0])) - sum(abs(_area(h)) for h in holes)
        design_area = abs(_area(design[0])) - sum(abs(_area(h)) for h in design[1:])
        perim = float(np.sum(np.hypot(*(np.roll(design[0], -1, 0) - design[0]).T)))
        assert area == pytest.approx(design_area, abs=perim * tol.DXF_FIDELITY_TOLERANCE), e["path"]
    # the build's own figures say the same, file by file
    rows = {r["path"]: r for r in res.summary["parts"]["readback"]}
    assert all(rows[e["path"]]["ok"] for e in dxfs)
    assert max(rows[e["path"]]["value"] for e in dxfs) <= tol.DXF_FIDELITY_TOLERANCE
    print(f"worst DXF boundary distance (independent check): {worst:.2e} mm")


def test_rail_and_coupler_are_bars_not_discs(package):
    # the examples: rail.dxf was a half-disc, coupler.dxf a lens
    out, _ = package
    for name, half_width in (("rail", 12.0), ("coupler", None)):
        (ring,) = _ezdxf_rings(out / "parts" / "picker" / f"{name}.dxf", "OUTLINE")
        mesh = trimesh.load_mesh(str(out / "parts" / "picker" / f"{name}.stl"))
        assert ring[:, 1].max() == pytest.approx(mesh.bounds[1][1], abs=1e-3)
        assert ring[:, 1].min() == pytest.approx(mesh.bounds[0][1], abs=1e-3)
        if half_width:
            assert ring[:, 1].max() == pytest.approx(half_width, abs=1e-9)


def _endpoints(e):
    if e.dxftype() == "LINE":
        return np.array([[e.dxf.start.x, e.dxf.start.y], [e.dxf.end.x, e.dxf.end.y]])
    p = ezdxf.path.make_path(e)
    return np.array([[p.start.x, p.start.y], [p.end.x, p.end.y]])


def test_only_outline_and_holes_are_closed(package):
    from export.formats.dxf import closed_contours_by_layer
    out, _ = package
    for path in sorted((out / "parts").rglob("*.dxf")):
        counts = closed_contours_by_layer(path)
        closed = {k for k, v in counts.items() if v}
        assert closed <= {"OUTLINE", "HOLES"} and counts["OUTLINE"] == 1, (path.name, counts)
        doc = ezdxf.readfile(str(path))
        ends, other = [], []
        for e in doc.modelspace():
            if e.dxftype() == "TEXT":
                # the flat patterns' notes: the bends' on BEND, the tip end's grinding on
                # NOTES; text, no geometry a reader joins
                assert e.dxf.layer in ("BEND", "NOTES"), (path.name, e.dxf.layer)
                continue
            pts = _endpoints(e)
            ends.append(pts)
            if e.dxf.layer not in ("OUTLINE", "HOLES"):
                # marks and reference geometry: single LINEs touching nothing, so a reader
                # that joins touching entities and closes every path (OpenSCAD) gets only
                # zero-area paths from them
                assert e.dxftype() == "LINE", (path.name, e.dxf.layer, e.dxftype())
                other.append(pts)
        if other:
            allp = np.concatenate(ends)
            tree = cKDTree(allp)
            for q in np.concatenate(other):
                assert len(tree.query_ball_point(q, 1e-6)) == 1, path.name
        if path.stem in ("sun", "idler1", "idler2", "planet1", "planet2"):
            kinds = {}
            for e in doc.modelspace():
                kinds.setdefault(e.dxf.layer, set()).add(e.dxftype())
            assert kinds["MARKS"] == {"LINE"} and kinds["REFERENCE"] == {"LINE"}
            assert kinds["HOLES"] == {"CIRCLE"}
            assert doc.layers.get("REFERENCE").dxf.plot == 0
            # no dash of the pitch curve crosses or touches the tooth outline (as flattened
            # from the file: its arcs on their true circles)
            from geargen.planar import segment_distance
            (ring,) = _ezdxf_rings(path, "OUTLINE")
            refs = np.array([_endpoints(e) for e in doc.modelspace()
                             if e.dxf.layer == "REFERENCE"])
            gap = min(segment_distance(p0, p1, ring, np.roll(ring, -1, axis=0)).min()
                      for p0, p1 in refs)
            assert gap > 0.005, (path.name, gap)
            (mark,) = [e for e in doc.modelspace() if e.dxf.layer == "MARKS"]
            assert mark.dxf.start.y == mark.dxf.end.y == 0.0 and mark.dxf.end.x > mark.dxf.start.x > 0


def test_every_stl_is_one_watertight_body_and_the_glb_is_in_metres(package):
    out, res = package
    stls = sorted((out / "parts").rglob("*.stl"))
    assert len(stls) == 60          # 25 of the mechanisms + the picker's 6 joint pins A-F +
    #                                 the duckbill's 11 shapes (with the pivot pin, roller
    #                                 axle, return spring and back fixing plate) + the
    #                                 drive's 8 (rod, yoke, link, 5 pins) + the distributor's turntable,
    #                                 floor, cup, frame and 6 funnels
    for path in stls:
        mesh = trimesh.load_mesh(str(path), file_type="stl")
        bodies = mesh.split(only_watertight=False)
        assert len(bodies) == 1 and mesh.is_watertight and mesh.volume > 0, path.name
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    by = {e["path"]: e for e in manifest["files"]}
    assert by["parts/picker/claws.stl"]["count"] == 6
    # the claw bar is a solid square bar: its material is a grade of the table, no "tube"
    from geargen.materials import DEFAULT_MATERIALS
    bar = by["parts/picker/claw_bar.stl"]["material"]
    assert bar in DEFAULT_MATERIALS and "tube" not in bar
    scene = trimesh.load(str(out / "assembly" / "assembly.glb"))
    ext = scene.extents                       # metres: the machine is about 1.7 m long
    assert 0.5 < ext.max() < 5.0, ext
    stl = trimesh.load_mesh(str(out / "assembly" / "assembly.stl"))
    assert ext.max() == pytest.approx(stl.extents.max() / 1000.0, rel=1e-6)
    names = set(scene.graph.nodes_geometry)
    assert {"planter.sun", "planter.arm1", "picker.rail", "picker.claws"} <= names


def _teeth_in_dxf(path):
    """Teeth counted on the DXF: tips are where the outline rises above the pitch
    curve (REFERENCE), counted round the turn."""
    (ring,) = _ezdxf_rings(path, "OUTLINE")
    doc = ezdxf.readfile(str(path))
    ref = np.concatenate([_endpoints(e) for e in doc.modelspace() if e.dxf.layer == "REFERENCE"])
    th_r = np.arctan2(ref[:, 1], ref[:, 0])
    o = np.argsort(th_r)
    ref, th_r, r_r = ref[o], th_r[o], np.hypot(*ref.T)[o]
    th = np.arctan2(ring[:, 1], ring[:, 0])
    r_pitch = np.interp(th, th_r, r_r, period=2 * math.pi)
    above = np.hypot(*ring.T) > r_pitch
    rises = np.count_nonzero(above & ~np.roll(above, 1))
    perim = float(np.sum(np.hypot(*(np.roll(ref, -1, 0) - ref).T)))
    return rises, perim


def test_seed_without_gears_table_agrees_everywhere(tmp_path):
    out = tmp_path / "out"
    cfg = _config(gears=False, picker=False)
    cfg["check"]["planter"] = False         # the sweep is not what this test is about
    for table in ("machine", "distributor", "soil"):   # nor the machine stage (loads, hand-over)
        del cfg[table]
    res = build(cfg, out, animation=False)  # nor the GIFs
    gears = json.loads((out / "gears" / "gears.json").read_text(encoding="utf-8"))
    dims = json.loads((out / "parts" / "parts.json").read_text(encoding="utf-8"))[
        "mechanisms"]["planter"]["dimensions"]
    assert gears["teeth"] == dims["teeth"]
    assert gears["module"] == dims["module"]
    assert gears["center_distance"] == pytest.approx(dims["center_distance"], abs=1e-9)
    for stem in ("sun", "idler1", "planet2"):
        z, perim = _teeth_in_dxf(out / "parts" / "planter" / f"{stem}.dxf")
        assert z == gears["teeth"], stem
        assert perim / (math.pi * z) == pytest.approx(gears["module"], rel=1e-4)
    # the mesh verdict is the one made on these gears (the strength rows judge the load)
    mesh, = [v for v in res.summary["verdicts"] if v["id"] == "gears.mesh"]
    assert mesh["text"] == "gears mesh without overlap through a turn"
    assert mesh["passed"] == gears["mesh_check"]["ok"]
    assert mesh["figure"] == pytest.approx(gears["mesh_check"]["max_overlap_area"], abs=1e-9)


def test_package_gear_dxfs_are_what_geargen_gears_writes(package, tmp_path):
    out, _ = package
    cfg = _config()
    cfg["gears"]["verify_poses_per_pitch"] = 1      # the files are compared, not the meshes
    cfg_path = tmp_path / "seed.toml"
    cfg_path.write_text(dumps(cfg), encoding="utf-8")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-m", "export.cli", "gears", str(cfg_path), "-o",
                          str(tmp_path / "g")], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    for ref, shipped in (("sun_planet", ("sun", "planet1", "planet2")),
                         ("idler", ("idler1", "idler2"))):
        a = tmp_path / "g" / f"{ref}.dxf"
        ra = _ezdxf_rings(a, "OUTLINE") + _ezdxf_rings(a, "HOLES")
        for stem in shipped:
            b = out / "parts" / "planter" / f"{stem}.dxf"
            rb = _ezdxf_rings(b, "OUTLINE") + _ezdxf_rings(b, "HOLES")
            assert len(ra) == len(rb) == 2
            assert _hausdorff(ra, rb) <= 2e-3, stem
            assert a.read_bytes() == b.read_bytes(), stem     # in fact the same bytes


def test_gear_meshes_were_verified_on_the_shipped_files(package):
    out, res = package
    g = json.loads((out / "gears" / "gears.json").read_text(encoding="utf-8"))
    assert "parts/planter/sun.dxf" in g["verified_on"]
    mc = g["mesh_check"]
    assert mc["ok"] and len(mc["meshes"]) == 4
    # the designed backlash is 0.1 mm; measured on the DXFs it stays within 5 %
    assert 0.095 <= mc["min_backlash"] <= 0.105
    check = json.loads((out / "check" / "check.json").read_text(encoding="utf-8"))
    assert check["checks"]["planter.gear_mesh"]["min_backlash"] == mc["min_backlash"]


def _subprocess_build(tmp_path, name, env_extra):
    cfg_path = tmp_path / "cfg.toml"
    if not cfg_path.exists():
        cfg_path.write_text(dumps(default_config()), encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "PYTHONUTF8",
                                                                       "PYTHONIOENCODING"))}
    env.update(PYTHONPATH=str(ROOT), **env_extra)
    return subprocess.Popen([sys.executable, "-m", "export.cli", "build", str(cfg_path), "-o",
                             str(tmp_path / name)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env, cwd=tmp_path)


@pytest.mark.slow
def test_c_locale_build_and_hash_seed_independent_bytes(tmp_path, package):
    # two builds at once: one in the C locale without UTF-8 mode, both with
    # different string-hash seeds; both must finish with the seed's verdict (exit 1, NOT
    # CLEAN on its planting rows: the README's "what the built-in case shows") and write
    # the same bytes
    p1 = _subprocess_build(tmp_path, "c", {"LC_ALL": "C", "PYTHONCOERCECLOCALE": "0",
                                           "PYTHONUTF8": "0", "PYTHONHASHSEED": "1"})
    p2 = _subprocess_build(tmp_path, "h", {"PYTHONHASHSEED": "4"})
    r1, r2 = p1.communicate(), p2.communicate()
    assert p1.returncode == 1, r1[1].decode("utf-8", "replace")[-2000:]
    assert p2.returncode == 1, r2[1].decode("utf-8", "replace")[-2000:]
    for out, err in (r1, r2):                     # the planting rows, nothing else
        said = (out + err).decode("utf-8", "replace")
        assert "verdict: NOT CLEAN" in said and "released pot" in said, said[-2000:]
    assert (tmp_path / "c" / "report.md").read_text(encoding="utf-8").startswith(
        "# geargen fabrication package")
    m1 = (tmp_path / "c" / "manifest.json").read_bytes()
    m2 = (tmp_path / "h" / "manifest.json").read_bytes()
    assert m1 == m2
    # and the in-process build (this interpreter's own hash seed) agrees too
    assert (package[0] / "manifest.json").read_bytes() == m1


# ---------------------------------------------------------------- as a workshop opens them
@pytest.mark.skipif(shutil.which("openscad") is None, reason="OpenSCAD not installed")
def test_openscad_plain_import_gets_the_part(package, tmp_path):
    """``linear_extrude(5) import("x.dxf")`` reads every layer; the volume must be the part's."""
    from export.pipeline.mechanisms import load_mechanisms
    out, _ = package
    mech = load_mechanisms(_config())
    parts = json.loads((out / "parts" / "parts.json").read_text(encoding="utf-8"))
    designs = _part_designs(mech)
    wanted = {"planter/sun.dxf", "planter/idler1.dxf", "planter/housing_back.dxf",
              "planter/arm1.dxf", "picker/rail.dxf", "picker/coupler.dxf", "picker/frame.dxf"}
    for e in (e for e in parts["files"] if e["path"] in wanted):
        scad = tmp_path / "x.scad"
        scad.write_text(f'$fa = 1; $fs = 0.05;\nlinear_extrude(5) import("{out / "parts" / e["path"]}");\n',
                        encoding="utf-8")
        stl = tmp_path / "x.stl"
        run = subprocess.run(["openscad", "-o", str(stl), str(scad)], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        mesh = trimesh.load_mesh(str(stl))
        design = _design_rings(mech, e, designs)
        area = abs(_area(design[0])) - sum(abs(_area(h)) for h in design[1:])
        perim = float(np.sum(np.hypot(*(np.roll(design[0], -1, 0) - design[0]).T)))
        assert len(mesh.split(only_watertight=False)) == 1, e["path"]
        assert mesh.volume / 5.0 == pytest.approx(area, abs=perim * tol.DXF_FIDELITY_TOLERANCE), e["path"]


@pytest.mark.skipif(shutil.which("admesh") is None, reason="ADMesh not installed")
def test_admesh_sees_one_closed_part_per_stl(package):
    import re
    out, _ = package
    for path in sorted((out / "parts").rglob("*.stl")):
        text = subprocess.run(["admesh", str(path)], capture_output=True, text=True).stdout
        parts = int(re.search(r"Number of parts\s*:\s*(\d+)", text).group(1))
        disconnected = int(re.search(r"Total disconnected facets\s*:\s*(\d+)", text).group(1))
        volume = float(re.search(r"Volume\s*:\s*([-\d.]+)", text).group(1))
        assert parts == 1 and disconnected == 0, path.name
        mesh = trimesh.load_mesh(str(path))
        assert volume == pytest.approx(mesh.volume, rel=1e-5), path.name


def _glb_parts(path):
    """{node name: (volume mm^3, bounds (2, 3) mm)} of a GLB read back from disk."""
    scene = trimesh.load(str(path))
    out = {}
    for node in scene.graph.nodes_geometry:
        transform, geometry = scene.graph[node]
        mesh = scene.geometry[geometry].copy()
        mesh.apply_transform(transform)
        mesh.apply_scale(1000.0)                       # glTF metres -> mm
        out[node] = (mesh.volume, mesh.bounds)
    return out


def _assert_parts_are_the_solids(parts, solids):
    assert set(parts) == {name for name, _, _ in solids}
    for name, solid, _ in solids:
        volume, bounds = parts[name]
        lo, hi = np.array(solid.bounding_box()).reshape(2, 3)
        # glTF holds float32 metres: 0.1 um on a 1.7 m machine
        assert volume == pytest.approx(solid.volume(), rel=1e-4), name
        assert np.allclose(bounds, [lo, hi], atol=1e-3), name


def test_the_assembly_files_are_the_posed_parts(package):
    """assembly.glb: every node is its part, posed as the design poses it (volume and
    bounds); assembly.stl: the union of the posed parts."""
    import manifold3d as m3d
    from export.parts.assembly import PICKER_OFFSET
    from export.parts.geometry import place
    from export.pipeline.assembly import BUILD_ANGLE, assemble
    from export.pipeline.mechanisms import load_mechanisms
    out, _ = package
    mech = load_mechanisms(_config())
    solids = assemble(mech, BUILD_ANGLE)
    # the models' parts posed here from their transforms (tests/test_assembly.py checks
    # those against the kinematics), not by the writer's posing; the check objects as
    # the writer poses them
    posed = {}
    for model in mech.models:
        T = model.transforms(np.array([float(BUILD_ANGLE)]))
        shift = np.eye(3)
        if model.kind == "picker":
            shift[:2, 2] = PICKER_OFFSET
        posed.update({p.name: place(p.solid(), shift @ T[p.name][0]) for p in model.parts})
    assert set(posed) <= {name for name, _, _ in solids}
    expected = [(name, posed.get(name, s), rgba) for name, s, rgba in solids]
    _assert_parts_are_the_solids(_glb_parts(out / "assembly" / "assembly.glb"), expected)
    whole = m3d.Manifold.batch_boolean([s for _, s, _ in solids], m3d.OpType.Add)
    stl = trimesh.load_mesh(str(out / "assembly" / "assembly.stl"))
    assert stl.volume == pytest.approx(whole.volume(), rel=1e-6)
    assert np.allclose(stl.bounds, np.array(whole.bounding_box()).reshape(2, 3), atol=1e-4)


def test_the_handover_glb_is_the_machine_at_the_seedlings_arrival(package):
    """machine/handover.glb: both mechanisms placed by the layout and the distributor posed,
    the picker at the crank angle of the first pot's arrival (from handover.json)."""
    from export.parts.machine_layout import handover_solids
    from export.pipeline.machine import analyse_machine, handover_plan
    from export.config import build_config
    from export.pipeline.mechanisms import load_mechanisms
    out, _ = package
    settings = build_config(_config())
    mech = load_mechanisms(settings, duckbill=None)
    res = analyse_machine(settings, mech)
    ho, _, _ = handover_plan(settings, mech, res["config"], res["chain"])
    saved = json.loads((out / "machine" / "handover.json").read_text(encoding="utf-8"))
    assert saved["first_arrival_s"] == pytest.approx(ho["layout"].fall_time, abs=1e-6)
    assert saved["first_arrival_s"] == pytest.approx(min(
        p["times_s"]["into_beak"] for p in saved["pots"]), abs=1e-4)
    crank = 360.0 * saved["first_arrival_s"] / mech.picker.design.period
    _assert_parts_are_the_solids(_glb_parts(out / "machine" / "handover.glb"),
                                 handover_solids(mech, ho["layout"], crank))
