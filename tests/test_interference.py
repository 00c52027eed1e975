"""The full-cycle interference sweep: seed clean, bad variants caught, engine exact."""
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from geargen.config import load_toml
from export.parts import geometry as g2
from export.cli import main
from export.parts.geometry import Profile, place, rigid
from export.interference.search import FAR_RELATIVE, PerPoseBound, SharedBound, distance


def profile_distance(A, B, R, tol, stop_at_zero=False):
    """The sweep's search with one bound shared by the poses."""
    return distance(A, B, R, SharedBound(tol, stop_at_zero))


def profile_distance_per_pose(A, B, R, cap=None, seed_only=False):
    """The sweep's search exact at every pose (below ``cap`` if given)."""
    return distance(A, B, R, PerPoseBound(cap, seed_only))
from export.interference.shapes import SweepShape
from export.interference.sweeper import CURVE_POSES, Sweeper
from geargen.planar import points_inside, segment_distance
from export.pipeline.assembly import assemble
from export.pipeline.check import check
from export.pipeline.mechanisms import load_mechanisms
from export.parts.assembly import planter_transforms

EXAMPLES = Path(__file__).resolve().parent.parent / "export" / "examples"
SEED = EXAMPLES / "seed.toml"


def _variant(tmp_path, name, **edits):
    text = SEED.read_text()
    for old, new in edits.items():
        assert old in text, old
        text = text.replace(old, new)
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return p


# ------------------------------------------------------------------ engine
def _brute(A: Profile, B: Profile, T: np.ndarray) -> float:
    """Exact polygon distance by all edge pairs plus inside tests."""
    ea = A.segments() @ T[:2, :2].T + T[:2, 2]
    eb = B.segments()
    d = segment_distance(ea[:, None, 0], ea[:, None, 1], eb[None, :, 0], eb[None, :, 1]).min()
    if points_inside(ea[:1, 0], B.segments())[0] or points_inside(
            (eb[:1, 0] - T[:2, 2]) @ T[:2, :2], A.segments())[0]:
        return 0.0
    return float(d)


SHAPE_A = Profile.of(g2.hull_circles([(0, 0), (60, 0)], [8, 5]) - g2.circle((0, 0), 3))
SHAPE_B = Profile.of(g2.polygon(np.array([[0, 0], [40, -10], [35, 30], [10, 12]])) -
                     g2.circle((25, 8), 4))


@settings(max_examples=60, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-80, 80), st.floats(-60, 60))
def test_profile_distance_equals_brute_force(angle, tx, ty):
    T = rigid(angle, tx, ty)
    A, B = SweepShape.of(SHAPE_A, 0.0), SweepShape.of(SHAPE_B, 0.0)
    d = profile_distance(A, B, T[None], 0.05)[0]
    assert d == pytest.approx(_brute(SHAPE_A, SHAPE_B, T), abs=1e-9)


def test_profile_distance_matches_manifold_min_gap():
    # prisms in one layer: the 3D gap is the plane gap; one layer apart: sqrt(dz^2 + d^2)
    for angle, tx, ty in [(0.3, 50.0, 30.0), (2.0, -40.0, 20.0), (-1.0, 10.0, -30.0)]:
        T = rigid(angle, tx, ty)
        d = profile_distance(SweepShape.of(SHAPE_A, 0.0), SweepShape.of(SHAPE_B, 0.0), T[None],
                             0.05)[0]
        a = place(g2.Prism(SHAPE_A, 0, 10).solid(), T)
        for z0, dz in ((2.0, 0.0), (13.0, 3.0)):
            b = g2.Prism(SHAPE_B, z0, z0 + 10).solid()
            gap = a.min_gap(b, 200.0)
            assert gap == pytest.approx(math.hypot(d, dz), abs=1e-6)


def test_per_pose_distance_is_exact_at_every_pose():
    # profile_distance shares one bound between poses (exact only near the minimum);
    # the per-pose variant must be exact everywhere, near and far, with and without a cap
    rng = np.random.default_rng(3)
    Ts = np.stack([rigid(a, x, y) for a, x, y in zip(rng.uniform(-math.pi, math.pi, 40),
                                                     rng.uniform(-150, 150, 40),
                                                     rng.uniform(-120, 120, 40))]
                  + [rigid(0.2, 5.0, 3.0), rigid(0.0, 0.0, 0.0)])      # overlapping poses
    A, B = SweepShape.of(SHAPE_A, 0.0), SweepShape.of(SHAPE_B, 0.0)
    brute = np.array([_brute(SHAPE_A, SHAPE_B, T) for T in Ts])
    assert brute.max() > 50 * max(brute.min(), 1.0) and (brute == 0).any()
    d = profile_distance_per_pose(A, B, Ts)
    np.testing.assert_allclose(d, brute, atol=1e-9)
    cap = np.full(len(Ts), 40.0)
    np.testing.assert_allclose(profile_distance_per_pose(A, B, Ts, cap=cap),
                               np.minimum(brute, 40.0), atol=1e-9)
    ub = profile_distance_per_pose(A, B, Ts, seed_only=True)
    assert (ub >= brute - 1e-9).all()
    # the shared-bound search still finds the same minimum
    assert profile_distance(A, B, Ts, 0.05).min() == pytest.approx(brute.min(), abs=1e-9)


