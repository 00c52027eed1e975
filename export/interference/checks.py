"""Interference checks of whole mechanisms: which pairs, which check objects, the verdict.

- Planter: every pair of its 16 parts except those joined to each other and
  the gear pairs in mesh (listed in ``excluded`` with the reason); the gear
  meshes through a full turn with the gear engine's 2D check; beak 1 against
  the seedling planted one spacing earlier (by beak 2), in the soil frame.
- Picker: every pair of its parts except joined ones; the claws against the
  tray (walls and bottom of the cells the claws enter, and the walls between
  cells).
"""
from __future__ import annotations

from dataclasses import dataclass

import itertools

from export.interference.results import SweepResult
from export.interference.sweeper import sweep
from export.parts.config import CheckConfig
from export.parts.mechanism import Mechanism
from export.parts.picker import tray_part
from export.parts.planter import PlanterModel, seedling_part
from geargen.mesh import mesh_summary
from geargen.train import verify_train


def split_pairs(names, *reasons: dict) -> tuple[list, list]:
    """Every pair of ``names``: (pairs to sweep, excluded (a, b, reason)).

    A pair is excluded when a table of ``reasons`` (joined parts, gears in mesh ...)
    names it, in either order; the first table that does gives the reason.
    """
    pairs, excluded = [], []
    for a, b in itertools.combinations(names, 2):
        reason = None
        for table in reasons:
            reason = reason or table.get((a, b)) or table.get((b, a))
        if reason:
            excluded.append((a, b, reason))
        else:
            pairs.append((a, b))
    return pairs, excluded


def planter_pairs(model: PlanterModel, check: CheckConfig):
    """(pairs to sweep, excluded pairs with reasons)."""
    names = model.names
    pairs, excluded = split_pairs(names, model.joins, model.meshes)
    planted = model.planted_seedling
    pairs += [(n, model.seedling) for n in names if n not in planted]
    excluded += [(n, model.seedling,
                  "beak 2 planted this seedling; beak 2 against the seedling of beak 1 is "
                  "the same geometry half a turn later") for n in planted]
    return pairs, excluded


@dataclass(frozen=True)
class NotVerified:
    """The gear meshes could not be verified on the shipped files, and why (a drawing
    that cannot be read back as its gear)."""
    reason: str


def gear_mesh_check(model: PlanterModel, verification=None) -> dict:
    """The five-gear train's four meshes through a full turn: the gear engine's 2D check.

    :func:`geargen.train.verify_train` places the actual outlines at their world
    poses (sun-idler 1/2, planet 1/2-idler 1/2) and measures overlap area,
    backlash and transmission error at every pose.  ``verification``: the meshes already
    verified (the build's, on the shipped gear files), or :class:`NotVerified`, which
    fails the check as not verified; None: verified here, in memory.
    """
    if model.train is None:
        return {"ok": True, "skipped": "placeholder gears (gear_source = \"pitch\"): no teeth to mesh"}
    if isinstance(verification, NotVerified):
        return {"ok": False, "not_verified": verification.reason}
    g = model.gears.config
    ver = verification if verification is not None else \
        verify_train(model.train, g.verify_poses_per_pitch)
    worst = mesh_summary(ver)
    meshes = {m["name"]: m for m in worst["meshes"]}
    out = {"ok": worst["ok"], "meshes": sorted(meshes),
           **{k: worst[k] for k in ("max_overlap_area", "min_backlash", "max_transmission_error",
                                    "contact_ratio_min")},
           "poses_per_mesh": int(ver[0].chi.size), "details": meshes}
    err = abs(model.train.center_distance - model.dims.a)
    if err >= 1e-6:
        out["ok"] = False
        out["problem"] = (f"gears sized for a = {model.train.center_distance:.4f} mm but the carrier "
                          f"puts them at L1/2 = {model.dims.a:.4f} mm (use size_mode = \"keep-center\")")
    return out


def planter_sweep(model: PlanterModel, check: CheckConfig, poses: int | None = None,
                  verify_3d: bool = True, curves: bool = False, ahead: bool = False):
    """The planter's sweep (its parts and the seedling); ``ahead``: prepared, not run
    (:func:`export.interference.sweeper.sweep`)."""
    parts = list(model.parts) + [seedling_part(model, check)]
    pairs, excluded = planter_pairs(model, check)
    return _sweep_model(model, parts, pairs, excluded, check, poses, verify_3d, curves, ahead)


def check_planter(model: PlanterModel, check: CheckConfig, poses: int | None = None,
                  verify_3d: bool = True, gear_mesh: bool | None = None,
                  curves: bool = False, gear_verification=None, swept=None) -> SweepResult:
    """The planter's sweep and its gear meshes; ``swept``: its sweep started ahead."""
    res = swept.result() if swept is not None else \
        planter_sweep(model, check, poses, verify_3d, curves)
    if check.gear_mesh if gear_mesh is None else gear_mesh:
        res.extra_checks["gear_mesh"] = gear_mesh_check(model, gear_verification)
    else:       # the meshing pairs are still left out of the sweep: say they went unchecked
        res.extra_checks["gear_mesh"] = {"ok": True, "skipped": "[check].gear_mesh = false"}
    return res


def picker_sweep(model, check: CheckConfig, poses: int | None = None, verify_3d: bool = True,
                 curves: bool = False, ahead: bool = False):
    """The picker's sweep (its parts and the tray); ``ahead``: prepared, not run."""
    parts = list(model.parts) + [tray_part(model, check)]
    pairs, excluded = split_pairs([p.name for p in parts], model.joins, model.meshes)
    return _sweep_model(model, parts, pairs, excluded, check, poses, verify_3d, curves, ahead)


def check_picker(model, check: CheckConfig, poses: int | None = None,
                 verify_3d: bool = True, curves: bool = False, swept=None) -> SweepResult:
    """The picker's sweep; ``swept``: its sweep started ahead."""
    return swept.result() if swept is not None else \
        picker_sweep(model, check, poses, verify_3d, curves)


def _sweep_model(model: Mechanism, parts, pairs, excluded, check: CheckConfig, poses,
                 verify_3d: bool, curves: bool, ahead: bool = False):
    """One cycle of ``model`` (its own angles, poses and angle label), the given pairs."""
    return sweep(model.kind, parts, model.transforms, pairs, excluded,
                 model.cycle(poses or check.poses), check=check, angle_name=model.angle_label,
                 verify_3d=verify_3d, refine_below=check.refine_below, curves=curves, ahead=ahead)
