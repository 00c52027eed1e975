"""Forces through the duckbill over a cycle: every body moving on the arm, soil on the jaws,
the cam's contact (SPEC §1b; the model is described in :mod:`linkage.duckbill_spring`).

One degree of freedom relative to the arm, the lever angle alpha; the arm's motion is
prescribed by the carrier (:func:`linkage.planter_motions.planter_motions`).  Generalised forces on
alpha by virtual work, with absolute accelerations.  Units: m, kg, s, N (inputs in mm).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import perp, rotate
from linkage.planar_dynamics import MM, PlanarMotion, moving_in
from linkage.planter_motions import carrier_rate, planter_motions
from linkage.machine import GRAVITY
from linkage.soil import jaw_face_pressure
from linkage.soil_params import SoilParams, soil_preset

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign
    from linkage.planter_case import PlanterCase, PlanterDesign


# ------------------------------------------------------------------- bodies moving on the arm
@dataclass(frozen=True)
class RelPose:
    """A body's frame on the arm (mm, rad) and its first two derivatives in alpha."""
    theta: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    r: np.ndarray          # (K, 2)
    r1: np.ndarray
    r2: np.ndarray


def _angle(w, w1, w2):
    """Direction angle of w (..., 2) and its derivatives."""
    n2 = np.einsum("...i,...i->...", w, w)
    c1 = w[..., 0] * w1[..., 1] - w[..., 1] * w1[..., 0]
    c2 = w[..., 0] * w2[..., 1] - w[..., 1] * w2[..., 0]
    d1 = c1 / n2
    d2 = c2 / n2 - 2.0 * c1 * np.einsum("...i,...i->...", w, w1) / n2 ** 2
    return np.arctan2(w[..., 1], w[..., 0]), d1, d2


def drive_masses(duck: DuckbillDesign) -> dict:
    """Analytic mass properties (kg, mm, kg m^2 about the centroid) of the drive's bars:
    ``name -> (mass, centroid in the body frame (mm), inertia)``.  Flat bars of the drive's
    ``bar_width`` x ``bar_thickness``; the yoke a plate spanning its three pins."""
    dv = duck.drive
    s = dv.spec
    rho = s.density * 1e-9                          # kg/mm^3
    w, t = s.bar_width, s.bar_thickness

    def bar(length):
        m = rho * length * w * t
        return m, (0.5 * length, 0.0), m * ((length * MM) ** 2 + (w * MM) ** 2) / 12.0
    yw, yh = 2.0 * dv.b + w, dv.c + w
    my = rho * yw * yh * t
    out = {"follower_horn": bar(dv.r1), "rod": bar(dv.rod),
           "yoke": (my, (0.0, -0.5 * dv.c), my * ((yw * MM) ** 2 + (yh * MM) ** 2) / 12.0),
           "link_left": bar(dv.link), "link_right": bar(dv.link),
           "jaw_horn_left": bar(dv.r2), "jaw_horn_right": bar(dv.r2)}
    return out


