"""Picker plots: the claw-tip path, its speed and acceleration, the transmission angle."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from export.plots.figure import default_style, new_figure, save_png
from linkage.picker import PickerDesign, PickerMotion

_R2D = 180.0 / math.pi


@default_style
def write_picker_plots(design: PickerDesign, motion: PickerMotion, folder: Path) -> list[str]:
    """Write ``path.png``, ``speed_accel.png`` and ``transmission_angle.png``; return names."""
    names = []
    for name, draw in (("path.png", path_figure), ("speed_accel.png", speed_figure),
                       ("transmission_angle.png", transmission_figure)):
        save_png(draw(design, motion), folder / name)
        names.append(name)
    return names


def path_figure(design: PickerDesign, motion: PickerMotion):
    """Claw-tip path, pick and throw points, the linkage at both, the tray at the pick."""
    i_pick = int(np.argmin(np.abs(motion.t - design.pick_time)))
    fig = new_figure(7, 6)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(motion.G[:, 0], motion.G[:, 1], "-", color="C0", lw=1.6, label="claw tip G")
    ax.plot(motion.E[:, 0], motion.E[:, 1], ":", color="0.5", lw=1, label="rail hinge E")
    for i, lab, col in ((i_pick, "pick", "C3"), (0, "throw", "C2")):
        pts = np.array([motion.A[i], motion.B[i], motion.C[i], motion.D[i], motion.E[i],
                        motion.F[i], motion.G[i]])
        ax.plot(pts[[0, 1, 2, 3]][:, 0], pts[[0, 1, 2, 3]][:, 1], "-", color=col, lw=0.8, alpha=0.6)
        ax.plot(pts[[3, 4]][:, 0], pts[[3, 4]][:, 1], "-", color=col, lw=0.8, alpha=0.6)
        ax.plot(pts[[6, 5]][:, 0], pts[[6, 5]][:, 1], "-", color=col, lw=1.2, alpha=0.8)
        ax.plot(*motion.G[i], "o", color=col, ms=7,
                label=f"{lab} (t = {motion.t[i]:.3f} s)")
    ax.plot(*design.F, "ks", ms=5, label="block pivot F")
    ax.plot([0, design.d], [0, 0], "k^", ms=6, label="pivots D, A")
    # the tray surface at the pick: square to the rail there, through the claw tip
    rail = motion.G[i_pick] - motion.E[i_pick]
    n = np.array([-rail[1], rail[0]]) / max(float(np.hypot(*rail)), 1e-12)
    half = 0.5 * max(design.claw_pitch, 100.0)
    tray = np.array([motion.G[i_pick] - half * n, motion.G[i_pick] + half * n])
    ax.plot(tray[:, 0], tray[:, 1], "-", color="saddlebrown", lw=3, alpha=0.7,
            label=f"tray surface at the pick ({design.tray_angle * _R2D:.0f} deg)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("Claw tip path (frame: D at origin, A at (d, 0))")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig


def speed_figure(design: PickerDesign, motion: PickerMotion):
    """|v| and |a| of the claw tip G against time (seed Fig. 13)."""
    fig = new_figure(7, 6)
    ax1 = fig.add_subplot(2, 1, 1)
    ax1.plot(motion.t, motion.speed, color="C0", label="|v|")
    ax1.plot(motion.t, motion.vG[:, 0], color="C1", lw=0.8, label="vx")
    ax1.plot(motion.t, motion.vG[:, 1], color="C2", lw=0.8, label="vy")
    ax1.set_ylabel("velocity of G (mm/s)")
    ax1.set_xlabel("time since throw (s)")
    ax2 = fig.add_subplot(2, 1, 2, sharex=ax1)
    ax2.plot(motion.t, motion.accel, color="C0", label="|a|")
    ax2.plot(motion.t, motion.aG[:, 0], color="C1", lw=0.8, label="ax")
    ax2.plot(motion.t, motion.aG[:, 1], color="C2", lw=0.8, label="ay")
    ax2.set_ylabel("acceleration of G (mm/s$^2$)")
    ax2.set_xlabel("time since throw (s)")
    for ax in (ax1, ax2):
        ax.axvline(design.pick_time, color="C3", lw=0.8, ls="--")
        ax.axvline(0.0, color="C2", lw=0.8, ls="--")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
    ax1.set_title(f"Claw tip G at {design.speed_rpm:g} r/min (pick at t = {design.pick_time:.3f} s)")
    fig.tight_layout()
    return fig


def transmission_figure(design: PickerDesign, motion: PickerMotion):
    """Transmission angle against crank turn, with its minimum and the pick."""
    fig = new_figure(7, 4)
    ax = fig.add_subplot(1, 1, 1)
    turn = (motion.delta1 - design.crank_throw) * (1 if design.omega1 > 0 else -1) * _R2D
    ax.plot(turn, motion.gamma * _R2D, color="C0")
    ax.axhline(design.gamma_min * _R2D, color="C3", lw=0.8, ls="--",
               label=f"gamma_min = {design.gamma_min * _R2D:.2f} deg")
    ax.axvline(design.pick_time * abs(design.omega1) * _R2D, color="C3", lw=0.8, ls=":",
               label="pick")
    ax.set_xlabel("crank turn since throw (deg)")
    ax.set_ylabel("transmission angle (deg)")
    ax.set_title("Transmission angle over a crank revolution")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
