"""linkage.duckbill_timing.plan_planting keeps its last answers (module doc): a repeated
question gets the answer the search gives, as a copy no caller can spoil."""
import pickle

import numpy as np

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
    # the search itself, not asked through the memo: the same bytes
    fresh = timing._plan_planting(*args, 135.0, None, "planter.duckbill")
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
