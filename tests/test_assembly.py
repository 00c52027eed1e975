"""Poses from the kinematic models, assembly files and the animation."""
import math
from pathlib import Path

import manifold3d as m3d
import numpy as np
import pytest
import trimesh

from geargen.config import load_toml
from export.parts.assembly import planter_tips, planter_transforms, picker_transforms
from export.cli import main
from export.parts.geometry import apply
from geargen import solid_kernel as kernel
from export.pipeline.mechanisms import load_mechanisms
from linkage.picker import picker_kinematics

SEED = Path(__file__).resolve().parent.parent / "export" / "examples" / "seed.toml"
ANGLES = np.array([-180.0, -97.3, -20.0, 0.0, 33.3, 90.0, 151.0])


@pytest.fixture(scope="module")
def mech():
    return load_mechanisms(load_toml(SEED))


def test_beak_tips_follow_the_kinematic_model(mech):
    """The jaws' poses (opened by the cam) are the duckbill model's jaws at the same chi."""
    from linkage.duckbill_jaws import jaw_polygons
    m = mech.planter
    d = m.duckbill
    T = planter_transforms(m, ANGLES)
    law = m.cfg.design.law()
    outline = d.jaws.left_outline()                          # beak frame = the jaw's frame
    for k, shift in ((1, 0.0), (2, 180.0)):                  # branch 2: half a turn later
        chi = law.inverse(np.radians(ANGLES + shift))
        delta = d.drive.jaw_angle(d.cam.follower(law.beta(chi))[0])[0]
        L, R, _ = jaw_polygons(m.cfg.design, m.cfg.case, d.jaws, chi, delta)
        assert np.abs(apply(T[f"planter.jaw_left{k}"], outline) - L).max() < 1e-9
        assert np.abs(apply(T[f"planter.jaw_right{k}"], outline * [-1.0, 1.0]) - R).max() < 1e-9
    # closed jaws: both tips on the kinematic tip; at Phi = 0 on the planting point
    tip1 = apply(T["planter.jaw_left1"], outline[:1])[:, 0]
    chi1 = law.inverse(np.radians(ANGLES))
    closed = d.cam.follower(law.beta(chi1))[0] == d.cam.alpha_closed
    assert closed.any() and (~closed).any()                  # the sample sees the jaws open
    assert np.abs(tip1 - planter_tips(m, ANGLES))[closed].max() < 1e-9
    assert np.hypot(*(tip1[list(ANGLES).index(0.0)] - np.array(m.cfg.case.planting_point))) < 1e-9


def test_follower_roller_touches_the_posed_cam(mech):
    """Posed in the machine, the roller centre sits on the cam's pitch curve at every angle."""
    m = mech.planter
    d = m.duckbill
    angles = np.linspace(-180.0, 180.0, 73)
    T = planter_transforms(m, angles)
    for k in (1, 2):
        C = apply(T[f"planter.roller{k}"], np.zeros((1, 2)))[:, 0]
        # machine -> cam frame, then distance to the dense pitch curve
        Tc = T[f"planter.cam{k}"]
        local = np.einsum("kji,kj->ki", Tc[:, :2, :2], C - Tc[:, :2, 2])
        from scipy.spatial import cKDTree
        pitch = d.cam.pitch(np.linspace(0, 2 * np.pi, 1 << 16, endpoint=False))[0]
        dist = cKDTree(pitch).query(local)[0]
        assert dist.max() < 5e-3, (k, dist.max())


def test_gear_centres_on_the_carrier_and_teeth_in_mesh(mech):
    m = mech.planter
    T = planter_transforms(m, ANGLES)
    A0 = np.array(m.A0)
    a = m.dims.a
    for name, dist in (("sun", 0), ("idler1", a), ("idler2", a), ("planet1", 2 * a), ("planet2", 2 * a)):
        c = T[f"planter.{name}"][:, :2, 2]
        assert np.abs(np.hypot(*(c - A0).T) - dist).max() < 1e-9
    # the adapter's poses put the engine's teeth in mesh: no overlap, but within 0.2 mm
    def section(name, k):
        prof = m.part(f"planter.{name}").prisms[0].profile
        return kernel.section([apply(T[f"planter.{name}"][k], r) for r in prof.rings], "non_zero")
    for k in range(len(ANGLES)):
        for g1, g2 in (("sun", "idler1"), ("sun", "idler2"), ("idler1", "planet1"), ("idler2", "planet2")):
            a1, a2 = section(g1, k), section(g2, k)
            assert (a1 ^ a2).area() < 1e-3, (g1, g2, ANGLES[k])
            # grown by 0.2 mm they do overlap: the teeth are engaged
            assert (a1.offset(0.2, m3d.JoinType.Round) ^ a2).area() > 0.5, (g1, g2, ANGLES[k])


