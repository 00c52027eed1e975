"""The ``machine`` stage of ``geargen build``: speed chain, loads, gear strength (SPEC §4b).

Runs when the config has a ``[machine]`` table (and a ``[planter]``).  Writes
``machine/machine.json`` (every number below), ``machine/loads.csv`` (torque and
power against angle), ``machine/torque.png`` and ``machine/stress.png``, adds
the verdict rows and the summary sections ``machine``, ``loads`` and ``strength``.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from export import workers
from export.formats.assembly import write_assembly
from export.formats.json import json_number, write_json
from export.parts.machine_layout import MachineLayout, handover_solids, sweep_top
from export.parts.mass import body_inertia, model_inertia
from export.parts.planter import PlanterModel
from export.pipeline.animation import handover_gif
from export.pipeline.context import BuildContext
from export.pipeline.records import HandoverResult, MachineResult
from export.pipeline.check import check_machine
from export.pipeline.duckbill_spring import PLOT as SPRING_PLOT
from export.pipeline.duckbill_spring import (duckbill_spring_analysis, machine_inputs,
                                             spring_summary)
from export.parts.distributor import file_parts, sweep_parts
from export.pipeline.distributor import (distributor_animation, distributor_summary,
                                         distributor_verdicts, plan_distributor)
from geargen.errors import ConfigError
from geargen.verdict import Verdict
from linkage.gear_rating import planter_gear_ratings
from linkage.handover import arrival_check, beak_opening, place_picker, placed_at, receiving_turn
from linkage.picker_loads import picker_loads
from linkage.planter_loads import planter_loads
from export.pipeline.soil_safety import (assessment_verdicts, safety_curve, soil_summary,
                                        strength_rows, write_teeth_csv)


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


def analyse_machine(settings, mech) -> dict:
    """Everything the stage reports, as plain Python objects plus the result objects;
    ``settings`` is the validated config (:class:`export.config.BuildConfig`)."""
    mc = settings.machine
    if mech.planter is None:
        raise ConfigError("machine", "(table)", "needs a [planter] table (the speed chain starts "
                                                "at the planter's S0)")
    planter, picker = mech.planter, mech.picker
    case, design = planter.cfg.case, planter.cfg.design
    lib = mech.parts.library
    chain, inertia_p, width, soil = machine_inputs(settings, planter, picker, lib)
    alpha = math.radians(mech.gears.config.cutter().pressure_angle) if mech.gears else math.radians(20)
    spring = planter.spring     # the model's return spring (a part) when designed for this soil
    if spring is None or spring.forces.soil != soil or spring.carrier_rpm != chain.carrier_rpm:
        spring = duckbill_spring_analysis(planter, inertia_p, chain.carrier_rpm, lib, width,
                                          mc.samples, soil)
    loads_args = dict(design=design, case=case, inertia=body_inertia(planter, inertia_p),
                      carrier_rpm=chain.carrier_rpm,
                      samples=mc.samples, beak_width=width, seedling_mass=mc.seedling_mass,
                      receive_target=receiving_target(planter),
                      pressure_angle=alpha, duckbill=planter.duckbill,
                      spring=None if spring is None else (spring.spring, spring.spec))
    loads_p = planter_loads(soil=soil, **loads_args)
    loads_k = None
    if picker is not None:
        inertia_k = body_inertia(picker, model_inertia(picker, lib))
        loads_k = picker_loads(picker.design, inertia_k, samples=mc.samples,
                               seedling_mass=mc.seedling_mass)
    assessments: tuple = ()             # (linkage.gear_rating.planter_gear_ratings)
    curve: list[dict] = []
    if planter.pair is not None:
        rating_args = dict(pair=planter.pair, materials=gear_materials(planter, lib),
                           face=planter.dims.face, pressure_angle=alpha,
                           application_factor=mc.application_factor,
                           target_safety=mc.target_safety, design_hours=mc.design_hours)
        assessments = planter_gear_ratings(loads_p, **rating_args)
        curve = safety_curve(soil, loads_args, rating_args, spring)
    return {"config": mc, "chain": chain, "planter": loads_p, "picker": loads_k,
            "assessments": assessments, "ratings": tuple(a.rating for a in assessments),
            "inertia": inertia_p, "beak_width": width, "soil": soil, "safety_curve": curve,
            "duckbill_spring": spring}


def _rms(x):
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def summaries(res: dict) -> tuple[dict, dict, list]:
    """The ``machine``, ``loads`` and ``strength`` sections of summary.json (``soil``:
    :func:`export.pipeline.soil_safety.soil_summary`)."""
    ch, mc, lp, lk = res["chain"], res["config"], res["planter"], res["picker"]
    machine = {"carrier_rpm": json_number(ch.carrier_rpm), "plants_per_min_per_row": json_number(ch.plants_per_min_per_row),
               "picker_plants_per_min_per_row": json_number(ch.picker_plants_per_min_per_row)
               if ch.picker_plants_per_min_per_row is not None else None,
               "speed_chain_ok": bool(ch.ok), "forward_speed_mm_s": ch.forward_speed,
               "plant_spacing_mm": ch.plant_spacing, "rows": ch.rows,
               "plants_per_min": json_number(ch.plants_per_min), "speed_margin": ch.speed_margin,
               "picker_crank_rpm": ch.picker_crank_rpm,
               "shortfall_per_min": json_number(ch.shortfall_per_min) if ch.shortfall_per_min is not None else None,
               "excess_per_min": json_number(ch.excess_per_min) if ch.excess_per_min is not None else None,
               "crank_rpm_needed": json_number(ch.crank_rpm_needed) if ch.crank_rpm_needed is not None else None}
    mean_p = float(np.mean(lp.power))
    mean_k = float(np.mean(lk.power)) if lk is not None else 0.0
    loads = {"carrier_torque_peak_Nm": json_number(np.abs(lp.torque).max()),
             "carrier_torque_rms_Nm": json_number(_rms(lp.torque)),
             "carrier_power_peak_W": json_number(np.abs(lp.power).max()),
             "carrier_power_mean_W": json_number(mean_p),
             "crank_torque_peak_Nm": json_number(np.abs(lk.torque).max()) if lk is not None else None,
             "crank_torque_rms_Nm": json_number(_rms(lk.torque)) if lk is not None else None,
             "crank_power_peak_W": json_number(np.abs(lk.power).max()) if lk is not None else None,
             "crank_power_mean_W": json_number(mean_k) if lk is not None else None,
             "power_W": json_number(mean_p + mean_k),
             "machine_power_W": json_number(ch.rows * (mean_p + mean_k)),
             "soil_force_peak_N": json_number(np.linalg.norm(lp.soil_force, axis=1).max()),
             "meshes": [{"name": m.name, "F_n_peak_N": json_number(m.F_n.max()),
                         "torque_peak_Nm": json_number(np.abs(m.torque).max())} for m in lp.meshes],
             "model": {"soil": res["soil"].name, "beak_width_mm": res["beak_width"],
                       "seedling_mass_kg": mc.seedling_mass,
                       "part_masses_kg": {k: json_number(v.mass) for k, v in sorted(res["inertia"].items())}}}
    strength = strength_rows(res["assessments"])
    return machine, loads, strength


def write_loads_csv(path, res: dict) -> None:
    lp, lk = res["planter"], res["picker"]
    sf = lp.soil
    head = ["carrier_turn_deg", "carrier_torque_Nm", "carrier_power_W"] + \
        [f"{m.name}_Fn_N" for m in lp.meshes] + ["soil_axial_N", "soil_lateral_N", "soil_depth_mm"]
    cols = [np.degrees(lp.Phi), lp.torque, lp.power] + [m.F_n for m in lp.meshes] + \
        [np.linalg.norm(sf.axial, axis=1), np.linalg.norm(sf.lateral, axis=1), sf.depth]
    if lk is not None and lk.t.size == lp.Phi.size:
        sgn = 1.0 if lk.omega1 > 0 else -1.0
        head += ["crank_turn_deg", "crank_torque_Nm", "crank_power_W"]
        turn = np.degrees(sgn * (lk.crank_angle - lk.crank_angle[0]))
        cols += [turn, lk.torque, lk.power]
    rows = [",".join(head)] + [",".join(f"{v:.6g}" for v in row) for row in np.column_stack(cols)]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


def receiving_target(planter: PlanterModel) -> int:
    """The target at which the beak receives the seedling: the duckbill's, else 3 (SPEC §4b)."""
    duck = planter.duckbill
    return 3 if duck is None else duck.timing.receiving_target


