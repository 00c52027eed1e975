"""The duckbill: motion laws, cam synthesis, independent contact check, timing, bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import brentq
from scipy.spatial import cKDTree

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.cam_laws import CamProgram, motion_law
from linkage.duckbill_config import LAWS
from linkage.duckbill import design_duckbill
from linkage.duckbill_config import DuckbillSpec
from linkage.duckbill_jaws import JawGeometry, jaw_polygons
from linkage.duckbill_config import duckbill_spec, duckbill_spec_from_table
from linkage.planter import DesignBatch, planter_pose
from linkage.planter_config import planter_config


# --------------------------------------------------------------------------- motion laws
PEAKS = {"cycloidal": (2.0, 2.0 * math.pi), "3-4-5": (1.875, 10.0 / math.sqrt(3.0)),
         "modified-sine": (4.0 * math.pi / (math.pi + 4.0), 4.0 * math.pi ** 2 / (math.pi + 4.0))}


@pytest.mark.parametrize("name", LAWS)
def test_law_textbook_peaks_and_ends(name):
    u = np.linspace(0.0, 1.0, 400001)
    s, v, a, j = motion_law(name, u)
    vmax, amax = PEAKS[name]
    # textbook: cycloidal 2 h/b, 2 pi h/b^2; 3-4-5 1.875, 5.7735; modified sine 1.76, 5.53
    assert v.max() == pytest.approx(vmax, abs=1e-9)
    assert np.abs(a).max() == pytest.approx(amax, abs=1e-8)
    assert (s[0], s[-1]) == (pytest.approx(0.0, abs=1e-15), pytest.approx(1.0, abs=1e-14))
    assert np.abs([v[0], v[-1], a[0], a[-1]]).max() < 1e-12
    assert s[200000] == pytest.approx(0.5, abs=1e-14)
    assert np.all(np.diff(s) >= -1e-15)                      # a rise never goes back


@pytest.mark.parametrize("name", LAWS)
def test_law_derivatives_by_finite_differences(name):
    u = np.linspace(0.003, 0.997, 997)
    h = 1e-6
    for k in range(3):
        f = lambda x: motion_law(name, x)[k]      # noqa: E731
        fd = (f(u + h) - f(u - h)) / (2 * h)
        exact = motion_law(name, u)[k + 1]
        assert np.abs(fd - exact).max() < 2e-6 * max(1.0, np.abs(exact).max()), (name, k)


PROGRAM = CamProgram(0.3, 1.2, 2.0, 3.9, 0.25, "modified-sine", "3-4-5")


@pytest.mark.parametrize("prog", [PROGRAM, CamProgram(5.5, 6.6, 7.0, 8.0, 0.2),
                                  CamProgram(0.0, 0.5, 0.5, 2.0, 0.1, "3-4-5", "cycloidal")])
def test_program_continuous_at_every_joint(prog):
    """s, s', s'' continuous at each joint (one-sided limits agree, FD slopes match)."""
    joints = [prog.rise_start, prog.rise_end, prog.return_start, prog.return_end]
    eps = 1e-7
    for g in joints:
        left = prog.evaluate(np.array([g - eps]))
        right = prog.evaluate(np.array([g + eps]))
        for p in range(3):                                   # s, v, a
            bound = 4 * eps * max(1.0, float(np.abs(prog.evaluate(np.linspace(0, 7, 7001))[p + 1]).max()))
            assert abs(left[p][0] - right[p][0]) < bound, (g, p)
        # finite-difference velocity and acceleration across the joint equal the law's
        # (the jerk may jump at a joint: the central difference of v is off by <= h |j|)
        h = 1e-5
        jmax = float(np.abs(prog.evaluate(np.linspace(0, 7, 7001))[3]).max())
        s = lambda x: prog.evaluate(np.array([x]))[0][0]    # noqa: E731
        v = lambda x: prog.evaluate(np.array([x]))[1][0]    # noqa: E731
        assert (s(g + h) - s(g - h)) / (2 * h) == pytest.approx(v(g), abs=1e-6)
        assert (v(g + h) - v(g - h)) / (2 * h) == pytest.approx(
            prog.evaluate(np.array([g]))[2][0], abs=h * jmax)


