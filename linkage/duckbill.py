"""The duckbill that opens: timing, plate cam, oscillating roller follower, jaws (SPEC §1b).

:func:`design_duckbill` designs the whole duckbill for one planter design from its spec
(``[planter.duckbill]``, :mod:`linkage.duckbill_config`): the jaws
(:mod:`linkage.duckbill_jaws`), the four events in idler angle
(:mod:`linkage.duckbill_events`), the cam and its follower (:mod:`linkage.duckbill_cam`),
the drive from the follower to the jaws (:mod:`linkage.duckbill_drive`), and every check
(:class:`DuckbillDesign`).  The search of the timing for the release is
:mod:`linkage.duckbill_timing`.

Frames and conventions
----------------------
*Plate frame* (the beak fixing plate = the planting arm's frame, parts' ``arm``
frame): origin at the planet centre O (the planet shaft, which the cam is
coaxial with), x along the arm towards the beak tip.  The cam is fixed to the
housing; relative to the plate it turns by ``gamma = beta(chi)`` counter-clockwise
(SPEC §1b: the plate turns by theta = psi_b - psi_a - beta relative to the
housing, so the housing - and the cam - turn by +beta relative to the plate).
``gamma`` is the *cam angle*: 0 at target 1, one full turn per cycle.

*Cam frame*: fixed to the cam (and the housing), equal to the plate frame at
gamma = 0; a plate-frame point p at cam angle gamma is ``R(-gamma) p`` in it.

Follower (:mod:`linkage.duckbill_cam`): a lever pivoted at P on the plate, its roller on
the cam; ``alpha = alpha_c - s(gamma)``.  The jaws (:mod:`linkage.duckbill_jaws`, in the
*beak frame*) turn by ``delta(alpha)``: the push rod, yoke and links of
:mod:`linkage.duckbill_drive` (``DuckbillDesign.drive.jaw_angle``), whose ratio at
mid-stroke is ``jaw_ratio``.

All angles radians inside; the config and reports use degrees.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geargen.errors import ConfigError
from geargen.verdict import Verdict
from linkage.cam_laws import TWO_PI
from linkage.duckbill_cam import CamGeometry, cam_program, follower_pivot
from linkage.duckbill_config import DuckbillSpec
from linkage.duckbill_drive import DuckbillDrive, design_drive, drive_report
from linkage.duckbill_events import DuckbillTiming, resolve_timing
from linkage.duckbill_jaws import JawGeometry, jaw_angle_needed, jaw_geometry, jaw_polygons
from linkage.planter import soil_frame
from linkage.planter_case import PlanterCase, PlanterDesign, sense_sign
from linkage.process import pot_rest_height, release_opening
from linkage.seedling_config import Seedling

CYCLE_SAMPLES = 1440     # chi samples over the cycle (tables, plots, hole)
CAM_SAMPLES = 2880       # cam-angle samples over a turn (pitch curve, checks)


@dataclass(frozen=True)
class DuckbillDesign:
    """Timing, jaws, cam and every check (degrees and mm in the scalar fields).

    Arrays over the cycle are at ``chi`` (rad, CYCLE_SAMPLES from target 1);
    cam-turn arrays at ``gamma`` (rad, CAM_SAMPLES over [0, 2 pi)).
    """
    spec: DuckbillSpec
    timing: DuckbillTiming
    jaws: JawGeometry
    cam: CamGeometry
    drive: DuckbillDrive
    jaw_angle: float                  # deg, fully open
    jaw_angle_needed: float           # deg, for pot + clearance
    chi: np.ndarray
    cycle_gamma: np.ndarray
    follower_angle: np.ndarray        # rad, alpha over the cycle
    jaw: np.ndarray                   # rad, delta over the cycle
    tip_gap: np.ndarray               # mm
    clear_gap: np.ndarray             # mm
    gamma: np.ndarray
    pressure: np.ndarray              # rad over the cam turn
    curvature: np.ndarray             # 1/mm over the cam turn (positive convex)
    pitch_curve: np.ndarray           # (M, 2) cam frame
    profile: np.ndarray               # (M, 2) cam frame
    open_gap: float                   # mm, clear opening when fully open
    tip_gap_open: float               # mm
    gap_at_receiving: float           # mm
    max_pressure_angle: float         # deg
    max_pressure_at: float            # deg of cam angle
    min_convex_radius: float          # mm, pitch curve
    min_profile_radius: float         # mm, smallest distance of the profile from O
    hole_entering: float              # mm, soil-line (hole mouth) span while entering (chi < 0)
    hole_leaving: float               # mm, the same while leaving (chi > 0), jaws opening
    hole_span: float                  # mm, everything cut below the soil line
    exit_clear_depth: float           # mm, lowest open-jaw point above the soil at close_start
    pot_top: float                    # mm, [seedling] top diameter the opening must pass
    pot_rest_height: float            # mm above the tip, the pot's bottom in the closed beak

    @property
    def checks(self) -> tuple[Verdict, ...]:
        """The duckbill's verdicts (stable ids ``duckbill.*``), each with its figure."""
        s = self.spec
        need = self.pot_top + s.pot_clearance
        return (
            Verdict("duckbill.pressure_angle", self.max_pressure_angle <= s.pressure_angle_limit,
                    f"duckbill pressure angle {self.max_pressure_angle:.2f} deg <= "
                    f"{s.pressure_angle_limit:g} deg over the cam turn",
                    self.max_pressure_angle, s.pressure_angle_limit, "deg"),
            Verdict("duckbill.cam_curvature",
                    self.min_convex_radius > s.roller_radius + s.curvature_margin,
                    f"cam pitch curve convex radius of curvature {self.min_convex_radius:.2f} mm "
                    f"> roller {s.roller_radius:g} + margin {s.curvature_margin:g} mm (no "
                    "undercut or cusp)", self.min_convex_radius,
                    s.roller_radius + s.curvature_margin, "mm"),
            Verdict("duckbill.open_gap", self.open_gap >= need - 1e-9,
                    f"duckbill clear opening below the pot's rest height {self.open_gap:.2f} mm "
                    f">= pot top {self.pot_top:g} + clearance {s.pot_clearance:g} mm",
                    self.open_gap, need, "mm"),
            Verdict("duckbill.closed_at_receiving", self.gap_at_receiving == 0.0,
                    f"duckbill tip gap {self.gap_at_receiving:.3g} mm = 0 at the receiving "
                    f"point (target {self.timing.receiving_target})",
                    self.gap_at_receiving, 0.0, "mm"),
            Verdict("duckbill.jaw_angle", self.jaw_angle <= s.max_jaw_angle,
                    f"jaw angle {self.jaw_angle:.2f} deg <= hinge limit {s.max_jaw_angle:g} deg",
                    self.jaw_angle, s.max_jaw_angle, "deg"),
            Verdict("duckbill.out_of_soil_before_closing", self.exit_clear_depth >= -1e-6,
                    f"open jaws out of the soil when they start to close (lowest point "
                    f"{self.exit_clear_depth:.2f} mm above the soil line)",
                    self.exit_clear_depth, 0.0, "mm"),
            self.drive_check,
        )

    @property
    def transmission_angles(self) -> dict:
        """Smallest transmission angle (deg) of each drive joint over the stroke."""
        return drive_report(self.drive)

    @property
    def drive_check(self) -> Verdict:
        mu = self.transmission_angles
        worst = min(mu, key=lambda joint: mu[joint])
        lim = self.drive.spec.transmission_limit
        return Verdict("duckbill.drive_transmission_angle", mu[worst] >= lim,
                       f"duckbill drive transmission angles >= {lim:g} deg over the stroke "
                       f"(smallest {mu[worst]:.2f} deg, {worst})", mu[worst], lim, "deg")

    @property
    def ok(self) -> bool:
        return all(v.passed for v in self.checks)


