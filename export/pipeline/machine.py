"""The ``machine`` stage of ``geargen build``: speed chain, loads, gear strength (SPEC §4b).

Runs when the config has a ``[machine]`` table (and a ``[planter]``).  Writes
``machine/machine.json`` (every number below), ``machine/loads.csv`` (torque and
power against angle), ``machine/torque.png`` and ``machine/stress.png``, adds
the verdict rows and the summary sections ``machine``, ``loads`` and ``strength``.
"""
from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np

from geargen.config import ConfigError, Table


def _finite(x, digits: int = 6):
    x = float(x)
    return round(x, digits) if math.isfinite(x) else None


def gear_materials(model, library: dict) -> dict:
    """Role -> Material of the planter's gears; each must be rated for gears (ConfigError)."""
    out = {}
    for role in ("sun", "planet", "idler"):
        m = library[model.settings.material(role)]
        if not m.gear_rated:
            rated = sorted(n for n, v in library.items() if v.gear_rated)
            raise ConfigError(f"parts.planter.materials.{role}", m.name,
                              "a material rated for gears (sigma_Flim and sigma_Hlim given): "
                              + ", ".join(f'"{n}"' for n in rated))
        out[role] = m
    return out


def analyse_machine(config: dict, mech) -> dict:
    """Everything the stage reports, as plain Python objects plus the result objects."""
    from export.parts.mass import model_inertia
    from linkage.gear_rating import planter_gear_ratings
    from linkage.loads import picker_loads, planter_loads
    from linkage.machine import machine_config_from_table, speed_chain

    mc = machine_config_from_table(Table(config["machine"], "machine"))
    if mech.planter is None:
        raise ConfigError("machine", "(table)", "needs a [planter] table (the speed chain starts "
                                                "at the planter's S0)")
    planter, picker = mech.planter, mech.picker
    case, design = planter.cfg.case, planter.cfg.design
    chain = speed_chain(mc.forward_speed, case.S0,
                        claws=picker.design.claws if picker else None,
                        crank_rpm=picker.design.speed_rpm if picker else None,
                        rows=mc.rows, speed_margin=mc.speed_margin)
    lib = mech.parts.library
    fixed = {"planter.frame", "planter.sun", "planter.sun_shaft"}
    inertia_p = {k: v for k, v in model_inertia(planter, lib).items() if k not in fixed}
    alpha = math.radians(mech.gears.config.cutter().pressure_angle) if mech.gears else math.radians(20)
    width = mc.beak_width if mc.beak_width is not None else planter.dims.beak_depth
    loads_p = planter_loads(design, case, inertia_p, carrier_rpm=chain.carrier_rpm,
                            samples=mc.samples, soil_resistance=mc.soil_resistance,
                            beak_width=width, seedling_mass=mc.seedling_mass,
                            pressure_angle=alpha, duckbill=planter.duckbill)
    loads_k = None
    if picker is not None:
        inertia_k = {k: v for k, v in model_inertia(picker, lib).items() if k != "picker.frame"}
        loads_k = picker_loads(picker.design, inertia_k, samples=mc.samples,
                               seedling_mass=mc.seedling_mass)
    ratings = ()
    if planter.pair is not None:
        mats = gear_materials(planter, lib)
        ratings = planter_gear_ratings(loads_p, planter.pair, mats, face=planter.dims.face,
                                       pressure_angle=alpha,
                                       application_factor=mc.application_factor,
                                       target_safety=mc.target_safety)
    return {"config": mc, "chain": chain, "planter": loads_p, "picker": loads_k,
            "ratings": ratings, "inertia": inertia_p, "beak_width": width}


