"""The duckbill spring and forces block of the machine section of report.md."""
from __future__ import annotations


def duckbill_spring_block(s: dict | None) -> str:
    if s is None:
        return ""
    sp = s["spring"]
    bend = s.get("pin_bending_max_MPa", {})
    pins = "\n".join(f"| {k} | {v:.1f} | {s['pin_shear_max_MPa'][k]:.1f} | "
                     + (f"{bend[k]:.0f} ({s['pin_bending_arm_mm'][k]:.1f} mm) |" if k in bend else "- |")
                     for k, v in s["pin_force_max_N"].items())
    soil = s["soil_on_jaws"]
    return (
        "### Duckbill: return spring and forces\n\n"
        f"Return spring: {sp['kind']}; wire {sp['wire_diameter_mm']:g} mm, mean diameter "
        f"{sp['mean_diameter_mm']:.2f} mm (index {sp['spring_index']:.2f}), {sp['body_turns']:.2f} "
        f"body turns ({sp['active_turns']:.2f} active with the {sp['leg_length_mm']:g} mm legs), "
        f"body length {sp['body_length_mm']:.2f} mm, rate {sp['rate_Nmm_per_deg']:.3f} N mm/deg, "
        f"preload {sp['preload_torque_Nmm']:.1f} N mm ({sp['preload_angle_deg']:g} deg wound with the "
        f"jaws closed), {sp['max_torque_Nmm']:.1f} N mm fully open. Stress (Shigley 10th ed. "
        f"§10-12, K_i corrected) {sp['stress_min_MPa']:.0f} .. {sp['stress_max_MPa']:.0f} MPa against "
        f"S_y = 0.78 S_ut = {sp['S_y_MPa']:.0f} MPa (static safety {sp['static_safety']:.2f}); Gerber "
        f"fatigue safety {sp['fatigue_safety']:.2f} (S_r = 0.50 S_ut at 10^6 cycles, Table 10-10).\n\n"
        f"Roller-cam contact force over the cycle: {s['contact_force_min_N']:.2f} .. "
        f"{s['contact_force_max_N']:.1f} N at {s['carrier_rpm']:.2f} r/min, minimum "
        f"{s['contact_force_min_fast_N']:.2f} N at {s['speed_factor']:g} x the design speed (allowed "
        f"{s['min_contact_force_N']:g} N); the roller would leave the cam at "
        f"{s['jump_speed_factor']:.2f} x the design speed. Hertz line contact peak "
        f"{s['hertz_max_MPa']:.0f} MPa against {s['cam_material']} sigma_Hlim "
        f"{s['hertz_limit_MPa']:.0f} MPa. Soil on the jaws: the `[soil]` model ({soil['soil']}), "
        f"at-rest pressure on the buried outer faces rising to Rankine's passive as they open, gamma {soil['unit_weight_kN_m3']:g} kN/m^3, phi "
        f"{soil['friction_angle_deg']:g} deg, c {soil['cohesion_kPa']:.3g} kPa: up to {soil['moment_max_Nm']:.2f} N m on the follower. "
        "The cam's reaction, the spring and the soil on the jaws are in the carrier torque and "
        "the mesh forces above.\n\n"
        "| joint | peak force (N) | pin shear (MPa; double, the drive's single) | drive pin "
        "bending (MPa, arm) |\n|---|---|---|---|\n" + pins + "\n\n"
        "![duckbill contact force](machine/duckbill_contact.png)\n\n")
