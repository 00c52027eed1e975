"""The duckbill that opens: timing, plate cam, oscillating roller follower, jaws (SPEC §1b).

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

Follower: a lever pivoted at P on the plate, length ``l`` to the roller centre
C = P + l u(alpha).  ``alpha = alpha_c - s(gamma)``: s is the follower's swing
from closed (the motion law), positive when the roller moves away from O (the
cam's lobe pushes it out against the spring).  The jaws turn by
``delta(alpha)``: the push rod, yoke and links of :mod:`linkage.duckbill_drive`
(``DuckbillDesign.drive.jaw_angle``), whose ratio at mid-stroke is ``jaw_ratio``.

Jaws: the closed beak is the wedge of ``[planter.beak]`` (tip at R, width w at
length h from the tip).  In the *beak frame* (origin at the tip, y along the
axis towards the arm, x along the axis turned 90 deg clockwise... see
:func:`beak_frame`) the left jaw is the half wedge at x > 0, hinged at
(+e, H); it opens by turning +delta about its hinge, the right jaw mirrors it.

All angles radians inside; the config and reports use degrees.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from geargen.config import ConfigError
from geargen.planar import rotate, triangle_segment_distance
from linkage.cam_laws import TWO_PI, CamProgram
from linkage.duckbill_drive import DriveSpec, DuckbillDrive, design_drive, drive_report
from linkage.duckbill_spring import SpringSpec
from linkage.planter import DesignBatch, PlanterCase, PlanterDesign, planter_pose, soil_frame

DEG = math.pi / 180.0
EVENTS = ("open_start", "fully_open", "close_start", "closed")
CYCLE_SAMPLES = 1440     # chi samples over the cycle (tables, plots, hole)
CAM_SAMPLES = 2880       # cam-angle samples over a turn (pitch curve, checks)

_TIMING_RE = re.compile(
    r"^\s*(?:(?P<target>target\s+(?P<n>\d+))|(?P<exit>soil\s+exit)|"
    r"(?P<depth>depth\s+(?P<d>\d+(?:\.\d*)?)))\s*(?:(?P<sign>[+-])\s*(?P<off>\d+(?:\.\d*)?))?\s*$")
TIMING_FORMS = ('a number (idler angle chi, deg from target 1), "target N", "soil exit", '
                '"depth D" (first chi after target 1 where the rising tip is D mm below the '
                'soil line), each optionally followed by "+ X" or "- X" (deg of chi)')


@dataclass(frozen=True)
class DuckbillSpec:
    """``[planter.duckbill]``, validated (lengths mm, angles deg as in the config)."""
    timing: tuple = ("target 1", "target 1 + 40", "soil exit", "target 3 - 15")
    receiving_target: int = 3
    rise_law: str = "cycloidal"
    return_law: str = "cycloidal"
    pot_clearance: float = 3.0            # diametral, over the pot ([seedling]) at release
    hinge_height: float | None = None     # from the tip along the axis; None: length - hinge_margin
    hinge_offset: float | None = None     # from the axis; None: hinge_margin inside the outer edge
    sheet_thickness: float = 1.0
    max_jaw_angle: float = 30.0
    jaw_angle: float | None = None        # None: the angle the pot needs, rounded up to 0.5 deg
    jaw_ratio: float = 1.0                # the drive's ratio at mid-stroke (follower horn / jaw horn)
    base_radius: float = 45.0
    roller_radius: float = 6.0
    pivot_distance: float = 51.5          # ~ sqrt(base^2 + lever^2): lever square to the radius when closed
    pivot_angle: float = 0.0
    lever_length: float = 25.0
    pressure_angle_limit: float = 35.0
    curvature_margin: float = 3.0
    # parts (export/parts/duckbill.py)
    pin_diameter: float = 6.0             # hinge pins, lever pivot and roller axle
    hinge_margin: float = 8.0             # default hinge: this far inside the jaw's flange edges
    cam_thickness: float = 8.0
    lever_thickness: float = 5.0
    lever_width: float = 14.0
    fixing_hole_diameter: float = 5.5     # cam to housing, fixing plate to arm
    jaw_slit: float = 0.5                 # gap between the closed jaws' flanges at the axis
    drive: DriveSpec = DriveSpec()        # [planter.duckbill.drive]
    spring: SpringSpec = SpringSpec()     # [planter.duckbill.spring] (linkage.duckbill_spring)
    #: what linkage.duckbill_timing searches (open_start, fully_open, jaw_angle): the config
    #: reader lists those the user left out; built in code, nothing is searched
    search: tuple = ()


# --------------------------------------------------------------------------- jaws
@dataclass(frozen=True)
class JawGeometry:
    """The two jaws in the beak frame (mm): tip at the origin, y up the axis, x to the left jaw."""
    width: float
    length: float
    hinge: tuple[float, float]     # left hinge (e, H); the right one is (-e, H)
    thickness: float

    @property
    def half_angle(self) -> float:
        return math.atan2(0.5 * self.width, self.length)

    def left_outline(self) -> np.ndarray:
        """Closed left jaw (outer outline of its half wedge): tip, rear corner, rear middle."""
        return np.array([[0.0, 0.0], [0.5 * self.width, self.length], [0.0, self.length]])

    def inner_face(self) -> np.ndarray:
        """Left jaw's inner face (sheet thickness inside the outer edge): two end points."""
        a = self.half_angle
        y0 = self.thickness / math.sin(a)
        return np.array([[0.0, y0], [(self.length - y0) * math.tan(a), self.length]])

    def open_left(self, pts: np.ndarray, delta) -> np.ndarray:
        """Left-jaw points (n, 2) turned by ``delta`` (...) about the hinge -> (..., n, 2)."""
        delta = np.asarray(delta, float)[..., None]
        h = np.asarray(self.hinge)
        d = pts - h
        c, s = np.cos(delta), np.sin(delta)
        return np.stack([h[0] + c * d[:, 0] - s * d[:, 1], h[1] + s * d[:, 0] + c * d[:, 1]],
                        axis=-1)

    def tip_gap(self, delta) -> np.ndarray:
        """Distance between the two jaws' tip points (mm)."""
        return 2.0 * self.open_left(np.zeros((1, 2)), delta)[..., 0, 0]

    def clear_opening(self, delta) -> np.ndarray:
        """Narrowest passage between the inner faces (mm): the width the pot must pass.

        The inner faces are straight and mirror images, so the narrowest place
        is at one of their ends (tip end, or the rear once they open past parallel).
        """
        x = self.open_left(self.inner_face(), delta)[..., 0]
        return 2.0 * np.maximum(x.min(axis=-1), 0.0)


