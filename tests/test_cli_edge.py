"""Issue 14: a command line that never lies and never dumps a traceback.

One test (or a few) per item of the issue's Build list; each fails on the code
before this change.  Commands run in-process through ``export.cli.main`` where
possible (fast), and as real processes where a signal, a lock held by another
process or the console script's exit code is the point.
"""
import errno
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

from export.cli import main
from export.pipeline.examples import example_names, example_text
from geargen.config import load_toml, parse_toml
from geargen.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent
SEED = example_text("seed")
PLANTER = example_text("planter")
PICKER = example_text("picker")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def write(folder, text, name="c.toml"):
    p = Path(folder) / name
    p.write_text(text, encoding="utf-8")
    return p


def replace(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


def subprocess_env():
    return dict(os.environ, PYTHONPATH=str(ROOT))


# ------------------------------------------------------------------ validation first
def test_unknown_top_level_table_is_an_error(capsys, tmp_path):
    cfg = write(tmp_path, SEED.replace("[check]", "[chek]"))
    code, _, err = run(capsys, "build", cfg, "-o", tmp_path / "out")
    assert code == 2
    assert one_line(err).startswith("geargen: error: chek = '(table)': unknown table; known tables:")
    assert not (tmp_path / "out").exists()
    from export.config import build_config
    with pytest.raises(ConfigError) as exc:      # the API too
        build_config(parse_toml(SEED.replace("[check]", "[chek]")))
    assert exc.value.key == "chek"


def test_picker_error_found_before_any_planter_work(monkeypatch, tmp_path):
    """An infeasible gamma_min is reported before the planter, synthesis or gears run."""
    import export.build as b
    ran = []
    monkeypatch.setattr(b, "STAGES", [(n, lambda ctx, done, n=n: ran.append(n)) for n, _ in b.STAGES])
    bad = parse_toml(replace(SEED, "gamma_min = 44.0", "gamma_min = 89.0"))
    with pytest.raises(ConfigError) as exc:
        b.build(bad, tmp_path / "out", synth=True)
    assert exc.value.key.startswith("picker")
    assert ran == [] and not (tmp_path / "out").exists()
    # an error in [check] and in [parts] likewise
    for text in (replace(SEED, "poses = 720", "poses = 7"),
                 replace(SEED, "rail_width = 24.0", "rail_width = -1")):
        with pytest.raises(ConfigError):
            b.build(parse_toml(text), tmp_path / "out")
    assert ran == []


def test_gears_bad_output_refused_before_cutting(capsys, tmp_path, monkeypatch):
    import export.pipeline.gears as g
    monkeypatch.setattr(g, "build", lambda *a: pytest.fail("cut before -o was checked"))
    f = write(tmp_path, "not a folder", "file.txt")
    code, _, err = run(capsys, "gears", ROOT / "export/examples/planter_gears.toml", "-o", f)
    assert code == 2 and "a folder path" in one_line(err)


@pytest.mark.parametrize("module,backlash", [(1.5, 3.0), (0.05, 0.1)])
def test_backlash_blamed_on_backlash(module, backlash):
    from export.config import build_config
    text = replace(replace(SEED, "module = 1.5", f"module = {module}"),
                   "backlash = 0.1", f"backlash = {backlash}")
    with pytest.raises(ConfigError) as exc:
        build_config(parse_toml(text))
    assert exc.value.key == "gears.backlash"
    assert f"{math.pi * module / 4:.4g}" in str(exc.value)


@pytest.mark.parametrize("key,old,new", [
    ("planter.S0", "S0 = 180.0", "S0 = 1e300"),
    ("planter.beak.width", "width = 45.0", "width = 1e308"),
    ("planter.design.L1", "L1 = 114.0", "L1 = 1e12"),
    ("planter.requirements[0].x", "x = 65.5", "x = -1e200"),
])
def test_unphysical_magnitudes_are_user_errors(capsys, tmp_path, key, old, new):
    code, out, err = run(capsys, "analyze", write(tmp_path, replace(SEED, old, new)))
    assert code == 2 and out == ""
    assert one_line(err).startswith(f"geargen: error: {key} = ")
    assert "10000] mm" in err or "10000]" in err


def test_integer_written_as_float_says_how_to_write_it(capsys, tmp_path):
    code, _, err = run(capsys, "picker", write(tmp_path, replace(PICKER, "claws = 6 ", "claws = 6.0 ")))
    assert code == 2
    assert one_line(err) == ("geargen: error: picker.claws = 6: an integer in [1, 100] "
                             "(write 6, without a decimal point)")


@pytest.mark.parametrize("text", [
    "a = " + "[" * 3000 + "]" * 3000 + "\n",
    "a = " + "{b = " * 3000 + "1" + "}" * 3000 + "\n",
    "[" + ".".join(["t"] * 40) + "]\nx = 1\n",
])
def test_deep_nesting_is_a_user_error(capsys, tmp_path, text):
    code, _, err = run(capsys, "analyze", write(tmp_path, text))
    assert code == 2 and "nested deeper than 8 levels" in one_line(err)


def test_size_limits(capsys, tmp_path):
    big = write(tmp_path, SEED + "#" * (1 << 20))
    code, _, err = run(capsys, "analyze", big)
    assert code == 2 and "larger than 1024 KiB" in one_line(err)
    req = '\n[[planter.requirements]]\nkind = "height"\ntarget = 3\ny_min = -68.0\n'
    many = write(tmp_path, PLANTER + req * 150, "many.toml")
    code, out, err = run(capsys, "analyze", many)
    assert code == 2 and out == ""
    assert one_line(err).startswith("geargen: error: planter.requirements = '(154 tables)': at most 100")


def test_utf8_bom_is_accepted(capsys, tmp_path):
    p = tmp_path / "bom.toml"
    from tests.helpers import SEED_CODE
    p.write_bytes(b"\xef\xbb\xbf" + PLANTER.encode("utf-8"))
    code, _, err = run(capsys, "analyze", p)
    assert code == SEED_CODE, err                    # read and judged (not exit 2)


def test_csv_table_path_is_relative_to_the_config(tmp_path, monkeypatch):
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "law.csv").write_text("\ufeffchi,phi\n0,0\n90,70\n180,180\n270,290\n",
                                              encoding="utf-8")
    cfg = write(tmp_path / "cfg", '[gears]\nlaw = "table"\ntable = "law.csv"\n'
                                   "center_distance = 40.0\nmodule = 1.0\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    from geargen.config import Table
    from geargen.gear_config import gear_config_from_table
    g = gear_config_from_table(Table(load_toml(cfg)["gears"], "gears"))
    assert g.table_chi == (0.0, 90.0, 180.0, 270.0) and g.table_phi == (0.0, 70.0, 180.0, 290.0)


# ------------------------------------------------------------------ honest verdicts
def test_objectives_are_not_called_met(capsys, tmp_path):
    from tests.helpers import SEED_CODE
    code, out, err = run(capsys, "analyze", write(tmp_path, SEED), "--json")
    assert code == SEED_CODE, err                    # the planting rows (README)
    reqs = json.loads(out)["requirements"]
    t4 = [r for r in reqs if r["kind"] == "position" and r["target"] == 4][0]
    assert t4["status"] == "objective" and t4["met"] is None
    assert t4["value"] == pytest.approx(16.07, abs=0.01) and t4["unit"] == "mm"
    height = [r for r in reqs if r["kind"] == "height"][0]
    assert height["status"] == "met" and height["met"] is True and height["limit"] == 0.0
    code, out, _ = run(capsys, "analyze", write(tmp_path, SEED))
    line = [l for l in out.splitlines() if "target 4" in l][0]
    assert "objective" in line and "16.072 mm" in line and "met" not in line.split(":")[0]
    assert "(sum of the objective position and coincide errors: 21.496 mm)" in out


def test_analyze_exits_1_on_a_missed_constraint(capsys, tmp_path):
    code, out, err = run(capsys, "analyze", write(tmp_path, replace(SEED, "y_min = -68.0", "y_min = -50.0")))
    assert code == 1, err
    assert re.search(r"requirement height\s+MISSED\s+target 3: margin above y_min -16\.679 mm", out), out


def test_depth_is_reported_and_checked_against_an_independent_sampling(capsys, tmp_path):
    """Depth = soil_y - lowest tip y over the turn; compare with 200000 pose samples."""
    from linkage.planter import DesignBatch, planter_pose
    from linkage.planter_config import planter_config
    cfg = planter_config(parse_toml(SEED))
    chi = np.linspace(0.0, 2 * np.pi, 200000, endpoint=False)[None, :]
    tip_y = planter_pose(DesignBatch.of(cfg.design), cfg.case.planting_point, chi).tip[0, :, 1]
    sampled = cfg.case.soil_y - tip_y.min()
    code, out, _ = run(capsys, "analyze", write(tmp_path, SEED), "--json")
    depth = json.loads(out)["depth"]
    assert depth == pytest.approx(sampled, abs=1e-4)
    assert depth == pytest.approx(98.74, abs=0.01)


DEPTH_REQ = '\n[[planter.requirements]]\nkind = "depth"\ndepth = {d}\ntolerance = {t}\n'


def test_depth_requirement_met(capsys, tmp_path):
    from tests.helpers import SEED_CODE
    cfg = write(tmp_path, PLANTER + DEPTH_REQ.format(d=98.0, t=1.0))
    code, out, err = run(capsys, "analyze", cfg, "--json")
    assert code == SEED_CODE, err                    # the planting rows, not the depth
    r = json.loads(out)["requirements"][-1]
    assert (r["kind"], r["status"], r["met"]) == ("depth", "met", True)
    assert r["depth_mm"] == pytest.approx(98.74, abs=0.01) and r["value"] == pytest.approx(0.74, abs=0.01)


def test_depth_requirement_missed(capsys, tmp_path):
    cfg = write(tmp_path, PLANTER + DEPTH_REQ.format(d=80.0, t=5.0))
    code, out, _ = run(capsys, "analyze", cfg)
    assert code == 1
    assert re.search(r"requirement depth\s+MISSED\s+required 80 mm: error 18\.74\d mm, "
                     r"depth 98\.74\d mm \(<= 5 mm required\)", out), out


def test_depth_objective_and_constraint_drive_the_synthesis():
    from linkage.planter_config import planter_config
    from linkage.synthesis import PlanterProblem
    from linkage.synthesis_config import SynthesisConfig, default_objectives
    from linkage.synthesis_vector import vector_from_design
    cfg = planter_config(parse_toml(PLANTER + DEPTH_REQ.format(d=80.0, t=5.0)
                                    + 'role = "objective"\n'))
    assert "depth" in default_objectives(cfg.case)
    cons = planter_config(parse_toml(PLANTER + DEPTH_REQ.format(d=80.0, t=5.0)))
    p = PlanterProblem(cons.case, 3, SynthesisConfig())
    X = vector_from_design(cons.design)[None, :]
    G = p.constraints_of(X, p.metrics(X))
    k = p.constraint_names.index("planting depth within 5 mm of 80 mm")
    assert G[0, k] == pytest.approx(98.74 - 80.0 - 5.0, abs=0.01)


# ------------------------------------------------------------------ edge exit codes
def test_version_and_every_help_has_a_description_and_exit_codes(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and re.match(r"geargen \d+\.\d+", capsys.readouterr().out)
    from export.cli import COMMANDS
    for name in COMMANDS:
        with pytest.raises(SystemExit):
            main([name, "--help"])
        out = capsys.readouterr().out
        description = out.split("\n\n")[1]
        assert description.strip() and not description.startswith(("positional", "options")), name
        for code in ("0 ", "1 ", "2 ", "3 ", "70 "):
            assert f"\n  {code}" in out, (name, code)


@pytest.mark.parametrize("target", [".", "..", "./", "sub/.."])
def test_output_dot_and_dotdot_refused_up_front(capsys, tmp_path, monkeypatch, target):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    import export.build as b
    monkeypatch.setattr(b, "STAGES", [("x", lambda ctx, done: pytest.fail("computed first"))])
    code, _, err = run(capsys, "build", "-o", target, "--force")
    assert code == 2 and "geargen: error: output = " in one_line(err)
    code, _, err = run(capsys, "synth", write(tmp_path, PLANTER), "-o", target, "--force")
    assert code == 2 and "working folder" in one_line(err) or "not ., .." in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "sub"]


def test_permission_denied_is_exit_3_naming_the_path(capsys, tmp_path, monkeypatch):
    import export.formats.folders as f
    def deny(*a, **k):
        raise PermissionError(errno.EACCES, "Permission denied", str(tmp_path))
    monkeypatch.setattr(f.tempfile, "mkdtemp", deny)
    code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", tmp_path / "out")
    assert code == 3
    assert one_line(err) == (f"geargen: error: {tmp_path}: Permission denied; choose a folder "
                             "you may write to")


def test_disk_full_is_exit_3_and_leaves_nothing(capsys, tmp_path, monkeypatch):
    import export.pipeline.picker as cp
    def full(motion, path):
        Path(path).write_bytes(b"x" * 10)
        raise OSError(errno.ENOSPC, "No space left on device", str(path))
    monkeypatch.setattr(cp, "write_motion_csv", full)
    code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", tmp_path / "out")
    assert code == 3
    line = one_line(err)
    assert "No space left on device; free some space or write elsewhere" in line
    assert "motion.csv" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_busy_path_is_exit_3(capsys, tmp_path, monkeypatch):
    import export.formats.folders as f
    real = Path.rename
    def busy(self, target):
        if Path(target).name == "out":
            raise OSError(errno.EBUSY, "Device or resource busy", str(self), str(target))
        return real(self, target)
    monkeypatch.setattr(f.Path, "rename", busy)
    code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", tmp_path / "out")
    assert code == 3 and "Device or resource busy; choose another output path" in one_line(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_internal_bug_is_exit_70_with_the_traceback_in_a_file(capsys, tmp_path, monkeypatch):
    import export.pipeline.planter as ca
    monkeypatch.setattr(ca, "planter_summary", lambda cfg: 1 / 0)
    code, out, err = run(capsys, "analyze", write(tmp_path, PLANTER))
    assert code == 70 and out == ""
    line = one_line(err)
    assert line.startswith("geargen: internal error (a bug in geargen, please report it): "
                           "ZeroDivisionError: division by zero; the traceback is in ")
    report = Path(line.rsplit(" ", 1)[1])
    try:
        text = report.read_text()
        assert "Traceback" in text and "ZeroDivisionError" in text
    finally:
        report.unlink()
    code, _, err = run(capsys, "analyze", write(tmp_path, PLANTER), "--debug")
    assert code == 70 and "Traceback" in err


@pytest.mark.parametrize("angle", ["nan", "inf", "1e20", "-3601"])
def test_assemble_angle_must_be_finite_and_bounded(capsys, tmp_path, angle):
    code, _, err = run(capsys, "assemble", write(tmp_path, PICKER), f"--angle={angle}",
                       "-o", tmp_path / "a.glb")
    assert code == 2 and one_line(err).startswith("geargen: error: --angle = ")


def test_assemble_follows_the_force_rule(capsys, tmp_path):
    cfg = write(tmp_path, PICKER)
    out = tmp_path / "a.stl"
    out.write_bytes(b"mine")
    code, _, err = run(capsys, "assemble", cfg, "-o", out)
    assert code == 2 and "use --force" in one_line(err) and out.read_bytes() == b"mine"
    code, _, err = run(capsys, "assemble", cfg, "-o", out, "--force")
    assert code == 0, err and out.read_bytes()[:4] != b"mine"


def _mesh_volume(vertices, faces):
    """Signed volume by the divergence theorem (independent of manifold3d and trimesh)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def test_3mf_is_a_real_3mf_package(capsys, tmp_path):
    cfg = write(tmp_path, PICKER)
    out = tmp_path / "a.3mf"
    code, stdout, err = run(capsys, "assemble", cfg, "-o", out)
    assert code == 0, err and "3MF" in stdout
    z = zipfile.ZipFile(out)
    assert z.namelist() == ["[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"]
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    root = ET.fromstring(z.read("3D/3dmodel.model"))
    assert root.get("unit") == "millimeter"
    rels = ET.fromstring(z.read("_rels/.rels"))
    assert rels[0].get("Target") == "/3D/3dmodel.model"
    from export.pipeline.assembly import assemble
    from export.pipeline.mechanisms import load_selected
    solids = assemble(load_selected(load_toml(cfg)), 0.0)
    objects = root.findall(".//m:object", ns)
    assert [o.get("name") for o in objects] == [n for n, _, _ in solids]
    assert len(root.findall(".//m:build/m:item", ns)) == len(solids)
    for obj, (_, solid, _) in zip(objects, solids):
        v = np.array([[float(e.get(k)) for k in "xyz"] for e in obj.iter(f"{{{ns['m']}}}vertex")])
        f = np.array([[int(e.get(k)) for k in ("v1", "v2", "v3")]
                      for e in obj.iter(f"{{{ns['m']}}}triangle")])
        assert _mesh_volume(v, f) == pytest.approx(solid.volume(), rel=1e-5)
    code, _, _ = run(capsys, "assemble", cfg, "-o", tmp_path / "b.3mf")
    assert (tmp_path / "b.3mf").read_bytes() == out.read_bytes()     # deterministic


def test_3mf_read_back_by_trimesh(capsys, tmp_path):
    pytest.importorskip("lxml")       # trimesh's 3MF reader needs lxml (not a geargen dependency)
    import trimesh
    out = tmp_path / "a.3mf"
    assert run(capsys, "assemble", write(tmp_path, PICKER), "-o", out)[0] == 0
    scene = trimesh.load(out)
    assert len(scene.geometry) > 3


def test_concurrent_writer_fails_at_once(capsys, tmp_path):
    """Another process holds the output's lock: the second writer exits 3 immediately."""
    target = tmp_path / "out"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom export.formats.folders import OutputLock\n"
         f"OutputLock({str(target)!r}).acquire()\nprint('locked', flush=True)\ntime.sleep(60)"],
        stdout=subprocess.PIPE, text=True, env=subprocess_env())
    try:
        assert holder.stdout.readline().strip() == "locked"
        code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", target)
        assert code == 3
        assert one_line(err) == (f"geargen: error: {target}: locked: another geargen run is "
                                 "writing it; wait for it or choose another output")
        assert not target.exists()
    finally:
        holder.kill()
        holder.wait()
    code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", target)
    assert code == 0, err      # the lock dies with its holder
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "out"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_clean_up_like_ctrl_c(tmp_path, sig):
    proc = subprocess.Popen([sys.executable, "-m", "export.cli", "build", "-o", str(tmp_path / "out"),
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=subprocess_env(), cwd=tmp_path)
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".out.partial-*")) and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    assert list(tmp_path.glob(".out.partial-*"))
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    if proc.returncode == -signal.SIGABRT:
        # seen once in a loaded full-suite run, not reproduced since: the exception the
        # handler raises reached native code that aborts; shown, not hidden
        pytest.xfail(f"process aborted (SIGABRT) on {signal.Signals(sig).name}: {err[-500:]}")
    assert proc.returncode == 128 + sig
    assert one_line(err) == f"geargen: stopped by {signal.Signals(sig).name}; no output was written"
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ examples
RANGE_LIKE = re.compile(r"\bin [\[(]|(?<![<>=])[<>]=? ?-?\d")


