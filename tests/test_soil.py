"""The soil model (linkage/soil.py) against closed forms, its calibration routes and [soil]."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.soil import (beak_silhouette, beak_soil_force, jaw_face_pressure, jaw_opening_force,
                          passive_force, regularised, wetted_area)
from linkage.soil_params import FIRM_LOAM, SANDY_LOAM, calibrate_cone_index, soil_preset
from linkage.soil_config import fit_soil_bin, soil_from_table

SOIL = soil_preset("tilled sandy loam")


def _plate(w, top, bottom, K=1):
    """A rectangle w wide (in the plane), from y = bottom to y = top, counter-clockwise."""
    P = np.array([[-w / 2, bottom], [w / 2, bottom], [w / 2, top], [-w / 2, top]])
    return np.repeat(P[None], K, axis=0)


def _force(soil, poly, axis, v, soil_y, b):
    K = poly.shape[0]
    ax = np.tile(axis, (K, 1))
    return beak_soil_force(soil, wetted_area(poly, soil_y, ax), ax, np.tile(v, (K, 1)), soil_y, b)


@pytest.mark.parametrize("soil", [soil_preset("tilled sandy loam"), soil_preset("firm loam")])
@pytest.mark.parametrize("v", [2.0, 40.0, 300.0])
def test_vertical_plate_pushed_down_at_constant_speed_is_the_closed_form(soil, v):
    """Plate w = 30 mm in the plane, b = 45 mm across, d = 80 mm deep, pushed down at v:
    F_y = [q(d) A_p + 2 w d (c_a + K_0 gamma d/2 tan delta)] v / sqrt(v^2 + v_e^2), F_x = 0,
    at the wetted centroid d/2 below the soil line."""
    w, b, d, ys = 30.0, 45.0, 80.0, -200.0
    f = _force(soil, _plate(w, ys + 50, ys - d), (0.0, -1.0), (0.0, -v), ys, b)
    q = soil.c * soil.N_c + soil.gamma * d * soil.N_q
    s = v / math.sqrt(v * v + soil.creep_speed ** 2)
    fric = 2 * w * d * (soil.adhesion_ratio * soil.c + soil.K_0 * soil.gamma * d / 2
                        * math.tan(math.radians(soil.metal_friction_angle)))
    expected = (soil.wedge_factor * q * b * w + fric) * s
    assert f.force[0, 1] == pytest.approx(expected, rel=1e-9)
    assert abs(f.force[0, 0]) < 1e-9 * expected and np.all(f.lateral == 0)
    np.testing.assert_allclose(f.point[0], [0.0, ys - d / 2], rtol=0, atol=1e-9)
    # pulled out at the same speed: friction only, downward
    up = _force(soil, _plate(w, ys + 50, ys - d), (0.0, -1.0), (0.0, v), ys, b)
    assert up.force[0, 1] == pytest.approx(-fric * s, rel=1e-9)


@pytest.mark.parametrize("soil", [soil_preset("tilled sandy loam"), soil_preset("firm loam")])
@pytest.mark.parametrize("d", [20.0, 60.0, 100.0])
def test_horizontal_drag_at_constant_depth_is_rankine_passive_plus_friction(soil, d):
    """F_x = -[b (gamma d^2 K_p / 2 + 2 c d sqrt K_p) + 2 w d (c_a + K_0 gamma d/2 tan delta)] s(v)
    (Rankine's passive force, McKyes 1985 eq. 4.3, on the projected side b x d); no tip bearing."""
    w, b, ys, v = 30.0, 45.0, 0.0, 120.0
    f = _force(soil, _plate(w, 50.0, -d), (0.0, -1.0), (v, 0.0), ys, b)
    Kp = math.tan(math.radians(45 + soil.friction_angle / 2)) ** 2
    gamma, c = soil.unit_weight * 1e-6, soil.cohesion * 1e-3
    passive = b * (0.5 * gamma * d * d * Kp + 2 * c * d * math.sqrt(Kp))
    fric = 2 * w * d * (soil.adhesion_ratio * c + (1 - math.sin(math.radians(soil.friction_angle)))
                        * gamma * d / 2 * math.tan(math.radians(soil.metal_friction_angle)))
    s = v / math.sqrt(v * v + soil.creep_speed ** 2)
    assert f.force[0, 0] == pytest.approx(-(passive + fric) * s, rel=1e-9)
    assert abs(f.force[0, 1]) < 1e-9 * passive and np.all(f.axial == 0)
    # and the other way, the same magnitude
    back = _force(soil, _plate(w, 50.0, -d), (0.0, -1.0), (-v, 0.0), ys, b)
    assert back.force[0, 0] == pytest.approx((passive + fric) * s, rel=1e-9)


def test_prandtl_reissner_factors_and_rankine_are_the_tabulated_values():
    """phi = 30 deg: N_q = 18.40, N_c = 30.14 (Vesic's table, e.g. Das, Principles of
    Foundation Engineering, Table 3.3), K_p = 3, K_0 = 0.5."""
    assert SANDY_LOAM.N_q == pytest.approx(18.40, abs=0.005)
    assert SANDY_LOAM.N_c == pytest.approx(30.14, abs=0.005)
    assert SANDY_LOAM.K_p == pytest.approx(3.0, rel=1e-12)
    assert SANDY_LOAM.K_0 == pytest.approx(0.5, rel=1e-12)
    assert FIRM_LOAM.N_q == pytest.approx(23.18, abs=0.005)     # phi = 32 deg
    assert FIRM_LOAM.N_c == pytest.approx(35.49, abs=0.005)


@pytest.mark.parametrize("name, cone_index, cohesion", [("tilled sandy loam", 0.1, 2.46),
                                                         ("firm loam", 1.0, 27.07)])
def test_cone_index_calibration_reproduces_the_stated_coefficients(name, cone_index, cohesion):
    """docs/machine.md's soil table: c from the cone index by q_c = c N_c + gamma z_ref N_q."""
    texture = {"tilled sandy loam": SANDY_LOAM, "firm loam": FIRM_LOAM}[name]
    s = calibrate_cone_index(texture, cone_index)
    assert s.cohesion == pytest.approx(cohesion, abs=0.005)
    assert s.cone_index == pytest.approx(cone_index, rel=1e-12)
    assert soil_preset(name).cohesion == pytest.approx(s.cohesion, rel=1e-12)
    # by hand: (q_c - gamma z N_q) / N_c in kPa
    by_hand = (cone_index * 1e3 - texture.unit_weight * 0.1 * texture.N_q) / texture.N_c
    assert s.cohesion == pytest.approx(by_hand, rel=1e-12)
    with pytest.raises(ValueError, match="below"):
        calibrate_cone_index(texture, 0.01)


def test_soil_bin_table_fit_recovers_cohesion_and_friction_angle(tmp_path):
    """A drag table made with the model on a 45 mm blade (no side friction) gives c and phi back."""
    truth = soil_preset("firm loam")
    d = np.array([30.0, 50.0, 70.0, 90.0, 110.0])
    v = np.array([20.0, 80.0, 150.0, 60.0, 10.0])
    F = passive_force(truth, d, 45.0) * regularised(v, truth.creep_speed)
    path = tmp_path / "bin.csv"
    path.write_text("depth,speed,force\n" + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r}\n" for a, b, c in zip(d, v, F)))
    fitted = soil_from_table(Table({"preset": "firm loam", "bin_table": str(path)}, "soil"))
    assert fitted.cohesion == pytest.approx(truth.cohesion, rel=1e-9)
    assert fitted.friction_angle == pytest.approx(truth.friction_angle, rel=1e-9)
    table = np.column_stack([d, v, F])
    assert fit_soil_bin(truth, table, 45.0).cohesion == pytest.approx(truth.cohesion, rel=1e-9)
    path.write_text("depth,speed,force\n30,20,abc\n")
    with pytest.raises(ConfigError, match="line 2"):
        soil_from_table(Table({"bin_table": str(path)}, "soil"))


def test_soil_table_routes_and_errors():
    assert soil_from_table(Table({}, "soil")).name == "tilled sandy loam"
    s = soil_from_table(Table({"cone_index": 0.3}, "soil"))
    assert s.cone_index == pytest.approx(0.3, rel=1e-12)
    assert soil_from_table(Table({"cohesion": 4.0}, "soil")).cohesion == 4.0
    with pytest.raises(ConfigError, match="one calibration route"):
        soil_from_table(Table({"cohesion": 4.0, "cone_index": 0.3}, "soil"))
    with pytest.raises(ConfigError, match=r"soil.cone_index = 9: .*\[0.05, 2\]"):
        soil_from_table(Table({"cone_index": 9}, "soil"))
    with pytest.raises(ConfigError, match="soil.preset"):
        soil_from_table(Table({"preset": "peat"}, "soil"))
    with pytest.raises(ConfigError, match="unknown key"):
        soil_from_table(Table({"cohesin": 3}, "soil"))


def test_jaw_opening_force_is_at_rest_closing_and_passive_opening():
    """The jaws' term: Jaky's at-rest K_0 gamma d^2 b / 2 on a standing or closing face, Rankine's
    passive force once it opens fast, half way (s = 1/sqrt 2) at the creep speed; and it is
    the integral of :func:`jaw_face_pressure` over the depth (the duckbill integrates that)."""
    d, b = np.array([0.0, 40.0, 80.0]), 45.0
    fast = jaw_opening_force(SOIL, d, b, 1e6)
    np.testing.assert_allclose(fast, passive_force(SOIL, d, b), rtol=1e-9)
    assert fast[0] == 0 and fast[2] > fast[1] > 0
    rest = 0.5 * b * SOIL.K_0 * SOIL.gamma * d * d
    np.testing.assert_allclose(jaw_opening_force(SOIL, d, b, -50.0), rest, rtol=1e-12)
    np.testing.assert_allclose(jaw_opening_force(SOIL, d, b, 0.0), rest, rtol=1e-12)
    slow = jaw_opening_force(SOIL, d, b, SOIL.creep_speed)
    np.testing.assert_allclose(slow, rest + (passive_force(SOIL, d, b) - rest) / math.sqrt(2),
                               rtol=1e-12)
    firm = soil_preset("firm loam")
    x, w = np.polynomial.legendre.leggauss(8)           # exact for the linear pressure
    for v in (-10.0, 3.0, 400.0):
        z = 40.0 * (x + 1.0)
        integral = b * 40.0 * np.sum(w * jaw_face_pressure(firm, z, v))
        assert integral == pytest.approx(float(jaw_opening_force(firm, 80.0, b, v)), rel=1e-12)
    assert jaw_face_pressure(firm, -5.0, 100.0) == 0


def _clip_reference(P, ys):
    """Sutherland-Hodgman against y <= ys, then the shoelace area and centroid."""
    out = []
    for i in range(len(P)):
        a, b = P[i], P[(i + 1) % len(P)]
        ina, inb = a[1] <= ys, b[1] <= ys
        if ina:
            out.append(a)
        if ina != inb:
            t = (ys - a[1]) / (b[1] - a[1])
            out.append(a + t * (b - a))
    if len(out) < 3:
        return 0.0, None
    Q = np.array(out)
    x, y = Q[:, 0], Q[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cr = x * y1 - x1 * y
    A = cr.sum() / 2
    if A == 0:              # the water line along an edge: a clip of no area has no centroid
        return 0.0, None
    return abs(A), np.array([((x + x1) * cr).sum(), ((y + y1) * cr).sum()]) / (6 * A)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-100, 100), st.floats(-100, 100)), min_size=3, max_size=9),
       st.floats(-120, 120), st.booleans())