def _rms(x):
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def summaries(res: dict) -> tuple[dict, dict, list]:
    """The ``machine``, ``loads`` and ``strength`` sections of summary.json."""
    ch, mc, lp, lk = res["chain"], res["config"], res["planter"], res["picker"]
    machine = {"carrier_rpm": _finite(ch.carrier_rpm), "plants_per_min_per_row": _finite(ch.plants_per_min_per_row),
               "picker_plants_per_min_per_row": _finite(ch.picker_plants_per_min_per_row)
               if ch.picker_plants_per_min_per_row is not None else None,
               "speed_chain_ok": bool(ch.ok), "forward_speed_mm_s": ch.forward_speed,
               "plant_spacing_mm": ch.plant_spacing, "rows": ch.rows,
               "plants_per_min": _finite(ch.plants_per_min), "speed_margin": ch.speed_margin,
               "picker_crank_rpm": ch.picker_crank_rpm,
               "shortfall_per_min": _finite(ch.shortfall_per_min) if ch.shortfall_per_min is not None else None,
               "crank_rpm_needed": _finite(ch.crank_rpm_needed) if ch.crank_rpm_needed is not None else None}
    mean_p = float(np.mean(lp.power))
    mean_k = float(np.mean(lk.power)) if lk is not None else 0.0
    loads = {"carrier_torque_peak_Nm": _finite(np.abs(lp.torque).max()),
             "carrier_torque_rms_Nm": _finite(_rms(lp.torque)),
             "carrier_power_peak_W": _finite(np.abs(lp.power).max()),
             "carrier_power_mean_W": _finite(mean_p),
             "crank_torque_peak_Nm": _finite(np.abs(lk.torque).max()) if lk is not None else None,
             "crank_torque_rms_Nm": _finite(_rms(lk.torque)) if lk is not None else None,
             "crank_power_peak_W": _finite(np.abs(lk.power).max()) if lk is not None else None,
             "crank_power_mean_W": _finite(mean_k) if lk is not None else None,
             "power_W": _finite(mean_p + mean_k),
             "machine_power_W": _finite(ch.rows * (mean_p + mean_k)),
             "soil_force_peak_N": _finite(np.linalg.norm(lp.soil_force, axis=1).max()),
             "meshes": [{"name": m.name, "F_n_peak_N": _finite(m.F_n.max()),
                         "torque_peak_Nm": _finite(np.abs(m.torque).max())} for m in lp.meshes],
             "model": {"soil_resistance_N_mm2": mc.soil_resistance, "beak_width_mm": res["beak_width"],
                       "seedling_mass_kg": mc.seedling_mass,
                       "part_masses_kg": {k: _finite(v.mass) for k, v in sorted(res["inertia"].items())}}}
    strength = [{"name": r.name, "material": r.material, "teeth": r.teeth,
                 "module_mm": _finite(r.module), "face_mm": r.face,
                 "root_stress_max_MPa": _finite(r.root_stress_max),
                 "contact_stress_max_MPa": _finite(r.contact_stress_max),
                 "safety_bending": _finite(r.safety_bending),
                 "safety_contact": _finite(r.safety_contact),
                 "weakest_tooth": r.weakest_tooth,
                 "z_eq_min": _finite(r.z_eq.min(), 3),
                 "face_needed_mm": _finite(r.face_needed, 2),
                 "target_safety": r.target_safety,
                 "outside_lewis_table": r.below_table} for r in res["ratings"]]
    return machine, loads, strength


def write_loads_csv(path, res: dict) -> None:
    lp, lk = res["planter"], res["picker"]
    head = ["carrier_turn_deg", "carrier_torque_Nm", "carrier_power_W"] + \
        [f"{m.name}_Fn_N" for m in lp.meshes]
    cols = [np.degrees(lp.Phi), lp.torque, lp.power] + [m.F_n for m in lp.meshes]
    if lk is not None and lk.t.size == lp.Phi.size:
        sgn = 1.0 if lk.omega1 > 0 else -1.0
        head += ["crank_turn_deg", "crank_torque_Nm", "crank_power_W"]
        turn = np.degrees(sgn * (lk.crank_angle - lk.crank_angle[0]))
        cols += [turn, lk.torque, lk.power]
    rows = [",".join(head)] + [",".join(f"{v:.6g}" for v in row) for row in np.column_stack(cols)]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


