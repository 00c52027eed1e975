"""Loads of both mechanisms over a cycle: input torque by virtual work, mesh forces.

Every moving part is a planar rigid body with its mass, centroid (in the part's
own frame, the frames of :mod:`export.parts.assembly`) and moment of inertia about the
centroid (from the part solids and the material table, :mod:`export.parts.mass`).
With one degree of freedom q (the carrier turn or the crank angle) turning at
a constant rate q', the power balance (virtual work with d'Alembert's inertia
forces) gives the input torque

    T q' = sum_bodies (m a_G . v_G + I_G alpha omega)      inertia
         + sum_bodies m g v_Gy                             weight
         - sum_loads F . v_P                               soil, ...

Each term is kept as a *load power* (W), so the input power is their sum.

Loads (SPEC §4b):

- soil on the beak: :mod:`linkage.soil` (an axial term, tip bearing and side
  friction, and a lateral term, passive pressure on the beak's projected side, each
  regularised near zero speed) on the beak's wetted silhouette, acting at the centroid
  of its wetted area with the velocity of that point relative to the soil.
- the seedling: a point mass at the beak tip from the receiving point
  (target 3) down to the planting point (target 1), weight and inertia; on the
  picker one seedling per claw at the claw tip from the pick to the throw.
- gravity on every part (y up in both mechanisms' frames).

Mesh forces (planter): the planet group (planet gear, its shaft, arm, beak,
seedling, and the duckbill's follower, roller, jaws and drive; with its spring the cam's
push on the roller and the soil on the jaws are external forces on the group,
:mod:`linkage.duckbill_forces`) turns about its centre on the carrier; its moment balance about
the planet centre gives the torque the idler must apply, and with the local
pitch point, pitch tangent and pressure angle the normal tooth force.  The
idler's moment balance then gives the sun-idler mesh.  The force on a gear at
its pitch point P is F_n (sigma cos(alpha) t + sin(alpha) n_in): t the common
pitch tangent, n_in the pitch-curve normal toward the gear's own centre (the
separating component), sigma = +-1 the driving flank, chosen so the moment
about the centre has the sign the balance needs.  One tooth pair carries the
whole load (conservative; the contact ratio is not used).

Units inside: m, kg, s, N (inputs in mm are converted).  Pure math: no I/O.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from geargen.planar import cross2, perp, rotate
from linkage.machine import GRAVITY
from linkage.soil import beak_silhouette, beak_soil_force, soil_preset, wetted_area

MM = 1e-3


@dataclass(frozen=True)
class BodyInertia:
    """Mass properties of one part in its own frame.

    Attributes
    ----------
    name : part name (e.g. ``"planter.arm1"``).
    mass : kg.
    centroid : (x, y) in the part frame, mm.
    inertia : moment of inertia about the centroid, z axis, kg m^2.
    """

    name: str
    mass: float
    centroid: tuple
    inertia: float


@dataclass(frozen=True)
class PlanarMotion:
    """A body frame over K samples (SI): origin, its velocity and acceleration, angle rates."""

    origin: np.ndarray      # (K, 2) m
    v_origin: np.ndarray    # (K, 2) m/s
    a_origin: np.ndarray    # (K, 2) m/s^2
    angle: np.ndarray       # (K,) rad
    omega: np.ndarray       # (K,) rad/s
    alpha: np.ndarray       # (K,) rad/s^2

    def point(self, local_mm) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration (SI) of a point fixed in the body (mm, body frame)."""
        rel = rotate(np.asarray(local_mm, float) * MM, self.angle)
        normal = perp(rel)
        p = self.origin + rel
        v = self.v_origin + self.omega[:, None] * normal
        a = self.a_origin + self.alpha[:, None] * normal - (self.omega ** 2)[:, None] * rel
        return p, v, a


cross = cross2          # z component of a x b for (..., 2) arrays


