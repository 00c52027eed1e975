"""Crank-rocker synthesis and forward analysis (SPEC section 3, seed 001)."""
import math

import pytest
from hypothesis import assume, given, settings, strategies as st

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.crank_rocker import (CrankRocker, analyse_crank_rocker, fourbar_kinematics,
                                  grashof_check, synthesize_crank_rocker, synthesize_k1)
from linkage.errors import BranchError, InfeasibleDesign
from linkage.picker import design_picker
from linkage.picker_config import picker_config_from_table

R = math.radians
D = math.degrees


def test_seed_k1_closed_form():
    a, b, d = synthesize_k1(165.0, R(90), R(44))
    assert a == pytest.approx(116.673, abs=0.01)
    assert b == pytest.approx(624.539, abs=0.01)
    assert d == pytest.approx(635.343, abs=0.01)
    assert a * a + d * d == pytest.approx(b * b + 165.0 ** 2, rel=1e-12)


def test_independent_case():
    a, b, d = synthesize_k1(100.0, R(60), R(40))
    assert a == pytest.approx(50.0, abs=1e-9)
    assert b == pytest.approx(74.610, abs=0.001)
    assert d == pytest.approx(114.310, abs=0.001)
    an = analyse_crank_rocker(CrankRocker(a, b, 100.0, d))
    assert D(an.psi) == pytest.approx(60.0, abs=1e-9)
    assert D(an.gamma_min) == pytest.approx(40.0, abs=1e-9)


def test_forward_check_of_printed_seed_linkage():
    an = analyse_crank_rocker(CrankRocker(116.7, 625.8, 165.0, 636.5))
    assert D(an.psi) == pytest.approx(90.03, abs=0.005)
    assert an.K == pytest.approx(1.0002, abs=0.00005)
    assert D(an.gamma_min) == pytest.approx(43.96, abs=0.005)
    assert D(an.gamma_max) == pytest.approx(90.0, abs=1e-12)


@pytest.mark.parametrize("gamma", [45.0, 50.0, 89.0])
def test_k1_infeasible_gamma_refused(gamma):
    with pytest.raises(InfeasibleDesign) as exc:
        synthesize_k1(165.0, R(90), R(gamma))
    assert exc.value.param == "gamma_min"
    assert "90 - psi/2 = 45" in exc.value.reason


def test_infeasible_gamma_via_config_names_key():
    t = Table(dict(c=165, psi=90, gamma_min=45, e=210, alpha0=50, g=120, speed_rpm=15), "picker")
    with pytest.raises(ConfigError) as exc:
        design_picker(picker_config_from_table(t))
    assert exc.value.key == "picker.gamma_min"


def test_general_K_unreachable_reports_the_limit():
    with pytest.raises(InfeasibleDesign) as exc:
        synthesize_crank_rocker(165.0, R(90), 1.5, R(40))
    assert "at most 23.08 deg" in exc.value.reason


@pytest.mark.parametrize("K", [1 + 1e-12, 1 + 1e-9, 1 + 1e-6])
def test_numeric_tends_to_closed_form(K):
    a1, b1, d1 = synthesize_k1(165.0, R(90), R(25))
    a, b, d = synthesize_crank_rocker(165.0, R(90), K, R(25))
    assert (a, b, d) == pytest.approx((a1, b1, d1), abs=1e-3)


def test_general_K_example():
    a, b, d = synthesize_crank_rocker(165.0, R(90), 1.2, R(25))
    an = analyse_crank_rocker(CrankRocker(a, b, 165.0, d))
    assert D(an.psi) == pytest.approx(90.0, abs=1e-9)
    assert an.K == pytest.approx(1.2, abs=1e-9)
    assert D(an.gamma_min) == pytest.approx(25.0, abs=1e-9)
    assert grashof_check(a, b, 165.0, d) is None


@settings(max_examples=60, deadline=None)
@given(c=st.floats(10, 1000), psi=st.floats(5, 170), frac=st.floats(0.02, 0.98))
def test_k1_property_exact_swing_and_min_transmission(c, psi, frac):
    gamma = frac * (90 - psi / 2)
    a, b, d = synthesize_k1(c, R(psi), R(gamma))
    an = analyse_crank_rocker(CrankRocker(a, b, c, d))
    assert D(an.psi) == pytest.approx(psi, abs=1e-7)
    assert D(an.gamma_min) == pytest.approx(gamma, abs=1e-7)
    assert an.K == pytest.approx(1.0, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(c=st.floats(20, 500), psi=st.floats(20, 120), K=st.floats(1.01, 1.4),
       gamma=st.floats(3, 20))
def test_general_K_property(c, psi, K, gamma):
    try:
        a, b, d = synthesize_crank_rocker(c, R(psi), K, R(gamma))
    except InfeasibleDesign:
        assume(False)
    an = analyse_crank_rocker(CrankRocker(a, b, c, d))
    assert D(an.psi) == pytest.approx(psi, abs=1e-6)
    assert an.K == pytest.approx(K, abs=1e-7)
    assert D(an.gamma_min) == pytest.approx(gamma, abs=1e-6)


def test_grashof_rejects_non_crank_rockers():
    assert "folded" in grashof_check(116.7, 625.8, 165.0, 436.5)
    assert "extended" in grashof_check(200.0, 300.0, 165.0, 400.0)
    with pytest.raises(InfeasibleDesign):
        analyse_crank_rocker(CrankRocker(200.0, 300.0, 165.0, 400.0))


def test_kinematics_refuses_a_linkage_that_cannot_turn():
    import numpy as np
    with pytest.raises(BranchError):
        fourbar_kinematics(CrankRocker(200.0, 300.0, 165.0, 400.0), np.linspace(0, 6.28, 50), 1.0)
