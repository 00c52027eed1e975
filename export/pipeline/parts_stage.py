"""The parts as a pipeline step: ``geargen parts`` and the build's parts stage.

The part models and writers themselves are :mod:`export.pipeline.parts`.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from export.config import build_config
from export.formats.dxf import check_dxf
from export.formats.fidelity import check_files
from export.formats.folders import atomic_output_dir, check_output_dir
from export.formats.stl import check_stl
from export.pipeline.context import BuildContext, StageResult
from export.pipeline.parts import load_mechanisms, write_parts
from geargen import tolerances as tol


def parts_package(data: dict, out, force: bool = False) -> dict:
    """Every part as STL and plates as DXF into ``out`` (atomically); returns the manifest."""
    build_config(data)                              # every table, before any solid is built
    check_output_dir(out, force)
    mech = load_mechanisms(data)
    with atomic_output_dir(out, force) as tmp:
        return write_parts(mech, tmp)


_FIDELITY = (("dxf", "DXF region (OUTLINE minus HOLES) within {t} mm of the design profile, both ways",
              tol.DXF_FIDELITY_TOLERANCE),
             ("stl", "STL one body, volume within {v:g} rel. and mid-plate section within {t} mm "
                     "of the design", tol.STL_SECTION_TOLERANCE))


@dataclass(frozen=True)
class PartsResult(StageResult):
    """The parts stage; ``entries`` are the parts manifest's file rows (the report's table),
    ``readback`` each shipped file compared with its design."""
    entries: tuple = ()
    readback: tuple = ()
    problems: tuple[str, ...] = ()


def fidelity_verdicts(folder: Path, designs: dict, fid) -> dict:
    """One verdict row per file kind: every shipped file within its tolerance of its design;
    a shipped file with no design to compare with is a miss, not a silent pass."""
    verdicts = {}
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
        verdicts[name] = not missed
    return verdicts


def stage_parts(ctx: BuildContext) -> PartsResult:
    """Parts: STL per part and DXF per plate, each file re-read and checked."""
    folder = ctx.path("parts/x").parent
    designs = {}
    manifest = write_parts(ctx.mechanisms, folder, designs)
    ctx.meta["parts/parts.json"] = {"kind": "data"}
    for e in manifest["files"]:
        ctx.meta[f"parts/{e['path']}"] = {k: e[k] for k in ("kind", "part", "material",
                                                           "thickness", "count")
                                          if e.get(k) is not None}
    stl = [check_stl(p) for p in sorted(folder.rglob("*.stl"))]
    dxf = [check_dxf(p) for p in sorted(folder.rglob("*.dxf"))]
    bad = [Path(c.path).name + ": " + ", ".join(c.problems) for c in stl + dxf if not c.ok]
    verdicts = {f"{len(stl)} STL files watertight, consistently wound, positive volume":
                all(c.ok for c in stl),
                f"{len(dxf)} DXF files in mm with closed, simple outlines": all(c.ok for c in dxf)}
    # verify what ships: every file re-read from disk against its part's design
    fid = check_files(folder, designs)
    verdicts.update(fidelity_verdicts(folder, designs, fid))
    section = {"stl": len(stl), "dxf": len(dxf), "problems": bad,
               "parts": sorted({e["part"] for e in manifest["files"]}),
               "readback": [f.as_dict() for f in fid]}
    return PartsResult(sections={"parts": section}, verdicts=verdicts,
                       files=tuple(f"parts/{e['path']}" for e in manifest["files"]),
                       entries=tuple(manifest["files"]), readback=tuple(fid), problems=tuple(bad))