def duckbill_closed_turns(planter: PlanterModel):
    """(start, end) carrier turns (deg from target 1) over which the duckbill is closed:
    from its ``closed`` event to the next ``open_start``; None without a duckbill."""
    duck = planter.duckbill
    if duck is None:
        return None
    chi = duck.timing.chi                       # open_start, fully_open, close_start, closed (rad)
    law = planter.cfg.design.law()
    # in time from closed to the next open_start: for a carrier turning against chi ("cw")
    # that runs down from chi[3] to chi[0] - 2 pi
    ends = [chi[3], chi[0] + 2.0 * math.pi] if duck.timing.sense > 0 else \
        [chi[0] - 2.0 * math.pi, chi[3]]
    start, end = law.phi(np.array(ends))
    return math.degrees(float(start)), math.degrees(float(end))


def plan_handover(mech, mc, chain):
    """Placement, timing and layout of the hand-over (ConfigError when the drop point is out of reach)."""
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
    if h < h_min and mc.drop_height_at_least:     # a synthesised planter stands higher
        raised = plan_handover(mech, replace(mc, drop_height=math.ceil(h_min * 10.0) / 10.0,
                                               drop_height_at_least=False),
                               chain)
        return raised | {"drop_height_raised_from": h}
    if h < h_min:
        raise ConfigError("machine.drop_height", h,
                          f"at least {h_min:.1f} mm: a lower drop point puts the seedling guide "
                          f"inside the sweep of {who} (which reaches y = {top:.1f} mm in the "
                          f"guide's column; the beak opening at target {rt} is at y = {p3[1]:.1f} mm, "
                          f"guide_clearance {mc.guide_clearance:g} mm); short by {h_min - h:.1f} mm")
    pl = placed_at(place_picker(picker.design.G_throw, p3, h), mc.picker_D, mc.reach_tolerance,
                   f"{h:g} mm above the beak opening at target {rt}")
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
    return {"drop_height_mm": pl.drop_height, "drop_height_min_mm": json_number(ho["h_min"], 3),
            "drop_height_raised_from_mm": ho.get("drop_height_raised_from"),
            "receive_point_mm": [json_number(v, 4) for v in pl.receive_point],
            "drop_point_mm": [json_number(v, 4) for v in pl.drop_point],
            "picker_D_mm": [json_number(v, 4) for v in pl.picker_origin], "picker_dz_mm": json_number(lay.dz, 4),
            "fall_time_s": json_number(ar.fall_time), "arrival_turn_deg": json_number(ar.arrival_turn, 4),
            "window_s": ar.window, "window_turn_deg": [json_number(v, 4) for v in ar.window_turn],
            "drift_mm": json_number(ar.drift, 4), "capture_radius_mm": ar.capture_radius,
            "miss_mm": json_number(ar.miss, 4), "window_ok": bool(ar.ok),
            "closed_interval_checked": ar.closed_ok is not None,
            "closed_turn_deg": None if ho["closed_turn"] is None else [json_number(v, 4) for v in ho["closed_turn"]],
            "closed_miss_deg": None if ar.closed_miss is None else json_number(ar.closed_miss, 4),
            "speed_ratio": json_number(lay.ratio), "throw_carrier_turn_deg": json_number(float(lay.carrier_turn(0.0)), 4)}


