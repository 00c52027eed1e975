"""Seedling picker: crank-rocker + guide rail (seed 001, SPEC section 3).

Frame: origin at the rocker pivot D, crank pivot A at (d, 0), x horizontal
(the seed's frame line is parallel to the ground), y up.  Crank AB = a,
coupler BC = b, rocker DC = c; the upper rocker DE = e is rigid with DC:
delta5 = delta3 + beta0.  The rail is hinged at E and slides through a block
pivoting at the fixed point F; delta6 is the direction E -> F and f = |EF|.
The claw tip is G = E - g u(delta6) (on the side of E away from F).

Where F is.  The rocker turns by s * psi from the picking to the throwing dead
point (s = +1 counter-clockwise).  At picking the rail is square to the tray
(alpha2 = 90 deg by default) with the claws pointing into it, and the tray is
tilted by ``tray_angle`` so that the rail turns toward the vertical on the way
to the throw: delta6_pick = 90 deg + s * tray_angle.  Then
delta5_pick = delta6_pick - s (180 deg - alpha2),  beta0 = delta5_pick - delta3_pick,
E1 = e u(delta5_pick) and F = E1 + f1 u(delta6_pick).  With alpha0 = tray_angle
(the seed's choice) the rail is exactly vertical at the throw, F above E.
If F is given instead, delta5_pick follows from it and the tray angle is
derived (and checked against ``tray_angle`` when that is given too).

delta4 is not defined in the seed's text; here it is the (constant) direction
D -> F.  Time t = 0 at the throwing dead point (the seed's ADAMS start).

Angles are radians in every dataclass; the config table takes degrees.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geargen.errors import ConfigError

from .crank_rocker import (CrankRocker, analyse_crank_rocker, fourbar_kinematics,
                           synthesize_crank_rocker, transmission_angle)
from .errors import BranchError, InfeasibleDesign
from .picker_config import PickerConfig
from .rail import rail_from_alpha0, rail_from_DF, rail_from_f1

__all__ = ["PickerDesign", "design_picker",
           "PickerMotion", "picker_kinematics", "cycle_crank_angles", "pick_time",
           "dead_points", "throughput", "claw_row", "LENGTH_TOL", "ANGLE_TOL_DEG"]

#: Tolerances for "the user gave two values that must agree" (mm, deg).
LENGTH_TOL = 0.01
ANGLE_TOL_DEG = 0.01

_DEG = math.pi / 180


def _wrap(x: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(x), math.cos(x))


@dataclass(frozen=True)
class PickerDesign:
    """Every derived number of a picker (lengths mm, angles rad, time s).

    Attributes
    ----------
    a, b, c, d : float
        Crank, coupler, rocker, frame.
    branch : int
        +1: C left of the ray D -> B ("up"); -1 its mirror.
    psi, theta, K, gamma_min, gamma_max : float
        Rocker swing, signed dead-point crank angle, time ratio, transmission-angle range.
    grashof : str
        The Grashof inequality, as text.
    e, g, beta0 : float
        Upper rocker DE, claw offset EG, fixed angle delta5 - delta3.
    f1, f2, alpha0, alpha1, alpha2 : float
        Rail lengths at picking/throwing, rail swing, angle D E2 F, angle D E1 F.
    tray_angle : float
        Tray inclination to the horizontal.
    F : tuple of float
        Rail block pivot (D frame).
    delta4 : float
        Direction D -> F.
    omega1 : float
        Crank angular velocity (rad/s, + counter-clockwise).
    speed_rpm : float
    pick_at : str
        ``"folded"`` or ``"extended"``: the dead point where the claws pick.
    crank_pick, crank_throw, rocker_pick, rocker_throw : float
        delta1 and delta3 at the picking and throwing dead points.
    rotation_sign : int
        Sign of the rocker's turn from pick to throw.
    period, pick_time : float
        Crank period; time from the throw (t = 0) to the pick.
    E_pick, E_throw, G_pick, G_throw : tuple of float
        Rail hinge and claw tip at the dead points.
    rail_at_throw : float
        delta6 - 90 deg at the throw (0: rail vertical, F above E).
    f_min, f_max : float
        Range of the slide |EF| over the cycle.
    claws : int
    claw_pitch : float
    throughput : float
        Plants per minute (claws x crank turns per minute).
    """

    a: float
    b: float
    c: float
    d: float
    branch: int
    psi: float
    theta: float
    K: float
    gamma_min: float
    gamma_max: float
    grashof: str
    e: float
    g: float
    beta0: float
    f1: float
    f2: float
    alpha0: float
    alpha1: float
    alpha2: float
    tray_angle: float
    F: tuple[float, float]
    delta4: float
    omega1: float
    speed_rpm: float
    pick_at: str
    crank_pick: float
    crank_throw: float
    rocker_pick: float
    rocker_throw: float
    rotation_sign: int
    period: float
    pick_time: float
    E_pick: tuple[float, float]
    E_throw: tuple[float, float]
    G_pick: tuple[float, float]
    G_throw: tuple[float, float]
    rail_at_throw: float
    f_min: float
    f_max: float
    claws: int
    claw_pitch: float
    throughput: float

    @property
    def crank_rocker(self) -> CrankRocker:
        return CrankRocker(self.a, self.b, self.c, self.d, self.branch)


def _err(exc: InfeasibleDesign) -> ConfigError:
    return ConfigError(f"picker.{exc.param}", exc.value, exc.reason)


def _mismatch(key: str, given: float, derived: float, unit: str, source: str) -> ConfigError:
    return ConfigError(
        f"picker.{key}", given,
        f"incompatible with {source}, which gives {key} = {derived:.6g} {unit} "
        f"(off by {given - derived:+.6g} {unit}; they must agree within "
        f"{LENGTH_TOL if unit == 'mm' else ANGLE_TOL_DEG:g} {unit}); give only one of them")


def design_picker(cfg: PickerConfig) -> PickerDesign:
    """Synthesise (or check) the crank-rocker and design the rail and timing.

    Raises
    ------
    ConfigError
        Infeasible requirements (with the reason) and contradictory inputs
        (with the size of the contradiction).
    """
    sgn = 1 if cfg.branch == "up" else -1
    # -- crank-rocker --------------------------------------------------------------
    try:
        if cfg.a is None:
            # (the reader requires psi and gamma_min, K defaulted, when a, b, d are absent)
            assert cfg.psi is not None and cfg.K is not None and cfg.gamma_min is not None
            a, b, d = synthesize_crank_rocker(cfg.c, cfg.psi * _DEG, cfg.K, cfg.gamma_min * _DEG)
        else:
            assert cfg.b is not None and cfg.d is not None      # (given with a)
            a, b, d = cfg.a, cfg.b, cfg.d
        cr = CrankRocker(a, b, cfg.c, d, sgn)
        an = analyse_crank_rocker(cr)
    except InfeasibleDesign as exc:
        raise _err(exc) from None
    # -- dead points, rotation sense ---------------------------------------------
    if cfg.pick_at == "folded":
        crank_pick, rocker_pick = an.crank_folded, an.rocker_folded
        crank_throw, rocker_throw = an.crank_extended, an.rocker_extended
    else:
        crank_pick, rocker_pick = an.crank_extended, an.rocker_extended
        crank_throw, rocker_throw = an.crank_folded, an.rocker_folded
    s = 1 if rocker_throw > rocker_pick else -1
    swing = an.psi
    alpha2 = cfg.alpha2 * _DEG
    # -- rail ----------------------------------------------------------------------
    try:
        if cfg.alpha0 is not None:
            rail = rail_from_alpha0(cfg.e, swing, cfg.alpha0 * _DEG, alpha2)
            source = f"alpha0 = {cfg.alpha0:g} deg"
        elif cfg.f1 is not None:
            rail = rail_from_f1(cfg.e, swing, cfg.f1, alpha2)
            source = f"f1 = {cfg.f1:g} mm"
        else:
            assert cfg.F is not None        # (the reader requires one of alpha0, f1, F)
            rail = rail_from_DF(cfg.e, swing, math.hypot(*cfg.F), alpha2)
            source = f"F = [{cfg.F[0]:g}, {cfg.F[1]:g}]"
    except InfeasibleDesign as exc:
        raise _err(exc) from None
    source += (f" (with e = {cfg.e:g} mm, swing {math.degrees(swing):.6g} deg, "
               f"alpha2 = {cfg.alpha2:g} deg)")
    if cfg.alpha0 is not None and abs(math.degrees(rail.alpha0) - cfg.alpha0) > ANGLE_TOL_DEG:
        raise _mismatch("alpha0", cfg.alpha0, math.degrees(rail.alpha0), "deg", source)
    if cfg.f1 is not None and abs(rail.f1 - cfg.f1) > LENGTH_TOL:
        raise _mismatch("f1", cfg.f1, rail.f1, "mm", source)
    if cfg.f2 is not None and abs(rail.f2 - cfg.f2) > LENGTH_TOL:
        raise _mismatch("f2", cfg.f2, rail.f2, "mm", source)
    if cfg.F is not None and abs(math.hypot(*cfg.F) - rail.DF) > LENGTH_TOL:
        raise ConfigError(
            "picker.F", list(cfg.F),
            f"incompatible with {source}, which puts F at |DF| = {rail.DF:.6g} mm from D "
            f"(this F is at {math.hypot(*cfg.F):.6g} mm, off by "
            f"{math.hypot(*cfg.F) - rail.DF:+.6g} mm); give only one of them")
    # -- placement ---------------------------------------------------------------
    fl = rail.F_local
    if cfg.F is not None:
        Fx, Fy = cfg.F
        d5p = _wrap(math.atan2(Fy, Fx) - s * math.atan2(fl[1], fl[0]))
        d6p = d5p + s * (math.pi - alpha2)
        tray = _wrap(s * (d6p - math.pi / 2))
        if cfg.tray_angle is not None and abs(math.degrees(tray) - cfg.tray_angle) > ANGLE_TOL_DEG:
            raise _mismatch("tray_angle", cfg.tray_angle, math.degrees(tray), "deg",
                            f"F = [{Fx:g}, {Fy:g}] (rail at alpha2 = {cfg.alpha2:g} deg "
                            "to DE at picking)")
        if not 0 < tray < math.pi / 2:
            raise ConfigError("picker.F", list(cfg.F),
                              f"gives a tray angle of {math.degrees(tray):.6g} deg; "
                              "it must be in (0, 90) deg")
    else:
        assert cfg.tray_angle is not None   # (defaulted to 50 deg when F is not given)
        tray = cfg.tray_angle * _DEG
        d6p = math.pi / 2 + s * tray
        d5p = d6p - s * (math.pi - alpha2)
    cs, sn = math.cos(d5p), math.sin(d5p)
    Fx = cs * fl[0] - sn * s * fl[1]
    Fy = sn * fl[0] + cs * s * fl[1]
    beta0 = _wrap(d5p - rocker_pick)
    e, g = cfg.e, cfg.g
    d5t = d5p + s * swing
    E1 = (e * math.cos(d5p), e * math.sin(d5p))
    E2 = (e * math.cos(d5t), e * math.sin(d5t))
    d6t = math.atan2(Fy - E2[1], Fx - E2[0])
    G1 = (E1[0] - g * math.cos(d6p), E1[1] - g * math.sin(d6p))
    G2 = (E2[0] - g * math.cos(d6t), E2[1] - g * math.sin(d6t))
    # slide range: f^2 = |F|^2 + e^2 - 2 e |F| cos(delta5 - arg F), delta5 between d5p and d5t
    DF, argF = math.hypot(Fx, Fy), math.atan2(Fy, Fx)
    lo5, hi5 = min(d5p, d5t), max(d5p, d5t)
    cand = [lo5, hi5] + [argF + 2 * math.pi * k for k in range(-2, 3)
                         if lo5 < argF + 2 * math.pi * k < hi5]
    fs = [math.sqrt(max(DF * DF + e * e - 2 * e * DF * math.cos(x - argF), 0.0)) for x in cand]
    if not min(fs) > 1e-6 * e:
        raise ConfigError("picker.F", [round(Fx, 6), round(Fy, 6)],
                          "lies on the arc of E: the rail would pass through its own pivot")
    # -- timing ---------------------------------------------------------------------
    w1 = cfg.speed_rpm * 2 * math.pi / 60 * (1 if cfg.crank_direction == "ccw" else -1)
    period = 2 * math.pi / abs(w1)
    turn = (crank_pick - crank_throw) * (1 if w1 > 0 else -1) % (2 * math.pi)
    return PickerDesign(
        a=a, b=b, c=cfg.c, d=d, branch=sgn, psi=an.psi, theta=an.theta, K=an.K,
        gamma_min=an.gamma_min, gamma_max=an.gamma_max, grashof=an.grashof, e=e, g=g,
        beta0=beta0, f1=rail.f1, f2=rail.f2, alpha0=rail.alpha0, alpha1=rail.alpha1,
        alpha2=alpha2, tray_angle=tray, F=(Fx, Fy), delta4=argF, omega1=w1,
        speed_rpm=cfg.speed_rpm, pick_at=cfg.pick_at, crank_pick=crank_pick,
        crank_throw=crank_throw, rocker_pick=rocker_pick, rocker_throw=rocker_throw,
        rotation_sign=s, period=period, pick_time=turn / abs(w1), E_pick=E1, E_throw=E2,
        G_pick=G1, G_throw=G2, rail_at_throw=_wrap(d6t - math.pi / 2),
        f_min=min(fs), f_max=max(fs), claws=cfg.claws, claw_pitch=cfg.claw_pitch,
        throughput=cfg.claws * cfg.speed_rpm)


@dataclass(frozen=True)
class PickerMotion:
    """Picker state at M crank samples (mm, rad, s; D frame).

    Attributes
    ----------
    t : ndarray, shape (M,)
        Time since the throwing dead point, (delta1 - crank_throw)/omega1 (not wrapped).
    A, B, C, D, E, F, G : ndarray, shape (M, 2)
        Joint positions (A, D, F fixed), G the claw tip.
    delta1 ... delta6 : ndarray, shape (M,)
        Crank, coupler (C -> B), rocker, D -> F (constant), upper rocker, rail (E -> F).
    omega1 ... omega6, eps1 ... eps6 : ndarray, shape (M,)
        Angular velocities (rad/s) and accelerations (rad/s^2).
    f, f_dot, f_ddot : ndarray, shape (M,)
        Slide |EF| and its rates (mm/s, mm/s^2).
    vG, aG : ndarray, shape (M, 2)
        Claw-tip velocity and acceleration.
    speed, accel : ndarray, shape (M,)
        |vG| and |aG|.
    gamma : ndarray, shape (M,)
        Transmission angle (rad).
    """

    t: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray
    F: np.ndarray
    G: np.ndarray
    delta1: np.ndarray
    delta2: np.ndarray
    delta3: np.ndarray
    delta4: np.ndarray
    delta5: np.ndarray
    delta6: np.ndarray
    omega1: np.ndarray
    omega2: np.ndarray
    omega3: np.ndarray
    omega4: np.ndarray
    omega5: np.ndarray
    omega6: np.ndarray
    eps1: np.ndarray
    eps2: np.ndarray
    eps3: np.ndarray
    eps4: np.ndarray
    eps5: np.ndarray
    eps6: np.ndarray
    f: np.ndarray
    f_dot: np.ndarray
    f_ddot: np.ndarray
    vG: np.ndarray
    aG: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    gamma: np.ndarray


def picker_kinematics(design: PickerDesign, crank_angle_rad: np.ndarray) -> PickerMotion:
    """Analytic kinematics of the whole picker at the given crank angles.

    Rail (w = F - E = f u(delta6)):
    f' = w'.u6,  omega6 = w'.n6 / f,  f'' = w''.u6 + f omega6^2,
    eps6 = (w''.n6 - 2 omega6 f') / f, with n6 = u'(delta6), w' = -E', w'' = -E''.
    Claw tip G = E - g u6:  vG = E' - g omega6 n6,  aG = E'' - g (eps6 n6 - omega6^2 u6),
    i.e. vGx = -e w5 sin d5 + g w6 sin d6,  vGy = e w5 cos d5 - g w6 cos d6.

    Parameters
    ----------
    design : PickerDesign
    crank_angle_rad : ndarray, shape (M,)
        Absolute crank angles delta1 (rad).

    Returns
    -------
    PickerMotion

    Raises
    ------
    BranchError
        If the four-bar cannot close or would change branch at some sample.
    """
    fb = fourbar_kinematics(design.crank_rocker, crank_angle_rad, design.omega1)
    m = fb.delta1.size
    e, g = design.e, design.g
    d5 = fb.delta3 + design.beta0
    w5, e5 = fb.omega3, fb.eps3
    u5 = np.column_stack([np.cos(d5), np.sin(d5)])
    n5 = np.column_stack([-np.sin(d5), np.cos(d5)])
    E = e * u5
    dE = e * w5[:, None] * n5
    ddE = e * (e5[:, None] * n5 - (w5 ** 2)[:, None] * u5)
    Fp = np.asarray(design.F, float)
    w = Fp[None, :] - E
    f = np.hypot(w[:, 0], w[:, 1])
    if np.any(f < 1e-9 * e):
        raise BranchError("the rail hinge E reaches the block pivot F")
    d6 = np.arctan2(w[:, 1], w[:, 0])
    u6 = w / f[:, None]
    n6 = np.column_stack([-u6[:, 1], u6[:, 0]])
    dw, ddw = -dE, -ddE
    f_dot = np.einsum("ij,ij->i", dw, u6)
    w6 = np.einsum("ij,ij->i", dw, n6) / f
    f_ddot = np.einsum("ij,ij->i", ddw, u6) + f * w6 ** 2
    e6 = (np.einsum("ij,ij->i", ddw, n6) - 2 * w6 * f_dot) / f
    G = E - g * u6
    vG = dE - g * w6[:, None] * n6
    aG = ddE - g * (e6[:, None] * n6 - (w6 ** 2)[:, None] * u6)
    zeros = np.zeros(m)
    return PickerMotion(
        t=(fb.delta1 - design.crank_throw) / design.omega1,
        A=np.tile([design.d, 0.0], (m, 1)), B=fb.B, C=fb.C, D=np.zeros((m, 2)), E=E,
        F=np.tile(Fp, (m, 1)), G=G, delta1=fb.delta1, delta2=fb.delta2, delta3=fb.delta3,
        delta4=np.full(m, design.delta4), delta5=d5, delta6=d6, omega1=fb.omega1,
        omega2=fb.omega2, omega3=fb.omega3, omega4=zeros, omega5=w5, omega6=w6, eps1=fb.eps1,
        eps2=fb.eps2, eps3=fb.eps3, eps4=zeros.copy(), eps5=e5, eps6=e6, f=f, f_dot=f_dot,
        f_ddot=f_ddot, vG=vG, aG=aG, speed=np.hypot(vG[:, 0], vG[:, 1]),
        accel=np.hypot(aG[:, 0], aG[:, 1]), gamma=transmission_angle(design.crank_rocker, fb.delta1))


def cycle_crank_angles(design: PickerDesign, samples: int, endpoint: bool = True) -> np.ndarray:
    """Crank angles over one revolution starting at the throwing dead point.

    The pick dead point is always included exactly (it is inserted if the
    uniform grid misses it), so that pick/throw values are exact samples.

    Returns
    -------
    ndarray, shape (samples + endpoint [+ 1],)
        Absolute delta1 (rad), in the order the crank reaches them.
    """
    sgn = 1.0 if design.omega1 > 0 else -1.0
    k = np.arange(samples + (1 if endpoint else 0)) / samples
    turn = 2 * math.pi * k
    pick = design.pick_time * abs(design.omega1)
    if not np.any(np.abs(turn - pick) < 1e-12):
        turn = np.sort(np.append(turn, pick))
    return design.crank_throw + sgn * turn


def pick_time(design: PickerDesign) -> float:
    """Seconds from the throwing dead point (t = 0) to the picking dead point."""
    return design.pick_time


def dead_points(design: PickerDesign) -> dict[str, dict[str, float]]:
    """Crank angle, rocker angle and time of the pick and throw dead points (rad, s)."""
    return {
        "throw": {"crank": design.crank_throw, "rocker": design.rocker_throw, "t": 0.0},
        "pick": {"crank": design.crank_pick, "rocker": design.rocker_pick, "t": design.pick_time},
    }


def throughput(design: PickerDesign) -> float:
    """Plants per minute: one row of ``claws`` per crank revolution."""
    return design.throughput


def claw_row(design: PickerDesign) -> np.ndarray:
    """Positions of the claws across the row (along z, centred), shape (claws,), mm."""
    n = design.claws
    return (np.arange(n) - (n - 1) / 2) * design.claw_pitch
