"""Picker results: summary dictionary, its text and the motion table (plots: export/plots/picker.py)."""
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
