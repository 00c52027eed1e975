"""Seed 001's picker criteria (issue 24): tray tilt, e range, throw, gripping window, insertion."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from export.config import build_config
from export.pipeline.context import BuildContext
from export.pipeline.examples import example_text
from export.pipeline.picker import stage_picker
from export.report.build import picker_section
from geargen.config import parse_toml
from linkage.picker import cycle_crank_angles, design_picker, picker_kinematics
from linkage.picker_config import PickerCriteriaConfig, picker_config
from linkage.picker_criteria import (e_range, grip_window, picked_cell_floor, rocker_range,
                                     throw_motion, tray_tilt)


def seed_cfg(**picker):
    cfg = parse_toml(example_text("seed"))
    cfg["picker"].update(picker)
    return cfg


def test_tray_tilt_reproduces_seed_001_section_2_1():
    c = PickerCriteriaConfig()
    assert c.tray_cog_height == (30.15, 69.25)                 # seed 001 §2.1 (measured)
    t = tray_tilt(50.0, c.tray_cog_height[1], c.tray_support_distance, c.tray_support_height,
                  45.0, c.tray_cell_bottom, 40.0)
    # printed to 0.01 deg (alpha, tipping) and 0.1 deg (falling): half a unit of the last digit
    assert t.alpha == pytest.approx(31.25, abs=0.005)
    assert t.tip_limit == pytest.approx(58.75, abs=0.005)
    assert t.fall_limit == pytest.approx(75.3, abs=0.05)
    assert t.ok and t.limit == t.tip_limit and t.margin == pytest.approx(8.75, abs=0.005)


@settings(max_examples=60, deadline=None)
@given(h=st.floats(20, 150), l_rt=st.floats(30, 300), l_tq=st.floats(-10, 10),
       top=st.floats(20, 60), frac=st.floats(0.1, 0.95), depth=st.floats(20, 80))
def test_tray_tilt_limits_against_a_direct_static_check(h, l_rt, l_tq, top, frac, depth):
    """The tray turned by beta: O passes over R exactly at the tipping limit; the downhill
    cell wall turns below the horizontal exactly at the falling limit (friction 0)."""
    t = tray_tilt(40.0, h, l_rt, l_tq, top, frac * top, depth)

    def o_beyond_r(beta):                   # horizontal position of O downhill of R (> 0: tips)
        b = math.radians(beta)
        up, normal = np.array([math.cos(b), math.sin(b)]), np.array([-math.sin(b), math.cos(b)])
        O = l_rt * up + (h - l_tq) * normal                  # R at the origin, +x uphill
        return -O[0]

    def wall_below_horizontal(beta):        # downhill wall, cell floor -> mouth, points down
        b = math.radians(beta)
        axis = np.array([-math.sin(b), math.cos(b)])         # cell axis out of the tray
        downhill = np.array([-math.cos(b), -math.sin(b)])
        th = math.atan2(0.5 * (top - frac * top), depth)
        return (math.cos(th) * axis + math.sin(th) * downhill)[1] < 0

    for eps in (-1e-6, 1e-6):
        assert (o_beyond_r(t.tip_limit + eps) > 0) == (eps > 0)
        assert wall_below_horizontal(t.fall_limit + eps) == (eps > 0)


def test_e_range_formula_reproduces_seed_eq_2():
    """Seed 001 eq. 2 with the j and m its printed range implies (j = 195.2 cos 50)."""
    i, k = e_range(125.47, 108.5, 50.0)
    assert i == pytest.approx(195.2, abs=0.05) and k == pytest.approx(303.7, abs=0.05)


def test_e_range_on_the_seed_design():
    d = design_picker(picker_config(seed_cfg()))
    K = picked_cell_floor(d, 40.0, 30.0)
    # K lies on the rail line through E and G, 10 mm beyond the claw tip
    G, E = np.array(d.G_pick), np.array(d.E_pick)
    assert np.hypot(*(K - G)) == pytest.approx(10.0, abs=1e-9)
    (ax, ay), (bx, by) = G - E, K - E
    assert abs(ax * by - ay * bx) < 1e-6
    r = rocker_range(d, 40.0, 30.0)
    assert r.m == pytest.approx(d.g + 10.0, abs=1e-9)
    assert r.j == pytest.approx(abs(K[1]), abs=1e-12)
    assert r.i == pytest.approx(r.j / math.cos(math.radians(50)), rel=1e-12)
    assert r.ok and r.i < 210.0 < r.k


@pytest.mark.parametrize("rpm, printed", [(15, 0.194), (20, 0.146), (25, 0.117)])
def test_gripping_window_at_90_120_150_per_min(rpm, printed):
    """Issue 24's figures were counted on the 720-sample motion.csv: within one sample step."""
    d = design_picker(picker_config(seed_cfg(speed_rpm=float(rpm))))
    assert d.throughput == pytest.approx(6 * rpm)
    w = grip_window(d, 2.0, 0.12)
    assert w.duration == pytest.approx(printed, abs=d.period / 720)
    # an independent dense count on the cycle's samples
    m = picker_kinematics(d, cycle_crank_angles(d, 200000))
    inside = np.hypot(*(m.G - np.array(d.G_pick)).T) <= 2.0
    assert w.duration == pytest.approx(inside.sum() * d.period / 200000, abs=2 * d.period / 200000)
    assert w.start < d.pick_time < w.end
    assert w.ok == (rpm < 25)                # the 0.12 s stroke no longer fits at 150/min