def body_load_powers(body: BodyInertia, motion: PlanarMotion, gravity: float = GRAVITY):
    """(inertia power, weight power) of one body (W, arrays (K,))."""
    _, v, a = motion.point(body.centroid)
    inertia = body.mass * np.einsum("ij,ij->i", a, v) + body.inertia * motion.alpha * motion.omega
    weight = body.mass * gravity * v[:, 1]
    return inertia, weight



def bodies_load_powers(inertia: dict, motions: dict, gravity: float = GRAVITY) -> dict:
    """``inertia <name>`` and ``weight <name>`` power (W) of every body that has a motion."""
    powers = {}
    for name, body in sorted(inertia.items()):
        if name in motions:
            powers[f"inertia {name}"], powers[f"weight {name}"] = \
                body_load_powers(body, motions[name], gravity)
    return powers

def moment_demand(bodies, motions, about, gravity: float = GRAVITY):
    """Moment (N m) the joints must supply about the moving point ``about`` (K, 2) m.

    sum (I alpha + (G - about) x m a_G) - sum (G - about) x m g: the net external
    moment about a moving point equals the rate of angular momentum about it for
    bodies whose centroid accelerations are used (no assumption that ``about`` is fixed).
    """
    total = 0.0
    for body, mo in zip(bodies, motions):
        p, _, a = mo.point(body.centroid)
        r = p - about
        total = total + body.inertia * mo.alpha + body.mass * cross(r, a) \
            + body.mass * gravity * r[:, 0]          # minus r x (0, -m g) = + m g r_x
    return total


def mesh_force(torque, P, O, t, pressure_angle: float):
    """Normal tooth force on a gear (centre O) needing ``torque`` about O from its mate at P.

    Parameters
    ----------
    torque : (K,) N m, the moment the mesh must apply about O.
    P, O : (K, 2) m, pitch point and gear centre.
    t : (K, 2) unit common pitch tangent at P (either orientation).
    pressure_angle : rad.

    Returns
    -------
    F_n : (K,) N (>= 0), force : (K, 2) N on the gear, sigma : (K,) the flank (+-1).
    """
    r = P - O
    n_in = perp(t)
    n_in = np.where((np.einsum("ij,ij->i", n_in, -r) < 0)[:, None], -n_in, n_in)
    ca, sa = math.cos(pressure_angle), math.sin(pressure_angle)
    d_plus = ca * t + sa * n_in
    d_minus = -ca * t + sa * n_in
    m_plus, m_minus = cross(r, d_plus), cross(r, d_minus)
    use_plus = np.sign(m_plus) == np.sign(torque)
    arm = np.where(use_plus, m_plus, m_minus)
    d = np.where(use_plus[:, None], d_plus, d_minus)
    F_n = np.where(torque == 0, 0.0, torque / arm)
    return F_n, F_n[:, None] * d, np.where(use_plus, 1.0, -1.0)


# ------------------------------------------------------------------------------ planter
@dataclass(frozen=True)
class MeshLoad:
    """One gear mesh over the cycle (arrays (K,)).

    ``driven`` is the gear whose balance gave the torque (the planet or the
    idler); ``param_*`` are the law parameters chi of the contact on each gear's
    pitch curve (sun-shaped gears: the sun pitch curve at that chi; idlers: the
    idler pitch curve at that chi), for the strength rating.
    """

    name: str
    driven: str
    mate: str
    torque: np.ndarray          # on the driven gear about its centre, N m
    F_n: np.ndarray             # normal tooth force, N
    force: np.ndarray           # (K, 2) on the driven gear, N
    point: np.ndarray           # (K, 2) pitch point, m
    param_sun: np.ndarray       # chi of the contact on the sun-shaped gear
    param_idler: np.ndarray     # chi of the contact on the idler


