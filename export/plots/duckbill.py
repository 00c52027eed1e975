"""Duckbill plots: jaw angle and gaps against chi, the cam's pressure angle, the cam itself."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from export.plots.figure import REPORT_DPI, default_style, new_figure, save_png
from linkage.duckbill import EVENTS, DuckbillDesign


@default_style
def plot_duckbill(folder, d: DuckbillDesign) -> list[str]:
    """Three PNGs: jaw angle and gap against chi, pressure angle against cam angle, the cam."""
    names = []
    for name, draw in (("duckbill_opening.png", opening_figure),
                       ("duckbill_pressure.png", pressure_figure), ("duckbill_cam.png", cam_figure)):
        save_png(draw(d), Path(folder) / name, REPORT_DPI)
        names.append(name)
    return names


def opening_figure(d: DuckbillDesign):
    """Jaw angle, clear gap and tip gap against the idler angle, with the timing events."""
    chi = np.degrees(d.chi)
    fig = new_figure(9, 4.8)
    ax = fig.subplots()
    ax.plot(chi, np.degrees(d.jaw), lw=1.6, label="jaw angle (deg)")
    ax2 = ax.twinx()
    ax2.plot(chi, d.clear_gap, color="tab:green", lw=1.2, label="clear gap (mm)")
    ax2.plot(chi, d.tip_gap, color="tab:olive", lw=1.0, ls="--", label="tip gap (mm)")
    ax2.axhline(d.spec.pot_diameter + d.spec.pot_clearance, color="tab:red", lw=0.8, ls=":",
                label="pot + clearance")
    for name, v in zip(EVENTS, d.timing.chi):
        ax.axvline(math.degrees(v), color="0.5", lw=0.8, ls="--")
        ax.text(math.degrees(v), ax.get_ylim()[1] * 0.98, name, rotation=90, va="top", fontsize=7)
    ax.axvline(math.degrees(d.timing.soil_exit), color="tab:brown", lw=0.8)
    ax.axvline(math.degrees(d.timing.receiving), color="tab:purple", lw=0.8)
    ax.set_xlabel("idler angle chi (deg from target 1)")
    ax.set_ylabel("jaw angle (deg)")
    ax2.set_ylabel("gap (mm)")
    ax.set_title("duckbill opening (brown: soil exit, purple: receiving point)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper right")
    return fig


def pressure_figure(d: DuckbillDesign):
    """The cam's pressure angle against cam angle, with its limit."""
    fig = new_figure(9, 4.2)
    ax = fig.subplots()
    ax.plot(np.degrees(d.gamma), np.degrees(d.pressure), lw=1.4, label="pressure angle")
    ax.axhline(d.spec.pressure_angle_limit, color="tab:red", ls=":", label="limit")
    ax.set_xlabel("cam angle (deg, cam turn relative to the fixing plate)")
    ax.set_ylabel("pressure angle (deg)")
    ax.set_title(f"max {d.max_pressure_angle:.2f} deg at cam angle {d.max_pressure_at:.1f} deg")
    ax.legend(fontsize=8)
    return fig


def cam_figure(d: DuckbillDesign):
    """The cam profile, its pitch curve, the follower lever and roller when closed."""
    fig = new_figure(6, 6)
    ax = fig.subplots()
    Q, P = d.pitch_curve, d.profile
    ax.plot(*np.vstack([Q, Q[:1]]).T, lw=0.8, ls="--", label="pitch curve (roller centre)")
    ax.fill(*P.T, alpha=0.3, label="cam profile")
    ax.plot(0, 0, "k+")
    piv = np.asarray(d.cam.pivot)
    C = d.cam.roller_centre(d.cam.alpha_closed)
    ax.plot(*np.vstack([piv, C]).T, "k-", lw=2, label="follower lever (closed, target 1)")
    t = np.linspace(0, 2 * math.pi, 90)
    ax.plot(C[0] + d.spec.roller_radius * np.cos(t), C[1] + d.spec.roller_radius * np.sin(t), "k-", lw=1)
    ax.set_aspect("equal")
    ax.set_title(f"cam (plate frame at target 1); convex rho_min {d.min_convex_radius:.2f} mm")
    ax.legend(fontsize=8, loc="lower left")
    return fig
