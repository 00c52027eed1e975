"""`geargen picker` and `geargen example picker` end to end (in-process)."""
import json

import pytest

from export.cli import main
from export.pipeline.examples import example_text
from geargen.config import Table, parse_toml
from linkage.picker import design_picker
from linkage.picker_config import picker_config_from_table

REQUIRED = ["a", "b", "c", "d", "f1", "f2", "alpha1", "F", "beta0", "transmission_angle", "K",
            "psi", "pick_time", "throughput"]


def write(tmp_path, text, name="p.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


def test_example_prints_seed_picker(capsys):
    assert main(["example", "picker"]) == 0
    text = capsys.readouterr().out
    assert text == example_text("picker")
    d = design_picker(picker_config_from_table(Table(parse_toml(text)["picker"], "picker")))
    assert (d.a, d.b, d.d) == pytest.approx((116.673, 624.539, 635.343), abs=0.01)
    assert d.pick_time == pytest.approx(2.0) and d.throughput == pytest.approx(90.0)


def test_json_output(tmp_path, capsys):
    cfg = write(tmp_path, example_text("picker"))
    assert main(["picker", cfg, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for k in REQUIRED:
        assert k in out
    assert out["f1"] == pytest.approx(386.21, abs=0.005)
    assert out["f2"] == pytest.approx(274.14, abs=0.005)
    assert out["alpha1"] == pytest.approx(130.0, abs=1e-6)
    assert out["transmission_angle"] == pytest.approx([44.0, 90.0], abs=1e-6)
    assert out["pick_time"] == pytest.approx(2.0, abs=1e-6)
    assert out["throughput"] == pytest.approx(90.0)
    assert out["dead_points"]["pick"]["speed_G"] < 1e-9
    assert out["dead_points"]["throw"]["speed_G"] < 1e-9


def test_printed_linkage_forward(tmp_path, capsys):
    cfg = write(tmp_path, "[picker]\na = 116.7\nb = 625.8\nc = 165\nd = 636.5\ne = 210\n"
                          "alpha0 = 50\ng = 120\nspeed_rpm = 15\n")
    assert main(["picker", cfg, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["psi"] == pytest.approx(90.03, abs=0.005)
    assert out["K"] == pytest.approx(1.0002, abs=0.00005)
    assert out["transmission_angle"][0] == pytest.approx(43.96, abs=0.005)


def test_output_folder_deterministic(tmp_path, capsys):
    cfg = write(tmp_path, example_text("picker").replace("samples = 720", "samples = 120"))
    out1, out2 = tmp_path / "o1", tmp_path / "o2"
    assert main(["picker", cfg, "-o", str(out1)]) == 0
    assert main(["picker", cfg, "-o", str(out2)]) == 0
    names = sorted(p.name for p in out1.iterdir())
    assert names == ["motion.csv", "path.png", "picker.json", "speed_accel.png",
                     "transmission_angle.png"]
    for n in names:
        assert (out1 / n).read_bytes() == (out2 / n).read_bytes(), n
    assert (out1 / "path.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((out1 / "picker.json").read_text())
    assert data["a"] == pytest.approx(116.673, abs=0.001)
    # a second run into a non-empty folder needs --force
    assert main(["picker", cfg, "-o", str(out1)]) == 2
    assert main(["picker", cfg, "-o", str(out1), "--force"]) == 0


BASE = "[picker]\nc = 165\npsi = 90\ngamma_min = 44\ne = 210\ng = 120\nspeed_rpm = 15\n"


@pytest.mark.parametrize("extra, key, words", [
    ("f1 = 334\nf2 = 274\n", "picker.f2", "off by +30.123 mm"),
    ("alpha0 = 50\nf1 = 334\n", "picker.f1", "off by -52.2109 mm"),
    ("alpha0 = 50\ngamma_min_typo = 3\n", "picker.gamma_min_typo", "unknown key"),
    ("alpha0 = 200\n", "picker.alpha0", "in (0, 180)"),
    ("alpha0 = 50\nclaws = 2.5\n", "picker.claws", "an integer"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, extra, key, words):
    cfg = write(tmp_path, BASE + extra)
    assert main(["picker", cfg, "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    err = cap.err.strip()
    assert "\n" not in err and key in err and words in err and "Traceback" not in err


@pytest.mark.parametrize("text, key", [
    ("[picker]\nc = 165\npsi = 90\ngamma_min = 46\ne = 210\nalpha0 = 50\ng = 1\nspeed_rpm = 15\n",
     "picker.gamma_min"),
    ("[picker]\nc = 165\npsi = 90\ngamma_min = 30\nK = 2\ne = 210\nalpha0 = 50\ng = 1\n"
     "speed_rpm = 15\n", "picker.gamma_min"),
    ("[picker]\na = 116.7\nb = 625.8\nc = 165\nd = 436.5\ne = 210\nalpha0 = 50\ng = 1\n"
     "speed_rpm = 15\n", "picker.d"),
    ("[picker]\na = 116.7\nb = 625.8\nc = 165\nd = 636.5\npsi = 90\ne = 210\nalpha0 = 50\n"
     "g = 1\nspeed_rpm = 15\n", "picker.psi"),
    ("[planter]\nL1 = 114\n", "picker"),
])
def test_infeasible_refused(tmp_path, capsys, text, key):
    assert main(["picker", write(tmp_path, text)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"geargen: error: {key}") and "nan" not in err.lower()


def test_other_tables_ignored(tmp_path, capsys):
    cfg = write(tmp_path, example_text("picker") + "\n[planter]\nanything = 1\n[gears]\nm = 2\n")
    assert main(["picker", cfg, "--json"]) == 0
    out = capsys.readouterr().out
    assert "NaN" not in out and json.loads(out)["throughput"] == 90.0


def test_transmission_verdict_is_the_requirement_not_the_design_against_itself():
    """The build's row compares the cycle's minimum with the config's gamma_min: the seed
    picker (gamma_min 44 deg, synthesised to it) passes; asking 1 deg more fails, naming both."""
    from export.pipeline.picker import motion_of, transmission_verdict
    from export.report.picker import picker_summary
    cfg = picker_config_from_table(Table(parse_toml(example_text("picker"))["picker"], "picker"))
    design = design_picker(cfg)
    summary = picker_summary(design, motion_of(design, cfg.samples))
    gmin = summary["transmission_angle"][0]
    assert cfg.gamma_min == 44.0 and gmin == pytest.approx(44.0, abs=1e-6)
    v = transmission_verdict(summary, cfg.gamma_min)
    assert v.passed and "44.00 deg" in v.text and "gamma_min 44 deg" in v.text and v.why is None
    assert v.id == "picker.transmission_angle" and (v.figure, v.limit) == (gmin, 44.0)
    v = transmission_verdict(summary, gmin + 1.0)
    assert not v.passed and f"gamma_min {gmin + 1.0:g} deg" in v.text
    assert v.why == f"picker transmission angle 44.0 deg < gamma_min {gmin + 1.0:g} deg"
    v = transmission_verdict(summary, None)       # a, b, c, d given: the 40 deg floor
    assert v.passed and "the transmission-angle floor 40 deg" in v.text and v.limit == 40.0


def test_a_picker_with_a_24_degree_transmission_angle_fails():
    """Issue 28: a crank-rocker given by its lengths, whose transmission angle dips to 24 deg,
    fails the floor of 40 deg (no gamma_min asked), with its figure; gamma_min 30 asked does
    not lower the floor."""
    from export.pipeline.picker import TRANSMISSION_ANGLE_MIN, transmission_verdict
    summary = {"transmission_angle": [24.0, 70.0], "transmission_angle_sampled": [24.0, 70.0]}
    for required in (None, 30.0):
        v = transmission_verdict(summary, required)
        assert not v.passed and TRANSMISSION_ANGLE_MIN == 40.0 and (v.figure, v.limit) == (24.0, 40.0)
        assert v.why == "picker transmission angle 24.0 deg < the transmission-angle floor 40 deg"


def test_motion_csv_is_the_linkage_read_back(tmp_path):
    """picker/motion.csv from disk: on every row the joints keep the design's link lengths
    (crank, coupler, rocker, E on the rocker, the claw tip g from E on the line to F),
    and its velocities are the positions' central differences in t."""
    import csv
    import numpy as np
    text = example_text("picker")
    cfg = write(tmp_path, text)
    assert main(["picker", cfg, "-o", str(tmp_path / "o")]) == 0
    with open(tmp_path / "o" / "motion.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    d = design_picker(picker_config_from_table(Table(parse_toml(text)["picker"], "picker")))
    P = {k: np.column_stack([col[k + "x"], col[k + "y"]]) for k in ("B", "C", "E", "G")}
    length = lambda v: np.hypot(v[:, 0], v[:, 1])                     # noqa: E731
    tol = 1e-6 * d.d                                                  # the file's 9 digits
    assert np.allclose(length(P["B"] - [d.d, 0.0]), d.a, atol=tol)
    assert np.allclose(length(P["C"]), d.c, atol=tol)
    assert np.allclose(length(P["C"] - P["B"]), d.b, atol=tol)
    assert np.allclose(length(P["E"]), d.e, atol=tol)
    EG, EF = P["G"] - P["E"], np.asarray(d.F) - P["E"]
    assert np.allclose(length(EG), d.g, atol=tol)
    assert np.allclose((EG[:, 0] * EF[:, 1] - EG[:, 1] * EF[:, 0]) / length(EF), 0, atol=tol)
    assert np.all((EG * EF).sum(axis=1) < 0)                          # beyond E, away from F
    t = col["t"]
    dt = t[1] - t[0]
    assert np.allclose(np.diff(t), dt, rtol=1e-6)
    for axis in "xy":                                 # one period, sampled uniformly: periodic
        g = col["G" + axis]
        fd = (np.roll(g, -1) - np.roll(g, 1)) / (2 * dt)
        scale = np.abs(col["vG" + axis]).max()
        assert np.allclose(fd[1:-1], col["vG" + axis][1:-1], atol=2e-3 * scale), axis