@dataclass(frozen=True)
class PlanterLoads:
    """Loads over one carrier turn at a constant carrier speed.

    ``Phi`` is the carrier's position (rad from target 1, counter-clockwise positive, the
    angle of :mod:`linkage.planter`), whichever way it turns: for a carrier turning ``cw``
    time runs against it.  ``torque`` is the input torque in the carrier's own turning sense
    (positive: the drive pushes), ``power`` = ``torque`` x ``carrier_speed``.
    """

    Phi: np.ndarray                 # (K,) rad
    carrier_speed: float            # rad/s, the magnitude
    torque: np.ndarray              # input torque on the carrier (its turning sense), N m
    power: np.ndarray               # W
    load_powers: dict               # name -> (K,) W; their sum is ``power``
    meshes: tuple                   # MeshLoad x 4
    soil_force: np.ndarray          # (K, 2) N on beak 1 (branch 2 is this at Phi + pi)
    soil: object = field(repr=False, default=None)            # linkage.soil.SoilForce, beak 1
    motions: dict = field(repr=False, default_factory=dict)   # part name -> PlanarMotion
    tips: dict = field(repr=False, default_factory=dict)      # "beak1"/"beak2" -> (p, v, a)
    #: with the duckbill's spring: branch -> (DuckbillForces, cam contact force N (K,))
    duckbill: dict = field(repr=False, default_factory=dict)
    sense: int = 1                  # +1: the carrier turns ccw (time runs with Phi), -1: cw


def carrier_sense(case) -> int:
    """+1 where the case's carrier turns ccw (time runs with Phi and chi), -1 for cw
    (``case.carrier_sense``, linkage.process; a case without one turns ccw)."""
    from linkage.process import sense_sign
    return sense_sign(getattr(case, "carrier_sense", "ccw"))


def carrier_rate(case, carrier_rpm: float) -> float:
    """The carrier's signed turning rate dPhi/dt (rad/s) at ``carrier_rpm``: velocities are
    dX/dPhi times it, accelerations d2X/dPhi2 times its square (so the inertia forces do not
    depend on the sense; the soil's velocity and every power do)."""
    return carrier_sense(case) * carrier_rpm * 2 * math.pi / 60.0


def _frame(angle, d1, d2, origin_fn, speed):
    """PlanarMotion from an angle and its q-derivatives, origin (and derivatives) in m."""
    o, do, ddo = origin_fn
    return PlanarMotion(origin=o, v_origin=do * speed, a_origin=ddo * speed ** 2,
                        angle=angle, omega=d1 * speed, alpha=d2 * speed ** 2)