def relative_poses(duck: DuckbillDesign, alpha: ArrayLike) -> dict:
    """Every duckbill body's frame on the arm against the lever angle ``alpha`` (K,):
    the follower, roller and jaws as :func:`export.parts.duckbill.duckbill_transforms` poses
    them, and the drive's horn, rod, yoke, links and jaw horns."""
    dv = duck.drive
    alpha = np.asarray(alpha, float)
    K = alpha.size
    zero, one = np.zeros(K), np.ones(K)
    z2 = np.zeros((K, 2))
    P = np.tile(np.asarray(duck.cam.pivot, float), (K, 1))
    u = np.stack([np.cos(alpha), np.sin(alpha)], axis=-1)
    lev = duck.cam.lever
    out = {"follower": RelPose(alpha, one, zero, P, z2, z2),
           "roller": RelPose(alpha, one, zero, P + lev * u, lev * perp(u), -lev * u)}
    out["roller_axle"] = out["roller"]                  # held in the lever, on the roller's axis
    A, A1, A2 = dv.horn_pin(alpha)
    out["follower_horn"] = RelPose(alpha + dv.horn_offset, one, zero, P, z2, z2)
    y, y1, y2 = dv.yoke(alpha)
    ey = dv.ey
    S, S1, S2 = dv.rod_pin(y), y1[:, None] * ey, y2[:, None] * ey
    th, t1, t2 = _angle(S - A, S1 - A1, S2 - A2)
    out["rod"] = RelPose(th, t1, t2, A, A1, A2)
    rot = dv.beak_rot
    T = np.asarray(dv.tip, float)

    def arm(p):           # beak-frame point / vector -> arm frame
        return rotate(p, np.full(K, rot))
    out["yoke"] = RelPose(np.full(K, rot), zero, zero, S, S1, S2)
    delta, dy1, dy2 = dv.jaw_of_yoke(y)
    d1 = dy1 * y1
    d2 = dy2 * y1 ** 2 + dy1 * y2
    Hp, Hd, Hdd = dv.jaw_horn_pin(delta)
    H1, H2 = Hd * d1[:, None], Hdd * (d1 ** 2)[:, None] + Hd * d2[:, None]
    Y = dv.link_pin(y)
    Y1 = np.stack([zero, y1], axis=-1)
    Y2 = np.stack([zero, y2], axis=-1)
    h = np.asarray(duck.jaws.hinge, float)
    for side, sg in (("left", 1.0), ("right", -1.0)):
        m = np.array([sg, 1.0])                     # the right side mirrors x
        lt, l1, l2 = _angle((Hp - Y) * m, (H1 - Y1) * m, (H2 - Y2) * m)
        out[f"link_{side}"] = RelPose(lt + rot, l1, l2, T + arm(Y * m), arm(Y1 * m), arm(Y2 * m))
        ht = dv.phi0 + delta if sg > 0 else math.pi - dv.phi0 - delta
        out[f"jaw_horn_{side}"] = RelPose(ht + rot, sg * d1, sg * d2,
                                          np.tile(T + arm(h[None] * m)[0], (K, 1)), z2, z2)
        # the jaw: beak frame turned by sg delta about its hinge (duckbill_transforms)
        hs = h * m
        Rh = rotate(hs, sg * delta)
        q, q1 = hs - Rh, -(sg * d1)[:, None] * perp(Rh)
        q2 = -(sg * d2)[:, None] * perp(Rh) + ((sg * d1) ** 2)[:, None] * Rh
        out[f"jaw_{side}"] = RelPose(rot + sg * delta, sg * d1, sg * d2, T + arm(q), arm(q1),
                                     arm(q2))
    return out


def _motion(arm: PlanarMotion, rp: RelPose, a1, a2, speed) -> PlanarMotion:
    """Absolute motion of a body on the arm; a1, a2: d alpha/dPhi, d2 alpha/dPhi2."""
    return moving_in(arm, rp.theta, rp.theta1 * a1, rp.theta2 * a1 ** 2 + rp.theta1 * a2,
                      rp.r * MM, rp.r1 * MM * a1[:, None],
                      (rp.r2 * (a1 ** 2)[:, None] + rp.r1 * a2[:, None]) * MM, speed)


