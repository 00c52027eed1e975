"""Loads of the planter over a carrier turn: input torque by virtual work, mesh forces.

The power balance of :mod:`linkage.planar_dynamics` over the planter's motions
(:mod:`linkage.planter_motions`) gives the input torque on the carrier.

Loads (SPEC §4b):

- soil on the beak: :mod:`linkage.soil` (an axial term, tip bearing and side
  friction, and a lateral term, passive pressure on the beak's projected side, each
  regularised near zero speed) on the beak's wetted silhouette, acting at the centroid
  of its wetted area with the velocity of that point relative to the soil.
- the seedling: a point mass at the beak tip from the receiving point
  (target 3) down to the planting point (target 1), weight and inertia; on the
  picker (:mod:`linkage.picker_loads`) one seedling per claw at the claw tip.
- gravity on every part (y up in both mechanisms' frames).

Mesh forces: the planet group (planet gear, its shaft, arm, beak,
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
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import perp, rotate
from linkage.duckbill_forces import duckbill_forces
from linkage.machine import GRAVITY
from linkage.planar_dynamics import (MM, BodyInertia, body_load_powers, bodies_load_powers, cross,
                                     mesh_force, moment_demand)
from linkage.planter_motions import carrier_rate, carrier_sense, planter_motions
from linkage.soil import beak_silhouette, beak_soil_force, wetted_area
from linkage.soil_params import SoilParams, soil_preset

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign
    from linkage.duckbill_spring import TorsionSpring
    from linkage.planter_case import PlanterCase, PlanterDesign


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
    motions: dict = field(repr=False, default_factory=dict)   # body name -> PlanarMotion
    tips: dict = field(repr=False, default_factory=dict)      # "beak1"/"beak2" -> (p, v, a)
    #: with the duckbill's spring: branch -> (DuckbillForces, cam contact force N (K,))
    duckbill: dict = field(repr=False, default_factory=dict)
    sense: int = 1                  # +1: the carrier turns ccw (time runs with Phi), -1: cw


#: Bodies turning with the planet (the duckbill's follower, roller and jaws move on the
#: arm; with the spring given, the cam's reaction on the roller and the drive's bars enter
#: the planet's moment balance too, see _duckbill_moment; without it they are left out).
PLANET_GROUP = ("planet{k}", "planet{k}_shaft", "arm{k}", "beak{k}", "follower{k}", "roller{k}",
                "jaw_left{k}", "jaw_right{k}", "roller_axle{k}", "pivot_pin{k}", "return_spring{k}",
                "fixing_plate_back{k}", "fixing_plate_front{k}", "hinge_pin_left_back{k}",
                "hinge_pin_right_back{k}", "hinge_pin_left_front{k}", "hinge_pin_right_front{k}",
                "push_rod{k}", "yoke{k}", "link_left{k}", "link_right{k}", "horn_pin{k}",
                "rod_pin{k}", "link_pin_left{k}", "link_pin_right{k}", "guide_stud_left{k}",
                "guide_stud_right{k}", "jaw_horn_pin_left{k}", "jaw_horn_pin_right{k}")
IDLER_GROUP = ("idler{k}", "idler{k}_shaft")


def planter_loads(design: PlanterDesign, case: PlanterCase, inertia: dict, *, carrier_rpm: float,
                  samples: int = 720, soil: SoilParams | None = None, beak_width: float = 45.0,
                  seedling_mass: float = 0.03, receive_target: int = 3,
                  pressure_angle: float = math.radians(20.0), gravity: float = GRAVITY,
                  Phi: ArrayLike | None = None, duckbill: DuckbillDesign | None = None,
                  spring: TorsionSpring | None = None) -> PlanterLoads:
    """Input torque, load powers and the four mesh forces of the planter over a carrier turn.

    Parameters
    ----------
    design, case : linkage.planter_case.PlanterDesign, PlanterCase
    inertia : dict body name -> BodyInertia (moving bodies, named as
        :func:`linkage.planter_motions.planter_motions` keys them; missing ones are massless).
    carrier_rpm : carrier speed (r/min, from the speed chain).
    soil : linkage.soil_params.SoilParams (default: the tilled sandy loam preset).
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
        arm = mo[f"arm{k}"]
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
    power = sum(powers.values(), np.zeros(Phi.size))     # (0.0 + the first: its bits)
    torque = power / speed                    # in the carrier's turning sense

    # ---- mesh forces: planet group about its centre, then the idler about its centre
    meshes = []
    ca = np.stack([np.cos(math.radians(design.psi_a) + Phi),
                   np.sin(math.radians(design.psi_a) + Phi)], axis=-1)
    a = design.center_distance
    A0 = mo["housing"].origin
    for k in (1, 2):
        sgn = 1.0 if k == 1 else -1.0
        u = sgn * ca                              # carrier direction of branch k
        chi = mo[f"_chi{k}"]
        planet_mo = mo[f"planet{k}"]
        Op = planet_mo.origin
        Oi = mo[f"idler{k}"].origin
        names = [n.format(k=k) for n in PLANET_GROUP]
        bodies = [inertia[n] for n in names if n in inertia]
        motions = [mo[n] for n in names if n in inertia]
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
        bodies = [inertia[n] for n in names if n in inertia]
        motions = [mo[n] for n in names if n in inertia]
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
    sp, spec = spring
    rate = carrier_rate(case, rpm)
    out = {}
    for k in (1, 2):
        f = duckbill_forces(duck, design, case, inertia, carrier_rpm=rpm, Phi=Phi,
                            width_mm=width, soil=soil, k=k, gravity=gravity)
        M = sp.torque(f.swing) * MM
        for name, (m, c, I) in f.inertia.items():
            if f"{name}{k}" in inertia:
                continue                     # a part with its solid: already in the balance
            b = BodyInertia(f"{name}{k}", m, c, I)
            powers[f"inertia {name}{k}"], powers[f"weight {name}{k}"] = \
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
        if f"{name}{k}" in inertia:
            continue
        bodies.append(BodyInertia(name, m, c, I))
        motions.append(f.motions[name])
    tau = moment_demand(bodies, motions, Op, gravity) if bodies else 0.0
    tau = tau - cross(f.contact_point - Op, Fc[:, None] * f.normal)
    for side in ("jaw_left", "jaw_right"):
        F, P = f.soil_forces[side]
        tau = tau - cross(P - Op, F)
    return tau
