"""`geargen build`: the fabrication package, its manifest and atomicity.

The session's seed package is read here; the second seed build (the determinism test) is in
tests/test_build_twice.py and the builds of variants that fail a verdict in
tests/test_build_verdicts.py, so that pytest-xdist's --dist loadfile runs them on the other
worker meanwhile."""
import hashlib
import math
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from export.cli import main

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def package(seed_package):
    """The session's seed package (the API's build), with the verdict the README states."""
    from tests.helpers import SEED_CODE
    out, result = seed_package
    assert result.clean == (SEED_CODE == 0)
    return out


def test_manifest_lists_every_file_with_its_sha256(package):
    out = package
    manifest = json.loads((out / "manifest.json").read_text())
    listed = {e["path"]: e for e in manifest["files"]}
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert set(listed) == on_disk - {"manifest.json"}
    for path, e in listed.items():
        assert hashlib.sha256((out / path).read_bytes()).hexdigest() == e["sha256"], path
        assert e["kind"] and e["count"] >= 1
    for required in ("report.md", "summary.json", "planter/analysis.json", "planter/trajectory.png"):
        assert required in listed


def test_summary_carries_every_verdict(package):
    out = package
    from tests.helpers import SEED_MISSED
    s = json.loads((out / "summary.json").read_text())
    # not clean on the planting rows alone (README: what the built-in case shows)
    failed = [v["id"] for v in s["verdicts"] if not v["passed"]]
    assert s["clean"] is False and sorted(failed) == sorted(SEED_MISSED)
    assert [f["id"] for f in s["failed"]] == failed
    # what failed, with figure and limit (the texts' own comparisons sit in brackets)
    why = {f["id"]: f["why"] for f in s["failed"]}
    assert why == {"planting.release_near_bottom":
                   "release 5.81 mm above the path's lowest point > 5 mm",
                   "planting.released_pot_clearance":
                   "open jaws clear the released pot by -0.85 mm < 1 mm (they reach into it)"}
    assert s["planter"]["swing_deg"] == pytest.approx(45.43, abs=0.02)
    for key in ("depth_mm", "required_depth_mm", "release_chi_deg", "release_above_bottom_mm",
                "tip_soil_speed_at_release_mm_s", "released_pot_clearance_mm", "pot_rest_height_mm"):
        assert isinstance(s["planting"][key], float), key
    report = (out / "report.md").read_text()
    assert "NOT CLEAN" in report and "planting.released_pot_clearance" in report


def test_the_shipped_gears_have_their_designed_backlash(package):
    """The play over the turn, measured on the gear DXFs read back (0.1012 to 0.1048 mm in
    issue 23's check of the seed), against the designed 0.1 mm less two outline tolerances."""
    s = json.loads((package / "summary.json").read_text())
    v, = [v for v in s["verdicts"] if v["id"] == "gears.backlash"]
    plays = [m["min_backlash"] for m in s["gears"]["mesh_check"]["meshes"]]
    assert len(plays) == 4 and v["figure"] == pytest.approx(min(plays), abs=1e-9)
    assert 0.100 <= v["figure"] <= 0.105 and v["limit"] == pytest.approx(0.096) and v["passed"]


def test_every_verdict_id_is_documented_once_with_its_unit(package):
    """docs/checks.md's verdict-id table lists every id the seed package gives (``<n>``,
    ``<gear>``, ... stand for a target, gear or pot), with the unit the record carries."""
    import re
    s = json.loads((package / "summary.json").read_text())
    rows = re.findall(r"^\| `([^|]+)` \|(.*)\|$",
                      (ROOT / "docs" / "checks.md").read_text(encoding="utf-8"), flags=re.M)
    table = []
    for ids, rest in rows:
        unit = re.split(r"(?<!\\)\|", rest)[-1]     # the last cell ("\|" is a bar in a cell)
        for one in ids.split("`, `"):
            pattern = re.sub(r"<[a-z]+>", "[a-z0-9_]+", re.escape(one).replace(r"\<", "<")
                             .replace(r"\>", ">"))
            table.append((re.compile(pattern + "$"), unit.strip()))
    ids = [v["id"] for v in s["verdicts"]]
    assert len(ids) == len(set(ids)) == 50                  # duckbill.drive_pin_bending the 50th
    for v in s["verdicts"]:
        hits = [unit for p, unit in table if p.match(v["id"])]
        assert len(hits) == 1, v["id"]
        assert hits[0] == v["unit"], (v["id"], hits[0], v["unit"])