# ------------------------------------------------------------------------------ the forces
@dataclass(frozen=True)
class DuckbillForces:
    """Generalised forces on the lever angle (N m) and what follows, branch 1, over ``Phi``."""
    Phi: np.ndarray
    alpha: np.ndarray
    alpha_rate: np.ndarray       # d alpha / d Phi
    swing: np.ndarray
    lever_arm: np.ndarray        # |n . dC/dalpha| (m): contact force -> moment
    q_inertia: np.ndarray        # at the design speed (scales with speed^2)
    q_gravity: np.ndarray
    q_soil: np.ndarray
    q_jaw_side: np.ndarray       # the part of the above on the yoke, links, jaws and horns
    normal: np.ndarray           # (K, 2) cam's outward normal at the roller, world frame
    contact_point: np.ndarray    # (K, 2) m, world
    roller_centre: np.ndarray    # (K, 2) m, world
    soil_forces: dict            # "jaw_left"/"jaw_right" -> ((K, 2) N resultant, (K, 2) m point)
    soil: SoilParams | None = None   # the model the soil forces come from ([soil])
    motions: dict = field(repr=False, default_factory=dict)
    partials: dict = field(repr=False, default_factory=dict)   # body -> dG/dalpha (K, 2) m
    inertia: dict = field(repr=False, default_factory=dict)    # body -> (mass, centroid, I)
    rod_dir: np.ndarray | None = None    # (K, 2) unit rod axis A -> S, world
    rod_gain: np.ndarray | None = None   # rod_dir . dS/dalpha (m)

    def contact_force(self, spring_torque: ArrayLike, speed_factor: float = 1.0) -> np.ndarray:
        """Roller-cam normal force (N; negative: the roller would leave the cam)."""
        return (spring_torque + self.q_soil + self.q_gravity
                + speed_factor ** 2 * self.q_inertia) / self.lever_arm

    def jump_speed_factor(self, spring_torque: ArrayLike) -> float:
        """Multiple of the design speed at which the contact force first reaches zero."""
        static = spring_torque + self.q_soil + self.q_gravity
        neg = self.q_inertia < 0
        if not np.any(neg):
            return float("inf")
        return float(np.sqrt(np.min(static[neg] / -self.q_inertia[neg])))


