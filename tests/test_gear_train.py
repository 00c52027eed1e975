"""The planter's five-gear train and the ``geargen gears`` command."""
import json
import math

import numpy as np
import pytest

from export.cli import main
from geargen.config import Table
from geargen.errors import ConfigError
from geargen.gear_config import gear_config_from_table
from geargen.pitch import sun_pitch_curve, idler_pitch_curve
from geargen.rack import RackCutter
from geargen.train import build_train
from linkage.planter import DesignBatch, planter_pose


@pytest.fixture(scope="module")
def seed_train():
    from tests.helpers import SEED_DESIGN
    law = SEED_DESIGN.law()
    return SEED_DESIGN, build_train(law, SEED_DESIGN.center_distance, RackCutter(1.5),
                                    math.radians(SEED_DESIGN.psi_a), poses_per_pitch=3)


def test_seed_train_sizes_and_meshes(seed_train):
    design, train = seed_train
    sz = train.pair.sizing
    assert sz.teeth == 38                                   # nearest integer at m = 1.5
    assert sz.module == pytest.approx(1.496679, abs=1e-6)
    assert sz.center_distance == 57.0
    assert sz.nearest_standard_module == 1.5
    assert len(train.verification) == 4
    for v in train.verification:
        assert v.max_overlap_area <= v.overlap_tolerance
        assert v.ok
        assert v.max_transmission_error < 1e-4
    assert train.pair.sun.undercut_flanks == 0 and train.pair.idler.undercut_flanks == 0


