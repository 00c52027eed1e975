"""Animation frames: side views (xy) of posed parts, drawn back to front by z.

Each function returns the frames as (H, W, 4) uint8 arrays; :mod:`export.formats.gif`
encodes them and :mod:`export.pipeline.animation` writes the file.
"""
from __future__ import annotations

import numpy as np
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MPath

from export.parts.geometry import apply
from export.parts.planter import PlanterModel
from export.plots.figure import default_style, new_figure, rgba_frame

#: The GIFs' resolution (dots per inch of the frame figure) and their width: every frame
#: is FRAME_WIDTH pixels wide, its height follows the machine's extent so that the
#: machine fills the frame (between FRAME_ASPECT_LIMITS x the width).
FRAME_DPI = 100
FRAME_WIDTH = 800
FRAME_ASPECT_LIMITS = (0.6, 1.6)
#: The frame's margins (figure fractions) for the title and the labelled axes.
FRAME_MARGINS = dict(left=0.1, right=0.98, bottom=0.07, top=0.95)
#: Soil below the soil line drawn in the frames (mm), as a band.
SOIL_BAND = 40.0


def part_paths(parts, T: dict, k: int) -> list:
    """The outlines of ``parts`` at pose ``k`` of their transforms ``T`` (name -> (K, 3, 3)),
    one closed path per drawn prism, in drawing order (with :func:`draw_parts`)."""
    paths = []
    for p in parts:
        for pr in p.prisms[:1] if len(p.prisms) > 3 else p.prisms:
            verts, codes = [], []
            for ring in pr.profile.rings:
                r = apply(T[p.name][k], ring)
                verts += [r, r[:1]]
                codes += [MPath.MOVETO] + [MPath.LINETO] * (len(r) - 1) + [MPath.CLOSEPOLY]
            paths.append(MPath(np.concatenate(verts), codes))
    return paths


def draw_parts(ax, parts, T: dict, k: int) -> list:
    """Side view of ``parts`` at pose ``k`` of their transforms ``T`` (name -> (K, 3, 3));
    returns the patches added (one per path of :func:`part_paths`)."""
    colors = [np.asarray(p.color, float) / 255.0
              for p in parts for _ in (p.prisms[:1] if len(p.prisms) > 3 else p.prisms)]
    # add_artist, not add_patch: the caller fixes the limits, and add_patch's
    # data-limit update costs more than the drawing
    return [ax.add_artist(PathPatch(path, facecolor=rgba, edgecolor="k", linewidth=0.3,
                                    alpha=0.85))
            for path, rgba in zip(part_paths(parts, T, k), colors)]


def frame_size(lo, hi) -> tuple[float, float]:
    """(width, height) in inches of a frame FRAME_WIDTH pixels wide whose axes box has the
    aspect of the data box ``lo``..``hi`` (so an equal-aspect drawing fills it)."""
    m = FRAME_MARGINS
    w_axes, h_share = m["right"] - m["left"], m["top"] - m["bottom"]
    aspect = float(hi[1] - lo[1]) / max(float(hi[0] - lo[0]), 1e-9)
    width = FRAME_WIDTH / FRAME_DPI
    height = width * w_axes * aspect / h_share
    lo_h, hi_h = FRAME_ASPECT_LIMITS
    return width, min(max(height, lo_h * width), hi_h * width)


def side_view_frames(parts, T: dict, titles, soil_y: float | None = None) -> list[np.ndarray]:
    """One frame per title: ``parts`` (in drawing order) at pose k of ``T``, with the
    same limits in every frame (all poses' outlines plus a 3 % margin, and the soil
    line ``soil_y`` with a band of soil below it when given), FRAME_WIDTH pixels wide,
    the machine filling it; axes in mm.

    The axes (limits, labels, ticks, soil) and the parts' patches are set up once and only
    the patches' paths and the title change between frames (clearing the axes rebuilt its
    ticks every frame, most of a frame's cost; the pixels are the same)."""
    allp = np.concatenate([apply(T[p.name], ring).reshape(-1, 2)
                           for p in parts for pr in p.prisms for ring in pr.profile.rings])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    if soil_y is not None:
        lo[1] = min(lo[1], soil_y - SOIL_BAND)
        hi[1] = max(hi[1], soil_y)
    pad = 0.03 * float(np.max(hi - lo))
    lo, hi = lo - pad, hi + pad
    fig = new_figure(*frame_size(lo, hi), dpi=FRAME_DPI)
    ax = fig.subplots()
    fig.subplots_adjust(**FRAME_MARGINS)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (mm)", fontsize=9)
    ax.set_ylabel("y (mm)", fontsize=9)
    ax.tick_params(labelsize=8)
    if soil_y is not None:       # added before the parts: drawn under them
        ax.axhspan(lo[1], soil_y, color="#c8a878", alpha=0.35, lw=0)
        ax.axhline(soil_y, color="saddlebrown", lw=1.2)
        ax.text(hi[0], soil_y, " soil ", ha="right", va="bottom", fontsize=8,
                color="saddlebrown")
    frames: list[np.ndarray] = []
    patches: list = []
    for k, title in enumerate(titles):
        ax.set_title(title, fontsize=10)
        if not patches:
            patches = draw_parts(ax, parts, T, k)
        else:                    # the same patches, moved: making them was a third of a frame
            for patch, path in zip(patches, part_paths(parts, T, k)):
                patch.set_path(path)
        frames.append(rgba_frame(fig))
    return frames


@default_style
def cycle_frames(model, frames: int = 36, extra=()) -> list[np.ndarray]:
    """One cycle of a planter or picker model (and the ``extra`` parts it poses)."""
    kind, label, angles = model.kind, model.angle_title, model.cycle(frames)
    T = model.transforms(angles)
    parts = [p for p in list(model.parts) + list(extra) if p.name in T]
    order = sorted(parts, key=lambda p: p.z_range[0])
    soil_y = model.cfg.case.soil_y if isinstance(model, PlanterModel) else None
    return side_view_frames(order, T, [f"{kind}: {label} {a:+.1f} deg" for a in angles], soil_y)


@default_style
def handover_frames(parts, T: dict, crank_turns, carrier_turns,
                    soil_y: float | None = None) -> list[np.ndarray]:
    """Both mechanisms at the hand-over: ``parts`` posed by ``T`` at each crank turn (deg),
    titled with it and the carrier turn (deg) the speed ratio gives; the soil line
    ``soil_y`` (planter frame).  The pots (``pot_k``) are drawn last, over the funnels, cups
    and jaws they pass through, so their journey shows."""
    order = sorted(parts, key=lambda p: (p.name.startswith("pot_"), p.z_range[0]))
    titles = [f"crank {a:.1f} deg from the throw, carrier {(c + 180) % 360 - 180:+.1f} deg "
              "from target 1" for a, c in zip(crank_turns, carrier_turns)]
    return side_view_frames(order, T, titles, soil_y)
