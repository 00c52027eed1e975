"""Speed chain (SPEC §4b): carrier r/min = 60 v / S0, plants/min = 2 x carrier, picker = claws x crank."""
import pytest

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.machine import machine_config_from_table, speed_chain


def test_seed_S0_and_forward_speed_give_carrier_speed_and_plants():
    # S0 = 180 mm (two beaks, 90 mm spacing) at 180 mm/s: one carrier turn per second
    sc = speed_chain(180.0, 180.0)
    assert sc.carrier_rpm == pytest.approx(60.0, rel=1e-12)
    assert sc.plants_per_min_per_row == pytest.approx(120.0, rel=1e-12)
    assert sc.plant_spacing == 90.0
    # seed 000's field test: 80 plants/min at 180 mm/s would need S0 = 270 mm (135 mm spacing)
    assert speed_chain(180.0, 270.0).plants_per_min_per_row == pytest.approx(80.0, rel=1e-12)
    # 135 mm/s: 45 r/min, 90 plants/min
    sc = speed_chain(135.0, 180.0)
    assert (sc.carrier_rpm, sc.plants_per_min_per_row) == pytest.approx((45.0, 90.0), rel=1e-12)


def test_picker_six_claws_at_15_rpm_matches_and_a_slower_picker_is_short():
    ok = speed_chain(135.0, 180.0, claws=6, crank_rpm=15.0)
    assert ok.picker_plants_per_min_per_row == 90.0
    assert ok.ok and ok.shortfall_per_min == pytest.approx(0.0, abs=1e-12)
    slow = speed_chain(180.0, 180.0, claws=6, crank_rpm=15.0)
    assert not slow.ok
    assert slow.shortfall_per_min == pytest.approx(30.0, rel=1e-12)
    assert slow.crank_rpm_needed == pytest.approx(20.0, rel=1e-12)
    assert "picker delivers 90.00 plants/min per row < planter plants 120.00" in slow.text()
    assert "20.00 r/min" in slow.text()
    # a 5 % margin tolerates 6 x 14.5 = 87 against 90 (needed 85.5), not 6 x 14 = 84
    assert speed_chain(135.0, 180.0, claws=6, crank_rpm=14.5, speed_margin=0.05).ok
    assert not speed_chain(135.0, 180.0, claws=6, crank_rpm=14.0, speed_margin=0.05).ok


def test_an_over_supplying_picker_fails_too():
    """Issue 28: 6 claws x 21 r/min = 126 plants/min into a planter planting 50
    (75 mm/s, S0 = 180 mm): seedlings pile up in the guide, as surely as too few miss."""
    over = speed_chain(75.0, 180.0, claws=6, crank_rpm=21.0)
    assert (over.picker_plants_per_min_per_row, over.plants_per_min_per_row) == \
        pytest.approx((126.0, 50.0), rel=1e-12)
    assert not over.ok and over.over and over.excess_per_min == pytest.approx(76.0, rel=1e-12)
    assert "picker delivers 126.00 plants/min per row > planter plants 50.00" in over.mismatch()
    assert over.crank_rpm_needed == pytest.approx(50.0 / 6, rel=1e-12)
    # a buffer tolerates over-supply within it: 93 against 90 within 5 %, 96 not
    assert speed_chain(135.0, 180.0, claws=6, crank_rpm=15.5, speed_margin=0.05).ok
    assert not speed_chain(135.0, 180.0, claws=6, crank_rpm=16.0, speed_margin=0.05).ok


def test_machine_table_validation():
    cfg = machine_config_from_table(Table({"forward_speed": 135.0, "rows": 2}, "machine"))
    assert (cfg.forward_speed, cfg.rows, cfg.speed_margin) == (135.0, 2, 0.0)
    with pytest.raises(ConfigError) as exc:
        machine_config_from_table(Table({}, "machine"))
    assert exc.value.key == "machine.forward_speed"
    with pytest.raises(ConfigError) as exc:
        machine_config_from_table(Table({"forward_speed": 100, "rows": 0}, "machine"))
    assert exc.value.key == "machine.rows"
    with pytest.raises(ConfigError) as exc:
        machine_config_from_table(Table({"forward_speed": 100, "sped": 1}, "machine"))
    assert exc.value.key == "machine.sped"
