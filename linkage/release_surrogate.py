"""The synthesis plans the planting process: a sampled release surrogate (SPEC §1c).

For every design of a GA population, on a handful of poses, it estimates what the
exact process model (:mod:`linkage.process`) judges after the run: where the pot
leaves the beak (the planting depth), how far above the path's lowest point that is,
and how closely the opening jaws pass the pot standing at its landing point while the
beak rises out past it.  Vectorised over the population and the samples: no loop over
designs.

The process it plans (a timing the duckbill can realise, written into the chosen
design's ``[planter.duckbill]`` by :func:`planned_timing`):

* The jaws open with the duckbill's rise law over ``rise`` of cam angle
  (gamma = beta(chi), SPEC §1b): the shortest rise whose cam keeps the pressure angle
  and the pitch curve's convex radius within the limits, in either turning sense.  The
  pot falls when the clear opening below its rest height reaches its top diameter plus
  the clearance (:func:`linkage.process.release_opening`): a fixed fraction
  ``release_fraction`` of the rise.
* The release is at the path's lowest point (found on the evaluation's own grid of
  idler angles, a parabola through the three samples about the lowest) where that comes
  at or after target 1 in time, else at target 1: the pot is held down to the planting
  point (SPEC §1b) and leaves as near the bottom as that allows (§1c).  The opening
  starts where the cam needs it to, before target 1 if need be: the pot is held until
  the opening reaches it.
* The pot then stands upright at the tip's landing point (soil frame); from the
  release until the tip has risen the pot's height plus ``TOP_MARGIN`` above it,
  ``SAMPLES`` poses of the grid test both jaws' inner faces against it.
* Both carrier senses from the one soil-frame curve (:mod:`linkage.process`): "ccw"
  (time runs with chi: the beak leaves by target ``in_soil[1]``) and "cw" (the same
  poses in reverse, chi falling: it leaves by ``in_soil[0]``, seed 000's Table 1);
  per design the one that violates least is kept.

The signed clearance (negative where a jaw reaches into the pot) is a lower bound of
the polygon distance where the nearest features are a jaw's tip and a pot corner
region, and equal to it elsewhere; its error against the exact check is measured by
``bench/release.py``.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from geargen.transmission import TWO_PI, TransmissionLaw
from linkage.cam_laws import CamProgram, motion_law
from linkage.duckbill_cam import CamGeometry, follower_pivot
from linkage.duckbill_config import DuckbillSpec
from linkage.duckbill_jaws import JawGeometry, jaw_geometry
from linkage.planter import DesignBatch, cos_sin, hinge_A0, planter_pose
from linkage.planter_case import PlanterCase, PlanterDesign, ReleaseRequirement, SENSES, sense_sign
from linkage.process import face_sheet, pot_rest_height, release_opening
from linkage.seedling_config import Seedling

#: Poses per exit, from the release until the tip is above the pot.
SAMPLES = 16
#: mm the tip rises above the standing pot's top before the jaws are past it.
TOP_MARGIN = 5.0
#: The surrogate's two columns per design: the carrier senses (linkage.planter_case.SENSES,
#: linkage.process) by the sign of time against chi, +1 ("ccw") first; where both are
#: equally good the first is kept (an argmin).
SENSE_COLUMNS = tuple(sorted(SENSES, key=sense_sign, reverse=True))
SIGNS = tuple(sense_sign(s) for s in SENSE_COLUMNS)
#: A designed opening: the fully open jaw angle over the release angle (rounded up to
#: 0.5 deg, within max_jaw_angle).  The pot then falls about the middle of the rise
#: (u = 0.59 with a cycloidal law), where the jaws open fastest, and they open on by
#: half as much again while the beak rises past it.
OPENING_OVER_RELEASE = 1.5
#: The planned rise over the shortest the cam limits allow (their exact check samples the
#: cam turn differently: a pressure angle at the limit must not read as over it).
RISE_MARGIN = 1.01
#: rad of idler turn: a release at target 1 is planned this little before it, where the
#: rising tip is microns deeper, so that the planting point's own depth is not missed by
#: rounding (a depth requirement is often exactly the planting point's).
TARGET_1_LEAD = 1e-4
#: Samples of the rise law's table (the surrogate interpolates it).
LAW_SAMPLES = 2049
#: The lowest point and the window are found on every second sample of the grid.
LOW_STRIDE = 2
#: The drive's transmission angles on DRIVE_SAMPLES poses of its stroke (the exact check:
#: 401): on 2000 random beaks within 2e-6 deg of the exact drive's smallest angle (they run
#: monotonic over the stroke, so its ends decide).
DRIVE_SAMPLES = 9


@dataclass(frozen=True)
class ReleasePlan:
    """Per-configuration constants of the surrogate (angles rad, lengths mm)."""
    depth: float | None               # required planting depth (None: no limit)
    bottom_tolerance: float
    margin: float                     # the jaws' clearance from the released pot
    pot: Seedling
    jaws: JawGeometry
    rest_height: float                # pot bottom above the tip in the closed beak
    release_angle: float              # jaw angle at which the pot falls
    jaw_open: float                   # jaw angle when fully open
    rise: float                       # cam angle of the opening rise
    release_fraction: float           # u of the rise at the release
    rise_law: str
    spec: DuckbillSpec                # the duckbill as configured

    @property
    def to_release(self) -> float:
        """Cam angle from the opening's start to the release (rad)."""
        return self.release_fraction * self.rise