def test_throw_motion_is_the_kinematics_at_the_dead_point():
    d = design_picker(picker_config(seed_cfg()))
    th = throw_motion(d, 1.0, 980.665)
    assert abs(th.vx) < 1e-9 and abs(th.vy) < 1e-9
    assert (th.ax, th.ay) == pytest.approx((568.315, 471.081), abs=1e-3)   # issue 24's figures
    assert th.ok
    assert not throw_motion(d, 1.0, 500.0).ok


def _stage(cfg, tmp_path):
    ctx = BuildContext(config=cfg, folder=tmp_path, settings=build_config(cfg))
    return stage_picker(ctx)


def test_a_tray_the_pots_tip_out_of_is_a_missed_row_naming_the_figure(tmp_path):
    """A tray whose loaded centre of gravity is high (seedlings 300 mm tall): it tips over its
    rod at 42 deg, below the 50 deg tray angle."""
    res = _stage(seed_cfg(tray_cog_height=[30.15, 125.0]), tmp_path)
    rows = [v for v in res.verdicts if v.id == "picker.tray_tilt"]
    assert len(rows) == 1 and not rows[0].passed
    assert "Fig. 8" in rows[0].text and "MISSED" in rows[0].text
    c = res.sections["picker"]["criteria"]["tray_tilt"]
    assert rows[0].figure == pytest.approx(50.0) and rows[0].limit == pytest.approx(c["tip_limit_deg"])
    assert c["tip_limit_deg"] < 50.0 and not c["ok"] and c["governing"].startswith("tipping")
    md = picker_section(res)
    assert "| picker.tray_tilt | seed 001 §2.1, Fig. 8 |" in md and "**MISSED**" in md


def test_the_seed_meets_every_criterion(tmp_path):
    res = _stage(seed_cfg(), tmp_path)
    crit = {v.id: v for v in res.verdicts if v.text.startswith("picker.")}
    assert sorted(crit) == ["picker.grip_window", "picker.needle_insertion", "picker.rocker_e",
                            "picker.throw_horizontal", "picker.tray_tilt"]
    assert all(v.passed for v in crit.values())
    lo, hi = crit["picker.needle_insertion"].limit
    assert lo <= crit["picker.needle_insertion"].figure == 30.0 <= hi
    c = res.sections["picker"]["criteria"]
    assert c["needle_insertion"]["insertion_mm"] == 30.0
    assert c["grip_window"]["duration_s"] == pytest.approx(0.1955, abs=5e-4)
