"""Where each body of the duckbill is on the planting arm against the lever angle: the
follower, roller and jaws, and the drive's horn, rod, yoke, links and jaw horns (SPEC §1b),
with the first two derivatives in alpha, and their absolute motion on a moving arm.  The one
description of these poses: the forces (:mod:`linkage.duckbill_forces`), the loads
(:mod:`linkage.planter_motions`) and the assembly (:mod:`export.parts.drive`) use it.
Pure math (mm, rad; motions in m)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import perp, rotate
from linkage.planar_dynamics import MM, PlanarMotion, moving_in

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign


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


def motion_on_arm(arm: PlanarMotion, rp: RelPose, a1: np.ndarray, a2: np.ndarray,
                  speed: float) -> PlanarMotion:
    """Absolute motion of a body on the arm; a1, a2: d alpha/dPhi, d2 alpha/dPhi2."""
    return moving_in(arm, rp.theta, rp.theta1 * a1, rp.theta2 * a1 ** 2 + rp.theta1 * a2,
                      rp.r * MM, rp.r1 * MM * a1[:, None],
                      (rp.r2 * (a1 ** 2)[:, None] + rp.r1 * a2[:, None]) * MM, speed)


#: The yoke's guide studs, (x, y) from its rod pin (mm, beak frame axes): clear of the rod
#: pin's and the link pins' eyes and beside the fixing plate's screws, and 12 mm apart along
#: the slide, so the two straight slots take the yoke's turning (side by side, at one y, they
#: would let it rock about their midpoint by the running play: 1.8-3.7 deg at 8 mm).
GUIDE_STUDS = {"left": (8.0, 0.0), "right": (-8.0, 12.0)}


def yoke_pins(duck: DuckbillDesign) -> dict:
    """The pins the yoke holds, in its frame (origin the rod pin, the beak frame's axes)."""
    dv = duck.drive
    return {"rod_pin": (0.0, 0.0), "link_pin_left": (dv.b, -dv.c), "link_pin_right": (-dv.b, -dv.c),
            **{f"guide_stud_{side}": c for side, c in GUIDE_STUDS.items()}}


def offset(rp: RelPose, c: ArrayLike) -> RelPose:
    """The pose of a point ``c`` (mm) fixed in the body ``rp`` (a pin it holds)."""
    q = rotate(np.broadcast_to(np.asarray(c, float), rp.r.shape), rp.theta)
    t1, t2 = rp.theta1[:, None], rp.theta2[:, None]
    return RelPose(rp.theta, rp.theta1, rp.theta2, rp.r + q, rp.r1 + t1 * perp(q),
                   rp.r2 + t2 * perp(q) - t1 ** 2 * q)


def drive_poses(duck: DuckbillDesign, alpha: ArrayLike) -> dict:
    """The drive's parts (export.parts.drive's instances, without the branch) against the
    lever angle: rod, yoke, links and the pins, each where the part that holds it puts it."""
    rp = relative_poses(duck, alpha)
    out = {"push_rod": rp["rod"], "yoke": rp["yoke"], "link_left": rp["link_left"],
           "link_right": rp["link_right"],
           "horn_pin": offset(rp["follower_horn"], (duck.drive.r1, 0.0))}
    for name, c in yoke_pins(duck).items():
        out[name] = offset(rp["yoke"], c)
    for side in ("left", "right"):
        out[f"jaw_horn_pin_{side}"] = offset(rp[f"link_{side}"], (duck.drive.link, 0.0))
    return out


def body_poses(duck: DuckbillDesign, alpha: ArrayLike) -> dict:
    """Every pose of :func:`relative_poses` and :func:`drive_poses` in one table."""
    return {**relative_poses(duck, alpha), **drive_poses(duck, alpha)}