def chain_verdicts(ch) -> tuple[Verdict, ...]:
    """The picker's delivery against the planter's planting rate, over and under both
    failing (:class:`linkage.machine.SpeedChain`): its figure the picker's rate, its limit
    the planter's (1 -+ margin)."""
    if ch.picker_plants_per_min_per_row is None:
        return ()
    rate, m = ch.plants_per_min_per_row, ch.speed_margin
    return (Verdict("speed_chain", ch.ok,
                    f"speed chain: picker {ch.picker_plants_per_min_per_row:.2f} plants/min per "
                    f"row matches the planter's {rate:.2f} within {m:.0%}",
                    ch.picker_plants_per_min_per_row, ((1 - m) * rate, (1 + m) * rate),
                    "plants/min per row", why=None if ch.ok else ch.mismatch()),)


def stage_machine(ctx: BuildContext) -> MachineResult | None:
    """Speed chain, loads and gear strength (a config with ``[machine]``)."""
    # runs only for a config with the tables export.build.STAGE_NEEDS names
    mech = ctx.mechanisms
    res = analyse_machine(ctx.design_settings, mech)
    machine, loads, strength = summaries(res)
    ch, mc = res["chain"], res["config"]
    soil = soil_summary(res)
    sections = {"machine": machine, "loads": loads, "strength": strength, "soil": soil}
    if res["duckbill_spring"] is not None:
        sections["duckbill_spring"] = spring_summary(res["duckbill_spring"])
    write_json(ctx.register("machine/machine.json"),
               {"machine": machine, "loads": loads, "strength": strength, "soil": soil,
                "speed_chain": ch.text()})
    write_loads_csv(ctx.register("machine/loads.csv"), res)
    if res["assessments"]:
        write_teeth_csv(ctx.register("machine/teeth.csv"), res["assessments"])
    from export.plots.machine import plot_safety_curve, plot_stress, plot_torques  # matplotlib: loaded only to draw
    # the plots and the GIF are drawn in the background when a job is free (export.workers)
    workers.in_background(plot_torques, ctx.register("machine/torque.png"), res)
    images = ["![torque against angle](machine/torque.png)"]
    if res["ratings"]:
        workers.in_background(plot_stress, ctx.register("machine/stress.png"), res)
        images.append("![stress along the pitch curve](machine/stress.png)")
        sm = soil["model"]
        workers.in_background(plot_safety_curve, ctx.register("machine/safety_vs_soil.png"),
                              soil["safety_curve"], target=mc.target_safety,
                              application_factor=mc.application_factor, soil_name=sm["name"],
                              cone_index=sm["cone_index_MPa"],
                              reference_depth=sm["reference_depth_mm"],
                              spring=sections.get("duckbill_spring"))
        images.append("![safety factors against soil strength](machine/safety_vs_soil.png)")
    verdicts = chain_verdicts(ch)
    if res["duckbill_spring"] is not None:
        verdicts += res["duckbill_spring"].checks
        from export.plots.duckbill_spring import plot_contact
        workers.in_background(plot_contact, ctx.register(SPRING_PLOT), res["duckbill_spring"])
    handover = None
    if (mc.drop_height is not None or ctx.design_settings.distributor is not None) \
            and mech.picker is not None:
        handover, ho_verdicts = handover_stage(ctx, mech, mc, ch)
        verdicts += ho_verdicts
        sections["handover"] = handover.summary
    verdicts += assessment_verdicts(res["assessments"])
    return MachineResult(sections=sections, verdicts=verdicts, analysis=res, images=tuple(images),
                         handover=handover)


