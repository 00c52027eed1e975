"""Both mechanisms in one machine at the hand-over placement: layout, poses, posed solids.

The picker is placed by :func:`linkage.handover.place_picker` (in the plane)
and across the row so that the middle of its claw row is on the beak's
mid-plane.  Its crank turns at the speed-chain ratio to the carrier, phased so
the seedling thrown at crank turn 0 reaches the beak at the receiving target
(:func:`linkage.handover.carrier_turn_at`).  :func:`sweep_top` bounds the drop
height: the highest point the planter's parts reach in the seedling guide's column.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from export.parts.assembly import picker_transforms, planter_transforms
from export.parts.geometry import Part, apply, place
from linkage.handover import carrier_turn_at


@dataclass(frozen=True)
class MachineLayout:
    """The picker's placement in the planter frame and the drive phase."""

    dx: float
    dy: float
    dz: float
    ratio: float                # carrier turns per crank turn
    arrival_turn: float         # deg
    fall_time: float            # s
    carrier_rpm: float
    extra: tuple = ()           # static parts between them (the distributor's silhouettes)
    pot_parts: tuple = ()       # the pots, for the animation
    pot_pose: Callable | None = None    # crank turns (deg) -> {pot name: (K, 3, 3)}
    solids: Callable | None = None      # crank turn (deg) -> [(name, 3-D solid, rgba)] of the extra parts

    def carrier_turn(self, crank_turn_deg) -> np.ndarray:
        return carrier_turn_at(crank_turn_deg, ratio=self.ratio, arrival_turn=self.arrival_turn,
                               fall_time_s=self.fall_time, carrier_rpm=self.carrier_rpm)


def sweep_top(planter, x_center: float, half_width: float, z_range, poses: int = 720):
    """Highest point (y, part name) any planter part in ``z_range`` reaches over a carrier turn
    within |x - x_center| <= half_width (the column the seedling guide occupies)."""
    T = planter.transforms(planter.cycle(poses))
    best, who = -math.inf, None
    for part in planter.parts:
        z0, z1 = part.z_range
        if z1 <= z_range[0] or z0 >= z_range[1]:
            continue
        pts = np.concatenate([pr.profile.vertices for pr in part.prisms])
        xy = apply(T[part.name], pts)                        # (K, n, 2)
        near = np.abs(xy[..., 0] - x_center) <= half_width
        if near.any():
            y = float(xy[..., 1][near].max())
            if y > best:
                best, who = y, part.name
    return best, who


def shifted_picker_parts(picker, dz: float):
    """The picker's parts moved by ``dz`` along z (across the row)."""
    return [replace(p, prisms=tuple(replace(pr, z0=pr.z0 + dz, z1=pr.z1 + dz) for pr in p.prisms))
            for p in picker.parts]


def machine_poses(mech, layout: MachineLayout):
    """pose_fn(crank turns deg) -> transforms of every planter and (placed) picker part."""
    shift = np.eye(3)
    shift[:2, 2] = (layout.dx, layout.dy)

    def pose_fn(crank_turn):
        crank_turn = np.atleast_1d(np.asarray(crank_turn, float))
        T = dict(planter_transforms(mech.planter, layout.carrier_turn(crank_turn)))
        for name, t in picker_transforms(mech.picker, crank_turn).items():
            T[name] = shift @ t
        for p in layout.extra:
            T[p.name] = np.broadcast_to(np.eye(3), (crank_turn.size, 3, 3))
        if layout.pot_pose is not None:
            T.update(layout.pot_pose(crank_turn))
        return T
    return pose_fn


def machine_parts(mech, layout: MachineLayout) -> list[Part]:
    """Every planter part, the picker's parts shifted across the row by ``layout.dz`` and the
    static parts between them."""
    return list(mech.planter.parts) + shifted_picker_parts(mech.picker, layout.dz) + \
        list(layout.extra)


def handover_solids(mech, layout: MachineLayout, crank_turn: float):
    """(name, solid, rgba) of both mechanisms at one crank turn, picker placed."""
    pose = machine_poses(mech, layout)(np.array([crank_turn]))
    parts = [p for p in machine_parts(mech, layout) if p not in layout.extra]
    out = [(p.name, place(p.solid(), pose[p.name][0]), p.color) for p in parts]
    return out + (list(layout.solids(crank_turn)) if layout.solids is not None else [])
