"""The planting process (linkage/process.py) against an independent computation.

The reference takes the jaw's face sheet from the part builder (export/parts/duckbill.py,
the section the shipped STL and flat pattern are made from), poses it with its own
rigid motions (hinge turn, beak axis from linkage.planter.beak_axis_angle, soil shift),
finds the rest height and the release by bisection on polygon widths, and the
clearance by a dense pose sweep (0.02 deg of idler turn) of plain polygon distances
(vertex-to-edge both ways, edges crossing, containment) - none of process.py's formulas.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from geargen.config import load_toml
from geargen.errors import ConfigError
from linkage.planter import DesignBatch, beak_axis_angle, planter_pose, soil_frame
from linkage.planter_config import planter_config
from linkage.process import planting_process, pot_outline
from linkage.seedling_config import Seedling
from tests.helpers import EXAMPLES

#: Tolerances of the comparison: the reference's sweep step (0.02 deg of idler turn) moves
#: a tip ~0.5 mm per deg, so its minimum misses the continuum's by well under 0.01 mm.
CHI_TOL = 0.02          # deg, release instant
MM_TOL = 0.02           # mm, depth and clearance
DENSE = 0.02            # deg, reference sweep step


def _strip(d) -> np.ndarray:
    from export.parts.jaws import _strip_section
    rings = [np.asarray(r, float) for r in _strip_section(d).to_polygons()]
    assert len(rings) == 1
    return rings[0]


def _turn(pts, angle, centre):
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    d = pts - centre
    return np.stack([centre[0] + c * d[..., 0] - s * d[..., 1],
                     centre[1] + s * d[..., 0] + c * d[..., 1]], axis=-1)


def _min_x_below(poly, y_max):
    """Smallest x of polygon(s) (..., n, 2) clipped to y <= y_max (vertices and edge cuts)."""
    x, y = poly[..., 0], poly[..., 1]
    x2, y2 = np.roll(x, -1, axis=-1), np.roll(y, -1, axis=-1)
    best = np.where(y <= y_max, x, np.inf).min(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (y_max - y) / (y2 - y)
    cut = (t >= 0) & (t <= 1) & np.isfinite(t)
    return np.minimum(best, np.where(cut, x + t * (x2 - x), np.inf).min(axis=-1))


def _width_at(poly, y):
    """Distance of the left jaw polygon's nearest point to the axis at height y (mirror: x 2)."""
    x, yy = poly[:, 0], poly[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(yy, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (y - yy) / (y2 - yy)
    cut = (t >= 0) & (t <= 1)
    return 2.0 * np.min(np.where(cut, x + t * (x2 - x), np.inf))


def _bisect(f, lo, hi, n=80):
    flo = f(lo)
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        if (f(mid) >= 0) == (flo >= 0):
            lo, flo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _seg_dist(p, a, b):
    ab = b - a
    t = np.clip(np.einsum("...k,...k", p - a, ab) / np.einsum("...k,...k", ab, ab), 0, 1)
    return np.linalg.norm(p - a - t[..., None] * ab, axis=-1)


def _cross(o, a, b):
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def _inside(p, poly):
    """Points p (K, 2) strictly inside convex ccw-or-cw polygons poly (K, n, 2)."""
    s = np.stack([_cross(poly[:, i], poly[:, (i + 1) % poly.shape[1]], p)
                  for i in range(poly.shape[1])], axis=-1)
    return np.all(s > 0, axis=-1) | np.all(s < 0, axis=-1)


def _polygon_gap(A, B):
    """Distance between polygons A (K, n, 2) and B (m, 2); 0 where they meet or overlap."""
    n, m = A.shape[1], B.shape[0]
    best = np.full(A.shape[0], np.inf)
    meet = np.zeros(A.shape[0], bool)
    for i in range(n):
        a0, a1 = A[:, i], A[:, (i + 1) % n]
        for j in range(m):
            b0, b1 = np.broadcast_to(B[j], a0.shape), np.broadcast_to(B[(j + 1) % m], a0.shape)
            best = np.minimum.reduce([best, _seg_dist(a0, b0, b1), _seg_dist(a1, b0, b1),
                                      _seg_dist(b0, a0, a1), _seg_dist(b1, a0, a1)])
            meet |= (_cross(a0, a1, b0) * _cross(a0, a1, b1) < 0) & \
                    (_cross(b0, b1, a0) * _cross(b0, b1, a1) < 0)
    meet |= _inside(np.broadcast_to(B[0], A[:, 0].shape), A)
    meet |= np.any(np.stack([_inside(A[:, i], np.broadcast_to(B, A.shape[:1] + B.shape))
                             for i in range(n)]), axis=0)
    return np.where(meet, 0.0, best)


def reference(cfg, d, seedling):
    """Release chi (deg), depth (mm) and the smallest jaw-pot gap (mm, 0 if they meet)."""
    design, case = cfg.design, cfg.case
    law = design.law()
    strip = _strip(d)
    hinge = np.asarray(d.jaws.hinge)
    sign = d.timing.sense
    # rest: where the closed jaws' inner boundaries are the pot's bottom diameter apart
    rest = _bisect(lambda y: _width_at(strip, y) - seedling.bottom_diameter, 2.0, d.jaws.length - 1)
    need = seedling.top_diameter + d.spec.pot_clearance

    def delta(tau):                       # the jaws as the cam and the drive pose them
        g = law.beta(np.atleast_1d(sign * tau))
        return d.drive.jaw_angle(d.cam.follower(g)[0])[0]

    def opening(tau):
        return 2.0 * _min_x_below(_turn(strip, delta(tau), hinge), rest) - need
    t0, t1 = d.timing.after[0], d.timing.after[1]
    grid = np.linspace(t0, t1, 4001)
    vals = opening(grid)
    k = int(np.argmax(vals >= 0))
    t_rel = _bisect(lambda t: opening(t)[0], grid[k - 1], grid[k]) if k > 0 else grid[0]
    batch = DesignBatch.of(design)

    def posed(tau):
        chi = sign * np.atleast_1d(tau)
        pose = planter_pose(batch, case.planting_point, chi)
        axis = beak_axis_angle(batch, case.beak, pose.arm_angle)[0]       # arm -> tip
        up = np.stack([-np.cos(axis), -np.sin(axis)], axis=-1)            # tip -> arm
        left = np.stack([up[:, 1], -up[:, 0]], axis=-1)                   # up turned -90 deg
        tip = soil_frame(pose.tip[0], pose.Phi[0], case.S0, case.travel_direction)
        jaw = _turn(strip, delta(tau), hinge)                             # (K, n, 2) beak frame
        out = []
        for mirror in (1.0, -1.0):
            q = jaw * np.array([mirror, 1.0])
            out.append(tip[:, None] + q[..., :1] * left[:, None] + q[..., 1:] * up[:, None])
        return out, pose
    (_, _), pose = posed(np.array([t_rel]))
    tip = pose.tip[0, 0]
    landing = soil_frame(tip, pose.Phi[0, 0], case.S0, case.travel_direction)
    pot = pot_outline(seedling, landing)
    taus = np.arange(t_rel, t_rel + math.radians(200.0), math.radians(DENSE))
    (L, R), _ = posed(taus)
    lowest = np.minimum(L[..., 1].min(-1), R[..., 1].min(-1))
    above = np.nonzero(lowest >= case.soil_y)[0]
    end = above[0] + 1 if above.size else taus.size
    gap = np.minimum(_polygon_gap(L[:end], pot), _polygon_gap(R[:end], pot))
    return math.degrees(sign * t_rel), case.soil_y - tip[1], float(gap.min()), rest


@pytest.fixture(scope="module")
def seed_cfg():
    return planter_config(load_toml(EXAMPLES / "planter.toml"))


def _duckbill(cfg, timing=("target 1", "target 1 + 40", "soil exit", "target 3 - 15")):
    from linkage.duckbill import design_duckbill
    from linkage.duckbill_config import DuckbillSpec
    return design_duckbill(DuckbillSpec(timing=timing), cfg.design, cfg.case, seedling=cfg.seedling)


def _compare(cfg, d):
    p = planting_process(cfg.design, cfg.case, d, cfg.seedling)
    chi, depth, gap, rest = reference(cfg, d, cfg.seedling)
    assert p.pot_rest_height == pytest.approx(rest, abs=1e-6)
    assert p.release_chi == pytest.approx(chi, abs=CHI_TOL)
    assert p.depth == pytest.approx(depth, abs=MM_TOL)
    if gap > 0:
        assert p.released_pot_clearance == pytest.approx(gap, abs=MM_TOL)
    else:                                   # they meet: the model says by how much, < 0
        assert p.released_pot_clearance <= MM_TOL
    return p, gap


@pytest.mark.parametrize("sense", ["cw", "ccw"])
def test_seed_design_against_the_independent_sweep(seed_cfg, sense):
    cfg = replace(seed_cfg, case=replace(seed_cfg.case, carrier_sense=sense))
    p, gap = _compare(cfg, _duckbill(cfg))
    # the seed design, default timing: the pot leaves near the bottom for cw (98.64 mm) but
    # the tilted beak's face reaches the upright pot; for ccw it leaves 36.41 mm deep
    assert p.depth == pytest.approx(98.64 if sense == "cw" else 36.41, abs=0.01)
    assert gap == 0.0 and p.released_pot_clearance < -1.0


def test_a_clearing_timing_against_the_independent_sweep(seed_cfg):
    """A case where the jaws stay clear (positive figures to compare): a wider pot clearance
    lets a straight narrow pot drop early, ccw."""
    cfg = replace(seed_cfg, case=replace(seed_cfg.case, carrier_sense="ccw"),
                  seedling=Seedling(top_diameter=20.0, bottom_diameter=20.0, height=30.0,
                                    plant_height=100.0))
    p, gap = _compare(cfg, _duckbill(cfg, ("target 1", "target 1 + 30", "soil exit",
                                           "target 3 - 15")))
    assert gap > 0.0


def _random_designs(cfg, n, rng):
    from linkage.planter_case import PlanterDesign
    from linkage.planter_config import check_ratio_positive
    d0 = cfg.design
    out = []
    while len(out) < n:
        phi = np.sort(np.array(d0.phi) + rng.uniform(-6, 6, 3))
        chi = np.sort(np.array(d0.chi) + rng.uniform(-6, 6, 3))
        d = PlanterDesign(L1=d0.L1 + rng.uniform(-6, 6), L2=d0.L2 + rng.uniform(-10, 10),
                          psi_a=d0.psi_a + rng.uniform(-4, 4), psi_b=d0.psi_b + rng.uniform(-4, 4),
                          phi=tuple(phi), chi=tuple(chi))
        try:
            check_ratio_positive(d.law(), "design", None)
            c = replace(cfg, design=d, case=replace(cfg.case, carrier_sense=rng.choice(["cw", "ccw"])))
            db = _duckbill(c, ("target 1", f"target 1 + {rng.uniform(15, 45):.1f}", "soil exit",
                               "target 3 - 15"))
        except ConfigError:
            continue
        out.append((c, db))
    return out


def test_twenty_random_designs_against_the_independent_sweep(seed_cfg):
    rng = np.random.default_rng(22)
    compared = 0
    for cfg, d in _random_designs(seed_cfg, 20, rng):
        _compare(cfg, d)                 # the assertions are there
        compared += 1
    assert compared == 20                # 20 valid designs were drawn, not fewer


@pytest.mark.parametrize("sense", ["cw", "ccw"])
def test_jaws_may_part_before_target_1_but_the_pot_is_held_down_to_it(seed_cfg, sense):
    """The CEO's condition on the relaxed open_start (docs/planter.md, the duckbill timing):
    the jaws may start to part before target 1, after the receiving point, but the release
    instant (the gap at the pot's bottom reaching its diameter + clearance, SPEC 1c) never
    comes before target 1 in time: a release before it fails planting.held_to_target_1."""
    from linkage.process import HELD_TOLERANCE_DEG, process_checks
    cfg = replace(seed_cfg, case=replace(seed_cfg.case, carrier_sense=sense))
    early = _duckbill(cfg, ("target 1 - 40", "target 1 - 5", "soil exit", "target 3 - 15"))
    assert early.timing.after[0] < 0.0                      # accepted: it parts before target 1
    p = planting_process(cfg.design, cfg.case, early, cfg.seedling)
    held = {c.id: c for c in process_checks(p, cfg.case)}["planting.held_to_target_1"]
    assert p.released and p.release_after < -HELD_TOLERANCE_DEG and not held.passed
    # the same opening started at target 1 holds the pot down to it
    p = planting_process(cfg.design, cfg.case, _duckbill(cfg), cfg.seedling)
    held = {c.id: c for c in process_checks(p, cfg.case)}["planting.held_to_target_1"]
    assert p.release_after >= 0.0 and held.passed
