"""Hand-over: placement from the receiving point, fall time, arrival window, unreachable drop points."""
import math

import numpy as np
import pytest

from geargen.config import Table, load_toml
from geargen.errors import ConfigError
from linkage.handover import (_outside_interval, arrival_check, beak_opening, carrier_turn_at,
                              fall_time, place_picker, receiving_turn)
from linkage.machine import GRAVITY, machine_config_from_table, speed_chain
from tests.helpers import EXAMPLES


@pytest.fixture(scope="module")
def seed():
    from export.pipeline.mechanisms import load_mechanisms
    cfg = load_toml(EXAMPLES / "seed.toml")
    return cfg, load_mechanisms(cfg)


def test_fall_time_is_free_fall():
    # hand value: sqrt(2 x 0.2 m / 9.80665 m/s^2) = 0.201962 s
    assert fall_time(200.0) == pytest.approx(0.201962, abs=1e-6)
    # the seedling falls h in t_f: h = g t^2 / 2
    t = fall_time(123.4)
    assert 0.5 * GRAVITY * t * t * 1e3 == pytest.approx(123.4, rel=1e-12)


def test_placement_puts_the_claw_h_above_the_opening():
    pl = place_picker((-160.0, 15.0), (14.0, 18.0), 200.0)
    assert pl.drop_point == (14.0, 218.0)
    assert np.allclose(np.add(pl.picker_origin, (-160.0, 15.0)), pl.drop_point)


def test_receiving_point_is_target_3(seed_design):
    from linkage.planter_case import PlanterCase
    case = PlanterCase()
    phi3 = receiving_turn(seed_design)
    assert math.degrees(phi3) == pytest.approx(155.61, abs=1e-9)      # the knot phi_2
    p = beak_opening(seed_design, case, np.array([phi3]))[0]
    # the opening is the wedge's rear centre: beak length (90 mm) from the tip (43.24, -66.68)
    assert math.dist(p, (43.24, -66.68)) == pytest.approx(90.0, abs=0.02)


def test_arrival_window_and_closed_interval(seed_design):
    from linkage.planter_case import PlanterCase
    case = PlanterCase()
    a0 = arrival_check(seed_design, case, 45.0, 200.0, window=0.0)
    assert a0.drift == pytest.approx(0.0, abs=1e-9) and a0.ok and a0.closed_ok is None
    a = arrival_check(seed_design, case, 45.0, 200.0, window=0.05)
    # 45 r/min = 270 deg/s: +-0.05 s is +-13.5 deg of carrier turn
    assert a.window_turn == pytest.approx((155.61 - 13.5, 155.61 + 13.5), abs=1e-9)
    assert 0 < a.drift < a.capture_radius == 22.5     # default: half the 45 mm beak width
    assert a.fall_time == pytest.approx(fall_time(200.0))
    inside = arrival_check(seed_design, case, 45.0, 200.0, window=0.05, closed=(100.0, 400.0))
    assert inside.closed_ok and inside.closed_miss == pytest.approx(0.0, abs=1e-12)
    short = arrival_check(seed_design, case, 45.0, 200.0, window=0.05, closed=(150.0, 300.0))
    assert not short.ok and short.closed_miss == pytest.approx(150.0 - (155.61 - 13.5), abs=1e-9)
    slow = arrival_check(seed_design, case, 45.0, 200.0, window=0.2)
    assert not slow.ok and slow.miss == pytest.approx(slow.drift - 22.5)
    assert _outside_interval(350.0, 370.0, 340.0, 20.0) == pytest.approx(0.0)       # wraps
    assert _outside_interval(350.0, 370.0, 355.0, 20.0) == pytest.approx(5.0)


def test_drive_phase_sends_the_thrown_seedling_to_target_3():
    # thrown at crank turn 0, the seedling lands t_f later: the carrier is then at target 3
    tf = fall_time(200.0)
    ratio, rpm = 3.0, 45.0
    crank_at_arrival = 360.0 * tf / 4.0                     # crank period 4 s at 15 r/min
    phi = carrier_turn_at(crank_at_arrival, ratio=ratio, arrival_turn=155.61, fall_time_s=tf,
                          carrier_rpm=rpm)
    assert phi == pytest.approx(155.61, abs=1e-9)


def _plan(seed, **machine):
    from export.pipeline.machine import plan_handover
    cfg, mech = seed
    data = dict(cfg["machine"])
    data.update(machine)
    mc = machine_config_from_table(Table(data, "machine"))
    ch = speed_chain(mc.forward_speed, mech.planter.cfg.case.S0, mech.picker.design.claws,
                     mech.picker.design.speed_rpm)
    return plan_handover(mech, mc, ch)


