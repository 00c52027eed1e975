"""The machine stage's soil and rating pieces: the safety-against-soil curve (SPEC §4b) and
the ``soil`` and ``strength`` sections of summary.json.

The curve: the build's soil texture calibrated to cone indices across
:data:`linkage.soil_params.CONE_INDEX_RANGE`, the loads and the gear rating redone at each; per
gear the smallest bending (Y_M included) and contact safety factors and the life; with a
duckbill, the spring designed for the build's soil judged at each: its roller-cam contact
force minima and jump speed (:func:`linkage.duckbill_spring.spring_margin`).
"""
from __future__ import annotations

import math

import numpy as np

from export.formats.json import json_number
from geargen.verdict import Verdict
from linkage.duckbill_spring import spring_margin
from linkage.gear_rating import planter_gear_ratings
from linkage.planter_loads import planter_loads
from linkage.soil_params import CONE_INDEX_RANGE, calibrate_cone_index

#: cone indices of the curve (MPa): log-spaced over the documented range, the presets' included.
CURVE_POINTS = 9


def curve_cone_indices(soil) -> np.ndarray:
    """Log-spaced cone indices over the documented range, and the build's own soil's."""
    lo = max(CONE_INDEX_RANGE[0], 1.05 * soil.gamma * soil.reference_depth * soil.N_q)
    q = np.geomspace(lo, CONE_INDEX_RANGE[1], CURVE_POINTS)
    return np.unique(np.round(np.append(q, soil.cone_index), 6))


def spring_row(lp, spring) -> dict | None:
    """The duckbill spring's margin in the loads ``lp`` (beak 1), or None without a spring;
    ``spring``: the build's linkage.duckbill_spring.DuckbillSpringResult (the spring as
    designed for the build's soil, its cam's Hertz factor and limit)."""
    if spring is None or 1 not in lp.duckbill:
        return None
    m = spring_margin(lp.duckbill[1][0], spring.spring, spring.spec,
                      hertz_factor=spring.hertz_factor, hertz_limit=spring.hertz_limit)
    return {"contact_force_min_N": json_number(m.contact_min),
            "contact_force_min_fast_N": json_number(m.contact_min_fast),
            "jump_speed_factor": json_number(m.jump_factor),
            "hertz_max_MPa": json_number(m.hertz_max), "hertz_safety": json_number(m.hertz_safety),
            "ok": bool(m.ok)}


def safety_curve(soil, loads_args: dict, rating_args: dict, spring=None) -> list[dict]:
    """One row per cone index: the soil's cohesion, the peak soil force and per gear S_F (with
    Y_M), S_H and the life (h); with the duckbill's spring (``spring``, the build's
    DuckbillSpringResult) its margin (:func:`spring_row`).  ``loads_args`` / ``rating_args``:
    the keyword arguments of :func:`planter_loads` (without ``soil``) and of
    :func:`planter_gear_ratings` (with the pair)."""
    rows = []
    for q in curve_cone_indices(soil):
        s = calibrate_cone_index(soil, float(q))
        lp = planter_loads(soil=s, **loads_args)
        gears = planter_gear_ratings(lp, **rating_args)
        margin = spring_row(lp, spring)
        row = {"cone_index_MPa": json_number(q), "cohesion_kPa": json_number(s.cohesion),
               "soil_force_peak_N": json_number(np.linalg.norm(lp.soil_force, axis=1).max()),
               "carrier_torque_peak_Nm": json_number(np.abs(lp.torque).max()),
               "gears": {g.name: {"safety_bending": json_number(g.safety_bending),
                                  "safety_contact": json_number(g.safety_contact),
                                  "life_hours": json_number(g.life_hours)} for g in gears}}
        if margin is not None:
            row["duckbill_spring"] = margin
        rows.append(row)
    return rows


def soil_summary(res: dict) -> dict:
    """``soil``: the model's inputs, the peak axial and lateral forces on a beak, the curve."""
    lp, soil = res["planter"], res["soil"]
    sf = lp.soil
    deg = np.degrees(lp.Phi)
    ax, lat = np.linalg.norm(sf.axial, axis=1), np.linalg.norm(sf.lateral, axis=1)
    tot = np.linalg.norm(sf.force, axis=1)
    return {"model": {k: (json_number(v) if isinstance(v, float) else v)
                      for k, v in soil.as_dict().items()},
            "beak_width_mm": res["beak_width"],
            "axial_peak_N": json_number(ax.max()), "axial_peak_turn_deg": json_number(deg[ax.argmax()], 3),
            "lateral_peak_N": json_number(lat.max()),
            "lateral_peak_turn_deg": json_number(deg[lat.argmax()], 3),
            "total_peak_N": json_number(tot.max()), "total_peak_turn_deg": json_number(deg[tot.argmax()], 3),
            "depth_max_mm": json_number(sf.depth.max(), 4),
            "safety_curve": res["safety_curve"]}


