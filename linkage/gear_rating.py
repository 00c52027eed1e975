"""Strength of the planter's gears over a carrier turn (replacement-cylinder method).

Collects, for each distinct gear (the sun, the planets, the idlers; the two
planets and the two idlers are the same parts with the same loads half a turn
apart), every contact of the cycle from the mesh loads of
:func:`linkage.loads.planter_loads`: the pitch-curve radius of curvature of the
gear and its mate at the contact, the normal tooth force and the tooth at the
contact, and rates them with :func:`geargen.strength.rate_gear`.
"""
from __future__ import annotations


import numpy as np

from geargen.strength import Contacts, rate_gear


def _side(curve, param, phase, pitch, teeth):
    """(radius of curvature mm, arc length mm, tooth index) on one pitch curve at law parameters."""
    rho = 1.0 / curve.polar(param).curvature
    s = np.mod(curve.arclength(param), curve.perimeter)
    tooth = np.mod(np.floor((s - phase) / pitch).astype(int), teeth)
    return rho, s, tooth


def planter_gear_ratings(loads, pair, materials: dict, *, face: float, pressure_angle: float,
                         application_factor: float = 1.0, target_safety: float = 1.0) -> tuple:
    """GearRating of "sun", "planet" and "idler" (materials: role -> Material).

    Parameters
    ----------
    loads : linkage.loads.PlanterLoads
    pair : geargen.gears.GearPair (sun = planet shape, idler)
    """
    z, pitch = pair.teeth, pair.cutter.pitch
    m = pair.cutter.module
    per = {"sun": [], "planet": [], "idler": []}
    for mesh in loads.meshes:
        p = mesh.param_sun
        rho_s, s_s, t_s = _side(pair.sun.curve, p, pair.sun.phase, pitch, z)
        rho_i, s_i, t_i = _side(pair.idler.curve, mesh.param_idler, pair.idler.phase, pitch, z)
        sun_role = "sun" if mesh.mate == "sun" else "planet"
        per[sun_role].append((rho_s, rho_i, mesh.F_n, t_s, s_s, "idler"))
        per["idler"].append((rho_i, rho_s, mesh.F_n, t_i, s_i, sun_role))
    out = []
    for role in ("sun", "planet", "idler"):
        rows = per[role]
        mate = [materials[r[5]] for r in rows]
        n = [r[0].size for r in rows]
        c = Contacts(rho=np.concatenate([r[0] for r in rows]),
                     rho_mate=np.concatenate([r[1] for r in rows]),
                     F_n=np.concatenate([r[2] for r in rows]),
                     tooth=np.concatenate([r[3] for r in rows]),
                     position=np.concatenate([r[4] for r in rows]),
                     E_mate=np.concatenate([np.full(k, mt.E) for k, mt in zip(n, mate)]),
                     nu_mate=np.concatenate([np.full(k, mt.nu) for k, mt in zip(n, mate)]))
        out.append(rate_gear(role, c, teeth=z, module=m, face=face, pressure_angle=pressure_angle,
                             material=materials[role], target_safety=target_safety,
                             application_factor=application_factor))
    return tuple(out)