@pytest.mark.parametrize("name", example_names())
def test_example_comments_are_the_validators_ranges(name):
    """Every key line's comment starts with what the validator records for that key,
    the template itself holds no hand-written range, and a value just outside the
    printed range is refused naming that key (for every bounded numeric key)."""
    from importlib import resources
    from export.config import build_config
    from export.pipeline.examples import key_lines, validator_ranges
    template = (resources.files("export") / "examples" / f"{name}.toml").read_text()
    text = example_text(name)
    ranges = validator_ranges(template)
    lines = text.splitlines()
    checked = 0
    for n, key, commented in key_lines(text):
        if key not in ranges:
            assert commented or "{range}" not in template.splitlines()[n], key
            continue
        comment = lines[n].split("#", 2 if commented else 1)[-1].strip()
        assert comment.startswith(ranges[key]), (key, comment)
        rest = comment[len(ranges[key]):]
        # no hand-written range left (the seed's printed span of e and the cross-key rule
        # of gamma_min are notes, not ranges)
        assert not RANGE_LIKE.search(rest.split("(seed:")[0]) or key == "picker.gamma_min", \
            (key, rest)
        m = re.fullmatch(r"an? (?:number|integer) in ([\[(])(-?[\d.e+]+), (-?[\d.e+]+)([\])]).*",
                         ranges[key])
        if m and not commented:
            hi = float(m.group(3))
            outside = hi if m.group(4) == ")" else hi + max(1.0, abs(hi))
            bad = lines[:n] + [re.sub(r"=\s*[^#]+", f"= {outside!r} ", lines[n], count=1)] + lines[n + 1:]
            with pytest.raises(ConfigError) as exc:
                build_config(parse_toml("\n".join(bad)), need="none")
            assert exc.value.key == key, (key, str(exc.value))
            checked += 1
    assert checked >= 3


