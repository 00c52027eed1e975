"""Strength of the planter's gears over a carrier turn (replacement-cylinder method).

Collects, for each distinct gear (the sun, the planets, the idlers; the two
planets and the two idlers are the same parts with the same loads half a turn
apart), every contact of the cycle from the mesh loads of
:func:`linkage.planter_loads.planter_loads`: the pitch-curve radius of curvature of the
gear and its mate at the contact, the normal tooth force and the tooth at the
contact, and rates them with :func:`geargen.strength.rate_gear`.

Per tooth (:mod:`geargen.rating`): each tooth meshes once per carrier turn in each mesh
of its gear (the sun with both idlers, the idler with the sun on one flank and the planet
on the other, the planet with its idler); an engagement's stress is the largest the tooth
carries while the pitch point crosses it, split by the flank it loads (the sign of the
force's moment about the gear's centre).  From that spectrum: Y_M (the idler's teeth bend
both ways), the safety factors per tooth, the life by Miner's rule and the carrier angles
where a mesh's torque changes sign (the teeth cross the backlash).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from geargen.planar import cross2
from geargen.rating import ToothLife, ToothSpectrum, reversal_ranges, tooth_life
from geargen.strength import Contacts, GearRating, rate_gear

if TYPE_CHECKING:
    from geargen.gears import GearPair
    from geargen.materials import Material
    from linkage.planter_loads import PlanterLoads


def _side(curve, param, phase, pitch, teeth):
    """(radius of curvature mm, arc length mm, tooth index) on one pitch curve at law parameters."""
    rho = 1.0 / curve.polar(param).curvature
    s = np.mod(curve.arclength(param), curve.perimeter)
    tooth = np.mod(np.floor((s - phase) / pitch).astype(int), teeth)
    return rho, s, tooth


@dataclass(frozen=True)
class GearAssessment:
    """One gear's rating at the peak, per tooth over the cycle, and its life."""

    rating: GearRating
    life: ToothLife
    spectrum: ToothSpectrum
    reversals: tuple            # ((mesh name, from deg, to deg), ...) carrier turn
    design_hours: float

    @property
    def name(self) -> str:
        return self.rating.name

    @property
    def alternating_bending(self) -> bool:
        """Some tooth is loaded on both flanks over the cycle."""
        return bool(np.any(self.spectrum.stress_ratio < 0))

    @property
    def safety_bending(self) -> float:
        """min over the teeth of sigma_Flim Y_M / sigma_F."""
        return float(self.life.safety_bending.min())

    @property
    def safety_bending_no_YM(self) -> float:
        return float(self.life.safety_bending_no_YM.min())

    @property
    def safety_contact(self) -> float:
        return float(self.life.safety_contact.min())

    @property
    def weakest_tooth(self) -> int:
        return self.life.weakest_tooth

    @property
    def life_hours(self) -> float:
        return self.life.life_hours

    @property
    def face_needed(self) -> float:
        """Face width for the target safety (bending ~1/b, contact ~1/sqrt b) with Y_M."""
        t = self.rating.target_safety
        return self.rating.face * max(t / self.safety_bending, (t / self.safety_contact) ** 2)

    @property
    def ok(self) -> bool:
        """Both safety factors (Y_M included) reach the target, the life the design hours,
        on a Lewis factor inside its table."""
        return (min(self.safety_bending, self.safety_contact) >= self.rating.target_safety
                and self.life_hours >= self.design_hours and not self.rating.below_table)

    def figure(self) -> str:
        """The limiting figure, for a verdict."""
        t = self.weakest_tooth
        return (f"tooth {t}: S_F {self.life.safety_bending[t]:.2f} (Y_M {self.life.Y_M[t]:.2f}), "
                f"S_H {self.life.safety_contact[t]:.2f}, life {_hours(self.life.life_hours_per_tooth[t])}")


def _hours(h: float) -> str:
    return "infinite (below the endurance limits)" if not math.isfinite(h) else f"{h:.4g} h"


