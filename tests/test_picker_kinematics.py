"""Picker kinematics: analytic rates against central differences, dead points, timing."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.picker import (claw_row, cycle_crank_angles, dead_points, design_picker,
                            pick_time, picker_kinematics, throughput)
from linkage.picker_config import picker_config_from_table

SEED = dict(c=165, psi=90, gamma_min=44, e=210, alpha0=50, tray_angle=50, g=120, speed_rpm=15)
ANGLES = ["delta1", "delta2", "delta3", "delta5", "delta6"]
RATES = {"delta1": "omega1", "delta2": "omega2", "delta3": "omega3", "delta5": "omega5",
         "delta6": "omega6", "f": "f_dot"}
ACCELS = {"omega1": "eps1", "omega2": "eps2", "omega3": "eps3", "omega5": "eps5",
          "omega6": "eps6", "f_dot": "f_ddot"}


def design(**kw):
    return design_picker(picker_config_from_table(Table({**SEED, **kw}, "picker")))


def _rel(fd, an):
    scale = np.max(np.abs(an))
    return np.max(np.abs(fd - an)) / scale if scale > 0 else np.max(np.abs(fd))


def check_fd(d, n=40):
    """Max relative error of first and second derivatives against central differences."""
    w = d.omega1
    h = 2e-5 / abs(w)                       # crank step 2e-5 rad
    t = np.linspace(0.013, 0.987, n) * d.period
    at = lambda tt: picker_kinematics(d, d.crank_throw + w * tt)
    m0, mp, mm = at(t), at(t + h), at(t - h)
    errs1, errs2 = [], []
    for x, v in RATES.items():
        a, b = getattr(mp, x), getattr(mm, x)
        diff = np.angle(np.exp(1j * (a - b))) if x in ANGLES else a - b
        errs1.append(_rel(diff / (2 * h), getattr(m0, v)))
    errs1.append(_rel((mp.G - mm.G) / (2 * h), m0.vG))
    for v, acc in ACCELS.items():
        errs2.append(_rel((getattr(mp, v) - getattr(mm, v)) / (2 * h), getattr(m0, acc)))
    errs2.append(_rel((mp.vG - mm.vG) / (2 * h), m0.aG))
    return max(errs1), max(errs2)


def test_seed_fd_agreement():
    e1, e2 = check_fd(design())
    assert e1 < 1e-6
    assert e2 < 1e-4


@settings(max_examples=15, deadline=None)
@given(c=st.floats(50, 400), psi=st.floats(30, 110), frac=st.floats(0.2, 0.9),
       K=st.sampled_from([1.0, 1.1, 1.25]), e=st.floats(80, 400), alpha0=st.floats(20, 70),
       g=st.floats(0, 300), pick=st.sampled_from(["folded", "extended"]),
       branch=st.sampled_from(["up", "down"]), direction=st.sampled_from(["ccw", "cw"]))
def test_random_designs_fd_and_dead_points(c, psi, frac, K, e, alpha0, g, pick, branch, direction):
    gamma = frac * (90 - psi / 2) * (0.5 if K > 1 else 1.0)
    try:
        d = design(c=c, psi=psi, gamma_min=gamma, K=K, e=e, alpha0=alpha0, tray_angle=alpha0, g=g,
                   pick_at=pick, branch=branch, crank_direction=direction)
    except ConfigError as exc:  # an infeasible random K-combination is refused, never NaN
        assert exc.key.startswith("picker.")
        return
    e1, e2 = check_fd(d, n=25)
    assert e1 < 1e-6 and e2 < 1e-4
    m = picker_kinematics(d, np.array([d.crank_pick, d.crank_throw]))
    vmax = picker_kinematics(d, cycle_crank_angles(d, 180)).speed.max()
    assert np.all(m.speed < 1e-12 * max(vmax, 1.0) + 1e-9)
    assert np.allclose(m.G, [d.G_pick, d.G_throw], atol=1e-9)
    # branch kept at every sample: C stays on the configured side of D -> B
    mc = picker_kinematics(d, cycle_crank_angles(d, 360))
    side = np.sign(mc.B[:, 0] * mc.C[:, 1] - mc.B[:, 1] * mc.C[:, 0])
    assert np.all(side == d.branch)
    assert np.allclose(mc.delta5 - mc.delta3, d.beta0, atol=1e-12)


def test_seed_dead_points_and_timing():
    d = design()
    m = picker_kinematics(d, np.array([d.crank_throw, d.crank_pick]))
    assert m.speed[0] < 1e-9 and m.speed[1] < 1e-9          # mm/s
    assert pick_time(d) == pytest.approx(2.0, abs=1e-12)     # 15 r/min, K = 1
    assert d.period == pytest.approx(4.0, abs=1e-12)
    assert throughput(d) == pytest.approx(90.0)
    assert dead_points(d)["pick"]["t"] == pytest.approx(2.0)
    assert m.t[1] % d.period == pytest.approx(2.0, abs=1e-12)  # t is not wrapped
    assert math.degrees(m.delta6[0]) == pytest.approx(90.0, abs=1e-9)    # vertical at throw
    assert math.degrees(m.delta6[1]) == pytest.approx(140.0, abs=1e-9)   # square to tray at pick
    assert m.f[0] == pytest.approx(d.f2, abs=1e-9) and m.f[1] == pytest.approx(d.f1, abs=1e-9)


def test_cycle_samples_include_pick_exactly():
    d = design(K=1.2, gamma_min=25)
    th = cycle_crank_angles(d, 100)
    m = picker_kinematics(d, th)
    assert np.min(np.abs(m.t - d.pick_time)) < 1e-12
    assert m.t[0] == 0.0 and m.t[-1] == pytest.approx(d.period)
    i = int(np.argmin(np.abs(m.t - d.pick_time)))
    assert m.speed[i] < 1e-9
    # quick return: the two strokes take pi -+ theta of crank turn
    assert d.pick_time != pytest.approx(d.period / 2, abs=1e-3)
    d2 = design(K=1.2, gamma_min=25, crank_direction="cw")
    assert d.pick_time + d2.pick_time == pytest.approx(d.period, abs=1e-12)


def test_claw_row():
    d = design(claws=6, claw_pitch=90)
    assert claw_row(d) == pytest.approx([-225, -135, -45, 45, 135, 225])
    assert design(claws=4, speed_rpm=20).throughput == pytest.approx(80.0)


def test_transmission_angle_range_matches_samples():
    d = design()
    m = picker_kinematics(d, cycle_crank_angles(d, 3600))
    assert math.degrees(m.gamma.min()) == pytest.approx(44.0, abs=1e-3)
    assert math.degrees(m.gamma.max()) == pytest.approx(90.0, abs=0.05)  # sampled peak
    assert m.gamma.min() >= d.gamma_min - 1e-12