def jaw_soil(duck: DuckbillDesign, case: PlanterCase, arm: PlanarMotion, rp: dict,
             rate: np.ndarray, soil: SoilParams,
             width_mm: float, points: int = 24) -> dict:
    """Soil pressure on each jaw's buried outer face: (resultant N, point m) per jaw, world.

    The pressure is the soil model's (:func:`linkage.soil.jaw_face_pressure`, from ``[soil]``)
    at each point's depth and outward speed relative to the arm, ``rate`` (K,) being
    d alpha / dt (rad/s: the jaws open as alpha falls).  The face is straight, so its depth
    is linear along it, and so is the outward speed (the jaw turns rigidly on the arm).  The
    pressure has two kinks along the face: at the soil line (depth zero) and where the
    outward speed changes sign (the passive term switches on).  ``points`` Gauss points on
    each side of the speed's zero within the wetted part, so neither kink lies inside a
    rule's interval (a 24-point rule across the speed's zero was up to 1.3 % of the peak
    off in the cw sense and 9.7 % in the ccw: issue 25).
    """
    j = duck.jaws
    xg, wg = np.polynomial.legendre.leggauss(points)
    corner = np.array([0.5 * j.width, j.length])
    seg = float(np.hypot(*corner))
    n_in = np.array([-corner[1], corner[0]]) / seg        # left jaw's face, towards the axis
    K = arm.angle.size
    out = {}
    for side, sg in (("left", 1.0), ("right", -1.0)):
        pose = rp[f"jaw_{side}"]
        m = np.array([sg, 1.0])
        nl = n_in * m
        ang = arm.angle + pose.theta                                    # (K,)

        def world(local):          # (K, G, 2) mm in the jaw frame -> m, world
            return arm.origin[:, None, :] + rotate(pose.r[:, None, :] * MM, arm.angle[:, None]) \
                + rotate(local * MM, ang[:, None])
        ends = world(np.stack([np.zeros((K, 2)), np.tile(corner * m, (K, 1))], axis=1))
        z0, z1 = (case.soil_y - ends[:, 0, 1] / MM), (case.soil_y - ends[:, 1, 1] / MM)
        with np.errstate(divide="ignore", invalid="ignore"):
            cross_t = np.clip(np.where(z0 != z1, z0 / (z0 - z1), 0.0), 0.0, 1.0)
        ta = np.where(z0 > 0, 0.0, np.where(z1 > 0, cross_t, 0.0))
        tb = np.where(z1 > 0, 1.0, np.where(z0 > 0, cross_t, 0.0))
        out_arm = -rotate(np.broadcast_to(nl, (K, 2)), pose.theta)

        def outward_speed(local):  # (K, G, 2) mm, jaw frame -> (K, G) mm/s outward on the arm
            q = rotate(local, pose.theta[:, None])                       # arm frame
            dq = pose.r1[:, None, :] + pose.theta1[:, None, None] * perp(q)   # d/dalpha
            return np.einsum("kgi,ki->kg", dq, out_arm) * np.asarray(rate, float)[:, None]
        v0, v1 = outward_speed(np.stack([np.zeros((K, 2)), np.tile(corner * m, (K, 1))], axis=1)).T
        with np.errstate(divide="ignore", invalid="ignore"):
            t_zero = np.where(v0 * v1 < 0, v0 / (v0 - v1), tb)
        tm = np.clip(t_zero, ta, tb)
        # Gauss on [ta, tm] and [tm, tb] (one of them empty where the speed keeps its sign)
        half = 0.5 * (xg + 1.0)[None]
        t = np.concatenate([ta[:, None] + (tm - ta)[:, None] * half,
                            tm[:, None] + (tb - tm)[:, None] * half], axis=1)   # (K, 2G)
        wt = np.concatenate([(tm - ta)[:, None] * wg[None], (tb - tm)[:, None] * wg[None]], axis=1)
        local = t[..., None] * (corner * m)                              # (K, 2G, 2) jaw frame
        pw = world(local)                                                # (K, 2G, 2) m
        nw = rotate(np.broadcast_to(nl, (K, 2)), ang)                    # (K, 2)
        z = np.maximum(case.soil_y - pw[..., 1] / MM, 0.0)               # mm
        sigma = jaw_face_pressure(soil, z, outward_speed(local))          # N/mm^2
        f = sigma * width_mm * (0.5 * seg) * wt                          # N per Gauss point
        F = f.sum(axis=1)[:, None] * nw
        total = f.sum(axis=1)
        # centre of pressure (the tip where nothing is buried: the force is zero there)
        P = np.where((total > 0)[:, None],
                     (f[..., None] * pw).sum(axis=1) / np.where(total > 0, total, 1.0)[:, None],
                     ends[:, 0])
        out[f"jaw_{side}"] = (F, P)
    return out


