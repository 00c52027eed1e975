"""Duckbill plots: jaw angle and gaps against chi, the cam's pressure angle, the cam itself."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from export.plots.figure import REPORT_DPI, default_style, new_figure, save_png
from linkage.duckbill import DuckbillDesign
from linkage.duckbill_config import EVENTS


@default_style
def plot_duckbill(folder, d: DuckbillDesign) -> list[str]:
    """Four PNGs: jaw angle and gap against chi, pressure angle against cam angle, the cam,
    the drive's jaw angle and transmission angles against the follower swing."""
    names = []
    for name, draw in (("duckbill_opening.png", opening_figure),
                       ("duckbill_pressure.png", pressure_figure), ("duckbill_cam.png", cam_figure),
                       ("duckbill_drive.png", drive_figure)):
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
    ax2.axhline(d.pot_top + d.spec.pot_clearance, color="tab:red", lw=0.8, ls=":",
                label="pot + clearance")
    for name, v in zip(EVENTS, d.timing.chi):
        ax.axvline(math.degrees(v) % 360.0, color="0.5", lw=0.8, ls="--")
        ax.text(math.degrees(v) % 360.0, ax.get_ylim()[1] * 0.98, name, rotation=90, va="top",
                fontsize=7)
    ax.axvline(math.degrees(d.timing.soil_exit) % 360.0, color="tab:brown", lw=0.8)
    ax.axvline(math.degrees(d.timing.receiving) % 360.0, color="tab:purple", lw=0.8)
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


def drive_figure(d: DuckbillDesign):
    """The drive: jaw angle against the follower swing with the angle the pot needs and the
    designed opening; the transmission angle of each joint over the stroke with its limit."""
    v = d.drive
    s = np.linspace(0.0, v.swing_open, 241)
    delta, _ = v.jaw_of_swing(s)
    mu = v.transmission_angles(v.alpha_closed - s)
    fig = new_figure(11, 4.4)
    a1, a2 = fig.subplots(1, 2)
    a1.plot(np.degrees(s), np.degrees(delta), lw=1.6, label="jaw angle (push rod, yoke, links)")
    a1.plot(np.degrees(s), np.degrees(s) * d.spec.jaw_ratio, lw=0.8, ls="--", color="0.5",
            label=f"constant ratio {d.spec.jaw_ratio:g} (for comparison)")
    a1.axhline(d.jaw_angle_needed, color="tab:red", ls=":", lw=0.9,
               label=f"needed for the pot {d.jaw_angle_needed:.2f} deg")
    a1.axhline(d.jaw_angle, color="tab:green", ls=":", lw=0.9, label=f"designed {d.jaw_angle:g} deg")
    a1.set_xlabel("follower swing from closed (deg)")
    a1.set_ylabel("jaw angle (deg)")
    a1.set_title(f"drive: follower {math.degrees(v.swing_open):.2f} deg opens the jaws {d.jaw_angle:g} deg")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    for name, m in mu.items():
        a2.plot(np.degrees(s), np.degrees(m), lw=1.2, label=name)
    a2.axhline(v.spec.transmission_limit, color="tab:red", ls=":", lw=0.9, label="limit")
    a2.set_ylim(0, 92)
    a2.set_xlabel("follower swing from closed (deg)")
    a2.set_ylabel("transmission angle (deg)")
    a2.set_title("transmission angle of each drive joint")
    a2.legend(fontsize=8, loc="lower right")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    return fig