def _moving_in(parent: PlanarMotion, rel, rel1, rel2, r, r1, r2, speed: float) -> PlanarMotion:
    """A body moving in ``parent``: its angle there ``rel`` and origin ``r`` (m, parent
    frame), with their first and second derivatives with respect to the carrier turn."""
    R, Rd, Rdd = (rotate(v, parent.angle) for v in (r, r1, r2))
    Rd, Rdd = Rd * speed, Rdd * speed ** 2
    w, al = parent.omega[:, None], parent.alpha[:, None]
    return PlanarMotion(origin=parent.origin + R,
                        v_origin=parent.v_origin + w * perp(R) + Rd,
                        a_origin=(parent.a_origin + al * perp(R) - w ** 2 * R
                                  + 2 * w * perp(Rd) + Rdd),
                        angle=parent.angle + rel, omega=parent.omega + rel1 * speed,
                        alpha=parent.alpha + rel2 * speed ** 2)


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
    out[f"planter.cam{k}"] = _moving_in(housing, rel * ones, zero, zero, centre, 0 * centre,
                                        0 * centre, speed)
    P = np.tile(np.asarray(duck.cam.pivot, float) * MM, (K, 1))
    out[f"planter.follower{k}"] = _moving_in(arm, a, al1, al2, P, 0 * P, 0 * P, speed)
    u = np.stack([np.cos(a), np.sin(a)], axis=-1)
    lev = duck.cam.lever * MM
    C, C1 = P + lev * u, lev * al1[:, None] * perp(u)
    C2 = lev * (al2[:, None] * perp(u) - (al1 ** 2)[:, None] * u)
    out[f"planter.roller{k}"] = out[f"planter.roller_axle{k}"] = \
        _moving_in(arm, a, al1, al2, C, C1, C2, speed)       # the axle is held in the lever
    # held on the arm: the follower's pivot pin, the fixing plates and the stub hinge pins
    out[f"planter.pivot_pin{k}"] = _moving_in(arm, zero, zero, zero, P, 0 * P, 0 * P, speed)
    # jaws: turned by delta about their hinge h in the beak frame (tip at (L2, 0) on the arm)
    d0, j1, j2 = duck.drive.jaw_angle(a)                     # the drive: delta(alpha)
    d1, d2 = j1 * al1, j2 * al1 ** 2 + j1 * al2
    beak_rot = math.radians(case.beak.attitude - design.psi_b) + 0.5 * math.pi
    e, H = duck.jaws.hinge
    tip = np.tile([design.L2 * MM, 0.0], (K, 1))
    beak = _moving_in(arm, beak_rot * ones, zero, zero, tip, 0 * tip, 0 * tip, speed)
    out[f"planter.fixing_plate_back{k}"] = out[f"planter.fixing_plate_front{k}"] = beak
    for side, s in (("left", 1.0), ("right", -1.0)):
        at = tip + rotate(np.array([s * e, H]) * MM, beak_rot)
        pin = _moving_in(arm, beak_rot * ones, zero, zero, at, 0 * at, 0 * at, speed)
        out[f"planter.hinge_pin_{side}_back{k}"] = out[f"planter.hinge_pin_{side}_front{k}"] = pin
    for name, s in (("jaw_left", 1.0), ("jaw_right", -1.0)):
        h = np.array([s * e, H]) * MM
        Rh = rotate(h, s * d0)                                 # R(s delta) h
        q = h - Rh
        q1 = -(s * d1)[:, None] * perp(Rh)
        q2 = -(s * d2)[:, None] * perp(Rh) + ((s * d1) ** 2)[:, None] * Rh
        r = np.array([design.L2 * MM, 0.0]) + rotate(q, beak_rot)
        out[f"planter.{name}{k}"] = _moving_in(arm, beak_rot + s * d0, s * d1, s * d2, r,
                                              rotate(q1, beak_rot), rotate(q2, beak_rot), speed)
    return out


def planter_motions(design, case, Phi, speed: float, duckbill=None):
    """Planar motions of the planter's moving parts (assembly frames) at carrier turns Phi,
    the carrier turning at ``speed`` = dPhi/dt (rad/s; negative when it turns cw,
    :func:`carrier_rate`).

    Returns a dict part name -> PlanarMotion, with names as in
    :mod:`export.parts.planter`; the sun and the frame do not move.  With a
    ``duckbill`` (linkage.duckbill.DuckbillDesign) its cam, follower, roller and
    jaws too, the jaws opening by the cam.
    """
    law = design.law()
    a = design.center_distance * MM
    L1 = design.L1 * MM
    from linkage.planter import DesignBatch, hinge_A0
    A0 = hinge_A0(DesignBatch.of(design), case.planting_point)[0] * MM
    Phi = np.asarray(Phi, float)
    K = Phi.size
    c = math.radians(design.psi_a) + Phi
    u = np.stack([np.cos(c), np.sin(c)], axis=-1)
    n = perp(u)
    zero = np.zeros((K, 2))

    def at(s):        # origin A0 + s u(c) and its Phi-derivatives
        return A0 + s * u, s * n, -s * u

    out = {"planter.housing": _frame(c, np.ones(K), np.zeros(K), (A0 + zero, zero, zero), speed)}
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
        out[f"planter.idler{k}"] = out[f"planter.idler{k}_shaft"] = idler
        out[f"planter.planet{k}"] = out[f"planter.planet{k}_shaft"] = planet
        out[f"planter.arm{k}"] = out[f"planter.beak{k}"] = arm
        out[f"_chi{k}"] = chi
        if duckbill is not None:
            # cam angle = the planet's turn on the carrier, beta(chi), and its Phi-derivatives
            gamma = law.phi(chi + math.pi) - omega
            out.update(_duckbill_motions(duckbill, design, case, arm, out["planter.housing"], k,
                                         gamma, 1.0 - planet1, -planet2, speed))
    return out


