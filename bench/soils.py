#!/usr/bin/env python3
"""bench/soils: the seed machine's loads and gear strength on the [soil] presets, beside the
single-k model it replaced (issue 25).

For each preset soil (and each carrier sense): the peak soil force on a beak (axial, lateral,
total), the peak carrier torque and the tooth normal forces of the four meshes; then the
seed's gears rated on the listed quenched-and-tempered steels with the face width that would
pass.  The old model's figures (k = 0.02 N/mm^2 x depth x width at the tip) are quoted as
they were printed: 88.9 N, 17.85 N m, 746-876 N.

Usage: python bench/soils.py [CONFIG] [--json]   (default: the seed example)
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

OLD = {"soil_force_peak_N": 88.9, "carrier_torque_peak_Nm": 17.85, "tooth_force_N": [746.0, 876.0]}
STEELS = ("steel C45 QT", "steel 40Cr QT")


def with_sense(case, sense: str):
    try:
        return dataclasses.replace(case, carrier_sense=sense)
    except TypeError:          # a PlanterCase before [planter] carrier_sense
        out = copy.copy(case)
        object.__setattr__(out, "carrier_sense", sense)
        return out


def _gear_text(name: str, g: dict) -> str:
    life = "inf" if not np.isfinite(g["life_h"]) else f"{g['life_h']:.4g} h"
    text = (f"{name} S_F {g['S_F']:.2f} ({g['S_F_without_Y_M']:.2f} without Y_M) S_H "
            f"{g['S_H']:.2f} life {life} (tooth {g['weakest_tooth']})")
    return text if g["ok"] else text + f", a {g['face_needed_mm']:.1f} mm face would pass"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="?", default=str(ROOT / "export/examples/seed.toml"))
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    from export.config import build_config
    from export.pipeline.machine import analyse_machine, gear_materials, receiving_target
    from export.pipeline.mechanisms import load_mechanisms
    from geargen.config import load_toml
    from linkage.gear_rating import planter_gear_ratings
    from linkage.planter_loads import planter_loads
    from linkage.soil_params import PRESET_CONE_INDEX, soil_preset

    data = load_toml(args.config)
    mech = load_mechanisms(data)
    settings = build_config(data)
    planter = mech.planter
    out = {"old_model": OLD, "soils": []}
    for name in PRESET_CONE_INDEX:
        soil = soil_preset(name)
        res = analyse_machine(dataclasses.replace(settings, soil=soil), mech)
        lp = res["planter"]
        sf = lp.soil
        row = {"soil": name, "cone_index_MPa": soil.cone_index, "cohesion_kPa": soil.cohesion,
               "axial_peak_N": float(np.linalg.norm(sf.axial, axis=1).max()),
               "lateral_peak_N": float(np.linalg.norm(sf.lateral, axis=1).max()),
               "soil_force_peak_N": float(np.linalg.norm(sf.force, axis=1).max()),
               "carrier_torque_peak_Nm": float(np.abs(lp.torque).max()),
               "tooth_force_N": [float(min(m.F_n.max() for m in lp.meshes)),
                                 float(max(m.F_n.max() for m in lp.meshes))],
               "senses": {}, "gears": {}}
        # the same design turning the other way (the loads for both senses)
        args_ = dict(inertia=res["inertia"], carrier_rpm=res["chain"].carrier_rpm,
                     samples=settings.machine.samples, beak_width=res["beak_width"],
                     seedling_mass=settings.machine.seedling_mass, soil=soil,
                     duckbill=planter.duckbill, receive_target=receiving_target(planter),
                     spring=None if res["duckbill_spring"] is None else
                     (res["duckbill_spring"].spring, res["duckbill_spring"].spec))
        for sense in ("ccw", "cw"):
            ls = planter_loads(planter.cfg.design, with_sense(planter.cfg.case, sense), **args_)
            row["senses"][sense] = {
                "soil_force_peak_N": float(np.linalg.norm(ls.soil_force, axis=1).max()),
                "carrier_torque_peak_Nm": float(np.abs(ls.torque).max()),
                "tooth_force_max_N": float(max(m.F_n.max() for m in ls.meshes))}
        lib = mech.parts.library
        mats = gear_materials(planter, lib)
        for steel in STEELS + tuple(sorted({m.name for m in mats.values()})):
            rated = planter_gear_ratings(
                lp, pair=planter.pair, materials={r: lib[steel] for r in mats},
                face=planter.dims.face, pressure_angle=float(np.radians(20.0)),
                application_factor=settings.machine.application_factor,
                target_safety=settings.machine.target_safety,
                design_hours=settings.machine.design_hours)
            row["gears"][steel] = {
                g.name: {"S_F": g.safety_bending, "S_F_without_Y_M": g.safety_bending_no_YM,
                         "S_H": g.safety_contact, "life_h": g.life_hours,
                         "weakest_tooth": g.weakest_tooth, "face_needed_mm": g.face_needed,
                         "ok": g.ok} for g in rated}
        out["soils"].append(row)
    if args.json:
        print(json.dumps(out, indent=2, default=lambda v: None))
        return 0
    print(f"old single-k model: peak soil force {OLD['soil_force_peak_N']} N, carrier torque "
          f"{OLD['carrier_torque_peak_Nm']} N m, tooth forces {OLD['tooth_force_N'][0]:g}-"
          f"{OLD['tooth_force_N'][1]:g} N")
    for r in out["soils"]:
        print(f"\n{r['soil']} (cone index {r['cone_index_MPa']:.3g} MPa, c {r['cohesion_kPa']:.2f} kPa): "
              f"soil force peak {r['soil_force_peak_N']:.1f} N (axial {r['axial_peak_N']:.1f}, lateral "
              f"{r['lateral_peak_N']:.1f}), carrier torque peak {r['carrier_torque_peak_Nm']:.2f} N m, "
              f"tooth forces {r['tooth_force_N'][0]:.0f}-{r['tooth_force_N'][1]:.0f} N")
        for sense, v in r["senses"].items():
            print(f"  carrier {sense:3s}: soil force peak {v['soil_force_peak_N']:.1f} N, "
                  f"carrier torque peak {v['carrier_torque_peak_Nm']:.2f} N m, largest tooth force "
                  f"{v['tooth_force_max_N']:.0f} N")
        for steel, gears in r["gears"].items():
            print(f"  {steel}: " + "; ".join(_gear_text(n, g) for n, g in gears.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