def plot_torques(path, res: dict) -> None:
    from export.plots import plt, save_figure
    lp, lk = res["planter"], res["picker"]
    fig, axes = plt.subplots(1, 2 if lk is not None else 1, figsize=(12, 4.2), squeeze=False)
    ax = axes[0, 0]
    ax.plot(np.degrees(lp.Phi), lp.torque, label="input torque on the carrier")
    for m in lp.meshes[:2]:
        ax.plot(np.degrees(lp.Phi), m.torque, lw=0.9, ls="--", label=f"mesh torque on the {m.driven}")
    ax.set_xlabel("carrier turn from target 1 (deg)")
    ax.set_ylabel("torque (N m)")
    ax.set_title(f"planter at {res['chain'].carrier_rpm:.1f} r/min")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if lk is not None:
        ax = axes[0, 1]
        sgn = 1.0 if lk.omega1 > 0 else -1.0
        ax.plot(np.degrees(sgn * (lk.crank_angle - lk.crank_angle[0])), lk.torque)
        ax.set_xlabel("crank turn from the throw (deg)")
        ax.set_ylabel("crank torque (N m)")
        ax.set_title(f"picker at {abs(lk.omega1) * 60 / (2 * math.pi):.1f} r/min")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def plot_stress(path, res: dict) -> None:
    """Root and contact stress at every contact, one row per gear, along its pitch curve."""
    from export.plots import plt, save_figure
    ratings = res["ratings"]
    fig, axes = plt.subplots(len(ratings), 2, figsize=(12, 2.8 * len(ratings)), squeeze=False)
    for row, r in zip(axes, ratings):
        order = np.argsort(r.position)
        pitch = math.pi * r.module
        for ax, y, lim, what in ((row[0], r.root_stress, r.sigma_Flim, "root stress (Lewis)"),
                                 (row[1], r.contact_stress, r.sigma_Hlim, "contact stress (Hertz)")):
            ax.plot(r.position[order] / pitch, y[order], ".", ms=2)
            ax.axhline(lim, color="k", lw=0.8, ls=":", label=f"limit {lim:g} MPa")
            ax.axhline(lim / r.target_safety, color="tab:red", lw=0.8, ls="--",
                       label=f"limit / {r.target_safety:g}")
            ax.set_title(f"{r.name} ({r.material}): {what}", fontsize=9)
            ax.set_ylabel("MPa")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="upper left")
    for ax in axes[-1]:
        ax.set_xlabel("contact position along the pitch curve (tooth pitches from s = 0)")
    fig.tight_layout()
    save_figure(fig, path)


def receiving_target(planter) -> int:
    """The target at which the beak receives the seedling: the duckbill's, else 3 (SPEC §4b)."""
    duck = getattr(planter, "duckbill", None)
    return 3 if duck is None else duck.timing.receiving_target


def duckbill_closed_turns(planter):
    """(start, end) carrier turns (deg from target 1) over which the duckbill is closed:
    from its ``closed`` event to the next ``open_start``; None without a duckbill."""
    duck = getattr(planter, "duckbill", None)
    if duck is None:
        return None
    chi = duck.timing.chi                       # open_start, fully_open, close_start, closed (rad)
    law = planter.cfg.design.law()
    start, end = law.phi(np.array([chi[3], chi[0] + 2.0 * math.pi]))
    return math.degrees(float(start)), math.degrees(float(end))


