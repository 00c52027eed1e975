"""Poses of every part from the kinematic models, as planar rigid transforms.

Input angles (one convention everywhere: ``geargen assemble --angle``, the
sweep's ``angle`` fields, the animation):

- **planter**: the carrier turn Phi (deg) of branch 1 from target 1, the
  planting point (Phi = 0: beak 1's tip at the planting point).  The carrier's
  world angle is psi_a + Phi.  A cycle is Phi in [-180, 180) deg: one carrier
  turn, both beaks plant once (branch 2 at Phi = +-180).
- **picker**: the crank turn (deg) from the throwing dead point, in the crank's
  running direction; a cycle is [0, 360).

A transform ``T`` (3, 3) maps part-frame xy to machine-frame xy (z is kept).
Transforms are vectorised: arrays of shape ``(K, 3, 3)`` for K angles.

Gear train poses (thin adapter until the gear engine's five-gear train
lands): the engine's pair pose puts, in the carrier frame, the sun turned by
``-phi(chi)`` and the idler at ``(a, 0)`` turned by ``pi + chi``.  Hence in the
machine frame, with carrier angle ``c = psi_a + Phi``:

    sun      A0,              rotation psi_a (fixed)
    idler 1  A0 + a u(c),     c + pi + chi1
    planet 1 A0 + 2a u(c),    c + pi - Phi(chi1 + pi)
    idler 2  A0 - a u(c),     c + chi2                 (Phi(chi2) = Phi(chi1) + pi)
    planet 2 A0 - 2a u(c),    c - Phi(chi2 + pi)

Every mesh is then the engine's sun/idler pair at its own law parameter, so
tooth phasing needs no extra offset.
"""
from __future__ import annotations

import math

import numpy as np

from export.parts.duckbill import duckbill_transforms
from export.parts.geometry import place, rigid
from linkage.picker import picker_kinematics
from linkage.planter import DesignBatch, planter_pose

DEG = math.pi / 180.0
#: The check object "seedling planted one spacing earlier" that the planter's poses include.
SEEDLING = "planter.seedling"


def wrap_deg(x):
    """Angles (deg) wrapped to [-180, 180)."""
    return (np.asarray(x, float) + 180.0) % 360.0 - 180.0


def planter_cycle(poses: int) -> np.ndarray:
    """``poses`` carrier turns (deg) equally spaced over [-180, 180)."""
    return -180.0 + 360.0 * np.arange(poses) / poses


def planter_transforms(model, angles_deg) -> dict:
    """Transforms of every planter part (and the seedling) at carrier turns ``angles_deg``.

    Parameters
    ----------
    model : export.parts.planter.PlanterModel
    angles_deg : array_like, shape (K,)
        Carrier turn Phi of branch 1 (deg).

    Returns
    -------
    dict
        Part name -> ndarray (K, 3, 3); also :data:`SEEDLING`: the
        seedling planted one spacing earlier, placed where the soil frame puts it.
    """
    cfg = model.cfg
    design, case = cfg.design, cfg.case
    law = design.law()
    Phi = np.radians(np.atleast_1d(np.asarray(angles_deg, float)))
    chi1 = law.inverse(Phi)
    chi2 = law.inverse(Phi + math.pi)
    batch = DesignBatch.of(design)
    p1 = planter_pose(batch, case.planting_point, chi1[None, :], law)
    p2 = planter_pose(batch, case.planting_point, chi2[None, :], law)
    a = model.dims.a
    A0 = np.asarray(model.A0)
    c = math.radians(design.psi_a) + Phi
    u = np.stack([np.cos(c), np.sin(c)], axis=-1)
    K = Phi.size
    T = {}
    const = lambda ang, xy: rigid(np.full(K, ang), np.full(K, xy[0]), np.full(K, xy[1]))  # noqa
    T["planter.frame"] = const(math.radians(design.psi_a), A0)
    T["planter.housing"] = rigid(c, A0[0] + 0 * c, A0[1] + 0 * c)
    T["planter.sun"] = const(math.radians(design.psi_a), A0)
    T["planter.sun_shaft"] = T["planter.sun"]
    for name, off, rot in (("idler1", a, c + math.pi + chi1),
                           ("planet1", 2 * a, c + math.pi - law.phi(chi1 + math.pi)),
                           ("idler2", -a, c + chi2),
                           ("planet2", -2 * a, c - law.phi(chi2 + math.pi))):
        xy = A0 + off * u
        T[f"planter.{name}"] = rigid(rot, xy[:, 0], xy[:, 1])
        T[f"planter.{name}_shaft"] = T[f"planter.{name}"]
    for k, p in ((1, p1), (2, p2)):
        t = rigid(p.arm_angle[0], p.planet[0, :, 0], p.planet[0, :, 1])
        T[f"planter.arm{k}"] = t
    if model.duckbill is not None:
        T.update(duckbill_transforms(model, law, chi1, chi2, p1, p2, c))
    # seedling: soil-frame position fixed; machine-frame x moves back with the travel
    d = np.asarray(case.travel_direction, float)
    d = d / np.linalg.norm(d)
    Phi_w = np.radians(wrap_deg(np.degrees(Phi)))
    soil = np.asarray(case.planting_point) - 0.5 * case.S0 * d          # one spacing back
    xy = soil[None, :] - (case.S0 * Phi_w / (2 * math.pi))[:, None] * d[None, :]
    T[SEEDLING] = rigid(np.zeros(K), xy[:, 0], xy[:, 1])
    return T