#: Bodies turning with the planet (the duckbill's follower, roller and jaws move on the
#: arm; with the spring given, the cam's reaction on the roller and the drive's bars enter
#: the planet's moment balance too, see _duckbill_moment; without it they are left out).
PLANET_GROUP = ("planet{k}", "planet{k}_shaft", "arm{k}", "beak{k}", "follower{k}", "roller{k}",
                "jaw_left{k}", "jaw_right{k}", "roller_axle{k}", "pivot_pin{k}",
                "fixing_plate_back{k}", "fixing_plate_front{k}", "hinge_pin_left_back{k}",
                "hinge_pin_right_back{k}", "hinge_pin_left_front{k}", "hinge_pin_right_front{k}")
IDLER_GROUP = ("idler{k}", "idler{k}_shaft")


def planter_loads(design, case, inertia: dict, *, carrier_rpm: float, samples: int = 720,
                  soil=None, beak_width: float = 45.0,
                  seedling_mass: float = 0.03, receive_target: int = 3,
                  pressure_angle: float = math.radians(20.0), gravity: float = GRAVITY,
                  Phi=None, duckbill=None, spring=None) -> PlanterLoads:
    """Input torque, load powers and the four mesh forces of the planter over a carrier turn.

    Parameters
    ----------
    design, case : linkage.planter.PlanterDesign, PlanterCase
    inertia : dict part name -> BodyInertia (moving parts; missing parts are massless).
    carrier_rpm : carrier speed (r/min, from the speed chain).
    soil : linkage.soil.SoilParams (default: the tilled sandy loam preset).
    beak_width : beak width across the row (mm).
    seedling_mass : kg, carried from ``receive_target`` to target 1 (in time: with chi for a
        ccw carrier, against it for cw).
    Phi : optional carrier turns (rad); default ``samples`` over [0, 2 pi).
    spring : optional (linkage.duckbill_spring.TorsionSpring, SpringSpec) with ``duckbill``:
        the duckbill's drive bars, its spring, the soil on its jaws and the cam's reaction
        on the roller join the power balance and the planet group's moment balance.
    """
    sense = carrier_sense(case)
    rate = carrier_rate(case, carrier_rpm)
    speed = abs(rate)
    if Phi is None:
        Phi = 2 * math.pi * np.arange(samples) / samples
    Phi = np.asarray(Phi, float)
    mo = planter_motions(design, case, Phi, rate, duckbill)
    law = design.law()
    d = np.asarray(case.travel_direction, float)
    d = d / np.linalg.norm(d)
    # soil frame minus machine frame: R + S0 Phi / (2 pi) d is the soil-frame point
    v_travel = d * case.S0 * MM / (2 * math.pi) * rate
    chi_receive = math.radians(design.chi[receive_target - 2]) if receive_target >= 2 else 0.0
    tau_receive = (sense * chi_receive) % (2 * math.pi)      # idler turn after target 1 in time
    powers = bodies_load_powers(inertia, mo, gravity)
    if soil is None:
        soil = soil_preset("tilled sandy loam")
    beak_rot = math.radians(case.beak.attitude - design.psi_b) + 0.5 * math.pi
    sil = np.array([design.L2, 0.0]) + rotate(beak_silhouette(case.beak.width, case.beak.length),
                                              beak_rot)                 # arm frame, mm
    tips, soil_force, soil_point, seedling_bodies = {}, {}, {}, {}
    soil_terms = None
    for k in (1, 2):
        arm = mo[f"planter.arm{k}"]
        p, v, acc = arm.point((design.L2, 0.0))
        tips[f"beak{k}"] = (p, v, acc)
        poly = (arm.origin[:, None, :] / MM + rotate(sil[None], arm.angle[:, None]))
        axis = rotate(np.array([0.0, -1.0]), arm.angle + beak_rot)
        # the wetted centroid and its velocity as a point of the beak
        wet = wetted_area(poly, case.soil_y, axis)
        v_c = arm.v_origin + arm.omega[:, None] * perp(wet.centroid * MM - arm.origin)
        sf = beak_soil_force(soil, wet, axis, (v_c + v_travel) / MM, case.soil_y, beak_width)
        soil_force[k], soil_point[k] = sf.force, sf.point * MM
        if k == 1:
            soil_terms = sf
        powers[f"soil beak{k}"] = -np.einsum("ij,ij->i", sf.force, v_c)
        tau = np.mod(sense * mo[f"_chi{k}"], 2 * math.pi)
        carried = (tau >= tau_receive).astype(float) if seedling_mass > 0 else np.zeros_like(tau)
        m = seedling_mass * carried
        powers[f"seedling beak{k}"] = m * (np.einsum("ij,ij->i", acc, v) + gravity * v[:, 1])
        seedling_bodies[k] = m
    duck_forces = {}
    if duckbill is not None and spring is not None:
        duck_forces = _duckbill_terms(design, case, inertia, duckbill, spring, Phi, carrier_rpm,
                                      beak_width, gravity, powers, soil)
    power = sum(powers.values())
    torque = power / speed                    # in the carrier's turning sense

    # ---- mesh forces: planet group about its centre, then the idler about its centre
    meshes = []
    ca = np.stack([np.cos(math.radians(design.psi_a) + Phi),
                   np.sin(math.radians(design.psi_a) + Phi)], axis=-1)
    a = design.center_distance
    A0 = mo["planter.housing"].origin
    for k in (1, 2):
        sgn = 1.0 if k == 1 else -1.0
        u = sgn * ca                              # carrier direction of branch k
        chi = mo[f"_chi{k}"]
        planet_mo = mo[f"planter.planet{k}"]
        Op = planet_mo.origin
        Oi = mo[f"planter.idler{k}"].origin
        names = [n.format(k=k) for n in PLANET_GROUP]
        bodies = [inertia[f"planter.{n}"] for n in names if f"planter.{n}" in inertia]
        motions = [mo[f"planter.{n}"] for n in names if f"planter.{n}" in inertia]
        tau_p = moment_demand(bodies, motions, Op, gravity)
        p_tip, _, a_tip = tips[f"beak{k}"]
        r_tip = p_tip - Op
        m_s = seedling_bodies[k]
        tau_p = tau_p + m_s * cross(r_tip, a_tip) + m_s * gravity * r_tip[:, 0] \
            - cross(soil_point[k] - Op, soil_force[k])
        if k in duck_forces:
            tau_p = tau_p + _duckbill_moment(duck_forces[k], inertia, Op, gravity, k)
        # planet-idler pitch point: planet's pitch radius at law parameter chi + pi
        i_p, di_p = law.ratio(chi + math.pi), law.derivative(chi + math.pi, 2)
        r_p = a / (1 + i_p) * MM
        dr_p = -a * di_p / ((1 + i_p) ** 2 * i_p) * MM          # d r / d theta (planet body)
        e_pi = -u                                                 # planet -> idler
        P_pi = Op + r_p[:, None] * e_pi
        t_pi = dr_p[:, None] * e_pi + r_p[:, None] * perp(e_pi)
        t_pi /= np.linalg.norm(t_pi, axis=1)[:, None]
        Fn, f_on_planet, _ = mesh_force(tau_p, P_pi, Op, t_pi, pressure_angle)
        meshes.append(MeshLoad(name=f"idler{k}-planet{k}", driven=f"planet{k}",
                               mate=f"idler{k}", torque=tau_p, F_n=Fn, force=f_on_planet,
                               point=P_pi, param_sun=chi + math.pi, param_idler=chi + math.pi))
        # idler: needs the sun's moment against the planet's reaction
        names = [n.format(k=k) for n in IDLER_GROUP]
        bodies = [inertia[f"planter.{n}"] for n in names if f"planter.{n}" in inertia]
        motions = [mo[f"planter.{n}"] for n in names if f"planter.{n}" in inertia]
        tau_i = moment_demand(bodies, motions, Oi, gravity) + cross(P_pi - Oi, f_on_planet)
        i_s, di_s = law.ratio(chi), law.derivative(chi, 2)
        r_s = a / (1 + i_s) * MM
        dr_s = -a * di_s / ((1 + i_s) ** 2 * i_s) * MM
        P_si = A0 + r_s[:, None] * u
        t_si = dr_s[:, None] * u + r_s[:, None] * perp(u)
        t_si /= np.linalg.norm(t_si, axis=1)[:, None]
        Fn, f_on_idler, _ = mesh_force(tau_i, P_si, Oi, t_si, pressure_angle)
        meshes.append(MeshLoad(name=f"sun-idler{k}", driven=f"idler{k}", mate="sun",
                               torque=tau_i, F_n=Fn, force=f_on_idler, point=P_si,
                               param_sun=chi, param_idler=chi))
    return PlanterLoads(Phi=Phi, carrier_speed=speed, torque=torque, power=power,
                        load_powers=powers, meshes=tuple(meshes), soil_force=soil_force[1], soil=soil_terms,
                        motions=mo, tips=tips, duckbill=duck_forces, sense=sense)


