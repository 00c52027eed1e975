"""A user error and ``--version`` load no numeric engine (issue 28: "under 0.5 s for a user
error, lazy imports behind the validator"). Each case runs in a fresh interpreter, so what
it imported is all in its ``sys.modules``; the time itself is measured in the commit message
and docs/outputs.md, not asserted here. The last case is the control: a valid planter
config's checks evaluate the design's spline law, and numpy is then loaded."""
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from export.pipeline.examples import example_text

ROOT = Path(__file__).resolve().parent.parent
#: The outside engines and geargen's own numeric modules a user error must not wait for.
HEAVY = ("numpy", "scipy", "trimesh", "manifold3d", "ezdxf", "matplotlib", "pymoo",
         "geargen.transmission", "geargen.teeth", "geargen.mesh", "geargen.gears",
         "linkage.planter", "linkage.soil", "linkage.picker", "linkage.duckbill",
         "linkage.distributor", "export.report.build")

SCRIPT = """
import contextlib, io, json, sys
from export.cli import main
err = io.StringIO()
try:
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(sys.argv[1:])
except SystemExit as exc:
    code = exc.code
heavy = json.loads(sys.stdin.read())
print(json.dumps({"code": code, "err": err.getvalue(),
                  "loaded": [m for m in heavy if m in sys.modules]}))
"""


def _run(tmp_path, *argv) -> dict:
    res = subprocess.run([sys.executable, "-c", SCRIPT, *map(str, argv)], input=json.dumps(HEAVY),
                         capture_output=True, text=True, cwd=tmp_path, timeout=120,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def _seed(tmp_path, name: str, pattern: str, new: str) -> Path:
    text, n = re.subn(rf"^{pattern} = \S+", f"{pattern} = {new}", example_text("seed"),
                      count=1, flags=re.M)
    assert n == 1
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_version_loads_no_engine(tmp_path):
    r = _run(tmp_path, "--version")
    assert r["code"] == 0 and r["loaded"] == []


@pytest.mark.parametrize("command", [["build"], ["check"], ["analyze"], ["parts", "-o", "p"],
                                     ["synth", "-o", "s"], ["assemble", "-o", "a.glb"],
                                     ["gears", "-o", "g"]])
def test_a_bad_value_is_reported_before_any_engine_loads(tmp_path, command):
    """The seed with planter.design.L1 = -5: exit 2, the one-line message, nothing numeric
    imported (and no output written)."""
    bad = _seed(tmp_path, "bad.toml", "L1", "-5")
    argv = [command[0], bad, *command[1:]] + (["-o", "out"] if command == ["build"] else [])
    r = _run(tmp_path, *argv)
    assert r["code"] == 2
    assert r["err"] == "geargen: error: planter.design.L1 = -5: a number in (0, 10000] mm\n"
    assert r["loaded"] == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_an_unknown_table_and_a_bad_option_load_no_engine(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(example_text("seed") + "\n[chek]\nposes = 90\n", encoding="utf-8")
    r = _run(tmp_path, "build", cfg, "-o", "out")
    assert r["code"] == 2 and r["err"].startswith("geargen: error: chek = '(table)': unknown table")
    assert r["loaded"] == []
    r = _run(tmp_path, "check", cfg, "--poses", "3")        # the option before the config
    assert r["code"] == 2 and "--poses = 3" in r["err"] and r["loaded"] == []


def test_control_a_valid_planter_config_does_load_numpy(tmp_path):
    """The detection works: the seed's planter design passes its keys, and the ratio check
    phi'(chi) > 0 evaluates the spline (numpy) before the picker's bad value is reported."""
    bad = _seed(tmp_path, "bad.toml", "claws", "6.5")
    r = _run(tmp_path, "build", bad, "-o", "out")
    assert r["code"] == 2 and r["err"].startswith("geargen: error: picker.claws = 6.5")
    assert "numpy" in r["loaded"] and "geargen.transmission" in r["loaded"]
    assert "scipy" not in r["loaded"] and "manifold3d" not in r["loaded"]