def test_wetted_area_is_the_clipped_polygon(points, ys, clockwise):
    """Green's theorem on each edge's wetted part = clipping + shoelace, on random convex polygons."""
    from scipy.spatial import ConvexHull, QhullError
    pts = np.array(points)
    try:
        hull = ConvexHull(pts)
    except (QhullError, ValueError):
        return
    P = pts[hull.vertices]
    if hull.volume < 1.0:
        return
    if clockwise:
        P = P[::-1]
    A, C = _clip_reference(P, ys)
    w = wetted_area(P[None], ys, np.array([[0.0, -1.0]]))
    assert w.area[0] == pytest.approx(A, rel=1e-9, abs=1e-9)
    if A > 1e-6:
        np.testing.assert_allclose(w.centroid[0], C, rtol=0, atol=1e-7)
        assert w.depth[0] == pytest.approx(ys - P[:, 1].min(), rel=1e-12)


def test_beak_silhouette_wedge_at_the_seed_depth():
    """The seed's beak (45 mm at 90 mm) vertical, tip 80 mm deep: the wetted wedge's area,
    centroid (2/3 of the way up from the tip) and width at the soil line (40 mm)."""
    sil = beak_silhouette(45.0, 90.0)[None] + np.array([0.0, -80.0])
    w = wetted_area(sil, 0.0, np.array([[0.0, -1.0]]))
    assert w.area[0] == pytest.approx(0.5 * 40.0 * 80.0, rel=1e-12)
    np.testing.assert_allclose(w.centroid[0], [0.0, -80.0 / 3], atol=1e-12)
    assert w.width_across[0] == pytest.approx(40.0, rel=1e-12)
    assert w.depth[0] == pytest.approx(80.0, rel=1e-12)
