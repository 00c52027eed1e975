"""Rocker-rail triangle (seed eq. 1 as corrected by SPEC section 3)."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.errors import InfeasibleDesign
from linkage.picker import design_picker
from linkage.picker_config import picker_config_from_table
from linkage.rail import rail_from_alpha0, rail_from_DF, rail_from_f1

R = math.radians
D = math.degrees
SEED = dict(c=165, psi=90, gamma_min=44, e=210, g=120, speed_rpm=15, tray_angle=50)


def design(**kw):
    return design_picker(picker_config_from_table(Table({**SEED, **kw}, "picker")))


def test_seed_rail():
    r = rail_from_alpha0(210.0, R(90), R(50), R(90))
    assert r.f2 == pytest.approx(274.14, abs=0.005)
    assert r.f1 == pytest.approx(386.21, abs=0.005)
    assert D(r.alpha1) == pytest.approx(130.0, abs=1e-9)
    assert D(r.alpha0) == pytest.approx(50.0, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(e=st.floats(10, 1000), psi=st.floats(5, 170), alpha0=st.floats(1, 80))
def test_spec_formula_for_right_angle(e, psi, alpha0):
    p, a0 = R(psi), R(alpha0)
    kappa = psi / 2  # alpha2 = 90
    if alpha0 >= 180 - kappa:
        return
    r = rail_from_alpha0(e, p, a0)
    assert r.f1 == pytest.approx(e * math.sin(p) + e * (1 - math.cos(p)) / math.tan(a0), rel=1e-9)
    assert r.f2 == pytest.approx(e * (1 - math.cos(p)) / math.sin(a0), rel=1e-9)
    # seed eq. 1, first row: f2^2 + e^2 - 2 f2 e cos(alpha1) = f1^2 + e^2 (= DF^2)
    assert r.f2 ** 2 - 2 * r.f2 * e * math.cos(r.alpha1) == pytest.approx(r.f1 ** 2, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(e=st.floats(10, 1000), psi=st.floats(10, 170), alpha2=st.floats(60, 150),
       frac=st.floats(0.05, 0.95))
def test_round_trips(e, psi, alpha2, frac):
    kappa = alpha2 - (90 - psi / 2)
    if kappa <= 1:
        return
    alpha0 = frac * (180 - kappa)
    r = rail_from_alpha0(e, R(psi), R(alpha0), R(alpha2))
    r1 = rail_from_f1(e, R(psi), r.f1, R(alpha2))
    assert D(r1.alpha0) == pytest.approx(alpha0, abs=1e-7)
    assert r1.f2 == pytest.approx(r.f2, rel=1e-9)
    if r.DF < e and alpha2 < 90:
        # F inside the upper rocker's circle: two rail lengths reach it; refused.
        with pytest.raises(InfeasibleDesign, match="ambiguous"):
            rail_from_DF(e, R(psi), r.DF, R(alpha2))
        return
    r2 = rail_from_DF(e, R(psi), r.DF, R(alpha2))
    assert r2.f1 == pytest.approx(r.f1, rel=1e-9)


def test_alpha0_out_of_range():
    with pytest.raises(InfeasibleDesign) as exc:
        rail_from_alpha0(210.0, R(90), R(140))
    assert "(0, 135)" in exc.value.reason


def test_seed_printed_f1_f2_are_incompatible_and_by_how_much():
    with pytest.raises(ConfigError) as exc:
        design(f1=334, f2=274)
    assert exc.value.key == "picker.f2"
    assert "243.877" in exc.value.allowed and "+30.123 mm" in exc.value.allowed


def test_printed_f1_against_alpha0():
    with pytest.raises(ConfigError) as exc:
        design(alpha0=50, f1=334)
    assert exc.value.key == "picker.f1"
    assert "386.211" in exc.value.allowed and "-52.2109" in exc.value.allowed


def test_consistent_redundant_values_accepted():
    d = design(alpha0=50, f1=386.2109, f2=274.1355)
    assert d.f1 == pytest.approx(386.2109225, abs=1e-6)


def test_F_gives_same_design_and_derives_tray():
    d0 = design(alpha0=50)
    kw = {k: v for k, v in SEED.items() if k != "tray_angle"}
    d1 = design_picker(picker_config_from_table(Table({**kw, "F": list(d0.F)}, "picker")))
    assert d1.f1 == pytest.approx(d0.f1, abs=1e-9)
    assert d1.beta0 == pytest.approx(d0.beta0, abs=1e-12)
    assert D(d1.tray_angle) == pytest.approx(50.0, abs=1e-9)
    with pytest.raises(ConfigError) as exc:
        design_picker(picker_config_from_table(
            Table({**kw, "F": list(d0.F), "tray_angle": 45}, "picker")))
    assert exc.value.key == "picker.tray_angle" and "off by -5" in exc.value.allowed


def test_seed_placement():
    d = design(alpha0=50)
    assert D(d.rail_at_throw) == pytest.approx(0.0, abs=1e-9)  # vertical at the throw
    assert D(d.beta0) == pytest.approx(15.5817, abs=1e-3)
    assert d.F == pytest.approx((-160.869, 409.121), abs=1e-3)
    # DE1 along the tray (50 deg), so E moves square to it at the pick
    assert math.degrees(math.atan2(d.E_pick[1], d.E_pick[0])) == pytest.approx(50.0, abs=1e-9)


def test_rail_key_required():
    with pytest.raises(ConfigError) as exc:
        design()
    assert exc.value.key == "picker.alpha0"