def test_overlap_volume_from_plane_areas_equals_manifold_intersection():
    from export.interference.sweeper import overlap_volume
    pa = g2.Part("x.a", (g2.Prism(SHAPE_A, 0, 10),))
    pb = g2.Part("x.b", (g2.Prism(SHAPE_B, 4, 20),))
    T = rigid(0.4, 5.0, 2.0)
    v3, v2 = overlap_volume({"x.a": pa, "x.b": pb}, "x.a", "x.b", T, np.eye(3))
    assert v3 > 100 and v3 == pytest.approx(v2, rel=1e-6)


# ------------------------------------------------------------------ seed: clean, every pair
@pytest.fixture(scope="module")
def seed_mech():
    return load_mechanisms(load_toml(SEED))


@pytest.fixture(scope="module")
def seed_report(seed_mech):
    return check(seed_mech, curves=True)


def test_seed_checks_clean_and_lists_every_pair(seed_report, seed_mech):
    assert seed_report.clean and seed_report.exit_code == 0
    d = seed_report.as_dict()
    planter = [p for p in d["pairs"] if p["mechanism"] == "planter"]
    picker = [p for p in d["pairs"] if p["mechanism"] == "picker"]
    # 66 planter parts (14 + per beak: cam, roller, lever, two jaws, two fixing plates, four
    # stub hinge pins, pivot pin, roller axle, return spring, and the drive's rod, yoke, two
    # links and eight pins): 2145 pairs - 55 - 2 x 16 (the drive's) joined - 4 in mesh = 2054
    # (the springs joined to nothing), + 66 against the seedling
    assert len(planter) == 2120
    names = seed_mech.planter.names
    listed = {(p["a"], p["b"]) for p in planter}
    excluded = {(e["a"], e["b"]) for e in d["excluded"] if e["mechanism"] == "planter"}
    for a, b in itertools.combinations(names, 2):
        assert ((a, b) in listed) != ((a, b) in excluded), (a, b)
    # 14 picker parts (with the six joint pins) + tray: 105 pairs - 9 joined - 12 pin joints
    assert len(picker) == 84
    for p in d["pairs"]:
        assert 0 < p["min_clearance"] < 1000 and -180 <= p["angle"] <= 360
    assert d["collisions"] == []
    assert d["checks"]["planter.gear_mesh"]["ok"]


def test_seed_clearances_are_the_designed_gaps(seed_report, seed_mech):
    d = {(p["a"], p["b"]): p for p in seed_report.as_dict()["pairs"]}
    # axial gaps from [parts.planter]
    assert d[("planter.housing", "planter.sun")]["min_clearance"] == pytest.approx(1.0, abs=1e-9)
    assert d[("planter.frame", "planter.housing")]["min_clearance"] == pytest.approx(3.0, abs=1e-9)
    # the jaws sit the return spring's room (its 7.26 mm body + 0.5 each end, up to 8.3; more
    # than arm_gap 3) in front of the cam (8) + 1 + lever (5) stack on the housing
    assert d[("planter.housing", "planter.jaw_right1")]["min_clearance"] == pytest.approx(22.3, abs=1e-9)
    # in-plane: the other arm passes beak 1's right jaw at 12.6 mm (two branches: same number)
    a = d[("planter.arm2", "planter.jaw_right1")]
    b = d[("planter.arm1", "planter.jaw_right2")]
    assert a["min_clearance"] == pytest.approx(12.585, abs=0.01)
    assert b["min_clearance"] == pytest.approx(a["min_clearance"], abs=1e-6)
    assert (a["angle"] - b["angle"]) % 360 == pytest.approx(180.0, abs=0.05)
    # the full solids agree (manifold3d min_gap at the worst angle)
    assert a["min_gap_3d"] == pytest.approx(a["min_clearance"], abs=2 * 0.02 + 1e-6)
    assert d[("planter.jaw_right1", "planter.seedling")]["min_clearance"] > 20
    assert d[("planter.jaw_left1", "planter.seedling")]["min_clearance"] > 20
    # the opening jaws of one beak never touch each other (the 0.5 mm slit when closed)
    assert d[("planter.jaw_left1", "planter.jaw_right1")]["min_clearance"] == pytest.approx(0.5, abs=1e-6)
    # every in-plane clearance re-measured on the full solids agrees
    verified = [p for p in d.values() if "min_gap_3d" in p]
    assert len(verified) >= 20
    for p in verified:
        assert abs(p["min_gap_3d"] - p["min_clearance"]) <= 2 * 0.02 + 1e-6, p
    # the claw tips stop tray_depth - insertion = 40 - 30 mm above the picked cell's floor
    # (seed 001 Fig. 3: the needles enter the substrate about 30 mm); the tray's cells follow
    # the 30 mm pot of [seedling] (10 mm claw finger: about 10 mm a side), and on the way in
    # the claws come nearer a cell wall than that: 8.69 mm (regression figure of the sweep)
    cfg = seed_mech.check
    assert cfg.tray_depth - cfg.insertion == pytest.approx(10.0)
    assert d[("picker.claws", "picker.tray")]["min_clearance"] == pytest.approx(8.69, abs=0.05)


