"""The synthesis plans the planting process: a sampled release surrogate (SPEC §1c).

For every design of a GA population, on a handful of poses, it estimates what the
exact process model judges after the run: where the pot leaves the beak (the
planting depth), how far above the path's lowest point that is, and how closely the
opening jaws pass the pot standing at its landing point while the beak rises out
past it.  Vectorised over the population and the samples: no per-design loop.

The surrogate's process (one timing family the duckbill design can realise):

* Release at the path's lowest point, found on the evaluation's own grid of idler
  angles (parabola through the three samples about the lowest one).
* The jaws open with the duckbill's rise law over ``rise`` of cam angle
  (gamma = beta(chi), SPEC §1b), the shortest rise whose cam keeps the pressure
  angle and the pitch curve's convex radius within the limits; the release is the
  instant the clear opening below the pot's rest height reaches its diameter plus
  clearance, a fixed fraction ``release_fraction`` of that rise.
* The pot then stands upright at the tip's landing point (soil frame); from the
  release until the tip has risen the pot's height plus ``TOP_MARGIN`` above it,
  ``SAMPLES`` poses per exit test both jaws' inner faces against it.
* Both carrier senses from the one soil-frame curve: the beak leaves by target 2
  (chi increasing after the release: geargen's sense so far) or by target 4 (the
  same poses in reverse, chi decreasing: seed 000's Table 1); the better is kept.

The signed clearance (negative where a jaw enters the pot) is a lower bound of the
polygon distance wherever the nearest features are a jaw vertex and a pot corner
region, and equal to it elsewhere; its error against the exact check is measured
by ``bench/release.py``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from geargen.transmission import TWO_PI
from linkage.cam_laws import CamProgram, motion_law
from linkage.duckbill import CamGeometry, DuckbillSpec, JawGeometry, closed_lever_angle, jaw_geometry
from linkage.planter import DesignBatch, PlanterCase, cos_sin, hinge_A0, planter_pose

#: Poses per exit, from the release until the tip is above the pot.
SAMPLES = 16
#: mm the tip rises above the standing pot's top before the jaws are past it.
TOP_MARGIN = 5.0
#: Exits: +1 leaves by target 2 (chi increasing), -1 by target 4 (chi decreasing).
SENSES = (1, -1)
EXIT_TARGET = {1: 2, -1: 4}
#: A designed opening: the fully open jaw angle over the release angle (rounded up to
#: 0.5 deg, within max_jaw_angle).  The pot then falls about the middle of the rise
#: (u = 0.59 with a cycloidal law), where the jaws open fastest, and they open on by
#: half as much again while the beak rises past it.
OPENING_OVER_RELEASE = 1.5
#: The lowest point and the window are found on every second sample of the grid.
LOW_STRIDE = 2


@dataclass(frozen=True)
class ReleaseRequirement:
    """What the planting process must achieve (mm)."""
    depth: float                      # the pot's bottom at least this deep at release
    bottom_tolerance: float = 5.0     # release at most this far above the path's lowest point
    margin: float = 1.0               # jaws at least this far from the released pot


@dataclass(frozen=True)
class Pot:
    """The pot in the plane of motion (mm)."""
    bottom: float
    top: float
    height: float


@dataclass(frozen=True)
class ReleasePlan:
    """Per-configuration constants of the surrogate (angles rad, lengths mm)."""
    requirement: ReleaseRequirement
    pot: Pot
    jaws: JawGeometry
    rest_height: float                # pot bottom above the tip in the closed beak
    release_angle: float              # jaw angle at which the pot falls
    jaw_open: float                   # jaw angle when fully open
    rise: float                       # cam angle of the opening rise
    release_fraction: float           # u of the rise at the release
    rise_law: str
    jaw_ratio: float


def rest_height(jaws: JawGeometry, bottom: float) -> float:
    """Height above the tip (mm) where the closed wedge's inner width is ``bottom``."""
    y0 = jaws.inner_face()[0, 1]
    return y0 + 0.5 * bottom / math.tan(jaws.half_angle)


def inner_edge(jaws: JawGeometry, rest: float) -> np.ndarray:
    """Left jaw's inner boundary below the pot's rest height, closed: tip, the face's
    lower end, the face at the rest height (3, 2), beak frame."""
    (x0, y0), (x1, y1) = jaws.inner_face()
    return np.array([[0.0, 0.0], [x0, y0], [x0 + (x1 - x0) * (rest - y0) / (y1 - y0), rest]])


