"""The duckbill's spring and forces in the ``machine`` stage (SPEC §1b): the spring designed at
the machine's speed against the inertia of every moving piece (masses from the solids) and
the soil on the jaws; its summary section, verdict rows and contact-force plot."""
from __future__ import annotations

import math
import numpy as np

from export.formats.json import json_number
from export.parts.duckbill import LAYER_GAP
from export.parts.planter import PlanterModel
from linkage.duckbill_spring import analyse_duckbill_spring

PLOT = "machine/duckbill_contact.png"


def duckbill_spring_analysis(planter: PlanterModel, inertia: dict, carrier_rpm: float, library: dict,
                             width_mm: float, samples: int, soil=None):
    """:class:`linkage.duckbill_spring.DuckbillSpringResult` of the planter's duckbill (None
    without one); the soil on the jaws from ``soil`` (linkage.soil.SoilParams, ``[soil]``)."""
    duck = planter.duckbill
    if duck is None:
        return None
    spec = duck.spec.spring
    mats = {r: library[planter.settings.material(r)] for r in ("cam", "roller", "hinge_pin")}
    # the roller runs on the cam over its own width (its prism: cam thickness less the gap)
    contact = duck.spec.cam_thickness - LAYER_GAP
    return analyse_duckbill_spring(duck, planter.cfg.design, planter.cfg.case, inertia,
                                   carrier_rpm=carrier_rpm, spec=spec,
                                   width_mm=width_mm, materials=mats, contact_length=contact,
                                   samples=samples, soil=soil)


def spring_summary(r) -> dict:
    """The ``duckbill_spring`` section of summary.json."""
    sp, sc, s, f = r.spring, r.spring_checks, r.spec, r.forces
    k = int(np.argmin(r.contact_fast))
    return {
        "spring": {"kind": "helical torsion spring over the follower pivot pin, music wire "
                           "EN 10270-1 SH / ASTM A228",
                   "wire_diameter_mm": sp.wire, "mean_diameter_mm": json_number(sp.mean_diameter, 4),
                   "spring_index": json_number(sp.index, 4),
                   "body_turns": json_number(sp.body_turns, 4),
                   "active_turns": json_number(sp.active_turns, 4),
                   "body_length_mm": json_number(sp.body_length, 4),
                   "leg_length_mm": sp.leg_length,
                   "rate_Nmm_per_deg": json_number(sp.rate * math.pi / 180.0, 5),
                   "preload_angle_deg": s.preload_angle,
                   "preload_torque_Nmm": json_number(float(sp.torque(0.0)), 5),
                   "max_torque_Nmm": json_number(float(sp.torque(sp.stroke)), 5),
                   "stroke_deg": json_number(math.degrees(sp.stroke), 5),
                   **{k2: json_number(v, 5) if isinstance(v, float) else v for k2, v in sc.items()}},
        "contact_force_min_N": json_number(float(r.contact.min()), 5),
        "contact_force_max_N": json_number(float(r.contact.max()), 5),
        "contact_force_min_fast_N": json_number(float(r.contact_fast.min()), 5),
        "contact_force_min_fast_at_carrier_deg": json_number(math.degrees(f.Phi[k]), 4),
        "speed_factor": s.speed_factor, "min_contact_force_N": s.min_contact_force,
        "jump_speed_factor": json_number(r.jump_factor, 5),
        "carrier_rpm": json_number(r.carrier_rpm, 6),
        "hertz_max_MPa": json_number(float(r.hertz.max()), 5),
        "hertz_limit_MPa": r.hertz_limit, "cam_material": r.cam_material,
        "pin_force_max_N": {k2: json_number(float(v.max()), 5) for k2, v in r.pin_forces.items()},
        "pin_shear_max_MPa": {k2: json_number(v, 5) for k2, v in r.pin_shear.items()},
        "pin_shear_limit_MPa": json_number(r.pin_shear_limit, 5),
        "soil_on_jaws": {"soil": f.soil.name, "unit_weight_kN_m3": json_number(f.soil.unit_weight),
                         "friction_angle_deg": json_number(f.soil.friction_angle),
                         "cohesion_kPa": json_number(f.soil.cohesion),
                         "creep_speed_mm_s": json_number(f.soil.creep_speed),
                         "moment_max_Nm": json_number(float(f.q_soil.max()), 5)},
        "checks": [{"check": c, "passed": bool(v)} for c, v in r.checks.items()],
        "ok": bool(r.ok),
    }