def test_program_dwells_exactly_constant():
    p = PROGRAM
    closed = np.concatenate([np.linspace(p.return_end, p.rise_start + 2 * math.pi, 500)[1:-1]])
    opened = np.linspace(p.rise_end, p.return_start, 500)
    s, v, a, j = p.evaluate(closed)
    assert np.all(s == 0.0) and np.all(v == 0.0) and np.all(a == 0.0) and np.all(j == 0.0)
    s, v, a, j = p.evaluate(opened)
    assert np.all(s == p.lift) and np.all(v == 0.0) and np.all(a == 0.0)
    # periodic: one turn later the same
    g = np.linspace(0, 2 * math.pi, 777)
    assert np.allclose(p.evaluate(g)[0], p.evaluate(g + 2 * math.pi)[0], rtol=0, atol=1e-13)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(LAWS), st.sampled_from(LAWS), st.floats(0.0, 6.0),
       st.floats(0.05, 1.5), st.floats(0.0, 1.0), st.floats(0.05, 1.5), st.floats(0.01, 0.5))
def test_program_velocity_is_slope_of_displacement(law1, law2, start, rise, dwell, fall, lift):
    if start + rise + dwell + fall > start + 2 * math.pi:
        return
    p = CamProgram(start, start + rise, start + rise + dwell, start + rise + dwell + fall, lift,
                   law1, law2)
    g = np.linspace(0.0, 2 * math.pi, 3001)
    h = 1e-6
    fd = (p.evaluate(g + h)[0] - p.evaluate(g - h)[0]) / (2 * h)
    assert np.abs(fd - p.evaluate(g)[1]).max() < 1e-5 * max(1.0, lift / min(rise, fall) ** 2)
    s = p.evaluate(g)[0]
    assert s.min() >= -1e-15 and s.max() <= lift + 1e-15


# --------------------------------------------------------------------------- the seed design
@pytest.fixture(scope="module")
def seed():
    from geargen.config import load_toml
    from tests.helpers import EXAMPLES
    from dataclasses import replace
    cfg = planter_config(load_toml(EXAMPLES / "planter.toml"))
    # the figures below are for the carrier turning with chi (geargen's former sense)
    cfg = replace(cfg, case=replace(cfg.case, carrier_sense="ccw"))
    return cfg, design_duckbill(DuckbillSpec(), cfg.design, cfg.case)


def _signed_distance(tree, ring, p):
    """Signed distance of point p from the closed polygon ``ring`` (negative inside)."""
    _, k = tree.query(p)
    n = len(ring)
    best = np.inf
    sign = 1.0
    for a, b in ((ring[k - 1], ring[k]), (ring[k], ring[(k + 1) % n])):
        ab = b - a
        t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
        d = np.hypot(*(p - a - t * ab))
        if d < best:
            best = d
            cross = ab[0] * (p - a)[1] - ab[1] * (p - a)[0]
            sign = -1.0 if cross > 0 else 1.0           # ring is counter-clockwise
    return sign * best


