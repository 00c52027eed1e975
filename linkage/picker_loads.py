"""Loads of the picker over a crank turn: crank torque by virtual work.

The picker's moving parts (crank, coupler, rocker, the rail with its claws, the
block and the moving joints' pins) as planar rigid bodies
(:mod:`linkage.planar_dynamics`), from the crank-rocker's kinematics
(:func:`linkage.picker.picker_kinematics`); loads: inertia and weight of every part
and one seedling per claw at the claw tip from the pick to the throw (SPEC §4b).
Units inside: m, kg, s, N (inputs in mm are converted).  Pure math: no I/O.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import perp
from linkage.machine import GRAVITY
from linkage.planar_dynamics import MM, PlanarMotion, bodies_load_powers
from linkage.picker import PickerDesign, PickerMotion, picker_kinematics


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


def picker_motions(design: PickerDesign, mo: PickerMotion) -> dict[str, PlanarMotion]:
    """Planar motions of the picker's moving parts (assembly frames) from a PickerMotion, keyed
    by body name: ``crank``, ``coupler``, ``rocker``, ``rail``, ``claw_bar``, ``claws``,
    ``block`` and the moving joints' pins ``pin_B``, ``pin_C``, ``pin_E``."""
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
    return {"crank": body(mo.A, zero, zero, mo.delta1, mo.omega1, mo.eps1),
            "pin_B": body(mo.B, vB, aB, mo.delta1, mo.omega1, mo.eps1),
            "coupler": body(mo.C, vC, aC, mo.delta2, mo.omega2, mo.eps2),
            "rocker": body(mo.D, zero, zero, mo.delta3, mo.omega3, mo.eps3),
            "pin_C": body(mo.C, vC, aC, mo.delta3, mo.omega3, mo.eps3),
            "pin_E": body(mo.E, vE, aE, mo.delta3, mo.omega3, mo.eps3),
            "rail": rail, "claw_bar": rail, "claws": rail,
            "block": body(mo.F, zero, zero, mo.delta6, mo.omega6, mo.eps6)}


def seedling_carried(design: PickerDesign, t: ArrayLike) -> np.ndarray:
    """1 where the claws hold seedlings: from the pick to the throw (t from the throw, s)."""
    tc = np.mod(np.asarray(t, float), design.period)
    return (tc >= design.pick_time - 1e-12).astype(float)


def picker_loads(design: PickerDesign, inertia: dict, *, samples: int = 720,
                 seedling_mass: float = 0.03, gravity: float = GRAVITY,
                 crank_angles: ArrayLike | None = None) -> PickerLoads:
    """Crank torque and load powers over a crank turn (virtual work), seedlings from pick to throw;
    ``inertia``: body name (as :func:`picker_motions` keys them) -> BodyInertia."""
    sgn = 1.0 if design.omega1 > 0 else -1.0
    if crank_angles is None:
        crank_angles = design.crank_throw + sgn * 2 * math.pi * np.arange(samples) / samples
    mo = picker_kinematics(design, np.asarray(crank_angles, float))
    motions = picker_motions(design, mo)
    powers = bodies_load_powers(inertia, motions, gravity)
    m = design.claws * seedling_mass * seedling_carried(design, mo.t)
    vG, aG = mo.vG * MM, mo.aG * MM
    powers["seedlings"] = m * (np.einsum("ij,ij->i", aG, vG) + gravity * vG[:, 1])
    power = sum(powers.values(), np.zeros(mo.delta1.size))   # (0.0 + the first: its bits)
    return PickerLoads(crank_angle=mo.delta1, t=mo.t, omega1=design.omega1,
                       torque=power / design.omega1, power=power, load_powers=powers,
                       motions=motions)
