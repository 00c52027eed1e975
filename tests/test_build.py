"""`geargen build`: the fabrication package, its manifest, determinism and atomicity."""
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from export.cli import main

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def two_builds(tmp_path_factory):
    base = tmp_path_factory.mktemp("build")
    a, b = base / "a", base / "b"
    assert main(["build", "-o", str(a), "--quiet"]) == 0
    assert main(["build", "-o", str(b), "--quiet"]) == 0
    return a, b


def test_manifest_lists_every_file_with_its_sha256(two_builds):
    out, _ = two_builds
    manifest = json.loads((out / "manifest.json").read_text())
    listed = {e["path"]: e for e in manifest["files"]}
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert set(listed) == on_disk - {"manifest.json"}
    for path, e in listed.items():
        assert hashlib.sha256((out / path).read_bytes()).hexdigest() == e["sha256"], path
        assert e["kind"] and e["count"] >= 1
    for required in ("report.md", "summary.json", "planter/analysis.json", "planter/trajectory.png"):
        assert required in listed


def test_two_runs_give_identical_manifests(two_builds):
    a, b = two_builds
    assert (a / "manifest.json").read_bytes() == (b / "manifest.json").read_bytes()


def test_summary_carries_every_verdict(two_builds):
    out, _ = two_builds
    s = json.loads((out / "summary.json").read_text())
    assert s["clean"] is True and all(s["verdicts"].values())
    assert s["planter"]["swing_deg"] == pytest.approx(45.43, abs=0.02)
    assert "clean" in (out / "report.md").read_text()


def test_existing_output_needs_force(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["build", "-o", str(out), "--quiet"]) == 2
    assert "--force" in capsys.readouterr().err
    assert (out / "keep.txt").read_text() == "mine"


def test_a_previous_package_is_replaced_but_not_one_with_user_files(two_builds, tmp_path, capsys):
    import shutil
    out = tmp_path / "pkg"
    shutil.copytree(two_builds[0], out)
    assert main(["build", "-o", str(out), "--quiet"]) == 0      # our own output: replaced
    (out / "notes.txt").write_text("user's")
    assert main(["build", "-o", str(out), "--quiet"]) == 2      # a user's file inside: refused
    assert (out / "notes.txt").exists()


def test_bad_config_writes_nothing(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text((ROOT / "export" / "examples" / "planter.toml").read_text().replace(
        "L2 = 200.93", "L2 = -1.0"))
    assert main(["build", str(cfg), "-o", str(tmp_path / "o"), "--quiet"]) == 2
    assert "planter.design.L2" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == [cfg]


def test_killed_build_leaves_the_target_untouched(tmp_path):
    out = tmp_path / "target"
    out.mkdir()
    (out / "old.txt").write_text("previous package")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "export.cli", "build", "-o", str(out),
                             "--force", "--quiet"], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not any(p.name.startswith(".target.partial-") for p in tmp_path.iterdir()):
            assert proc.poll() is None, "build ended before it could be interrupted"
            assert time.monotonic() < deadline
            time.sleep(0.02)
        time.sleep(0.3)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert sorted(p.name for p in out.iterdir()) == ["old.txt"]
    assert (out / "old.txt").read_text() == "previous package"
    # the next run clears what the killed one left beside the target
    assert any(p.name.startswith(".target.partial-") for p in tmp_path.iterdir())
    from export.files import remove_stale_partials
    remove_stale_partials(out)
    assert not any(p.name.startswith(".target.partial-") for p in tmp_path.iterdir())


def test_outputs_get_the_usual_permissions(two_builds, tmp_path, capsys):
    import stat
    out, _ = two_builds
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~mask
    png = tmp_path / "p.png"
    assert main(["analyze", str(ROOT / "export" / "examples" / "planter.toml"), "--plot", str(png)]) == 0
    assert stat.S_IMODE(png.stat().st_mode) == 0o666 & ~mask


@pytest.mark.slow          # a third build (about 40 s)
def test_cheap_build_poses_and_no_animation(two_builds, tmp_path):
    """`--poses 90 --no-animation`: the check sweeps 90 poses, no GIFs; the parts, gears
    and planter files are the default build's bytes."""
    full, _ = two_builds
    out = tmp_path / "cheap"
    assert main(["build", "-o", str(out), "--quiet", "--poses", "90", "--no-animation"]) in (0, 1)
    files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert not [f for f in files if f.endswith(".gif")]
    assert {"assembly/planter.gif", "assembly/picker.gif"} <= \
        {p.relative_to(full).as_posix() for p in full.rglob("*.gif")}
    check = json.loads((out / "check" / "check.json").read_text())
    assert {s["poses"] for s in check["sweeps"]} == {90}
    assert {s["poses"] for s in json.loads((full / "check" / "check.json").read_text())["sweeps"]} \
        != {90}
    for f in files:
        if f.split("/")[0] in ("parts", "gears", "planter", "picker") or f.startswith("assembly/assembly"):
            assert (out / f).read_bytes() == (full / f).read_bytes(), f


def test_build_poses_out_of_range_is_one_line_exit_2(tmp_path, capsys):
    assert main(["build", "-o", str(tmp_path / "o"), "--poses", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--poses" in err and "[36, 100000]" in err
    assert not (tmp_path / "o").exists()
