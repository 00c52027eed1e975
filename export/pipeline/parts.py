"""Public API of the parts capability (what ``geargen build`` calls).

>>> mech = load_mechanisms(config)            # parsed TOML dict
>>> files = write_parts(mech, folder)         # STL per part, DXF per plate, parts.json
>>> solids = assemble(mech, angle_deg)        # posed solids; write_assembly(path, solids)
>>> names = write_assembly_package(mech, folder)  # assembly.glb/.stl, planter.gif, picker.gif
>>> report = check(mech)                      # CheckReport: .clean, .exit_code, .as_dict()

A config may hold ``[planter]`` and/or ``[picker]``; ``[gears]``, ``[parts]`` and
``[check]`` are optional (defaults derived from the design).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from export.formats.assembly import write_assembly
from export.formats.flat_pattern import read_back_flat, write_flat_pattern
from export.formats.gear_files import write_gear_dxf
from export.formats.json import write_json
from export.formats.part_files import profile_pieces, write_profile
from export.formats.stl import write_stl
from export.interference.checks import check_picker, check_planter, seedling_part
from export.interference.sweeper import sweep
from export.parts.assembly import posed_solids
from export.parts.config import (CheckConfig, GearSettings, PartsConfig, gear_settings,
                                 parts_and_check)
from export.parts.duckbill import COUNTS as DUCKBILL_COUNTS, ROLES as DUCKBILL_ROLES
from export.parts.duckbill import duckbill_parts, jaw_flat_patterns
from export.parts.geometry import Part, Prism, Profile
from export.parts.machine_layout import MachineLayout, machine_parts, machine_poses
from export.parts.mechanism import Mechanism
from export.parts.picker import PickerModel, build_picker, tray_part
from export.parts.planter import PlanterModel, build_planter
from geargen.config import ConfigError, Table
from linkage.duckbill import DuckbillDesign
from linkage.picker import design_picker, picker_config_from_table
from linkage.planter_config import planter_config


@dataclass
class Mechanisms:
    """The models built from one config."""

    planter: PlanterModel | None
    picker: PickerModel | None
    parts: PartsConfig
    check: CheckConfig
    gears: GearSettings | None

    @property
    def models(self) -> list[Mechanism]:
        return [m for m in (self.planter, self.picker) if m is not None]

    def check_objects(self) -> list[Part]:
        out = []
        if self.planter is not None:
            out.append(seedling_part(self.planter, self.check))
        if self.picker is not None:
            out.append(tray_part(self.picker, self.check))
        return out


def load_selected(config: dict, mechanism: str = "all") -> Mechanisms:
    """The mechanisms of ``config``, keeping only ``mechanism`` ("all", "planter", "picker")."""
    mech = load_mechanisms(config, need="any" if mechanism == "all" else mechanism)
    if mechanism == "planter":
        mech.picker = None
    elif mechanism == "picker":
        mech.planter = None
    return mech


def load_mechanisms(config: dict, *, need: str = "any", train=None, duckbill=None) -> Mechanisms:
    """Build every mechanism the config describes.

    Parameters
    ----------
    config : dict
        A parsed TOML config.
    need : {"any", "planter", "picker"}
        Which mechanism must be present (ConfigError otherwise).
    train : geargen.train.PlanterTrain, optional
        The planter's gear train when it is already cut (one train per build).
    duckbill : linkage.duckbill.DuckbillDesign, optional
        The planter's duckbill when it is already designed (the build's duckbill stage).
    """
    parts_cfg, check_cfg = parts_and_check(config)
    gs = None
    planter = picker = None
    if "planter" in config:
        gs = gear_settings(config)
        planter = build_planter(planter_config(config), parts_cfg.planter, gs, train, duckbill)
    if "picker" in config:
        des = design_picker(picker_config_from_table(Table(config["picker"], "picker")))
        picker = build_picker(des, parts_cfg.picker)
    if planter is None and picker is None or (need == "planter" and planter is None) or (
            need == "picker" and picker is None):
        what = "a [planter] or [picker] table" if need == "any" else f"a [{need}] table"
        raise ConfigError.file("config", f"needs {what} (see `geargen example seed`)")
    return Mechanisms(planter=planter, picker=picker, parts=parts_cfg, check=check_cfg, gears=gs)


# ------------------------------------------------------------------------------ parts
def _piece_profiles(profile):
    """The separate pieces of a profile, each a Profile (outer ring + its holes)."""
    return [Profile((outer, *[h[::-1] for h in holes])) for outer, holes in profile_pieces(profile)]


def _entry(path: Path, kind: str, part: str, material: str, thickness: float | None,
           count: int, design: dict) -> dict:
    """One written file's entry (see :func:`write_part_files`)."""
    return {"name": path.name, "kind": kind, "part": part, "material": material,
            "thickness": thickness, "count": count, "design": design}