def test_existing_output_needs_force(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["build", "-o", str(out), "--quiet"]) == 2
    assert "--force" in capsys.readouterr().err
    assert (out / "keep.txt").read_text() == "mine"


def test_a_previous_package_is_replaced_but_not_one_with_user_files(package, tmp_path, capsys):
    import shutil
    out = tmp_path / "pkg"
    shutil.copytree(package, out)
    picker = str(ROOT / "export" / "examples" / "picker.toml")  # a cheap package replaces it
    assert main(["build", picker, "-o", str(out), "--quiet"]) == 0      # our own output: replaced
    assert not (out / "planter").exists() and (out / "picker").is_dir()
    (out / "notes.txt").write_text("user's")
    assert main(["build", picker, "-o", str(out), "--quiet"]) == 2      # a user's file: refused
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
    from export.formats.folders import remove_stale_partials
    remove_stale_partials(out)
    assert not any(p.name.startswith(".target.partial-") for p in tmp_path.iterdir())


def test_outputs_get_the_usual_permissions(package, tmp_path, capsys):
    import stat
    out = package
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~mask
    png = tmp_path / "p.png"
    from tests.helpers import SEED_CODE
    assert main(["analyze", str(ROOT / "export" / "examples" / "planter.toml"), "--plot",
                 str(png)]) == SEED_CODE
    assert stat.S_IMODE(png.stat().st_mode) == 0o666 & ~mask


@pytest.mark.slow          # a third build (about 40 s)
def test_cheap_build_poses_and_no_animation(package, tmp_path):
    """`--poses 90 --no-animation`: the check sweeps 90 poses (the planter, the picker and
    the machine's combined sweep; the distributor's 3-D check is one static pose of its
    solids of revolution), no GIFs; the parts, gears and planter files are the default
    build's bytes."""
    full = package
    out = tmp_path / "cheap"
    assert main(["build", "-o", str(out), "--quiet", "--poses", "90", "--no-animation"]) in (0, 1)
    files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert not [f for f in files if f.endswith(".gif")]
    assert {"assembly/planter.gif", "assembly/picker.gif"} <= \
        {p.relative_to(full).as_posix() for p in full.rglob("*.gif")}
    def poses(folder):
        sweeps = json.loads((folder / "check" / "check.json").read_text())["sweeps"]
        return {s["mechanism"]: s["poses"] for s in sweeps}
    cheap, default = poses(out), poses(full)
    assert set(cheap) == set(default) == {"planter", "picker", "machine", "distributor"}
    assert cheap == {"planter": 90, "picker": 90, "machine": 90, "distributor": 1}
    assert {default[k] for k in ("planter", "picker", "machine")} == {720}
    for f in files:
        if f.split("/")[0] in ("parts", "gears", "planter", "picker") or f.startswith("assembly/assembly"):
            assert (out / f).read_bytes() == (full / f).read_bytes(), f