def planter_gear_ratings(loads: PlanterLoads, pair: GearPair, materials: dict[str, Material], *,
                         face: float, pressure_angle: float,
                         application_factor: float = 1.0, target_safety: float = 1.0,
                         design_hours: float = 2000.0) -> tuple:
    """GearAssessment of "sun", "planet" and "idler" (materials: role -> Material).

    Parameters
    ----------
    loads : linkage.planter_loads.PlanterLoads
    pair : geargen.gears.GearPair (sun = planet shape, idler)
    """
    z, pitch = pair.teeth, pair.cutter.pitch
    m = pair.cutter.module
    mo = loads.motions
    centre = {"sun": mo["housing"].origin}
    for k in (1, 2):
        centre[f"idler{k}"] = mo[f"idler{k}"].origin
        centre[f"planet{k}"] = mo[f"planet{k}"].origin
    # role -> (own and mate's radius of curvature, normal force, ..., mesh name) per mesh
    per: dict[str, list[tuple]] = {"sun": [], "planet": [], "idler": []}
    deg = np.degrees(loads.Phi)
    reversals: dict[str, list[tuple]] = {"sun": [], "planet": [], "idler": []}
    for mesh in loads.meshes:
        p = mesh.param_sun
        rho_s, s_s, t_s = _side(pair.sun.curve, p, pair.sun.phase, pitch, z)
        rho_i, s_i, t_i = _side(pair.idler.curve, mesh.param_idler, pair.idler.phase, pitch, z)
        sun_role = "sun" if mesh.mate == "sun" else "planet"
        # flank: the sign of the moment of the force on each gear about its own centre
        sgn_driven = np.where(mesh.torque >= 0, 1.0, -1.0)        # no load: either, F_n = 0
        sgn_mate = np.where(cross2(mesh.point - centre[mesh.mate], -mesh.force) >= 0, 1.0, -1.0)
        sun_gear = mesh.mate if sun_role == "sun" else mesh.driven
        f_sun = sgn_mate if sun_gear == mesh.mate else sgn_driven
        f_idl = sgn_driven if sun_gear == mesh.mate else sgn_mate
        per[sun_role].append((rho_s, rho_i, mesh.F_n, t_s, s_s, "idler", f_sun, mesh.name))
        per["idler"].append((rho_i, rho_s, mesh.F_n, t_i, s_i, sun_role, f_idl, mesh.name))
        rev = reversal_ranges(deg, mesh.torque)
        for role in (sun_role, "idler"):
            reversals[role].extend((mesh.name, a, b) for a, b in rev)
    cycles_per_hour = loads.carrier_speed / (2 * math.pi) * 3600.0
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
        mat = materials[role]
        rating = rate_gear(role, c, teeth=z, module=m, face=face, pressure_angle=pressure_angle,
                           material=mat, target_safety=target_safety,
                           application_factor=application_factor)
        # the two planets (idlers) are one part: rate one of them, its mesh(es) of branch 1
        branch = [i for i, r in enumerate(rows) if role == "sun" or r[7].endswith("1")]
        spectrum = _spectrum(rating, rows, n, branch, z)
        life = tooth_life(spectrum, sigma_Flim=rating.sigma_Flim, sigma_Hlim=rating.sigma_Hlim,
                          life_class=mat.life_class or "through-hardened",
                          cycles_per_hour=cycles_per_hour)
        rev = tuple(r for r in reversals[role] if role == "sun" or r[0].endswith("1"))
        out.append(GearAssessment(rating=rating, life=life, spectrum=spectrum, reversals=rev,
                                  design_hours=design_hours))
    return tuple(out)


def _spectrum(rating: GearRating, rows, sizes, branch, teeth: int) -> ToothSpectrum:
    """Per tooth, per mesh and flank: the largest root and contact stress of the engagement."""
    bounds = np.concatenate([[0], np.cumsum(sizes)])
    roots, conts, flanks, loads = [], [], [], []
    for i in branch:
        sl = slice(bounds[i], bounds[i + 1])
        tooth, flank, F_n = rows[i][3], rows[i][6], rows[i][2]
        for f in (1.0, -1.0):
            on = flank == f
            r, h, q = np.zeros(teeth), np.zeros(teeth), np.zeros(teeth)
            np.maximum.at(r, tooth[on], rating.root_stress[sl][on])
            np.maximum.at(h, tooth[on], rating.contact_stress[sl][on])
            np.maximum.at(q, tooth[on], F_n[on])
            roots.append(r)
            conts.append(h)
            loads.append(q)
            flanks.append(np.full(teeth, f))
    return ToothSpectrum(root=np.array(roots), contact=np.array(conts), flank=np.array(flanks),
                         load=np.array(loads))
