"""One pot for the whole machine ([seedling], SPEC §1c) and the carrier's sense."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from export.build import default_config
from export.config import build_config
from geargen.config import Table
from geargen.errors import ConfigError
from linkage.seedling_config import Seedling, seedling_from_table


def test_default_machine_takes_the_default_pot():
    """The seed case's tray, claws, guide and beak take seed 000's 128-cell pot."""
    from linkage.duckbill import check_pot_fits_beak
    b = build_config(default_config())
    s = b.planter.seedling
    assert s == Seedling()
    assert b.check.tray_cell == s.top_diameter and b.check.tray_depth == s.height
    assert (b.check.seedling_diameter, b.check.seedling_height) == (s.canopy_diameter,
                                                                     s.plant_height)
    assert b.machine.seedling_mass == s.mass
    assert max(b.parts.picker.claw_width, b.parts.picker.claw_thickness) < b.check.tray_cell
    assert b.picker.claw_pitch >= b.check.tray_cell + b.check.tray_wall
    assert b.check.insertion < s.height and b.machine.guide_width >= s.top_diameter
    need = math.degrees(check_pot_fits_beak(b.planter.duckbill, b.planter.case, s))
    assert 0 < need <= b.planter.duckbill.max_jaw_angle


@pytest.mark.parametrize("tables, key, other", [
    ({"check__tray_cell": 28.0}, "check.tray_cell", "seedling.top_diameter"),
    ({"seedling__top_diameter": 36.0, "check__tray_cell": 33.0}, "check.tray_cell",
     "seedling.top_diameter"),
    ({"seedling__top_diameter": 42.0}, "machine.guide_width", "seedling.top_diameter"),
    ({"check__tray_depth": 35.0}, "check.tray_depth", "seedling.height"),
    ({"parts__picker": None}, "parts.picker.claw_width", "seedling.top_diameter"),
    ({"picker__claw_pitch": 30.0}, "picker.claw_pitch", "check.tray_cell"),
    ({"machine__guide_width": 25.0}, "machine.guide_width", "seedling.top_diameter"),
    ({"seedling__top_diameter": 60.0, "check__tray_cell": 60.0, "machine__guide_width": 60.0,
      "planter__duckbill": {"max_jaw_angle": 15.0}},
     "seedling.top_diameter", "planter.duckbill.max_jaw_angle"),
    ({"seedling__top_diameter": 44.0, "seedling__bottom_diameter": 44.0, "check__tray_cell": 44.0,
      "machine__guide_width": 44.0}, "seedling.bottom_diameter", "planter.beak.length"),
])
def test_a_pot_too_big_is_exit_2_naming_both_keys(tables, key, other):
    cfg = default_config()
    for path, value in tables.items():
        table, k = path.split("__")
        if value is None:                           # the claw finger wider than the cell
            cfg["parts"]["picker"]["claw_width"] = 31.0
            continue
        cfg.setdefault(table, {})[k] = value
    with pytest.raises(ConfigError) as e:
        build_config(cfg)
    assert e.value.key == key and other in str(e.value)


def test_a_pot_too_big_on_the_command_line(tmp_path, capsys):
    from export.cli import main
    from tests.helpers import EXAMPLES
    # the tray follows the pot; the guide (40 mm) does not take a 42 mm one
    text = (EXAMPLES / "seed.toml").read_text().replace("top_diameter = 30.0", "top_diameter = 42.0")
    path = tmp_path / "c.toml"
    path.write_text(text)
    out = tmp_path / "out"
    code = main(["build", str(path), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and not out.exists()
    assert "machine.guide_width" in err and "seedling.top_diameter = 42 mm" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_seedling_reader_ranges():
    assert seedling_from_table(Table({}, "seedling")) == Seedling()
    for data, key in (({"bottom_diameter": 35.0}, "seedling.bottom_diameter"),
                      ({"plant_height": 30.0}, "seedling.plant_height"),
                      ({"mass": -1.0}, "seedling.mass"), ({"typo": 1}, "seedling.typo")):
        with pytest.raises(ConfigError) as e:
            seedling_from_table(Table(data, "seedling"))
        assert e.value.key == key


def test_the_duckbill_pot_keys_moved_to_seedling():
    cfg = default_config()
    cfg["planter"]["duckbill"] = {"pot_diameter": 30.0}
    with pytest.raises(ConfigError) as e:
        build_config(cfg)
    assert e.value.key == "planter.duckbill.pot_diameter" and "seedling.top_diameter" in str(e.value)


# --------------------------------------------------------------------------- carrier sense
def test_both_senses_trace_one_soil_frame_curve():
    """Simulated in time with the machine's travel (along d for ccw, along -d for cw), both
    senses' soil-frame paths are one curve: every cw point within 1e-9 mm of the ccw curve."""
    from linkage.planter import DesignBatch, planter_pose
    b = build_config(default_config())
    design, case = b.planter.design, b.planter.case
    batch, law = DesignBatch.of(design), design.law()
    d = np.asarray(case.travel_direction, float)
    d /= np.linalg.norm(d)
    v = 135.0                                              # mm/s, any
    omega = 2 * math.pi * v / case.S0                      # carrier rad/s
    t = np.linspace(0.0, case.S0 / v, 721)                 # one carrier turn
    from scipy.optimize import brentq

    def chi_of_Phi(P):                                     # Phi(chi) = P, P in (-2pi, 2pi)
        return brentq(lambda c: float(law.phi(np.array([c]))[0]) - P, -2.5 * math.pi,
                      2.5 * math.pi, xtol=1e-15)

    def soil_path(sense):
        chi = np.array([chi_of_Phi(sense * omega * tt) for tt in t])
        tip = planter_pose(batch, case.planting_point, chi).tip[0]
        travel = sense * v * t[:, None] * d                # the machine's displacement
        return tip + travel

    def ccw_curve(c):
        p = planter_pose(batch, case.planting_point, np.array([c]))
        return p.tip[0, 0] + case.S0 * p.Phi[0, 0] / (2 * math.pi) * d

    cw = soil_path(-1)
    worst = 0.0
    for k, q in enumerate(cw):
        c0 = chi_of_Phi(-omega * t[k]) + 0.01              # a start near the matching point
        # the nearest point of the ccw curve: where (curve - q) is normal to it
        normal = lambda c: float(np.dot(ccw_curve(c) - q, ccw_curve(c + 1e-6) - ccw_curve(c - 1e-6)))  # noqa: E731
        c = brentq(normal, c0 - 0.03, c0 + 0.03, xtol=1e-15)
        worst = max(worst, float(np.linalg.norm(ccw_curve(c) - q)))
    assert worst < 1e-9


def test_the_release_clearance_differs_between_the_senses():
    """The same curve, but the open jaws leave by the other side: the seed design's figures."""
    from linkage.duckbill import design_duckbill
    from linkage.duckbill_config import DuckbillSpec
    from linkage.process import planting_process
    b = build_config(default_config())
    cfg = b.planter
    out = {}
    for sense in ("cw", "ccw"):
        case = replace(cfg.case, carrier_sense=sense)
        d = design_duckbill(DuckbillSpec(), cfg.design, case, seedling=cfg.seedling)
        out[sense] = planting_process(cfg.design, case, d, cfg.seedling)
    assert out["cw"].bottom_depth == pytest.approx(out["ccw"].bottom_depth, abs=1e-9)
    assert out["cw"].depth == pytest.approx(98.64, abs=0.01)        # released near the bottom
    assert out["ccw"].depth == pytest.approx(36.41, abs=0.01)       # released on the way up
    assert out["cw"].released_pot_clearance == pytest.approx(-5.73, abs=0.01)
    assert out["ccw"].released_pot_clearance == pytest.approx(-2.22, abs=0.01)