def _plate_thickness(prism: Prism) -> float:
    return round(float(prism.z1 - prism.z0), 6)


def _same_profile(part: Part) -> bool:
    """Several prisms of one profile (the claws): one plate made len(prisms) times."""
    return len(part.prisms) > 1 and all(pr.profile is part.prisms[0].profile for pr in part.prisms)


def _stl_files(part: Part, folder: Path, stem: str) -> list[dict]:
    """STL per body: one file, or one per identical plate, or one per separate piece."""
    def stl(path, prisms, count=1):
        solid = prisms[0].solid() if len(prisms) == 1 else part.solid()
        return _entry(write_stl(path, solid), "stl", part.name, part.material, None, count,
                      {"solid": solid, "prisms": tuple(prisms)})

    if len(part.solid().decompose()) == 1:
        return [stl(folder / f"{stem}.stl", part.prisms)]
    if _same_profile(part) and len(part.prisms[0].profile.outer) == 1:
        # identical plates (the claws): one body, made len(prisms) times
        return [stl(folder / f"{stem}.stl", part.prisms[:1], len(part.prisms))]
    files = []
    for pr in part.prisms:
        pieces = _piece_profiles(pr.profile)
        label = pr.label.replace(" ", "_") or "piece"
        for k, prof in enumerate(pieces):
            suffix = f"_{k + 1}" if len(pieces) > 1 else ""
            files.append(stl(folder / f"{stem}_{label}{suffix}.stl",
                             (Prism(prof, pr.z0, pr.z1, pr.label),)))
    return files


def _dxf_files(part: Part, folder: Path, stem: str) -> list[dict]:
    """DXF per plate: the gear writer's for a cut gear, else the plate writer's per piece."""
    def dxf(path, prism, count=1, reference=()):
        pieces = _piece_profiles(prism.profile)
        return [_entry(p, "dxf", part.name, part.material, _plate_thickness(prism), count,
                       {"rings": prof.rings})
                for p, prof in zip(write_profile(path, prism.profile, reference), pieces)]

    if part.plate and part.gear is not None:
        prism = part.prisms[0]
        return [_entry(write_gear_dxf(folder / f"{stem}.dxf", part.gear, part.bore), "dxf",
                       part.name, part.material, _plate_thickness(prism), 1,
                       {"rings": prism.profile.rings})]
    if part.plate:
        return dxf(folder / f"{stem}.dxf", part.prisms[0], 1, part.reference)
    if _same_profile(part):
        # identical plates (the claws): one profile, cut len(prisms) times
        return dxf(folder / f"{stem}.dxf", part.prisms[0], len(part.prisms))
    if len(part.prisms) > 1 and part.plate_stack:
        return [e for pr in part.prisms
                for e in dxf(folder / f"{stem}_{pr.label.replace(' ', '_')}.dxf", pr)]
    return []


def write_part_files(part: Part, folder: Path) -> list[dict]:
    """Write one part: STL per body, and a DXF per plate (per plate piece).

    Every STL holds exactly one body: a part whose solid falls apart (the claws,
    the picker block's cheeks and side pieces) gets one file per distinct piece
    with its ``count``.  Returns one entry per file: ``name``, ``kind``
    ("stl"/"dxf"), ``part``, ``material``, ``thickness`` (mm, plates), ``count``
    (how many to make) and ``design`` (what the file must be: for a DXF the
    profile rings, for an STL the solid and its prisms), which :func:`write_parts`
    hands to the file verification and does not write.
    """
    if not part.files:      # a posed instance; its files come from its shape, written elsewhere
        return []
    stem = part.name.split(".", 1)[1]
    return _stl_files(part, folder, stem) + _dxf_files(part, folder, stem)


