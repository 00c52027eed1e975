"""The ``## Machine`` section of report.md (speed chain, loads, gear strength, hand-over),
rendered from the machine stage's result (:mod:`export.pipeline.machine`)."""
from __future__ import annotations

from export.report.distributor import distributor_handover_section, raised_text
from export.report.duckbill_spring import duckbill_spring_block


def _life(h) -> str:
    return "infinite" if h is None else f"{h:.4g}"


def _reversals(s: dict) -> str:
    r = s["load_reversal_deg"]
    return "; ".join(f"{x['mesh']} {x['from']:.1f}..{x['to']:.1f}" for x in r) if r else "none"


def _strength_block(mc, strength: list) -> str:
    if not strength:
        return "Gear strength: not rated (placeholder gears without teeth).\n\n"
    srows = "\n".join(
        f"| {s['name']} | {s['material']} | {s['face_mm']:g} | {s['root_stress_max_MPa']:.1f} | "
        f"{s['contact_stress_max_MPa']:.1f} | {s['safety_bending']:.2f} ({s['safety_bending_without_Y_M']:.2f}) | "
        f"{s['Y_M_min']:.2f} | {s['safety_contact']:.2f} | {s['weakest_tooth']} | {_life(s['life_hours'])} | "
        f"{'yes' if s['alternating_bending'] else 'no'} | {_reversals(s)} | "
        f"{s['z_eq_min']:.1f} | {s['face_needed_mm']:.1f} |" for s in strength)
    return ("Gear strength by the replacement-cylinder method (equivalent spur gear at the local "
            "pitch-curve radius of curvature): root stress by Lewis (form factor Y at z_eq = 2 rho / m), "
            f"flank stress by Hertz, K_A = {mc.application_factor:g}, one tooth pair carrying the load; "
            "per tooth over the carrier turn, safety factors against sigma_Flim Y_M (ISO 6336-3 mean "
            "stress factor: 0.7 for a tooth bent both ways, 1 for one flank) and sigma_Hlim; life by "
            "Miner's rule on ISO 6336-2/-3-shaped S-N curves (geargen/rating.py) against "
            f"{mc.design_hours:g} h. Load reversal: carrier turns (deg) where a mesh's torque has the "
            "minority sign (the teeth cross the backlash, an impact each way).\n\n"
            "| gear | material | face (mm) | root stress max (MPa) | contact stress max (MPa) | "
            "S_F (without Y_M) | Y_M | S_H | weakest tooth | life (h) | alternating bending | "
            "load reversal (deg) | z_eq min | face for target (mm) |\n"
            f"|{'---|' * 14}\n{srows}\n\n")


def _quantities(ch, loads: dict) -> str:
    pick = (f"| picker crank torque peak / RMS | {loads['crank_torque_peak_Nm']:.3f} / "
            f"{loads['crank_torque_rms_Nm']:.3f} N m |\n| picker power peak / mean | "
            f"{loads['crank_power_peak_W']:.2f} / {loads['crank_power_mean_W']:.2f} W |\n"
            if loads["crank_torque_peak_Nm"] is not None else "")
    return ("| quantity | value |\n|---|---|\n"
            f"| forward speed | {ch.forward_speed:g} mm/s |\n"
            f"| carrier speed | {ch.carrier_rpm:.3f} r/min |\n"
            f"| plants/min per row (planter) | {ch.plants_per_min_per_row:.3f} |\n"
            + (f"| plants/min per row (picker) | {ch.picker_plants_per_min_per_row:.3f} |\n"
               if ch.picker_plants_per_min_per_row is not None else "")
            + f"| carrier torque peak / RMS | {loads['carrier_torque_peak_Nm']:.3f} / "
              f"{loads['carrier_torque_rms_Nm']:.3f} N m |\n"
              f"| carrier power peak / mean | {loads['carrier_power_peak_W']:.2f} / "
              f"{loads['carrier_power_mean_W']:.2f} W |\n" + pick
            + f"| mean input power per row / machine ({ch.rows} rows) | {loads['power_W']:.2f} / "
              f"{loads['machine_power_W']:.2f} W |\n"
              f"| peak soil force on a beak | {loads['soil_force_peak_N']:.1f} N |\n\n")