def test_independent_contact_check(seed):
    """Rotate the cam profile through a turn; 1-D search for the touching follower angle.

    Only the profile points (dense, the shipped shape) and the follower's
    pivot, lever and roller radius are used: no motion law, no synthesis formula.
    """
    _, d = seed
    cam = d.cam
    gam_fine = np.linspace(0.0, 2 * math.pi, 1 << 16, endpoint=False)
    ring = cam.profile(gam_fine)[::-1]                       # counter-clockwise
    assert np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1]) > 0
    P = np.asarray(cam.pivot)
    r, l = cam.roller_radius, cam.lever
    lo_a, hi_a = cam.alpha_closed - 0.6, cam.alpha_closed + 0.25
    worst = 0.0
    tree = cKDTree(ring)                       # the profile's, in its own (cam) frame
    for g in np.linspace(0.0, 2 * math.pi, 360, endpoint=False):
        c, s = math.cos(g), math.sin(g)
        # plate-frame point p -> cam frame R(-g) p
        def gap(alpha):
            p = P + l * np.array([math.cos(alpha), math.sin(alpha)])
            q = np.array([c * p[0] + s * p[1], -s * p[0] + c * p[1]])
            return _signed_distance(tree, ring, q) - r
        scan = np.linspace(lo_a, hi_a, 60)
        vals = np.array([gap(a) for a in scan])
        # roller moves outwards as alpha decreases: contact = the sign change nearest
        # the outside (smallest alpha with the roller clear before it)
        k = np.nonzero((vals[:-1] > 0) & (vals[1:] <= 0))[0]
        assert k.size, g
        found = brentq(gap, scan[k[0]], scan[k[0] + 1], xtol=1e-13)
        designed = cam.follower(np.array([g]))[0][0]
        worst = max(worst, abs(found - designed))
    assert worst < 1e-6, worst


def test_pressure_angle_two_ways(seed):
    """From the law's derivative, and from the profile's normal at the contact point."""
    _, d = seed
    cam = d.cam
    M = 1 << 16
    gam_fine = np.linspace(0.0, 2 * math.pi, M, endpoint=False)
    prof = cam.profile(gam_fine)
    tree = cKDTree(prof)
    gam = np.linspace(0.0, 2 * math.pi, 720, endpoint=False)
    formula = np.degrees(cam.pressure_angle(gam))
    alpha = cam.follower(gam)[0]
    C = cam.roller_centre(alpha)                                 # plate frame
    c, s = np.cos(gam), np.sin(gam)
    Cc = np.stack([c * C[:, 0] + s * C[:, 1], -s * C[:, 0] + c * C[:, 1]], axis=-1)
    _, k = tree.query(Cc)                                        # contact: profile point nearest
    tang = prof[(k + 1) % M] - prof[k - 1]                       # profile tangent (central diff.)
    normal = np.stack([-tang[:, 1], tang[:, 0]], axis=-1)
    normal /= np.hypot(normal[:, 0], normal[:, 1])[:, None]
    # to the plate frame, compare with the roller centre's velocity direction (perp. to lever)
    nx, ny = c * normal[:, 0] - s * normal[:, 1], s * normal[:, 0] + c * normal[:, 1]
    vel = np.stack([-np.sin(alpha), np.cos(alpha)], axis=-1)
    geometric = np.degrees(np.arccos(np.clip(np.abs(nx * vel[:, 0] + ny * vel[:, 1]), 0, 1)))
    assert np.abs(geometric - formula).max() < 0.01
    assert formula.max() > 20.0                                  # the test sees real angles


def test_pitch_derivatives_and_curvature_by_finite_differences(seed):
    _, d = seed
    cam = d.cam
    g = np.linspace(0.01, 2 * math.pi - 0.01, 997)
    h = 1e-6
    Q, Qp, Qpp = cam.pitch(g)
    assert np.abs((cam.pitch(g + h)[0] - cam.pitch(g - h)[0]) / (2 * h) - Qp).max() < 1e-5
    assert np.abs((cam.pitch(g + h)[1] - cam.pitch(g - h)[1]) / (2 * h) - Qpp).max() < 1e-4
    # on a dwell the pitch curve is the base circle: curvature 1 / base radius
    dwell = np.linspace(d.timing.gamma[3] + 0.05, 2 * math.pi - 0.05, 50)
    assert np.allclose(cam.pitch_curvature(dwell), 1.0 / cam.base_radius, rtol=1e-12)
    assert np.allclose(np.hypot(*cam.profile(dwell).T), cam.base_radius - cam.roller_radius)


