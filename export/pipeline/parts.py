"""The part files: STL per part, DXF per plate, parts.json; ``geargen parts`` and the
build's parts stage (each file re-read and compared with its design)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from export.config import build_config
from export.formats.dxf import check_dxf
from export.formats.fidelity import check_files
from export.formats.flat_pattern import read_back_flat, write_flat_pattern
from export.formats.folders import atomic_output_dir, check_output_dir
from export.formats.gear_files import gear_solid, write_gear_dxf
from export.formats.json import write_json
from export.formats.part_files import profile_pieces, write_profile
from export.formats.stl import check_stl, write_stl
from export.parts.jaws import bend_note, jaw_flat_patterns
from export.parts.geometry import Part, Prism, Profile
from export.pipeline.check import start_check
from export.pipeline.context import BuildContext
from export.pipeline.records import MachineResult, PartsResult
from export.pipeline.mechanisms import Mechanisms, load_mechanisms
from export.workers import fork_map
from geargen import solid_kernel as kernel
from geargen import tolerances as tol
from geargen.verdict import Verdict
from linkage.duckbill import DuckbillDesign


def _piece_profiles(profile):
    """The separate pieces of a profile, each a Profile (outer ring + its holes)."""
    return [Profile((outer, *[h[::-1] for h in holes]), profile.circles)
            for outer, holes in profile_pieces(profile)]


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
        if part.gear is not None and len(part.prisms) == 1:
            # a cut gear: with its engraved phase mark, as `geargen gears` writes it
            pr = part.prisms[0]
            M = np.eye(4)
            M[2, 3] = pr.z0
            solid = kernel.transformed(gear_solid(part.gear, pr.z1 - pr.z0, part.bore), M)
        return _entry(write_stl(path, solid), "stl", part.name, part.material, None, count,
                      {"solid": solid, "prisms": tuple(prisms)})

    if kernel.body_count(part.solid()) == 1:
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
                       {"rings": prof.drawn_rings()})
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


def write_part_files(part: Part, folder: Path, dxf: list[dict] | None = None) -> list[dict]:
    """Write one part: STL per body, and a DXF per plate (per plate piece).

    Every STL holds exactly one body: a part whose solid falls apart (the claws,
    the picker block's cheeks and side pieces) gets one file per distinct piece
    with its ``count``.  Returns one entry per file: ``name``, ``kind``
    ("stl"/"dxf"), ``part``, ``material``, ``thickness`` (mm, plates), ``count``
    (how many to make) and ``design`` (what the file must be: for a DXF the
    profile rings, for an STL the solid and its prisms), which :func:`write_parts`
    hands to the file verification and does not write.  ``dxf``: the part's DXF entries
    when already written (:func:`write_dxf_files`).
    """
    if not part.files:      # a posed instance; its files come from its shape, written elsewhere
        return []
    stem = part.name.split(".", 1)[1]
    entries = _stl_files(part, folder, stem) + (_dxf_files(part, folder, stem) if dxf is None
                                                else dxf)
    for e in entries:       # per machine: the part's quantity of each piece
        e["count"] *= part.quantity
    return entries


def write_dxf_files(jobs: list[tuple[Part, Path]]) -> list[list[dict]]:
    """The DXF files of each (part, folder) of ``jobs``, on the build's jobs
    (:func:`export.workers.fork_map`: ezdxf and numpy, no solid; the arcs fitted to the
    gear outlines are most of the parts' writing time): their entries, in order."""
    for folder in {f for _, f in jobs}:
        folder.mkdir(parents=True, exist_ok=True)
    return fork_map(lambda job: _dxf_files(job[0], job[1], job[0].name.split(".", 1)[1])
                    if job[0].files else [], jobs)


def write_duckbill_parts(shapes, d: DuckbillDesign, folder, depth: float,
                         dxf: list | None = None) -> list[dict]:
    """STL per part, DXF per plate (the package's part writer) of the duckbill's
    ``shapes`` (the model's, built once), and a flat pattern per jaw.

    Returns the part writer's entries (``name``, kind, part, material, thickness,
    count per planter, ``design`` for the file verification).  The flat patterns'
    bend lines are read back here: a flat pattern without them is not shipped.
    ``dxf``: the shapes' DXF entries when already written (:func:`write_dxf_files`).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    dxf = dxf if dxf is not None else [None] * len(shapes)
    out = [e for part, dx in zip(shapes, dxf) for e in write_part_files(part, folder, dx)]
    shape = {p.name: p for p in shapes}
    # sheet-metal jaws: flat patterns (the right jaw's is the mirror image)
    for name, prof, bl, notes in jaw_flat_patterns(d, depth):
        q = write_flat_pattern(folder / f"{name.split('.', 1)[1]}_flat.dxf", prof, bl,
                               bend_note(d.jaws.thickness), notes)
        back = read_back_flat(q)["bends"]
        if len(back) != len(bl) or not all(np.allclose(np.array(got), np.array(want), atol=1e-9)
                                           for got, want in zip(back, bl)):
            raise RuntimeError(f"{q.name}: bend lines read back {back}, designed {bl}")
        out.append(_entry(q, "dxf", name, shape[name].material, d.spec.sheet_thickness,
                          shape[name].quantity, {"rings": prof.drawn_rings()}))
    return out


def _part_entry(p: Part, written: dict) -> dict:
    z0, z1 = p.z_range
    return {"name": p.name, "files": [e["path"] for e in written.get(p.name, [])],
            "quantity_of_profile": len(p.prisms) if _same_profile(p) else 1,
            "z": [z0, z1], "plate": p.plate, "note": p.note, "material": p.material,
            "placeholder": p.placeholder, "volume": round(kernel.volume(p.solid()), 3)}


def parts_manifest(mech: Mechanisms, written: dict) -> dict:
    out: dict[str, Any] = {"units": "mm", "mechanisms": {}}     # parts.json: JSON, open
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


def write_parts(mech: Mechanisms, folder, designs: dict | None = None, extra=()) -> dict:
    """Write every part's files into ``folder`` (which must exist). Returns the manifest.

    ``designs``, when given, is filled with path (relative to ``folder``) -> what the
    file must be (see :func:`write_part_files`), for the file verification.  ``extra``:
    (kind, parts) written the same way into ``folder/kind`` (the machine stage's
    distributor).
    """
    folder = Path(folder)
    planter = mech.planter
    duck = planter.duckbill if planter is not None else None
    # every DXF first, on the build's jobs; the STLs (solids) here
    jobs = [(part, folder / model.kind) for model in mech.models for part in model.parts]
    jobs += [(part, folder / "planter") for part in (planter.duckbill_shapes
                                                     if planter is not None and duck is not None
                                                     else ())]
    jobs += [(part, folder / kind) for kind, parts in extra for part in parts]
    dxf = iter(write_dxf_files(jobs))
    written = {}
    for model in mech.models:
        sub = folder / model.kind
        sub.mkdir(parents=True, exist_ok=True)
        for part in model.parts:
            written[part.name] = _file_paths(write_part_files(part, sub, next(dxf)), model.kind,
                                             designs)
    manifest = parts_manifest(mech, written)
    manifest["files"] = [e for model in mech.models for p in model.parts for e in written[p.name]]
    if planter is not None and duck is not None:      # (duck: the planter's duckbill)
        # the duckbill's shapes once each (instances in the model carry files = False)
        shapes = planter.duckbill_shapes
        entries = write_duckbill_parts(shapes, duck, folder / "planter",
                                       planter.dims.beak_depth,
                                       [next(dxf) for _ in shapes])
        manifest["files"] += _file_paths(entries, "planter", designs)
    for kind, parts in extra:
        sub = folder / kind
        sub.mkdir(parents=True, exist_ok=True)
        manifest["mechanisms"][kind] = {"parts": []}
        for part in parts:
            entries = _file_paths(write_part_files(part, sub, next(dxf)), kind, designs)
            manifest["files"] += entries
            manifest["mechanisms"][kind]["parts"].append(_part_entry(part, {part.name: entries}))
        for n in sorted({p.material for p in parts}):
            manifest["materials"].setdefault(n, mech.parts.library[n].as_dict())
    write_json(folder / "parts.json", manifest)
    return manifest


def parts_package(data: dict, out, force: bool = False) -> dict:
    """Every part as STL and plates as DXF into ``out`` (atomically); returns the manifest."""
    settings = build_config(data)                   # every table, before any solid is built
    check_output_dir(out, force)
    mech = load_mechanisms(settings)
    with atomic_output_dir(out, force) as tmp:
        return write_parts(mech, tmp)


_FIDELITY = (("dxf", "DXF region (OUTLINE minus HOLES) within {t} mm of the design profile, both ways",
              tol.DXF_FIDELITY_TOLERANCE),
             ("stl", "STL one body, volume within {v:g} rel. and mid-plate section within {t} mm "
                     "of the design", tol.STL_SECTION_TOLERANCE))


def fidelity_verdicts(folder: Path, designs: dict, fid) -> list[Verdict]:
    """One verdict row per file kind: every shipped file within its tolerance of its design
    (figure: the worst file's distance, mm); a shipped file with no design to compare
    with is a miss, not a silent pass."""
    verdicts = []
    for kind, label, t in _FIDELITY:
        rows_k = [f for f in fid if f.kind == kind]
        shipped = sorted(q.relative_to(folder).as_posix() for q in folder.rglob(f"*.{kind}"))
        if not rows_k and not shipped:
            continue
        worst = max(rows_k, key=lambda f: f.value) if rows_k else None
        missed = [f.path for f in rows_k if not f.ok] + \
            [f"{q} (no design to compare with)" for q in shipped if q not in designs]
        name = (f"{len(rows_k)} {label.format(t=t, v=tol.STL_VOLUME_RTOL)}: worst "
                + (f"{worst.value:.2e} mm ({worst.path})" if worst else "-")
                + (f"; MISSED: {', '.join(missed)}" if missed else ""))
        verdicts.append(Verdict(f"files.{kind}_fidelity", not missed, name,
                                worst.value if worst else None, t, "mm"))
    return verdicts


def stage_parts(ctx: BuildContext, machine: MachineResult | None = None) -> PartsResult:
    """Parts: STL per part and DXF per plate, each file re-read and checked."""
    # the interference check's plane distances on a free job while this stage, the gears
    # and the assembly write their files (its solids' part stays for the check stage)
    ahead = start_check(ctx.mechanisms, ctx.poses, curves=True)
    folder = ctx.path("parts/x").parent
    designs: dict[str, object] = {}     # file path -> its design (write_part_files)
    plan = None if machine is None else machine.distributor
    extra = () if plan is None else (("distributor", plan["parts"]),)
    manifest = write_parts(ctx.mechanisms, folder, designs, extra)
    ctx.meta["parts/parts.json"] = {"kind": "data"}
    for e in manifest["files"]:
        ctx.meta[f"parts/{e['path']}"] = {k: e[k] for k in ("kind", "part", "material",
                                                           "thickness", "count")
                                          if e.get(k) is not None}
    # verify what ships: every file re-read from disk against its part's design, its
    # format check on the same read (a file without a design gets the format check alone)
    fid = check_files(folder, designs)
    fmt = {folder / f.path: f.fmt for f in fid}
    stl = [fmt.get(p) or check_stl(p) for p in sorted(folder.rglob("*.stl"))]
    dxf = [fmt.get(p) or check_dxf(p) for p in sorted(folder.rglob("*.dxf"))]
    bad = [Path(c.path).name + ": " + ", ".join(c.problems) for c in stl + dxf if not c.ok]
    verdicts = []                        # no row for no files: "pass" would say too much
    if stl:                              # figure: the files that fail
        verdicts.append(Verdict(
            "files.stl_format", all(c.ok for c in stl), f"{len(stl)} STL files watertight, "
            "consistently wound, positive volume", sum(not c.ok for c in stl), 0, "files"))
    if dxf:
        verdicts.append(Verdict(
            "files.dxf_format", all(c.ok for c in dxf), f"{len(dxf)} DXF files in mm with "
            "closed, simple outlines", sum(not c.ok for c in dxf), 0, "files"))
    verdicts += fidelity_verdicts(folder, designs, fid)
    section = {"stl": len(stl), "dxf": len(dxf), "problems": bad,
               "parts": sorted({e["part"] for e in manifest["files"]}),
               "readback": [f.as_dict() for f in fid]}
    return PartsResult(sections={"parts": section}, verdicts=tuple(verdicts),
                       entries=tuple(manifest["files"]), readback=tuple(fid), problems=tuple(bad),
                       check_ahead=ahead)
