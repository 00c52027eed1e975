"""`geargen build` of seed variants that fail (or refuse) one verdict: each builds the stages
that verdict needs (tests.helpers.fast_config: no sweeps, and placeholder gears where no gear
row is read) and reads it from stdout, summary.json and report.md."""
import json
import re

import pytest

from export.cli import main
from tests.helpers import fast_config


def test_too_slow_picker_fails_the_build_with_the_shortfall(tmp_path, capsys):
    cfg = fast_config(tmp_path, handover=False, gears=False, forward_speed=180.0)
    out = tmp_path / "slow"
    assert main(["build", str(cfg), "-o", str(out), "--quiet", "--no-animation"]) == 1
    line = capsys.readouterr().out.strip()
    assert len(line.splitlines()) == 1
    why = ("picker delivers 90.00 plants/min per row < planter plants 120.00 "
           "(-0% buffer, at least 120.00): empty beaks; the crank needs 20.00 r/min")
    assert "NOT CLEAN: " in line and why in line
    s = json.loads((out / "summary.json").read_text())
    assert s["machine"]["speed_chain_ok"] is False and s["machine"]["shortfall_per_min"] == 30.0
    # besides the seed design's own planting rows (tests.helpers.SEED_MISSED)
    failed = [f["why"] for f in s["failed"]]
    from tests.helpers import SEED_MISSED
    assert why in failed and len(failed) == 1 + len(SEED_MISSED)
    assert "**FAIL**: picker delivers 90.00" in (out / "report.md").read_text()


@pytest.mark.slow          # the default suite builds an over-supply below (S0 = 600: 90 into 27)
def test_over_supplying_picker_fails_the_build_naming_both_rates(tmp_path, capsys):
    """Issue 28: a picker delivering 126 plants/min (6 claws x 21 r/min) into a planter
    planting 50 (75 mm/s at S0 = 180 mm) is not clean: exit 1, both rates named (the speed
    chain's own test: tests/test_machine_speed.py)."""
    cfg = fast_config(tmp_path, handover=False, gears=False, forward_speed=75.0)
    cfg.write_text(re.sub(r"^speed_rpm = 15.0", "speed_rpm = 21.0", cfg.read_text(), flags=re.M))
    out = tmp_path / "over"
    assert main(["build", str(cfg), "-o", str(out), "--quiet", "--no-animation"]) == 1
    line = capsys.readouterr().out.strip()
    assert "picker delivers 126.00 plants/min per row > planter plants 50.00" in line
    s = json.loads((out / "summary.json").read_text())
    assert s["machine"]["excess_per_min"] == pytest.approx(76.0, rel=1e-9)