def jaw_angle_needed(jaws: JawGeometry, gap: float, max_angle: float, opening=None) -> float:
    """Smallest jaw angle (rad) with ``opening(delta)`` (default: the clear opening over the
    whole inner faces) >= ``gap``; NaN if not within max_angle."""
    from scipy.optimize import brentq  # here: the validator imports the module
    opening = jaws.clear_opening if opening is None else opening
    f = lambda d: float(opening(np.array([d]))[0]) - gap      # noqa: E731
    grid = np.linspace(0.0, max_angle, 721)
    vals = opening(grid) - gap
    ok = np.nonzero(vals >= 0)[0]
    if not ok.size:
        return float("nan")
    k = ok[0]
    return 0.0 if k == 0 else brentq(f, grid[k - 1], grid[k], xtol=1e-14)


# --------------------------------------------------------------------------- timing
@dataclass(frozen=True)
class DuckbillTiming:
    """The four events in idler angle chi (rad, 0 at target 1) and cam angle gamma (rad).

    ``sense`` is the carrier's (:mod:`linkage.process`): +1 when time runs with chi
    ("ccw"), -1 against it ("cw"); the events come in time order, so for "cw" their
    chi fall from 0.  ``after`` gives them as the idler turn after target 1 in time.
    """
    chi: tuple[float, float, float, float]
    gamma: tuple[float, float, float, float]
    soil_exit: float          # chi where the open beak has left the soil after target 1
    receiving: float          # chi of the receiving point (target receiving_target)
    receiving_target: int
    sense: int = 1

    @property
    def after(self) -> tuple[float, ...]:
        """The events as the idler turn after target 1 in time (rad)."""
        return tuple(self.sense * c for c in self.chi)


def _tip_y(design: PlanterDesign, case: PlanterCase, chi) -> np.ndarray:
    return planter_pose(DesignBatch.of(design), case.planting_point, np.atleast_1d(chi)).tip[0, :, 1]


