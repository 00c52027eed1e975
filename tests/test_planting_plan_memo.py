"""linkage.duckbill_timing.plan_planting keeps its last answers (module doc): a repeated
question gets the answer the search gives, as a copy no caller can spoil."""
import pickle
from dataclasses import replace

import numpy as np
import pytest

import linkage.duckbill_timing as timing
from geargen.config import load_toml
from linkage.planter_config import planter_config
from tests.helpers import EXAMPLES


def test_a_repeated_question_gets_the_search_s_answer_as_a_fresh_copy(monkeypatch):
    cfg = planter_config(load_toml(EXAMPLES / "seed.toml"))
    args = (cfg.duckbill, cfg.design, cfg.case, cfg.seedling)
    timing._plans.clear()
    first = timing.plan_planting(*args, forward_speed=135.0)
    assert len(timing._plans) == 1
    # the search itself, not asked through the memo, and exhaustive (every candidate's
    # clearance estimated, none passed over by the bound): the same bytes
    monkeypatch.setattr(timing, "_BOUND", False)
    fresh = timing._plan_planting(*args, 135.0, None, "planter.duckbill")
    monkeypatch.setattr(timing, "_BOUND", True)
    assert pickle.dumps(first) == pickle.dumps(fresh)
    keep = pickle.dumps(first)
    # a caller that changes its answer in place changes no later one
    first[0].jaw[:] = np.nan
    again = timing.plan_planting(*args, forward_speed=135.0)
    assert again is not first and again[0].jaw is not first[0].jaw
    assert pickle.dumps(again) == keep and len(timing._plans) == 1
    # another question is another entry (-0.0 is not 0.0 as a key: pickled bytes)
    assert pickle.dumps(0.0) != pickle.dumps(-0.0)
    timing.plan_planting(*args)                                    # forward_speed None
    assert len(timing._plans) == 2
    oldest = next(iter(timing._plans))
    # PLANS_KEPT answers at most, the oldest go first (a stand-in search: these are the
    # memo's own bookkeeping, not the search's figures)
    asked = []
    monkeypatch.setattr(timing, "_plan_planting", lambda *a: asked.append(a[4]) or ("asked",))
    for v in range(timing.PLANS_KEPT - 1):
        timing.plan_planting(*args, forward_speed=float(v))
    assert len(timing._plans) == timing.PLANS_KEPT and oldest not in timing._plans
    timing.plan_planting(*args, forward_speed=0.0)                 # kept: not searched again
    timing.plan_planting(*args, forward_speed=-0.0)                # a new question
    assert [str(v) for v in asked] == [str(float(v)) for v in range(timing.PLANS_KEPT - 1)] + ["-0.0"]
    assert len(timing._plans) == timing.PLANS_KEPT
    timing._plans.clear()


@pytest.mark.slow
@pytest.mark.parametrize("sense, forward_speed, edit", [
    (1, 135.0, {}), (None, None, {}), (None, 135.0, {"jaw_angle": 14.0, "search": ("open_start", "fully_open")}),
    (-1, 90.0, {"base_radius": 36.0}), (1, 135.0, {"lever_length": 30.0})])
def test_the_bounded_search_gives_the_exhaustive_answer(monkeypatch, sense, forward_speed, edit):
    """The search passes over candidates whose cheap margins (and clearance at the release)
    already rank them behind EXACT_BEST scored ones: the answer is the exhaustive search's,
    byte for byte, in either sense, with or without a travel speed, and on other duckbills."""
    cfg = planter_config(load_toml(EXAMPLES / "seed.toml"))
    spec = replace(cfg.duckbill, **edit)
    args = (spec, cfg.design, cfg.case, cfg.seedling, forward_speed, sense, "planter.duckbill")
    bounded = timing._plan_planting(*args)
    monkeypatch.setattr(timing, "_BOUND", False)
    assert pickle.dumps(timing._plan_planting(*args)) == pickle.dumps(bounded)


@pytest.mark.parametrize("lost", [(108, 111), (12, 13), (200, 216)])
def test_an_undefined_clearance_estimate_ranks_last_and_the_bound_stays_exact(monkeypatch, lost):
    """A nan estimate of the released pot's clearance (a drive out of its range, say) counts
    as the worst margin, in the ceiling and in the score alike: python's min passes over a
    nan that is not first, so such a candidate used to score above its ceiling, and the
    bounded search sent other candidates to the exact check than the exhaustive one (review
    of the change: nan after the release at grid indices 108-111 of the seed gave (0, 28) /
    19 deg bounded against (25, 60) / 12.5 deg exhaustive). Here the estimate after the
    release is made nan wherever the pot lands at grid indices ``lost``."""
    real = timing.released_clearances

    def losing(grid, spec, jaws, case, seedling, delta, k, first, end):
        out = real(grid, spec, jaws, case, seedling, delta, k, first, end)
        after = np.asarray(first) > np.asarray(k)            # the rest, not the release pose
        return np.where(after & (k >= lost[0]) & (k <= lost[1]), np.nan, out)
    monkeypatch.setattr(timing, "released_clearances", losing)
    cfg = planter_config(load_toml(EXAMPLES / "seed.toml"))
    args = (cfg.duckbill, cfg.design, cfg.case, cfg.seedling, 135.0, None, "planter.duckbill")
    bounded = timing._plan_planting(*args)
    monkeypatch.setattr(timing, "_BOUND", False)
    assert pickle.dumps(timing._plan_planting(*args)) == pickle.dumps(bounded)
