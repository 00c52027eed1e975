"""The duckbill's design as plain data (JSON) and text for people (SPEC §1b; plots: export/plots/duckbill.py)."""
from __future__ import annotations

import math

import numpy as np

from export.formats.json import json_number
from linkage.duckbill import DuckbillDesign
from linkage.duckbill_config import EVENTS


def duckbill_summary(d: DuckbillDesign) -> dict:
    """JSON-ready summary: the contract keys of ``geargen analyze --json`` plus detail."""
    s, t = d.spec, d.timing
    return {
        "timing_deg": {k: json_number(math.degrees(v)) for k, v in zip(EVENTS, t.chi)},
        "timing_spec": {k: v for k, v in zip(EVENTS, s.timing)},
        "cam_angle_deg": {k: json_number(math.degrees(v)) for k, v in zip(EVENTS, t.gamma)},
        "soil_exit_deg": json_number(math.degrees(t.soil_exit)),
        "receiving_target": t.receiving_target,
        "receiving_deg": json_number(math.degrees(t.receiving)),
        "open_gap_mm": json_number(d.open_gap),
        "tip_gap_open_mm": json_number(d.tip_gap_open),
        "pot_top_diameter_mm": d.pot_top,
        "pot_clearance_mm": s.pot_clearance,
        "jaw_angle_deg": json_number(d.jaw_angle),
        "jaw_angle_needed_deg": json_number(d.jaw_angle_needed),
        "max_jaw_angle_deg": s.max_jaw_angle,
        "follower_swing_deg": json_number(math.degrees(d.cam.program.lift)),
        "max_pressure_angle_deg": json_number(d.max_pressure_angle),
        "max_pressure_at_cam_deg": json_number(d.max_pressure_at),
        "pressure_angle_limit_deg": s.pressure_angle_limit,
        "min_pitch_radius_of_curvature_mm": json_number(d.min_convex_radius),
        "roller_radius_mm": s.roller_radius,
        "curvature_margin_mm": s.curvature_margin,
        "min_profile_radius_mm": json_number(d.min_profile_radius),
        "gap_at_receiving_mm": json_number(d.gap_at_receiving),
        "pot_rest_height_mm": json_number(d.pot_rest_height),
        "carrier_sense": "ccw" if t.sense > 0 else "cw",
        "hole": {"entering_mm": json_number(d.hole_entering), "leaving_mm": json_number(d.hole_leaving),
                 "width_mm": json_number(max(d.hole_entering, d.hole_leaving)),
                 "span_mm": json_number(d.hole_span)},
        "laws": {"rise": s.rise_law, "return": s.return_law},
        "cam": {"base_radius_mm": s.base_radius, "pivot_mm": [json_number(v) for v in d.cam.pivot],
                "lever_length_mm": s.lever_length, "jaw_ratio": s.jaw_ratio,
                "closed_lever_angle_deg": json_number(math.degrees(d.cam.alpha_closed))},
        "jaws": {"hinge_mm": [json_number(v) for v in d.jaws.hinge], "sheet_thickness_mm": s.sheet_thickness},
        "drive": drive_summary(d),
        "checks": [{"check": v.text, "passed": v.passed} for v in d.checks],
        "ok": d.ok,
    }


def drive_summary(d: DuckbillDesign) -> dict:
    """The push rod, yoke and links from the follower to the jaws (linkage.duckbill_drive)."""
    v = d.drive
    s = np.linspace(0.0, v.swing_open, 5)
    delta, ratio = v.jaw_of_swing(s)
    return {"kind": "push rod along the arm, yoke sliding on the beak axis, two links to the jaw horns",
            "follower_horn_mm": json_number(v.r1), "horn_offset_deg": json_number(math.degrees(v.horn_offset)),
            "rod_length_mm": json_number(v.rod), "jaw_horn_mm": v.r2, "link_length_mm": v.link,
            "yoke_pin_half_spacing_mm": json_number(v.b), "yoke_offset_mm": v.c,
            "follower_swing_open_deg": json_number(math.degrees(v.swing_open)),
            "jaw_angle_at_swing_deg": [[json_number(math.degrees(a)), json_number(math.degrees(b))]
                                       for a, b in zip(s, delta)],
            "ratio_range": [json_number(float(ratio.min())), json_number(float(ratio.max()))],
            "transmission_angle_min_deg": {k: json_number(x) for k, x in d.transmission_angles.items()},
            "transmission_limit_deg": v.spec.transmission_limit}


def duckbill_text(s: dict) -> str:
    t, c = s["timing_deg"], s["cam_angle_deg"]
    lines = ["duckbill timing    chi " + ", ".join(f"{k} {t[k]:.2f}" for k in EVENTS) + " deg",
             "  cam angle        " + ", ".join(f"{k} {c[k]:.2f}" for k in EVENTS) + " deg"
             f"  (soil exit chi {s['soil_exit_deg']:.2f}, receiving target {s['receiving_target']} "
             f"chi {s['receiving_deg']:.2f})",
             f"duckbill opening   jaw {s['jaw_angle_deg']:.2f} deg (needs "
             f"{s['jaw_angle_needed_deg']:.2f}), clear gap {s['open_gap_mm']:.2f} mm for pot "
             f"{s['pot_top_diameter_mm']:g} + {s['pot_clearance_mm']:g} mm, tip gap "
             f"{s['tip_gap_open_mm']:.2f} mm; gap at receiving {s['gap_at_receiving_mm']:.3g} mm",
             f"duckbill cam       max pressure angle {s['max_pressure_angle_deg']:.2f} deg "
             f"(limit {s['pressure_angle_limit_deg']:g}), min pitch radius of curvature "
             f"{s['min_pitch_radius_of_curvature_mm']:.2f} mm (roller {s['roller_radius_mm']:g} + "
             f"{s['curvature_margin_mm']:g})",
             f"duckbill drive     push rod {s['drive']['rod_length_mm']:.2f} mm, follower horn "
             f"{s['drive']['follower_horn_mm']:.2f} mm, jaw horns {s['drive']['jaw_horn_mm']:g} mm, links "
             f"{s['drive']['link_length_mm']:g} mm; jaw/follower ratio {s['drive']['ratio_range'][0]:.4f}"
             f"..{s['drive']['ratio_range'][1]:.4f}; smallest transmission angle "
             f"{min(s['drive']['transmission_angle_min_deg'].values()):.2f} deg",
             f"duckbill hole      entering {s['hole']['entering_mm']:.2f} mm, leaving "
             f"{s['hole']['leaving_mm']:.2f} mm (all cuts span {s['hole']['span_mm']:.2f} mm)"]
    for ch in s["checks"]:
        lines.append(f"check {'pass' if ch['passed'] else 'FAIL'}  {ch['check']}")
    return "\n".join(lines)