def _combined_sweep(mech, lay, s: dict, poses: int):
    """Both mechanisms together over a crank turn: (SweepResult, (clean, poses, tightest)).
    Its verdict is the check stage's (check/check.json lists its pairs as "machine")."""
    res = check_machine(mech, lay, poses)
    data = res.pairs
    tight = sorted(data, key=lambda p: p.min_clearance)[:8]
    s["check"] = {"clean": res.clean, "pairs": len(data),
                  "smallest": [{"a": p.a, "b": p.b, "min_clearance": json_number(p.min_clearance, 4),
                                "crank_turn": json_number(p.angle, 4)} for p in tight],
                  "collisions": [{"a": p.a, "b": p.b, "ranges": [c.as_dict() for c in p.collisions]}
                                 for p in res.collisions]}
    return res, (res.clean, poses, tuple(tight))


def _direct_drop(mech, mc, ch):
    """The hand-over without a distributor: one claw's drop into one beak pass."""
    ho = plan_handover(mech, mc, ch)
    s = handover_summary(ho)
    ar = ho["arrival"]
    verdicts = (Verdict("handover.capture", ar.drift <= ar.capture_radius,
                        f"hand-over: beak opening within {ar.capture_radius:g} mm of the receiving "
                        f"point for +-{ar.window:g} s around the seedling's arrival (moves "
                        f"{ar.drift:.1f} mm)", ar.drift, ar.capture_radius, "mm"),)
    if ar.closed_ok is not None:
        verdicts += (Verdict("handover.closed_over_arrival", ar.closed_ok,
                             f"hand-over: duckbill closed over the arrival window (carrier "
                             f"{ar.window_turn[0]:.1f} .. {ar.window_turn[1]:.1f} deg inside its "
                             f"closed {ho['closed_turn'][0]:.1f} .. {ho['closed_turn'][1]:.1f} "
                             f"deg; outside by {ar.closed_miss:.2f} deg)", ar.closed_miss, 0.0,
                             "deg"),)
    return ho, s, verdicts


