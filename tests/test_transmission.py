"""Transmission laws: the periodic spline against scipy, derivatives against finite differences."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.interpolate import CubicSpline

from geargen.transmission import (TWO_PI, within_turn, CircularLaw, EllipticalLaw, LobedLaw,
                                  PeriodicSplineLaw)

SEED_CHI = np.radians([52.35, 145.63, 249.71])
SEED_PHI = np.radians([46.07, 155.61, 266.22])
LAWS = [CircularLaw(), EllipticalLaw(0.3), LobedLaw(0.15, 3), PeriodicSplineLaw(SEED_CHI, SEED_PHI)]


def test_spline_equals_scipy_periodic_spline_of_phi_minus_chi():
    law = PeriodicSplineLaw(SEED_CHI, SEED_PHI)
    x = np.r_[0.0, SEED_CHI, TWO_PI]
    ref = CubicSpline(x, np.r_[0.0, SEED_PHI - SEED_CHI, 0.0], bc_type="periodic")
    q = np.linspace(0.0, TWO_PI, 997)
    assert np.allclose(law.phi(q), q + ref(q), atol=1e-13)
    for order in (1, 2, 3):
        assert np.allclose(law.derivative(q, order), (order == 1) + ref(q, order), atol=1e-12)


def test_spline_interpolates_knots_and_is_quasi_periodic():
    law = PeriodicSplineLaw(SEED_CHI, SEED_PHI)
    assert np.allclose(law.phi(SEED_CHI), SEED_PHI, atol=1e-14)
    q = np.linspace(-3.0, 3.0, 31)
    assert np.allclose(law.phi(q + TWO_PI), law.phi(q) + TWO_PI, atol=1e-12)
    assert np.allclose(law.phi(q + 2 * TWO_PI), law.phi(q) + 2 * TWO_PI, atol=1e-12)
    for order in (1, 2):  # ratio and its derivative continuous across the seam
        eps = 1e-9
        assert law.derivative(np.array([TWO_PI - eps]), order)[0] == pytest.approx(
            law.derivative(np.array([eps]), order)[0], abs=1e-6)


@pytest.mark.parametrize("law", LAWS, ids=lambda l: type(l).__name__)
def test_derivatives_match_central_differences(law):
    q = np.linspace(0.01, TWO_PI - 0.01, 301)
    h = 1e-5
    for order in (0, 1, 2):
        fd = (law.derivative(q + h, order) - law.derivative(q - h, order)) / (2 * h)
        assert np.allclose(fd, law.derivative(q, order + 1), rtol=1e-6, atol=1e-6), order


@pytest.mark.parametrize("law", LAWS, ids=lambda l: type(l).__name__)
def test_inverse_and_beta_closure(law):
    q = np.linspace(-4.0, 10.0, 57)
    assert np.allclose(law.inverse(law.phi(q)), q, atol=1e-12)
    assert law.beta(np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-14)
    assert law.beta(np.array([TWO_PI]))[0] == pytest.approx(TWO_PI, abs=1e-12)


def test_elliptical_closed_form():
    e = 0.3
    law = EllipticalLaw(e)
    q = np.linspace(-math.pi + 1e-3, math.pi - 1e-3, 101)
    k = (1 + e) / (1 - e)
    assert np.allclose(law.phi(q), 2 * np.arctan(k * np.tan(q / 2)), atol=1e-13)
    assert np.allclose(law.ratio(q), (1 - e * e) / (1 + e * e - 2 * e * np.cos(q)), atol=1e-14)


def test_batch_equals_single_designs():
    chi = np.stack([SEED_CHI, SEED_CHI + 0.05])
    phi = np.stack([SEED_PHI, SEED_PHI - 0.03])
    batch = PeriodicSplineLaw(chi, phi)
    q = np.linspace(0, 7, 50)
    for k in range(2):
        single = PeriodicSplineLaw(chi[k], phi[k])
        assert np.allclose(batch.phi(q)[k], single.phi(q), atol=1e-14)
        assert np.allclose(batch.beta(q)[k], single.beta(q), atol=1e-13)
        assert batch.omega[k] == pytest.approx(single.omega, abs=1e-14)


def test_table_law_matches_spline_through_the_same_points():
    law = PeriodicSplineLaw(SEED_CHI, SEED_PHI)
    table = PeriodicSplineLaw.from_table(np.r_[0.0, SEED_CHI, TWO_PI] + 0.0,
                                         np.r_[0.0, SEED_PHI, TWO_PI])
    q = np.linspace(0, TWO_PI, 200)
    assert np.allclose(table.phi(q), law.phi(q), atol=1e-14)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 0.6), st.integers(1, 4))
def test_lobed_laws_close_after_one_turn(e, lobes):
    law = LobedLaw(e, lobes)
    assert law.phi(np.array([TWO_PI]))[0] == pytest.approx(TWO_PI, abs=1e-12)
    assert law.min_ratio() > 0


def test_batch_on_a_shared_grid_equals_per_sample_lookup_bit_for_bit():
    """A 1-D grid shared by a batch takes the sorted-runs path (searchsorted + repeat);
    the same angles as a full (N, M) array take the per-sample comparisons: same bits,
    including grid samples that sit exactly on a knot and the grid's 0."""
    rng = np.random.default_rng(5)
    grid = np.linspace(0.0, TWO_PI, 180, endpoint=False)
    chi = np.sort(rng.uniform(0.2, 6.0, (50, 3)), axis=1)
    chi[0] = grid[[20, 60, 120]]                          # knots on grid samples
    phi = chi + rng.uniform(-0.3, 0.3, chi.shape)
    law = PeriodicSplineLaw(chi, phi)
    shared = law.derivatives(grid, (0, 1, 2, 3))
    full = law.derivatives(np.array(np.broadcast_to(grid, (50, 180))), (0, 1, 2, 3))
    for a, b in zip(shared, full):
        assert a.shape == (50, 180)
        np.testing.assert_array_equal(a, b)
    # and the single-design laws agree with the batch at every sample
    for k in (0, 7):
        one = PeriodicSplineLaw(chi[k], phi[k]).derivatives(grid, (0, 2))
        np.testing.assert_allclose(one[0], shared[0][k], rtol=0, atol=1e-12)
        np.testing.assert_allclose(one[1], shared[2][k], rtol=0, atol=1e-9)


def test_within_turn_gives_np_mod_s_numbers():
    # random angles over -2 pi..8 pi, and every double within 200 spacings of each
    # multiple of 2 pi there (where a floor of the quotient could be one off)
    rng = np.random.default_rng(5)
    x = [rng.uniform(-TWO_PI, 4 * TWO_PI, 200_000)]
    for k in range(-1, 5):
        m = k * TWO_PI
        x.append(m + np.arange(-200, 201) * np.spacing(max(abs(m), 1.0)))
    x = np.concatenate(x)
    r = within_turn(x)
    assert np.array_equal(r, np.mod(x, TWO_PI))
    assert r.min() >= 0.0 and r.max() <= TWO_PI
    assert within_turn(np.float64(7.0)) == np.mod(7.0, TWO_PI) == within_turn(7.0)
