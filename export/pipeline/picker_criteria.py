"""Seed 001's picker criteria in the build (:mod:`linkage.picker_criteria`): the results,
the ``picker.criteria`` section of summary.json and the verdict rows.

Each row names its source (seed 001's section, figure or equation), its figure and its
limit; a missed one says MISSED.
"""
from __future__ import annotations

import math

from export.formats.json import json_number
from geargen.verdict import Verdict
from linkage.picker_criteria import (Insertion, grip_window, rocker_range, throw_motion,
                                     tray_tilt)

#: The needles reach at least this fraction of the pot's height (they hold it by the substrate).
INSERTION_MIN_FRACTION = 0.5
#: The needle tips stay this far above the cell floor (mm): they must not hit the tray.
INSERTION_FLOOR_CLEARANCE = 2.0


def picker_criteria(design, criteria, check) -> dict:
    """name -> result object for the design, its ``[picker]`` criteria inputs and ``[check]``'s
    tray (``tray_cell`` opening, ``tray_depth``, ``insertion``)."""
    c = criteria
    return {
        "tray_tilt": tray_tilt(math.degrees(design.tray_angle), c.tray_cog_height[1],
                               c.tray_support_distance, c.tray_support_height, check.tray_cell,
                               c.tray_cell_bottom, check.tray_depth, c.tray_friction_angle),
        "rocker_e": rocker_range(design, check.tray_depth, check.insertion),
        "throw": throw_motion(design, c.throw_speed_limit, c.throw_accel_limit),
        "grip": grip_window(design, c.grip_tolerance, c.cylinder_stroke_time),
        "insertion": Insertion(insertion=check.insertion, pot_height=check.tray_depth,
                               min_fraction=INSERTION_MIN_FRACTION,
                               floor_clearance=INSERTION_FLOOR_CLEARANCE),
    }


def _state(ok: bool) -> str:
    return "met" if ok else "MISSED"


def criteria_rows(res: dict) -> list[dict]:
    """One row per criterion: id, source, figure, limit, status, text; ``value``, ``bound``
    and ``unit``: the judged number and its limit (the throw: the larger of |v_x| and |a_x|
    as a share of its limit, both judged)."""
    t, e, th, g, ins = (res[k] for k in ("tray_tilt", "rocker_e", "throw", "grip", "insertion"))
    throw_share = max(abs(th.vx) / th.speed_limit, abs(th.ax) / th.accel_limit)
    return [
        {"id": "picker.tray_tilt", "source": "seed 001 §2.1, Fig. 8",
         "figure": f"tray angle {t.tray_angle:.2f} deg",
         "limit": f"< {t.limit:.2f} deg (tipping {t.tip_limit:.2f}: alpha {t.alpha:.2f} at h "
                  f"{t.cog_height:.2f} mm; falling {t.fall_limit:.2f}: wall taper "
                  f"{t.wall_taper:.2f})", "ok": t.ok,
         "value": t.tray_angle, "bound": t.limit, "unit": "deg"},
        {"id": "picker.rocker_e", "source": "seed 001 eq. 2, Fig. 10",
         "figure": f"e {e.e:.2f} mm",
         "limit": f"{e.i:.2f} .. {e.k:.2f} mm (j {e.j:.2f}, m {e.m:.2f} mm)", "ok": e.ok,
         "value": e.e, "bound": (e.i, e.k), "unit": "mm"},
        {"id": "picker.throw_horizontal", "source": "seed 001 §2.3, Fig. 13",
         "figure": f"v_x {th.vx:.3g} mm/s, a_x {th.ax:.1f} mm/s^2",
         "limit": f"|v_x| <= {th.speed_limit:g} mm/s, |a_x| <= {th.accel_limit:g} mm/s^2",
         "ok": th.ok, "value": throw_share, "bound": 1.0, "unit": "share of limit"},
        {"id": "picker.grip_window", "source": "seed 001 §4.4",
         "figure": f"{g.duration:.4f} s within {g.tolerance:g} mm of the pick point",
         "limit": f">= cylinder stroke {g.stroke_time:g} s", "ok": g.ok,
         "value": g.duration, "bound": g.stroke_time, "unit": "s"},
        {"id": "picker.needle_insertion", "source": "seed 001 §1.2, Fig. 3 (about 30 mm)",
         "figure": f"{ins.insertion:g} mm into a {ins.pot_height:g} mm pot",
         "limit": f">= {ins.min_fraction * ins.pot_height:g} mm and <= "
                  f"{ins.pot_height - ins.floor_clearance:g} mm", "ok": ins.ok,
         "value": ins.insertion,
         "bound": (ins.min_fraction * ins.pot_height, ins.pot_height - ins.floor_clearance),
         "unit": "mm"},
    ]


def criteria_verdicts(rows: list[dict]) -> tuple[Verdict, ...]:
    return tuple(Verdict(r["id"], r["ok"], f"{r['id']} ({r['source']}): {r['figure']} "
                         f"{r['limit']}: {_state(r['ok'])}", r["value"], r["bound"], r["unit"])
                 for r in rows)


def criteria_summary(res: dict, rows: list[dict]) -> dict:
    """The ``picker.criteria`` section (mm, deg, s)."""
    t, e, th, g, ins = (res[k] for k in ("tray_tilt", "rocker_e", "throw", "grip", "insertion"))
    def n(v):
        r = json_number(v)
        return None if r is None else r + 0.0          # no "-0.0"
    return {
        "tray_tilt": {"tray_angle_deg": n(t.tray_angle), "cog_height_mm": n(t.cog_height),
                      "support_distance_mm": n(t.support_distance),
                      "support_height_mm": n(t.support_height), "alpha_deg": n(t.alpha),
                      "tip_limit_deg": n(t.tip_limit), "wall_taper_deg": n(t.wall_taper),
                      "friction_angle_deg": n(t.friction_angle), "fall_limit_deg": n(t.fall_limit),
                      "governing": t.governing, "margin_deg": n(t.margin), "ok": t.ok},
        "rocker_e": {"e_mm": n(e.e), "j_mm": n(e.j), "m_mm": n(e.m), "i_mm": n(e.i), "k_mm": n(e.k),
                     "margin_mm": n(e.margin), "ok": e.ok},
        "throw": {"vx_mm_s": n(th.vx), "ax_mm_s2": n(th.ax), "vy_mm_s": n(th.vy),
                  "ay_mm_s2": n(th.ay), "speed_limit_mm_s": th.speed_limit,
                  "accel_limit_mm_s2": th.accel_limit, "ok": th.ok},
        "grip_window": {"tolerance_mm": g.tolerance, "start_s": n(g.start), "end_s": n(g.end),
                        "duration_s": n(g.duration), "stroke_time_s": g.stroke_time,
                        "margin_s": n(g.margin), "ok": g.ok},
        "needle_insertion": {"insertion_mm": ins.insertion, "pot_height_mm": ins.pot_height,
                             "ok": ins.ok},
        "rows": [{"id": r["id"], "source": r["source"], "figure": r["figure"], "limit": r["limit"],
                  "status": _state(r["ok"])} for r in rows],
    }