def test_jaw_gap_closed_form():
    j = JawGeometry(width=45.0, length=90.0, hinge=(12.25, 82.0), thickness=1.0)
    delta = np.radians([0.0, 5.0, 11.0])
    # tip point about (e, H): x = e (1 - cos d) + H sin d, both jaws
    exact = 2 * (12.25 * (1 - np.cos(delta)) + 82.0 * np.sin(delta))
    assert np.allclose(j.tip_gap(delta), exact, atol=1e-12)
    assert j.clear_opening(np.array([0.0]))[0] == 0.0


def test_seed_design_meets_default_windows(seed):
    """Numbers (seed 000 printed design, default [planter.duckbill])."""
    cfg, d = seed
    t = d.timing
    chi = dict(zip(("open_start", "fully_open", "close_start", "closed"), np.degrees(t.chi)))
    assert chi["open_start"] == 0.0                                # opens at target 1
    assert chi["fully_open"] == pytest.approx(40.0)
    assert chi["close_start"] == pytest.approx(54.00, abs=0.01)    # open beak out of the soil
    assert chi["closed"] == pytest.approx(145.63 - 15.0)           # before target 3
    assert math.degrees(t.receiving) == pytest.approx(145.63)
    # the jaws over the cycle: closed from the receiving point to target 1 ...
    closed = (d.chi >= t.chi[3]) | (d.chi <= t.chi[0])
    assert np.all(d.tip_gap[closed] == 0.0)
    # ... fully open from fully_open until the beak is out of the soil
    fully = (d.chi >= t.chi[1]) & (d.chi <= t.chi[2])
    assert np.allclose(np.degrees(d.jaw[fully]), d.jaw_angle, atol=1e-12)
    # the open beak is below the soil line before the exit, entirely above after it
    from linkage.duckbill_events import open_beak_bottom
    bottom = open_beak_bottom(cfg.design, cfg.case, d.jaws, math.radians(d.jaw_angle))
    assert bottom(np.array([t.chi[2] - 0.01]))[0] < cfg.case.soil_y < \
        bottom(np.array([t.chi[2] + 0.01]))[0]
    assert d.gap_at_receiving == 0.0
    # the clear opening below the pot's rest height (34.12 mm), the shipped jaws' slit included
    assert d.jaw_angle == 12.5 and d.jaw_angle_needed == pytest.approx(12.003, abs=1e-3)
    assert d.open_gap == pytest.approx(34.347, abs=1e-3) and d.open_gap >= 33.0
    # the drive's ratio (1.083..1.090) turns the follower 11.50 deg for the 12.5 deg jaws
    assert math.degrees(d.cam.program.lift) == pytest.approx(11.503, abs=1e-3)
    assert d.max_pressure_angle == pytest.approx(21.55, abs=0.01)
    assert d.min_convex_radius == pytest.approx(23.97, abs=0.01)
    assert d.min_convex_radius > d.spec.roller_radius + d.spec.curvature_margin
    assert d.ok, d.checks


def test_hole_entering_equals_closed_wedge(seed):
    """Entering the soil the jaws are closed: the cut equals today's wedge hole (one side)."""
    cfg, d = seed
    from linkage.planter import hole_width
    total = float(hole_width(DesignBatch.of(cfg.design), cfg.case)[0])
    assert d.hole_entering <= total + 1e-6
    assert d.hole_span >= total - 0.2                    # the opening jaws only add to the hole
    assert max(d.hole_entering, d.hole_leaving) <= d.hole_span + 1e-9


def test_jaw_polygons_closed_are_the_beak_wedge(seed):
    cfg, d = seed
    from linkage.planter import beak_corners
    chi = np.linspace(0, 2 * math.pi, 13)
    L, R, pose = jaw_polygons(cfg.design, cfg.case, d.jaws, chi, np.zeros(13))
    wedge = beak_corners(DesignBatch.of(cfg.design), cfg.case.beak,
                         planter_pose(DesignBatch.of(cfg.design), cfg.case.planting_point, chi))[0]
    assert np.allclose(L[:, 0], wedge[:, 0]) and np.allclose(R[:, 0], wedge[:, 0])
    corners = np.concatenate([L[:, 1:2], R[:, 1:2]], axis=1)
    assert np.allclose(np.sort(corners[..., 0], axis=1), np.sort(wedge[:, 1:, 0], axis=1))


