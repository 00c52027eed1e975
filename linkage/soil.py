"""Soil on the beak: an axial term, a lateral term and the jaws' opening (SPEC §4b).

The soil state is five numbers (see :class:`SoilParams`): bulk unit weight gamma,
cohesion c, internal friction angle phi, soil-metal friction angle delta and the
adhesion ratio c_a / c.  From them, by soil-tool mechanics (Rankine's earth
pressure, the bearing-capacity factors of Prandtl and Reissner as McKyes, *Soil
Cutting and Tillage*, Elsevier 1985, ch. 3-4, uses them for tools):

    K_p = tan^2(45 deg + phi/2)                      Rankine passive coefficient
    K_0 = 1 - sin(phi)                               Jaky's at-rest coefficient
    N_q = e^(pi tan phi) tan^2(45 deg + phi/2)       Prandtl-Reissner
    N_c = (N_q - 1) cot phi                          (N_c = 2 + pi at phi = 0)
    q(z) = c N_c + gamma z N_q                       bearing (penetration) pressure at depth z

The cone index (ASABE S313.3 cone penetrometer reading) of the soil is q at the
reference depth z_ref; :func:`calibrate_cone_index` inverts it for c.

Forces on a beak whose silhouette in the plane of motion is a polygon, across-row
width b, the soil line at y = y_s, moving with in-plane velocity v relative to the
soil (a the beak's axis toward the tip, n the in-plane normal to it):

- axial, tip bearing:  F_b = wedge_factor q(d) A_p max(s(v_a), 0), along -a, only when
  the beak pushes into the soil (v_a > 0); A_p = b x the wetted silhouette's width
  across the axis, d the deepest wetted point.
- side friction on the two side faces (each the wetted area A_w, centroid depth z_c):
  F_f = 2 A_w (c_a + K_0 gamma z_c tan delta), against the whole in-plane velocity.
- lateral, passive pressure on the projected side:
  F_l = b (gamma d^2 K_p / 2 + 2 c d sqrt(K_p)) |s(v_n)|, against v_n along n
  (Rankine's passive force per unit width on a vertical wall of depth d, Bekker/McKyes).
- rate regularisation: s(u) = u / sqrt(u^2 + v_e^2) with v_e the creep speed, so the
  forces go smoothly to zero with the speed instead of jumping at its sign change.

All act at the centroid of the wetted area (SPEC §4b), found exactly by Green's
theorem on the polygon clipped by the soil line.  The jaws' opening pushes soil
sideways: :func:`jaw_face_pressure` (at rest K_0, rising to Rankine's passive pressure as a
jaw's outer face opens into the soil, with the same rate regularisation), which the
duckbill's forces (linkage.duckbill_forces) integrate over each jaw's buried face.

Units: inputs mm, mm/s, kN/m^3, kPa, deg; forces N.  Pure math.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import perp
from linkage.soil_params import SoilParams


def regularised(u: ArrayLike, creep_speed: float) -> np.ndarray:
    """s(u) = u / sqrt(u^2 + v_e^2): the sign of u, smoothed within the creep speed."""
    u = np.asarray(u, float)
    return u / np.sqrt(u * u + creep_speed ** 2)


def passive_force(soil: SoilParams, depth: ArrayLike, width: float | np.ndarray) -> np.ndarray:
    """Rankine passive force on a vertical face ``width`` wide reaching ``depth`` (N; mm):
    b (gamma d^2 K_p / 2 + 2 c d sqrt(K_p))."""
    d = np.maximum(np.asarray(depth, float), 0.0)
    return width * (0.5 * soil.gamma * d * d * soil.K_p + 2.0 * soil.c * d * math.sqrt(soil.K_p))


def jaw_face_pressure(soil: SoilParams, depth: ArrayLike, opening_speed: ArrayLike) -> np.ndarray:
    """Earth pressure (N/mm^2) on a jaw's buried outer face at ``depth`` (mm below the soil
    line) moving outward into the soil at ``opening_speed`` (mm/s; <= 0: closing or still).

    At rest (Jaky's K_0 gamma z, no cohesion term) while the face stands or withdraws,
    rising to Rankine's passive K_p gamma z + 2 c sqrt(K_p) as it pushes into the soil, by
    the rate regularisation of the beak's terms: with s = max(s(v), 0),
    sigma = K_0 gamma z + s ((K_p - K_0) gamma z + 2 c sqrt(K_p)).
    """
    z = np.maximum(np.asarray(depth, float), 0.0)
    s = np.maximum(regularised(opening_speed, soil.creep_speed), 0.0)
    rest = soil.K_0 * soil.gamma * z
    rise = (soil.K_p - soil.K_0) * soil.gamma * z + 2.0 * soil.c * math.sqrt(soil.K_p)
    return np.where(z > 0, rest + s * rise, 0.0)


def jaw_opening_force(soil: SoilParams, depth: ArrayLike, width: float | np.ndarray,
                      opening_speed: ArrayLike) -> np.ndarray:
    """Soil's resultant on one vertical jaw face ``width`` across the row, wetted down to
    ``depth`` (mm), opening at ``opening_speed`` (mm/s): :func:`jaw_face_pressure`
    integrated over the depth, N (>= 0, normal to the face, pushing it closed):
    b K_0 gamma d^2 / 2 at rest, :func:`passive_force` once it opens fast.  The duckbill
    integrates the same pressure over its inclined faces (linkage.duckbill_forces)."""
    d = np.maximum(np.asarray(depth, float), 0.0)
    s = np.maximum(regularised(opening_speed, soil.creep_speed), 0.0)
    rest = 0.5 * width * soil.K_0 * soil.gamma * d * d
    return rest + s * (passive_force(soil, d, width) - rest)


@dataclass(frozen=True)
class WettedArea:
    """The part of a silhouette below the soil line (arrays (K,) or (K, 2); mm, mm^2)."""

    area: np.ndarray
    centroid: np.ndarray        # (K, 2); the tip where nothing is wetted
    depth: np.ndarray           # deepest wetted point below the soil line (>= 0)
    width_across: np.ndarray    # extent of the wetted part across the axis


def wetted_area(polygon: np.ndarray, soil_y: float, axis: np.ndarray) -> WettedArea:
    """The wetted part of polygons (K, N, 2) (mm, any orientation) below y = soil_y.

    Area and first moments by Green's theorem over each edge's wetted sub-segment, with
    integrands that vanish on the soil line (so its closing chord adds nothing):
    A = -oint y' dx, S_x = -oint x y' dx, S_y = -oint y'^2/2 dx, y' = y - soil_y.
    ``axis`` (K, 2) the unit axis, for the width across it.
    """
    V = np.asarray(polygon, float)
    W = np.roll(V, -1, axis=1)
    yi, yj = V[..., 1] - soil_y, W[..., 1] - soil_y
    dy_ = yj - yi
    with np.errstate(divide="ignore", invalid="ignore"):
        t_cross = np.where(dy_ != 0, yi / (yi - yj), 0.0)
    t_cross = np.clip(t_cross, 0.0, 1.0)
    below_i, below_j = yi < 0, yj < 0
    t0 = np.where(below_i, 0.0, np.where(below_j, t_cross, 0.0))
    t1 = np.where(below_j, 1.0, np.where(below_i, t_cross, 0.0))      # neither: t0 = t1 = 0
    E = W - V
    P = V + t0[..., None] * E
    Q = V + t1[..., None] * E
    px, py = P[..., 0], P[..., 1] - soil_y
    dx, dy = Q[..., 0] - P[..., 0], Q[..., 1] - P[..., 1]
    area = -np.sum(dx * (py + 0.5 * dy), axis=-1)
    sx = -np.sum(dx * (px * py + 0.5 * (px * dy + py * dx) + dx * dy / 3.0), axis=-1)
    sy = -np.sum(0.5 * dx * (py * py + py * dy + dy * dy / 3.0), axis=-1)
    wet = np.abs(area) > 1e-12
    safe = np.where(wet, area, 1.0)
    centroid = np.stack([sx / safe, sy / safe + soil_y], axis=-1)
    centroid = np.where(wet[:, None], centroid, V[:, 0])
    # wetted points: the vertices below the line and the crossings, for depth and width
    pts = np.concatenate([P, Q], axis=1)
    inside = np.concatenate([t1 > t0, t1 > t0], axis=1)
    depth = np.max(np.where(inside, soil_y - pts[..., 1], 0.0), axis=1)
    across = np.einsum("kmj,kj->km", pts, perp(np.asarray(axis, float)))
    hi = np.max(np.where(inside, across, -np.inf), axis=1)
    lo = np.min(np.where(inside, across, np.inf), axis=1)
    width = np.where(wet, hi - lo, 0.0)
    return WettedArea(area=np.abs(area), centroid=centroid, depth=np.maximum(depth, 0.0),
                      width_across=width)


@dataclass(frozen=True)
class SoilForce:
    """Soil on one beak over K samples: its terms (N) and where they act (mm)."""

    force: np.ndarray           # (K, 2) total on the beak
    axial: np.ndarray           # (K, 2) tip bearing + the friction's axial part
    lateral: np.ndarray         # (K, 2) passive pressure + the friction's normal part
    point: np.ndarray           # (K, 2) centroid of the wetted area
    depth: np.ndarray           # (K,) deepest wetted point
    wetted: WettedArea


def beak_soil_force(soil: SoilParams, wet: WettedArea, axis: np.ndarray, velocity: np.ndarray,
                    soil_y: float,
                    width: float) -> SoilForce:
    """Soil force on a beak: ``wet`` its :func:`wetted_area` (the silhouette in the plane of
    motion, mm), unit ``axis`` (K, 2) toward the tip, ``velocity`` (K, 2) mm/s of the wetted
    centroid relative to the soil, ``width`` across the row mm."""
    a = np.asarray(axis, float)
    n = perp(a)
    v = np.asarray(velocity, float)
    v_a = np.einsum("ij,ij->i", v, a)
    v_n = np.einsum("ij,ij->i", v, n)
    ve = soil.creep_speed
    bearing = soil.wedge_factor * soil.bearing_pressure(wet.depth) * width * wet.width_across \
        * np.maximum(regularised(v_a, ve), 0.0)
    z_c = np.maximum(soil_y - wet.centroid[:, 1], 0.0)
    friction = 2.0 * wet.area * (soil.adhesion + soil.K_0 * soil.gamma * z_c
                                 * math.tan(math.radians(soil.metal_friction_angle)))
    speed = np.hypot(v[:, 0], v[:, 1])
    f_dir = v / np.sqrt(speed * speed + ve * ve)[:, None]         # regularised unit velocity
    lateral = passive_force(soil, wet.depth, width) * regularised(v_n, ve)
    on = (wet.area > 0)[:, None]
    F_axial = np.where(on, -bearing[:, None] * a - (friction * np.einsum("ij,ij->i", f_dir, a))[:, None] * a, 0.0)
    F_lateral = np.where(on, -lateral[:, None] * n - (friction * np.einsum("ij,ij->i", f_dir, n))[:, None] * n, 0.0)
    return SoilForce(force=F_axial + F_lateral, axial=F_axial, lateral=F_lateral,
                     point=wet.centroid, depth=wet.depth, wetted=wet)


def beak_silhouette(width: float, length: float, shank: float | None = None) -> np.ndarray:
    """The beak in its own frame (tip at the origin, +y up the axis): the wedge, ``width``
    at ``length`` from the tip, and behind it the jaws' fixing at that width for ``shank``
    (default ``length``) more, (5, 2) mm counter-clockwise."""
    s = length if shank is None else shank
    h = 0.5 * width
    return np.array([[0.0, 0.0], [h, length], [h, length + s], [-h, length + s], [-h, length]])
