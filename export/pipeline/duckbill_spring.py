"""The duckbill's spring and forces in the ``machine`` stage (SPEC §1b): the spring designed at
the machine's speed against the inertia of every moving piece (masses from the solids) and
the soil on the jaws; its summary section, verdict rows and contact-force plot."""
from __future__ import annotations

import math
import numpy as np

from export.formats.json import json_number
from export.parts.drive import pin_arms
from export.parts.duckbill import LAYER_GAP
from export.parts.mass import body_inertia
from export.parts.planter import PlanterModel
from linkage.duckbill_spring import analyse_duckbill_spring

PLOT = "machine/duckbill_contact.png"


def duckbill_spring_analysis(planter: PlanterModel, inertia: dict, carrier_rpm: float, library: dict,
                             width_mm: float, samples: int, soil=None):
    """:class:`linkage.duckbill_spring.DuckbillSpringResult` of the planter's duckbill (None
    without one; ``inertia``: part name -> BodyInertia of its moving parts); the soil on the
    jaws from ``soil`` (linkage.soil_params.SoilParams, ``[soil]``)."""
    duck = planter.duckbill
    if duck is None:
        return None
    spec = duck.spec.spring
    mats = {r: library[planter.settings.material(r)] for r in ("cam", "roller", "hinge_pin")}
    # the roller runs on the cam over its own width (its prism: cam thickness less the gap)
    contact = duck.spec.cam_thickness - LAYER_GAP
    return analyse_duckbill_spring(duck, planter.cfg.design, planter.cfg.case,
                                   body_inertia(planter, inertia),
                                   carrier_rpm=carrier_rpm, spec=spec,
                                   width_mm=width_mm, materials=mats, contact_length=contact,
                                   samples=samples, soil=soil,
                                   drive_pin_arms=pin_arms(planter.dims.z, duck.jaws.thickness))


def machine_inputs(settings, planter, picker, library):
    """What the machine stage's loads and the spring's design start from: (speed chain,
    moving parts' inertia, beak width in the soil, soil) for ``planter`` (a PlanterModel)
    and ``picker`` (its PickerModel, None without) under ``settings.machine``."""
    from export.parts.mass import moving_inertia
    from linkage.machine import speed_chain
    from linkage.soil_params import soil_preset
    mc = settings.machine
    chain = speed_chain(mc.forward_speed, planter.cfg.case.S0,
                        claws=picker.design.claws if picker else None,
                        crank_rpm=picker.design.speed_rpm if picker else None,
                        rows=mc.rows, speed_margin=mc.speed_margin)
    inertia = moving_inertia(planter, library)
    width = mc.beak_width if mc.beak_width is not None else planter.dims.beak_depth
    soil = settings.soil if settings.soil is not None else soil_preset("tilled sandy loam")
    return chain, inertia, width, soil


def machine_spring(settings, planter, picker=None):
    """The return spring of ``planter`` (a PlanterModel) at the machine's speed and soil, as
    the machine stage designs it (:func:`duckbill_spring_analysis`): None without a duckbill
    or a ``[machine]`` table.  ``settings``: the validated config (export.config.BuildConfig);
    ``picker``: its PickerModel (the speed chain's crank), None without."""
    if settings.machine is None or planter.duckbill is None:
        return None
    lib = settings.parts.library
    chain, inertia, width, soil = machine_inputs(settings, planter, picker, lib)
    return duckbill_spring_analysis(planter, inertia, chain.carrier_rpm, lib, width,
                                    settings.machine.samples, soil)


def with_return_spring(settings, planter, picker=None):
    """``planter`` (a PlanterModel) with its return spring as a part (:func:`machine_spring`;
    unchanged without one): the planter again, its train and duckbill kept (0.1 s), with
    room for the spring between the lever and the arm.  The room moves the arms and jaws
    along z, which changes their solids' mass properties in the last bits (1e-9 kg), and the
    spring is the smallest that holds the roller (seed: 5.000 N at 1.5 x speed, no margin
    over the allowed 5 N), so it is designed again on the laid-out model until its room
    stays the same (once, for the seed): the spring in the model is the one the machine
    stage judges on the same solids."""
    from export.parts.duckbill import spring_room
    from export.parts.planter import build_planter
    spring = machine_spring(settings, planter, picker)
    for _ in range(4):
        if spring is None:
            return planter
        laid = build_planter(settings.planter, settings.parts.planter, settings.gear_settings,
                             planter.train, planter.duckbill, spring)
        again = machine_spring(settings, laid, picker)
        if spring_room(again.spring) == spring_room(spring.spring):
            return build_planter(settings.planter, settings.parts.planter,
                                 settings.gear_settings, planter.train, planter.duckbill, again)
        spring = again
    raise RuntimeError(f"the return spring's room does not settle: {spring_room(spring.spring)} mm")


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
        "pin_bending_max_MPa": {k2: json_number(v, 5) for k2, v in r.pin_bending.items()},
        "pin_bending_arm_mm": {k2: json_number(v, 5) for k2, v in r.drive_pin_arms.items()},
        "soil_on_jaws": {"soil": f.soil.name, "unit_weight_kN_m3": json_number(f.soil.unit_weight),
                         "friction_angle_deg": json_number(f.soil.friction_angle),
                         "cohesion_kPa": json_number(f.soil.cohesion),
                         "creep_speed_mm_s": json_number(f.soil.creep_speed),
                         "moment_max_Nm": json_number(float(f.q_soil.max()), 5)},
        "checks": [{"check": v.text, "passed": v.passed} for v in r.checks],
        "ok": bool(r.ok),
    }