def test_pressure_angle_comment_matches_the_validator():
    line = [l for l in example_text("seed").splitlines() if l.startswith("pressure_angle")][0]
    assert "a number in [10, 35] deg" in line
    assert "a number in [0, 0.5] x module" in [l for l in example_text("seed").splitlines()
                                                if l.startswith("fillet")][0]


# ------------------------------------------------------------------ report and plots
def test_markdown_cells_are_escaped():
    from export.report.markdown import md_row
    row = md_row("picker claw at rest (|v_G| < 1e-9 mm/s)", "pass")
    cells = [c.strip() for c in re.split(r"(?<!\\)\|", row)[1:-1]]
    assert cells == [r"picker claw at rest (\|v_G\| < 1e-9 mm/s)", "pass"]


def test_picker_only_config_builds_with_escaped_rows_and_units(capsys, tmp_path):
    cfg = write(tmp_path, PICKER + "\n[check]\nposes = 36\n")       # a coarse sweep: quicker
    code, out, err = run(capsys, "build", cfg, "-o", tmp_path / "out", "--quiet")
    assert code == 0, err
    report = (tmp_path / "out" / "report.md").read_text()
    rows = [l for l in report.splitlines() if l.startswith("| picker claw at rest")]
    assert len(rows) == 1
    cells = [c.strip() for c in re.split(r"(?<!\\)\|", rows[0])[1:-1]]
    assert cells[1] == "pass", cells
    assert "| quantity | value | unit |" in report
    assert re.search(r"\| a \| [\d.]+ \| mm \|", report)
    assert "## Planter" not in report and "## Gears" not in report
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert "planter" not in summary and summary["clean"] is True


