"""The hand-over animation: both mechanisms over one crank turn (GIF).

The layout and poses are :mod:`export.parts.machine_layout`'s.
"""
from __future__ import annotations

import numpy as np

from export.formats.assembly import draw_parts
from export.parts.geometry import apply
from export.parts.machine_layout import MachineLayout, machine_poses, shifted_picker_parts


def handover_gif(path, mech, layout: MachineLayout, frames: int = 36, fps: int = 12) -> int:
    """Side view of both mechanisms over one crank turn, the carrier at the speed ratio."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter
    from pathlib import Path

    angles = 360.0 * np.arange(frames) / frames
    T = machine_poses(mech, layout)(angles)
    parts = sorted(list(mech.planter.parts) + shifted_picker_parts(mech.picker, layout.dz),
                   key=lambda p: p.z_range[0])
    allp = np.concatenate([apply(T[p.name], ring).reshape(-1, 2)
                           for p in parts for pr in p.prisms for ring in pr.profile.rings])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * float(np.max(hi - lo))
    phi = layout.carrier_turn(angles)
    fig, ax = plt.subplots(figsize=(7, 6), dpi=80)
    writer = PillowWriter(fps=fps)
    target = Path(path)
    tmp = target.with_name(target.name + ".gif")
    with writer.saving(fig, str(tmp), dpi=80):
        for k in range(frames):
            ax.clear()
            ax.set_xlim(lo[0] - pad, hi[0] + pad)
            ax.set_ylim(lo[1] - pad, hi[1] + pad)
            ax.set_aspect("equal")
            ax.set_title(f"crank {angles[k]:.1f} deg from the throw, carrier "
                         f"{(phi[k] + 180) % 360 - 180:+.1f} deg from target 1", fontsize=9)
            draw_parts(ax, parts, T, k)
            writer.grab_frame()
    plt.close(fig)
    tmp.replace(target)
    return frames