def test_gear_poses_equal_the_gear_engine_train(mech):
    """The vectorised poses used by the sweep are geargen.train's five-gear poses."""
    m = mech.planter
    T = planter_transforms(m, ANGLES)
    law = m.cfg.design.law()
    chi = law.inverse(np.radians(ANGLES))
    for k, c in enumerate(chi):
        tp = m.train.pose(float(c))
        for name in ("sun", "idler1", "planet1", "idler2", "planet2"):
            pose = tp.poses[name]
            t = T[f"planter.{name}"][k]
            assert np.abs(t[:2, 2] - np.array(pose.center)).max() < 1e-9
            d = (math.atan2(t[1, 0], t[0, 0]) - pose.rotation + math.pi) % (2 * math.pi) - math.pi
            assert abs(d) < 1e-9, (name, ANGLES[k])


def test_picker_poses_follow_the_kinematics(mech):
    m = mech.picker
    des = m.design
    turn = np.array([0.0, 45.0, 180.0, 250.0])
    T = picker_transforms(m, turn)
    mo = picker_kinematics(des, des.crank_throw + np.radians(turn) * np.sign(des.omega1))
    # crank pin B, coupler pin C, rocker pin E, claw tip G from the part frames
    assert np.abs(apply(T["picker.crank"], np.array([[des.a, 0.0]]))[:, 0] - mo.B).max() < 1e-9
    assert np.abs(apply(T["picker.coupler"], np.array([[des.b, 0.0]]))[:, 0] - mo.B).max() < 1e-6
    E = np.array([[des.e * math.cos(des.beta0), des.e * math.sin(des.beta0)]])
    assert np.abs(apply(T["picker.rocker"], E)[:, 0] - mo.E).max() < 1e-9
    assert np.abs(apply(T["picker.claws"], np.array([[-des.g, 0.0]]))[:, 0] - mo.G).max() < 1e-9
    # at the pick (crank turn 180 deg here) the claw tip is at G_pick
    assert np.abs(mo.G[2] - np.array(des.G_pick)).max() < 1e-6


def test_assembly_files(tmp_path, capsys):
    glb = tmp_path / "seed.glb"
    assert main(["assemble", str(SEED), "--angle", "30", "-o", str(glb)]) == 0
    scene = trimesh.load(str(glb))
    # planter parts (beaks: cam, roller, lever, return spring, 2 jaws, 2 plates, 6 pins each,
    # and the drive: rod, yoke, 2 links, 8 pins), picker parts (with the six joint pins),
    # seedling and tray
    assert len(scene.geometry) == 66 + 14 + 2
    assert {"planter.return_spring1", "planter.return_spring2"} <= set(scene.geometry)
    stl = tmp_path / "seed.stl"
    assert main(["assemble", str(SEED), "--angle", "30", "-o", str(stl)]) == 0
    mesh = trimesh.load_mesh(str(stl))
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    three = tmp_path / "seed.3mf"
    assert main(["assemble", str(SEED), "--angle", "30", "-o", str(three)]) == 0
    assert ": 3MF, 82 parts" in capsys.readouterr().out
    import zipfile
    model = zipfile.ZipFile(three).read("3D/3dmodel.model").decode()
    assert model.count("<object ") == 66 + 14 + 2 and 'unit="millimeter"' in model
    # same pose, same bytes
    again = tmp_path / "again.glb"
    main(["assemble", str(SEED), "--angle", "30", "-o", str(again)])
    assert again.read_bytes() == glb.read_bytes()


def test_side_view_animation(tmp_path):
    from PIL import Image
    gif = tmp_path / "planter.gif"
    assert main(["assemble", str(SEED), "--mechanism", "planter", "--frames", "6",
                 "-o", str(gif)]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 6
    assert main(["assemble", str(SEED), "-o", str(tmp_path / "both.gif")]) == 2
    assert main(["assemble", str(SEED), "-o", str(tmp_path / "x.obj")]) == 2


def test_parts_command_writes_atomically(tmp_path, capsys):
    out = tmp_path / "parts"
    assert main(["parts", str(SEED), "-o", str(out)]) == 0
    assert (out / "parts.json").exists() and (out / "planter" / "sun.dxf").exists()
    assert main(["parts", str(SEED), "-o", str(out)]) == 2       # not empty, no --force
    assert main(["parts", str(SEED), "-o", str(out), "--force"]) == 0
    assert not any(p.name.startswith(".parts") for p in tmp_path.iterdir())


def test_example_seed_prints_a_config_with_both_mechanisms(capsys):
    import tomllib
    assert main(["example", "seed"]) == 0
    data = tomllib.loads(capsys.readouterr().out)
    assert {"planter", "gears", "picker", "parts", "check"} <= set(data)
    assert set(data["parts"]) == {"planter", "picker"}


def test_assembly_package_for_the_build(mech, tmp_path):
    from export.pipeline.assembly import write_assembly_package
    from export.formats.stl import check_stl
    names = write_assembly_package(mech, tmp_path, 15.0, frames=4)
    assert names == ["assembly.glb", "assembly.stl", "planter.gif", "picker.gif"]
    assert check_stl(tmp_path / "assembly.stl").ok