def test_gear_of_a_material_not_rated_for_gears_is_refused(tmp_path, capsys):
    cfg = fast_config(tmp_path)
    text, n = re.subn(r'^idler = "steel 18CrNiMo7-6 case hardened"', 'idler = "steel S235"',
                      cfg.read_text(), flags=re.M)
    assert n == 1
    cfg.write_text(text)
    out = tmp_path / "o"
    assert main(["build", str(cfg), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "parts.planter.materials.idler" in err
    assert "rated for gears" in err and '"POM-C"' in err
    assert not out.exists()


def test_drop_point_the_picker_cannot_use_is_one_line_exit_2(tmp_path, capsys):
    cfg = fast_config(tmp_path, gears=False, drop_height=60.0)
    out = tmp_path / "o"
    assert main(["build", str(cfg), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "machine.drop_height = 60" in err and "short by" in err
    assert not out.exists()


@pytest.mark.slow
def test_pom_gears_on_a_firm_soil_miss_their_strength_exit_1(tmp_path, capsys):
    cfg = fast_config(tmp_path, handover=False)
    text = cfg.read_text()
    text = text.replace('preset = "tilled sandy loam"', 'preset = "firm loam"')
    text = re.sub(r'^(sun|idler|planet) = "steel 18CrNiMo7-6 case hardened"', r'\1 = "POM-C"', text,
                  flags=re.M)
    cfg.write_text(text)
    out = tmp_path / "pom"
    assert main(["build", str(cfg), "-o", str(out), "--quiet"]) == 1
    line = capsys.readouterr().out.strip()
    assert len(line.splitlines()) == 1
    s = json.loads((out / "summary.json").read_text())
    idler = {g["name"]: g for g in s["strength"]}["idler"]
    assert idler["material"] == "POM-C" and idler["ok"] is False
    assert s["soil"]["model"]["name"] == "firm loam"
    report = (out / "report.md").read_text()
    row = re.search(r"^\| gear idler \(POM-C\): strength MISSED at tooth (\d+): S_F ([0-9.]+) .*\| \*\*FAIL\*\* \|$",
                    report, flags=re.M)
    assert row, report[:3000]
    assert int(row.group(1)) == idler["weakest_tooth"]
    assert float(row.group(2)) < 1.5
    assert "life" in row.group(0) and "face width of" in row.group(0)


def test_seed_at_300_mm_spacing_is_not_clean_naming_deviation_and_hole(tmp_path, capsys,
                                                                       seed_package):
    """Issue 28: S0 = 600 on the seed design built clean before; now exit 1 with the
    deviation and hole rows named with their figures and bounds, on stdout, in report.md
    and in summary.json's ``failed`` (the picker's 90 plants/min into 27 fails too)."""
    cfg = fast_config(tmp_path, handover=False, gears=False)
    cfg.write_text(cfg.read_text().replace("S0 = 180.0 ", "S0 = 600.0 ", 1))
    out = tmp_path / "s600"
    assert main(["build", str(cfg), "-o", str(out), "--quiet", "--no-animation"]) == 1
    line = capsys.readouterr().out
    for why in ("target 4 deviation 117.4 mm > bound 22.5 mm (half the beak width)",
                "hole width 183.8 mm > bound 90 mm (2 x beak width 45 mm)",
                "picker delivers 90.00 plants/min per row > planter plants 27.00"):
        assert why in line
        assert why in (out / "report.md").read_text()
    s = json.loads((out / "summary.json").read_text())
    failed = {f["check"]: f["why"] for f in s["failed"]}
    assert failed["planter bound: hole width within 2 x the beak width"].startswith("hole width 183.8 mm")
    assert failed["planter bound: target 4 within 22.5 mm of its soil-frame point"].startswith(
        "target 4 deviation 117.4 mm")
    passed = {v["text"]: v["passed"] for v in s["verdicts"]}
    assert s["clean"] is False and all(not passed[k] for k in failed)
    ids = {f["id"] for f in s["failed"]}
    assert {"planter.bound.hole_width", "planter.bound.target_4", "speed_chain"} <= ids
    # issue 26: a verdict is found by its id, whatever the figures: the same ids, in the same
    # order, as the seed package's (this build leaves out the gear, strength, hand-over and
    # sweep rows: placeholder gears, no distributor, no sweeps)
    seed = json.loads((seed_package[0] / "summary.json").read_text())["verdicts"]
    ids, seed_ids = [v["id"] for v in s["verdicts"]], [v["id"] for v in seed]
    assert len(set(ids)) == len(ids) and len(set(seed_ids)) == len(seed_ids)
    assert ids == [i for i in seed_ids if i in set(ids)]
    assert set(seed_ids) - set(ids) == {"gears.mesh", "gears.undercut", "gears.backlash",
                                        "interference",
                                        "distributor.phase_locked", "distributor.phase_budget",
                                        *(f"distributor.pot_{k}" for k in range(1, 7)),
                                        "strength.sun", "strength.planet", "strength.idler"}
    by_id = {v["id"]: v for v in seed}
    moved = {v["id"] for v in s["verdicts"] if v["figure"] != by_id[v["id"]]["figure"]}
    assert {"planter.bound.target_4", "planter.bound.hole_width", "planting.depth"} <= moved
    assert by_id["speed_chain"]["limit"] == [90.0, 90.0]       # the planter's rate moved
    assert [v["limit"] for v in s["verdicts"] if v["id"] == "speed_chain"] == [[27.0, 27.0]]
    for v in s["verdicts"]:                    # the record's fields, numbers as numbers
        assert set(v) == {"id", "passed", "figure", "limit", "unit", "text"}
        assert v["figure"] is None or isinstance(v["figure"], float), v
