"""The synthesis plans the release: the knee among the designs that pass the exact check,
exit 1 naming what the least-missing design misses when none does, chosen.toml carrying
the kept carrier sense and the planned opening."""
from __future__ import annotations

import numpy as np
import pytest

from export.pipeline.synth import chosen_config, release_failure
from geargen.config import load_toml
from export.report.synthesis import unmet_lines
from linkage import synthesis
from linkage.planter_config import planter_config
from geargen.verdict import Verdict
from linkage.release_check import ReleaseCheck
from linkage.release_surrogate import SENSE_COLUMNS, plan_release
from linkage.synthesis import run_synthesis
from linkage.synthesis_config import SynthesisConfig
from tests.helpers import EXAMPLES


#: A short run that reaches feasible designs (with the drive constraint a 40 x 25 run does
#: not: measured feasible at 100 x 30 for seed 1, not at 40 x 60 or 60 x 40).
SMALL_RUN = SynthesisConfig(pop=100, gens=30, seed=1)


def _check(clearance: float, sense: str = "ccw") -> ReleaseCheck:
    ok = clearance >= 1.0
    c = Verdict("planting.released_pot_clearance", ok,
                f"open jaws clear the released pot by {clearance:.2f} mm (>= 1 mm)",
                clearance, 1.0, "mm")
    return ReleaseCheck(sense, (-20.0, 10.0), None, (c,), ())


@pytest.fixture(scope="module")
def example():
    return load_toml(EXAMPLES / "planter.toml")


@pytest.fixture(scope="module")
def small_run(example):
    """A short run with the release planned and the exact check replaced: design k of
    the front passes exactly when k is odd (the choice is the synthesis's, not the model's)."""
    cfg = planter_config(example)
    plan = plan_release(cfg.duckbill, cfg.case, cfg.seedling)
    real = synthesis.exact_release_checks
    synthesis.exact_release_checks = lambda problem, X, **_: tuple(
        _check(2.0 if k % 2 else 0.5 - 0.01 * k, SENSE_COLUMNS[k % 2]) for k in range(len(X)))
    try:
        yield cfg, run_synthesis(cfg.case, cfg.design.knots, SMALL_RUN,
                                 release=plan)
    finally:
        synthesis.exact_release_checks = real


def test_the_knee_is_chosen_among_the_designs_that_pass(small_run):
    _, r = small_run
    assert r.feasible and len(r.X) > 2
    passed = r.release_passed
    np.testing.assert_array_equal(passed, np.arange(len(r.X)) % 2 == 1)
    assert passed[r.chosen]


def test_chosen_config_carries_sense_and_planned_opening(small_run, example):
    _, r = small_run
    out = chosen_config(example, r)
    check = r.release_checks[r.chosen]
    assert out["planter"]["carrier_sense"] == check.sense == "cw"
    duck = out["planter"]["duckbill"]
    assert (duck["open_start"], duck["fully_open"]) == (-20.0, 10.0)
    assert duck["jaw_angle"] == pytest.approx(np.degrees(r.problem.release.jaw_open))
    planter_config(out)                                  # a config geargen reads back


def test_chosen_design_without_a_release_keeps_the_config_s_duckbill(small_run, example):
    """An infeasible front chooses its least violating design, which may have no release to
    plan while another design passes: chosen.toml names the design and keeps the input's
    duckbill (it raised, and a sweep recorded such a case as failed)."""
    import dataclasses
    _, r = small_run
    checks = list(r.release_checks)
    checks[r.chosen] = ReleaseCheck("cw", None, None, (), (), "no instant within half a turn")
    other = (r.chosen + 1) % len(checks)
    checks[other] = _check(2.0)
    bad = dataclasses.replace(r, release_checks=tuple(checks))
    assert bad.release_passed.any() and not bad.release_passed[bad.chosen]
    out = chosen_config(example, bad)
    assert out["planter"]["design"] == chosen_config(example, r)["planter"]["design"]
    assert out["planter"].get("duckbill") == example["planter"].get("duckbill")
    assert out["planter"].get("carrier_sense") == example["planter"].get("carrier_sense")


