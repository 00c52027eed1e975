"""Part solids and files: watertight STL, closed DXF, derived defaults, [parts] validation."""
import math
from pathlib import Path

import numpy as np
import pytest

from geargen.config import load_toml
from geargen.errors import ConfigError
from export.formats.dxf import check_dxf
from export.formats.stl import check_stl
from export.pipeline.mechanisms import load_mechanisms
from export.pipeline.parts import write_parts

EXAMPLES = Path(__file__).resolve().parent.parent / "export" / "examples"


@pytest.fixture(scope="module")
def seed_config():
    return load_toml(EXAMPLES / "seed.toml")


@pytest.fixture(scope="module")
def mech(seed_config):
    return load_mechanisms(seed_config)


@pytest.fixture(scope="module")
def written(mech, tmp_path_factory):
    out = tmp_path_factory.mktemp("parts")
    manifest = write_parts(mech, out)
    return out, manifest


#: Each beak's posed duckbill parts, in the model's order.
DUCKBILL_INSTANCES = ("cam", "roller", "follower", "jaw_left", "jaw_right", "pivot_pin",
                      "roller_axle", "hinge_pin_left_back", "hinge_pin_right_back",
                      "hinge_pin_left_front", "hinge_pin_right_front", "fixing_plate_back",
                      "fixing_plate_front", "return_spring",
                      # the drive (export.parts.drive.drive_instances)
                      "push_rod", "yoke", "link_left", "link_right", "horn_pin", "rod_pin",
                      "link_pin_left", "guide_stud_left", "jaw_horn_pin_left",
                      "link_pin_right", "guide_stud_right", "jaw_horn_pin_right")


def test_seed_has_both_mechanisms_and_every_part(mech):
    assert [p.name.split(".")[1] for p in mech.planter.parts] == [
        "frame", "housing", "sun", "idler1", "idler2", "planet1", "planet2", "sun_shaft",
        "idler1_shaft", "idler2_shaft", "planet1_shaft", "planet2_shaft", "arm1", "arm2",
        *[f"{n}{k}" for k in (1, 2) for n in DUCKBILL_INSTANCES]]
    assert [p.name.split(".")[1] for p in mech.picker.parts] == [
        "frame", "crank", "coupler", "rocker", "rail", "block", "claw_bar", "claws",
        *[f"pin_{j}" for j in "ABCDEF"]]
    assert not any(p.placeholder for p in mech.planter.parts)


def test_defaults_derived_from_the_design(mech):
    d = mech.planter.dims
    assert d.a == pytest.approx(57.0, abs=1e-12)                 # L1 / 2, kept
    assert d.teeth == 38 and d.module == pytest.approx(1.49668, abs=1e-5)
    assert mech.planter.train.center_distance == pytest.approx(57.0, abs=1e-12)
    assert d.face == pytest.approx(8 * d.module, abs=0.05)
    assert d.shaft_d == math.floor(0.5 * d.r_root_min)          # 11 mm
    assert d.bore_d == d.shaft_d
    # arms and beaks are in front of the housing; gears inside it
    assert d.z["arm1"][0] >= d.z["housing_front"][1]
    assert d.z["gears"][0] > d.z["housing_back"][1] and d.z["gears"][1] < d.z["housing_front"][0]
    k = mech.picker.dims
    assert k.link_w == 28.0 and k.pin_d == 11.0
    # crank/rocker, coupler and rail on three distinct layers
    assert k.z["layer1"][1] < k.z["layer2"][0] < k.z["layer2"][1] < k.z["rail"][0]


def test_gear_parts_are_the_gear_engine_outlines(mech):
    pair = mech.planter.pair
    sun = mech.planter.part("planter.sun").prisms[0].profile
    outer = sun.outer[0]
    # the part outline is the engine's body outline (bore added as a hole)
    assert len(outer) == len(pair.sun.body)
    assert np.abs(np.sort(np.hypot(*outer.T)) - np.sort(np.hypot(*pair.sun.body.T))).max() < 1e-6
    assert len(sun.holes) == 1


