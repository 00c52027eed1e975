"""The synthesis's release surrogate (linkage/release_surrogate.py) against the exact check
(linkage/release_check.py: the planting process of linkage/process.py on the planned
duckbill opening), and the synthesis's use of both."""
from __future__ import annotations

import math

import numpy as np
import pytest

from geargen.config import load_toml
from linkage.planter import DesignBatch
from linkage.planter_evaluation import evaluate_planter
from linkage.planter_config import planter_config
from linkage.release_check import check_release
from linkage.release_surrogate import (SENSE_COLUMNS, SIGNS, plan_release, planned_timing,
                                       sampled_release, violations)
from linkage.synthesis import NearIdentitySampling, PlanterProblem, SortedKnots
from linkage.synthesis_config import SynthesisConfig
from linkage.synthesis_vector import batch_from_vectors
from tests.helpers import EXAMPLES

#: Tolerances from bench/release.py's 2400 designs of a real run (docs/benchmarks.md): the
#: surrogate's release is the exact one's to the grid's refinement, its clearance
#: within the stated band where the exact check finds the jaws clear of the pot.
DEPTH_TOL = 0.05
CLEARANCE_TOL = 0.5


@pytest.fixture(scope="module")
def cfg():
    return planter_config(load_toml(EXAMPLES / "planter.toml"))


@pytest.fixture(scope="module")
def plan(cfg):
    return plan_release(cfg.duckbill, cfg.case, cfg.seedling)


def _sampled(cfg, plan, designs):
    m = evaluate_planter(cfg.case, designs, with_hole=False, with_path=False, with_radius=False)
    return sampled_release(plan, cfg.case, designs, *m.grid)


def test_plan_is_within_the_cam_limits_and_releases_the_pot(cfg, plan):
    # the pot falls when the opening below its rest height passes its top + clearance
    from linkage.process import release_opening
    need = cfg.seedling.top_diameter + cfg.duckbill.pot_clearance
    assert float(release_opening(plan.jaws, plan.rest_height, np.array([plan.release_angle]),
                                 cfg.duckbill.jaw_slit)[0]) \
        == pytest.approx(need, abs=1e-9)
    assert plan.release_angle < plan.jaw_open <= math.radians(cfg.duckbill.max_jaw_angle)
    assert 0.0 < plan.release_fraction < 1.0


def test_seed_design_surrogate_against_the_exact_check(cfg, plan):
    """Both senses of the printed design: the same release, depth and clearance."""
    designs = DesignBatch.of(cfg.design)
    s = _sampled(cfg, plan, designs)
    for e, sense in enumerate(SENSE_COLUMNS):
        c = check_release(plan, cfg.case, cfg.design, sense, float(s.chi[0, e]))
        assert c.error is None
        p = c.process
        # the process model finds the release where the plan put it
        assert math.radians(p.release_chi) == pytest.approx(s.chi[0, e], abs=2e-4)
        assert p.depth == pytest.approx(s.depth[0, e], abs=DEPTH_TOL)
        assert p.release_above_bottom == pytest.approx(s.above_bottom[0, e], abs=DEPTH_TOL)
        assert p.released_pot_clearance == pytest.approx(s.clearance[0, e], abs=CLEARANCE_TOL)
    # the printed design's lowest point (98.74 mm deep, issue 22) comes 35 deg of chi before
    # target 1: turning ccw it is passed before the planting point, so the pot leaves at
    # target 1 (80 mm deep, 18.74 mm above the bottom); turning cw it comes after it and
    # the pot leaves there.  The beak is tilted at the bottom: the jaws reach into the pot.
    assert s.chi[0, 0] == -1e-4 and s.depth[0, 0] == pytest.approx(80.0, abs=0.05)
    assert s.depth[0, 0] > 80.0
    assert s.above_bottom[0, 0] == pytest.approx(18.74, abs=0.01)
    assert s.chi[0, 1] == pytest.approx(math.radians(-35.3), abs=0.01)
    assert s.depth[0, 1] == pytest.approx(98.74, abs=0.01) and s.clearance[0, 1] < 0.0


def _population(cfg, plan, size, seed):
    problem = PlanterProblem(cfg.case, 3, SynthesisConfig(), plan)
    return SortedKnots(3)._do(problem, NearIdentitySampling(3)._do(
        problem, size, random_state=np.random.default_rng(seed)))


def test_surrogate_of_a_design_does_not_depend_on_its_batch(cfg, plan):
    X = _population(cfg, plan, 64, 3)
    with np.errstate(all="ignore"):
        whole = _sampled(cfg, plan, batch_from_vectors(X, 3))
        for k in (0, 17, 63):
            one = _sampled(cfg, plan, batch_from_vectors(X[k:k + 1], 3))
            for name in ("chi", "depth", "above_bottom", "clearance"):
                np.testing.assert_array_equal(getattr(one, name)[0], getattr(whole, name)[k])


def test_the_kept_sense_violates_least(cfg, plan):
    X = _population(cfg, plan, 200, 5)
    with np.errstate(all="ignore"):
        s = _sampled(cfg, plan, batch_from_vectors(X, 3))
        v = violations(plan, s.depth, s.above_bottom, s.clearance)
    ok = np.isfinite(v).all(axis=1)
    kept = np.take_along_axis(v, s.best[:, None], axis=1)[:, 0]
    assert np.all(kept[ok] <= v[ok].min(axis=1))
    assert set(s.best[ok]) == {0, 1}              # both senses are kept by some designs


def test_planned_timing_releases_at_the_planned_instant(cfg, plan):
    """The opening's start and full opening, back in cam angle, are the plan's."""
    s = _sampled(cfg, plan, DesignBatch.of(cfg.design))
    law = cfg.design.law()
    for e, (sense, sign) in enumerate(zip(SENSE_COLUMNS, SIGNS)):
        start, full = planned_timing(plan, cfg.design, sense, float(s.chi[0, e]))
        g = law.beta(np.radians([sign * start, sign * full, 0.0]))
        beta_r = float(law.beta(np.array([s.chi[0, e]]))[0])
        assert sign * (g[1] - g[0]) == pytest.approx(plan.rise, abs=1e-9)
        assert sign * (beta_r - g[0]) == pytest.approx(plan.to_release, abs=1e-9)