def _soil_spans(polys, soil_x_shift, soil_y, line_only: bool = False):
    """Per sample: x range (soil frame) of what the polygons cut (lo, hi).

    ``line_only``: only where their edges cross the soil line (the hole mouth,
    seed 000's "width of the beak's sides' intersection with the soil surface");
    otherwise also every vertex below it.
    """
    x = polys[..., 0] + soil_x_shift[:, None]
    y = polys[..., 1]
    below = (y < soil_y) & (not line_only)
    lo = np.where(below, x, np.inf).min(axis=-1)
    hi = np.where(below, x, -np.inf).max(axis=-1)
    x2, y2 = np.roll(x, -1, axis=-1), np.roll(y, -1, axis=-1)
    cross = (y - soil_y) * (y2 - soil_y) < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x + (soil_y - y) / (y2 - y) * (x2 - x)
    lo = np.minimum(lo, np.where(cross, xc, np.inf).min(axis=-1))
    hi = np.maximum(hi, np.where(cross, xc, -np.inf).max(axis=-1))
    return lo, hi


def check_pot_fits_beak(spec: DuckbillSpec, case: PlanterCase, seedling: Seedling,
                        key: str = "planter.duckbill") -> float:
    """The jaw angle (rad) the pot needs; ConfigError naming ``seedling.*`` and the beak's
    key when the closed beak cannot hold the pot or the open jaws cannot pass it."""
    jaws = jaw_geometry(spec, case)
    rest = pot_rest_height(jaws, seedling)
    if rest >= jaws.length:
        raise ConfigError("seedling.bottom_diameter", seedling.bottom_diameter,
                          f"a pot the closed beak holds: it would rest {rest:.2f} mm above the tip, "
                          f"beyond the beak's planter.beak.length = {jaws.length:g} mm (widen "
                          f"planter.beak.width = {jaws.width:g} mm or take a smaller pot)")
    need = seedling.top_diameter + spec.pot_clearance
    opening = lambda d: release_opening(jaws, rest, d, spec.jaw_slit)          # noqa: E731
    needed = jaw_angle_needed(jaws, need, math.radians(spec.max_jaw_angle), opening)
    if not math.isfinite(needed):
        best = float(opening(np.array([math.radians(spec.max_jaw_angle)]))[0])
        # how much the hinge would have to allow, if any angle can pass the pot
        far = jaw_angle_needed(jaws, need, math.radians(89.0), opening)
        more = (f"needs {math.degrees(far):.2f} deg, {math.degrees(far) - spec.max_jaw_angle:.2f} "
                f"deg more than {key}.max_jaw_angle = {spec.max_jaw_angle:g} deg"
                if math.isfinite(far) else "passes at no jaw angle below 89 deg, the wedge is "
                f"too narrow (planter.beak.width = {jaws.width:g} mm)")
        raise ConfigError("seedling.top_diameter", seedling.top_diameter,
                          f"a pot the open jaws pass: top + {key}.pot_clearance = {need:g} mm; it "
                          f"{more} (the clear opening below the pot's rest height at "
                          f"{spec.max_jaw_angle:g} deg is {best:.2f} mm, {need - best:.2f} mm short)")
    return needed