def _duckbill_terms(design, case, inertia, duck, spring, Phi, rpm, width, gravity, powers, soil):
    """Add the duckbill's drive bars, spring and soil on the jaws to ``powers``; per branch
    (forces, cam contact force)."""
    from linkage.duckbill_forces import duckbill_forces       # it builds on this module
    sp, spec = spring
    rate = carrier_rate(case, rpm)
    out = {}
    for k in (1, 2):
        f = duckbill_forces(duck, design, case, inertia, carrier_rpm=rpm, Phi=Phi,
                            width_mm=width, soil=soil, k=k, gravity=gravity)
        M = sp.torque(f.swing) * MM
        for name, (m, c, I) in f.inertia.items():
            if f"planter.{name}{k}" in inertia:
                continue                     # a part with its solid: already in the balance
            b = BodyInertia(f"planter.{name}{k}", m, c, I)
            powers[f"inertia planter.{name}{k}"], powers[f"weight planter.{name}{k}"] = \
                body_load_powers(b, f.motions[name], gravity)
        # the spring winds as the follower swings out (alpha falls): dE/dt = -M alpha'
        powers[f"spring duckbill{k}"] = -M * f.alpha_rate * rate
        soil_p = np.zeros(Phi.size)
        for side in ("jaw_left", "jaw_right"):
            F, P = f.soil_forces[side]
            jm = f.motions[side]
            v = jm.v_origin + jm.omega[:, None] * perp(P - jm.origin)
            soil_p -= np.einsum("ij,ij->i", F, v)
        powers[f"soil jaws{k}"] = soil_p
        out[k] = (f, f.contact_force(M))
    return out


