"""The sweeps' broad phase: the same results as a search of every layer at every pose, and
as a brute force over every pair of edges at every pose (on the sweep outlines).

Random assemblies: parts of one to three prisms (random star-shaped profiles, some with a
hole, random z ranges), each turning about its own pivot at its own rate while its pivot
moves on a circle, every pair swept.  Tolerances: the search and the brute force use the
same outlines and the same vertex-edge formula, so a minimum at or below ``far`` agrees to
1e-9 mm; above ``far`` the sweep resolves the minimum to FAR_RELATIVE (5 %).  The broad
phase changes nothing at all: bit for bit against ``cull=False``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from export.interference.search import FAR_RELATIVE, pose_lower_bounds, relative
from export.interference.sweeper import Sweeper, sweep
from export.parts import geometry as g2
from export.parts.config import CheckConfig
from export.parts.geometry import Part, Prism, Profile, rigid
from geargen.planar import points_inside, segment_distance

POSES = 48
#: Random assemblies in the default suite; the rest of the 50 run with the slow tests.
QUICK = 6


def designs(n: int):
    return [seed if seed < QUICK else pytest.param(seed, marks=pytest.mark.slow)
            for seed in range(n)]
FAR = 25.0
SEARCH = 80.0
TOL = 0.05


def _star(rng, r0):
    n = int(rng.integers(5, 11))
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    rad = r0 * rng.uniform(0.5, 1.0, n)
    return np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])


def _part(rng, name):
    prisms = []
    for _ in range(int(rng.integers(1, 4))):
        r0 = rng.uniform(5, 25)
        sec = g2.polygon(_star(rng, r0) + rng.uniform(-10, 10, 2))
        if rng.random() < 0.3:
            sec = sec - g2.circle(tuple(rng.uniform(-1, 1, 2)), 0.2 * r0)
        z0 = float(rng.choice([0.0, 0.0, 5.0, 10.0, 12.0]))
        prisms.append(Prism(Profile.of(sec), z0, z0 + float(rng.uniform(2, 8))))
    return Part(name, tuple(prisms), plate=False)


def random_assembly(seed: int):
    """(parts, pose function, pairs) of one random assembly."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 6))
    parts = [_part(rng, f"p{k}") for k in range(n)]
    motion = [(rng.uniform(-60, 60, 2), rng.uniform(0, 30), int(rng.integers(-2, 3)),
               rng.uniform(0, 2 * math.pi), int(rng.integers(-1, 2))) for _ in parts]

    def poses(angles_deg):
        th = np.radians(np.asarray(angles_deg, float))
        out = {}
        for p, (c, orbit, spin, phase, turn) in zip(parts, motion):
            ox = c[0] + orbit * np.cos(turn * th + phase)
            oy = c[1] + orbit * np.sin(turn * th + phase)
            out[p.name] = rigid(spin * th + phase, ox, oy)
        return out
    pairs = [(a.name, b.name) for k, a in enumerate(parts) for b in parts[k + 1:]]
    return parts, poses, pairs


def plane_brute(A, B, R):
    """(K,) distances of the sweep outlines of A (moved by R (K, 3, 3) into B's frame) and
    B: every edge pair (0 where edges cross) and every vertex inside the other region."""
    rot, shift = np.swapaxes(R[:, :2, :2], -1, -2), R[:, None, :2, 2]
    ea0, ea1 = A.edges[:, 0] @ rot + shift, A.edges[:, 1] @ rot + shift
    eb = B.edges
    d = segment_distance(ea0[:, :, None], ea1[:, :, None], eb[None, None, :, 0],
                         eb[None, None, :, 1]).min(axis=(1, 2))
    for k in range(R.shape[0]):
        back = (eb[:, 0] - R[k, :2, 2]) @ R[k, :2, :2]
        if points_inside(ea0[k], eb).any() or points_inside(back, A.edges).any():
            d[k] = 0.0
    return d


def brute_curves(sw: Sweeper, T: dict) -> dict:
    """{pair: (K,) 3D clearance capped at search_length}, every layer at every pose."""
    out = {}
    for a, b in sw.pairs:
        R = relative(T[a], T[b])
        c = np.full(R.shape[0], sw.search)
        for task in sw.tasks[(a, b)]:
            A, B = sw.shapes[task.ia][task.pa], sw.shapes[task.ib][task.pb]
            d = plane_brute(A, B, R)
            c = np.minimum(c, np.hypot(task.dz, d))
        out[(a, b)] = c
    return out


def _sweeper(parts, poses, pairs, cull=True):
    return Sweeper(parts, poses, pairs, sweep_tolerance=0.0, contact_tolerance=TOL,
                   search_length=SEARCH, far=FAR, cull=cull)