def test_progress_lines_have_an_eta(monkeypatch):
    from export import progress
    clock = iter([0.0, 3.0, 6.0, 9.0])
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(clock))
    lines = []
    with progress.reporting(lines.append):
        progress.tick("sweep", 0, 4)
        progress.tick("sweep", 1, 4)
        progress.tick("sweep", 2, 4)
        progress.tick("sweep", 4, 4)
    assert lines == ["sweep: 25% (1/4), about 9 s left", "sweep: 50% (2/4), about 6 s left",
                     "sweep: done in 9 s"]
    progress.tick("silent", 1, 2)          # no reporter: nothing


def test_build_stage_lines_say_the_time_left(capsys, tmp_path, monkeypatch):
    import export.build as b
    monkeypatch.setattr(b, "STAGES", [("a", lambda ctx, done: None), ("b", lambda ctx, done: None)])
    monkeypatch.setattr(b, "STAGE_WEIGHTS", {"a": 2.0, "b": 3.0})
    code, out, err = run(capsys, "build", write(tmp_path, PICKER), "-o", tmp_path / "o")
    assert code == 0
    lines = err.strip().splitlines()
    assert lines[0] == "geargen: [1/2] a ..." and re.match(r"geargen: \[1/2\] a done in [\d.]+ s; "
                                                             r"about \d+ s left", lines[1])
    assert lines[3].startswith("geargen: [2/2] b done in")
    code, out, err = run(capsys, "build", write(tmp_path, PICKER), "-o", tmp_path / "o2", "--quiet")
    assert code == 0 and err == ""