def plan_handover(mech, mc, chain):
    """Placement, timing and layout of the hand-over (ConfigError when the drop point is out of reach)."""
    from export.parts.machine_layout import MachineLayout, sweep_top
    from linkage.handover import arrival_check, beak_opening, place_picker, receiving_turn
    planter, picker = mech.planter, mech.picker
    design, case = planter.cfg.design, planter.cfg.case
    h = mc.drop_height
    rt = receiving_target(planter)
    phi3 = receiving_turn(design, rt)
    p3 = beak_opening(design, case, np.array([phi3]))[0]
    z0, z1 = planter.dims.z["beak1"]
    zc = 0.5 * (z0 + z1)
    half = 0.5 * mc.guide_width
    top, who = sweep_top(planter, float(p3[0]), half, (zc - half, zc + half))
    h_min = top + mc.guide_clearance - float(p3[1])
    if h < h_min:
        raise ConfigError("machine.drop_height", h,
                          f"at least {h_min:.1f} mm: a lower drop point puts the seedling guide "
                          f"inside the sweep of {who} (which reaches y = {top:.1f} mm in the "
                          f"guide's column; the beak opening at target {rt} is at y = {p3[1]:.1f} mm, "
                          f"guide_clearance {mc.guide_clearance:g} mm); short by {h_min - h:.1f} mm")
    pl = place_picker(picker.design.G_throw, p3, h)
    if mc.picker_D is not None:
        off = math.hypot(mc.picker_D[0] - pl.picker_origin[0], mc.picker_D[1] - pl.picker_origin[1])
        if off > mc.reach_tolerance:
            raise ConfigError("machine.picker_D", list(mc.picker_D),
                              f"puts the claw's drop point {off:.1f} mm from the point {h:g} mm "
                              f"above the beak opening at target {rt} ({pl.drop_point[0]:.1f}, "
                              f"{pl.drop_point[1]:.1f}); the picker cannot reach it (allowed "
                              f"{mc.reach_tolerance:g} mm): D = [{pl.picker_origin[0]:.2f}, "
                              f"{pl.picker_origin[1]:.2f}] or leave picker_D out")
        pl = replace(pl, picker_origin=tuple(float(v) for v in mc.picker_D))
    closed = duckbill_closed_turns(planter)
    arrival = arrival_check(design, case, chain.carrier_rpm, h, window=mc.arrival_window,
                            closed=closed, receive_target=rt)
    dz = zc - float(np.mean(picker.dims.row_z))
    layout = MachineLayout(dx=pl.picker_origin[0], dy=pl.picker_origin[1], dz=dz,
                           ratio=chain.carrier_rpm / picker.design.speed_rpm,
                           arrival_turn=arrival.arrival_turn, fall_time=arrival.fall_time,
                           carrier_rpm=chain.carrier_rpm)
    return {"placement": pl, "arrival": arrival, "layout": layout, "h_min": h_min, "closed_turn": closed,
            "receive_target": rt,
            "sweep_top": top, "sweep_top_part": who}


def handover_summary(ho: dict) -> dict:
    pl, ar, lay = ho["placement"], ho["arrival"], ho["layout"]
    return {"drop_height_mm": pl.drop_height, "drop_height_min_mm": _finite(ho["h_min"], 3),
            "receive_point_mm": [_finite(v, 4) for v in pl.receive_point],
            "drop_point_mm": [_finite(v, 4) for v in pl.drop_point],
            "picker_D_mm": [_finite(v, 4) for v in pl.picker_origin], "picker_dz_mm": _finite(lay.dz, 4),
            "fall_time_s": _finite(ar.fall_time), "arrival_turn_deg": _finite(ar.arrival_turn, 4),
            "window_s": ar.window, "window_turn_deg": [_finite(v, 4) for v in ar.window_turn],
            "drift_mm": _finite(ar.drift, 4), "capture_radius_mm": ar.capture_radius,
            "miss_mm": _finite(ar.miss, 4), "window_ok": bool(ar.ok),
            "closed_interval_checked": ar.closed_ok is not None,
            "closed_turn_deg": None if ho["closed_turn"] is None else [_finite(v, 4) for v in ho["closed_turn"]],
            "closed_miss_deg": None if ar.closed_miss is None else _finite(ar.closed_miss, 4),
            "speed_ratio": _finite(lay.ratio), "throw_carrier_turn_deg": _finite(float(lay.carrier_turn(0.0)), 4)}