def opening_below_rest(jaws: JawGeometry, rest: float, delta) -> np.ndarray:
    """Clear opening (mm) between the jaws below the rest height at jaw angles ``delta``."""
    x = jaws.open_left(inner_edge(jaws, rest), delta)[..., 0]
    return 2.0 * np.maximum(x.min(axis=-1), 0.0)


def shortest_rise(spec: DuckbillSpec, swing: float) -> float:
    """Shortest rise (rad of cam angle) of the follower's ``swing`` (rad) within the cam
    limits: pressure angle and convex pitch radius (both depend on the law's
    derivatives in gamma only, not on where the rise sits)."""
    pivot = (spec.pivot_distance * math.cos(math.radians(spec.pivot_angle)),
             spec.pivot_distance * math.sin(math.radians(spec.pivot_angle)))
    alpha_c = closed_lever_angle(pivot, spec.lever_length, spec.base_radius)
    limit = math.radians(spec.pressure_angle_limit)
    radius = spec.roller_radius + spec.curvature_margin

    def within(rise):
        prog = CamProgram(0.0, rise, rise, TWO_PI, swing, spec.rise_law,
                          spec.rise_law)
        cam = CamGeometry(program=prog, pivot=pivot, lever=spec.lever_length,
                          base_radius=spec.base_radius, roller_radius=spec.roller_radius,
                          alpha_closed=alpha_c)
        g = np.linspace(0.0, rise, 801)
        k = cam.pitch_curvature(g)
        return cam.pressure_angle(g).max() <= limit and not np.any(k > 1.0 / radius)
    lo, hi = math.radians(2.0), math.pi
    if not math.isfinite(alpha_c) or not within(hi):
        return hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if within(mid) else (mid, hi)
    return hi


def plan_release(spec: DuckbillSpec, case: PlanterCase, requirement: ReleaseRequirement,
                 pot: Pot | None = None) -> ReleasePlan:
    """The surrogate's constants for one configuration (scalar work, once per run)."""
    jaws = jaw_geometry(spec, case)
    pot = pot or Pot(spec.pot_diameter, spec.pot_diameter, spec.pot_height)
    rest = rest_height(jaws, pot.bottom)
    need = pot.bottom + spec.pot_clearance
    top = math.radians(max(spec.max_jaw_angle, 1.0))
    f = lambda d: float(opening_below_rest(jaws, rest, d)) - need     # noqa: E731
    release = brentq(f, 0.0, top, xtol=1e-12) if f(top) > 0 else float("nan")
    if spec.jaw_angle is not None:
        jaw_open = math.radians(spec.jaw_angle)
    elif math.isfinite(release):     # designed: OPENING_OVER_RELEASE x the release angle
        jaw_open = min(top, math.radians(math.ceil(math.degrees(OPENING_OVER_RELEASE * release)
                                                   * 2.0 - 1e-9) / 2.0))
    else:
        jaw_open = top
    jaw_open = max(jaw_open, release) if math.isfinite(release) else jaw_open
    rise = shortest_rise(spec, jaw_open / spec.jaw_ratio)
    s = lambda u: float(motion_law(spec.rise_law, u)[0]) - release / jaw_open    # noqa: E731
    u_rel = brentq(s, 0.0, 1.0, xtol=1e-12) if math.isfinite(release) else 1.0
    return ReleasePlan(requirement=requirement, pot=pot, jaws=jaws, rest_height=rest,
                       release_angle=release, jaw_open=jaw_open, rise=rise,
                       release_fraction=u_rel, rise_law=spec.rise_law, jaw_ratio=spec.jaw_ratio)


@dataclass(frozen=True)
class SampledRelease:
    """The surrogate's figures per design (N,) (mm, rad)."""
    chi: np.ndarray                   # release instant (idler angle)
    depth: np.ndarray                 # tip depth below the soil line at the release
    above_bottom: np.ndarray          # release height above the path's lowest point
    clearance: np.ndarray             # (N, 2) per exit, SENSES order
    sense: np.ndarray                 # the better exit, +1 or -1

    @property
    def best_clearance(self) -> np.ndarray:
        return np.max(self.clearance, axis=1)


