"""Mass, centroid and moment of inertia of part solids (manifold3d) for the load analysis.

Volume integrals over the closed triangle mesh by the divergence theorem:
each outward triangle (a, b, c) and the origin form a signed tetrahedron of
volume V = a . (b x c) / 6 with

    int x dV = V (a + b + c) / 4,
    int x_i x_j dV = V / 20 (sum_k p_i p_j + (sum_k p)_i (sum_k p)_j)   (p over a, b, c, 0).

Mass = volume x density from the material table (``part.material``).
"""
from __future__ import annotations

import numpy as np

from geargen import solid_kernel as kernel
from linkage.planar_dynamics import BodyInertia


def solid_integrals(solid) -> tuple[float, np.ndarray, float]:
    """(volume mm^3, centroid (3,) mm, int (x^2 + y^2) dV about the centroid mm^5)."""
    v, t = kernel.mesh_arrays(solid)
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    V = float(vol.sum())
    s = a + b + c
    centroid = (vol[:, None] * s).sum(axis=0) / 4.0 / V

    def second(i):
        return float((vol / 20.0 * (a[:, i] ** 2 + b[:, i] ** 2 + c[:, i] ** 2 + s[:, i] ** 2)).sum())

    polar = second(0) + second(1) - V * (centroid[0] ** 2 + centroid[1] ** 2)
    return V, centroid, polar


def part_inertia(part, library: dict) -> BodyInertia:
    """BodyInertia of one part (its own frame) from its solid and its material's density."""
    V, c, polar = solid_integrals(part.solid())
    rho = library[part.material].density                    # kg/m^3
    mass = rho * V * 1e-9
    return BodyInertia(name=part.name, mass=mass, centroid=(float(c[0]), float(c[1])),
                       inertia=rho * polar * 1e-15)


def model_inertia(model, library: dict) -> dict:
    """Part name -> BodyInertia for every part of a mechanism model."""
    return {p.name: part_inertia(p, library) for p in model.parts}


def moving_inertia(model, library: dict) -> dict:
    """Part name -> BodyInertia for the parts of ``model`` that move (all but ``model.fixed``)."""
    return {k: v for k, v in model_inertia(model, library).items() if k not in model.fixed}


def body_inertia(model, inertia: dict) -> dict:
    """``inertia`` (part name -> BodyInertia) keyed by the body each moving part moves as
    (``model.bodies``: the names linkage's loads key their motions by); fixed parts left out."""
    bodies = model.bodies
    return {bodies[k]: v for k, v in inertia.items() if k in bodies}
