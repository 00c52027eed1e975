"""The beak-to-other-arm clearance against a dense exact reference.

The grid's minimum alone read up to 25 mm too much (the other arm sweeps past the
beak within a grid step); the refinement searches exact states near the best samples.
"""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from geargen.pitch import turn_samples
from linkage import planter as P
from geargen.planar import triangle_segment_distance
from linkage.planter import (beak_axis_angle, beak_corners, evaluate_planter, planter_pose,
                             second_branch_chi)
from linkage.planter_config import planter_config
from linkage.synthesis import (NearIdentitySampling, PlanterProblem, SortedKnots,
                               SynthesisConfig, batch_from_vectors)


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


@pytest.fixture(scope="module", params=[3, 101])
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
    d = got - ref                          # > 0: the evaluation reads too much clearance
    # Every value the evaluation reads is an exact distance at a real pair of states:
    # it never reads less than the reference (to the Newton steps' and the single-
    # precision trig's 1e-3 mm; measured -4e-5) ...
    assert d.min() > -1e-3
    # ... and within 0.05 mm above it for all but 1 % (a pass narrower than both).
    assert np.mean(d > 0.05) < 0.01
    assert d.max() < 3.0
    # Measured: -0.00004 to +0.0023 mm on both populations (+0.0034 with a halving
    # descent; seed 101 read +0.35 mm before the grid's best sample was made a
    # candidate; seeds 100 and 102 now read up to +0.010, with halving +0.048).
    assert d.max() < 0.01


def test_grid_minimum_alone_misses_the_clearance(population, monkeypatch):
    """Without the refinement the same designs read far too much clearance: the
    refinement is what the test above measures."""
    cfg, batch, got, ref = population
    monkeypatch.setattr(P, "_refined_clearance", lambda *a: np.inf)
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


@settings(max_examples=80, deadline=None)
@given(st.floats(-0.9, 0.9), st.floats(0.5, 60.0), st.floats(0.5, 60.0), st.floats(0.1, 30.0),
       st.floats(0.01, 0.2))
def test_row_estimates_find_a_v_s_corner_and_a_smooth_minimum(where, left, right, floor, step):
    """Five states step apart about a centre: a V (distance = floor + slope |s - s*|, the
    slopes unequal) has its corner found exactly when two states lie either side of the
    gap that holds it; a smooth pass (squared distance a parabola) its vertex exactly."""
    centre = np.array([[0.3]])
    s = centre[..., None] + np.arange(-2, 3)[:, None] * step            # (1, 5, 1)
    star = 0.3 + where * step                                           # inside the middle gaps
    v_row = floor + np.where(s < star, left * (star - s), right * (s - star))
    vertex, kink = P._row_estimates(v_row, centre, step)
    assert kink[0, 0] == pytest.approx(star, abs=1e-9 * step + 1e-12)
    smooth = np.sqrt(floor ** 2 + (left * (s - star)) ** 2)
    vertex, _ = P._row_estimates(smooth, centre, step)
    assert vertex[0, 0] == pytest.approx(star, abs=1e-9)