# --------------------------------------------------------------------------- bad input
def _spec(**kw):
    return DuckbillSpec(**kw)


@pytest.mark.parametrize("timing, key, words", [
    # the jaws may start to part before target 1 (the pot is held until the opening
    # reaches it), but not before the pot has dropped in at the receiving point
    (("target 3 - 365", "target 1 + 25", "soil exit", "target 3 - 15"), "open_start",
     "misses by 5.00 deg"),
    (("target 1", "target 1 + 60", "soil exit + 10", "target 3 - 15"), "fully_open",
     "before it leaves"),
    (("target 1", "target 1 + 25", "soil exit - 4", "target 3 - 15"), "close_start",
     "misses by 4.00 deg"),
    (("target 1", "target 1 + 25", "soil exit", "target 3 + 10"), "closed",
     "misses by 10.00 deg"),
    (("target 1", "target 1 + 25", "target 3 - 15", "soil exit"), "closed", "after close_start"),
])
def test_contradictory_windows_are_config_errors(seed, timing, key, words):
    cfg, _ = seed
    with pytest.raises(ConfigError) as e:
        design_duckbill(_spec(timing=timing), cfg.design, cfg.case)
    assert e.value.key == f"planter.duckbill.{key}"
    assert words in str(e.value)


def test_pot_the_hinge_cannot_pass(seed):
    from linkage.seedling_config import Seedling
    cfg, _ = seed
    with pytest.raises(ConfigError) as e:
        design_duckbill(_spec(max_jaw_angle=12.0), cfg.design, cfg.case,
                        seedling=Seedling(top_diameter=32.0))
    assert e.value.key == "seedling.top_diameter"          # and the beak's key in the text
    assert "deg more than planter.duckbill.max_jaw_angle = 12 deg" in str(e.value)
    assert "mm short" in str(e.value)
    with pytest.raises(ConfigError) as e:        # far wider than the hinge allows
        design_duckbill(_spec(), cfg.design, cfg.case, seedling=Seedling(top_diameter=150.0))
    assert "deg more than planter.duckbill.max_jaw_angle = 30 deg" in str(e.value)
    with pytest.raises(ConfigError) as e:        # a floor the closed beak cannot hold
        design_duckbill(_spec(), cfg.design, cfg.case,
                        seedling=Seedling(top_diameter=44.0, bottom_diameter=44.0))
    assert e.value.key == "seedling.bottom_diameter" and "planter.beak.length" in str(e.value)


def test_failing_design_is_returned_with_failed_checks(seed):
    cfg, _ = seed
    d = design_duckbill(_spec(timing=("target 1", "target 1 + 8", "soil exit", "target 3 - 15")),
                        cfg.design, cfg.case)
    assert not d.ok
    failed = [v for v in d.checks if not v.passed]
    assert "duckbill.pressure_angle" in [v.id for v in failed]
    assert d.max_pressure_angle > 35.0
    v = next(v for v in failed if v.id == "duckbill.pressure_angle")
    assert (v.figure, v.limit, v.unit) == (d.max_pressure_angle, 35.0, "deg")
    small_jaw = design_duckbill(_spec(jaw_angle=6.0), cfg.design, cfg.case)
    first = [v for v in small_jaw.checks if not v.passed][0]
    assert first.id == "duckbill.open_gap" and first.text.startswith("duckbill clear opening")
    assert first.figure == small_jaw.open_gap < first.limit


