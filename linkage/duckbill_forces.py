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
from linkage.planar_dynamics import MM, PlanarMotion
from linkage.duckbill_poses import body_poses, drive_poses, motion_on_arm, relative_poses
from linkage.planter_motions import carrier_rate, planter_motions
from linkage.machine import GRAVITY
from linkage.soil import jaw_face_pressure
from linkage.soil_params import SoilParams, soil_preset

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign
    from linkage.planter_case import PlanterCase, PlanterDesign


# ------------------------------------------------------------------- bodies moving on the arm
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
    solids, and the drive's rod, yoke, links and pins when the model has them as parts);
    without the drive's parts its bars from :func:`drive_masses`.  ``soil``: the ``[soil]`` model the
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
    # the drive's parts from their solids where the model has them (the horns are then lobes
    # of the lever and the jaws), else its bars' analytic masses
    solids = [n for n in drive_poses(duck, alpha[:1]) if f"{n}{k}" in inertia]
    if solids:
        rp = body_poses(duck, alpha)
        for name in solids:
            b = inertia[f"{name}{k}"]
            bodies[name] = (b.mass, tuple(b.centroid), b.inertia)
    else:
        bodies.update(drive_masses(duck))
    q_in = np.zeros(Phi.size)
    q_g = np.zeros(Phi.size)
    q_side_in = np.zeros(Phi.size)
    motions, partials = {}, {}
    # what the rod drives: the yoke and everything it carries, the links, the jaws
    jaw_side = ("yoke", "link_left", "link_right", "jaw_left", "jaw_right", "jaw_horn_left",
                "jaw_horn_right", "rod_pin", "link_pin_left", "link_pin_right", "guide_stud_left",
                "guide_stud_right", "jaw_horn_pin_left", "jaw_horn_pin_right")
    for name, (m, g, I) in bodies.items():
        pose = rp[name]
        motion = motion_on_arm(arm, pose, a1, a2, speed)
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
    # the drive's joints' frames, for the pin forces, also where their mass is in a solid
    for name in ("follower_horn", "jaw_horn_left", "jaw_horn_right", "link_left", "link_right"):
        if name not in motions:
            motions[name] = motion_on_arm(arm, rp[name], a1, a2, speed)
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
