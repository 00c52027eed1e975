"""Assembly files: the dispatcher by format (GLB, STL, 3MF) and a side-view animation (GIF).

The encoders return bytes (:mod:`export.formats.glb`, :mod:`export.formats.stl`,
:mod:`export.formats.threemf`); :func:`write_assembly` is the one place their
bytes go to a file.  The solids are posed by :func:`export.parts.assembly.posed_solids`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from export.formats.glb import glb_bytes
from export.formats.stl import merged_stl_bytes
from export.formats.threemf import threemf_bytes
from export.parts.geometry import apply

#: Encoder of each assembly format: solids [(name, solid, rgba)] -> bytes.
ENCODERS = {"glb": glb_bytes, "3mf": threemf_bytes, "stl": merged_stl_bytes}


def write_assembly(path, solids, fmt: str | None = None) -> str:
    """Write as ``fmt`` ("glb", "stl" or "3mf"; default by extension, else STL). Returns the format."""
    path = Path(path)
    ext = fmt or path.suffix.lower().lstrip(".")
    fmt = ext if ext in ENCODERS else "stl"
    path.write_bytes(ENCODERS[fmt](solids))
    return fmt


def draw_parts(ax, parts, T: dict, k: int) -> None:
    """Side view of ``parts`` at pose ``k`` of their transforms ``T`` (name -> (K, 3, 3))."""
    from matplotlib.patches import PathPatch      # matplotlib is loaded only when drawing
    from matplotlib.path import Path as MPath
    for p in parts:
        rgba = np.asarray(p.color, float) / 255.0
        for pr in p.prisms[:1] if len(p.prisms) > 3 else p.prisms:
            verts, codes = [], []
            for ring in pr.profile.rings:
                r = apply(T[p.name][k], ring)
                verts += list(r) + [r[0]]
                codes += [MPath.MOVETO] + [MPath.LINETO] * (len(r) - 1) + [MPath.CLOSEPOLY]
            # add_artist, not add_patch: the caller fixes the limits, and add_patch's
            # data-limit update costs more than the drawing
            ax.add_artist(PathPatch(MPath(np.array(verts), codes), facecolor=rgba,
                                    edgecolor="k", linewidth=0.3, alpha=0.85))


def side_view_gif(path, model, frames: int = 36, fps: int = 12, extra=()) -> int:
    """Animate one cycle in side view (xy, parts drawn back to front by z). Returns frames."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    kind, label, angles = model.kind, model.angle_title, model.cycle(frames)
    parts = list(model.parts) + list(extra)
    T = model.transforms(angles)
    parts = [p for p in parts if p.name in T]
    order = sorted(parts, key=lambda p: p.z_range[0])
    pts = []
    for p in order:
        for pr in p.prisms:
            for ring in pr.profile.rings:
                pts.append(apply(T[p.name], ring).reshape(-1, 2))
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * float(np.max(hi - lo))
    fig, ax = plt.subplots(figsize=(6, 6), dpi=80)
    writer = PillowWriter(fps=fps)
    target = Path(path)
    tmp = target.with_name(target.name + ".gif")          # Pillow picks the format by suffix
    with writer.saving(fig, str(tmp), dpi=80):
        for k, ang in enumerate(angles):
            ax.clear()
            ax.set_xlim(lo[0] - pad, hi[0] + pad)
            ax.set_ylim(lo[1] - pad, hi[1] + pad)
            ax.set_aspect("equal")
            ax.set_title(f"{kind}: {label} {ang:+.1f} deg", fontsize=9)
            draw_parts(ax, order, T, k)
            writer.grab_frame()
    plt.close(fig)
    tmp.replace(target)
    return frames