def test_config_reader_keys_and_errors():
    spec = duckbill_spec({"planter": {"duckbill": {"open_start": 2.5, "rise_law": "3-4-5",
                                                   "pot_clearance": 2}}})
    assert spec.timing[0] == 2.5 and spec.rise_law == "3-4-5" and spec.pot_clearance == 2.0
    from dataclasses import replace
    # left out, the opening start, rise and jaw angle are searched for the planter
    assert duckbill_spec({}) == replace(DuckbillSpec(), search=("open_start", "fully_open",
                                                                "jaw_angle"))
    assert duckbill_spec({"planter": {"duckbill": {"jaw_angle": 14.0}}}).search == (
        "open_start", "fully_open")
    for table, key in (({"rise_law": "harmonic"}, "rise_law"), ({"pot_diameter": 30}, "pot_diameter"),
                       ({"pot_clearance": -1}, "pot_clearance"),
                       ({"closed": True}, "closed"), ({"typo": 1}, "typo"),
                       ({"roller_radius": 50.0}, "roller_radius")):
        with pytest.raises(ConfigError) as e:
            duckbill_spec_from_table(Table(table, "planter.duckbill"))
        assert e.value.key == f"planter.duckbill.{key}"


def test_bad_timing_string(seed):
    cfg, _ = seed
    with pytest.raises(ConfigError) as e:
        design_duckbill(_spec(timing=("when ready", "target 1 + 25", "soil exit", "target 3 - 15")),
                        cfg.design, cfg.case)
    assert e.value.key == "planter.duckbill.open_start" and "soil exit" in str(e.value)


# --------------------------------------------------------------------------- command line
def _cli(capsys, *argv):
    from export.cli import main
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _config_with(tmp_path, planter_example_path, extra: str) -> str:
    import re
    p = tmp_path / "c.toml"
    text = planter_example_path.read_text()
    key = extra.split("=")[0].strip()
    text = re.sub(rf"^{key} = .*$", "", text, flags=re.M)        # the example sets the defaults
    if "[planter.duckbill]" not in text:
        text += "\n[planter.duckbill]\n"
    p.write_text(text.replace("[planter.duckbill]\n", "[planter.duckbill]\n" + extra + "\n"))
    return str(p)


def test_analyze_json_duckbill_contract(capsys, planter_example_path):
    import json
    code, out, err = _cli(capsys, "analyze", str(planter_example_path), "--json")
    summary = json.loads(out)
    assert code == (0 if summary["planting"]["ok"] else 1), err
    d = summary["duckbill"]
    assert set(d["timing_deg"]) == {"open_start", "fully_open", "close_start", "closed"}
    assert d["carrier_sense"] == "cw"                # chi runs backwards in time: events < 0
    assert d["timing_deg"]["close_start"] == pytest.approx(d["soil_exit_deg"], abs=1e-9)
    assert d["soil_exit_deg"] < 0
    assert d["open_gap_mm"] >= d["pot_top_diameter_mm"] + d["pot_clearance_mm"]
    assert d["max_pressure_angle_deg"] <= d["pressure_angle_limit_deg"] == 35.0
    assert d["min_pitch_radius_of_curvature_mm"] > d["roller_radius_mm"] + d["curvature_margin_mm"]
    assert d["gap_at_receiving_mm"] == 0.0 and d["ok"] is True
    code, out, _ = _cli(capsys, "analyze", str(planter_example_path))
    assert "duckbill timing" in out and "check pass  duckbill pressure angle" in out


def test_analyze_exit_1_for_a_window_this_design_cannot_meet(capsys, tmp_path,
                                                             planter_example_path):
    """A fixed timing the design cannot meet is the design's verdict (exit 1) with every
    figure (of the searched timing), never a config error."""
    import json
    path = _config_with(tmp_path, planter_example_path, 'closed = "target 3 + 12"')
    code, out, err = _cli(capsys, "analyze", path, "--json")
    assert code == 1 and "Traceback" not in err
    s = json.loads(out)
    row = s["planting"]["checks"][0]
    assert row["id"] == "planting.timing.closed" and row["passed"] is False
    assert "planter.duckbill.closed" in row["check"] and "misses by 12.00 deg" in row["check"]
    assert s["planting"]["depth_mm"] > 0 and s["duckbill"]["max_pressure_angle_deg"] > 0