def test_every_stl_watertight_wound_positive(written):
    out, manifest = written
    stls = sorted(out.rglob("*.stl"))
    # one body per file: the picker block is four plates (back and front cheek, two
    # side pieces), one file each; the six claws are one file with count 6; the
    # duckbill adds its 10 shapes (cam, follower, roller, two jaws, hinge pin, fixing plate,
    # pivot pin, roller axle, return spring) in place of the two solid beaks; the picker's
    # six joint pins; the duckbill drive's 8 shapes (push rod, yoke, link, horn pin, rod
    # pin, link pin, guide stud, jaw horn pin) and the back fixing plate
    assert len(stls) == 50
    counts = {e["path"]: e["count"] for e in manifest["files"] if e["kind"] == "stl"}
    assert counts["picker/claws.stl"] == 6 and counts["picker/block_sides_1.stl"] == 1
    assert counts["planter/jaw_left.stl"] == 2 and counts["planter/hinge_pin.stl"] == 8
    assert counts["planter/return_spring.stl"] == 2
    for f in stls:
        info = check_stl(f)
        assert info.ok and info.watertight and info.winding_consistent and info.volume > 0, \
            (f.name, info)


def test_every_dxf_closed_mm_r2010(written):
    out, _ = written
    dxfs = sorted(out.rglob("*.dxf"))
    names = {f.name for f in dxfs}
    assert {"sun.dxf", "idler1.dxf", "arm1.dxf", "frame.dxf", "housing_back.dxf",
            "housing_wall.dxf", "housing_front.dxf", "crank.dxf", "coupler.dxf", "rocker.dxf",
            "rail.dxf", "block_sides_1.dxf", "block_sides_2.dxf", "cam.dxf", "follower.dxf",
            "jaw_left_flat.dxf", "jaw_right_flat.dxf", "fixing_plate.dxf"} <= names
    for f in dxfs:
        info = check_dxf(f)
        assert info.ok and info.units_mm, (f.name, info.problems)
    # outline plus holes: the housing back plate has its five bearing bores
    assert check_dxf(out / "planter" / "housing_back.dxf").closed_contours == 6


def test_stl_volume_matches_the_solid(written, mech):
    out, manifest = written
    vol = {p["name"]: p["volume"] for p in manifest["mechanisms"]["planter"]["parts"]}
    info = check_stl(out / "planter" / "arm1.stl")
    assert info.volume == pytest.approx(vol["planter.arm1"], rel=1e-6)
    # arm: hull of two circles of the arm width, 8 mm thick, from the bore to its end
    # ARM_END_CLEARANCE above the beak's rear, less the bore, the follower's pivot hole and
    # the fixing plate's two bolt holes (within 0.5 %)
    from export.parts.duckbill import arm_holes
    from export.parts.planter import ARM_END_CLEARANCE
    d, pm = mech.planter.dims, mech.planter
    wedge = d.beak_local
    rear = 0.5 * (wedge[1] + wedge[2])
    up = (rear - wedge[0]) / np.linalg.norm(rear - wedge[0])
    w = d.arm_w
    L = float(np.linalg.norm(rear + (0.5 * w + ARM_END_CLEARANCE) * up))
    holes = sum(math.pi * dia ** 2 / 4 for _, dia in arm_holes(pm.duckbill, pm.cfg.design,
                                                               pm.cfg.case))
    expected = (L * w + math.pi * w * w / 4 - math.pi * d.bore_d ** 2 / 4 - holes) * 8.0
    assert vol["planter.arm1"] == pytest.approx(expected, rel=5e-3)