def planter_tips(model, angles_deg) -> np.ndarray:
    """Beak-1 tip (mm) at carrier turns ``angles_deg``, (K, 2), from the kinematic model."""
    design, case = model.cfg.design, model.cfg.case
    law = design.law()
    chi = law.inverse(np.radians(np.atleast_1d(np.asarray(angles_deg, float))))
    return planter_pose(DesignBatch.of(design), case.planting_point, chi[None, :], law).tip[0]


# ------------------------------------------------------------------------------- picker
def picker_cycle(poses: int) -> np.ndarray:
    """``poses`` crank turns (deg) over [0, 360)."""
    return 360.0 * np.arange(poses) / poses


#: The picker's pin joints: joint -> (part that holds its pin, part that turns on it); a pin
#: (its own frame on its axis) is posed with the part that holds it.
PIN_JOINTS = {"A": ("frame", "crank"), "B": ("crank", "coupler"), "C": ("rocker", "coupler"),
              "D": ("frame", "rocker"), "E": ("rocker", "rail"), "F": ("frame", "block")}


def picker_transforms(model, angles_deg) -> dict:
    """Transforms of every picker part at crank turns ``angles_deg`` from the throw.

    Part frames (see :mod:`export.parts.picker`): crank at A along A->B; coupler
    at C along C->B; rocker at D along D->C; rail, claw bar and claws at E along
    E->F; block at F along the rail; frame and tray fixed.
    """
    des = model.design
    turn = np.radians(np.atleast_1d(np.asarray(angles_deg, float)))
    sgn = 1.0 if des.omega1 > 0 else -1.0
    mo = picker_kinematics(des, des.crank_throw + sgn * turn)
    K = turn.size
    z = np.zeros(K)
    T = {"picker.frame": rigid(z, z, z),
         "picker.tray": np.broadcast_to(tray_transform(model), (K, 3, 3)).copy()}
    T["picker.crank"] = rigid(mo.delta1, mo.A[:, 0], mo.A[:, 1])
    T["picker.coupler"] = rigid(mo.delta2, mo.C[:, 0], mo.C[:, 1])
    T["picker.rocker"] = rigid(mo.delta3, z, z)
    T["picker.rail"] = rigid(mo.delta6, mo.E[:, 0], mo.E[:, 1])
    T["picker.claw_bar"] = T["picker.rail"]
    T["picker.claws"] = T["picker.rail"]
    T["picker.block"] = rigid(mo.delta6, mo.F[:, 0], mo.F[:, 1])
    for j, (x, y) in pin_points(des).items():       # on its axis, in the holder's frame
        T[f"picker.pin_{j}"] = T[f"picker.{PIN_JOINTS[j][0]}"] @ rigid(0.0, x, y)
    return T


def pin_points(des) -> dict:
    """Each joint's pin axis in the frame of the part that holds it (:data:`PIN_JOINTS`)."""
    E = (des.e * math.cos(des.beta0), des.e * math.sin(des.beta0))
    return {"A": (des.d, 0.0), "B": (des.a, 0.0), "C": (des.c, 0.0), "D": (0.0, 0.0), "E": E,
            "F": (float(des.F[0]), float(des.F[1]))}


def tray_transform(model) -> np.ndarray:
    """The tray frame in the D frame (3, 3): at G_pick, x along the rail at picking."""
    des = model.design
    E, G = np.asarray(des.E_pick), np.asarray(des.G_pick)
    u = (E - G) / np.linalg.norm(E - G)
    return rigid(math.atan2(u[1], u[0]), G[0], G[1])


# ------------------------------------------------------------------------------- posed solids
#: Where the picker sits beside the planter when both are in one assembly (mm).
PICKER_OFFSET = (900.0, 0.0)


def posed_solids(models, angle_deg: float, extra=()):
    """(name, manifold solid in the machine frame, rgba) of every part at one angle.

    ``models`` is a list of planter/picker models; each is posed at its own
    input angle ``angle_deg`` (the conventions above).  A picker placed
    with a planter is shifted by ``PICKER_OFFSET``.
    """
    out = []
    several = len(models) > 1
    for model in models:
        T = model.transforms(np.array([float(angle_deg)]))
        shift = np.eye(3)
        if several and model.kind == "picker":
            shift[:2, 2] = PICKER_OFFSET
        for part in list(model.parts) + [p for p in extra if p.name in T]:
            out.append((part.name, place(part.solid(), shift @ T[part.name][0]), part.color))
    return out