def _cam_within_limits(spec: DuckbillSpec, swing: float, rise: float, sign: int) -> bool:
    """Whether an opening of ``swing`` over ``rise`` of cam angle keeps the cam within its
    limits; ``sign`` -1: the cam turns backwards, so the opening is a geometric return."""
    pivot, alpha_c = follower_pivot(spec)
    if not math.isfinite(alpha_c):
        return False
    if sign > 0:
        prog, lo = CamProgram(0.0, rise, rise, TWO_PI, swing, spec.rise_law, spec.rise_law), 0.0
    else:
        prog, lo = CamProgram(0.0, math.pi, TWO_PI - rise, TWO_PI, swing, spec.rise_law,
                              spec.rise_law), TWO_PI - rise
    cam = CamGeometry(program=prog, pivot=pivot, lever=spec.lever_length,
                      base_radius=spec.base_radius, roller_radius=spec.roller_radius,
                      alpha_closed=alpha_c)
    g = np.linspace(lo, lo + rise, 801)[1:-1]
    return bool(cam.pressure_angle(g).max() <= math.radians(spec.pressure_angle_limit) and
                not np.any(cam.pitch_curvature(g) * (spec.roller_radius + spec.curvature_margin)
                           > 1.0))


def shortest_rise(spec: DuckbillSpec, swing: float) -> float:
    """Shortest opening (rad of cam angle) of the follower's ``swing`` (rad) within the cam
    limits, in both turning senses: pressure angle and convex pitch radius depend on
    the law's derivatives in gamma only, not on where the opening sits."""
    lo, hi = math.radians(2.0), math.pi
    if not all(_cam_within_limits(spec, swing, hi, s) for s in SIGNS):
        return hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if all(_cam_within_limits(spec, swing, mid, s) for s in SIGNS) \
            else (mid, hi)
    return hi