def _rising_crossing(f, level: float) -> float:
    """First t in (0, 2 pi) after target 1 where ``f(t)`` rises through ``level``."""
    from scipy.optimize import brentq  # here: the validator imports the module
    chi = np.linspace(0.0, TWO_PI, 2881)
    y = f(chi) - level
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if not up.size:
        return float("nan")
    k = up[0]
    return brentq(lambda c: float(f(np.array([c]))[0] - level), chi[k], chi[k + 1], xtol=1e-13)


def open_beak_bottom(design: PlanterDesign, case: PlanterCase, jaws: "JawGeometry",
                     delta: float):
    """chi -> lowest y of both jaws opened by ``delta`` (the open beak leaving the soil)."""
    def f(chi):
        chi = np.atleast_1d(chi)
        L, R, _ = jaw_polygons(design, case, jaws, chi, np.full(chi.shape, delta))
        return np.minimum(L[..., 1].min(axis=-1), R[..., 1].min(axis=-1))
    return f


def resolve_timing(spec: DuckbillSpec, design: PlanterDesign, case: PlanterCase,
                   jaws: "JawGeometry", jaw_open: float,
                   key: str = "planter.duckbill", sense: int = 1) -> DuckbillTiming:
    """Events in chi from their design terms; ConfigError for any window that cannot be met.

    The terms count in time after target 1 (``sense`` -1: against chi).  "soil
    exit" is where the open beak (both jaws at ``jaw_open``, rad) has left the
    soil entirely: the lowest jaw point rises through the soil line.
    """
    n_targets = design.knots + 1
    knots = (0.0,) + tuple(math.radians(c) if sense > 0 else TWO_PI - math.radians(c)
                           for c in design.chi)
    y1 = float(_tip_y(design, case, 0.0)[0])
    if not y1 < case.soil_y:
        raise ConfigError("planter.soil_y", case.soil_y,
                          f"a soil line above the planting point (tip y = {y1:.2f} mm at target 1)")
    bottom = open_beak_bottom(design, case, jaws, jaw_open)
    exit_ = _rising_crossing(lambda t: bottom(sense * t), case.soil_y)
    if not math.isfinite(exit_):
        top = float(np.max(_tip_y(design, case, np.linspace(0.0, TWO_PI, 721))))
        if top < case.soil_y:        # the path never leaves the soil: the arms are too short
            raise ConfigError("planter.design.L1", design.L1,
                              f"a carrier arm that lifts the beak out of the soil (the tip path "
                              f"tops out at y = {top:.2f} mm, below the soil line "
                              f"planter.soil_y = {case.soil_y:g} mm)")
        raise ConfigError("planter.soil_y", case.soil_y, "a soil line the tip rises through "
                          "after target 1")
    recv_t = spec.receiving_target
    if not 2 <= recv_t <= n_targets:
        raise ConfigError(f"{key}.receiving_target", recv_t, f"a target number in [2, {n_targets}]")
    recv = knots[recv_t - 1]

    def resolve(name, value):
        k = f"{key}.{name}"
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return math.radians(float(value))
        m = _TIMING_RE.match(value) if isinstance(value, str) else None
        if m is None:
            raise ConfigError(k, value, TIMING_FORMS)
        if m["target"]:
            n = int(m["n"])
            if not 1 <= n <= n_targets:
                raise ConfigError(k, value, f"a target number in [1, {n_targets}]")
            base = knots[n - 1]
        elif m["exit"]:
            base = exit_
        else:
            depth = float(m["d"])
            base = _rising_crossing(lambda t: _tip_y(design, case, sense * t), case.soil_y - depth)
            if not math.isfinite(base) or depth > case.soil_y - y1:
                raise ConfigError(k, value, f"a depth the tip rises through after target 1 "
                                  f"(<= {case.soil_y - y1:.2f} mm, the depth of target 1)")
        off = float(m["off"] or 0.0) * (-1.0 if m["sign"] == "-" else 1.0)
        return base + math.radians(off)

    chi = [resolve(name, v) for name, v in zip(EVENTS, spec.timing)]
    os_, fo, cs, cl = chi

    def fail(name, value, need, miss):
        raise ConfigError(f"{key}.{name}", value, f"{need} (misses by {math.degrees(miss):.2f} deg of chi)")

    t = dict(zip(EVENTS, spec.timing))
    # The pot is held until the opening reaches it (its release, judged by the planting
    # process, SPEC 1c), so the jaws may start to part before target 1 -- but only after
    # the pot has dropped in at the receiving point.
    if os_ < recv - TWO_PI:
        fail("open_start", t["open_start"], f"after the receiving point (target {recv_t}, "
             f"{math.degrees(recv) - 360.0:.2f} deg before target 1): the pot drops in first",
             recv - TWO_PI - os_)
    if not fo > os_:
        fail("fully_open", t["fully_open"], f"after open_start (chi = {math.degrees(os_):.2f} deg)",
             os_ - fo)
    if not fo < exit_:
        fail("fully_open", t["fully_open"], f"fully open while the tip is in the soil, before it "
             f"leaves (soil exit at chi = {math.degrees(exit_):.2f} deg)", fo - exit_)
    if cs < exit_:
        fail("close_start", t["close_start"], f"open until the tip is out of the soil: close_start "
             f"at or after the soil exit (chi = {math.degrees(exit_):.2f} deg)", exit_ - cs)
    if not cs >= fo:
        fail("close_start", t["close_start"], "at or after fully_open", fo - cs)
    if not cl > cs:
        fail("closed", t["closed"], f"after close_start (chi = {math.degrees(cs):.2f} deg)", cs - cl)
    if cl > recv:
        fail("closed", t["closed"], f"closed before the receiving point (target {recv_t}, chi = "
             f"{math.degrees(recv):.2f} deg)", cl - recv)
    law = design.law()
    chi = [sense * t for t in chi]
    gamma = tuple(float(v) for v in law.beta(np.array(chi)))
    return DuckbillTiming(chi=tuple(chi), gamma=gamma, soil_exit=sense * exit_,
                          receiving=sense * recv, receiving_target=recv_t, sense=sense)