def test_no_design_passing_is_exit_1_naming_the_requirement_and_the_miss(planter_example):
    cfg = planter_config(planter_example)
    plan = plan_release(cfg.duckbill, cfg.case, cfg.seedling)
    real = synthesis.exact_release_checks
    synthesis.exact_release_checks = lambda problem, X, **_: tuple(
        _check(0.25 if k == 1 else 0.1) for k in range(len(X)))
    try:
        r = run_synthesis(cfg.case, cfg.design.knots, SMALL_RUN,
                          release=plan)
    finally:
        synthesis.exact_release_checks = real
    assert r.feasible and not r.planned
    line = release_failure(r)
    # the design that misses least: clearance 0.25 mm, missed by 0.75
    assert "open jaws clear the released pot by 0.25 mm" in line and "missed by 0.75" in line
    from export.pipeline.synth import summary
    s = summary(r)
    assert s["release"]["passed"] == 0
    lines = unmet_lines(s)
    assert len(lines) == 1 and "missed by 0.75" in lines[0]


@pytest.mark.slow
def test_a_real_run_plans_a_release_that_passes(example):
    """A short real run: the exact check agrees with the surrogate on the front, and the
    chosen design, built from chosen.toml's planned opening, plants as planned."""
    from linkage.process import planting_process
    from linkage.duckbill import design_duckbill
    cfg = planter_config(example)
    plan = plan_release(cfg.duckbill, cfg.case, cfg.seedling)
    r = run_synthesis(cfg.case, cfg.design.knots, SynthesisConfig(pop=100, gens=60), release=plan)
    assert r.planned
    chosen = planter_config(chosen_config(example, r))
    d = design_duckbill(chosen.duckbill, chosen.design, chosen.case, seedling=chosen.seedling)
    p = planting_process(chosen.design, chosen.case, d, chosen.seedling)
    c = r.release_checks[r.chosen]
    assert p.released_pot_clearance == pytest.approx(c.process.released_pot_clearance, abs=1e-6)
    assert p.depth == pytest.approx(c.process.depth, abs=1e-6) and p.sense == c.sense


def test_a_clearance_no_design_can_give_is_exit_1_naming_it(tmp_path, capsys):
    """5 mm from the released pot: the open jaws pass it with about 2.8 mm at best."""
    from export.cli import main
    cfg = tmp_path / "c.toml"
    cfg.write_text((EXAMPLES / "seed.toml").read_text().replace(
        "clearance = 1.0                   # {range}; open jaws", "clearance = 5.0  # open jaws"))
    code = main(["synth", str(cfg), "-o", str(tmp_path / "out"), "--pop", "40", "--gens", "10",
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" not in err
    assert "requirement not met: open jaws clear the released pot by 5 mm (sampled) " \
           "(smallest violation found:" in err


def test_the_drive_column_is_each_design_s_own_drive(example):
    """The synthesis's drive constraint (one call over the population) against the drive the
    exact check designs for each design alone (linkage.duckbill.duckbill_drive): the same
    smallest transmission angle to 1e-4 deg (sampled coarser: measured 2e-6 on 2000 random
    beaks), 0 where it cannot be built; on 60 random
    designs over the whole psi_b range, where both kinds occur."""
    from geargen.errors import ConfigError
    from linkage.duckbill import duckbill_drive
    from linkage.duckbill_cam import follower_pivot
    from linkage.duckbill_drive import drive_report
    from linkage.release_surrogate import drive_transmission
    from linkage.synthesis_vector import batch_from_vectors, design_from_vector
    cfg = planter_config(example)
    plan = plan_release(cfg.duckbill, cfg.case, cfg.seedling)
    d = cfg.design
    rng = np.random.default_rng(22)
    X = np.tile([d.L1, d.L2, d.psi_a, d.psi_b, *d.phi, *d.chi], (60, 1))
    X[:, 1] = rng.uniform(180.0, 240.0, 60)
    X[:, 3] = rng.uniform(-180.0, 180.0, 60)
    got = drive_transmission(plan, cfg.case, batch_from_vectors(X, 3))
    spec = plan.spec
    pivot, alpha_c = follower_pivot(spec)
    kinds = set()
    for x, g in zip(X, got):
        try:
            drv = duckbill_drive(spec, design_from_vector(x, 3), cfg.case, plan.jaws, pivot,
                                 alpha_c, plan.jaw_open)
            want = min(drive_report(drv).values())
        except ConfigError:
            want = 0.0
        assert g == pytest.approx(want, abs=1e-4)
        kinds.add(want >= spec.drive.transmission_limit)
    assert kinds == {True, False}