def duckbill_drive(spec: DuckbillSpec, design: PlanterDesign, case: PlanterCase, jaws: JawGeometry,
                   pivot: tuple[float, float],
                   alpha_c: float, jaw_open: float, key: str = "planter.duckbill") -> DuckbillDrive:
    """The drive (linkage.duckbill_drive) carrying the follower's swing to jaws opening
    ``jaw_open`` rad, for the lever at ``pivot`` closed at ``alpha_c``."""
    return design_drive(spec.drive, jaw_ratio=spec.jaw_ratio, pivot=pivot, alpha_closed=alpha_c,
                        tip=(design.L2, 0.0), hinge=jaws.hinge, jaw_open=jaw_open,
                        beak_rot=math.radians(case.beak.attitude - design.psi_b) + 0.5 * math.pi,
                        pin_diameter=spec.pin_diameter, key=f"{key}.drive")


def design_duckbill(spec: DuckbillSpec, design: PlanterDesign, case: PlanterCase,
                    key: str = "planter.duckbill", seedling: Seedling | None = None,
                    sense: int | None = None, with_hole: bool = True) -> DuckbillDesign:
    """Timing, jaw angle, cam and checks for one planter design.

    ``seedling``: the pot (default ``Seedling()``); ``sense``: +1 or -1 (default the
    case's ``carrier_sense``, :mod:`linkage.process`).  Raises ConfigError (exit 2)
    for contradictory inputs: a window that cannot be met, a pot the hinge cannot
    pass, a lever that cannot reach the base circle.  A design that fails a check
    is returned with ``ok`` False.
    """
    from scipy.optimize import minimize_scalar  # here: the validator imports the module
    seedling = Seedling() if seedling is None else seedling
    sense = sense_sign(case.carrier_sense) if sense is None else sense
    jaws = jaw_geometry(spec, case)
    rest = pot_rest_height(jaws, seedling)
    needed = check_pot_fits_beak(spec, case, seedling, key)
    jaw_deg = spec.jaw_angle if spec.jaw_angle is not None else \
        math.ceil(math.degrees(needed) * 2.0 - 1e-9) / 2.0
    timing = resolve_timing(spec, design, case, jaws, math.radians(jaw_deg), key, sense)
    pivot, alpha_c = follower_pivot(spec)
    if not math.isfinite(alpha_c):
        raise ConfigError(f"{key}.base_radius", spec.base_radius,
                          f"a base circle the lever reaches: between |pivot_distance - "
                          f"lever_length| = {abs(spec.pivot_distance - spec.lever_length):g} and "
                          f"pivot_distance + lever_length = {spec.pivot_distance + spec.lever_length:g} mm")
    drive = duckbill_drive(spec, design, case, jaws, pivot, alpha_c, math.radians(jaw_deg), key)
    program = cam_program(timing, float(drive.swing_open), spec)   # one drive: a number
    cam = CamGeometry(program=program, pivot=pivot, lever=spec.lever_length,
                      base_radius=spec.base_radius, roller_radius=spec.roller_radius,
                      alpha_closed=alpha_c)
    # cycle
    chi = np.linspace(0.0, TWO_PI, CYCLE_SAMPLES, endpoint=False)
    law = design.law()
    cyc_gamma = law.beta(chi)
    alpha, _, _ = cam.follower(cyc_gamma)
    delta = drive.jaw_angle(alpha)[0]
    tip_gap = jaws.tip_gap(delta)
    clear = release_opening(jaws, rest, delta, spec.jaw_slit)
    s_recv = program.evaluate(np.array([float(law.beta(np.array([timing.receiving]))[0])]))[0][0]
    gap_recv = float(jaws.tip_gap(drive.jaw_of_swing(np.array([s_recv]))[0])[0])
    delta_open = math.radians(jaw_deg)
    # cam turn
    gamma = np.linspace(0.0, TWO_PI, CAM_SAMPLES, endpoint=False)
    pressure = cam.pressure_angle(gamma)
    kappa = cam.pitch_curvature(gamma)
    Q = cam.pitch(gamma)[0]
    prof = cam.profile(gamma)
    # sampled extremes refined by a bounded 1-D search around the best sample
    step = gamma[1] - gamma[0]
    k = int(np.argmax(pressure))
    pk = minimize_scalar(lambda x: -cam.pressure_angle(np.array([x]))[0],
                         bounds=(gamma[k] - step, gamma[k] + step), method="bounded",
                         options={"xatol": 1e-10})
    p_at, p_max = (pk.x, -pk.fun) if -pk.fun > pressure[k] else (gamma[k], pressure[k])
    j = int(np.argmax(kappa))
    kk = minimize_scalar(lambda x: -cam.pitch_curvature(np.array([x]))[0],
                         bounds=(gamma[j] - step, gamma[j] + step), method="bounded",
                         options={"xatol": 1e-10})
    kmax = max(float(kappa[j]), -kk.fun)
    rho = 1.0 / kmax if kmax > 0 else float("inf")
    # hole: one turn centred on target 1, entering before it, leaving after
    hchi = np.linspace(-math.pi, math.pi, CYCLE_SAMPLES + 1 if with_hole else 3)
    hd = drive.jaw_angle(cam.follower(law.beta(hchi))[0])[0]
    L, R, pose = jaw_polygons(design, case, jaws, hchi, hd)
    shift = soil_frame(np.zeros((hchi.size, 2)), pose.Phi[0], case.S0, case.travel_direction)[:, 0]
    both = np.concatenate([L, R], axis=1)
    cut = _soil_spans(both, shift, case.soil_y)
    mouth = _soil_spans(both, shift, case.soil_y, line_only=True)

    def span(mask, spans=mouth):
        a, b = spans[0][mask].min(initial=np.inf), spans[1][mask].max(initial=-np.inf)
        return float(b - a) if np.isfinite(a) and np.isfinite(b) else 0.0
    # lowest point of the open jaws at close_start: must be above the soil line
    d_cs = drive.jaw_of_swing(program.evaluate(np.array([timing.gamma[2]]))[0])[0]
    Lc, Rc, _ = jaw_polygons(design, case, jaws, timing.chi[2], d_cs)
    exit_clear = float(min(Lc[..., 1].min(), Rc[..., 1].min()) - case.soil_y)
    return DuckbillDesign(
        spec=spec, timing=timing, jaws=jaws, cam=cam, drive=drive, jaw_angle=jaw_deg,
        jaw_angle_needed=math.degrees(needed), chi=chi, cycle_gamma=cyc_gamma,
        follower_angle=alpha, jaw=delta, tip_gap=tip_gap, clear_gap=clear, gamma=gamma,
        pressure=pressure, curvature=kappa, pitch_curve=Q, profile=prof,
        open_gap=float(release_opening(jaws, rest, np.array([delta_open]), spec.jaw_slit)[0]),
        tip_gap_open=float(jaws.tip_gap(np.array([delta_open]))[0]),
        gap_at_receiving=gap_recv, max_pressure_angle=math.degrees(p_max),
        max_pressure_at=math.degrees(p_at) % 360.0, min_convex_radius=rho,
        min_profile_radius=float(np.hypot(prof[:, 0], prof[:, 1]).min()),
        hole_entering=span(sense * hchi <= 0), hole_leaving=span(sense * hchi > 0),
        hole_span=span(hchi == hchi, cut),
        exit_clear_depth=exit_clear,
        pot_top=seedling.top_diameter, pot_rest_height=rest)
