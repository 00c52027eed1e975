"""The beak-to-other-arm clearance against a dense exact reference.

The grid's minimum alone read up to 25 mm too much (the other arm sweeps past the
beak within a grid step); the refinement searches exact states near the best samples.
"""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from geargen.pitch import turn_samples
from geargen.planar import triangle_segment_distance
from geargen.transmission import second_branch_chi
from linkage import planter_clearance as C
from linkage.planter import beak_axis_angle, beak_corners, planter_pose
from linkage.planter_evaluation import evaluate_planter
from linkage.planter_config import planter_config
from tests.helpers import in_wedge_frame
from linkage.synthesis import NearIdentitySampling, PlanterProblem, SortedKnots
from linkage.synthesis_config import SynthesisConfig
from linkage.synthesis_vector import batch_from_vectors


def clearance_at(case, batch, law, chi):
    """Exact wedge-to-other-arm distances at idler states chi (N, M): branch 2 solved by
    law.inverse (60 safeguarded Newton steps)."""
    p1 = planter_pose(batch, case.planting_point, chi, law)
    p2 = planter_pose(batch, case.planting_point, second_branch_chi(law, chi), law)
    axis = beak_axis_angle(batch, case.beak, p2.arm_angle)
    mount = p2.tip - case.beak.length * np.stack([np.cos(axis), np.sin(axis)], -1)
    return triangle_segment_distance(beak_corners(batch, case.beak, p1), p2.planet, mount)


def dense_clearance(case, batch, samples):
    """Every sample exact, then 64 times denser within a sample and a half of the best:
    on the steepest passes the samples alone read a few hundredths of a mm too much."""
    law = batch.law()
    d = clearance_at(case, batch, law, np.broadcast_to(turn_samples(samples),
                                                       (batch.size, samples)))
    best = turn_samples(samples)[np.argmin(d, axis=-1)]
    local = best[:, None] + np.linspace(-1.5, 1.5, 193) * (2 * np.pi / samples)
    return np.minimum(d.min(axis=-1), clearance_at(case, batch, law, local).min(axis=-1))


# one seed in the default suite, the other three in the slow tier (each is 600 designs
# against a 5760-sample exact reference: half a minute of a worker)
@pytest.fixture(scope="module", params=[3, pytest.param(100, marks=pytest.mark.slow),
                                        pytest.param(101, marks=pytest.mark.slow),
                                        pytest.param(102, marks=pytest.mark.slow)])
def population(request):
    from geargen.config import load_toml
    from pathlib import Path
    cfg = planter_config(load_toml(Path(__file__).resolve().parent.parent / "export" /
                                   "examples" / "planter.toml"))
    n = cfg.design.knots
    problem = PlanterProblem(cfg.case, n, SynthesisConfig())
    rng = np.random.default_rng(request.param)
    X = SortedKnots(n)._do(problem, NearIdentitySampling(n)._do(problem, 600,
                                                                random_state=rng))
    with np.errstate(all="ignore"):
        m = evaluate_planter(cfg.case, batch_from_vectors(X, n), with_hole=False)
    X = X[(m.min_ratio > 0.05) & np.isfinite(m.branch_clearance)]
    batch = batch_from_vectors(X, n)
    with np.errstate(all="ignore"):
        got = evaluate_planter(cfg.case, batch, with_hole=False).branch_clearance
    return cfg, batch, got, dense_clearance(cfg.case, batch, 5760)


def test_refined_clearance_matches_a_dense_exact_reference(population):
    cfg, batch, got, ref = population
    assert batch.size > 250
    # most random designs collide (clearance 0); the claims below rest on those that do not
    assert np.sum(ref > 0.0) >= 70                       # measured: 79 to 94 per seed
    d = got - ref                          # > 0: the evaluation reads too much clearance
    # Every value the evaluation reads is an exact distance at a real pair of states:
    # it never reads less than the reference (to the Newton steps' and the single-
    # precision trig's 1e-3 mm; measured -7e-5) ...
    assert d.min() > -1e-3
    # ... and at most 0.02 mm more, twice the worst measured on these four seeds: up to
    # +0.0023, +0.0103, +0.0012, +0.0064 mm (the reference is itself an upper bound).
    assert d.max() < 0.02


