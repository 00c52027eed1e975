"""The duckbill's drive (push rod, yoke, links): closed form against an independent solve,
derivatives against finite differences, the designed stroke, transmission angles, bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import fsolve

from geargen.config import load_toml
from geargen.errors import ConfigError
from linkage.duckbill import design_duckbill
from linkage.duckbill_config import DuckbillSpec
from linkage.duckbill_config import duckbill_spec
from linkage.duckbill_drive import design_drive, drive_report
from linkage.duckbill_config import DriveSpec
from linkage.planter_config import planter_config
from tests.helpers import EXAMPLES


@pytest.fixture(scope="module")
def seed():
    cfg = planter_config(load_toml(EXAMPLES / "planter.toml"))
    return cfg, design_duckbill(DuckbillSpec(), cfg.design, cfg.case)


def _drive(seed, **kw):
    cfg, d = seed
    ratio = kw.pop("jaw_ratio", 1.0)
    return design_drive(DriveSpec(**kw), jaw_ratio=ratio, pivot=d.cam.pivot,
                        alpha_closed=d.cam.alpha_closed, tip=(cfg.design.L2, 0.0),
                        beak_rot=d.drive.beak_rot, hinge=d.jaws.hinge, jaw_open=math.radians(12.5),
                        pin_diameter=6.0)


def _independent_jaw(dv, alpha, guess):
    """delta from the two loop lengths by a general root finder (no closed form)."""
    A = np.asarray(dv.pivot) + dv.r1 * np.array([math.cos(alpha + dv.horn_offset),
                                                 math.sin(alpha + dv.horn_offset)])

    def eqs(x):
        y, delta = x
        S = np.asarray(dv.tip) + y * dv.ey
        Y = np.array([dv.b, y - dv.c])
        Hp = np.asarray(dv.hinge) + dv.r2 * np.array([math.cos(dv.phi0 + delta),
                                                      math.sin(dv.phi0 + delta)])
        return [np.hypot(*(S - A)) - dv.rod, np.hypot(*(Hp - Y)) - dv.link]
    y, delta = fsolve(eqs, guess, xtol=1e-12)
    assert np.abs(eqs([y, delta])).max() < 1e-9
    return y, delta


def test_closed_form_against_an_independent_solve(seed):
    dv = seed[1].drive
    s = np.linspace(0.0, dv.swing_open, 9)
    alpha = dv.alpha_closed - s
    y, _, _ = dv.yoke(alpha)
    delta, _, _ = dv.jaw_angle(alpha)
    for a, yy, dd in zip(alpha, y, delta):
        yi, di = _independent_jaw(dv, a, (yy + 0.3, dd + 0.01))
        assert yi == pytest.approx(yy, abs=1e-9)
        assert di == pytest.approx(dd, abs=1e-11)


def test_the_stroke_closes_at_the_base_circle_and_opens_to_the_jaw_angle(seed):
    _, d = seed
    dv = d.drive
    assert abs(dv.closed_error()) < 1e-13
    assert float(dv.jaw_of_swing(np.array([dv.swing_open]))[0][0]) == \
        pytest.approx(math.radians(d.jaw_angle), abs=1e-12)
    # the cam's lift is the drive's swing, and the jaw angle over the cycle is the drive's
    assert d.cam.program.lift == dv.swing_open
    np.testing.assert_array_equal(d.jaw, dv.jaw_angle(d.follower_angle)[0])
    # opening is monotonic over the stroke (dδ/ds > 0): the cam's law is the jaws' law
    ratio = dv.jaw_of_swing(np.linspace(0.0, dv.swing_open, 201))[1]
    assert ratio.min() > 0.9 and ratio.max() < 1.2


def test_derivatives_against_finite_differences(seed):
    dv = seed[1].drive
    alpha = dv.alpha_closed - np.linspace(-0.02, dv.swing_open + 0.02, 41)
    h = 1e-5
    d0, d1, d2 = dv.jaw_angle(alpha)
    dp, dm = dv.jaw_angle(alpha + h)[0], dv.jaw_angle(alpha - h)[0]
    np.testing.assert_allclose(d1, (dp - dm) / (2 * h), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(d2, (dp - 2 * d0 + dm) / h ** 2, rtol=0, atol=2e-4)
    d1p, d1m = dv.jaw_angle(alpha + h)[1], dv.jaw_angle(alpha - h)[1]
    np.testing.assert_allclose(d2, (d1p - d1m) / (2 * h), rtol=1e-6, atol=1e-8)
    y, y1, y2 = dv.yoke(alpha)
    np.testing.assert_allclose(y1, (dv.yoke(alpha + h)[0] - dv.yoke(alpha - h)[0]) / (2 * h),
                               rtol=1e-7)


def test_transmission_angles_over_the_stroke(seed):
    _, d = seed
    mu = drive_report(d.drive)
    assert set(mu) == {"follower horn - rod", "rod - yoke slide", "yoke slide - link",
                       "link - jaw horn"}
    assert min(mu.values()) >= 40.0
    # at mid-stroke the horn is square to the rod and the link to the jaw horn (designed 90 deg)
    dv = d.drive
    mid = dv.transmission_angles(np.array([dv.alpha_closed - 0.5 * dv.swing_open]))
    assert math.degrees(mid["follower horn - rod"][0]) > 89.0
    assert math.degrees(mid["link - jaw horn"][0]) > 89.0
    assert math.degrees(mid["yoke slide - link"][0]) > 89.0
    # an independent angle: between the rod and the horn's velocity, by the law of cosines
    P, A = np.asarray(dv.pivot), dv.horn_pin(np.array([dv.alpha_closed]))[0][0]
    S = dv.rod_pin(dv.yoke(np.array([dv.alpha_closed]))[0])[0]
    a, b, c = np.hypot(*(A - P)), np.hypot(*(S - A)), np.hypot(*(S - P))
    angle = math.degrees(math.acos((a * a + b * b - c * c) / (2 * a * b)))
    folded = 180.0 - angle if angle > 90.0 else angle
    assert folded == pytest.approx(math.degrees(
        dv.transmission_angles(np.array([dv.alpha_closed]))["follower horn - rod"][0]), abs=1e-9)
    assert d.drive_check.passed and "transmission angles" in d.drive_check.text
    assert d.drive_check in d.checks and d.drive_check.id == "duckbill.drive_transmission_angle"


@settings(max_examples=25, deadline=None)
@given(horn=st.floats(4.0, 8.0), link=st.floats(10.0, 30.0), offset=st.floats(6.0, 20.0),
       ratio=st.floats(0.7, 1.4))
def test_random_drives_close_open_and_differentiate(seed, horn, link, offset, ratio):
    dv = _drive(seed, jaw_horn=horn, link_length=link, yoke_offset=offset, jaw_ratio=ratio)
    assert abs(dv.closed_error()) < 1e-12
    assert float(dv.jaw_of_swing(np.array([dv.swing_open]))[0][0]) == \
        pytest.approx(math.radians(12.5), abs=1e-11)
    alpha = dv.alpha_closed - np.linspace(0.0, dv.swing_open, 9)
    h = 1e-6
    d1 = dv.jaw_angle(alpha)[1]
    fd = (dv.jaw_angle(alpha + h)[0] - dv.jaw_angle(alpha - h)[0]) / (2 * h)
    np.testing.assert_allclose(d1, fd, rtol=1e-6, atol=1e-8)
    assert np.all(-d1 > 0)                      # opening all the way


def test_bad_drive_input_names_its_key(seed):
    with pytest.raises(ConfigError) as e:
        duckbill_spec({"planter": {"duckbill": {"drive": {"jaw_horn": 0.5}}}})
    assert e.value.key == "planter.duckbill.drive.jaw_horn"
    with pytest.raises(ConfigError) as e:
        duckbill_spec({"planter": {"duckbill": {"drive": {"crank": 3.0}}}})
    assert e.value.key == "planter.duckbill.drive.crank"
    # a horn so long the yoke's two link pins would meet on the axis
    with pytest.raises(ConfigError) as e:
        _drive(seed, jaw_horn=11.0)
    assert e.value.key == "planter.duckbill.drive.jaw_horn"


def test_a_population_of_drives_is_each_beak_s_drive(seed):
    """design_drives (the synthesis's check of a population's drives) against design_drive one
    beak at a time, on 120 beak directions and arm lengths: where both build it, the same
    swing (1e-12 rad) and smallest transmission angle (1e-9 deg); where the scalar design
    alone builds it (a jaw loop that folds on the way, which Newton's iteration does not
    cross), an angle below the transmission limit, so both refuse the design."""
    from linkage.duckbill_drive import FAULTS, design_drives
    cfg, d = seed
    rng = np.random.default_rng(23)
    n = 120
    tips = np.stack([rng.uniform(150.0, 260.0, n), np.zeros(n)], axis=1)
    rots = np.radians(rng.uniform(-180.0, 180.0, n)) + 0.5 * math.pi
    common = dict(jaw_ratio=1.0, pivot=d.cam.pivot, alpha_closed=d.cam.alpha_closed,
                  hinge=d.jaws.hinge, jaw_open=math.radians(12.5))
    many, fault = design_drives(DriveSpec(), tip=tips, beak_rot=rots, **common)
    worst = np.min(np.stack(list(drive_report(many).values())), axis=0)
    built = folded = 0
    for k in range(n):
        try:
            one = design_drive(DriveSpec(), tip=tuple(tips[k]), beak_rot=rots[k], pin_diameter=6.0,
                               **common)
        except ConfigError:
            assert fault[k] in FAULTS
            continue
        if fault[k] == 3:
            folded += 1
            assert min(drive_report(one).values()) < one.spec.transmission_limit
            continue
        assert fault[k] == 0
        assert min(drive_report(one).values()) == pytest.approx(worst[k], abs=1e-9)
        assert float(many.swing_open[k, 0]) == pytest.approx(one.swing_open, abs=1e-12)
        built += 1
    assert 20 < built < n          # both kinds occur: a rod square to the slide is refused
    assert (fault == 2).any()
