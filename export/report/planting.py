"""The planting process as plain data (summary.json ``planting``) and text (SPEC §1c)."""
from __future__ import annotations

from export.formats.json import json_number
from geargen.verdict import Verdict
from linkage.process import PlantingProcess


def planting_summary(p: PlantingProcess, checks: tuple[Verdict, ...],
                     required_depth: float | None) -> dict:
    """JSON-ready: the contract keys first, then detail and the checks with their ids."""
    return {
        "depth_mm": json_number(p.depth),
        "required_depth_mm": json_number(required_depth) if required_depth is not None else None,
        "release_chi_deg": json_number(p.release_chi),
        "release_above_bottom_mm": json_number(p.release_above_bottom),
        "tip_soil_speed_at_release_mm_s": json_number(p.tip_soil_speed),
        "released_pot_clearance_mm": json_number(p.released_pot_clearance),
        "pot_rest_height_mm": json_number(p.pot_rest_height),
        "carrier_sense": p.sense,
        "release_after_target_1_deg": json_number(p.release_after),
        "release_jaw_angle_deg": json_number(p.release_jaw_angle),
        "release_gap_needed_mm": json_number(p.release_gap_needed),
        "bottom_chi_deg": json_number(p.bottom_chi),
        "bottom_depth_mm": json_number(p.bottom_depth),
        "forward_speed_mm_s": json_number(p.forward_speed),
        "landing_mm": [json_number(v) for v in p.landing],
        "out_of_soil_chi_deg": json_number(p.out_of_soil_chi),
        "clearance_chi_deg": json_number(p.clearance_chi),
        "checks": [{"id": c.id, "check": c.text, "value": json_number(c.figure),
                    "limit": c.limit, "unit": c.unit, "passed": bool(c.passed)} for c in checks],
        "ok": all(c.passed for c in checks),
    }


def _f(v, fmt=".2f"):
    return "-" if v is None else format(v, fmt)


def planting_text(s: dict) -> str:
    lines = [f"planting           depth {_f(s['depth_mm'])} mm (required {_f(s['required_depth_mm'], 'g')}), "
             f"release at chi {_f(s['release_chi_deg'])} deg ({s['carrier_sense']}), "
             f"{_f(s['release_above_bottom_mm'])} mm above the lowest point",
             f"  released pot      clearance {_f(s['released_pot_clearance_mm'])} mm, rest "
             f"{_f(s['pot_rest_height_mm'])} mm above the tip, tip soil speed "
             f"{_f(s['tip_soil_speed_at_release_mm_s'], '.1f')} mm/s at "
             f"{_f(s['forward_speed_mm_s'], 'g')} mm/s travel"]
    for c in s["checks"]:
        lines.append(f"check {'pass' if c['passed'] else 'FAIL'}  {c['check']}")
    return "\n".join(lines)


def planting_section(s: dict) -> str:
    """``## Planting process`` of report.md."""
    rows = "\n".join(f"| {c['id']} | {c['check']} | {'pass' if c['passed'] else '**MISSED**'} |"
                     for c in s["checks"])
    return ("## Planting process (soil frame)\n\n"
            f"Carrier sense {s['carrier_sense']}; the pot rests {_f(s['pot_rest_height_mm'])} mm "
            f"above the tip in the closed beak and leaves it when the clear opening below that "
            f"height reaches {_f(s['release_gap_needed_mm'], 'g')} mm.\n\n"
            "| quantity | value |\n|---|---|\n"
            f"| planting depth (tip at release) / required | {_f(s['depth_mm'])} / "
            f"{_f(s['required_depth_mm'], 'g')} mm |\n"
            f"| release at idler angle chi | {_f(s['release_chi_deg'])} deg "
            f"({_f(s['release_after_target_1_deg'])} deg after target 1; jaws at "
            f"{_f(s['release_jaw_angle_deg'])} deg) |\n"
            f"| path's lowest point | {_f(s['bottom_depth_mm'])} mm deep at chi "
            f"{_f(s['bottom_chi_deg'])} deg |\n"
            f"| release above the lowest point | {_f(s['release_above_bottom_mm'])} mm |\n"
            f"| tip's horizontal soil speed at release | {_f(s['tip_soil_speed_at_release_mm_s'], '.1f')} "
            f"mm/s (travel {_f(s['forward_speed_mm_s'], 'g')} mm/s) |\n"
            f"| open jaws to the released pot (smallest, at chi {_f(s['clearance_chi_deg'])} deg) | "
            f"{_f(s['released_pot_clearance_mm'])} mm |\n\n"
            f"| id | check | result |\n|---|---|---|\n{rows}\n")