# --------------------------------------------------------------------------- cam
@dataclass(frozen=True)
class CamGeometry:
    """Plate cam with an oscillating roller follower, in the plate frame (mm, rad)."""
    program: CamProgram
    pivot: tuple[float, float]
    lever: float
    base_radius: float
    roller_radius: float
    alpha_closed: float

    def follower(self, gamma):
        """(alpha, alpha', alpha'') of the lever at cam angles ``gamma``."""
        s, v, a, _ = self.program.evaluate(gamma)
        return self.alpha_closed - s, -v, -a

    def roller_centre(self, alpha) -> np.ndarray:
        """Roller centre in the plate frame, (..., 2)."""
        alpha = np.asarray(alpha, float)
        return np.stack([self.pivot[0] + self.lever * np.cos(alpha),
                         self.pivot[1] + self.lever * np.sin(alpha)], axis=-1)

    def pitch(self, gamma):
        """Pitch curve point, first and second derivative in the cam frame, each (M, 2)."""
        gamma = np.asarray(gamma, float)
        al, d1, d2 = self.follower(gamma)
        u = np.stack([np.cos(al), np.sin(al)], axis=-1)
        Ju = np.stack([-u[:, 1], u[:, 0]], axis=-1)
        C = self.roller_centre(al)
        Cp = self.lever * d1[:, None] * Ju
        Cpp = self.lever * (d2[:, None] * Ju - (d1 ** 2)[:, None] * u)
        J = lambda v: np.stack([-v[:, 1], v[:, 0]], axis=-1)     # noqa: E731
        # Q = R(-g) C:  Q' = R(-g)(C' - J C),  Q'' = R(-g)(C'' - 2 J C' - C)
        return tuple(rotate(v, -gamma) for v in (C, Cp - J(C), Cpp - 2.0 * J(Cp) - C))

    def profile(self, gamma) -> np.ndarray:
        """Cam profile (roller-radius inner offset of the pitch curve), cam frame, (M, 2)."""
        Q, Qp, _ = self.pitch(gamma)
        return Q - self.roller_radius * _outward(Qp)

    def pressure_angle(self, gamma) -> np.ndarray:
        """From the law's derivative: tan mu = |l alpha' - l - P.u| / |(J P).u| (rad)."""
        al, d1, _ = self.follower(gamma)
        u = np.stack([np.cos(al), np.sin(al)], axis=-1)
        P = np.asarray(self.pivot)
        along = self.lever * d1 - self.lever - u @ P
        across = u @ np.array([-P[1], P[0]])
        return np.arctan2(np.abs(along), np.abs(across))

    def pitch_curvature(self, gamma) -> np.ndarray:
        """Signed curvature of the pitch curve (1/mm), positive where convex."""
        _, Qp, Qpp = self.pitch(gamma)
        cross = Qp[:, 0] * Qpp[:, 1] - Qp[:, 1] * Qpp[:, 0]
        # the pitch curve runs clockwise in the cam frame: convex is a negative turn
        return -cross / np.hypot(Qp[:, 0], Qp[:, 1]) ** 3


