"""linkage.duckbill_search: the planting plan search's batched estimates equal, candidate by
candidate, what the one-candidate objects give (CamProgram.evaluate, CamGeometry's pressure
angle and pitch curvature, the drive's jaw angle, process.release_opening and
process.pot_clearance) on the seed planter's candidates."""
import math
from dataclasses import replace

import numpy as np
import pytest

import linkage.duckbill_timing as timing
from geargen.config import load_toml
from linkage.cam_laws import LAWS, CamProgram
from linkage.duckbill_cam import CamGeometry, cam_program
from linkage.duckbill_jaws import jaw_geometry
from linkage.duckbill_search import (Grid, cam_margins, evaluate_programs, release_indices,
                                     released_clearances, soil_exits)
from linkage.planter_config import planter_config
from linkage.process import (face_sheet, pot_clearance, pot_outline, pot_rest_height,
                             release_opening)
from tests.helpers import EXAMPLES

#: numpy's sin/cos on a long array and on a short one may differ by an ulp: the largest
#: difference measured is 4.4e-16 of values up to 1.6e3 (the cycloidal's s'')
ULPS = 1e-14


@pytest.mark.parametrize("rise, back", [(a, b) for a in LAWS for b in LAWS])
def test_many_programs_at_once_are_each_program_s_own(rise, back):
    rng = np.random.default_rng(7)
    programs = []
    for _ in range(40):
        a = np.sort(rng.uniform(0.0, 6.2, 4))
        programs.append(CamProgram(*a, float(rng.uniform(0.1, 0.6)), rise, back))
    theta = np.linspace(0.0, 2.0 * math.pi, 720, endpoint=False)
    many = evaluate_programs(programs, theta)
    for i, p in enumerate(programs):
        one = p.evaluate(theta)
        for q in range(3):
            scale = max(1.0, float(np.abs(one[q]).max()))
            np.testing.assert_allclose(many[q][i], one[q], rtol=0, atol=ULPS * scale)
        assert (many[0][i] == 0.0).sum() == (one[0] == 0.0).sum() > 0        # the dwells exact
        assert (many[0][i] == p.lift).sum() == (one[0] == p.lift).sum() > 0


@pytest.fixture(scope="module")
def seed():
    cfg = planter_config(load_toml(EXAMPLES / "seed.toml"))
    spec, design, case, seedling = cfg.duckbill, cfg.design, cfg.case, cfg.seedling
    jaws = jaw_geometry(spec, case)
    grid = Grid(design, case, jaws, -1)
    cands = [(o, o + r, 14.0) for o in (0.0, 15.0, 30.0, 45.0) for r in (10.0, 25.0, 40.0, 60.0)]
    cache = {"law": grid.law}
    rest = pot_rest_height(jaws, seedling)
    need = seedling.top_diameter + spec.pot_clearance
    found = timing._estimates(spec, design, case, jaws, -1, cands, "planter.duckbill", cache,
                              grid, lambda d: release_opening(jaws, rest, d, spec.jaw_slit), need)
    return cfg, jaws, grid, cands, cache, rest, need, found


def test_the_seed_s_candidates_cam_margins_and_releases_are_each_candidate_s_own(seed):
    cfg, jaws, grid, cands, cache, rest, need, found = seed
    spec = cfg.duckbill
    assert 8 <= len(found) <= len(cands)            # most of these windows can be met
    drive = cache[("drive", 14.0)]
    base = cache[14.0]
    g = np.linspace(0.0, 2.0 * math.pi, timing.CAM_GRID, endpoint=False)
    oks = set()
    for c, ok, delta, k in found:
        chi = (-math.radians(c[0]), -math.radians(c[1])) + base.chi[2:]
        t = replace(base, chi=chi, gamma=tuple(float(v) for v in grid.law.beta(np.array(chi))))
        program = cam_program(t, drive.swing_open, spec)
        cam = CamGeometry(program=program, pivot=drive.pivot, lever=spec.lever_length,
                          base_radius=spec.base_radius, roller_radius=spec.roller_radius,
                          alpha_closed=drive.alpha_closed)
        pressure = math.degrees(float(cam.pressure_angle(g).max()))
        rho = 1.0 / float(cam.pitch_curvature(g).max())
        margin = min(spec.pressure_angle_limit - pressure,
                     rho - spec.roller_radius - spec.curvature_margin)
        assert cam_margins(spec, [program], cam, timing.CAM_GRID)[0] == pytest.approx(margin,
                                                                             abs=1e-9)
        assert ok == (margin >= 0.0)
        oks.add(ok)
        one = drive.jaw_angle(cam.follower(grid.beta)[0])[0]
        np.testing.assert_allclose(delta, one, rtol=0, atol=1e-13)          # rad
        opened = ((release_opening(jaws, rest, one, spec.jaw_slit) >= need)
                  & (grid.tau >= math.radians(c[0]) - 1e-12))
        assert k == int(np.argmax(opened)) and opened.any()
        many, _ = release_indices(grid, [program], cam, drive, np.array([math.radians(c[0])]),
                                  need, lambda d: release_opening(jaws, rest, d, spec.jaw_slit))
        np.testing.assert_allclose(many[0], one, rtol=0, atol=1e-13)
    assert oks == {True, False}                     # both sides of the cam limits among them


def test_the_seed_s_released_clearances_are_each_candidate_s_own(seed):
    cfg, jaws, grid, cands, cache, rest, need, found = seed
    spec, case, seedling = cfg.duckbill, cfg.case, cfg.seedling
    delta = np.stack([f[2] for f in found])
    k = np.array([f[3] for f in found])
    end = soil_exits(grid, jaws, case, delta, k)
    whole = released_clearances(grid, spec, jaws, case, seedling, delta, k, k, end)
    first = released_clearances(grid, spec, jaws, case, seedling, delta, k, k, k + 1)
    rest_ = released_clearances(grid, spec, jaws, case, seedling, delta, k, k + 1, end)
    assert (np.minimum(first, rest_) == whole).all()
    assert np.isinf(released_clearances(grid, spec, jaws, case, seedling, delta, k, k, k)).all()
    for i in range(k.size):
        sl = slice(int(k[i]), int(end[i]))
        assert end[i] - k[i] > 20                    # the open jaws stay in the soil a while
        left = jaws.open_left(face_sheet(jaws, spec.jaw_slit), delta[i, sl])

        def world(q):
            return (grid.soil_tip[sl, None, :] + q[..., :1] * grid.ex[sl, None, :]
                    + q[..., 1:] * grid.ey[sl, None, :])
        one = pot_clearance(world(left), world(left * np.array([-1.0, 1.0])),
                            pot_outline(seedling, grid.soil_tip[k[i]]))
        assert whole[i] == pytest.approx(float(one.min()), abs=1e-12)         # mm
        assert first[i] == pytest.approx(float(one[0]), abs=1e-12)
        # the open jaws' lowest point is above the soil at the exit, not one pose before
        outline = jaws.open_left(jaws.left_outline(), delta[i, end[i] - 1])
        low = (grid.tip[end[i] - 1] + outline[:, :1] * grid.ex[end[i] - 1]
               + outline[:, 1:] * grid.ey[end[i] - 1])[:, 1].min()
        assert low >= case.soil_y