def strength_rows(assessments) -> list[dict]:
    """``strength``: one row per gear."""
    out = []
    for g in assessments:
        r = g.rating
        out.append({"name": r.name, "material": r.material, "teeth": r.teeth,
                    "module_mm": json_number(r.module), "face_mm": r.face,
                    "root_stress_max_MPa": json_number(r.root_stress_max),
                    "contact_stress_max_MPa": json_number(r.contact_stress_max),
                    "safety_bending": json_number(g.safety_bending),
                    "safety_bending_without_Y_M": json_number(g.safety_bending_no_YM),
                    "Y_M_min": json_number(float(g.life.Y_M.min()), 4),
                    "safety_contact": json_number(g.safety_contact),
                    "weakest_tooth": g.weakest_tooth,
                    "life_hours": json_number(g.life_hours),
                    "design_hours": g.design_hours,
                    "alternating_bending": g.alternating_bending,
                    "load_reversal_deg": [{"mesh": m, "from": json_number(a, 3), "to": json_number(b, 3)}
                                          for m, a, b in g.reversals],
                    "z_eq_min": json_number(r.z_eq.min(), 3),
                    "face_needed_mm": json_number(g.face_needed, 2),
                    "target_safety": r.target_safety,
                    "outside_lewis_table": r.below_table,
                    "ok": bool(g.ok)})
    return out


def assessment_verdicts(assessments) -> tuple[Verdict, ...]:
    """One row per gear: ``strength met`` or ``strength MISSED`` with the gear, the weakest
    tooth and its figures against the target safety and the design hours (figure: the
    gear's smaller safety factor; its life is in the text)."""
    out = []
    for g in assessments:
        r = g.rating
        t = g.weakest_tooth
        life = g.life.life_hours_per_tooth[t]
        word = "met" if g.ok else "MISSED"
        text = (f"gear {r.name} ({r.material}): strength {word} at tooth {t}: S_F "
                f"{g.life.safety_bending[t]:.2f} (Y_M {g.life.Y_M[t]:.2f}), S_H "
                f"{g.life.safety_contact[t]:.2f} {'>=' if g.ok else 'vs'} {r.target_safety:g}; "
                f"life {'infinite' if not math.isfinite(life) else f'{life:.4g} h'} "
                f"{'>=' if g.ok else 'vs'} {g.design_hours:g} h; gear minima S_F "
                f"{g.safety_bending:.2f}, S_H {g.safety_contact:.2f}")
        if r.below_table:
            text += "; z_eq below 12, outside the Lewis table: not rated"
        if not g.ok:
            text += f"; a face width of {g.face_needed:.1f} mm would reach the safety target"
        out.append(Verdict(f"strength.{r.name}", g.ok, text,
                           min(g.safety_bending, g.safety_contact), r.target_safety, ""))
    return tuple(out)


def write_teeth_csv(path, assessments) -> None:
    """machine/teeth.csv: one row per gear and tooth, the cycle's largest normal force and root
    and contact stress on each flank, Y_M, the safety factors, Miner damage per carrier turn
    and the life (h; empty: infinite)."""
    head = ["gear", "tooth", "F_n_max_N", "root_plus_MPa", "root_minus_MPa", "contact_max_MPa",
            "Y_M", "S_F", "S_F_without_Y_M", "S_H", "damage_bending_per_turn",
            "damage_contact_per_turn", "life_h"]
    lines = [",".join(head)]
    for g in assessments:
        sp, lf = g.spectrum, g.life
        plus, minus = sp.flank_roots
        load = sp.load.max(axis=0)
        cont = sp.contact.max(axis=0)
        life = lf.life_hours_per_tooth
        for t in range(plus.size):
            vals = [load[t], plus[t], minus[t], cont[t], lf.Y_M[t], lf.safety_bending[t],
                    lf.safety_bending_no_YM[t], lf.safety_contact[t], lf.damage_bending[t],
                    lf.damage_contact[t], life[t]]
            lines.append(",".join([g.name, str(t)] + [f"{v:.6g}" if math.isfinite(v) else ""
                                                      for v in vals]))
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write("\n".join(lines) + "\n")
