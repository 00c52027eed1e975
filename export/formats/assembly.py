"""Assembly files: the dispatcher by format (GLB, STL, 3MF; the GIF: export/pipeline/animation.py).

The encoders return bytes (:mod:`export.formats.glb`, :mod:`export.formats.stl`,
:mod:`export.formats.threemf`); :func:`write_assembly` is the one place their
bytes go to a file.  The solids are posed by :func:`export.parts.assembly.posed_solids`.
"""
from __future__ import annotations

from pathlib import Path


from export.formats.glb import glb_bytes
from export.formats.stl import merged_stl_bytes
from export.formats.threemf import threemf_bytes

#: Encoder of each assembly format: solids [(name, solid, rgba)] -> bytes.
ENCODERS = {"glb": glb_bytes, "3mf": threemf_bytes, "stl": merged_stl_bytes}


def write_assembly(path, solids, fmt: str | None = None) -> str:
    """Write as ``fmt`` ("glb", "stl" or "3mf"; default by extension, else STL). Returns the format."""
    path = Path(path)
    ext = fmt or path.suffix.lower().lstrip(".")
    fmt = ext if ext in ENCODERS else "stl"
    path.write_bytes(ENCODERS[fmt](solids))
    return fmt
