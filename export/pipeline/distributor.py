"""The guide and rotary distributor in the build's hand-over (SPEC §3b): design it from the
speed chain, the pot and the planter's receiving pose, place the picker over its funnels,
phase the carrier to its pots, and check every pot's path claw -> funnel -> cup -> beak.

Adds to the ``handover`` section ``distributor`` (the design, its drive and phase, the
phase error budget) and ``pots`` (the six paths, times and margins), one verdict row per pot.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from export.formats.json import json_number
from export.parts.machine_layout import MachineLayout, sweep_top
from geargen.errors import ConfigError
from geargen.verdict import Verdict
from export.parts.distributor import pot_part, pot_transforms, posed_solids
from linkage.distributor import (beak_margins, cup_count, design_distributor,
                                 phase_budget, pot_centre, with_phase)
from linkage.handover import beak_opening, place_picker, placed_at, receiving_turn

#: Rim of the turntable and floor plates beyond the cups (mm).
PLATE_RIM = 15.0


def plan_distributor(mech, mc, chain, dcfg, check, receive_target: int, closed) -> dict:
    """Design, placement, phase and checks (ConfigError when the drop point is too low)."""
    planter, picker = mech.planter, mech.picker
    design, case = planter.cfg.design, planter.cfg.case
    phi3 = math.degrees(receiving_turn(design, receive_target))
    p3 = beak_opening(design, case, np.array([math.radians(phi3)]))[0]
    z0, z1 = planter.dims.z["beak1"]
    zc = 0.5 * (z0 + z1)
    pot = planter.cfg.seedling                       # [seedling], SPEC §1c
    dz = zc - float(np.mean(picker.dims.row_z))
    claw_z = np.asarray(picker.dims.row_z, float) + dz
    beak_period = 30.0 / chain.carrier_rpm
    cups, R = cup_count(pot, dcfg, claw_z.size)
    reach = R * 1.05 + 0.5 * (pot.top_diameter + dcfg.cup_clearance) + dcfg.cup_wall + PLATE_RIM
    top, who = sweep_top(planter, float(p3[0]) - R, reach, (zc - reach, zc + reach))
    floor_min = top + dcfg.clearance_below
    lift = pot.height - check.insertion              # pot bottom below the claw tip
    pb = None if mc.drop_height is None else float(p3[1]) + mc.drop_height - lift
    try:
        d, paths = design_distributor(dcfg, pot, claw_z, receive_point=(p3[0], p3[1], zc),
                                      beak_period=beak_period, floor_min=floor_min,
                                      throw_pot_bottom=pb)
    except ValueError as exc:
        if mc.drop_height is None:
            raise ConfigError("distributor", "(table)", str(exc)) from None
        need = design_distributor(dcfg, pot, claw_z, receive_point=(p3[0], p3[1], zc),
                                  beak_period=beak_period, floor_min=floor_min)[0]
        h_min = need.throw_pot_bottom + lift - float(p3[1])
        if mc.drop_height_at_least:             # a synthesised planter stands higher
            raised = math.ceil(h_min * 10.0) / 10.0
            return plan_distributor(mech, replace(mc, drop_height=raised, drop_height_at_least=False), chain, dcfg, check,
                                    receive_target, closed) | {"drop_height_raised_from":
                                                               mc.drop_height}
        raise ConfigError("machine.drop_height", mc.drop_height,
                          f"at least {h_min:.1f} mm with the [distributor]: the claw tip at the "
                          f"throw above the beak opening must clear the guide over the "
                          f"distributor, whose floor is {dcfg.clearance_below:g} mm over the "
                          f"planter's {who} (y = {top:.1f} mm); short by "
                          f"{h_min - mc.drop_height:.1f} mm") from None
    first = min(q.t_beak for q in paths)
    if mc.distributor_phase:
        d, paths = with_phase(d, paths, mc.distributor_phase, first)
    h = d.throw_pot_bottom + lift - float(p3[1])
    x_claw = d.funnels[0].mouth[0]
    pl = placed_at(place_picker(picker.design.G_throw, (x_claw, float(p3[1])), h),
                   mc.picker_D, mc.reach_tolerance, "over the guide's funnels")
    w_c = chain.carrier_rpm * 6.0

    def carrier_turn(t):
        return phi3 + w_c * (np.asarray(t, float) - first)

    def opening(phi):
        phi = np.asarray(phi, float)
        return beak_opening(design, case, np.radians(phi.ravel())).reshape(phi.shape + (2,))

    width, depth = case.beak.width, planter.dims.beak_depth
    a, b, c = beak_margins(d, paths, opening, carrier_turn, closed, width, depth)
    budget = phase_budget(d, paths, opening, carrier_turn, closed, width, depth)
    locked = abs(picker.design.claws * picker.design.speed_rpm - 2.0 * chain.carrier_rpm) <= \
        1e-9 * chain.carrier_rpm
    layout = MachineLayout(dx=pl.picker_origin[0], dy=pl.picker_origin[1], dz=dz,
                           ratio=chain.carrier_rpm / picker.design.speed_rpm, arrival_turn=phi3,
                           fall_time=first, carrier_rpm=chain.carrier_rpm)
    return {"distributor": d, "paths": paths, "placement": pl, "layout": layout, "locked": locked,
            "beak_inplane": a[:, 0], "beak_across": b[:, 0], "closed_margin": c[:, 0],
            "budget": budget, "receive_turn": phi3, "floor_over": (top, who), "drop_height": h,
            "closed_turn": closed, "receive_target": receive_target,
            "carrier_turn": carrier_turn}


def _n(v, nd=4):
    r = json_number(v, nd)
    return None if r is None else r + 0.0


def distributor_summary(plan: dict, mc) -> dict:
    d, paths = plan["distributor"], plan["paths"]
    lead, lag = plan["budget"]
    w_c = plan["layout"].carrier_rpm * 6.0
    pots = []
    for k, q in enumerate(paths):
        f = d.funnels[k]
        pots.append({
            "claw": q.claw + 1, "funnel": q.claw + 1, "cup": q.cup, "beak": 1 + q.pass_index % 2,
            "beak_pass": q.pass_index + 1,
            "claw_z_mm": _n(f.mouth[2]), "chute_angle_deg": _n(f.chute_angle, 3),
            "times_s": {"on_chute": _n(q.t_chute), "into_outlet": _n(q.t_outlet),
                        "into_cup": _n(q.t_cup), "in_cup": _n(q.t_floor),
                        "released": _n(q.t_release), "into_beak": _n(q.t_beak)},
            "cup_margin_mm": _n(q.cup_margin), "beak_margin_mm": _n(plan["beak_inplane"][k]),
            "beak_margin_across_mm": _n(plan["beak_across"][k]),
            "closed_margin_deg": _n(plan["closed_margin"][k]), "ok": pot_ok(plan, k)})
    dist = {"cups": d.cups, "pitch_radius_mm": _n(d.radius), "pitch_deg": _n(d.pitch),
            "cup_bore_mm": _n(d.bore), "cup_outer_mm": _n(d.cup_outer),
            "turntable_rpm": _n(d.rpm), "turntable_per_carrier": _n(d.rpm / plan["layout"].carrier_rpm, 6),
            "axis_mm": [_n(d.center[0]), _n(d.center[1])], "floor_top_mm": _n(d.floor_top),
            "cup_y_mm": [_n(d.cup_bottom), _n(d.cup_top)], "funnel_mouth_y_mm": _n(d.mouth_y),
            "hole_angle_deg": _n(d.hole_angle), "theta0_deg": _n(d.theta0),
            "fall_to_beak_s": _n(d.fall_to_beak), "carry_mm": _n(d.carry),
            "drive": mc.distributor_drive, "phase_deg": mc.distributor_phase,
            "phase_locked": bool(plan["locked"]),
            "phase_budget_carrier_deg": [_n(lead, 2), _n(lag, 2)],
            "phase_budget_turntable_deg": [_n(lead * d.omega / w_c, 3), _n(lag * d.omega / w_c, 3)],
            "phase_budget_picker_turntable_deg": _n(math.degrees(
                min(q.cup_margin for q in paths) / d.radius), 3),
            "floor_over": {"y_mm": _n(plan["floor_over"][0]), "part": plan["floor_over"][1]}}
    return {"distributor": dist, "pots": pots}


def pot_ok(plan: dict, k: int) -> bool:
    q = plan["paths"][k]
    return bool(q.cup_margin >= 0 and plan["beak_inplane"][k] >= 0 and plan["beak_across"][k] >= 0
                and plan["closed_margin"][k] >= 0)


def distributor_verdicts(plan: dict) -> tuple[Verdict, ...]:
    """Phase lock, each pot's path to its beak (figure: its smallest margin in mm; the
    closed margin, deg, is in its text), and the phase error budget (figure: the smaller
    of the lead and the lag, deg)."""
    d, paths = plan["distributor"], plan["paths"]
    lead, lag = plan["budget"]
    out = [Verdict("distributor.phase_locked", plan["locked"],
                   f"distributor phase-locked: one crank turn = {len(paths)} beak passes "
                   f"(turntable {d.rpm:.3f} r/min, {d.cups} cups)")]
    for k, q in enumerate(paths):
        out.append(Verdict(
            f"distributor.pot_{q.claw + 1}", pot_ok(plan, k),
            f"hand-over pot {q.claw + 1}: claw {q.claw + 1} -> funnel {q.claw + 1} -> cup {q.cup} "
            f"(in at {q.t_cup:.3f} s, margin {q.cup_margin:.2f} mm) -> beak {1 + q.pass_index % 2} "
            f"pass {q.pass_index + 1} (at {q.t_beak:.3f} s, margin {plan['beak_inplane'][k]:.2f} "
            f"mm in plane, {plan['beak_across'][k]:.2f} across, closed "
            f"{plan['closed_margin'][k]:.1f} deg inside)",
            min(q.cup_margin, plan["beak_inplane"][k], plan["beak_across"][k]), 0.0, "mm"))
    out.append(Verdict("distributor.phase_budget", lead < 0 < lag,
                       f"distributor phase error budget: the carrier may drift {lead:+.2f} .. "
                       f"{lag:+.2f} deg against the turntable before a pot misses",
                       min(-lead, lag), 0.0, "deg"))
    return tuple(out)


def distributor_animation(mech, plan: dict) -> dict:
    """The layout's animation fields: the pots of this throw and the one before as parts,
    their poses (the design's model, :func:`linkage.distributor.pot_centre`) and the
    distributor's 3-D solids at a crank turn."""
    d, paths = plan["distributor"], plan["paths"]
    design, case = mech.planter.cfg.design, mech.planter.cfg.case
    period = mech.picker.design.period
    pots = tuple(pot_part(d, 6 * m + k) for m in range(2) for k in range(len(paths)))

    def pose(crank_turn):
        t = np.asarray(crank_turn, float) * period / 360.0
        out = {}
        for m in range(2):                               # this throw (m = 0), the one before
            for k, q in enumerate(paths):
                beak2 = 180.0 * (q.pass_index % 2)

                def opening(tau, beak2=beak2):
                    phi = plan["carrier_turn"](tau - m * period) - beak2
                    return beak_opening(design, case, np.radians(phi))
                c = pot_centre(d, q, t + m * period, opening)
                out[f"pot_{6 * m + k}"] = pot_transforms(c[:, :2])
        return out

    def solids(crank_turn):
        return posed_solids(d, plan["parts"], float(crank_turn) * period / 360.0)
    return {"pot_parts": pots, "pot_pose": pose, "solids": solids}