def test_clearance_curves_are_the_true_clearance_at_every_angle(seed_report, seed_mech):
    # SweepResult.curves are plotted as clearance against angle: every angle must
    # match manifold3d min_gap on the posed solids, not only the angle of the minimum
    tol = 2 * seed_mech.check.sweep_tolerance + 1e-6
    by_pair = {(p.a, p.b): p for r in seed_report.results for p in r.pairs}
    checked = 0
    for r in seed_report.results:
        # curves are drawn at a subset of the sweep's poses, at most CURVE_POSES
        assert r.curves and r.angles.shape == (min(r.poses, CURVE_POSES),)
        for pair, c in r.curves.items():
            assert c.shape == r.angles.shape
            # never below the pair's verdict minimum (refinement only lowers that); pairs far
            # apart are only resolved to FAR_RELATIVE in the verdict sweep
            mn = by_pair[pair].min_clearance
            slack = FAR_RELATIVE * mn if by_pair[pair].approximate else 1e-9
            assert c.min() >= mn - slack
        pair = min(r.curves, key=lambda p: -np.ptp(r.curves[p]))      # the widest-ranging curve
        c = r.curves[pair]
        kmin, kmax = int(np.argmin(c)), int(np.argmax(c))
        K = len(c)
        picks = {kmin, kmax, (kmin + K // 4) % K, (kmin + K // 2) % K, (kmin + 3 * K // 4) % K,
                 (kmin + 3) % K}
        for k in sorted(picks):
            solids = {n: s for n, s, _ in assemble(seed_mech, float(r.angles[k]),
                                                   with_check_objects=True)}
            gap = solids[pair[0]].min_gap(solids[pair[1]], float(c[k]) + 1.0)
            assert c[k] == pytest.approx(gap, abs=tol), (r.mechanism, pair, float(r.angles[k]))
            checked += 1
        if r.mechanism == "planter":
            # the tightest planter pairs are the jaws of one beak: 0.5 mm slit when closed,
            # opening and closing over the cycle
            assert pair in (("planter.jaw_left1", "planter.jaw_right1"),
                            ("planter.jaw_left2", "planter.jaw_right2")) and np.ptp(c) > 0.5
    assert checked >= 6


def test_coarse_poses_already_bracket_the_refined_minimum(seed_mech):
    from export.interference.sweeper import sweep
    from dataclasses import replace
    k = ("planter.arm2", "planter.jaw_right1")
    pm = seed_mech.planter

    def clearance(ck):
        # the pair alone, as the planter's check sweeps it (a pair's sweep does not depend on
        # the others: 12.584996301875996 and 12.584756724437726 mm either way on the seed)
        res = sweep(pm.kind, list(pm.parts), pm.transforms, [k], [], pm.cycle(ck.poses), check=ck,
                    angle_name=pm.angle_label, verify_3d=False, refine_below=ck.refine_below)
        return {(p.a, p.b): p.min_clearance for p in res.pairs}[k]
    coarse = clearance(replace(seed_mech.check, refine=False))
    fine = clearance(seed_mech.check)
    assert coarse - fine < 0.05                            # 0.5 deg poses already close


# ------------------------------------------------------------------ bad variants
def test_beak_reaching_back_into_the_housing_is_caught(tmp_path, capsys):
    # the beak's back face 21 mm above the housing's back (the arm at 46.3: 25.3 mm back)
    cfg = _variant(tmp_path, "bad", **{"beak_z_offset = 0.0": "beak_z_offset = -25.3",
                                       "gear_mesh = true": "gear_mesh = false"})
    # 2 deg poses: the same 33 colliding pairs, this range to 0.004 deg (110.797 to -173.828,
    # refined) and the same 1045.4 mm^3 as 720 poses (about 5 s less CPU)
    rc = main(["check", str(cfg), "--json", "--mechanism", "planter", "--poses", "180"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 1 and out["clean"] is False
    hits = {(c["a"], c["b"]): c for c in out["collisions"]}
    c = hits[("planter.housing", "planter.jaw_right1")]
    (r,) = c["ranges"]
    # beak 1 passes through the housing while it is high in its path (wraps through 180 deg)
    assert r["start"] == pytest.approx(110.6, abs=0.5) and r["end"] == pytest.approx(-173.8, abs=0.5)
    assert c["overlap_volume"] > 1000
    c2 = hits[("planter.housing", "planter.jaw_right2")]
    assert (c2["ranges"][0]["start"] - r["start"]) % 360 == pytest.approx(180, abs=0.1)
    # the build's failed row names the pairs with their ranges and overlaps (issue 28)
    from export.pipeline.check import NAMED_COLLISIONS, interference_text
    text = interference_text(out)
    assert text.startswith("interference: ") and text.count(" collide from ") == \
        min(len(out["collisions"]), NAMED_COLLISIONS)
    first = out["collisions"][0]
    assert (f"{first['a']} / {first['b']} collide from {first['ranges'][0]['start']:.1f} to "
            f"{first['ranges'][0]['end']:.1f} deg, overlap up to {first['overlap_volume']:.1f} "
            "mm^3") in text
    if len(out["collisions"]) > NAMED_COLLISIONS:
        assert text.endswith(f"{len(out['collisions']) - NAMED_COLLISIONS} more colliding pairs")


def _arm_beak(mech):
    parts = list(mech.planter.parts)
    sw = Sweeper(parts, lambda a: planter_transforms(mech.planter, a),
                 [("planter.arm2", "planter.jaw_right1")], sweep_tolerance=0.02)
    best, curves, _ = sw.run(-180 + 0.5 * np.arange(720), refine=True)
    return best[("planter.arm2", "planter.jaw_right1")][0]


def test_half_millimetre_gap_is_not_flagged_and_overlap_is(tmp_path, capsys):
    base = load_mechanisms(load_toml(SEED))
    w0, c0 = base.planter.dims.arm_w, _arm_beak(base)
    # widen the arms until the other beak passes at 0.5 mm (polygon arcs: two steps)
    w = w0 + 2 * (c0 - 0.5)
    for _ in range(2):
        cfg = load_toml(SEED)
        cfg["parts"]["planter"]["arm_width"] = w
        w += 2 * (_arm_beak(load_mechanisms(cfg)) - 0.5)
    text = SEED.read_text().replace("# arm_width = 31.0", f"arm_width = {w:.6f}").replace(
        "gear_mesh = true", "gear_mesh = false")
    ok = tmp_path / "gap05.toml"
    ok.write_text(text)
    # 2 deg poses, refined: 0.5005 mm at 160.94 deg (720 poses: 0.5000 at 160.93), and the
    # wider arm's overlap 159.21 to 163.59 deg either way (about 5 s less CPU)
    rc = main(["check", str(ok), "--json", "--mechanism", "planter", "--poses", "180"])
    out = json.loads(capsys.readouterr().out)
    pair = next(p for p in out["pairs"] if (p["a"], p["b"]) == ("planter.arm2", "planter.jaw_right1"))
    assert rc == 0 and out["clean"]
    assert pair["min_clearance"] == pytest.approx(0.5, abs=0.01)
    assert {"a": "planter.arm2", "b": "planter.jaw_right1", "min_clearance": pair["min_clearance"],
            "mechanism": "planter"} in out["tight"] or pair["min_clearance"] >= 1.0
    # 1 mm wider on each side: the arm now sweeps through the other beak
    bad = tmp_path / "gap-05.toml"
    bad.write_text(text.replace(f"arm_width = {w:.6f}", f"arm_width = {w + 2.0:.6f}"))
    rc = main(["check", str(bad), "--json", "--mechanism", "planter", "--poses", "180"])
    out = json.loads(capsys.readouterr().out)
    hits = {(c["a"], c["b"]) for c in out["collisions"]}
    assert rc == 1 and ("planter.arm2", "planter.jaw_right1") in hits
    r = next(c for c in out["collisions"] if (c["a"], c["b"]) == ("planter.arm2", "planter.jaw_right1"))
    assert r["ranges"][0]["start"] < pair["angle"] < r["ranges"][0]["end"]


def test_seedling_too_wide_is_hit_by_the_next_beak(tmp_path, capsys):
    cfg = _variant(tmp_path, "seedling", **{"# seedling_diameter = 20.0 #": "seedling_diameter = 150.0 #",
                                            "gear_mesh = true": "gear_mesh = false"})
    # 2 deg poses: the same 12 colliding pairs and ranges as 720 poses (the 150 mm stem is
    # in the next beak over tens of degrees; 12.5 against 15.9 s CPU)
    rc = main(["check", str(cfg), "--json", "--mechanism", "planter", "--poses", "180"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 1
    hits = [(c["a"], c["b"]) for c in out["collisions"]]
    assert ("planter.jaw_left1", "planter.seedling") in hits
    assert all(b == "planter.seedling" for _, b in hits)          # nothing else changed


def test_tray_cells_narrower_than_the_claws_are_caught(tmp_path, capsys):
    """A cell narrower than the claws is narrower than the pot they grip: the one-pot rule
    (SPEC 1c) refuses it before any sweep, naming both keys."""
    cfg = _variant(tmp_path, "tray", **{"# tray_cell = 30.0 ": "tray_cell = 9.0 "})
    rc = main(["check", str(cfg), "--json", "--mechanism", "picker"])
    err = capsys.readouterr().err
    assert rc == 2 and "check.tray_cell = 9" in err and "seedling.top_diameter" in err


def test_bad_input_exits_2(tmp_path, capsys):
    cfg = _variant(tmp_path, "typo", **{"# tray_cell = 30.0 ": "tray_cel = 30.0 "})
    assert main(["check", str(cfg)]) == 2
    assert "check.tray_cel" in capsys.readouterr().err
    assert main(["check", str(tmp_path / "missing.toml")]) == 2


@settings(max_examples=40, deadline=None)
@given(st.integers(8, 400), st.floats(0.001, 0.5), st.floats(0.0, 0.3))
def test_simplified_outline_stays_within_tolerance(n, tol, wobble):
    from export.interference.shapes import simplify_ring
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 30 + 5 * np.sin(7 * t) * wobble
    ring = np.column_stack([r * np.cos(t), r * np.sin(t)])
    s = simplify_ring(ring, tol)
    assert len(s) >= 3
    # every original vertex is within tol of the simplified polygon's boundary
    e = np.stack([s, np.roll(s, -1, axis=0)], axis=1)
    from geargen.planar import point_segment_distance
    d = point_segment_distance(ring[:, None, :], e[None, :, 0], e[None, :, 1]).min(axis=1)
    assert d.max() <= tol + 1e-9


@pytest.mark.slow
def test_twice_the_poses_finds_the_same_minima(seed_mech):
    from export.interference.checks import check_planter
    a = {(p.a, p.b): p for p in check_planter(seed_mech.planter, seed_mech.check,
                                              verify_3d=False, gear_mesh=False).pairs}
    b = {(p.a, p.b): p for p in check_planter(seed_mech.planter, seed_mech.check, poses=1440,
                                              verify_3d=False, gear_mesh=False).pairs}
    for k, p in a.items():
        if p.min_clearance < seed_mech.check.refine_below:
            assert b[k].min_clearance == pytest.approx(p.min_clearance, abs=2e-3), k


def test_planter_model_branch_clearance_agrees_with_the_part_sweep(seed_report, seed_mech):
    # The synthesis's constraint (beak wedge to the other arm's centreline) and the
    # part sweep (beak solid to the arm solid) differ by the arm's half width.
    from linkage.planter import DesignBatch
    from linkage.planter_evaluation import evaluate_planter
    model = seed_mech.planter
    from linkage.planter_config import planter_config
    cfg = planter_config(load_toml(SEED))
    m = evaluate_planter(cfg.case, DesignBatch.of(cfg.design), with_hole=False)
    sweep = min(p.min_clearance for r in seed_report.results for p in r.pairs
                if {p.a, p.b} in ({"planter.arm2", "planter.jaw_right1"},
                                  {"planter.arm2", "planter.jaw_left1"}))
    half_width = model.dims.arm_w / 2.0
    # the model's solid wedge holds the closed jaws (whose flanges stop at the hinges and
    # leave the slit), and the opening jaws pass the other arm while it is far: the
    # synthesis's constraint is conservative here, by about 1 mm
    assert m.branch_clearance[0] - half_width <= sweep + 0.3
    assert sweep - (m.branch_clearance[0] - half_width) < 1.5
