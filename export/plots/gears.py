"""Gear plots: both pitch curves with the cut outlines, and the transmission function."""
from __future__ import annotations

import math

import numpy as np

from export.plots.figure import REPORT_DPI, default_style, new_figure, save_png
from geargen.teeth import GearProfile


@default_style
def plot_gears(path, sun: GearProfile, idler: GearProfile, law, title: str = "") -> None:
    """Both pitch curves with the cut outlines (body frames), and the ratio i(chi)."""
    fig = new_figure(15, 5.2)
    a1, a2, a3 = fig.subplots(1, 3)
    for ax, g in ((a1, sun), (a2, idler)):
        o = np.vstack([g.body, g.body[:1]])
        ax.plot(*o.T, lw=0.6, color="tab:blue", label="outline")
        pc = g.body_pitch()
        ax.plot(*np.vstack([pc, pc[:1]]).T, "--", lw=0.8, color="tab:orange", label="pitch curve")
        ax.plot([0], [0], "k+", label="centre of rotation")
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)"); ax.set_ylabel("y (mm)")
        ax.set_title(f"{g.name}: z = {g.teeth}, m = {g.module:.4g} mm")
        ax.legend(loc="lower right", fontsize=8)
    chi = np.linspace(0.0, 2 * math.pi, 721)
    a3.plot(np.degrees(chi), law.ratio(chi), label="i = phi'(chi)")
    a3.plot(np.degrees(chi), np.degrees(law.phi(chi)) / 360.0, label="phi / 360 deg")
    a3.set_xlabel("chi (deg)"); a3.set_ylabel("ratio i, and phi / 360 deg (dimensionless)")
    a3.set_xlim(0, 360)
    a3.grid(alpha=0.3)
    a3.legend()
    a3.set_title("transmission function")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)