def plan_release(spec: DuckbillSpec, case: PlanterCase, seedling: Seedling) -> ReleasePlan:
    """The surrogate's constants for one configuration (scalar work, once per run)."""
    req = case.release if case.release is not None else ReleaseRequirement()
    jaws = jaw_geometry(spec, case)
    rest = pot_rest_height(jaws, seedling)
    need = seedling.top_diameter + spec.pot_clearance
    top = math.radians(max(spec.max_jaw_angle, 1.0))
    f = lambda d: float(release_opening(jaws, rest, np.array([d]), spec.jaw_slit)[0]) - need  # noqa: E731
    release = brentq(f, 0.0, top, xtol=1e-12) if f(top) > 0 else float("nan")
    if spec.jaw_angle is not None:
        jaw_open = math.radians(spec.jaw_angle)
    elif math.isfinite(release):
        jaw_open = min(top, math.radians(math.ceil(math.degrees(OPENING_OVER_RELEASE * release)
                                                   * 2.0 - 1e-9) / 2.0))
    else:
        jaw_open = top
    jaw_open = max(jaw_open, release) if math.isfinite(release) else jaw_open
    rise = RISE_MARGIN * shortest_rise(spec, jaw_open / spec.jaw_ratio)
    s = lambda u: float(motion_law(spec.rise_law, u)[0]) - release / jaw_open    # noqa: E731
    u_rel = brentq(s, 0.0, 1.0, xtol=1e-12) if math.isfinite(release) else 1.0
    return ReleasePlan(depth=req.required_depth(case), bottom_tolerance=req.bottom_tolerance,
                       margin=req.clearance, pot=seedling, jaws=jaws, rest_height=rest,
                       release_angle=release, jaw_open=jaw_open, rise=rise,
                       release_fraction=u_rel, rise_law=spec.rise_law, spec=spec)


@dataclass(frozen=True)
class SampledRelease:
    """The surrogate's figures per design and sense, (N, 2) in SENSE_COLUMNS order (mm, rad)."""
    chi: np.ndarray                   # release instant (idler angle)
    depth: np.ndarray                 # tip depth below the soil line at the release
    above_bottom: np.ndarray          # release height above the path's lowest point
    clearance: np.ndarray             # jaws to the released pot (negative: reaching in)
    best: np.ndarray                  # (N,) index of the sense that violates least
    transmission: np.ndarray          # (N,) deg, the drive's smallest transmission angle

    def kept(self, figure: np.ndarray) -> np.ndarray:
        """(N,) of one of its (N, 2) figures (``depth``, ``above_bottom``, ``clearance``)
        for each design's kept sense."""
        return np.take_along_axis(figure, self.best[:, None], axis=1)[:, 0]

    @property
    def sense(self) -> list[str]:
        return [SENSE_COLUMNS[k] for k in self.best]


def violations(plan: ReleasePlan, depth: np.ndarray, above: np.ndarray, clearance: np.ndarray
               ) -> np.ndarray:
    """Sum of the release requirements' violations (mm), elementwise."""
    v = np.maximum(above - plan.bottom_tolerance, 0.0) + np.maximum(plan.margin - clearance, 0.0)
    return v if plan.depth is None else v + np.maximum(plan.depth - depth, 0.0)