def test_train_contacts_on_carrier_line_and_agree_with_planter_model(seed_train):
    design, train = seed_train
    law, a = train.law, train.center_distance
    for chi in (0.0, 0.7, 2.9, 5.1):
        tp = train.pose(chi)
        # the pitch points of each mesh coincide in the world
        for ga, gb, pa in (("sun", "idler1", chi), ("planet1", "idler1", chi + math.pi),
                           ("sun", "idler2", tp.chi2), ("planet2", "idler2", tp.chi2 + math.pi)):
            sa = sun_pitch_curve(law, a, np.array([pa]))
            ia = idler_pitch_curve(law, a, np.array([pa]))
            pA = tp.poses[ga].apply(sa.xy)
            pB = tp.poses[gb].apply(ia.xy * np.array([1.0, -1.0]))      # idler body is mirrored
            assert np.allclose(pA, pB, atol=1e-9)
        # planet-1 rotation follows Phi - beta (the planting-arm angle) up to a constant
        pose = planter_pose(DesignBatch.of(design), (65.5, -278.0), np.array([chi]), law)
        arm = float(pose.arm_angle[0, 0]) if np.ndim(pose.arm_angle) == 2 else float(pose.arm_angle[0])
        const = tp.poses["planet1"].rotation - arm
        if chi == 0.0:
            const0 = const
        assert math.remainder(const - const0, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_installation_report(seed_train):
    _, train = seed_train
    ins = train.installation()
    assert set(ins["gears"]) == {"sun", "idler1", "planet1", "idler2", "planet2"}
    assert ins["carrier_deg"] == pytest.approx(-54.61)
    assert ins["gears"]["sun"]["rotation_deg"] == pytest.approx(360 - 54.61)
    assert ins["meshes"]["sun-idler1"]["contact_phase"] == pytest.approx(0.0)


def test_gear_config_errors_name_keys():
    with pytest.raises(ConfigError, match="gears.module"):
        gear_config_from_table(Table({"law": "circular", "module": -1, "teeth": 20}, "gears"))
    with pytest.raises(ConfigError, match="gears.size_mode"):
        gear_config_from_table(Table({"law": "circular", "teeth": 20, "size_mode": "x"}, "gears"))
    with pytest.raises(ConfigError, match="gears.colour"):
        gear_config_from_table(Table({"law": "circular", "teeth": 20, "colour": 1}, "gears"))
    with pytest.raises(ConfigError, match="gears.center_distance"):
        gear_config_from_table(Table({"law": "elliptical"}, "gears"))


def test_cli_elliptical_json(tmp_path, capsys):
    from tests.helpers import EXAMPLES
    rc = main(["gears", str(EXAMPLES / "elliptical.toml"), "-o", str(tmp_path / "out"), "--json"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert res["center_distance"] == pytest.approx(31.72636, abs=1e-4)
    assert res["module"] == 1.0 and res["teeth"] == 31
    assert [g["name"] for g in res["gears"]] == ["sun", "idler"]
    for g in res["gears"]:
        assert g["undercut_flanks"] == 0 and g["top_land_min"] > 0.25
        assert (tmp_path / "out" / g["dxf"]).is_file() and (tmp_path / "out" / g["stl"]).is_file()
        assert g["dxf_ok"] and g["stl_ok"]
    mc = res["mesh_check"]
    assert mc["max_overlap_area"] <= mc["overlap_tolerance"]
    assert mc["max_transmission_error"] < 1e-4
    assert mc["min_backlash"] >= 0


def test_cli_circular_undercut_and_bad_input(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[gears]\nlaw = "circular"\nteeth = 6\nbore = 0\nface_width = 4\n')
    # z = 6: every flank undercut, 45 % of its height: written, but not clean (exit 1)
    assert main(["gears", str(cfg), "-o", str(tmp_path / "o6"), "--json"]) == 1
    res = json.loads(capsys.readouterr().out)
    assert [g["undercut_flanks"] for g in res["gears"]] == [12, 12]
    assert not res["clean"] and "> limit 10%" in res["failed"][0]
    bad = tmp_path / "bad.toml"
    bad.write_text('[gears]\nlaw = "lobed"\neccentricity = 0.45\nlobes = 3\ncenter_distance = 40\n')
    assert main(["gears", str(bad), "-o", str(tmp_path / "ob")]) == 2
    assert "concave" in capsys.readouterr().err
    assert not (tmp_path / "ob").exists()


@pytest.mark.slow
def test_cli_planter_full(tmp_path, capsys):
    from tests.helpers import EXAMPLES
    rc = main(["gears", str(EXAMPLES / "planter_gears.toml"), "-o", str(tmp_path / "p"), "--json"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert res["teeth"] == 38 and len(res["mesh_check"]["meshes"]) == 4
    assert res["mesh_check"]["ok"]


def test_cli_outputs_are_deterministic(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[gears]\nlaw = "lobed"\neccentricity = 0.1\nlobes = 2\nmodule = 1.0\n'
                   'teeth = 36\nsize_mode = "keep-module"\nverify_poses_per_pitch = 2\n'
                   'backlash = 0.05\n')
    for name in ("a", "b"):
        assert main(["gears", str(cfg), "-o", str(tmp_path / name)]) == 0
    files = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert {"sun.dxf", "sun.stl", "idler.dxf", "idler.stl", "gears.png", "report.txt",
            "results.json"} == set(files)
    for f in files:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
    res = json.loads((tmp_path / "a" / "results.json").read_text())
    assert res["mesh_check"]["ok"]
    # 0.05 mm backlash: the measured play at the pitch point is about that
    assert res["mesh_check"]["min_backlash"] == pytest.approx(0.05, abs=0.01)


def test_table_law_matches_spline_law(tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    cfg.write_text('[gears]\nlaw = "table"\nmodule = 1.0\ncenter_distance = 40.0\n'
                   'size_mode = "keep-center"\nverify_poses_per_pitch = 2\n'
                   '[gears.table]\nchi = [0, 90, 180, 270]\nphi = [0, 80, 180, 280]\n')
    assert main(["gears", str(cfg), "-o", str(tmp_path / "o"), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["center_distance"] == 40.0
    assert res["mesh_check"]["ok"]
    bad = tmp_path / "bad.toml"
    bad.write_text('[gears]\nlaw = "table"\ncenter_distance = 40.0\n'
                   '[gears.table]\nchi = [0, 90, 180]\nphi = [0, 80]\n')
    assert main(["gears", str(bad), "-o", str(tmp_path / "ob")]) == 2
    assert "gears.table.phi" in capsys.readouterr().err


def test_a_gear_file_that_fails_its_check_is_not_clean(tmp_path, capsys, monkeypatch):
    """The verdict covers the shipped files, not only the meshes: a DXF that fails its
    check prints FILE CHECK FAILED and exits 1."""
    from dataclasses import replace
    import export.formats.gear_files as gear_files
    real = gear_files.check_dxf_file
    monkeypatch.setattr(gear_files, "check_dxf_file",
                        lambda path, rel, rings: replace(real(path, rel, rings), ok=False)
                        if path.name == "sun.dxf" else real(path, rel, rings))
    cfg = tmp_path / "c.toml"
    cfg.write_text('[gears]\nlaw = "lobed"\neccentricity = 0.1\nlobes = 2\nmodule = 1.0\n'
                   'teeth = 36\nsize_mode = "keep-module"\nverify_poses_per_pitch = 2\n')
    assert main(["gears", str(cfg), "-o", str(tmp_path / "g")]) == 1
    out = capsys.readouterr().out
    assert "sun.dxf BAD" in out and "verdict: FILE CHECK FAILED" in out
    res = json.loads((tmp_path / "g" / "results.json").read_text())
    assert res["mesh_check"]["ok"] and not res["clean"]


def _misdraw_gear_dxfs(monkeypatch, module, which, bend):
    """``module.write_gear_dxf`` draws ``bend(gear)`` for the gears ``which(path, gear)``
    names: a drawing that is not the gear it is named for."""
    write = module.write_gear_dxf

    def misdrawn(path, gear, bore):
        return write(path, bend(gear) if which(path, gear) else gear, bore)
    monkeypatch.setattr(module, "write_gear_dxf", misdrawn)


def _turned_half_a_tooth(gear):
    import dataclasses
    c, s = math.cos(math.pi / gear.teeth), math.sin(math.pi / gear.teeth)
    return dataclasses.replace(gear, outline=gear.outline @ np.array([[c, s], [-s, c]]))


def _idler(path, gear) -> bool:
    return gear.role == "idler"


def test_cli_gears_judges_the_written_files_not_the_gears_in_memory(tmp_path, capsys,
                                                                      monkeypatch):
    """A DXF that is not the gear (the idler's outline turned by half a tooth) fails its
    file check, and the meshes, verified on the outlines read back from the files, are
    not verified on it: exit 1, though the gears in memory mesh clean."""
    import export.formats.gear_files as gear_files
    from tests.helpers import EXAMPLES
    _misdraw_gear_dxfs(monkeypatch, gear_files, _idler, _turned_half_a_tooth)
    rc = main(["gears", str(EXAMPLES / "elliptical.toml"), "-o", str(tmp_path / "out"), "--json"])
    res = json.loads(capsys.readouterr().out)
    assert rc == 1 and not res["clean"]
    sun, idler = res["gears"]
    assert sun["dxf_ok"] and sun["stl_ok"] and idler["stl_ok"]
    assert not idler["dxf_ok"] and idler["dxf_boundary_distance"] > 0.1
    # the turned drawing is not this gear: the meshes are not verified on it (no figures)
    assert not res["mesh_check"]["ok"] and res["verified_on"] is None
    assert "idler.dxf" in res["mesh_check"]["not_verified"]
    text = (tmp_path / "out" / "report.txt").read_text()
    assert "meshes NOT verified: idler.dxf" in text and "verdict: MESHES NOT VERIFIED" in text


def test_cli_gears_meshes_the_gears_read_back_from_their_dxfs(tmp_path, capsys, monkeypatch):
    """The idler's DXF drawn 1 % large: a readable drawing whose teeth the sun's cut into.
    The meshes verified on the read-back outlines interfere; in memory they do not."""
    import dataclasses
    import export.formats.gear_files as gear_files
    from tests.helpers import EXAMPLES
    _misdraw_gear_dxfs(monkeypatch, gear_files, _idler,
                       lambda g: dataclasses.replace(g, outline=g.outline * 1.01))
    rc = main(["gears", str(EXAMPLES / "elliptical.toml"), "-o", str(tmp_path / "out"), "--json"])
    res = json.loads(capsys.readouterr().out)
    assert rc == 1 and not res["gears"][1]["dxf_ok"]
    mc = res["mesh_check"]
    assert "read back" in res["verified_on"] and "idler.dxf" in res["verified_on"]
    assert not mc["ok"] and mc["max_overlap_area"] > mc["overlap_tolerance"]


def test_a_shipped_gear_dxf_that_is_not_its_gear_fails_the_build_s_gear_rows(tmp_path,
                                                                             monkeypatch):
    """idler1.dxf drawn turned by half a tooth: the gears row says the meshes are NOT
    verified, and the interference check does not verify them in memory instead."""
    import export.pipeline.parts as parts_stage
    from export.build import build, default_config
    _misdraw_gear_dxfs(monkeypatch, parts_stage, lambda path, gear: path.name == "idler1.dxf",
                       _turned_half_a_tooth)
    config = default_config()
    config["check"]["poses"] = 36
    for table in ("picker", "machine", "distributor", "soil"):  # the planter's rows alone
        del config[table]
    res = build(config, tmp_path / "out", animation=False)
    assert not res.clean
    v = {r["text"]: r["passed"] for r in res.summary["verdicts"]}
    gears_row = [k for k in v if k.startswith("gear meshes")]
    assert gears_row == [f"gear meshes NOT verified: {res.summary['gears']['mesh_check']['not_verified']}"]
    assert v[gears_row[0]] is False and "idler1.dxf" in gears_row[0]
    row = [k for k in v if k.startswith("no interference over a full cycle")]
    assert len(row) == 1 and "NOT verified: planter.gear_mesh (idler1.dxf" in row[0]
    assert v[row[0]] is False
    gear_mesh = json.loads((tmp_path / "out" / "check" / "check.json").read_text())
    assert gear_mesh["checks"]["planter.gear_mesh"]["ok"] is False
    report = (tmp_path / "out" / "report.md").read_text()
    assert "Meshes NOT verified: idler1.dxf" in report
    # nothing collides: the interference section says "NOT verified", not INTERFERENCE
    assert gear_mesh["collisions"] == [] and "Verdict: **NOT verified**" in report
    assert "INTERFERENCE" not in report


def test_cli_gears_with_an_empty_drawing_exits_1_with_no_figure(tmp_path, capsys, monkeypatch):
    """An idler DXF with no outline at all: the file check and the meshes fail (exit 1),
    the figures it has none of are null in results.json (no internal error)."""
    import ezdxf
    import export.formats.gear_files as gear_files
    from tests.helpers import EXAMPLES
    write = gear_files.write_gear_dxf

    def empty(path, gear, bore):
        if gear.role != "idler":
            return write(path, gear, bore)
        doc = ezdxf.new("R2010")
        doc.header["$INSUNITS"] = 4
        doc.saveas(path)
        return path
    monkeypatch.setattr(gear_files, "write_gear_dxf", empty)
    rc = main(["gears", str(EXAMPLES / "elliptical.toml"), "-o", str(tmp_path / "out")])
    assert rc == 1
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    idler = res["gears"][1]
    assert not idler["dxf_ok"] and idler["dxf_boundary_distance"] is None
    assert res["mesh_check"]["not_verified"] and not res["clean"]
    out = capsys.readouterr().out
    assert "idler.dxf BAD (boundary none from the gear)" in out
    assert "verdict: MESHES NOT VERIFIED" in out


def test_cli_gears_fails_an_stl_that_is_not_its_gear(tmp_path, capsys, monkeypatch):
    """The idler's STL written 1 % large: its volume and mid-plane section miss the gear;
    FILE CHECK FAILED and exit 1, the meshes (on the DXFs) still clean."""
    import export.formats.gear_files as gear_files
    from tests.helpers import EXAMPLES
    write = gear_files.write_stl

    def large(path, solid):
        return write(path, solid.scale([1.01, 1.01, 1.0]) if path.name == "idler.stl" else solid)
    monkeypatch.setattr(gear_files, "write_stl", large)
    rc = main(["gears", str(EXAMPLES / "elliptical.toml"), "-o", str(tmp_path / "out")])
    out = capsys.readouterr().out
    assert rc == 1 and "verdict: FILE CHECK FAILED" in out
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    sun, idler = res["gears"]
    assert sun["stl_ok"] and not idler["stl_ok"] and idler["dxf_ok"]
    assert idler["stl_section_distance"] > 0.1 and res["mesh_check"]["ok"]