def _soil_text(res: dict, s: dict) -> str:
    soil = res["soil"]
    return (f"Soil: {soil.name} (gamma {soil.unit_weight:g} kN/m^3, c {soil.cohesion:.2f} kPa, "
            f"phi {soil.friction_angle:g} deg, delta {soil.metal_friction_angle:g} deg, c_a/c "
            f"{soil.adhesion_ratio:g}; cone index {soil.cone_index:.3g} MPa at "
            f"{soil.reference_depth:g} mm; sources: {soil.source}). On a beak {res['beak_width']:g} mm "
            f"across the row: axial (tip bearing + side friction) peak {s['axial_peak_N']:.1f} N at "
            f"carrier {s['axial_peak_turn_deg']:.1f} deg, lateral (passive pressure + friction) peak "
            f"{s['lateral_peak_N']:.1f} N at {s['lateral_peak_turn_deg']:.1f} deg, total peak "
            f"{s['total_peak_N']:.1f} N, at the centroid of the wetted area, each regularised below "
            f"{soil.creep_speed:g} mm/s. ")


def _curve_block(rows: list) -> str:
    if not rows:
        return ""
    gears = list(rows[0]["gears"])
    spring = all("duckbill_spring" in r for r in rows)
    head = " | ".join(f"{g} S_F / S_H" for g in gears)
    if spring:
        head += " | spring: least contact force (N), design speed / fast | jump speed (x design)"

    def spring_cells(r) -> str:
        d = r["duckbill_spring"]
        return (f" | {d['contact_force_min_N']:.2f} / {d['contact_force_min_fast_N']:.2f}"
                f"{'' if d['ok'] else ' (MISSED)'} | {_num(d['jump_speed_factor'])}")
    body = "\n".join(
        f"| {r['cone_index_MPa']:.3g} | {r['cohesion_kPa']:.2f} | {r['soil_force_peak_N']:.1f} | "
        f"{r['carrier_torque_peak_Nm']:.2f} | "
        + " | ".join(f"{_num(r['gears'][g]['safety_bending'])} / {_num(r['gears'][g]['safety_contact'])}"
                     for g in gears) + (spring_cells(r) if spring else "") + " |" for r in rows)
    return ("Safety against soil strength (the soil's texture at other cone indices; S_F with Y_M"
            + ("; the duckbill spring as designed for this build's soil" if spring else "") + "):\n\n"
            f"| cone index (MPa) | c (kPa) | peak soil force (N) | carrier torque peak (N m) | {head} |\n"
            f"|{'---|' * (4 + len(gears) + (2 if spring else 0))}\n{body}\n\n")


def _num(v) -> str:
    return "inf" if v is None else f"{v:.2f}"


def machine_section(result) -> str:
    """The whole section, hand-over included when the stage planned one."""
    res = result.analysis
    ch, mc = res["chain"], res["config"]
    loads, strength = result.sections["loads"], result.sections["strength"]
    mrows = "\n".join(f"| {m['name']} | {m['F_n_peak_N']:.1f} | {m['torque_peak_Nm']:.3f} |"
                      for m in loads["meshes"])
    return (
        "## Machine: speed chain, loads, gear strength\n\n"
        f"Speed chain (SPEC §4b): {ch.text()}. Verdict: **"
        + ("not checked (no picker)" if ch.picker_plants_per_min_per_row is None
           else "met" if ch.ok else "NOT met") + "**.\n\n"
        + _quantities(ch, loads)
        + _soil_text(res, result.sections["soil"])
        + f"Seedling "
          f"{mc.seedling_mass:g} kg from target 3 to target 1 (planter) and from pick to throw "
          "(picker, one per claw); part masses from the solids and the material table (the beak is "
          "its solid envelope, so its mass is an upper bound); torque by virtual work.\n\n"
          f"| mesh | peak normal force (N) | peak torque on the driven gear (N m) |\n|---|---|---|\n{mrows}\n\n"
        + _strength_block(mc, strength)
        + _curve_block(result.sections["soil"]["safety_curve"])
        + "\n\n".join(result.images) + "\n\n"
        + duckbill_spring_block(result.sections.get("duckbill_spring"))
        + ("" if result.handover is None else handover_section(result.handover)))