def test_grid_minimum_alone_misses_the_clearance(population, monkeypatch):
    """Without the refinement the same designs read far too much clearance: the
    refinement is what the test above measures."""
    cfg, batch, got, ref = population
    monkeypatch.setattr(C, "_refined_clearance", lambda *a: np.inf)
    with np.errstate(all="ignore"):
        grid_only = evaluate_planter(cfg.case, batch, with_hole=False).branch_clearance
    assert np.all(got <= grid_only)
    assert np.mean(grid_only - ref > 0.05) > 0.1 and (grid_only - ref).max() > 5.0


def test_example_design_clearance_to_the_dense_reference(planter_example):
    from linkage.planter import DesignBatch
    cfg = planter_config(planter_example)
    batch = DesignBatch.of(cfg.design)
    m = evaluate_planter(cfg.case, batch, with_hole=False)
    assert m.branch_clearance[0] == pytest.approx(dense_clearance(cfg.case, batch, 5760)[0],
                                                  abs=0.01)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.floats(0.01, 0.2))
def test_row_estimates_find_a_v_s_corner_and_a_smooth_minimum(seed, step):
    """Rows of five states step apart about their centres, for a batch of (3, 2)
    candidates: a V (distance = floor + slope |s - s*|, the slopes unequal) has its
    corner found exactly when two states lie either side of the gap that holds it; a
    smooth pass (squared distance a parabola) its vertex exactly."""
    rng = np.random.default_rng(seed)
    shape = (3, 2)
    centre = rng.uniform(-1.0, 1.0, shape)
    star = centre + rng.uniform(-0.9, 0.9, shape) * step                # in the middle gaps
    left, right, floor = (rng.uniform(lo, hi, shape) for lo, hi in ((0.5, 60), (0.5, 60),
                                                                     (0.1, 30)))
    s = centre[:, None, :] + np.arange(-2, 3)[None, :, None] * step     # (3, 5, 2)
    lw, rw, fl, st_ = (v[:, None, :] for v in (left, right, floor, star))
    v_row = fl + np.where(s < st_, lw * (st_ - s), rw * (s - st_))
    _, kink = C._row_estimates(v_row, centre, step)
    assert np.allclose(kink, star, rtol=0, atol=1e-9 * step + 1e-12)
    smooth = np.sqrt(fl ** 2 + (lw * (s - st_)) ** 2)
    vertex, _ = C._row_estimates(smooth, centre, step)
    assert np.allclose(vertex, star, rtol=0, atol=1e-9)


def test_arm_frame_puts_the_other_arm_where_the_world_frame_does(planter_example):
    """The wedge-frame ends of the other arm (rotations cancelled) against the same
    points placed in the carrier frame and taken into the wedge's frame directly."""
    from linkage.planter import DesignBatch, beak_axis_angle
    from linkage.planter_case import PlanterDesign
    cfg = planter_config(planter_example)
    rng = np.random.default_rng(9)
    designs = DesignBatch.of(*(PlanterDesign(L1=rng.uniform(80, 160), L2=rng.uniform(150, 260),
                                             psi_a=-50.0, psi_b=-95.0, phi=(50, 160, 270),
                                             chi=(55, 150, 250)) for _ in range(4)))
    kappa = rng.uniform(-7, 7, (4, 1))
    frame = C._ArmFrame.of(designs, cfg.case.beak, kappa)
    rho1, rho2 = rng.uniform(-20, 20, (2, 4, 6))
    ends = frame.ends(rho1, rho1 - rho2)
    L1, L2, ell = designs.L1[:, None], designs.L2[:, None], cfg.case.beak.length
    turn = beak_axis_angle(designs, cfg.case.beak, np.zeros((4, 1)))
    tip = (L1 + L2 * np.cos(rho1), L2 * np.sin(rho1))
    axis = (np.cos(rho1 + turn), np.sin(rho1 + turn))
    mount = (L2 - ell * np.cos(turn), -ell * np.sin(turn))              # from the planet
    b = (-L1 - (np.cos(rho2) * mount[0] - np.sin(rho2) * mount[1]),     # a - R(rho2) m
         -(np.sin(rho2) * mount[0] + np.cos(rho2) * mount[1]))
    want = in_wedge_frame(*tip, *axis, -L1 + 0 * rho1, 0 * rho1) + \
        in_wedge_frame(*tip, *axis, *b)
    # single-precision cos and sin of the two angles: 1e-4 mm on these arms
    assert np.abs(np.array(ends) - np.array(want)).max() < 2e-4