def lowest_point(designs: DesignBatch, Phi: np.ndarray, arm: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lowest tip on every ``LOW_STRIDE``-th sample of the evaluation's grid (N, M)
    over a turn: the idler angle of the lowest point (parabola through the three
    samples about it), its height and the strided grid's tip heights, relative to A0."""
    N, M = Phi.shape
    m = M // LOW_STRIDE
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
        low = np.where(curv > 0, y1 - 0.125 * (y0 - y2) ** 2 / np.where(curv > 0, curv, 1.0), y1)
    return (k + np.clip(t, -1.0, 1.0)) * (TWO_PI / m), low, y


def sampled_release(plan: ReleasePlan, case: PlanterCase, designs: DesignBatch,
                    Phi: np.ndarray, arm: np.ndarray, law: TransmissionLaw) -> SampledRelease:
    """The surrogate on ``designs``; ``Phi`` and ``arm`` (N, M) are the evaluation's grid
    over a turn (uniform from chi = 0), whose samples are the poses it tests, and ``law``
    the designs' transmission law (``PlanterMetrics.grid``)."""
    N, M = Phi.shape
    S = SAMPLES
    chi_b, y_b, y = lowest_point(designs, Phi, arm)
    chi_b = np.where(chi_b > math.pi, chi_b - TWO_PI, chi_b)           # in (-pi, pi]
    # the release: the lowest point where it comes at or after target 1 in time (the pot
    # is held down to the planting point, SPEC 1b), else target 1
    chi_r = np.stack([np.where(sign * chi_b >= 0.0, chi_b, -sign * TARGET_1_LEAD)
                      for sign in SIGNS], axis=1)
    at = planter_pose(designs, case.planting_point, chi_r, law)       # the two releases
    A0 = hinge_A0(designs, case.planting_point)
    y_low = np.minimum(A0[:, 1:] + y_b[:, None], at.tip[..., 1].min(axis=1, keepdims=True))
    depth, above = case.soil_y - at.tip[..., 1], at.tip[..., 1] - y_low
    d = np.asarray(case.travel_direction, float)
    d = d / np.linalg.norm(d)
    travel = case.S0 / TWO_PI
    land_x, land_y = at.tip[..., 0] + travel * at.Phi * d[0], at.tip[..., 1] + travel * at.Phi * d[1]
    # grid samples per exit, strided to span the window (the pot's height plus a margin)
    m = y.shape[1]
    cols = []
    for e, sign in enumerate(SIGNS):
        kr = np.round(chi_r[:, e] / (TWO_PI / m)).astype(np.intp) % m
        level = (at.tip[:, e, 1] - A0[:, 1]) + plan.pot.height + TOP_MARGIN
        ahead = (sign * (np.arange(m)[None, :] - kr[:, None])) % m
        n = np.where(y >= level[:, None], ahead, m // 2).min(axis=1)
        stride = np.maximum(-(-(n * LOW_STRIDE) // S), 1)
        cols.append((kr[:, None] * LOW_STRIDE + sign * stride[:, None] * np.arange(1, S + 1)) % M)
    at_grid = (np.concatenate(cols, axis=1) + (np.arange(N) * M)[:, None]).ravel()
    # per design: release (ccw), release (cw), then each exit's samples: (N, 2 + 2 S)
    P = np.concatenate([at.Phi, Phi.ravel().take(at_grid).reshape(N, 2 * S)], axis=1)
    A = np.concatenate([at.arm_angle, arm.ravel().take(at_grid).reshape(N, 2 * S)], axis=1)
    exit_of = np.repeat([0, 1, 0, 1], (1, 1, S, S))                   # the exit of each column
    # unwrap the samples' turn next to their release (a window may span the seam at chi 0)
    P += TWO_PI * np.round((at.Phi[:, exit_of] - P) / TWO_PI)
    cc, sc = cos_sin(designs.psi_a[:, None] + P)
    ca, sa = cos_sin(A)
    tx = A0[:, :1] + designs.L1[:, None] * cc + designs.L2[:, None] * ca + travel * P * d[0]
    ty = A0[:, 1:] + designs.L1[:, None] * sc + designs.L2[:, None] * sa + travel * P * d[1]
    tx -= land_x[:, exit_of]                           # soil frame, from the landing point
    ty -= land_y[:, exit_of]
    # jaw angle: the rise law in cam angle from the release on, in time (cw: beta falls)
    beta = designs.psi_b[:, None] + P - A
    sign = np.array(SIGNS, float)[exit_of][None, :]
    u = plan.release_fraction + sign * (beta - at.beta[:, exit_of]) / plan.rise
    delta = plan.jaw_open * np.interp(u, *_law_table(plan.rise_law))
    best = _signed_clearance(plan, case, designs, tx, ty, ca, sa, delta)
    clearance = np.stack([np.minimum(best[:, 0], best[:, 2:2 + S].min(axis=1)),
                          np.minimum(best[:, 1], best[:, 2 + S:].min(axis=1))], axis=1)
    v = violations(plan, depth, above, clearance)
    kept = np.where(v[:, 1] < v[:, 0], 1, np.where((v[:, 1] == v[:, 0]) &
                                                   (clearance[:, 1] > clearance[:, 0]), 1, 0))
    return SampledRelease(chi=chi_r, depth=depth, above_bottom=above, clearance=clearance,
                          best=kept, transmission=drive_transmission(plan, case, designs))


def drive_transmission(plan: ReleasePlan, case: PlanterCase, designs: DesignBatch) -> np.ndarray:
    """(N,) smallest transmission angle (deg) of each design's duckbill drive over its
    stroke to the planned opening, 0 where the drive cannot be built: the exact drive
    (:func:`linkage.duckbill_drive.design_drives`, the one the exact check designs, the
    same in both senses, sampled coarser: DRIVE_SAMPLES) of every design at once.  The
    beak's direction in the arm decides whether the push rod from the follower can drive
    the yoke along the beak's axis."""
    from linkage.duckbill_drive import design_drives, drive_report
    spec = plan.spec
    pivot, alpha_c = follower_pivot(spec)
    tip = np.stack([designs.L2, np.zeros_like(designs.L2)], axis=1)
    rot = math.radians(case.beak.attitude) - designs.psi_b + 0.5 * math.pi   # batch: rad
    drives, fault = design_drives(spec.drive, jaw_ratio=spec.jaw_ratio, pivot=pivot,
                                  alpha_closed=alpha_c, tip=tip, beak_rot=rot,
                                  hinge=plan.jaws.hinge, jaw_open=plan.jaw_open)
    worst = np.min(np.stack(list(drive_report(drives, DRIVE_SAMPLES).values())), axis=0)
    return np.where((fault == 0) & np.isfinite(worst), worst, 0.0)


@functools.lru_cache(maxsize=8)
def _law_table(name: str) -> tuple[np.ndarray, np.ndarray]:
    """The rise law's displacement on LAW_SAMPLES points of [0, 1]: linear interpolation is
    within 3e-7 of the lift (the law's curvature is at most 2 pi at this step)."""
    u = np.linspace(0.0, 1.0, LAW_SAMPLES)
    return u, motion_law(name, u)[0]


def _signed_clearance(plan, case, designs, tx, ty, ca, sa, delta) -> np.ndarray:
    """Signed clearance of both jaws from the pot, per pose: (N, K) arrays of the tip
    (soil frame, from the landing point), the arm's direction and the jaw angle.

    Each jaw's inner face is a line in the soil frame: the pot's (fixed) corners' signed
    distances from it are two products each; a jaw's tip against the pot, the largest
    of its distances beyond the pot's four edges' lines (single precision: millimetres
    to 1e-4)."""
    f32 = np.float32
    hx, hy = plan.jaws.hinge
    c, sn = cos_sin(delta)
    c, sn = c.astype(f32), sn.astype(f32)
    sheet = face_sheet(plan.jaws, plan.spec.jaw_slit)    # tip, rear outer, rear inner, inner tip
    (x0, y0), (x1, y1) = sheet[3], sheet[2]               # the inner face, tip end first
    length = math.hypot(x1 - x0, y1 - y0)

    def opened(px, py):                               # the left jaw's point about the hinge
        return hx + c * f32(px - hx) - sn * f32(py - hy), hy + sn * f32(px - hx) + c * f32(py - hy)
    tipx, tipy = opened(*sheet[0])
    fx, fy = opened(x0, y0)
    ux, uy = (c * f32((x1 - x0) / length) - sn * f32((y1 - y0) / length),
              sn * f32((x1 - x0) / length) + c * f32((y1 - y0) / length))   # along the face
    # beak frame axes (x across, y up the axis) in the soil frame: a rotation of the arm's
    turn = math.radians(case.beak.attitude) - designs.psi_b[:, None]   # axis - arm angle
    ct, st = np.cos(turn), np.sin(turn)
    ax, ay = (ca * ct - sa * st).astype(f32), (sa * ct + ca * st).astype(f32)  # arm -> tip
    tx, ty = tx.astype(f32), ty.astype(f32)
    pot = plan.pot
    rb, rt, H = 0.5 * pot.bottom_diameter, 0.5 * pot.top_diameter, pot.height
    corners = ((-rb, 0.0), (rb, 0.0), (rt, H), (-rt, H))
    side = math.hypot(H, rt - rb)
    nx, ny = H / side, -(rt - rb) / side                # the pot's right side's outward normal
    best = np.full(delta.shape, np.inf, f32)
    for mirror in (1.0, -1.0):                          # left jaw; the right one mirrored
        # beak frame -> soil frame: x along ex = (-ay, ax) (mirrored), y along ey = -a
        def soil(px, py):
            mx = px if mirror > 0 else -px
            return tx - mx * ay - py * ax, ty + mx * ax - py * ay
        Fx, Fy = soil(fx, fy)
        Ux, Uy = soil(ux, uy)
        Ux -= tx
        Uy -= ty
        Nx, Ny = (-Uy, Ux) if mirror > 0 else (Uy, -Ux)  # towards the beak's axis
        along0 = Fx * Ux + Fy * Uy
        across0 = Fx * Nx + Fy * Ny
        for cx, cy in corners:                          # pot corners vs the inner face
            t = Ux * f32(cx) + Uy * f32(cy) - along0
            d = Nx * f32(cx) + Ny * f32(cy) - across0
            np.minimum(best, np.where((t >= 0) & (t <= length), d, np.inf), out=best)
        vx, vy = soil(tipx, tipy)                       # the jaw's tip vs the pot's edges
        out = np.maximum(-vy, vy - f32(H))
        np.maximum(out, (vx - f32(rb)) * f32(nx) + vy * f32(ny), out=out)
        np.maximum(out, (-vx - f32(rb)) * f32(nx) + vy * f32(ny), out=out)
        np.minimum(best, out, out=best)
    return best.astype(float)


def drive_to_release(plan: ReleasePlan, design: PlanterDesign, case: PlanterCase) -> float:
    """Cam angle (rad) from the opening's start to the release through ``design``'s own
    drive (linkage.duckbill_drive: the jaw angle is not quite proportional to the follower's
    swing, 1.083-1.090 on the seed case), where the GA's surrogate takes the constant
    ratio (:attr:`ReleasePlan.to_release`).  The exact check plans with this, so that
    the pot leaves where the surrogate placed the release."""
    from linkage.duckbill import duckbill_drive
    spec = plan.spec
    pivot, alpha_c = follower_pivot(spec)
    drive = duckbill_drive(spec, design, case, plan.jaws, pivot, alpha_c, plan.jaw_open)
    if not math.isfinite(plan.release_angle):
        return plan.to_release
    swing = drive.swing_open
    g = lambda x: float(drive.jaw_of_swing(np.array([x]))[0][0]) - plan.release_angle  # noqa: E731
    if not g(0.0) < 0.0 < g(swing):
        return plan.to_release
    ratio = brentq(g, 0.0, swing, xtol=1e-13) / swing
    u = brentq(lambda v: float(motion_law(plan.rise_law, v)[0]) - ratio, 0.0, 1.0, xtol=1e-12)
    return u * plan.rise


def planned_timing(plan: ReleasePlan, design: PlanterDesign, sense: str, chi_release: float,
                   to_release: float | None = None) -> tuple[float, float]:
    """open_start and fully_open (deg of idler turn after target 1 in time, the duckbill's
    numeric timing) of the planned opening that releases at ``chi_release`` (rad);
    ``to_release``: cam angle from its start to the release (default the plan's)."""
    to_release = plan.to_release if to_release is None else to_release
    law = design.law()
    sign = sense_sign(sense)
    beta_r = float(law.beta(np.array([chi_release]))[0])

    def at_cam(gamma):                                 # time after target 1 where beta = gamma
        f = lambda t: float(law.beta(np.array([sign * t]))[0]) - gamma     # noqa: E731
        t_r = sign * chi_release
        lo, hi = t_r - math.pi, t_r + math.pi
        return math.degrees(brentq(lambda t: sign * f(t), lo, hi, xtol=1e-12))
    start = beta_r - sign * to_release
    return at_cam(start), at_cam(start + sign * plan.rise)