def _sweep_block(sweep, ratio: float) -> str:
    if sweep is None:
        return ""
    clean, poses, tight = sweep
    rows = "\n".join(f"| {p.a} | {p.b} | {p.min_clearance:.3f} | {p.angle:.2f} |" for p in tight)
    return ("Both mechanisms together, every picker part against every planter part (and the "
            "distributor's parts, where there is one, against both) over one "
            f"crank turn ({poses} poses, carrier at {ratio:.4g} turns per crank "
            f"turn): **{'clean' if clean else 'INTERFERENCE'}**.\n\n"
            "| part | part | smallest clearance (mm) | crank turn (deg) |\n"
            f"|---|---|---|---|\n{rows}\n\n")


def _closed_text(ho: dict, ar) -> str:
    if ar.closed_ok is None:
        return "not known (no duckbill; not checked)"
    return (f"carrier {ho['closed_turn'][0]:.2f} .. {ho['closed_turn'][1]:.2f} deg: the window "
            + ("lies inside it" if ar.closed_ok else
               f"**leaves it by {ar.closed_miss:.2f} deg** (the jaws are not closed at the arrival)"))


def handover_section(h) -> str:
    """The ``### Hand-over`` subsection."""
    ho, s = h.plan, h.summary
    if "plan" in ho:
        return distributor_handover_section(h, _sweep_block(h.sweep, ho["layout"].ratio))
    ar, lay, rt = ho["arrival"], ho["layout"], ho["receive_target"]
    return ("\n### Hand-over\n\n"
            f"{raised_text(s)}The claw releases the seedling at the throw {s['drop_height_mm']:g} mm above the beak "
            f"opening at target {rt} ({s['receive_point_mm'][0]:.2f}, {s['receive_point_mm'][1]:.2f}) mm "
            f"(at least {s['drop_height_min_mm']:.1f} mm keeps the seedling guide out of the sweep of "
            f"{ho['sweep_top_part']}): the picker's D goes to ({s['picker_D_mm'][0]:.2f}, "
            f"{s['picker_D_mm'][1]:.2f}) mm, its claw row centred on the beak (z shift {s['picker_dz_mm']:.2f} mm). "
            f"Fall time sqrt(2h/g) = {ar.fall_time:.4f} s; the drive is phased so the crank throws at "
            f"carrier turn {s['throw_carrier_turn_deg']:.2f} deg and the seedling arrives at "
            f"{ar.arrival_turn:.2f} deg (target {rt}). Within +-{ar.window:g} s of the arrival "
            f"(carrier {ar.window_turn[0]:.2f} .. {ar.window_turn[1]:.2f} deg) the opening moves "
            f"{ar.drift:.2f} mm (capture radius {ar.capture_radius:g} mm): "
            f"**{'met' if ar.drift <= ar.capture_radius else f'missed by {ar.miss:.2f} mm'}**. "
            "The duckbill's closed interval is " + _closed_text(ho, ar)
            + f". The picker throws {h.claws} seedlings per crank turn and the beaks "
              f"pass target {rt} {2 * lay.ratio:.4g} times per crank turn: the guide hands them on one at a time.\n\n"
            + _sweep_block(h.sweep, lay.ratio)
            + "![hand-over placement](machine/handover.png)\n\n`machine/handover.glb`: both mechanisms "
              "at the seedling's arrival"
            + ("; the animation turns them at their speed ratio over one crank turn:\n\n"
               "![both mechanisms](machine/handover.gif)\n" if h.animation else ".\n"))
