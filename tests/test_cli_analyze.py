"""`geargen analyze` and `geargen example`: output contract and user errors."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from export.cli import main

ROOT = Path(__file__).resolve().parent.parent


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_analyze_json_contract(capsys, planter_example_path):
    from tests.helpers import SEED_CODE, SEED_MISSED
    code, out, err = run(capsys, "analyze", str(planter_example_path), "--json")
    assert code == SEED_CODE, err
    s = json.loads(out)
    missed = [c["id"] for c in s["planting"]["checks"] if not c["passed"]]
    assert tuple(missed) == SEED_MISSED and s["duckbill"]["ok"]          # nothing else fails
    assert all(r["met"] is not False for r in s["requirements"])
    assert s["A0"] == pytest.approx([12.725, 15.429], abs=0.02)
    assert len(s["tips"]) == 4 and s["tips"][0] == pytest.approx([65.5, -278.0], abs=1e-6)
    assert s["deviations"][2] is None
    assert s["deviations"][1] == pytest.approx(5.425, abs=0.02)
    assert s["deviation_sum"] == pytest.approx(21.50, abs=0.02)
    assert s["swing_deg"] == pytest.approx(45.43, abs=0.02)
    assert s["convexity"]["sun"] == pytest.approx(0.715, abs=0.02)
    assert set(s["rho_min"]) == {"sun", "idler"} and s["rho_min"]["sun"] > 0
    assert s["hole_width"] > 45.0
    assert s["height"] == pytest.approx(230.2, abs=0.5)


def test_analyze_plot_is_a_png_and_repeatable(capsys, planter_example_path, tmp_path):
    png = tmp_path / "p.png"
    from tests.helpers import SEED_CODE
    assert run(capsys, "analyze", str(planter_example_path), "--plot", str(png))[0] == SEED_CODE
    first = png.read_bytes()
    assert first[:8] == b"\x89PNG\r\n\x1a\n"
    assert run(capsys, "analyze", str(planter_example_path), "--plot", str(png))[0] == SEED_CODE
    assert png.read_bytes() == first
    assert [p.name for p in tmp_path.iterdir()] == ["p.png"]  # no temporary left behind


def test_example_prints_valid_config(capsys, tmp_path):
    code, out, _ = run(capsys, "example", "planter")
    assert code == 0
    from tests.helpers import SEED_CODE
    assert run(capsys, "analyze", write(tmp_path, out))[0] == SEED_CODE


EXAMPLE = (ROOT / "export" / "examples" / "planter.toml").read_text()

BAD = {
    "unknown key": (EXAMPLE.replace("L2 = 200.93", "L2 = 200.93\nL3 = 5"), "planter.design.L3"),
    "knots out of order": (EXAMPLE.replace("phi = [46.07, 155.61, 266.22]",
                                           "phi = [46.07, 266.22, 155.61]"), "planter.design.phi"),
    "ratio not positive": (EXAMPLE.replace("chi = [52.35, 145.63, 249.71]",
                                           "chi = [52.35, 60.0, 249.71]"), "planter.design.phi"),
    "negative length": (EXAMPLE.replace("L1 = 114.0", "L1 = -114.0"), "planter.design.L1"),
    "malformed toml": (EXAMPLE.replace("[planter.design]", "[planter.design"), "c.toml"),
    "wrong type": (EXAMPLE.replace("L1 = 114.0", 'L1 = "114"'), "planter.design.L1"),
    "knot count mismatch": (EXAMPLE.replace("chi = [52.35, 145.63, 249.71]",
                                            "chi = [52.35, 145.63]"), "planter.design.chi"),
    "target out of range": (EXAMPLE.replace("target = 4", "target = 7"),
                            "planter.requirements[2].target"),
    "unknown kind": (EXAMPLE.replace('kind = "height"', 'kind = "hieght"'),
                     "planter.requirements[1].kind"),
    "missing design": ("[planter]\nS0 = 180.0\n", "planter.design"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_config_one_line_error_exit_2(capsys, tmp_path, case):
    text, key = BAD[case]
    code, out, err = run(capsys, "analyze", write(tmp_path, text))
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("geargen: error: ") and key in lines[0]
    assert "Traceback" not in err


def test_missing_file_is_a_user_error(capsys, tmp_path):
    code, _, err = run(capsys, "analyze", str(tmp_path / "nope.toml"))
    assert code == 2 and "nope.toml" in err and len(err.strip().splitlines()) == 1


def test_console_script_exit_code_through_a_real_process(tmp_path):
    bad = write(tmp_path, EXAMPLE.replace("L1 = 114.0", "L1 = 0"))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", "export.cli", "analyze", bad],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "geargen: error: planter.design.L1 = 0: a number in (0, 10000] mm"


def _seed_at(tmp_path, S0: float) -> str:
    text = (ROOT / "export" / "examples" / "seed.toml").read_text()
    assert "S0 = 180.0 " in text
    return write(tmp_path, text.replace("S0 = 180.0 ", f"S0 = {S0} ", 1), "s0.toml")


def test_analyze_the_seed_at_300_mm_spacing_misses_its_bounds(tmp_path, capsys):
    """Issue 28: the seed design at S0 = 600 (300 mm spacing) lands 117 mm from target 4
    and cuts a 184 mm hole: exit 1, the deviation and hole rows named with figure and bound
    (half the beak width, 22.5 mm; twice the beak width, 90 mm); the seed itself passes."""
    code, out, _ = run(capsys, "analyze", _seed_at(tmp_path, 600.0))
    assert code == 1
    assert "bound       MISSED   target 4 deviation 117.4 mm > bound 22.5 mm (half the beak width)" in out
    assert "bound       MISSED   hole width 183.8 mm > bound 90 mm (2 x beak width 45 mm)" in out
    assert "bound       pass     in-soil swing within 60 deg" in out
    code, out, _ = run(capsys, "analyze", str(ROOT / "export" / "examples" / "seed.toml"), "--json")
    from tests.helpers import SEED_CODE             # the seed: its planting rows alone missed
    assert code == SEED_CODE
    bounds = json.loads(out)["bounds"]
    assert [b["ok"] for b in bounds] == [True] * 4
    assert bounds[1]["value"] == pytest.approx(16.072, abs=1e-3) and bounds[1]["limit"] == 22.5


def test_planter_bounds_are_inputs_with_ranges(tmp_path, capsys):
    """[planter.bounds] sets the bounds (a hole of 4.1 beak widths passes a bound of 5) and
    is validated like every key."""
    text = (ROOT / "export" / "examples" / "seed.toml").read_text().replace("S0 = 180.0 ", "S0 = 600.0 ", 1)
    text = text.replace("[planter.design]", "[planter.bounds]\ndeviation = 120.0\nhole_width = 5.0\n\n"
                        "[planter.design]", 1)
    code, out, _ = run(capsys, "analyze", write(tmp_path, text), "--json")
    assert all(b["ok"] for b in json.loads(out)["bounds"])     # (its planting rows may fail)
    bad = text.replace("hole_width = 5.0", "hole_width = -1.0")
    code, _, err = run(capsys, "analyze", write(tmp_path, bad, "bad.toml"))
    assert code == 2 and "planter.bounds.hole_width" in err


def test_a_missed_constraint_is_named_by_what_failed():
    """Issue 28: 'NOT CLEAN: depth 62.1 mm < required 80 - 5 mm', not the sentence it missed."""
    from export.pipeline.planter import constraint_verdicts
    from export.report.planter import missed_text
    depth = {"kind": "depth", "role": "constraint", "depth": 80.0, "depth_mm": 62.1, "value": 17.9,
             "limit": 5.0, "unit": "mm", "met": False}
    assert missed_text(depth) == "depth 62.1 mm < required 80 - 5 mm"
    assert missed_text({**depth, "depth_mm": 91.0}) == "depth 91.0 mm > required 80 + 5 mm"
    pos = {"kind": "position", "role": "constraint", "target": 2, "value": 7.34, "limit": 5.0,
           "unit": "mm", "met": False}
    assert missed_text(pos) == "target 2 error 7.3 mm > limit 5 mm"
    v, = constraint_verdicts({"requirements": [depth, {**pos, "met": True}]}, ())
    assert v.id == "planter.constraints" and (v.figure, v.limit) == (1.0, 0.0)
    assert not v.passed and v.failure == "depth 62.1 mm < required 80 - 5 mm"
