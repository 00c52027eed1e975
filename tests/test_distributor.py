"""The guide and rotary distributor's design (issue 24, SPEC §3b)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from export.config import build_config
from export.parts.distributor import file_parts, posed_solids
from export.pipeline.examples import example_text
from geargen import solid_kernel as kernel
from geargen.config import parse_toml
from geargen.errors import ConfigError
from linkage.distributor import (chute_times, cup_count, design_distributor, fall_time,
                                 release_times, with_phase)
from linkage.distributor_config import DistributorConfig
from linkage.seedling_config import Seedling

CLAWS = np.array([-225.0, -135.0, -45.0, 45.0, 135.0, 225.0])
RECEIVE = (14.15, 18.49, 0.0)


def _design(**kw):
    return design_distributor(DistributorConfig(**kw), Seedling(top_diameter=30.0, height=40.0), CLAWS,
                              receive_point=RECEIVE, beak_period=2.0 / 3.0, floor_min=180.0)


def test_speed_chain_one_cup_pitch_per_beak_pass():
    d, paths = _design()
    assert d.omega * d.beak_period == pytest.approx(d.pitch)          # one pitch per pass
    assert d.rpm == pytest.approx(2 * 45.0 / d.cups)                   # carrier 45 r/min
    # consecutive cups, one per pass, the beaks alternating
    t = np.sort([q.t_beak for q in paths])
    assert np.allclose(np.diff(t), d.beak_period, atol=1e-9)
    assert sorted(q.pass_index for q in paths) == list(range(6))
    assert len({q.cup for q in paths}) == 6


def test_cup_count_keeps_the_gap_at_the_least_radius():
    pot, cfg = Seedling(top_diameter=30.0, height=40.0), DistributorConfig()
    n, R = cup_count(pot, cfg, 6)
    chord = 2 * R * math.sin(math.pi / n)
    assert chord == pytest.approx(pot.top_diameter + cfg.cup_clearance + 2 * cfg.cup_wall + cfg.cup_gap)
    assert R >= cfg.min_radius
    assert chord / (2 * math.sin(math.pi / (n - 1))) < cfg.min_radius      # the fewest such cups
    assert cup_count(pot, DistributorConfig(cups=20), 6)[0] == 20


def test_every_outlet_is_over_its_cup_when_the_pot_enters():
    d, paths = _design()
    for q in paths:
        f = next(f for f in d.funnels if f.claw == q.claw)
        mid = 0.5 * (q.t_cup + q.t_clear)
        assert np.hypot(*(d.cup_xz(q.cup, mid) - [f.outlet[0], f.outlet[2]])) < 1.5
        assert q.cup_margin > 2.0
        assert f.chute_angle >= d.cfg.chute_angle - 1e-9
        assert f.mouth[2] == pytest.approx(CLAWS[q.claw])               # under its claw


def test_the_pot_lands_on_the_receiving_point():
    """Released where its footprint is all over the hole, it lands (projectile) on the point."""
    d, paths = _design()
    q = paths[0]
    lag = 0.5 * d.cfg.cup_clearance / d.radius
    a = math.radians(float(d.cup_angle(q.cup, q.t_release))) - lag
    P = np.array([d.center[0] + d.radius * math.cos(a), d.center[1] + d.radius * math.sin(a)])
    v = math.radians(d.omega) * d.radius * np.array([-math.sin(a), math.cos(a)])
    land = P + v * d.fall_to_beak
    assert land == pytest.approx([RECEIVE[0], RECEIVE[2]], abs=1e-9)
    # the footprint is all over the hole at the release
    hole = np.array([d.center[0] + d.radius * math.cos(math.radians(d.hole_angle)),
                     d.center[1] + d.radius * math.sin(math.radians(d.hole_angle))])
    # (the lead is laid off along the arc: the chord is 7e-5 mm shorter)
    assert np.hypot(*(P - hole)) == pytest.approx(0.5 * d.cfg.hole_clearance, abs=1e-3)


@settings(max_examples=40, deadline=None)
@given(drop=st.floats(5, 300), angle=st.floats(40, 89), length=st.floats(10, 400),
       mu=st.floats(0.0, 0.6))
def test_chute_times_against_an_energy_balance(drop, angle, length, mu):
    """Speed at the chute's end from the work-energy theorem on the slide."""
    g = 9806.65
    if math.tan(math.radians(angle)) <= mu:
        return
    t_fall, t_slide, v = chute_times(drop, angle, length, mu)
    lam = math.radians(angle)
    u = math.sqrt(2 * g * drop) * math.sin(lam)
    assert v ** 2 == pytest.approx(u ** 2 + 2 * g * length * (math.sin(lam) - mu * math.cos(lam)),
                                   rel=1e-9)
    assert t_fall == pytest.approx(math.sqrt(2 * drop / g), rel=1e-12)
    assert fall_time(0.0, drop) == pytest.approx(t_fall, rel=1e-12)