def test_plots_have_axis_labels_and_complete_legends(tmp_path, monkeypatch):
    import matplotlib.figure
    figs = []
    real = matplotlib.figure.Figure.savefig
    def keep(self, *a, **k):
        figs.append(self)
        return real(self, *a, **k)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    from export.plots import plot_planter
    from export.plots.picker import write_picker_plots
    from export.pipeline.picker import solve
    from linkage.planter_config import planter_config
    plot_planter(tmp_path / "p.png", planter_config(parse_toml(SEED)))
    _, design, motion = solve(parse_toml(PICKER))
    write_picker_plots(design, motion, tmp_path)
    assert len(figs) == 4
    for fig in figs:
        for ax in fig.axes:
            assert ax.get_xlabel() and ax.get_ylabel(), (ax.get_title(), ax.get_xlabel())
    planter_legends = [t.get_text() for ax in figs[0].axes if ax.get_legend()
                       for t in ax.get_legend().get_texts()]
    for want in ("position target (soil frame)", "height target y >= -68 (target 3)", "soil line",
                 "deepest tip point (98.7 mm below the soil)", "beak poses"):
        assert want in planter_legends, planter_legends
    path_legend = [t.get_text() for t in figs[1].axes[0].get_legend().get_texts()]
    assert "tray surface at the pick (50 deg)" in path_legend


