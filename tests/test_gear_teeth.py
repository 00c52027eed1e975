"""Rack-generated teeth: involute special case, undercut, top land, elliptical pitch curve."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from geargen.gears import build_pair, size_pair, nearest_standard_module
from geargen.pitch import PitchCurve
from geargen.polyline import is_simple, polygon_area
from geargen.errors import ConcavePitchCurveError
from geargen.teeth import FLANK, generate_gear
from geargen.rack import RackCutter
from geargen.transmission import CircularLaw, EllipticalLaw, LobedLaw
from tests.helpers import involute_deviation


def test_circular_flanks_are_involutes_and_radii():
    g = generate_gear(PitchCurve(CircularLaw(), 20.0, "sun"), 20, RackCutter(1.0))
    flank = g.outline[g.kind == FLANK]
    dev, rho, rb = involute_deviation(flank, 20, 1.0, 20.0)
    assert dev.max() < 1e-9                        # exact envelope points
    assert rho.min() > rb
    rmin, rmax = g.radii()
    assert rmax == pytest.approx(11.0, abs=1e-9)
    assert rmin == pytest.approx(8.75, abs=1e-9)
    assert g.undercut_flanks == 0
    # analytic top land of a z=20 standard gear: d_a (pi/2z + inv a - inv a_a)
    aa = math.acos(10 * math.cos(math.radians(20)) / 11)
    sa = 22 * (math.pi / 40 + (math.tan(math.radians(20)) - math.radians(20)) - (math.tan(aa) - aa))
    assert g.top_land_min == pytest.approx(sa, abs=2e-3)
    assert is_simple(g.outline) and polygon_area(g.outline) > 0


@pytest.mark.parametrize("z, expected", [(6, 12), (10, 20), (17, 34), (18, 0), (40, 0)])
def test_circular_undercut_limit(z, expected):
    # standard rack with 0.38 m fillet: flank reaches 1.0 m below pitch, limit z < 2/sin^2(20) = 17.1
    g = generate_gear(PitchCurve(CircularLaw(), float(z), "sun"), z, RackCutter(1.0))
    assert g.undercut_flanks == expected
    assert is_simple(g.outline)


def test_undercut_shape_cuts_into_flank():
    g6 = generate_gear(PitchCurve(CircularLaw(), 6.0, "sun"), 6, RackCutter(1.0))
    flank = g6.outline[g6.kind == FLANK]
    dev, rho, rb = involute_deviation(flank, 6, 1.0, 20.0)
    # the remaining flank is involute; the undercut removed the part near the base circle
    assert dev.max() < 1e-9
    assert rho.min() > rb + 0.05


def test_backlash_thins_teeth():
    g0 = generate_gear(PitchCurve(CircularLaw(), 20.0, "sun"), 20, RackCutter(1.0))
    g1 = generate_gear(PitchCurve(CircularLaw(), 20.0, "sun"), 20, RackCutter(1.0, backlash=0.1))
    # thinning of 0.05 mm at the pitch circle on each of 20 teeth, over the tooth height ~2.25 mm
    assert g0.area - g1.area == pytest.approx(20 * 0.05 * 2.1, rel=0.15)


def test_elliptical_pitch_curve_and_centre_distance():
    sz = size_pair(EllipticalLaw(0.3), 31.0, 1.0, teeth=31, mode="keep-module")
    assert sz.center_distance == pytest.approx(31.72636, abs=1e-4)      # the figure
    # exact: the ellipse's perimeter 4 A E(e^2) = pi m z, centre distance 2 A
    from scipy.special import ellipe
    assert sz.center_distance == pytest.approx(math.pi * 31 / (2 * ellipe(0.09)), rel=1e-12)
    assert sz.perimeter == pytest.approx(math.pi * 31, rel=1e-12)
    c = PitchCurve(EllipticalLaw(0.3), sz.center_distance, "idler")
    chi = np.linspace(0, 2 * math.pi, 1001)
    pc = c.polar(chi)
    A, e = sz.center_distance / 2, 0.3
    r_exact = A * (1 - e * e) / (1 - e * np.cos(pc.theta))
    assert np.max(np.abs(pc.r / r_exact - 1)) < 1e-12


def test_keep_center_reports_module():
    sz = size_pair(EllipticalLaw(0.3), 31.72636, 1.0, mode="keep-center")
    assert sz.teeth == 31
    assert sz.module == pytest.approx(1.0, abs=1e-5)
    assert sz.nearest_standard_module == 1.0
    assert "kept" in sz.change
    assert nearest_standard_module(1.45) == 1.5


def test_concave_pitch_curve_is_refused():
    law = LobedLaw(0.45, 3)        # strongly 3-lobed: concave stretches
    sz = size_pair(law, 40.0, 1.0, mode="keep-module")
    with pytest.raises(ConcavePitchCurveError, match="concave"):
        generate_gear(PitchCurve(law, sz.center_distance, "sun"), sz.teeth, RackCutter(1.0))


def test_arclength_inverse_and_derivative():
    c = PitchCurve(EllipticalLaw(0.3), 31.7, "sun")
    s = np.linspace(-50, 250, 41)
    assert np.allclose(c.arclength(c.chi_at(s)), s, atol=1e-10)
    chi = np.linspace(0.1, 6.0, 7)
    h = 1e-6
    fd = (c.arclength(chi + h) - c.arclength(chi - h)) / (2 * h)
    assert np.allclose(fd, c.polar(chi).speed, rtol=1e-7)


@settings(max_examples=8, deadline=None)
@given(e=st.floats(0.0, 0.35), z=st.integers(24, 40))
def test_elliptical_gears_are_simple_and_conjugate(e, z):
    p = build_pair(EllipticalLaw(e), 30.0, RackCutter(1.0), teeth=z, poses_per_pitch=3)
    for g in (p.sun, p.idler):
        assert is_simple(g.outline)
        assert polygon_area(g.outline) > 0
    v = p.verification
    assert v.max_overlap_area <= v.overlap_tolerance
    assert v.max_transmission_error < 1e-4