def lowest_point(designs: DesignBatch, Phi: np.ndarray, arm: np.ndarray):
    """The lowest tip sample on every ``LOW_STRIDE``-th sample of the evaluation's grid
    (N, M) over a turn: its index in the grid, the idler angle of the lowest point
    (parabola through the three samples about it) and the strided grid's tip heights
    relative to A0 (N, M / LOW_STRIDE)."""
    N, M = Phi.shape
    m = M // LOW_STRIDE
    h = TWO_PI / m
    y = designs.L1[:, None] * np.sin((designs.psi_a[:, None] + Phi[:, ::LOW_STRIDE])
                                      .astype(np.float32))
    y += designs.L2[:, None] * np.sin(arm[:, ::LOW_STRIDE].astype(np.float32))
    k = np.argmin(y, axis=1)
    flat, base = y.ravel(), np.arange(N) * m
    y0, y1, y2 = flat.take(base + k - 1 + m * (k == 0)), flat.take(base + k), \
        flat.take(base + (k + 1) % m)
    curv = y0 - 2.0 * y1 + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(curv > 0, 0.5 * (y0 - y2) / np.where(curv > 0, curv, 1.0), 0.0)
    return k * LOW_STRIDE, (k + np.clip(t, -1.0, 1.0)) * h, y