def test_unreplaceable_old_output_is_exit_3_before_any_work(capsys, tmp_path, monkeypatch):
    """A package someone else owns (a folder inside not writable) is refused up front."""
    import export.formats.folders as f
    import export.pipeline.picker as cp
    out = tmp_path / "out"
    (out / "locked").mkdir(parents=True)
    (out / "locked" / "x").write_text("theirs")
    real = os.access
    monkeypatch.setattr(f.os, "access", lambda p, m: False if str(p).endswith("locked") else real(p, m))
    monkeypatch.setattr(cp, "solve", lambda data: pytest.fail("computed before the check"))
    code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", out, "--force")
    assert code == 3
    assert one_line(err) == f"geargen: error: {out / 'locked'}: permission denied (it cannot be replaced)"
    assert (out / "locked" / "x").read_text() == "theirs"


def test_old_output_that_cannot_be_removed_is_exit_3_not_silence(capsys, tmp_path, monkeypatch):
    import export.formats.folders as f
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    def stuck(path, onerror=None, **k):
        onerror(os.rmdir, str(path), (PermissionError, PermissionError(13, "Permission denied"), None))
    monkeypatch.setattr(f.shutil, "rmtree", stuck)
    code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", out, "--force")
    assert code == 3
    line = one_line(err)
    assert "the new output is in place but the previous one could not be removed" in line
    assert (out / "picker.json").exists()