def _outward(Qp: np.ndarray) -> np.ndarray:
    """Outward unit normal of a clockwise curve from its tangent: J t."""
    t = Qp / np.hypot(Qp[:, 0], Qp[:, 1])[:, None]
    return np.stack([-t[:, 1], t[:, 0]], axis=-1)


def follower_pivot(spec: "DuckbillSpec") -> tuple[tuple[float, float], float]:
    """The follower lever's pivot (arm frame, mm) and its closed angle alpha_c (rad, NaN
    where the lever cannot reach the base circle)."""
    a = math.radians(spec.pivot_angle)
    pivot = (spec.pivot_distance * math.cos(a), spec.pivot_distance * math.sin(a))
    return pivot, closed_lever_angle(pivot, spec.lever_length, spec.base_radius)


def closed_lever_angle(pivot, lever: float, base_radius: float) -> float:
    """alpha_c in (0, pi) placing the roller centre on the base circle; NaN if it cannot."""
    d = math.hypot(*pivot)
    c = (base_radius ** 2 - d ** 2 - lever ** 2) / (2.0 * d * lever)
    if not -1.0 < c < 1.0:
        return float("nan")
    return math.atan2(pivot[1], pivot[0]) + math.acos(c)


# --------------------------------------------------------------------------- the whole design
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
    def checks(self) -> dict:
        """Check name (with its figure) -> passed."""
        s = self.spec
        need = self.pot_top + s.pot_clearance
        return {
            f"duckbill pressure angle {self.max_pressure_angle:.2f} deg <= "
            f"{s.pressure_angle_limit:g} deg over the cam turn":
                self.max_pressure_angle <= s.pressure_angle_limit,
            f"cam pitch curve convex radius of curvature {self.min_convex_radius:.2f} mm > roller "
            f"{s.roller_radius:g} + margin {s.curvature_margin:g} mm (no undercut or cusp)":
                self.min_convex_radius > s.roller_radius + s.curvature_margin,
            f"duckbill clear opening below the pot's rest height {self.open_gap:.2f} mm >= pot "
            f"top {self.pot_top:g} + clearance {s.pot_clearance:g} mm": self.open_gap >= need - 1e-9,
            f"duckbill tip gap {self.gap_at_receiving:.3g} mm = 0 at the receiving point "
            f"(target {self.timing.receiving_target})": self.gap_at_receiving == 0.0,
            f"jaw angle {self.jaw_angle:.2f} deg <= hinge limit {s.max_jaw_angle:g} deg":
                self.jaw_angle <= s.max_jaw_angle,
            f"open jaws out of the soil when they start to close (lowest point "
            f"{self.exit_clear_depth:.2f} mm above the soil line)": self.exit_clear_depth >= -1e-6,
            **self.drive_checks,
        }

    @property
    def transmission_angles(self) -> dict:
        """Smallest transmission angle (deg) of each drive joint over the stroke."""
        return drive_report(self.drive)

    @property
    def drive_checks(self) -> dict:
        mu = self.transmission_angles
        worst = min(mu, key=mu.get)
        lim = self.drive.spec.transmission_limit
        return {f"duckbill drive transmission angles >= {lim:g} deg over the stroke (smallest "
                f"{mu[worst]:.2f} deg, {worst})": mu[worst] >= lim}

    @property
    def ok(self) -> bool:
        return all(self.checks.values())


def jaw_geometry(spec: DuckbillSpec, case: PlanterCase) -> JawGeometry:
    b = case.beak
    # default hinge: inside each jaw's side flange, hinge_margin from its rear and outer edges
    H = spec.hinge_height if spec.hinge_height is not None else b.length - spec.hinge_margin
    a = math.atan2(0.5 * b.width, b.length)
    e = spec.hinge_offset if spec.hinge_offset is not None else \
        0.5 * b.width * H / b.length - spec.hinge_margin / math.cos(a)
    return JawGeometry(width=b.width, length=b.length, hinge=(e, H), thickness=spec.sheet_thickness)