def test_seed_handover_placement(seed):
    ho = _plan(seed, drop_height=200.0)             # the direct drop (no [distributor] used)
    pl = ho["placement"]
    G = seed[1].picker.design.G_throw
    assert np.allclose(np.add(pl.picker_origin, G), pl.drop_point, atol=1e-9)
    assert pl.drop_point[1] - pl.receive_point[1] == pytest.approx(200.0)
    assert ho["h_min"] < 200.0 and ho["arrival"].ok


def test_drop_point_inside_the_planter_sweep_is_refused(seed):
    with pytest.raises(ConfigError) as exc:
        _plan(seed, drop_height=50.0)
    text = str(exc.value)
    assert exc.value.key == "machine.drop_height" and "short by" in text and "planter.arm" in text
    h_min = _plan(seed)["h_min"]
    assert f"short by {h_min - 50.0:.1f} mm" in text


def test_a_synthesised_planter_raises_a_short_drop_height_to_the_least(seed):
    """build --synth takes [machine] drop_height as a least value (the config's was chosen for
    the seed's planter): short, it is raised to the least that clears the guide (0.1 mm up),
    said in the plan; never lowered; and a user's own build still refuses it."""
    from dataclasses import replace
    from export.pipeline.machine import plan_handover
    h_min = _plan(seed)["h_min"]
    cfg, mech = seed
    data = dict(cfg["machine"], drop_height=50.0)
    mc = replace(machine_config_from_table(Table(data, "machine")), drop_height_at_least=True)
    ch = speed_chain(mc.forward_speed, mech.planter.cfg.case.S0, mech.picker.design.claws,
                     mech.picker.design.speed_rpm)
    ho = plan_handover(mech, mc, ch)
    assert ho["drop_height_raised_from"] == 50.0
    assert ho["placement"].drop_height == pytest.approx(math.ceil(h_min * 10.0) / 10.0)
    high = plan_handover(mech, replace(mc, drop_height=200.0), ch)
    assert "drop_height_raised_from" not in high and high["placement"].drop_height == 200.0


def test_picker_pivot_that_cannot_reach_the_drop_point_is_refused(seed):
    D = _plan(seed)["placement"].picker_origin
    ok = _plan(seed, picker_D=[D[0] + 0.5, D[1]])
    assert ok["placement"].picker_origin == (D[0] + 0.5, D[1])
    with pytest.raises(ConfigError) as exc:
        _plan(seed, picker_D=[D[0] + 30.0, D[1] + 40.0])
    assert exc.value.key == "machine.picker_D" and "50.0 mm from their throw point" in str(exc.value)


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=200, deadline=None)
@given(st.floats(-720, 720), st.floats(0.1, 300), st.floats(-720, 720), st.floats(1, 359))
def test_outside_interval_matches_sampling(start, length, lo, span):
    """Degrees of a window outside a (wrapping) closed interval, against dense sampling."""
    end = start + length
    x = np.linspace(start, end, 20001)
    inside = np.mod(x - lo, 360.0) <= span
    expect = length * (1 - inside.mean())
    got = _outside_interval(start, end, lo, lo + span)
    assert got == pytest.approx(expect, abs=length * 2e-3 + 1e-9)


def test_arrival_drift_against_an_independent_dense_sweep(seed_design):
    """The opening's drift over the window, recomputed from the kinematic model directly
    (tip, then the beak length back along the beak axis at each carrier turn), 4001 samples
    densely over +-0.05 s (+-13.5 deg of carrier turn at 45 r/min)."""
    from linkage.planter import DesignBatch, beak_axis_angle, planter_pose
    from linkage.planter_case import PlanterCase
    case = PlanterCase()
    a = arrival_check(seed_design, case, 45.0, 200.0, window=0.05)
    law, batch = seed_design.law(), DesignBatch.of(seed_design)
    turns = np.radians(np.linspace(155.61 - 13.5, 155.61 + 13.5, 4001))
    pose = planter_pose(batch, case.planting_point, law.inverse(turns)[None, :], law)
    axis = beak_axis_angle(batch, case.beak, pose.arm_angle)[0]
    opening = pose.tip[0] - case.beak.length * np.stack([np.cos(axis), np.sin(axis)], -1)
    drift = np.linalg.norm(opening - opening[2000], axis=1).max()
    assert a.drift == pytest.approx(drift, abs=0.01)
    assert 15.0 < drift < a.capture_radius                 # measured 18.76 mm: within 22.5