def _window_steps(y: np.ndarray, k: np.ndarray, rise: float) -> tuple[np.ndarray, np.ndarray]:
    """Strided grid steps (N,) from the lowest sample ``k`` of ``y`` (N, m), increasing
    and decreasing chi, until the tip has risen ``rise`` (half a turn at most)."""
    N, m = y.shape
    ahead = (np.arange(m)[None, :] - k[:, None]) % m
    up = y >= (y.ravel().take(np.arange(N) * m + k) + rise)[:, None]
    forward = np.where(up, ahead, m // 2).min(axis=1)
    np.subtract(m, ahead, out=ahead)
    return forward, np.where(up & (ahead < m), ahead, m // 2).min(axis=1)


def sampled_release(plan: ReleasePlan, case: PlanterCase, designs: DesignBatch,
                    Phi: np.ndarray, arm: np.ndarray, law) -> SampledRelease:
    """The surrogate on ``designs``; ``Phi`` and ``arm`` (N, M) are the evaluation's grid
    over a turn (uniform from chi = 0), whose samples are the poses it tests, and ``law``
    the designs' transmission law (``PlanterMetrics.grid``)."""
    N, M = Phi.shape
    S = SAMPLES
    k, chi_r, y = lowest_point(designs, Phi, arm)
    kl = k // LOW_STRIDE
    A0 = hinge_A0(designs, case.planting_point)
    # the release: the one pose off the grid
    at = planter_pose(designs, case.planting_point, chi_r[:, None], law)
    tip_r, Phi_r, beta_r = at.tip[:, 0], at.Phi[:, 0], at.beta[:, 0]
    y_low = np.minimum(A0[:, 1] + y.ravel().take(np.arange(N) * y.shape[1] + kl), tip_r[:, 1])
    depth, above = case.soil_y - tip_r[:, 1], tip_r[:, 1] - y_low
    d = np.asarray(case.travel_direction, float)
    d = d / np.linalg.norm(d)
    lx, ly = tip_r[:, 0] + (case.S0 / TWO_PI) * Phi_r * d[0], tip_r[:, 1] + (case.S0 / TWO_PI) * Phi_r * d[1]
    # grid samples per exit, strided to span the window (the pot's height plus a margin)
    cols = []
    for s, n in zip(SENSES, _window_steps(y, kl, plan.pot.height + TOP_MARGIN)):
        stride = np.maximum(-(-(n * LOW_STRIDE) // S), 1)
        cols.append((k[:, None] + s * stride[:, None] * np.arange(1, S + 1)) % M)
    at_grid = (np.concatenate(cols, axis=1) + (np.arange(N) * M)[:, None]).ravel()
    # the release pose first, then each exit's samples: (N, 1 + 2 S)
    P = np.concatenate([Phi_r[:, None], Phi.ravel().take(at_grid).reshape(N, 2 * S)], axis=1)
    A = np.concatenate([at.arm_angle, arm.ravel().take(at_grid).reshape(N, 2 * S)], axis=1)
    # unwrap the samples' turn next to the release (the window spans the seam at chi = 0)
    P += TWO_PI * np.round((Phi_r[:, None] - P) / TWO_PI)
    cc, sc = cos_sin(designs.psi_a[:, None] + P)
    ca, sa = cos_sin(A)
    tx = A0[:, :1] + designs.L1[:, None] * cc + designs.L2[:, None] * ca
    ty = A0[:, 1:] + designs.L1[:, None] * sc + designs.L2[:, None] * sa
    shift = (case.S0 / TWO_PI) * P
    tx += shift * d[0] - lx[:, None]                   # soil frame, from the landing point
    ty += shift * d[1] - ly[:, None]
    # jaw angle: the rise law in cam angle from the release on (reversed: beta falls)
    beta = designs.psi_b[:, None] + P - A
    sense = np.repeat(np.array((0.0,) + SENSES, float), (1, S, S))[None, :]
    u = plan.release_fraction + sense * (beta - beta_r[:, None]) / plan.rise
    delta = plan.jaw_open * motion_law(plan.rise_law, u)[0]              # (N, 2 S)
    # the left jaw's tip and inner face opened about the hinge (beak frame)
    hx, hy = plan.jaws.hinge
    c, sn = cos_sin(delta)
    pts = []
    for x0, y0 in (inner_edge(plan.jaws, plan.rest_height)[0], plan.jaws.inner_face()[0],
                   plan.jaws.inner_face()[1]):
        pts.append((hx + c * (x0 - hx) - sn * (y0 - hy), hy + sn * (x0 - hx) + c * (y0 - hy)))
    # beak frame axes in the soil frame (a rotation: the same as the machine frame's)
    turn = math.radians(case.beak.attitude) - designs.psi_b[:, None]    # axis - arm angle
    ct, st = np.cos(turn), np.sin(turn)
    ax, ay = ca * ct - sa * st, sa * ct + ca * st                        # arm -> tip
    exx, exy, eyx, eyy = -ay, ax, -ax, -ay
    pot = plan.pot
    corners = ((-0.5 * pot.bottom, 0.0), (0.5 * pot.bottom, 0.0), (0.5 * pot.top, pot.height),
               (-0.5 * pot.top, pot.height))
    (fx0, fy0), (fx1, fy1) = pts[1], pts[2]
    dx, dy = fx1 - fx0, fy1 - fy0
    ll = dx * dx + dy * dy
    norm = 1.0 / np.sqrt(ll)
    best = np.full(delta.shape, np.inf)
    for cx, cy in corners:                              # pot corners vs the inner faces
        wx, wy = cx - tx, cy - ty
        qx, qy = wx * exx + wy * exy, wx * eyx + wy * eyy                # beak frame
        for mirror in (1.0, -1.0):                      # left jaw; the right one mirrored
            vx, vy = mirror * qx - fx0, qy - fy0
            t = (vx * dx + vy * dy) / ll
            signed = (dx * vy - dy * vx) * norm
            best = np.minimum(best, np.where((t >= 0) & (t <= 1), signed, np.inf))
    px, py = pts[0]                                     # jaw tips vs the pot
    for mirror in (1.0, -1.0):
        vx = tx + mirror * px * exx + py * eyx
        vy = ty + mirror * px * exy + py * eyy
        best = np.minimum(best, _outside_pot(vx, vy, pot))
    clearance = np.stack([best[:, :S + 1].min(axis=1),
                          np.minimum(best[:, 0], best[:, S + 1:].min(axis=1))], axis=1)
    better = np.where(clearance[:, 0] >= clearance[:, 1], SENSES[0], SENSES[1])
    return SampledRelease(chi=chi_r, depth=depth, above_bottom=above, clearance=clearance,
                          sense=better)


def _outside_pot(x, y, pot: Pot) -> np.ndarray:
    """Largest signed distance of points (pot frame: bottom centre at 0) beyond the pot's
    edges' lines: negative inside, a lower bound of the distance outside."""
    rb, rt, H = 0.5 * pot.bottom, 0.5 * pot.top, pot.height
    side = math.hypot(H, rt - rb)
    nx, ny = H / side, -(rt - rb) / side              # right side's outward normal
    right = (x - rb) * nx + y * ny
    left = (-x - rb) * nx + y * ny
    return np.maximum(np.maximum(-y, y - H), np.maximum(right, left))


def default_requirement(case: PlanterCase) -> ReleaseRequirement:
    """Until the config says otherwise: the pot released as deep as the planting point
    (target 1) lies below the soil line (seed 000: 80 mm), within 5 mm of the path's
    lowest point, the jaws 1 mm clear of it."""
    return ReleaseRequirement(depth=case.soil_y - case.planting_point[1])