def plot_handover(path, mech, ho: dict) -> None:
    from export.plots import plt, save_figure
    from linkage.handover import beak_opening
    from linkage.picker import cycle_crank_angles, picker_kinematics
    planter, picker = mech.planter, mech.picker
    design, case = planter.cfg.design, planter.cfg.case
    pl, lay = ho["placement"], ho["layout"]
    Phi = np.linspace(0, 2 * math.pi, 361)
    from export.parts.assembly import planter_tips
    tips = planter_tips(planter, np.degrees(Phi))
    opening = beak_opening(design, case, Phi)
    mo = picker_kinematics(picker.design, cycle_crank_angles(picker.design, 360))
    G = mo.G + np.array([lay.dx, lay.dy])
    fig, ax = plt.subplots(figsize=(8, 7))
    ax.plot(*tips.T, label="beak tip (machine frame)")
    ax.plot(*opening.T, lw=0.9, label="beak opening")
    ax.plot(*G.T, label="claw tip G (picker placed)")
    ax.plot(*pl.receive_point, "o", color="tab:green", label=f"receiving point (target {ho['receive_target']})")
    ax.plot(*pl.drop_point, "v", color="tab:red", label=f"drop point ({pl.drop_height:g} mm above)")
    ax.axhline(ho["sweep_top"], color="0.5", lw=0.8, ls=":", label="top of the planter's sweep in the guide")
    ax.axhline(case.soil_y, color="tab:brown", lw=1, label="soil")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("hand-over: picker placed from the planter's receiving point")
    fig.tight_layout()
    save_figure(fig, path)


def stage_machine(ctx) -> None:
    """Speed chain, loads and gear strength; needs ``[machine]`` (skipped without it)."""
    if "machine" not in ctx.config:
        return
    from export.build import _mechanisms
    res = analyse_machine(ctx.config, _mechanisms(ctx))
    machine, loads, strength = summaries(res)
    ch, mc = res["chain"], res["config"]
    ctx.sections["machine"] = machine
    ctx.sections["loads"] = loads
    ctx.sections["strength"] = strength
    data = {"machine": machine, "loads": loads, "strength": strength,
            "speed_chain": ch.text()}
    ctx.register("machine/machine.json").write_text(json.dumps(data, indent=2, sort_keys=True,
                                                               allow_nan=False) + "\n", encoding="utf-8")
    write_loads_csv(ctx.register("machine/loads.csv"), res)
    plot_torques(ctx.register("machine/torque.png"), res)
    images = ["![torque against angle](machine/torque.png)"]
    if res["ratings"]:
        plot_stress(ctx.register("machine/stress.png"), res)
        images.append("![stress along the pitch curve](machine/stress.png)")
    if ch.picker_plants_per_min_per_row is not None:
        ctx.verdicts[f"speed chain: picker {ch.picker_plants_per_min_per_row:.2f} plants/min per row "
                     f">= {(1 - ch.speed_margin) * ch.plants_per_min_per_row:.2f} needed"
                     + ("" if ch.ok else f" (short by {ch.shortfall_per_min:.2f}/min; crank needs "
                        f"{ch.crank_rpm_needed:.2f} r/min)")] = ch.ok
    handover_md = ""
    mech = _mechanisms(ctx)
    if mc.drop_height is not None and mech.picker is not None:
        handover_md = _handover_stage(ctx, mech, mc, ch)
    for r in res["ratings"]:
        ctx.verdicts[f"gear {r.name}: safety bending {r.safety_bending:.2f} and contact "
                     f"{r.safety_contact:.2f} >= {r.target_safety:g} (weakest tooth {r.weakest_tooth})"
                     + ("; z_eq below 12, outside the Lewis table: not rated" if r.below_table
                        else "")] = r.ok
    srows = "\n".join(
        f"| {s['name']} | {s['material']} | {s['face_mm']:g} | {s['root_stress_max_MPa']:.1f} | "
        f"{s['contact_stress_max_MPa']:.1f} | {s['safety_bending']:.2f} | {s['safety_contact']:.2f} | "
        f"{s['weakest_tooth']} | {s['z_eq_min']:.1f} | {s['face_needed_mm']:.1f} |" for s in strength)
    mrows = "\n".join(f"| {m['name']} | {m['F_n_peak_N']:.1f} | {m['torque_peak_Nm']:.3f} |"
                      for m in loads["meshes"])
    pick = (f"| picker crank torque peak / RMS | {loads['crank_torque_peak_Nm']:.3f} / "
            f"{loads['crank_torque_rms_Nm']:.3f} N m |\n| picker power peak / mean | "
            f"{loads['crank_power_peak_W']:.2f} / {loads['crank_power_mean_W']:.2f} W |\n"
            if loads["crank_torque_peak_Nm"] is not None else "")
    ctx.report.append(
        "## Machine: speed chain, loads, gear strength\n\n"
        f"Speed chain (SPEC §4b): {ch.text()}. Verdict: **"
        + ("not checked (no picker)" if ch.picker_plants_per_min_per_row is None
           else "met" if ch.ok else "NOT met") + "**.\n\n"
        "| quantity | value |\n|---|---|\n"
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
          f"| peak soil force on a beak | {loads['soil_force_peak_N']:.1f} N |\n\n"
        f"Load model: soil {mc.soil_resistance:g} N per mm of depth per mm of beak width "
        f"({res['beak_width']:g} mm) at the tip, opposing its velocity in the soil; seedling "
        f"{mc.seedling_mass:g} kg from target 3 to target 1 (planter) and from pick to throw "
        "(picker, one per claw); part masses from the solids and the material table (the beak is "
        "its solid envelope, so its mass is an upper bound); torque by virtual work.\n\n"
        f"| mesh | peak normal force (N) | peak torque on the driven gear (N m) |\n|---|---|---|\n{mrows}\n\n"
        + ("Gear strength by the replacement-cylinder method (equivalent spur gear at the local "
           "pitch-curve radius of curvature): root stress by Lewis (form factor Y at z_eq = 2 rho / m), "
           f"flank stress by Hertz, K_A = {mc.application_factor:g}, one tooth pair carrying the load; "
           "safety factors against sigma_Flim and sigma_Hlim of the material.\n\n"
           "| gear | material | face (mm) | root stress max (MPa) | contact stress max (MPa) | "
           "S_F | S_H | weakest tooth | z_eq min | face for target (mm) |\n"
           f"|---|---|---|---|---|---|---|---|---|---|\n{srows}\n\n" if strength else
           "Gear strength: not rated (placeholder gears without teeth).\n\n")
        + "\n\n".join(images) + "\n" + handover_md)