def test_files_are_deterministic(mech, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    write_parts(mech, a)
    write_parts(mech, b)
    for f in sorted(a.rglob("*")):
        if f.is_file():
            assert f.read_bytes() == (b / f.relative_to(a)).read_bytes(), f.name


def test_placeholder_gears_are_not_verified_by_the_gears_stage(seed_config, tmp_path):
    """No teeth are shipped: no gears row, and the section says the meshes are not
    verified, instead of verifying gears cut in memory that the package does not contain."""
    from export.config import build_config
    from export.pipeline.context import BuildContext
    from export.pipeline.gears import PLACEHOLDER_GEARS, stage_gears
    cfg = dict(seed_config)
    cfg["parts"] = {"planter": {"gear_source": "pitch"}}
    res = stage_gears(BuildContext(config=cfg, folder=tmp_path, settings=build_config(cfg)))
    section = res.sections["gears"]
    assert section["verified_on"] is None and section["mesh_check"]["meshes"] == []
    assert section["mesh_check"]["not_verified"] == PLACEHOLDER_GEARS
    assert res.verdicts == ()                  # no row: "pass" would cover nothing


def test_placeholder_gears_from_pitch_curves(seed_config):
    cfg = dict(seed_config)
    cfg["parts"] = {"planter": {"gear_source": "pitch"}}
    mech = load_mechanisms(cfg)
    sun = mech.planter.part("planter.sun")
    assert sun.placeholder and "PLACEHOLDER" in sun.note
    assert mech.planter.pair is None
    # the gear meshes cannot be checked on placeholders: the interference row says so
    from export.interference.checks import gear_mesh_check
    from export.pipeline.check import check_verdict_name
    mesh = gear_mesh_check(mech.planter)
    assert mesh["ok"] and "no teeth" in mesh["skipped"]
    name = check_verdict_name({"checks": {"planter.gear_mesh": mesh}})
    assert name.startswith("no interference over a full cycle; NOT checked: planter.gear_mesh (")
    assert check_verdict_name({"checks": {"planter.gear_mesh": {"ok": True}}}) == \
        "no interference over a full cycle"


@pytest.mark.parametrize("table, key, value, text", [
    ({"planter": {"arm_widht": 30}}, "parts.planter.arm_widht", 30, "unknown key"),
    ({"planter": {"arm_width": -3}}, "parts.planter.arm_width", -3, "in (0, 10000] mm"),
    ({"planter": {"arm_layers": "both"}}, "parts.planter.arm_layers", "both", "one of"),
    ({"picker": {"claw_length": 500}}, "parts.picker.claw_length", 500, "shorter than"),
    ({"planter": {"shaft_diameter": 60}}, "parts.planter.shaft_diameter", 60, "1 mm of gear body"),
])
def test_bad_parts_values_name_the_key(seed_config, table, key, value, text):
    cfg = dict(seed_config)
    cfg["parts"] = table
    with pytest.raises(ConfigError) as exc:
        load_mechanisms(cfg)
    assert exc.value.key == key and text in str(exc.value)


def test_bad_check_values_name_the_key(seed_config):
    cfg = dict(seed_config)
    cfg["check"] = {"insertion": 50.0}
    with pytest.raises(ConfigError) as exc:
        load_mechanisms(cfg)
    assert exc.value.key == "check.insertion"
    cfg["check"] = {"poses": 10}
    with pytest.raises(ConfigError) as exc:
        load_mechanisms(cfg)
    assert exc.value.key == "check.poses"


def test_manifest_lists_every_file_with_thickness_and_count(written):
    out, manifest = written
    files = manifest["files"]
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.suffix in (".stl", ".dxf")}
    assert {f["path"] for f in files} == on_disk
    claws = next(f for f in files if f["path"] == "picker/claws.dxf")
    assert claws["count"] == 6 and claws["thickness"] == 6.0
    arm = next(f for f in files if f["path"] == "planter/arm1.dxf")
    assert arm["thickness"] == 8.0 and arm["material"] == "aluminium 6061-T6"
    assert manifest["materials"]["aluminium 6061-T6"]["density_kg_m3"] == 2700.0


def test_both_models_are_mechanisms(mech):
    """The Mechanism protocol: kind, cycle, poses of every part, joins naming real parts."""
    from export.parts.mechanism import Mechanism
    for model, kind, lo, hi in ((mech.planter, "planter", -180.0, 180.0),
                                (mech.picker, "picker", 0.0, 360.0)):
        assert isinstance(model, Mechanism) and model.kind == kind
        assert all(p.name.startswith(f"{kind}.") for p in model.parts)
        angles = model.cycle(8)
        assert angles[0] == lo and np.allclose(np.diff(angles), 45.0) and angles[-1] < hi
        T = model.transforms(angles)
        assert set(model.names) <= set(T) and all(T[n].shape == (8, 3, 3) for n in model.names)
        assert {n for pair in model.joins for n in pair} <= set(model.names)
        assert {n for pair in model.meshes for n in pair} <= set(model.names)
        assert len(model.meshes) == {"planter": 4, "picker": 0}[kind]     # sun-idler, idler-planet x 2
        # the fixed parts are exactly those whose pose stays over the cycle (seed: the planter's
        # frame, sun and sun shaft; the picker's frame and pins A, D, F)
        still = {n for n in model.names if np.allclose(T[n], T[n][:1], rtol=0, atol=1e-9)}
        assert model.fixed == still and len(still) == {"planter": 3, "picker": 4}[kind]
        assert model.angle_label.endswith("(deg)") and model.angle_label.startswith(model.angle_title)