def write_duckbill_parts(d: DuckbillDesign, folder, run_bore_d: float, depth: float, material,
                         plate_thickness: float = 4.0) -> list[dict]:
    """STL per part, DXF per plate (the package's part writer), flat pattern per jaw.

    Returns the part writer's entries (``name``, kind, part, material, thickness,
    count per planter, ``design`` for the file verification).  The flat patterns'
    bend lines are read back here: a flat pattern without them is not shipped.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for part in duckbill_parts(d, run_bore_d, depth, material, plate_thickness):
        for e in write_part_files(part, folder):
            e["count"] *= DUCKBILL_COUNTS[part.name]
            out.append(e)
    # sheet-metal jaws: flat patterns (the right jaw's is the mirror image)
    for name, prof, bl in jaw_flat_patterns(d, depth):
        q = write_flat_pattern(folder / f"{name.split('.', 1)[1]}_flat.dxf", prof, bl)
        back = read_back_flat(q)["bends"]
        if len(back) != len(bl) or not all(np.allclose(np.array(got), np.array(want), atol=1e-9)
                                           for got, want in zip(back, bl)):
            raise RuntimeError(f"{q.name}: bend lines read back {back}, designed {bl}")
        out.append(_entry(q, "dxf", name, material(DUCKBILL_ROLES[name]), d.spec.sheet_thickness,
                          DUCKBILL_COUNTS[name], {"rings": prof.rings}))
    return out


def _part_entry(p: Part, written: dict) -> dict:
    z0, z1 = p.z_range
    return {"name": p.name, "files": [e["path"] for e in written.get(p.name, [])],
            "quantity_of_profile": len(p.prisms) if _same_profile(p) else 1,
            "z": [z0, z1], "plate": p.plate, "note": p.note, "material": p.material,
            "placeholder": p.placeholder, "volume": round(p.solid().volume(), 3)}


def parts_manifest(mech: Mechanisms, written: dict) -> dict:
    out = {"units": "mm", "mechanisms": {}}
    for model in mech.models:
        out["mechanisms"][model.kind] = {
            "parts": [_part_entry(p, written) for p in model.parts],
            "dimensions": model.dimensions(), "input_angle": model.angle_label}
    used = sorted({p.material for model in mech.models for p in model.parts})
    out["materials"] = {n: mech.parts.library[n].as_dict() for n in used}
    return out


def _file_paths(entries: list[dict], kind: str, designs: dict | None) -> list[dict]:
    """Entries with ``path`` (relative to the parts folder) for ``name``; their designs
    moved to ``designs`` (when given) by path."""
    for e in entries:
        e["path"] = f"{kind}/{e.pop('name')}"
        design = e.pop("design")
        if designs is not None:
            designs[e["path"]] = design
    return entries


def write_parts(mech: Mechanisms, folder, designs: dict | None = None) -> dict:
    """Write every part's files into ``folder`` (which must exist). Returns the manifest.

    ``designs``, when given, is filled with path (relative to ``folder``) -> what the
    file must be (see :func:`write_part_files`), for the file verification.
    """
    folder = Path(folder)
    written = {}
    for model in mech.models:
        sub = folder / model.kind
        sub.mkdir(parents=True, exist_ok=True)
        for part in model.parts:
            written[part.name] = _file_paths(write_part_files(part, sub), model.kind, designs)
    manifest = parts_manifest(mech, written)
    manifest["files"] = [e for model in mech.models for p in model.parts for e in written[p.name]]
    duck = mech.planter.duckbill if mech.planter is not None else None
    if duck is not None:
        # the duckbill's shapes once each (instances in the model carry files = False)
        dims = mech.planter.dims
        entries = write_duckbill_parts(duck, folder / "planter", dims.run_bore_d, dims.beak_depth,
                                       mech.planter.settings.material)
        manifest["files"] += _file_paths(entries, "planter", designs)
    write_json(folder / "parts.json", manifest)
    return manifest


# ------------------------------------------------------------------------------ assembly
def assemble(mech: Mechanisms, angle_deg: float, with_check_objects: bool = True):
    """Posed solids ``[(name, Manifold, rgba)]`` of every part at one input angle."""
    extra = mech.check_objects() if with_check_objects else ()
    return posed_solids(mech.models, angle_deg, extra)


def write_assembly_package(mech: Mechanisms, folder, angle_deg: float = 0.0,
                           frames: int = 36, animation: bool = True) -> list[str]:
    """``assembly.glb`` and ``assembly.stl`` at ``angle_deg``, and (with ``animation``)
    ``<mechanism>.gif`` per mechanism (side view over one cycle), into the existing
    ``folder``. Returns file names."""
    from export.pipeline.animation import side_view_gif  # matplotlib loads only when drawing
    folder = Path(folder)
    solids = assemble(mech, angle_deg)
    write_assembly(folder / "assembly.glb", solids, "glb")
    write_assembly(folder / "assembly.stl", solids, "stl")
    names = ["assembly.glb", "assembly.stl"]
    objects = mech.check_objects()
    for model in (mech.models if animation else ()):
        side_view_gif(folder / f"{model.kind}.gif", model, frames, extra=objects)
        names.append(f"{model.kind}.gif")
    return names


# ------------------------------------------------------------------------------ check
@dataclass
class CheckReport:
    """Sweep results of every mechanism in the config."""

    results: list = field(default_factory=list)        # SweepResult per mechanism
    seconds: float = 0.0

    @property
    def clean(self) -> bool:
        return all(r.clean for r in self.results)

    @property
    def exit_code(self) -> int:
        return 0 if self.clean else 1

    def as_dict(self) -> dict:
        pairs, collisions, excluded, tight, extra = [], [], [], [], {}
        for r in self.results:
            for p in r.pairs:
                d = p.as_dict()
                d["mechanism"] = r.mechanism
                pairs.append(d)
                if p.collisions:
                    collisions.append({"mechanism": r.mechanism, "a": p.a, "b": p.b,
                                       "ranges": [c.as_dict() for c in p.collisions],
                                       "overlap_volume": round(max(c.overlap_volume
                                                                   for c in p.collisions), 4)})
            tight += [{"mechanism": r.mechanism, "a": p.a, "b": p.b,
                       "min_clearance": round(p.min_clearance, 4)} for p in r.tight()]
            excluded += [{"mechanism": r.mechanism, "a": a, "b": b, "reason": why}
                         for a, b, why in r.excluded]
            for k, v in r.extra_checks.items():
                extra[f"{r.mechanism}.{k}"] = v
        return {"clean": self.clean, "pairs": pairs, "collisions": collisions, "tight": tight,
                "excluded": excluded, "checks": extra,
                "sweeps": [{"mechanism": r.mechanism, "angle": r.angle_name, "poses": r.poses,
                            "evaluated_poses": r.evaluations, "seconds": round(r.seconds, 3),
                            "contact_tolerance": r.contact_tolerance,
                            "resolution": "exact (sweep outlines within sweep_tolerance) up to "
                                          "refine_below; pairs marked approximate to 5 %"}
                           for r in self.results]}

    def text(self) -> str:
        lines = []
        for r in self.results:
            lines.append(f"{r.mechanism}: {len(r.pairs)} pairs swept over {r.poses} poses "
                         f"(+{r.evaluations - r.poses} refinement), {r.seconds:.2f} s; "
                         f"angle = {r.angle_name}")
            lines.append(f"  {'part a':24s} {'part b':24s} {'clearance mm':>12s} {'at deg':>9s}")
            for p in sorted(r.pairs, key=lambda p: (p.min_clearance, p.a, p.b)):
                flag = " COLLISION" if p.collisions else (" tight" if p.min_clearance <
                                                          r.warn_clearance else "")
                lines.append(f"  {p.a:24s} {p.b:24s} {p.min_clearance:12.3f} {p.angle:9.2f}{flag}")
                for c in p.collisions:
                    lines.append(f"      interferes from {c.start:.2f} to {c.end:.2f} deg, "
                                 f"overlap up to {c.overlap_volume:.1f} mm^3 at {c.angle_max:.1f} deg")
            for k, v in r.extra_checks.items():
                lines.append(f"  {k}: {'ok' if v.get('ok') else 'FAILED'} "
                             + ", ".join(f"{kk} = {vv:.4g}" for kk, vv in v.items()
                                         if isinstance(vv, float))
                             + "".join(f"; {kk}: {v[kk]}" for kk in ("skipped", "problem")
                                       if kk in v))
            lines.append(f"  not swept ({len(r.excluded)} pairs):")
            for a, b, why in r.excluded:
                lines.append(f"    {a:24s} {b:24s} {why}")
        lines.append("verdict: " + ("clean" if self.clean else "INTERFERENCE"))
        return "\n".join(lines)


def check(mech: Mechanisms, poses: int | None = None, progress=None,
          curves: bool = False, gear_verification=None) -> CheckReport:
    """Sweep every mechanism of ``mech`` over its cycle (``[check]`` settings).

    ``progress``: optional callable taking one line of text (e.g. print to stderr).
    ``curves``: also compute exact clearance-against-angle curves of the tightest
    pairs (``SweepResult.curves``), for plotting.
    ``gear_verification``: the train's mesh verification when already done (the
    build's, on the shipped gear files); else it is computed here.
    """
    say = progress or (lambda text: None)
    t0 = time.perf_counter()
    rep = CheckReport()
    if mech.planter is not None and mech.check.planter:
        say(f"planter: sweeping {poses or mech.check.poses} poses"
            + (" and verifying the gear meshes" if mech.check.gear_mesh else ""))
        rep.results.append(check_planter(mech.planter, mech.check, poses, curves=curves,
                                         gear_verification=gear_verification))
    if mech.picker is not None and mech.check.picker:
        say(f"picker: sweeping {poses or mech.check.poses} poses")
        rep.results.append(check_picker(mech.picker, mech.check, poses, curves=curves))
    rep.seconds = time.perf_counter() - t0
    return rep


def check_machine(mech, layout: MachineLayout, poses: int):
    """Sweep every picker part against every planter part over one crank turn."""
    parts = machine_parts(mech, layout)
    pairs = [(a.name, b.name) for a in mech.planter.parts for b in mech.picker.parts]
    angles = mech.picker.cycle(poses)
    return sweep("machine", parts, machine_poses(mech, layout), pairs, [], angles,
                 check=mech.check, angle_name=f"{mech.picker.angle_title} (deg); carrier at the "
                 "speed-chain ratio", refine_below=mech.check.refine_below)
