"""Picker results: summary dictionary, JSON, motion table and plots.

Plots are drawn on a bare :class:`matplotlib.figure.Figure` with the Agg canvas
(no global backend state) and saved without a Software/date stamp, so the PNG
bytes depend only on the config.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from export.formats.json import json_text
from linkage.picker import PickerDesign, PickerMotion, claw_row

_R2D = 180.0 / math.pi


def _deg(x: float) -> float:
    return float(x) * _R2D


def _r(x, nd=6):
    return round(float(x), nd) + 0.0  # no "-0.0"


def _pt(p) -> list[float]:
    return [_r(p[0]), _r(p[1])]


#: Units of the picker summary's scalar entries (the report's table gives them).
PICKER_UNITS = {"a": "mm", "b": "mm", "c": "mm", "d": "mm", "e": "mm", "g": "mm", "f1": "mm",
                "f2": "mm", "alpha0": "deg", "alpha1": "deg", "alpha2": "deg",
                "tray_angle": "deg", "beta0": "deg", "K": "(ratio)", "psi": "deg",
                "theta": "deg", "pick_time": "s", "period": "s", "speed_rpm": "r/min",
                "throughput": "plants/min"}


def picker_summary(design: PickerDesign, motion: PickerMotion) -> dict:
    """JSON-ready summary (mm, deg, s, mm/s, mm/s^2); never contains NaN.

    ``motion`` is one full cycle from :func:`linkage.picker.cycle_crank_angles`.
    """
    i_pick = int(np.argmin(np.abs(motion.t - design.pick_time)))
    gam = motion.gamma
    out = {
        "a": _r(design.a), "b": _r(design.b), "c": _r(design.c), "d": _r(design.d),
        "e": _r(design.e), "g": _r(design.g),
        "f1": _r(design.f1), "f2": _r(design.f2),
        "alpha0": _r(_deg(design.alpha0)), "alpha1": _r(_deg(design.alpha1)),
        "alpha2": _r(_deg(design.alpha2)), "tray_angle": _r(_deg(design.tray_angle)),
        "F": _pt(design.F), "beta0": _r(_deg(design.beta0)),
        "transmission_angle": [_r(_deg(design.gamma_min)), _r(_deg(design.gamma_max))],
        "K": _r(design.K, 9), "psi": _r(_deg(design.psi)), "theta": _r(_deg(design.theta)),
        "grashof": design.grashof,
        "branch": "up" if design.branch == 1 else "down",
        "speed_rpm": _r(design.speed_rpm), "period": _r(design.period),
        "pick_at": design.pick_at,
        "pick_time": _r(design.pick_time), "throw_time": 0.0,
        "dead_points": {
            "throw": {"crank_angle": _r(_deg(design.crank_throw)),
                      "rocker_angle": _r(_deg(design.rocker_throw)), "t": 0.0,
                      "E": _pt(design.E_throw), "G": _pt(design.G_throw),
                      "speed_G": float(f"{motion.speed[0]:.3e}")},
            "pick": {"crank_angle": _r(_deg(design.crank_pick)),
                     "rocker_angle": _r(_deg(design.rocker_pick)), "t": _r(design.pick_time),
                     "E": _pt(design.E_pick), "G": _pt(design.G_pick),
                     "speed_G": float(f"{motion.speed[i_pick]:.3e}")},
        },
        "rail_at_throw_from_vertical": _r(_deg(design.rail_at_throw)),
        "slide_range": [_r(design.f_min), _r(design.f_max)],
        "delta4": _r(_deg(design.delta4)),
        "max_speed_G": _r(float(motion.speed.max())),
        "max_accel_G": _r(float(motion.accel.max())),
        "accel_G_at_pick": _r(float(motion.accel[i_pick])),
        "accel_G_at_throw": _r(float(motion.accel[0])),
        "G_extent": {"x": [_r(motion.G[:, 0].min()), _r(motion.G[:, 0].max())],
                     "y": [_r(motion.G[:, 1].min()), _r(motion.G[:, 1].max())]},
        "transmission_angle_sampled": [_r(_deg(gam.min())), _r(_deg(gam.max()))],
        "claws": design.claws, "claw_pitch": _r(design.claw_pitch),
        "claw_row": [_r(z) for z in claw_row(design)],
        "throughput": _r(design.throughput),
        "units": {"length": "mm", "angle": "deg", "time": "s", "speed": "mm/s",
                  "accel": "mm/s^2", "throughput": "plants/min"},
    }
    json_text(out)  # raises if anything slipped through as NaN/inf
    return out


def summary_text(s: dict) -> str:
    """A few readable lines for the terminal."""
    tmin, tmax = s["transmission_angle"]
    return "\n".join([
        f"crank-rocker  a = {s['a']:.3f}  b = {s['b']:.3f}  c = {s['c']:.3f}  d = {s['d']:.3f} mm",
        f"              psi = {s['psi']:.3f} deg  K = {s['K']:.4f}  theta = {s['theta']:.3f} deg  "
        f"transmission angle {tmin:.2f} .. {tmax:.2f} deg",
        f"              {s['grashof']}",
        f"rail          e = {s['e']:.2f}  f1 = {s['f1']:.2f}  f2 = {s['f2']:.2f} mm  "
        f"alpha0 = {s['alpha0']:.2f}  alpha1 = {s['alpha1']:.2f}  alpha2 = {s['alpha2']:.2f}  "
        f"beta0 = {s['beta0']:.3f} deg",
        f"              F = ({s['F'][0]:.2f}, {s['F'][1]:.2f}) mm  slide {s['slide_range'][0]:.2f} .. "
        f"{s['slide_range'][1]:.2f} mm  rail at throw {s['rail_at_throw_from_vertical'] + 0.0:+.3f} deg "
        "from vertical",
        f"timing        {s['speed_rpm']:g} r/min, period {s['period']:.3f} s, throw at t = 0, "
        f"pick ({s['pick_at']} dead point) at t = {s['pick_time']:.4f} s",
        f"claw tip G    pick ({s['dead_points']['pick']['G'][0]:.2f}, "
        f"{s['dead_points']['pick']['G'][1]:.2f})  throw ({s['dead_points']['throw']['G'][0]:.2f}, "
        f"{s['dead_points']['throw']['G'][1]:.2f}) mm  max |v| = {s['max_speed_G']:.1f} mm/s  "
        f"max |a| = {s['max_accel_G']:.1f} mm/s^2",
        f"throughput    {s['claws']} claws x {s['speed_rpm']:g} r/min = {s['throughput']:g} plants/min",
    ])


_COLUMNS = ["t", "delta1", "delta2", "delta3", "delta4", "delta5", "delta6",
            "omega1", "omega2", "omega3", "omega5", "omega6",
            "eps1", "eps2", "eps3", "eps5", "eps6", "f", "f_dot", "f_ddot",
            "Bx", "By", "Cx", "Cy", "Ex", "Ey", "Gx", "Gy", "vGx", "vGy", "aGx", "aGy",
            "speed", "accel", "gamma"]


def write_motion_csv(motion: PickerMotion, path: Path) -> None:
    """One row per sample; angles in deg, rates in deg/s and deg/s^2, mm, s."""
    ang = {"delta1", "delta2", "delta3", "delta4", "delta5", "delta6", "omega1", "omega2",
           "omega3", "omega5", "omega6", "eps1", "eps2", "eps3", "eps5", "eps6", "gamma"}
    cols = []
    for name in _COLUMNS:
        if name[-1] in "xy" and name[:-1] in ("B", "C", "E", "G", "vG", "aG"):
            cols.append(getattr(motion, name[:-1])[:, 0 if name[-1] == "x" else 1])
        else:
            v = getattr(motion, name)
            cols.append(v * _R2D if name in ang else v)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(_COLUMNS)
        for row in np.column_stack(cols):
            w.writerow([f"{x:.9g}" for x in row])


def _figure(w=7.0, h=5.0):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(w, h), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path: Path) -> None:
    fig.savefig(path, format="png", metadata={"Software": None})


def write_picker_plots(design: PickerDesign, motion: PickerMotion, folder: Path) -> list[str]:
    """Write ``path.png``, ``speed_accel.png`` and ``transmission_angle.png``; return names."""
    i_pick = int(np.argmin(np.abs(motion.t - design.pick_time)))
    names = []
    # 1. claw-tip path, pick and throw points, linkage at the pick
    fig = _figure(7, 6)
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
            label=f"tray surface at the pick ({_deg(design.tray_angle):.0f} deg)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("Claw tip path (frame: D at origin, A at (d, 0))")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    _save(fig, folder / "path.png")
    names.append("path.png")
    # 2. |v| and |a| of G against time (seed Fig. 13)
    fig = _figure(7, 6)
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
    _save(fig, folder / "speed_accel.png")
    names.append("speed_accel.png")
    # 3. transmission angle against crank angle
    fig = _figure(7, 4)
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
    _save(fig, folder / "transmission_angle.png")
    names.append("transmission_angle.png")
    return names