def _handover_stage(ctx, mech, mc, ch) -> str:
    """Placement, arrival window, combined sweep and GLB; returns the report block."""
    from export.formats.assembly import write_assembly
    from export.formats.handover import handover_gif
    from export.parts.machine_layout import handover_solids
    from export.pipeline.parts import check_machine
    ho = plan_handover(mech, mc, ch)
    s = handover_summary(ho)
    ar, lay = ho["arrival"], ho["layout"]
    ctx.verdicts[f"hand-over: beak opening within {ar.capture_radius:g} mm of the receiving point "
                 f"for +-{ar.window:g} s around the seedling's arrival (moves {ar.drift:.1f} mm)"] = \
        ar.drift <= ar.capture_radius
    if ar.closed_ok is not None:
        ctx.verdicts[f"hand-over: duckbill closed over the arrival window (carrier "
                     f"{ar.window_turn[0]:.1f} .. {ar.window_turn[1]:.1f} deg inside its closed "
                     f"{ho['closed_turn'][0]:.1f} .. {ho['closed_turn'][1]:.1f} deg; outside by "
                     f"{ar.closed_miss:.2f} deg)"] = bool(ar.closed_ok)
    plot_handover(ctx.register("machine/handover.png"), mech, ho)
    arrival_crank = 360.0 * ar.fall_time / mech.picker.design.period
    write_assembly(ctx.register("machine/handover.glb"), handover_solids(mech, lay, arrival_crank), "glb")
    handover_gif(ctx.register("machine/handover.gif"), mech, lay)
    sweep_md = ""
    if mech.check.planter and mech.check.picker:
        res = check_machine(mech, lay, mech.check.poses)
        data = res.pairs
        tight = sorted(data, key=lambda p: p.min_clearance)[:8]
        s["check"] = {"clean": res.clean, "pairs": len(data),
                      "smallest": [{"a": p.a, "b": p.b, "min_clearance": _finite(p.min_clearance, 4),
                                    "crank_turn": _finite(p.angle, 4)} for p in tight],
                      "collisions": [{"a": p.a, "b": p.b, "ranges": [c.as_dict() for c in p.collisions]}
                                     for p in res.collisions]}
        best = tight[0] if tight else None
        ctx.verdicts[f"no interference between picker and planter over a crank turn ({len(data)} pairs"
                     + (f"; smallest {best.min_clearance:.2f} mm, {best.a} / {best.b})" if best else ")")] = res.clean
        rows = "\n".join(f"| {p.a} | {p.b} | {p.min_clearance:.3f} | {p.angle:.2f} |" for p in tight)
        sweep_md = ("Both mechanisms together, every picker part against every planter part over one "
                    f"crank turn ({mech.check.poses} poses, carrier at {lay.ratio:.4g} turns per crank "
                    f"turn): **{'clean' if res.clean else 'INTERFERENCE'}**.\n\n"
                    "| planter part | picker part | smallest clearance (mm) | crank turn (deg) |\n"
                    f"|---|---|---|---|\n{rows}\n\n")
    ctx.sections["handover"] = s
    ctx.register("machine/handover.json").write_text(json.dumps(s, indent=2, sort_keys=True,
                                                                allow_nan=False) + "\n", encoding="utf-8")
    return ("\n### Hand-over\n\n"
            f"The claw releases the seedling at the throw {s['drop_height_mm']:g} mm above the beak "
            f"opening at target {ho['receive_target']} ({s['receive_point_mm'][0]:.2f}, {s['receive_point_mm'][1]:.2f}) mm "
            f"(at least {s['drop_height_min_mm']:.1f} mm keeps the seedling guide out of the sweep of "
            f"{ho['sweep_top_part']}): the picker's D goes to ({s['picker_D_mm'][0]:.2f}, "
            f"{s['picker_D_mm'][1]:.2f}) mm, its claw row centred on the beak (z shift {s['picker_dz_mm']:.2f} mm). "
            f"Fall time sqrt(2h/g) = {ar.fall_time:.4f} s; the drive is phased so the crank throws at "
            f"carrier turn {s['throw_carrier_turn_deg']:.2f} deg and the seedling arrives at "
            f"{ar.arrival_turn:.2f} deg (target {ho['receive_target']}). Within +-{ar.window:g} s of the arrival "
            f"(carrier {ar.window_turn[0]:.2f} .. {ar.window_turn[1]:.2f} deg) the opening moves "
            f"{ar.drift:.2f} mm (capture radius {ar.capture_radius:g} mm): "
            f"**{'met' if ar.drift <= ar.capture_radius else f'missed by {ar.miss:.2f} mm'}**. "
            "The duckbill's closed interval is "
            + ("not known (no duckbill; not checked)" if ar.closed_ok is None else
               f"carrier {ho['closed_turn'][0]:.2f} .. {ho['closed_turn'][1]:.2f} deg: the window "
               + ("lies inside it" if ar.closed_ok else
                  f"**leaves it by {ar.closed_miss:.2f} deg** (the jaws are not closed at the arrival)"))
            + f". The picker throws {mech.picker.design.claws} seedlings per crank turn and the beaks "
              f"pass target {ho['receive_target']} {2 * lay.ratio:.4g} times per crank turn: the guide hands them on one at a time.\n\n"
            + sweep_md
            + "![hand-over placement](machine/handover.png)\n\n`machine/handover.glb`: both mechanisms "
              "at the seedling's arrival; the animation turns them at their speed ratio over one crank "
              "turn:\n\n![both mechanisms](machine/handover.gif)\n")
