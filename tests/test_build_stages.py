"""Build stages hand typed results to each other and to the report (issue 11)."""
from __future__ import annotations

import copy
import json

import pytest

from export.config import build_config
from export.pipeline.context import BuildContext
from export.pipeline.examples import example_text
from export.pipeline.planter import stage_planter
from export.report.build import planter_section
from geargen.config import parse_toml


@pytest.fixture(scope="module")
def synthesised(tmp_path_factory):
    cfg = parse_toml(example_text("planter") + "\n[planter.synthesis]\npop = 100\ngens = 40\n")
    before = copy.deepcopy(cfg)
    folder = tmp_path_factory.mktemp("build")
    ctx = BuildContext(config=cfg, folder=folder, synth=True, settings=build_config(cfg))
    return before, ctx, stage_planter(ctx)


def test_synthesis_hands_over_the_chosen_design_and_leaves_the_input_alone(synthesised):
    before, ctx, result = synthesised
    assert ctx.config == before                              # the input is never changed
    assert ctx.chosen is None                    # the record hands it over (the runner adopts it)
    chosen = result.chosen["planter"]["design"]
    assert chosen != before["planter"]["design"]
    # the analysis is of the chosen design, read back from the file the stage wrote
    analysis = json.loads((ctx.folder / "planter" / "analysis.json").read_text(encoding="utf-8"))
    assert analysis == result.sections["planter"]
    for key in ("L1", "L2", "psi_a", "psi_b"):
        assert analysis["design"][key] == pytest.approx(chosen[key], rel=1e-12)
        assert getattr(result.design, key) == pytest.approx(chosen[key], rel=1e-12)
    assert result.sections["synthesis"]["chosen"]["design"] == chosen


def test_no_wall_time_enters_a_stage_result(synthesised):
    _, _, result = synthesised
    text = json.dumps(result.sections)
    assert "seconds" not in text
    assert result.sections["synthesis"]["generations"] <= 40


def test_the_report_renders_synthesis_then_planter_from_the_result(synthesised):
    _, _, result = synthesised
    md = planter_section(result)
    assert md.startswith("## Synthesis\n\n")
    assert md.index("## Synthesis") < md.index("## Planter")
    assert f"L1 = {result.design.L1:.3f} mm" in md
    ids = [v.id for v in result.verdicts]
    assert ids[0] == "planter.constraints" and result.sections["synthesis"]["feasible"]
    assert [v.text for v in result.verdicts[1:]] == \
        [f"planter bound: {b['check']}" for b in result.sections["planter"]["bounds"]]
    assert len(result.verdicts) == 1 + len(result.sections["planter"]["bounds"])
    assert all(v.passed for v in result.verdicts)


@pytest.mark.parametrize("name, why", [
    ("roller-cam Hertz stress 1159 MPa <= steel 42CrMo4 QT sigma_Hlim 770 MPa",
     "roller-cam Hertz stress 1159 MPa > steel 42CrMo4 QT sigma_Hlim 770 MPa"),
    ("duckbill clear opening 31.29 mm >= pot 30 + clearance 3 mm",
     "duckbill clear opening 31.29 mm < pot 30 + clearance 3 mm"),
    ("cam pitch curve convex radius of curvature 7.10 mm > roller 6 + margin 3 mm (no undercut)",
     "cam pitch curve convex radius of curvature 7.10 mm <= roller 6 + margin 3 mm (no undercut)"),
    ("duckbill tip gap 0.4 mm = 0 at the receiving point (target 3)",
     "duckbill tip gap 0.4 mm != 0 at the receiving point (target 3)"),
    # a comparison inside brackets is not the row's: nothing to negate
    ("picker claw at rest at both dead points (|v_G| < 1e-9 mm/s)",
     "not met: picker claw at rest at both dead points (|v_G| < 1e-9 mm/s)"),
    # two comparisons: which one failed is not known from the name
    ("spring stress 1238 MPa <= S_y 1701 MPa, fatigue safety 1.07 >= 1.2",
     "not met: spring stress 1238 MPa <= S_y 1701 MPa, fatigue safety 1.07 >= 1.2"),
    ("gears mesh without overlap through a turn", "not met: gears mesh without overlap through a turn"),
    ("50 STL one body; MISSED: picker/pin_A.stl", "50 STL one body; MISSED: picker/pin_A.stl")])
def test_a_failed_row_without_details_reads_as_a_failure(name, why):
    """Issue 28: a failed check is not named by the condition it should have met."""
    from export.pipeline.context import failed_checks
    from geargen.verdict import Verdict
    assert failed_checks([Verdict("a", False, name), Verdict("b", True, "other")]) == \
        [{"id": "a", "check": name, "why": why}]
    assert failed_checks([Verdict("a", False, name, why="given")]) == \
        [{"id": "a", "check": name, "why": "given"}]