def _duckbill_moment(term, inertia, Op, gravity, k):
    """The duckbill's share of the planet group's moment demand about its centre ``Op``:
    the drive bars' inertia and weight, less the cam's push on the roller and the soil on
    the jaws (external to the group; the spring and the rod are internal)."""
    f, Fc = term
    bodies, motions = [], []
    for name, (m, c, I) in f.inertia.items():
        if f"planter.{name}{k}" in inertia:
            continue
        bodies.append(BodyInertia(name, m, c, I))
        motions.append(f.motions[name])
    tau = moment_demand(bodies, motions, Op, gravity) if bodies else 0.0
    tau = tau - cross(f.contact_point - Op, Fc[:, None] * f.normal)
    for side in ("jaw_left", "jaw_right"):
        F, P = f.soil_forces[side]
        tau = tau - cross(P - Op, F)
    return tau


# ------------------------------------------------------------------------------- picker
@dataclass(frozen=True)
class PickerLoads:
    """Loads over one crank turn from the throw at the design's crank speed."""

    crank_angle: np.ndarray         # (K,) absolute delta1, rad
    t: np.ndarray                   # (K,) s since the throw
    omega1: float
    torque: np.ndarray              # N m on the crank (sign of omega1 = driving)
    power: np.ndarray               # W
    load_powers: dict
    motions: dict = field(repr=False, default_factory=dict)