@pytest.mark.parametrize("seed", designs(50))
def test_random_assembly_minima_equal_the_brute_force(seed):
    parts, poses, pairs = random_assembly(seed)
    angles = 360.0 * np.arange(POSES) / POSES
    sw = _sweeper(parts, poses, pairs)
    best, coarse, T = sw.run(angles, refine=False)
    ref = brute_curves(sw, T)
    for pair in pairs:
        mn, ang, _ = best[pair]
        b = ref[pair]
        k = int(np.flatnonzero(angles == ang)[0])
        if b.min() <= FAR:                            # exact: value and pose
            assert mn == pytest.approx(b.min(), abs=1e-9), pair
            assert b[k] == pytest.approx(b.min(), abs=1e-9), pair
        else:                                         # resolved to FAR_RELATIVE, capped
            assert b.min() - 1e-9 <= mn <= min(b.min() / (1 - FAR_RELATIVE), SEARCH) + 1e-9, pair
        # contacts (the verdict): exact at every pose
        sure = np.abs(b - TOL) > 1e-9
        np.testing.assert_array_equal((coarse[pair] <= TOL)[sure], (b <= TOL)[sure])


@pytest.mark.parametrize("seed", designs(50))
def test_random_assembly_broad_phase_changes_nothing(seed):
    parts, poses, pairs = random_assembly(seed)
    check = CheckConfig(poses=POSES, sweep_tolerance=0.0, contact_tolerance=TOL,
                        search_length=SEARCH, refine_below=FAR)
    angles = 360.0 * np.arange(POSES) / POSES
    runs = [sweep("x", parts, poses, pairs, [], angles, check=check, verify_3d=False,
                  refine_below=FAR, curves=True, cull=cull) for cull in (False, True)]
    assert [p.as_dict() for p in runs[0].pairs] == [p.as_dict() for p in runs[1].pairs]
    assert [(p.min_clearance, p.angle) for p in runs[0].pairs] == \
        [(p.min_clearance, p.angle) for p in runs[1].pairs]              # bit for bit
    assert list(runs[0].curves) == list(runs[1].curves)
    for k in runs[0].curves:
        np.testing.assert_array_equal(runs[0].curves[k], runs[1].curves[k])


@pytest.mark.parametrize("seed", designs(20))
def test_a_culled_pose_is_never_closer_than_its_bound(seed):
    """The broad phase's pose bound is below the true plane distance at every pose, so a
    pose (or layer, or pair) it settles can never come within the distance it was settled at."""
    parts, poses, pairs = random_assembly(seed)
    angles = 360.0 * np.arange(POSES) / POSES
    sw = _sweeper(parts, poses, pairs)
    T = poses(angles)
    for a, b in pairs:
        R = relative(T[a], T[b])
        for task in sw.tasks[(a, b)]:
            A, B = sw.shapes[task.ia][task.pa], sw.shapes[task.ib][task.pb]
            lb = pose_lower_bounds(A, B, R)
            d = plane_brute(A, B, R)
            assert (lb <= d).all()
            assert sw._layer_bound(A, B, R, task.dz) <= np.hypot(task.dz, d).min()


@pytest.mark.slow
def test_the_seed_picker_sweep_is_the_same_with_and_without_the_broad_phase(seed_picker_runs):
    a, b = seed_picker_runs
    assert [p.as_dict() for p in a.pairs] == [p.as_dict() for p in b.pairs]
    assert b.stats["culled_layers"] > 0
    for k in a.curves:
        np.testing.assert_array_equal(a.curves[k], b.curves[k])


@pytest.fixture(scope="module")
def seed_picker_runs():
    from export.build import default_config
    from export.interference.checks import split_pairs
    from export.parts.picker import tray_part
    from export.pipeline.mechanisms import load_mechanisms
    mech = load_mechanisms(default_config())
    m, check = mech.picker, mech.check
    parts = list(m.parts) + [tray_part(m, check)]
    pairs, excluded = split_pairs([p.name for p in parts], m.joins)
    return [sweep("picker", parts, m.transforms, pairs, excluded, m.cycle(check.poses), check=check,
                  verify_3d=False, refine_below=check.refine_below, curves=True, cull=cull)
            for cull in (False, True)]


@pytest.mark.slow
def test_the_seed_planter_sweep_is_the_same_with_and_without_the_broad_phase():
    from export.build import default_config
    from export.interference.checks import planter_pairs
    from export.parts.planter import seedling_part
    from export.pipeline.mechanisms import load_mechanisms
    mech = load_mechanisms(default_config())
    m, check = mech.planter, mech.check
    parts = list(m.parts) + [seedling_part(m, check)]
    pairs, excluded = planter_pairs(m, check)
    a, b = [sweep("planter", parts, m.transforms, pairs, excluded, m.cycle(check.poses),
                  check=check, verify_3d=False, refine_below=check.refine_below, curves=True,
                  cull=cull) for cull in (False, True)]
    assert [p.as_dict() for p in a.pairs] == [p.as_dict() for p in b.pairs]
    for k in a.curves:
        np.testing.assert_array_equal(a.curves[k], b.curves[k])
