"""Animation frames: side views (xy) of posed parts, drawn back to front by z.

Each function returns the frames as (H, W, 4) uint8 arrays; :mod:`export.formats.gif`
encodes them and :mod:`export.pipeline.animation` writes the file.
"""
from __future__ import annotations

import numpy as np
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MPath

from export.parts.geometry import apply
from export.plots.figure import default_style, new_figure, rgba_frame

#: The GIFs' resolution: a 6 x 6 inch frame is 480 x 480 pixels.
FRAME_DPI = 80


def draw_parts(ax, parts, T: dict, k: int) -> None:
    """Side view of ``parts`` at pose ``k`` of their transforms ``T`` (name -> (K, 3, 3))."""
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


def side_view_frames(parts, T: dict, titles, size) -> list[np.ndarray]:
    """One frame per title: ``parts`` (in drawing order) at pose k of ``T``, with the
    same limits in every frame (all poses' outlines plus a 5 % margin)."""
    allp = np.concatenate([apply(T[p.name], ring).reshape(-1, 2)
                           for p in parts for pr in p.prisms for ring in pr.profile.rings])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * float(np.max(hi - lo))
    fig = new_figure(*size, dpi=FRAME_DPI)
    ax = fig.subplots()
    frames = []
    for k, title in enumerate(titles):
        ax.clear()
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.set_title(title, fontsize=9)
        draw_parts(ax, parts, T, k)
        frames.append(rgba_frame(fig))
    return frames


@default_style
def cycle_frames(model, frames: int = 36, extra=()) -> list[np.ndarray]:
    """One cycle of a planter or picker model (and the ``extra`` parts it poses)."""
    kind, label, angles = model.kind, model.angle_title, model.cycle(frames)
    T = model.transforms(angles)
    parts = [p for p in list(model.parts) + list(extra) if p.name in T]
    order = sorted(parts, key=lambda p: p.z_range[0])
    return side_view_frames(order, T, [f"{kind}: {label} {a:+.1f} deg" for a in angles], (6, 6))


@default_style
def handover_frames(parts, T: dict, crank_turns, carrier_turns) -> list[np.ndarray]:
    """Both mechanisms at the hand-over: ``parts`` posed by ``T`` at each crank turn (deg),
    titled with it and the carrier turn (deg) the speed ratio gives."""
    order = sorted(parts, key=lambda p: p.z_range[0])
    titles = [f"crank {a:.1f} deg from the throw, carrier {(c + 180) % 360 - 180:+.1f} deg "
              "from target 1" for a, c in zip(crank_turns, carrier_turns)]
    return side_view_frames(order, T, titles, (7, 6))