def _through_distributor(settings, mech, mc, ch, dcfg):
    """The hand-over through the guide and distributor: every claw's pot into its beak pass."""
    rt = receiving_target(mech.planter)
    plan = plan_distributor(mech, mc, ch, dcfg, settings.check, rt,
                            duckbill_closed_turns(mech.planter))
    pl, lay = plan["placement"], plan["layout"]
    d = plan["distributor"]
    receive = (float(d.receive_point[0]), float(d.receive_point[1]))
    ho = {"placement": replace(pl, receive_point=receive), "layout": lay, "receive_target": rt,
          "sweep_top": plan["floor_over"][0], "closed_turn": plan["closed_turn"], "plan": plan}
    s = {"drop_height_mm": json_number(plan["drop_height"], 4),
         "drop_height_raised_from_mm": plan.get("drop_height_raised_from"),
         "receive_point_mm": [json_number(v, 4) for v in receive],
         "drop_point_mm": [json_number(v, 4) for v in pl.drop_point],
         "picker_D_mm": [json_number(v, 4) for v in pl.picker_origin],
         "picker_dz_mm": json_number(lay.dz, 4), "speed_ratio": json_number(lay.ratio),
         "first_arrival_s": json_number(lay.fall_time),
         "closed_turn_deg": None if ho["closed_turn"] is None else
         [json_number(v, 4) for v in ho["closed_turn"]],
         "throw_carrier_turn_deg": json_number(float(lay.carrier_turn(0.0)), 4)}
    s.update(distributor_summary(plan, mc))
    plan["parts"] = file_parts(d, mech.parts.picker.material("frame"))
    ho["layout"] = replace(lay, extra=tuple(sweep_parts(d, plan["parts"])),
                           **distributor_animation(mech, plan))
    return ho, s, distributor_verdicts(plan)


def handover_plan(settings, mech, mc, ch):
    """(plan, summary section, verdicts) of the hand-over: through the distributor when the
    config has a ``[distributor]``, else the direct drop."""
    if settings.distributor is None:
        return _direct_drop(mech, mc, ch)
    return _through_distributor(settings, mech, mc, ch, settings.distributor)


def handover_stage(ctx: BuildContext, mech, mc, ch) -> tuple[HandoverResult, tuple[Verdict, ...]]:
    """Placement, arrival (direct or through the distributor), combined sweep and GLB;
    (result, verdicts)."""
    if ctx.synth and mc.drop_height is not None:   # the config's was for the seed's planter
        mc = replace(mc, drop_height_at_least=True)
    ho, s, verdicts = handover_plan(ctx.design_settings, mech, mc, ch)
    lay = ho["layout"]
    from export.plots.machine import plot_handover  # matplotlib: loaded only to draw
    workers.in_background(plot_handover, ctx.register("machine/handover.png"), mech, ho)
    arrival_crank = 360.0 * lay.fall_time / mech.picker.design.period
    write_assembly(ctx.register("machine/handover.glb"), handover_solids(mech, lay, arrival_crank), "glb")
    if ctx.animation:                       # --no-animation: no GIF anywhere in the package
        workers.in_background(handover_gif, ctx.register("machine/handover.gif"), mech, lay)
    combined = sweep = None
    if mech.check.planter and mech.check.picker:
        # --poses sets every swept check's poses, this one's too
        combined, sweep = _combined_sweep(mech, lay, s, ctx.poses or mech.check.poses)
    write_json(ctx.register("machine/handover.json"), s)
    return HandoverResult(plan=ho, summary=s, claws=mech.picker.design.claws, sweep=sweep,
                          animation=ctx.animation, distributor=ho.get("plan"),
                          combined=combined), verdicts
