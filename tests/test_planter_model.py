"""The planter's kinematic model against the SPEC's reproduction of the seed design."""
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from geargen.pitch import (idler_pitch_curve, pair_convexity, perimeter, sun_pitch_curve,
                           turn_samples)
from geargen.transmission import TWO_PI, PeriodicSplineLaw
from geargen.transmission import second_branch_chi
from linkage import planter as P
from linkage.planter import DesignBatch, planter_pose
from linkage.planter_case import PlanterDesign
from linkage.planter_evaluation import evaluate_planter
from linkage.planter_config import planter_config

TOL = 0.02  # SPEC: a correct implementation reproduces the numbers to +-0.02 (mm, deg)


@pytest.fixture
def seed_metrics(planter_example):
    cfg = planter_config(planter_example)
    return cfg, evaluate_planter(cfg.case, DesignBatch.of(cfg.design))


def test_seed_reproduction(seed_metrics):
    cfg, m = seed_metrics
    assert m.A0[0] == pytest.approx([12.725, 15.429], abs=TOL)
    assert m.tips[0, 1] == pytest.approx([83.11, -197.92], abs=TOL)
    assert m.tips[0, 2] == pytest.approx([43.24, -66.68], abs=TOL)
    assert m.tips[0, 3] == pytest.approx([25.72, -212.41], abs=TOL)
    assert m.deviations[0, 1] == pytest.approx(5.425, abs=TOL)
    assert m.deviations[0, 3] == pytest.approx(16.072, abs=TOL)
    assert m.deviation_sum[0] == pytest.approx(21.50, abs=TOL)
    assert m.swing[0] == pytest.approx(45.43, abs=TOL)
    assert m.convexity_sun[0] == pytest.approx(0.715, abs=TOL)
    assert m.convexity_idler[0] == pytest.approx(0.801, abs=TOL)
    assert m.height[0] == pytest.approx(230.0, abs=1.0)  # SPEC: "path height ~ 230 mm"
    assert math.isnan(m.deviations[0, 2])                # target 3 has no position
    assert m.deviations[0, 0] == pytest.approx(0.0, abs=1e-9)  # target 1 exact by construction
    assert m.height_margins[0, 0] > 0                    # y >= -68 is met


def test_hole_width_is_converged_and_bounded_by_the_tip_path(seed_metrics):
    cfg, m = seed_metrics
    from linkage.planter import hole_width
    batch = DesignBatch.of(cfg.design)
    fine = hole_width(batch, cfg.case, samples=8 * 1440)[0]
    assert m.hole_width[0] == pytest.approx(fine, abs=0.05)
    # An independent computation (the wedge's crossings of the soil line only, with
    # scipy's periodic spline) gave 75.73 mm for the printed design.
    assert m.hole_width[0] == pytest.approx(75.73, abs=0.05)


def _polar_radius_spline(theta_of_chi, r_of_chi, law):
    """r as a periodic spline of the curve's own polar angle (no use of beta)."""
    theta = np.linspace(0.0, TWO_PI, 4097)
    chi = law.inverse(theta) if theta_of_chi == "sun" else theta
    r = r_of_chi(chi)
    r[-1] = r[0]
    return CubicSpline(theta, r, bc_type="periodic")


def _arc(spline, t0, t1):
    speed = lambda t: math.hypot(spline(t % TWO_PI), spline(t % TWO_PI, 1))  # noqa: E731
    return quad(speed, t0, t1, epsabs=1e-10, epsrel=1e-10, limit=400)[0]


def test_beta_recovered_by_rolling_the_pitch_curves(seed_design):
    """Roll the planet (the sun's curve) on the idler with equal arc lengths."""
    law, a = seed_design.law(), seed_design.center_distance
    omega = law.omega
    sun = _polar_radius_spline("sun", lambda c: a / (1.0 + law.ratio(c)), law)
    idler = _polar_radius_spline("idler", lambda c: a * law.ratio(c) / (1.0 + law.ratio(c)), law)
    for chi in np.radians([20.0, 75.0, 140.0, 200.0, 310.0]):
        s_idler = _arc(idler, math.pi, math.pi + chi)
        theta = brentq(lambda t: _arc(sun, omega, t) - s_idler, omega, omega + TWO_PI,
                       xtol=1e-12)
        assert theta - omega == pytest.approx(law.beta(np.array([chi]))[0], abs=1e-6)
        # and the curves touch: radii at the contact add up to the centre distance
        assert idler((math.pi + chi) % TWO_PI) + sun(theta % TWO_PI) == pytest.approx(a, abs=1e-8)


def test_second_branch_is_half_a_carrier_turn_later(seed_design):
    batch = DesignBatch.of(seed_design)
    law = seed_design.law()
    chi = turn_samples(90)
    chi2 = second_branch_chi(law, chi)
    assert np.allclose(law.phi(chi2) - law.phi(chi), math.pi, atol=1e-12)
    p1 = planter_pose(batch, (65.5, -278.0), chi2[None, :])
    # Branch 2's tip traces the same closed path as branch 1, half a turn apart.
    path = planter_pose(batch, (65.5, -278.0), turn_samples(20000)).tip[0]
    d = np.linalg.norm(p1.tip[0][:, None, :] - path[None, :, :], axis=-1).min(axis=1)
    assert d.max() < 0.1


