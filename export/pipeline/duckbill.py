"""Build stage: design the duckbill (timing, cam, jaws) for the planter design in use."""
from __future__ import annotations

import json

from export.plots.duckbill import plot_duckbill
from export.report.duckbill import duckbill_design, duckbill_summary


def stage_duckbill(ctx) -> None:
    """Duckbill: verdict rows with their figures, JSON, plots and a report section.

    Runs after the planter stage, so with ``--synth`` it designs the duckbill of
    the chosen design (``ctx.config`` is then the chosen config).
    """
    from linkage.planter_config import planter_config
    cfg = planter_config(ctx.config)
    d = duckbill_design(cfg)                      # ConfigError (exit 2): contradictory windows
    ctx.cache["duckbill"] = d
    s = duckbill_summary(d)
    ctx.register("planter/duckbill.json").write_text(json.dumps(s, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    for name in ("duckbill_opening.png", "duckbill_pressure.png", "duckbill_cam.png"):
        ctx.register(f"planter/{name}")
    plot_duckbill(ctx.path("planter/x").parent, d)
    ctx.sections["duckbill"] = s
    for ch in s["checks"]:
        ctx.verdicts[ch["check"]] = ch["passed"]
    t, c = s["timing_deg"], s["cam_angle_deg"]
    spec = s["timing_spec"]
    rows = "\n".join(f"| {k.replace('_', ' ')} | {spec[k]} | {t[k]:.2f} | {c[k]:.2f} |"
                     for k in t)
    checks = "\n".join(f"| {ch['check']} | {'pass' if ch['passed'] else '**FAIL**'} |"
                       for ch in s["checks"])
    ctx.report.append(
        "## Duckbill (cam, follower, jaws)\n\n"
        f"Plate cam fixed to the housing, coaxial with the planet shaft; oscillating roller "
        f"follower (lever {s['cam']['lever_length_mm']:g} mm, pivot on the fixing plate at "
        f"{s['cam']['pivot_mm']} mm from the planet centre, roller radius {s['roller_radius_mm']:g} mm, "
        f"base radius {s['cam']['base_radius_mm']:g} mm); laws: rise {s['laws']['rise']}, return "
        f"{s['laws']['return']}.  Jaw angle {s['jaw_angle_deg']:.2f} deg (the pot needs "
        f"{s['jaw_angle_needed_deg']:.2f} deg), follower swing {s['follower_swing_deg']:.2f} deg.\n\n"
        "| event | given as | idler angle chi (deg) | cam angle (deg) |\n|---|---|---|---|\n"
        f"{rows}\n\n"
        f"Soil exit of the open beak at chi = {s['soil_exit_deg']:.2f} deg; receiving point "
        f"(target {s['receiving_target']}) at chi = {s['receiving_deg']:.2f} deg.\n\n"
        "| quantity | value |\n|---|---|\n"
        f"| clear opening / tip gap when open | {s['open_gap_mm']:.2f} / {s['tip_gap_open_mm']:.2f} mm |\n"
        f"| pot + clearance | {s['pot_diameter_mm']:g} + {s['pot_clearance_mm']:g} mm |\n"
        f"| max pressure angle | {s['max_pressure_angle_deg']:.2f} deg at cam angle "
        f"{s['max_pressure_at_cam_deg']:.1f} deg (limit {s['pressure_angle_limit_deg']:g}) |\n"
        f"| min convex radius of curvature of the pitch curve | "
        f"{s['min_pitch_radius_of_curvature_mm']:.2f} mm |\n"
        f"| gap at the receiving point | {s['gap_at_receiving_mm']:.3g} mm |\n"
        f"| open jaws to the pot just released (soil frame) | {s['released_pot_clearance_mm']:.2f} mm |\n"
        f"| hole mouth entering / leaving | {s['hole']['entering_mm']:.2f} / "
        f"{s['hole']['leaving_mm']:.2f} mm (hole width {s['hole']['width_mm']:.2f} mm; all cuts "
        f"span {s['hole']['span_mm']:.2f} mm) |\n\n"
        f"| check | result |\n|---|---|\n{checks}\n\n"
        "![jaw angle and gap against chi](planter/duckbill_opening.png)\n\n"
        "![pressure angle against cam angle](planter/duckbill_pressure.png)\n\n"
        "![cam profile](planter/duckbill_cam.png)\n")