def duckbill_forces(duck: DuckbillDesign, design: PlanterDesign, case: PlanterCase, inertia: dict,
                    *, carrier_rpm: float, Phi: ArrayLike,
                    width_mm: float, soil: SoilParams | None = None, k: int = 1,
                    gravity: float = GRAVITY) -> DuckbillForces:
    """Generalised forces on branch ``k``'s follower over carrier turns ``Phi`` (design speed).

    ``inertia``: body name -> BodyInertia (the follower, roller and jaws of branch k from the
    solids); the drive's bars from :func:`drive_masses`.  ``soil``: the ``[soil]`` model the
    beak works in (default the tilled sandy loam preset, as :func:`linkage.planter_loads.planter_loads`).
    """
    soil = soil if soil is not None else soil_preset("tilled sandy loam")
    speed = carrier_rate(case, carrier_rpm)          # dPhi/dt: negative for a cw carrier
    Phi = np.asarray(Phi, float)
    mo = planter_motions(design, case, Phi, speed, duck)
    arm = mo[f"arm{k}"]
    fol = mo[f"follower{k}"]
    alpha = fol.angle - arm.angle
    a1 = (fol.omega - arm.omega) / speed
    a2 = (fol.alpha - arm.alpha) / speed ** 2
    rp = relative_poses(duck, alpha)
    bodies = {}
    for name in ("follower", "roller", "roller_axle", "jaw_left", "jaw_right"):
        b = inertia.get(f"{name}{k}")
        if b is not None:
            bodies[name] = (b.mass, tuple(b.centroid), b.inertia)
    bodies.update(drive_masses(duck))
    q_in = np.zeros(Phi.size)
    q_g = np.zeros(Phi.size)
    q_side_in = np.zeros(Phi.size)
    motions, partials = {}, {}
    jaw_side = ("yoke", "link_left", "link_right", "jaw_left", "jaw_right", "jaw_horn_left",
                "jaw_horn_right")
    for name, (m, g, I) in bodies.items():
        pose = rp[name]
        motion = _motion(arm, pose, a1, a2, speed)
        motions[name] = motion
        _, _, acc = motion.point(g)
        rel = rotate(np.asarray(g, float), pose.theta)
        dG = rotate(pose.r1 + pose.theta1[:, None] * perp(rel), arm.angle) * MM
        partials[name] = dG
        qi = -(m * np.einsum("ij,ij->i", acc, dG) + I * motion.alpha * pose.theta1)
        qg = -m * gravity * dG[:, 1]
        q_in += qi
        q_g += qg
        if name in jaw_side:
            q_side_in += qi + qg
    # soil on the jaws: the face moves into the soil while the jaws open (alpha falling)
    on_jaws = jaw_soil(duck, case, arm, rp, a1 * speed, soil, width_mm)
    q_soil = np.zeros(Phi.size)
    for side in ("jaw_left", "jaw_right"):
        F, P = on_jaws[side]
        hinge_w = arm.origin + rotate(rp[side].r * MM, arm.angle)     # jaw frame origin
        # dP/dalpha of a point fixed in the jaw: r1 + theta1 J (P - origin)
        dP = rotate(rp[side].r1 * MM, arm.angle) + rp[side].theta1[:, None] * perp(P - hinge_w)
        q_soil += np.einsum("ij,ij->i", F, dP)
    # cam contact: outward normal of the pitch curve at the roller, plate (arm) frame
    gamma = law_gamma(duck, design, mo, k)
    Q, Qp, _ = duck.cam.pitch(gamma)
    t_plate = rotate(Qp, gamma)
    t_plate /= np.linalg.norm(t_plate, axis=1)[:, None]
    n_plate = np.stack([-t_plate[:, 1], t_plate[:, 0]], axis=-1)
    C = rp["roller"].r
    dC = rp["roller"].r1
    gain = np.einsum("ij,ij->i", n_plate, dC) * MM
    n_world = rotate(n_plate, arm.angle)
    Cw = arm.origin + rotate(C * MM, arm.angle)
    contact = Cw - duck.cam.roller_radius * MM * n_world
    A = arm.origin + rotate(rp["rod"].r * MM, arm.angle)
    S = arm.origin + rotate(rp["yoke"].r * MM, arm.angle)
    rod_dir = (S - A) / np.linalg.norm(S - A, axis=1)[:, None]
    dS = rotate(rp["yoke"].r1, arm.angle) * MM
    return DuckbillForces(Phi=Phi, alpha=alpha, alpha_rate=a1, swing=duck.cam.alpha_closed - alpha,
                          lever_arm=-gain, q_inertia=q_in, q_gravity=q_g, q_soil=q_soil,
                          q_jaw_side=q_side_in + q_soil, normal=n_world, contact_point=contact,
                          roller_centre=Cw, soil_forces=on_jaws, soil=soil, motions=motions, partials=partials,
                          inertia=bodies, rod_dir=rod_dir,
                          rod_gain=np.einsum("ij,ij->i", rod_dir, dS))


def law_gamma(duck: DuckbillDesign, design: PlanterDesign, mo: dict[str, Any], k: int
              ) -> np.ndarray:
    """Cam angle of branch ``k`` at the motions' samples."""
    law = design.law()
    chi = mo[f"_chi{k}"]
    return law.phi(chi + math.pi) - law.omega
