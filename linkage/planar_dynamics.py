"""Planar rigid-body dynamics for the loads of both mechanisms: motions, virtual work, moment
balances and the tooth force of a mesh.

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

The loads of each mechanism over its cycle build on these:
:mod:`linkage.planter_loads` (with the planter's motions, :mod:`linkage.planter_motions`)
and :mod:`linkage.picker_loads`.

Units inside: m, kg, s, N (inputs in mm are converted).  Pure math: no I/O.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import cross2, perp, rotate
from linkage.machine import GRAVITY

MM = 1e-3


@dataclass(frozen=True)
class BodyInertia:
    """Mass properties of one part in its own frame.

    Attributes
    ----------
    name : body name (e.g. ``"arm1"``).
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

    def point(self, local_mm: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration (SI) of a point fixed in the body (mm, body frame)."""
        rel = rotate(np.asarray(local_mm, float) * MM, self.angle)
        normal = perp(rel)
        p = self.origin + rel
        v = self.v_origin + self.omega[:, None] * normal
        a = self.a_origin + self.alpha[:, None] * normal - (self.omega ** 2)[:, None] * rel
        return p, v, a


cross = cross2          # z component of a x b for (..., 2) arrays


def body_load_powers(body: BodyInertia, motion: PlanarMotion, gravity: float = GRAVITY
                     ) -> tuple[np.ndarray, np.ndarray]:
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

def moment_demand(bodies: Sequence[BodyInertia], motions: Sequence[PlanarMotion], about: np.ndarray,
                  gravity: float = GRAVITY) -> float | np.ndarray:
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


def mesh_force(torque: np.ndarray, P: np.ndarray, O: np.ndarray, t: np.ndarray,
               pressure_angle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def moving_in(parent: PlanarMotion, rel: np.ndarray, rel1: np.ndarray, rel2: np.ndarray,
              r: np.ndarray, r1: np.ndarray, r2: np.ndarray, speed: float) -> PlanarMotion:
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
