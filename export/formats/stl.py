"""Binary STL writing (trimesh) and the watertightness check."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import trimesh


def write_stl(path, mesh: trimesh.Trimesh) -> Path:
    """Write ``mesh`` as binary STL (mm); deterministic for equal meshes."""
    path = Path(path)
    path.write_bytes(trimesh.exchange.stl.export_stl(mesh))
    return path


@dataclass(frozen=True)
class StlCheck:
    path: str
    ok: bool
    watertight: bool
    winding_consistent: bool
    volume: float
    triangles: int
    problems: tuple


def check_stl(path) -> StlCheck:
    """Binary STL re-read: watertight, consistently wound, positive volume."""
    mesh = trimesh.load_mesh(str(path), file_type="stl", process=True)
    problems = []
    if not mesh.is_watertight:
        problems.append("not watertight")
    if not mesh.is_winding_consistent:
        problems.append("inconsistent winding")
    vol = float(mesh.volume)
    if not vol > 0:
        problems.append(f"volume {vol:g} <= 0")
    return StlCheck(path=str(path), ok=not problems, watertight=bool(mesh.is_watertight),
                    winding_consistent=bool(mesh.is_winding_consistent), volume=vol,
                    triangles=int(len(mesh.faces)), problems=tuple(problems))