def test_every_moving_part_moves_as_its_body_in_the_loads(mech):
    """Mechanism.bodies joins each moving part to the body linkage's loads move it as
    (export.parts.mass.body_inertia keys the masses by it): that body's motion (origin, angle)
    is the part's pose from the model's own transforms at 8 input angles, for every part but
    the fixed ones (seed: 63 planter parts, the drive's 24 among them; 10 picker parts)."""
    from linkage.picker import picker_kinematics
    from linkage.picker_loads import picker_motions
    from linkage.planter_motions import planter_motions
    pl, pk = mech.planter, mech.picker
    des = pk.design
    sgn = 1.0 if des.omega1 > 0 else -1.0
    runs = ((pl, pl.cycle(8), lambda a: planter_motions(pl.cfg.design, pl.cfg.case, np.radians(a),
                                                        1.0, pl.duckbill), 63),
            (pk, pk.cycle(8), lambda a: picker_motions(des, picker_kinematics(
                des, des.crank_throw + sgn * np.radians(a))), 10))
    for model, angles, motions_at, moving in runs:
        T, motions = model.transforms(angles), motions_at(angles)
        assert set(model.bodies) == set(model.names) - model.fixed and len(model.bodies) == moving
        for part, body in model.bodies.items():
            m = motions[body]
            np.testing.assert_allclose(m.origin * 1e3, T[part][:, :2, 2], rtol=0, atol=1e-6)
            turn = m.angle - np.arctan2(T[part][:, 1, 0], T[part][:, 0, 0])
            np.testing.assert_allclose(np.angle(np.exp(1j * turn)), 0.0, rtol=0, atol=1e-9)


def test_a_mechanism_switched_off_is_named_and_nothing_swept_is_not_clean(tmp_path):
    """[check].picker = false: the report names the picker as not checked, and with
    nothing swept the verdict is "nothing checked", not "clean"."""
    from geargen.config import load_toml
    from export.pipeline.check import check, check_verdict_name
    cfg = load_toml(EXAMPLES / "picker.toml")
    cfg["check"] = {**cfg.get("check", {}), "picker": False}
    report = check(load_mechanisms(cfg))
    assert not report.results and report.not_checked == ["picker ([check].picker = false)"]
    assert report.verdict == "nothing checked" and "verdict: clean" not in report.text()
    assert "NOT checked: picker ([check].picker = false)" in report.text()
    data = report.as_dict(times=False)
    assert data["not_checked"] == report.not_checked
    assert check_verdict_name(data).endswith("NOT checked: picker ([check].picker = false)")


def test_gear_mesh_switched_off_is_named_not_ok(mech):
    from export.interference.checks import check_planter
    res = check_planter(mech.planter, mech.check, poses=8, verify_3d=False, gear_mesh=False)
    assert res.extra_checks["gear_mesh"]["skipped"] == "[check].gear_mesh = false"
    from export.pipeline.check import CheckReport
    text = CheckReport(results=[res]).text()
    assert "gear_mesh: NOT checked" in text and "gear_mesh: ok" not in text


def test_every_posed_copy_is_its_shipped_file(mech, written):
    """The parts the sweep and the assembly pose without files of their own (the duckbill's
    per branch) are the shipped shape: the STL read back has their volume and thickness
    (the roller's file was once 8 mm where the checked model was 7)."""
    import trimesh
    out, manifest = written
    stl = {e["part"]: out / e["path"] for e in manifest["files"] if e["kind"] == "stl"}
    copies = [p for p in mech.planter.parts if not p.files and p.shape]
    assert {p.shape for p in copies} >= {"planter.cam", "planter.roller", "planter.follower"}
    for p in copies:
        mesh = trimesh.load_mesh(str(stl[p.shape]))
        z0, z1 = min(q.z0 for q in p.prisms), max(q.z1 for q in p.prisms)
        assert mesh.extents[2] == pytest.approx(z1 - z0, abs=1e-6), p.name
        assert mesh.volume == pytest.approx(p.solid().volume(), rel=1e-6), p.name
