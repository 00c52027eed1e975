"""The assembly as a pipeline step: ``geargen assemble`` (one pose, or a GIF of a cycle)
and the build's assembly stage."""
from __future__ import annotations

from pathlib import Path

from export import workers
from export.formats.assembly import write_assembly
from export.formats.folders import atomic_output_file
from export.parts.assembly import posed_solids
from export.pipeline.context import BuildContext
from export.pipeline.records import StageResult
from export.pipeline.mechanisms import Mechanisms, load_checked
from geargen.errors import ConfigError


def assemble_file(data: dict, output, angle: float, mechanism: str = "all", frames: int = 36,
                  force: bool = False) -> tuple[str, int]:
    """Write the assembly file; returns (format, parts) or ("gif", frames)."""
    mech = load_checked(data, mechanism)
    if Path(output).suffix.lower() == ".gif":
        from export.pipeline.animation import side_view_gif  # matplotlib loads only when drawing
        if len(mech.models) > 1:
            raise ConfigError("--mechanism", "all", "planter or picker for a GIF (one mechanism per animation)")
        with atomic_output_file(output, force=force) as tmp:
            return "gif", side_view_gif(tmp, mech.models[0], frames, extra=mech.check_objects())
    solids = assemble(mech, angle)
    with atomic_output_file(output, force=force) as tmp:
        fmt = write_assembly(tmp, solids, Path(output).suffix.lower().lstrip("."))
    return fmt, len(solids)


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
        # drawn in the background when a job is free (export.workers)
        workers.in_background(side_view_gif, folder / f"{model.kind}.gif", model, frames,
                              extra=objects)
        names.append(f"{model.kind}.gif")
    return names


#: The input angle of the build's assembly files (target 1 / the throwing dead point).
BUILD_ANGLE = 0.0


def stage_assembly(ctx: BuildContext) -> StageResult:
    """Assembly: GLB and STL at the assembly pose, side-view animation per mechanism."""
    names = write_assembly_package(ctx.mechanisms, ctx.path("assembly/x").parent, BUILD_ANGLE,
                                   animation=ctx.animation)
    files = [f"assembly/{n}" for n in names]
    return StageResult(sections={"assembly": {"files": files, "angle": BUILD_ANGLE}}, verdicts=())