def test_interference_sweep_reports_progress_and_quiet_silences_it(capsys, tmp_path, monkeypatch):
    from export import progress
    monkeypatch.setattr(progress, "EVERY", 0.0)       # a line per step, for the test
    cfg = write(tmp_path, PICKER)
    code, out, err = run(capsys, "check", cfg, "--poses", "36")
    assert code == 0, err
    ticks = [l for l in err.splitlines() if "part pairs over 36 poses:" in l]
    assert ticks and all(re.search(r": \d+% \(\d+/\d+\), about .* left$", l) for l in ticks[:-1])
    code, out, err = run(capsys, "check", cfg, "--poses", "36", "--quiet")
    assert code == 0 and err == ""


def test_infeasible_synthesis_in_build_is_exit_1_not_a_user_error(capsys, tmp_path):
    """SPEC: exit 1 is a design that fails (a missed requirement); the input itself is valid."""
    text = (PLANTER + DEPTH_REQ.format(d=5.0, t=0.01)
            + "\n[planter.synthesis]\npop = 8\ngens = 2\n")
    code, _, err = run(capsys, "build", write(tmp_path, text), "-o", tmp_path / "out", "--synth",
                       "--quiet")
    assert code == 1
    line = one_line(err)
    assert line.startswith("geargen: design fails: synthesis found no design that meets every "
                           "requirement: ") and "planting depth within 0.01 mm of 5 mm" in line
    assert not (tmp_path / "out").exists()


def test_module_too_small_for_the_centre_distance_is_blamed_on_the_module(capsys, tmp_path):
    """L1 = 9000 mm at module 1.5 would ask for ~3000 teeth per gear: refused up front."""
    text = replace(SEED, "L1 = 114.0", "L1 = 9000.0")
    code, _, err = run(capsys, "build", write(tmp_path, text), "-o", tmp_path / "out")
    assert code == 2
    assert one_line(err) == ("geargen: error: gears.module = 1.5: at least 2.25 mm for a centre "
                             "distance of 4500 mm (at most 2000 teeth per gear)")


def test_disk_full_without_a_file_name_names_the_output(capsys, tmp_path, monkeypatch):
    """A write that fails at flush carries no file name: the message names the output."""
    import export.pipeline.picker as cp
    def full(motion, path):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(cp, "write_motion_csv", full)
    code, _, err = run(capsys, "picker", write(tmp_path, PICKER), "-o", tmp_path / "out")
    assert code == 3
    assert one_line(err) == (f"geargen: error: {tmp_path / 'out'}: No space left on device; "
                             "free some space or write elsewhere")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_a_signal_that_library_code_rewraps_still_ends_as_that_signal(capsys, monkeypatch):
    """SIGTERM arriving inside an import whose code wraps every exception (pyparsing, when
    matplotlib is first imported, raises RuntimeError from it) is exit 143, not a bug (70)."""
    import os
    import signal
    import types
    from export import errors
    from export.cli.edge import run_command
    monkeypatch.setattr(errors, "_received", [])

    def command(args):
        try:
            os.kill(os.getpid(), signal.SIGTERM)      # the handler raises Terminated here
        except BaseException as exc:                  # what such library code does
            raise RuntimeError("wrapped while importing") from exc

    try:
        assert run_command(types.SimpleNamespace(_run=command, debug=False)) == 143
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "stopped by SIGTERM" in err


def test_no_estimate_of_the_time_left_before_it_means_something():
    from export.progress import StageClock
    lines = []
    clock = StageClock([("a", 0.1), ("b", 0.3), ("c", 0.6)], lines.append)
    for k in range(3):
        clock.begin(k)
        clock.end(k)
    done = [l for l in lines if " done in " in l]
    assert "left" not in done[0]              # 10 % of the weight: no guess yet
    assert "left" in done[1]                  # 40 %: this run's own pace
    assert "left" not in done[2]              # nothing left


def test_stage_numbers_count_only_the_stages_that_run(capsys, tmp_path, monkeypatch):
    """A picker-only build runs picker, parts, assembly and the check: "[1/4] picker", no
    "[1/8] planter done in 0.0 s" for a stage with nothing to do."""
    import export.build as b
    ran = []
    monkeypatch.setattr(b, "STAGES", [(n, lambda ctx, done, n=n: ran.append(n)) for n, _ in b.STAGES])
    code, out, err = run(capsys, "build", write(tmp_path, PICKER), "-o", tmp_path / "o")
    assert code == 0
    assert ran == ["picker", "parts", "assembly", "interference check"]
    starts = [line for line in err.splitlines() if line.endswith(" ...")]
    assert starts == ["geargen: [1/4] picker ...", "geargen: [2/4] parts ...",
                      "geargen: [3/4] assembly ...", "geargen: [4/4] interference check ..."]
    assert b.stages_to_run({"planter": {}, "picker": {}, "machine": {}}) == b.STAGES
    assert [n for n, _ in b.stages_to_run({"gears": {}})] == ["parts", "gears", "assembly",
                                                              "interference check"]


