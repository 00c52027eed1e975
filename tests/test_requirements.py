"""A planter requirement is judged once (linkage/requirements.py): the synthesis's G column
and the report's met/missed come from the same check, so they cannot disagree."""
from dataclasses import replace

import numpy as np
import pytest

from export.report.planter import requirement_rows
from linkage.planter import DesignBatch
from linkage.planter_case import (AttitudeTarget, CoincideTarget, DepthTarget, HeightTarget,
                                  PositionTarget, SwingLimit)
from linkage.planter_config import planter_config
from linkage.planter_evaluation import evaluate_planter
from linkage.requirements import judge_requirements, requirement_checks
from linkage.synthesis import NearIdentitySampling, PlanterProblem, SortedKnots
from linkage.synthesis_config import SynthesisConfig
from linkage.synthesis_vector import batch_from_vectors
from tests.helpers import EXAMPLES
from geargen.config import load_toml


@pytest.fixture(scope="module")
def seed_cfg():
    return planter_config(load_toml(EXAMPLES / "seed.toml"))


def rich_case(c):
    """The seed case with every kind of requirement in both roles (limits some designs of a
    random population meet and some miss)."""
    p = c.positions[0]
    return replace(
        c, positions=c.positions + (PositionTarget(3, p.x, p.y - 5, "soil", "constraint", 8.0),
                                    PositionTarget(1, 65.5, -278.0, "machine", "objective", 3.0)),
        heights=c.heights + (HeightTarget(2, -250.0),),
        coincidences=(CoincideTarget((2, 4), "objective", 0.0),
                      CoincideTarget((2, 4), "constraint", 12.0)),
        attitudes=(AttitudeTarget(1, -90.0, "constraint", 5.0),
                   AttitudeTarget(2, -80.0, "objective", 4.0)),
        swing_limits=c.swing_limits + (SwingLimit((4, 2), "constraint", 47.0),
                                       SwingLimit((4, 2), "objective", 170.0)),
        depths=c.depths + (DepthTarget(95.0, "objective", 6.0),))


def synthesis_name(row: dict) -> str:
    """The name the synthesis gives a constraint row's G column (its constraint table)."""
    r = row
    if r["kind"] == "position":
        return f"position target {r['target']} within {r['limit']:g} mm"
    if r["kind"] == "height":
        return f"height target {r['target']} (y >= {r['y_min']:g} mm)"
    if r["kind"] == "coincide":
        return f"targets {r['targets'][0]} and {r['targets'][1]} coincide within {r['limit']:g} mm"
    if r["kind"] == "swing":
        return f"swing over targets {r['segment'][0]}-{r['segment'][1]} <= {r['limit']:g} deg"
    if r["kind"] == "depth":
        return f"planting depth within {r['limit']:g} mm of {r['depth']:g} mm"
    return f"attitude at target {r['target']} within {r['limit']:g} deg of -90"


def test_the_seed_designs_requirements_as_judged(seed_cfg):
    m = evaluate_planter(seed_cfg.case, DesignBatch.of(seed_cfg.design))
    judged = {(j.check.kind, j.check.role): j for j in judge_requirements(seed_cfg.case, m)}
    # the seed tip clears target 3's floor (y >= -68 mm) by 1.32 mm; it plants 98.74 mm
    # deep, 8.74 mm off the 90 mm asked, within the 10 mm tolerance (`geargen analyze` of the
    # seed prints both: "margin above y_min 1.321 mm", "error 8.741 mm, depth 98.741 mm")
    height, depth = judged["height", "constraint"], judged["depth", "constraint"]
    assert height.value == pytest.approx(1.32, abs=0.01) and height.met is True
    assert depth.value == pytest.approx(8.74, abs=0.01) and depth.met is True
    assert depth.check.limit == 10.0 and depth.within_limit is None
    # the swing objective has no limit under 180 deg: never "within" one, never "met"
    swing = judged["swing", "objective"]
    assert swing.value == pytest.approx(45.43, abs=0.02) and swing.met is swing.within_limit is None


def test_the_synthesis_and_the_report_judge_every_requirement_alike(seed_cfg):
    case = rich_case(seed_cfg.case)
    problem = PlanterProblem(case, seed_cfg.design.knots, SynthesisConfig())
    X = NearIdentitySampling(problem.n)._do(problem, 120, random_state=np.random.default_rng(5))
    X = SortedKnots(problem.n)._do(problem, X)
    out = {}
    with np.errstate(all="ignore"):
        problem._evaluate(X, out)
        m = evaluate_planter(case, batch_from_vectors(X, problem.n))
    names, G = problem.constraint_names, out["G"]
    seen = set()
    for k in range(len(X)):
        for row in requirement_rows(case, m, k):
            if row["role"] == "constraint":
                g = G[k, names.index(synthesis_name(row))]
                assert row["met"] == bool(g <= 0), (k, row)
                seen.add((row["kind"], row["met"]))
            elif row["within_limit"] is not None:
                assert row["within_limit"] == (row["value"] <= row["limit"]), (k, row)
                seen.add((row["kind"], "objective", row["within_limit"]))
    # each kind of constraint is met by some designs and missed by others (attitude at
    # target 1 is held by the near-identity sampling, so it is met by all)
    for kind in ("height", "swing", "depth"):
        assert {(kind, True), (kind, False)} <= seen, kind
    assert ("attitude", True) in seen and ("position", False) in seen
    assert {("depth", "objective", True), ("depth", "objective", False)} <= seen


def test_every_requirement_is_checked_once_in_the_reports_order(seed_cfg):
    case = rich_case(seed_cfg.case)
    kinds = [c.kind for c in requirement_checks(case)]
    assert kinds == (["position"] * 4 + ["height"] * 2 + ["coincide"] * 2 + ["attitude"] * 2
                     + ["swing"] * 3 + ["depth"] * 2)
    assert [c.index for c in requirement_checks(case) if c.kind == "swing"] == [0, 1, 2]


def test_two_objectives_on_one_target_get_two_bound_ids(seed_cfg):
    """The seed's objectives plus a second one on target 4 (the machine frame): each bound
    keeps its own verdict id (they were both planter.bound.target_4, which stops a build)."""
    from linkage.planter_bounds import bound_rows
    cfg = seed_cfg
    case = cfg.case
    four = next(r for r in case.positions if r.target == 4 and r.role == "objective")
    case = replace(case, positions=case.positions + (
        replace(four, frame="machine" if four.frame == "soil" else "soil"),))
    m = evaluate_planter(case, DesignBatch.of(cfg.design))
    ids = [r.id for r in bound_rows(case, cfg.bounds, m)]
    assert len(ids) == len(set(ids))
    assert "planter.bound.target_4" in ids and "planter.bound.target_4_2" in ids