def test_analyze_exit_1_for_a_cam_over_the_pressure_limit(capsys, tmp_path, planter_example_path):
    import json
    path = _config_with(tmp_path, planter_example_path, 'fully_open = "target 1 + 8"')
    code, out, err = _cli(capsys, "analyze", path, "--json")
    assert code == 1
    d = json.loads(out)["duckbill"]                      # the partial results are all there
    assert d["ok"] is False and d["max_pressure_angle_deg"] > 35.0
    assert [c for c in d["checks"] if not c["passed"]][0]["check"].startswith("duckbill pressure")


# --------------------------------------------------------------------------- parts and files
@pytest.fixture(scope="module")
def part_files(seed, tmp_path_factory):
    from export.parts.config import PlanterParts
    from export.parts.duckbill import duckbill_parts
    from tests.helpers import duckbill_layers_for_files
    from export.pipeline.parts import write_duckbill_parts
    _, d = seed
    folder = tmp_path_factory.mktemp("duckbill_parts")
    material = PlanterParts().material
    z = duckbill_layers_for_files(d)
    shapes = duckbill_parts(d, 14.0, 45.0, material, z)
    return d, folder, write_duckbill_parts(shapes, d, folder, 45.0)


def test_part_files_pass_the_package_checks(part_files):
    from export.formats.dxf import check_dxf
    from export.formats.fidelity import check_files
    from export.formats.stl import check_stl
    d, folder, entries = part_files
    names = {e["part"] for e in entries}
    assert {"planter.cam", "planter.follower", "planter.jaw_left", "planter.jaw_right",
            "planter.hinge_pin", "planter.fixing_plate"} <= names
    for e in entries:
        c = check_dxf(folder / e["name"]) if e["kind"] == "dxf" else check_stl(folder / e["name"])
        assert c.ok, (e["name"], c.problems)
    # every file re-read against its design, as the build does
    checks = check_files(folder, {e["name"]: e["design"] for e in entries})
    assert len(checks) == len(entries) and all(f.ok for f in checks), \
        [(f.path, f.problems) for f in checks if not f.ok]


def test_shipped_cam_dxf_touches_the_roller_at_the_designed_follower_angle(part_files):
    """The contact check again, on the cam profile read back from the shipped DXF.

    The file holds a 1440-vertex polyline, so the chordal sag (< 0.5 um) bounds the
    agreement at 1e-4 rad (the 1e-6 rad test above uses the dense design profile).
    """
    from export.formats.dxf import read_contours
    d, folder, _ = part_files
    cam = d.cam
    _, outl, _ = read_contours(folder / "cam.dxf", "OUTLINE")
    ring = np.asarray(outl[0], float)
    if np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1]) < 0:
        ring = ring[::-1]
    tree = cKDTree(ring)
    P = np.asarray(cam.pivot)
    worst = 0.0
    for g in np.linspace(0.0, 2 * math.pi, 72, endpoint=False):
        c, s = math.cos(g), math.sin(g)

        def gap(alpha):
            p = P + cam.lever * np.array([math.cos(alpha), math.sin(alpha)])
            return _signed_distance(tree, ring, np.array([c * p[0] + s * p[1],
                                                          -s * p[0] + c * p[1]])) - cam.roller_radius
        scan = np.linspace(cam.alpha_closed - 0.6, cam.alpha_closed + 0.25, 60)
        vals = np.array([gap(a) for a in scan])
        k = np.nonzero((vals[:-1] > 0) & (vals[1:] <= 0))[0]
        found = brentq(gap, scan[k[0]], scan[k[0] + 1], xtol=1e-12)
        worst = max(worst, abs(found - cam.follower(np.array([g]))[0][0]))
    assert worst < 1e-4, worst