def test_a_turntable_out_of_phase_misses_its_pass():
    d, paths = _design()
    first = min(q.t_beak for q in paths)
    d2, p2 = with_phase(d, paths, 0.5 * d.pitch, first)
    assert all(abs(q.t_beak - first - q.pass_index * d.beak_period) > 0.2 * d.beak_period
               for q in p2)
    assert min(q.cup_margin for q in p2) < 0                    # and the pots miss their cups
    t = release_times(d, 0, 0.0)
    assert float(d.cup_angle(0, t)) % 360 == pytest.approx(d.release_angle % 360, abs=1e-9)


def test_parts_are_one_body_each_and_posed_rigidly():
    d, _ = _design()
    parts = file_parts(d, "steel S235")
    names = {p.name for p in parts}
    assert {"distributor.turntable", "distributor.floor", "distributor.cup",
            "distributor.frame"} <= names and sum(n.startswith("distributor.funnel_") for n in names) == 6
    for p in parts:
        assert kernel.body_count(p.solid()) == 1, p.name
    vol = {p.name: kernel.volume(p.solid()) for p in parts}
    for name, solid, _ in posed_solids(d, parts, 1.234):
        base = name if name in vol else "distributor.cup"
        assert kernel.volume(solid) == pytest.approx(vol[base], rel=1e-9)   # rotations, no mirror
    # the turntable's holes are where the cups are at that time
    tt = dict((n, s) for n, s, _ in posed_solids(d, parts, 0.0))
    for k in range(d.cups):
        x, z = d.cup_xz(k, 0.0)
        lo = kernel.mesh_arrays(tt[f"distributor.cup_{k}"])[0].min(axis=0)
        assert lo[0] == pytest.approx(x - 0.5 * d.cup_outer, abs=0.1)
        assert lo[2] == pytest.approx(z - 0.5 * d.cup_outer, abs=0.1)


def test_the_distributor_check_puts_its_parts_against_each_other():
    """The check stage's "distributor" sweep: every pair of the ten parts (turntable, cups,
    floor, frame, six funnels) but the cups in the turntable, in 3-D; the design's gaps read
    back from the solids (cups over the floor: floor_gap; outlets over the cups: outlet_gap;
    the frame beside the turntable: FRAME_GAP) and the funnels clear of each other (with each
    chute at its own least angle the seed's funnels 1/2 and 5/6 overlapped by 486 and
    606 mm^3).  Outlets standing on the cups are a collision of each funnel with the cups."""
    from export.interference.distributor import check_distributor
    from export.parts.config import CheckConfig
    from export.parts.distributor import FRAME_GAP
    d, _ = _design()
    r = check_distributor(d, file_parts(d, "steel S235"), CheckConfig())
    assert len(r.pairs) == 44 and [(a, b) for a, b, _ in r.excluded] == \
        [("distributor.turntable", "distributor.cups")]
    gap = {(p.a, p.b): p.min_clearance for p in r.pairs}
    assert gap["distributor.cups", "distributor.floor"] == pytest.approx(d.cfg.floor_gap, abs=1e-6)
    assert gap["distributor.turntable", "distributor.frame"] == pytest.approx(FRAME_GAP, abs=0.01)
    funnels = [f"distributor.funnel_{k}" for k in range(1, 7)]
    for f in funnels:
        assert gap["distributor.cups", f] == pytest.approx(d.cfg.outlet_gap, abs=1e-6)
    between = [gap[a, b] for a, b in gap if a in funnels and b in funnels]
    assert len(between) == 15 and min(between) > 3.0          # least 3.53 mm here (5 / 6)
    assert r.clean
    d0, _ = _design(outlet_gap=0.0)
    r0 = check_distributor(d0, file_parts(d0, "steel S235"), CheckConfig())
    assert not r0.clean
    assert {(p.a, p.b) for p in r0.collisions} == {("distributor.cups", f) for f in funnels}


def _seed():
    return parse_toml(example_text("seed"))


def test_seed_config_reads_the_distributor():
    s = build_config(_seed())
    assert s.distributor == DistributorConfig()
    assert s.machine.distributor_drive == "chain" and s.machine.distributor_phase == 0.0


@pytest.mark.parametrize("key, value", [("chute_angle", 20.0), ("outlet_clearance", 20.0),
                                        ("cups", 1), ("friction", -1.0)])
def test_bad_distributor_keys_name_the_key(key, value):
    cfg = _seed()
    cfg["distributor"][key] = value
    with pytest.raises(ConfigError) as exc:
        build_config(cfg)
    assert exc.value.key == f"distributor.{key}"


def test_distributor_is_used_only_between_a_picker_and_a_machine():
    for table in ("machine", "picker"):
        cfg = _seed()
        del cfg[table]
        if table == "machine":
            cfg.pop("soil", None)                           # [soil] loads the machine
        assert build_config(cfg).distributor is None       # validated, not used
        cfg["distributor"]["chute_angle"] = 20.0
        with pytest.raises(ConfigError) as exc:
            build_config(cfg)
        assert exc.value.key == "distributor.chute_angle"
