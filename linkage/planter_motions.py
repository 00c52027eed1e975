"""Motions of the planter's moving parts over a carrier turn, as planar rigid bodies.

The carrier turns about the fixed hinge A0; on each branch the idler, the planet and
the planting arm with its beak (and, with a duckbill, its cam, follower, roller, pins
and jaws, the jaws opened by the cam) move as :class:`linkage.planar_dynamics.PlanarMotion`
frames keyed by linkage's own body names (``housing``, ``idler1``, ``idler1_shaft``, ``arm1``,
``cam1``, ``jaw_left1`` ...: one per moving piece, several pieces sharing a frame); a
mechanism model says which of its parts moves as which body (export's part models).
Velocities are d/dPhi times the carrier's signed rate, accelerations d2/dPhi2 times its
square.  Units: m, rad, s (design lengths in mm are converted).  Pure math: no I/O.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import perp, rotate
from linkage.duckbill_poses import drive_poses, motion_on_arm
from linkage.planar_dynamics import MM, PlanarMotion, moving_in
from linkage.planter import DesignBatch, hinge_A0
from linkage.planter_case import PlanterCase, PlanterDesign, sense_sign

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign


def carrier_sense(case: PlanterCase) -> int:
    """+1 where the case's carrier turns ccw (time runs with Phi and chi), -1 for cw
    (``case.carrier_sense``)."""
    return sense_sign(case.carrier_sense)


def carrier_rate(case: PlanterCase, carrier_rpm: float) -> float:
    """The carrier's signed turning rate dPhi/dt (rad/s) at ``carrier_rpm``: velocities are
    dX/dPhi times it, accelerations d2X/dPhi2 times its square (so the inertia forces do not
    depend on the sense; the soil's velocity and every power do)."""
    return carrier_sense(case) * carrier_rpm * 2 * math.pi / 60.0


def _frame(angle, d1, d2, origin_fn, speed):
    """PlanarMotion from an angle and its q-derivatives, origin (and derivatives) in m."""
    o, do, ddo = origin_fn
    return PlanarMotion(origin=o, v_origin=do * speed, a_origin=ddo * speed ** 2,
                        angle=angle, omega=d1 * speed, alpha=d2 * speed ** 2)


def _duckbill_motions(duck, design, case, arm: PlanarMotion, housing: PlanarMotion, k: int,
                      gamma, g1, g2, speed: float) -> dict:
    """Cam (fixed to the housing at the planet centre), follower, roller and jaws (moving on
    the arm) of branch ``k``, as :func:`export.parts.duckbill.duckbill_transforms` poses them;
    ``gamma`` is the cam angle with its carrier-turn derivatives ``g1``, ``g2``."""
    K = gamma.size
    zero, ones = np.zeros(K), np.ones(K)
    a, a_g, a_gg = duck.cam.follower(gamma)
    al1, al2 = a_g * g1, a_gg * g1 ** 2 + a_g * g2            # d/dPhi of the lever angle
    out = {}
    sgn = 1.0 if k == 1 else -1.0
    centre = np.tile([sgn * design.L1 * MM, 0.0], (K, 1))
    rel = math.radians(design.psi_b - design.psi_a) + (0.0 if k == 1 else math.pi)
    out[f"cam{k}"] = moving_in(housing, rel * ones, zero, zero, centre, 0 * centre,
                                        0 * centre, speed)
    P = np.tile(np.asarray(duck.cam.pivot, float) * MM, (K, 1))
    out[f"follower{k}"] = moving_in(arm, a, al1, al2, P, 0 * P, 0 * P, speed)
    u = np.stack([np.cos(a), np.sin(a)], axis=-1)
    lev = duck.cam.lever * MM
    C, C1 = P + lev * u, lev * al1[:, None] * perp(u)
    C2 = lev * (al2[:, None] * perp(u) - (al1 ** 2)[:, None] * u)
    out[f"roller{k}"] = out[f"roller_axle{k}"] = \
        moving_in(arm, a, al1, al2, C, C1, C2, speed)       # the axle is held in the lever
    # held on the arm: the follower's pivot pin, the fixing plates and the stub hinge pins
    out[f"pivot_pin{k}"] = moving_in(arm, zero, zero, zero, P, 0 * P, 0 * P, speed)
    out[f"return_spring{k}"] = out[f"pivot_pin{k}"]     # its body on the pin
    # jaws: turned by delta about their hinge h in the beak frame (tip at (L2, 0) on the arm)
    d0, j1, j2 = duck.drive.jaw_angle(a)                     # the drive: delta(alpha)
    d1, d2 = j1 * al1, j2 * al1 ** 2 + j1 * al2
    beak_rot = math.radians(case.beak.attitude - design.psi_b) + 0.5 * math.pi
    e, H = duck.jaws.hinge
    tip = np.tile([design.L2 * MM, 0.0], (K, 1))
    beak = moving_in(arm, beak_rot * ones, zero, zero, tip, 0 * tip, 0 * tip, speed)
    out[f"fixing_plate_back{k}"] = out[f"fixing_plate_front{k}"] = beak
    for side, s in (("left", 1.0), ("right", -1.0)):
        at = tip + rotate(np.array([s * e, H]) * MM, beak_rot)
        pin = moving_in(arm, beak_rot * ones, zero, zero, at, 0 * at, 0 * at, speed)
        out[f"hinge_pin_{side}_back{k}"] = out[f"hinge_pin_{side}_front{k}"] = pin
    for name, s in (("jaw_left", 1.0), ("jaw_right", -1.0)):
        h = np.array([s * e, H]) * MM
        Rh = rotate(h, s * d0)                                 # R(s delta) h
        q = h - Rh
        q1 = -(s * d1)[:, None] * perp(Rh)
        q2 = -(s * d2)[:, None] * perp(Rh) + ((s * d1) ** 2)[:, None] * Rh
        r = np.array([design.L2 * MM, 0.0]) + rotate(q, beak_rot)
        out[f"{name}{k}"] = moving_in(arm, beak_rot + s * d0, s * d1, s * d2, r,
                                              rotate(q1, beak_rot), rotate(q2, beak_rot), speed)
    # the drive's rod, yoke, links and pins
    for name, pose in drive_poses(duck, a).items():
        out[f"{name}{k}"] = motion_on_arm(arm, pose, al1, al2, speed)
    return out


def planter_motions(design: PlanterDesign, case: PlanterCase, Phi: ArrayLike, speed: float,
                    duckbill: DuckbillDesign | None = None) -> dict[str, Any]:
    """Planar motions of the planter's moving parts (assembly frames) at carrier turns Phi,
    the carrier turning at ``speed`` = dPhi/dt (rad/s; negative when it turns cw,
    :func:`carrier_rate`).

    Returns a dict body name -> PlanarMotion: ``housing``; per branch k ``idler{k}``,
    ``idler{k}_shaft``, ``planet{k}``, ``planet{k}_shaft``, ``arm{k}`` and ``beak{k}`` (and
    ``_chi{k}``, the law parameter); the sun and the frame do not move.  With a
    ``duckbill`` (linkage.duckbill.DuckbillDesign) its cam, follower, roller and
    jaws too, the jaws opening by the cam.
    """
    law = design.law()
    a = design.center_distance * MM
    L1 = design.L1 * MM
    A0 = hinge_A0(DesignBatch.of(design), case.planting_point)[0] * MM
    Phi = np.asarray(Phi, float)
    K = Phi.size
    c = math.radians(design.psi_a) + Phi
    u = np.stack([np.cos(c), np.sin(c)], axis=-1)
    n = perp(u)
    zero = np.zeros((K, 2))

    def at(s):        # origin A0 + s u(c) and its Phi-derivatives
        return A0 + s * u, s * n, -s * u

    out = {"housing": _frame(c, np.ones(K), np.zeros(K), (A0 + zero, zero, zero), speed)}
    omega = law.omega
    for k, shift in ((1, 0.0), (2, math.pi)):
        chi = law.inverse(Phi + shift)
        i, di = law.ratio(chi), law.derivative(chi, 2)
        d1 = 1.0 / i                         # dchi/dPhi
        d2 = -di / i ** 3                    # d2chi/dPhi2
        ip, dip = law.ratio(chi + math.pi), law.derivative(chi + math.pi, 2)
        planet1 = 1.0 - ip * d1
        planet2 = -(dip * d1 ** 2 + ip * d2)
        sgn = 1.0 if k == 1 else -1.0
        idler_angle = c + (math.pi if k == 1 else 0.0) + chi
        planet_angle = c + (math.pi if k == 1 else 0.0) - law.phi(chi + math.pi)
        arm_angle = math.radians(design.psi_b) + Phi + shift - (law.phi(chi + math.pi) - omega)
        idler = _frame(idler_angle, 1.0 + d1, d2, at(sgn * a), speed)
        planet = _frame(planet_angle, planet1, planet2, at(sgn * L1), speed)
        arm = _frame(arm_angle, planet1, planet2, at(sgn * L1), speed)
        out[f"idler{k}"] = out[f"idler{k}_shaft"] = idler
        out[f"planet{k}"] = out[f"planet{k}_shaft"] = planet
        out[f"arm{k}"] = out[f"beak{k}"] = arm
        out[f"_chi{k}"] = chi
        if duckbill is not None:
            # cam angle = the planet's turn on the carrier, beta(chi), and its Phi-derivatives
            gamma = law.phi(chi + math.pi) - omega
            out.update(_duckbill_motions(duckbill, design, case, arm, out["housing"], k,
                                         gamma, 1.0 - planet1, -planet2, speed))
    return out