def test_build_stage_writes_json_plots_and_verdicts(seed, tmp_path):
    import json
    from export.build import default_config
    from export.pipeline.context import BuildContext
    from export.pipeline.duckbill import stage_duckbill
    from export.report.build import duckbill_section
    ctx = BuildContext(config=default_config(), folder=tmp_path)
    res = stage_duckbill(ctx)
    data = json.loads((tmp_path / "planter" / "duckbill.json").read_text())
    assert data == res.sections["duckbill"]
    assert res.design is not None and ctx.duckbill is None    # its record hands it on
    ctx.adopt(res)
    assert ctx.duckbill is res.design
    for name in ("duckbill_opening.png", "duckbill_pressure.png", "duckbill_cam.png",
                 "duckbill_drive.png"):
        assert (tmp_path / "planter" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = [v.text for v in res.verdicts if "pressure angle" in v.text]
    assert rows == [f"duckbill pressure angle {data['max_pressure_angle_deg']:.2f} deg <= 35 deg "
                    "over the cam turn"] and data["max_pressure_angle_deg"] <= 35.0
    passed = {v.text: v.passed for v in res.verdicts}
    assert data["ok"] and all(passed[c["check"]] for c in data["checks"])
    assert [c["id"] for c in res.sections["planting"]["checks"]][0] == "planting.released"
    assert "## Duckbill" in duckbill_section(res) and "## Planting process" in duckbill_section(res)


def test_failing_duckbill_keeps_its_results_and_fails_the_build_verdict(tmp_path):
    """A cam over the pressure limit: the stage still writes every figure, the verdict fails
    (build exit 1), and the report names the check with its figure."""
    import json
    from export.build import default_config
    from export.pipeline.context import BuildContext
    from export.pipeline.duckbill import stage_duckbill
    cfg = default_config()
    cfg["planter"]["duckbill"] = {"fully_open": "target 1 + 8"}
    from export.report.build import duckbill_section
    ctx = BuildContext(config=cfg, folder=tmp_path)
    res = stage_duckbill(ctx)
    data = json.loads((tmp_path / "planter" / "duckbill.json").read_text())
    assert data["ok"] is False and data["max_pressure_angle_deg"] > 35.0
    failed = [v for v in res.verdicts if not v.passed]
    assert failed and failed[0].id == "duckbill.pressure_angle"
    assert failed[0].text.startswith("duckbill pressure angle")
    assert "**FAIL**" in duckbill_section(res)


def test_lever_that_cannot_reach_the_base_circle(seed):
    cfg, _ = seed
    with pytest.raises(ConfigError) as e:
        design_duckbill(_spec(base_radius=90.0), cfg.design, cfg.case)
    assert e.value.key == "planter.duckbill.base_radius" and "76.5" in str(e.value)


def test_build_exit_2_and_nothing_written_for_a_malformed_timing(tmp_path, capsys):
    from export.cli import main
    from tests.helpers import EXAMPLES
    text = (EXAMPLES / "seed.toml").read_text() + '\n[planter.duckbill]\nclosed = "target 9"\n'
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    out = tmp_path / "out"
    rc = main(["build", str(cfg), "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and not out.exists()
    assert "planter.duckbill.closed" in err and "a target number in [1, 4]" in err


def test_part_files_count_what_one_planter_needs(part_files):
    """Two beaks: a cam, a follower, a roller and two jaws each; four stub hinge pins, two
    fixing plates (front and back), a pivot pin, a roller axle and the drive each (the parts' quantity, carried into every file's count)."""
    _, _, entries = part_files
    counts = {}
    for e in entries:
        counts.setdefault(e["part"], set()).add(e["count"])
    assert counts == {"planter.cam": {2}, "planter.follower": {2}, "planter.roller": {2},
                      "planter.jaw_left": {2}, "planter.jaw_right": {2},
                      "planter.hinge_pin": {8}, "planter.fixing_plate": {2},
                      "planter.fixing_plate_back": {2},
                      "planter.pivot_pin": {2}, "planter.roller_axle": {2},
                      # the drive (export.parts.drive): a rod, a yoke and two links per beak,
                      # a horn pin and a rod pin, two link pins, guide studs and jaw horn pins
                      "planter.push_rod": {2}, "planter.yoke": {2}, "planter.link": {4},
                      "planter.horn_pin": {2}, "planter.rod_pin": {2}, "planter.link_pin": {4},
                      "planter.guide_stud": {4}, "planter.jaw_horn_pin": {4}}