def beak_frame(design: PlanterDesign, case: PlanterCase, arm_angle) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (..., 2) of the beak frame's x and y axes in the machine frame."""
    axis_angle = np.asarray(arm_angle) - math.radians(design.psi_b) + math.radians(case.beak.attitude)
    a = np.stack([np.cos(axis_angle), np.sin(axis_angle)], axis=-1)      # arm -> tip
    ey = -a
    ex = np.stack([-a[..., 1], a[..., 0]], axis=-1)                       # ey turned -90 deg
    return ex, ey


def jaw_polygons(design: PlanterDesign, case: PlanterCase, jaws: JawGeometry, chi, delta):
    """Left and right jaw outlines (M, 3, 2) in the machine frame at idler angles ``chi``."""
    pose = planter_pose(DesignBatch.of(design), case.planting_point, np.atleast_1d(chi))
    tip = pose.tip[0]
    ex, ey = beak_frame(design, case, pose.arm_angle[0])
    left = jaws.open_left(jaws.left_outline(), delta)                      # (M, 3, 2)
    right = left * np.array([-1.0, 1.0])

    def world(p):
        return tip[:, None, :] + p[..., :1] * ex[:, None, :] + p[..., 1:] * ey[:, None, :]
    return world(left), world(right), pose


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


def check_pot_fits_beak(spec: DuckbillSpec, case: PlanterCase, seedling,
                        key: str = "planter.duckbill") -> float:
    """The jaw angle (rad) the pot needs; ConfigError naming ``seedling.*`` and the beak's
    key when the closed beak cannot hold the pot or the open jaws cannot pass it."""
    from linkage.process import pot_rest_height, release_opening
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


def duckbill_drive(spec: DuckbillSpec, design: PlanterDesign, case: PlanterCase, jaws, pivot,
                   alpha_c: float, jaw_open: float, key: str = "planter.duckbill") -> DuckbillDrive:
    """The drive (linkage.duckbill_drive) carrying the follower's swing to jaws opening
    ``jaw_open`` rad, for the lever at ``pivot`` closed at ``alpha_c``."""
    return design_drive(spec.drive, jaw_ratio=spec.jaw_ratio, pivot=pivot, alpha_closed=alpha_c,
                        tip=(design.L2, 0.0), hinge=jaws.hinge, jaw_open=jaw_open,
                        beak_rot=math.radians(case.beak.attitude - design.psi_b) + 0.5 * math.pi,
                        pin_diameter=spec.pin_diameter, key=f"{key}.drive")


def cam_program(timing: DuckbillTiming, swing: float, spec: DuckbillSpec) -> CamProgram:
    """The follower's program in increasing cam angle: for a carrier turning against chi
    the cam turns backwards, so its geometric rise is the jaws' closing in time."""
    g = timing.gamma
    if timing.sense > 0:
        return CamProgram(g[0], g[1], g[2], g[3], swing, spec.rise_law, spec.return_law)
    return CamProgram(g[3], g[2], g[1], g[0], swing, spec.return_law, spec.rise_law)


def design_duckbill(spec: DuckbillSpec, design: PlanterDesign, case: PlanterCase,
                    key: str = "planter.duckbill", seedling=None,
                    sense: int | None = None, with_hole: bool = True) -> DuckbillDesign:
    """Timing, jaw angle, cam and checks for one planter design.

    ``seedling``: the pot (default ``Seedling()``); ``sense``: +1 or -1 (default the
    case's ``carrier_sense``, :mod:`linkage.process`).  Raises ConfigError (exit 2)
    for contradictory inputs: a window that cannot be met, a pot the hinge cannot
    pass, a lever that cannot reach the base circle.  A design that fails a check
    is returned with ``ok`` False.
    """
    from scipy.optimize import minimize_scalar  # here: the validator imports the module
    from linkage.planter import sense_sign
    from linkage.process import pot_rest_height, release_opening
    from linkage.seedling_config import Seedling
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
    program = cam_program(timing, drive.swing_open, spec)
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