def picker_motions(design, mo) -> dict:
    """Planar motions of the picker's moving parts (assembly frames) from a PickerMotion."""
    K = mo.delta1.size
    zero = np.zeros((K, 2))

    def body(origin, v, a, angle, w, e):
        return PlanarMotion(origin=origin * MM, v_origin=v * MM, a_origin=a * MM,
                            angle=angle, omega=w, alpha=e)

    u3 = np.stack([np.cos(mo.delta3), np.sin(mo.delta3)], axis=-1)
    u5 = np.stack([np.cos(mo.delta5), np.sin(mo.delta5)], axis=-1)
    vC = design.c * mo.omega3[:, None] * perp(u3)
    aC = design.c * (mo.eps3[:, None] * perp(u3) - (mo.omega3 ** 2)[:, None] * u3)
    vE = design.e * mo.omega5[:, None] * perp(u5)
    aE = design.e * (mo.eps5[:, None] * perp(u5) - (mo.omega5 ** 2)[:, None] * u5)
    rail = body(mo.E, vE, aE, mo.delta6, mo.omega6, mo.eps6)
    u1 = np.stack([np.cos(mo.delta1), np.sin(mo.delta1)], axis=-1)
    vB = design.a * mo.omega1[:, None] * perp(u1)
    aB = design.a * (mo.eps1[:, None] * perp(u1) - (mo.omega1 ** 2)[:, None] * u1)
    # the moving joints' pins: frames on their axes, turning with the part that holds them
    # (B: crank; C, E: rocker)
    return {"picker.crank": body(mo.A, zero, zero, mo.delta1, mo.omega1, mo.eps1),
            "picker.pin_B": body(mo.B, vB, aB, mo.delta1, mo.omega1, mo.eps1),
            "picker.coupler": body(mo.C, vC, aC, mo.delta2, mo.omega2, mo.eps2),
            "picker.rocker": body(mo.D, zero, zero, mo.delta3, mo.omega3, mo.eps3),
            "picker.pin_C": body(mo.C, vC, aC, mo.delta3, mo.omega3, mo.eps3),
            "picker.pin_E": body(mo.E, vE, aE, mo.delta3, mo.omega3, mo.eps3),
            "picker.rail": rail, "picker.claw_bar": rail, "picker.claws": rail,
            "picker.block": body(mo.F, zero, zero, mo.delta6, mo.omega6, mo.eps6)}


def seedling_carried(design, t) -> np.ndarray:
    """1 where the claws hold seedlings: from the pick to the throw (t from the throw, s)."""
    tc = np.mod(np.asarray(t, float), design.period)
    return (tc >= design.pick_time - 1e-12).astype(float)


def picker_loads(design, inertia: dict, *, samples: int = 720, seedling_mass: float = 0.03,
                 gravity: float = GRAVITY, crank_angles=None) -> PickerLoads:
    """Crank torque and load powers over a crank turn (virtual work), seedlings from pick to throw."""
    from linkage.picker import picker_kinematics
    sgn = 1.0 if design.omega1 > 0 else -1.0
    if crank_angles is None:
        crank_angles = design.crank_throw + sgn * 2 * math.pi * np.arange(samples) / samples
    mo = picker_kinematics(design, np.asarray(crank_angles, float))
    motions = picker_motions(design, mo)
    powers = bodies_load_powers(inertia, motions, gravity)
    m = design.claws * seedling_mass * seedling_carried(design, mo.t)
    vG, aG = mo.vG * MM, mo.aG * MM
    powers["seedlings"] = m * (np.einsum("ij,ij->i", aG, vG) + gravity * vG[:, 1])
    power = sum(powers.values()) if powers else np.zeros(mo.delta1.size)
    return PickerLoads(crank_angle=mo.delta1, t=mo.t, omega1=design.omega1,
                       torque=power / design.omega1, power=power, load_powers=powers,
                       motions=motions)