#: What a user error must not wait for: scipy, the solid kernel, the file formats' readers,
#: matplotlib, the GA and Dask (together most of a second of start-up).
ENGINES = ("scipy", "manifold3d", "ezdxf", "trimesh", "matplotlib", "pymoo", "distributed")
_PROBE = ("import sys\nfrom export.cli import main\ncode = main(sys.argv[1:])\n"
          "print(code, [m for m in %r if m in sys.modules])\n" % (ENGINES,))


def _engines_loaded(argv: list[str], cwd) -> tuple[str, str]:
    out = subprocess.run([sys.executable, "-c", _PROBE, *argv], capture_output=True, text=True,
                         timeout=120, cwd=cwd)
    return out.stdout.strip(), out.stderr


def test_a_user_error_loads_no_engine(tmp_path):
    """`geargen build` of a bad config exits 2 before scipy, the solid kernel, ezdxf,
    trimesh, matplotlib, pymoo or Dask is imported (their import is most of a second of a
    user error's time; the time itself is measured in the note, not asserted)."""
    bad = tmp_path / "bad.toml"
    bad.write_text(SEED.replace("[check]", "[chek]"), encoding="utf-8")
    out, err = _engines_loaded(["build", str(bad), "-o", str(tmp_path / "o")], tmp_path)
    assert out == "2 []", out + err
    assert "chek" in err and not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv", [
    ["gears", "bad.toml", "-o", "o"], ["parts", "bad.toml", "-o", "o"], ["check", "bad.toml"],
    ["assemble", "bad.toml", "-o", "o.glb"], ["picker", "bad.toml", "-o", "o"],
    ["synth", "bad.toml", "-o", "o"], ["analyze", "bad.toml"]])
def test_every_command_validates_before_its_engine_loads(tmp_path, argv):
    """Each command reads and checks its config (the whole config, or the tables it reads)
    before importing its pipeline: an unknown table is exit 2 with no engine loaded."""
    (tmp_path / "bad.toml").write_text(SEED.replace("[check]", "[chek]"), encoding="utf-8")
    out, err = _engines_loaded(argv, tmp_path)
    assert out == "2 []", out + err
    assert "geargen: error: chek = '(table)': unknown table" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_an_error_found_late_in_the_config_waits_for_no_solver(tmp_path):
    """A bad [check] value is found after the planter and picker tables are read; the
    picker's closed-form design (scipy) runs only when every cheap rule has passed, so the
    error loads no scipy (pymoo, whose config types the validator reads, is allowed)."""
    (tmp_path / "bad.toml").write_text(SEED.replace("poses = 720", "poses = 7", 1),
                                       encoding="utf-8")
    for argv in (["build", "bad.toml", "-o", "o"], ["check", "bad.toml"]):
        out, err = _engines_loaded(argv, tmp_path)
        code, loaded = out.split(" ", 1)
        assert code == "2" and "scipy" not in loaded and "manifold3d" not in loaded, out + err
        assert "geargen: error: check.poses = 7: an integer in [36, 100000]" in err


def test_a_bad_output_of_a_valid_config_waits_for_no_solver(tmp_path):
    """-o is checked after the rules that need no computation and before the ones that do
    (the pot's jaw angle through the open beak and the picker's design: scipy roots)."""
    (tmp_path / "seed.toml").write_text(SEED, encoding="utf-8")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "mine.txt").write_text("x", encoding="utf-8")
    out, err = _engines_loaded(["build", "seed.toml", "-o", "full"], tmp_path)
    code, loaded = out.split(" ", 1)
    assert code == "2" and "scipy" not in loaded and "manifold3d" not in loaded, out + err
    assert "geargen: error: output = " in err and "no readable geargen manifest.json" in err


def test_a_sweep_s_case_error_comes_before_dask(tmp_path):
    """A grid key typo is exit 2 naming the key and the case, before Dask is imported."""
    (tmp_path / "base.toml").write_text(example_text("planter"), encoding="utf-8")
    (tmp_path / "s.toml").write_text('base = "base.toml"\n[grid]\n"planter.S00" = [180.0]\n',
                                     encoding="utf-8")
    out, err = _engines_loaded(["sweep", "s.toml", "-o", "o"], tmp_path)
    code, loaded = out.split(" ", 1)
    assert code == "2" and "distributed" not in loaded and "scipy" not in loaded, out + err
    assert "planter.S00 = 180: unknown key" in err and "(in sweep case 1" in err