def test_build_poses_out_of_range_is_one_line_exit_2(tmp_path, capsys):
    assert main(["build", "-o", str(tmp_path / "o"), "--poses", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--poses" in err and "[36, 100000]" in err
    assert not (tmp_path / "o").exists()


def test_summary_has_the_machine_loads_and_strength(package):
    """SPEC §4b contract for scripts: machine, loads, strength (one entry per distinct gear)."""
    out = package
    s = json.loads((out / "summary.json").read_text())
    m = s["machine"]
    # seed example: 135 mm/s at S0 = 180 mm -> 45 r/min, 90 plants/min; picker 6 x 15 = 90
    assert m["carrier_rpm"] == pytest.approx(45.0, abs=1e-9)
    assert m["plants_per_min_per_row"] == pytest.approx(90.0, abs=1e-9)
    assert m["picker_plants_per_min_per_row"] == pytest.approx(90.0, abs=1e-9)
    assert m["speed_chain_ok"] is True
    loads = s["loads"]
    for k in ("carrier_torque_peak_Nm", "carrier_torque_rms_Nm", "crank_torque_peak_Nm", "power_W"):
        assert isinstance(loads[k], float) and math.isfinite(loads[k])
    assert loads["carrier_torque_peak_Nm"] >= loads["carrier_torque_rms_Nm"] > 0
    assert [g["name"] for g in s["strength"]] == ["sun", "planet", "idler"]
    for g in s["strength"]:
        assert set(g) >= {"name", "root_stress_max_MPa", "contact_stress_max_MPa", "safety_bending",
                          "safety_contact", "weakest_tooth"}
        assert 0 <= g["weakest_tooth"] < g["teeth"]
        assert g["safety_bending_without_Y_M"] * g["root_stress_max_MPa"] == pytest.approx(500.0, rel=1e-5)
        assert g["safety_bending"] <= g["safety_bending_without_Y_M"]
        assert g["life_hours"] is None or g["life_hours"] > 0
    report = (out / "report.md").read_text()
    assert "## Machine: speed chain, loads, gear strength" in report and "weakest tooth" in report
    for f in ("machine/machine.json", "machine/loads.csv", "machine/torque.png", "machine/stress.png",
              "machine/teeth.csv", "machine/safety_vs_soil.png",
              "machine/handover.json", "machine/handover.glb", "machine/handover.png",
              "machine/handover.gif"):
        assert (out / f).is_file()
    ho = s["handover"]
    # every planter part (14 + the duckbill's 26 instances per beak: cam, roller, lever, two
    # jaws, two fixing plates, four stub hinge pins, pivot pin, roller axle, return spring,
    # and the drive's rod, yoke, two links and eight pins) against every
    # picker part (8 and the 6 joint pins A-F), and the distributor's 10 (turntable, cups,
    # floor, frame, 6 funnels) against both
    planter, picker = 14 + 2 * 26, 8 + 6
    assert ho["check"]["clean"] is True
    assert ho["check"]["pairs"] == planter * picker + 10 * (planter + picker)
    # check/check.json lists that sweep ("machine") and the distributor's parts against each
    # other in 3-D ("distributor": 45 pairs of its 10 parts, the cups in the turntable joined)
    check = json.loads((out / "check" / "check.json").read_text())
    swept = [p["mechanism"] for p in check["pairs"]]
    assert swept.count("machine") == ho["check"]["pairs"] and swept.count("distributor") == 44
    assert {"machine", "distributor"} <= {s["mechanism"] for s in check["sweeps"]}
    assert check["clean"] is True and not check["collisions"]
    assert len(ho["pots"]) == 6 and all(p["ok"] for p in ho["pots"])
    assert sorted(p["beak_pass"] for p in ho["pots"]) == list(range(1, 7))
    assert ho["drop_point_mm"][1] - ho["receive_point_mm"][1] == pytest.approx(510.0, abs=1e-3)
    assert ho["distributor"]["phase_locked"] is True
    lead, lag = ho["distributor"]["phase_budget_carrier_deg"]
    assert lead < -1.0 and lag > 1.0


def test_loads_csv_read_back_is_the_machine_loads(package):
    """machine/loads.csv, parsed from disk: its torque columns give the peaks and RMS that
    summary.json reports, its mesh forces the mesh peaks, in a full carrier turn (deg)."""
    import csv as csv_module
    out = package
    with open(out / "machine" / "loads.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv_module.DictReader(fh))
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    loads = json.loads((out / "summary.json").read_text())["loads"]
    turn = col["carrier_turn_deg"]
    assert turn[0] == 0.0 and np.all(np.diff(turn) > 0) and turn[-1] < 360.0
    T = col["carrier_torque_Nm"]
    assert np.abs(T).max() == pytest.approx(loads["carrier_torque_peak_Nm"], rel=1e-5)
    assert np.sqrt(np.mean(T ** 2)) == pytest.approx(loads["carrier_torque_rms_Nm"], rel=1e-4)
    assert np.abs(col["crank_torque_Nm"]).max() == pytest.approx(loads["crank_torque_peak_Nm"],
                                                               rel=1e-5)
    for m in loads["meshes"]:
        assert np.abs(col[f"{m['name']}_Fn_N"]).max() == pytest.approx(m["F_n_peak_N"], rel=1e-5)
    soil = json.loads((out / "summary.json").read_text())["soil"]
    assert col["soil_axial_N"].max() == pytest.approx(soil["axial_peak_N"], rel=1e-5)
    assert col["soil_lateral_N"].max() == pytest.approx(soil["lateral_peak_N"], rel=1e-5)
    assert col["soil_depth_mm"].max() == pytest.approx(soil["depth_max_mm"], rel=1e-5)
    assert turn[col["soil_axial_N"].argmax()] == pytest.approx(soil["axial_peak_turn_deg"], abs=1e-3)
    # power = torque x carrier speed (45 r/min for the seed: 135 mm/s at S0 = 180 mm)
    omega = 45.0 * 2 * np.pi / 60.0
    assert np.allclose(col["carrier_power_W"], T * omega, rtol=1e-4, atol=1e-4)


def test_safety_curve_plot_is_the_summary_table(package, tmp_path):
    """machine/safety_vs_soil.png exists and is the drawing of summary.json's soil.safety_curve:
    redrawn from the rows as written, it has the same bytes; the curve spans the documented
    range and contains the build's own soil, whose row is the build's rating."""
    from export.plots.machine import plot_safety_curve, safety_curve_points
    out = package
    s = json.loads((out / "summary.json").read_text())
    soil, rows = s["soil"], s["soil"]["safety_curve"]
    png = out / "machine" / "safety_vs_soil.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    redrawn = tmp_path / "redrawn.png"
    plot_safety_curve(redrawn, rows, target=1.5, application_factor=1.5,
                      soil_name=soil["model"]["name"], cone_index=soil["model"]["cone_index_MPa"],
                      reference_depth=soil["model"]["reference_depth_mm"],
                      spring=s["duckbill_spring"])
    assert redrawn.read_bytes() == png.read_bytes()
    q = [r["cone_index_MPa"] for r in rows]
    assert q[0] == 0.05 and q[-1] == 2.0 and q == sorted(q) and 0.1 in q
    points = safety_curve_points(rows)
    assert set(points) == {(g, k) for g in ("sun", "planet", "idler") for k in ("S_F", "S_H")}
    own = rows[q.index(0.1)]
    for g in s["strength"]:
        assert own["gears"][g["name"]]["safety_bending"] == g["safety_bending"]
        assert own["gears"][g["name"]]["safety_contact"] == g["safety_contact"]
        # the curve falls with soil strength
        ys = points[(g["name"], "S_H")][1]
        assert all(a > b for a, b in zip(ys, ys[1:]))
    # the spring's margin on the same soils: its panel's points are the table's, and at the
    # build's own soil (the one it was designed for) they are the spring section's figures
    from export.plots.machine import spring_curve_points
    pts = spring_curve_points(rows)
    assert pts["cone_index_MPa"] == q
    sp = s["duckbill_spring"]
    spring_own = own["duckbill_spring"]
    for key in ("contact_force_min_N", "contact_force_min_fast_N", "jump_speed_factor",
                "hertz_max_MPa"):
        assert spring_own[key] == pytest.approx(sp[key], rel=1e-5), key
    assert spring_own["hertz_safety"] == pytest.approx(sp["hertz_limit_MPa"] / sp["hertz_max_MPa"],
                                                       rel=1e-5)
    assert spring_own["ok"] is (sp["contact_force_min_fast_N"] >= sp["min_contact_force_N"] - 1e-6
                                and sp["jump_speed_factor"] >= sp["speed_factor"]
                                and sp["hertz_max_MPa"] <= sp["hertz_limit_MPa"])
    for key in ("contact_force_min_fast_N", "hertz_safety"):
        assert [r["duckbill_spring"][key] for r in rows] == pts[key]
    # a firmer soil presses the roller harder on the cam: the Hertz safety falls
    hs = pts["hertz_safety"]
    assert all(a >= b for a, b in zip(hs, hs[1:])) and hs[-1] < hs[0]
    assert soil["axial_peak_N"] > soil["lateral_peak_N"] > 0
    assert soil["model"]["cohesion_kPa"] == pytest.approx(2.46, abs=0.005)
    for g in s["strength"]:
        assert set(g) >= {"life_hours", "alternating_bending", "load_reversal_deg", "Y_M_min"}
        assert g["alternating_bending"] is True and g["load_reversal_deg"]