def test_batch_evaluation_equals_one_design_at_a_time(planter_example):
    cfg = planter_config(planter_example)
    d0 = cfg.design
    d1 = PlanterDesign(L1=120.0, L2=210.0, psi_a=-50.0, psi_b=-95.0,
                       phi=(50.0, 160.0, 270.0), chi=(55.0, 150.0, 250.0))
    both = evaluate_planter(cfg.case, DesignBatch.of(d0, d1))
    for k, d in enumerate((d0, d1)):
        one = evaluate_planter(cfg.case, DesignBatch.of(d))
        for name in ("deviation_sum", "swing", "height", "convexity_sun", "convexity_idler",
                     "rho_min_sun", "hole_width", "min_ratio"):
            assert getattr(both, name)[k] == pytest.approx(getattr(one, name)[0], rel=1e-12), name


@st.composite
def valid_knots(draw):
    n = draw(st.integers(2, 5))
    gaps = np.array(draw(st.lists(st.floats(0.5, 2.0), min_size=n + 1, max_size=n + 1)))
    chi = np.cumsum(gaps)[:-1] / gaps.sum() * TWO_PI
    jitter = np.array(draw(st.lists(st.floats(-0.25, 0.25), min_size=n, max_size=n)))
    phi = chi + jitter * np.minimum(np.diff(np.r_[0, chi]), np.diff(np.r_[chi, TWO_PI]))
    assume(np.all(np.diff(np.r_[0, phi, TWO_PI]) > 0))
    law = PeriodicSplineLaw(chi, phi)
    assume(law.min_ratio() > 0.05)
    return law


@settings(max_examples=60, deadline=None)
@given(valid_knots(), st.floats(30.0, 80.0))
def test_pitch_curve_properties(law, a):
    chi = turn_samples(2048)
    sun, idler = sun_pitch_curve(law, a, chi), idler_pitch_curve(law, a, chi)
    assert np.allclose(sun.r + idler.r, a, atol=1e-12)                  # contact on the line of centres
    ends = np.array([0.0, TWO_PI])
    for make in (sun_pitch_curve, idler_pitch_curve):                  # both curves close
        c = make(law, a, ends)
        assert np.allclose(c.xy[0], c.xy[1], atol=1e-9)
        assert c.theta[1] - c.theta[0] == pytest.approx(TWO_PI, abs=1e-12)
    assert perimeter(sun) == pytest.approx(perimeter(idler), rel=1e-9)  # r_s dphi = r_i dchi
    assert law.beta(np.array([TWO_PI]))[0] == pytest.approx(TWO_PI, abs=1e-10)


@settings(max_examples=60, deadline=None)
@given(valid_knots(), st.floats(30.0, 80.0))
def test_pair_convexity_is_both_curves_curvature_times_half_a(law, a):
    chi = turn_samples(720)
    k_sun, k_idler = pair_convexity(*law.derivatives(chi, (1, 2, 3)))
    for k, make in ((k_sun, sun_pitch_curve), (k_idler, idler_pitch_curve)):
        ref = make(law, a, chi).curvature * a / 2.0
        assert np.allclose(k, ref, rtol=1e-9, atol=1e-12)
    ones = np.ones(5)                                    # 1:1 circles: k = 1 on both
    for k in pair_convexity(ones, 0 * ones, 0 * ones):
        assert np.allclose(k, 1.0, rtol=1e-15)


def test_branch_clearance_against_exact_branch_two_states(planter_example):
    """The grid interpolation of branch 2 against solving Phi(chi2) = Phi(chi) + pi."""
    from geargen.planar import triangle_segment_distance
    from linkage.planter import beak_axis_angle, beak_corners
    cfg = planter_config(planter_example)
    batch = DesignBatch.of(cfg.design)
    m = evaluate_planter(cfg.case, batch, with_hole=False)
    chi = turn_samples(5000)
    p1 = planter_pose(batch, cfg.case.planting_point, chi)
    p2 = planter_pose(batch, cfg.case.planting_point,
                      second_branch_chi(cfg.design.law(), chi)[None, :])
    axis = beak_axis_angle(batch, cfg.case.beak, p2.arm_angle)
    mount = p2.tip - cfg.case.beak.length * np.stack([np.cos(axis), np.sin(axis)], -1)
    exact = triangle_segment_distance(beak_corners(batch, cfg.case.beak, p1), p2.planet, mount)
    assert m.branch_clearance[0] == pytest.approx(exact.min(), abs=0.1)   # 27.07 mm


def test_cos_sin_is_single_precision_of_any_angle():
    # the clearance's arm angles reach a few turns either side of zero
    angle = np.random.default_rng(4).uniform(-30.0, 30.0, (50, 400))
    c, s = P.cos_sin(angle)
    assert c.dtype == s.dtype == np.float64 and c.shape == angle.shape
    assert np.abs(c - np.cos(angle)).max() < 3e-7
    assert np.abs(s - np.sin(angle)).max() < 3e-7
