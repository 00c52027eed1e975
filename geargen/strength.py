"""Tooth strength of non-circular gears by the replacement-cylinder method.

At a contact, a non-circular gear is rated as the spur gear whose pitch
circle is the osculating circle of its pitch curve there (radius R = 1/kappa,
the local radius of curvature), carrying the local mesh load -- the method of
KISSsoft's non-circular module and of the literature on non-circular gears.

Formulas (named, so the numbers can be checked by hand):

- Root bending: **Lewis**, sigma_F = K_A F_t / (b m Y(z_eq)), F_t = F_n cos(alpha)
  the tangential load at the equivalent pitch circle, Y the Lewis form factor
  of 20 deg full-depth teeth (Shigley's Mechanical Engineering Design, Table
  14-2, interpolated in 1/z; rack 0.485) at the equivalent tooth number
  z_eq = 2 R / m.  Lewis has no root-notch factor; the safety factor is taken
  against sigma_Flim of ISO 6336-5 (the endurance limit of the reference test
  gear with its notch divided out by Y_ST = 2), which is conservative while the
  tooth's notch factor Y_Sa stays below 2 (it is about 1.5-2.1 for these teeth).
- Flank contact: **Hertz** for two cylinders of the flank radii at the pitch
  point, rho_k = R_k sin(alpha):
  sigma_H = sqrt(K_A F_n (1/rho_1 + 1/rho_2) / (pi b ((1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2))),
  which for a circular pair is ISO 6336-2's nominal sigma_H0 = Z_H Z_E sqrt(F_t (u + 1)/(d_1 b u))
  with Z_H = sqrt(2 / (cos^2 alpha tan alpha)) (spur, no profile shift), against sigma_Hlim.
- One tooth pair carries the whole load (contact ratio not used: conservative).

Units: N, mm, MPa.  Pure math.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from geargen.materials import Material

#: Lewis form factor Y, 20 deg full depth (Shigley Table 14-2): teeth -> Y.
LEWIS_TABLE = ((12, 0.245), (13, 0.261), (14, 0.277), (15, 0.290), (16, 0.296), (17, 0.303),
               (18, 0.309), (19, 0.314), (20, 0.322), (21, 0.328), (22, 0.331), (24, 0.337),
               (26, 0.346), (28, 0.353), (30, 0.359), (34, 0.371), (38, 0.384), (43, 0.397),
               (50, 0.409), (60, 0.422), (75, 0.435), (100, 0.447), (150, 0.460), (300, 0.472),
               (400, 0.480))
LEWIS_RACK = 0.485


def lewis_form_factor(z: ArrayLike) -> np.ndarray:
    """Y(z) for 20 deg full-depth teeth; interpolated in 1/z (the rack is 1/z = 0).

    Below 12 teeth (outside the table) the value at 12 is returned; callers flag it.
    """
    z = np.asarray(z, float)
    zs = np.array([t for t, _ in LEWIS_TABLE], float)
    ys = np.array([y for _, y in LEWIS_TABLE])
    x = np.concatenate([[0.0], 1.0 / zs[::-1]])
    y = np.concatenate([[LEWIS_RACK], ys[::-1]])
    inv = np.where(z > 0, 1.0 / np.maximum(z, 1e-12), np.inf)
    return np.interp(np.minimum(inv, 1.0 / 12), x, y)


def lewis_root_stress(F_t: ArrayLike, face: float, module: float, z_eq: ArrayLike,
                      application_factor: float = 1.0) -> np.ndarray:
    """sigma_F = K_A F_t / (b m Y(z_eq)) (MPa; N, mm)."""
    return application_factor * np.asarray(F_t, float) / (face * module * lewis_form_factor(z_eq))


def hertz_contact_stress(F_n: ArrayLike, face: float, rho1: ArrayLike, rho2: ArrayLike, E1: float,
                         nu1: float, E2: float | np.ndarray, nu2: float | np.ndarray,
                         application_factor: float = 1.0) -> np.ndarray:
    """Hertz line contact of two cylinders of radii rho1, rho2 (mm; negative = concave)."""
    compliance = (1 - nu1 ** 2) / E1 + (1 - nu2 ** 2) / E2
    curv = 1.0 / np.asarray(rho1, float) + 1.0 / np.asarray(rho2, float)
    return np.sqrt(np.maximum(application_factor * np.asarray(F_n, float) * curv, 0.0)
                   / (math.pi * face * compliance))


def iso_contact_stress_circular(F_t: float, face: float, d1: float, u: float, pressure_angle: float,
                                E1: float, nu1: float, E2: float, nu2: float) -> float:
    """ISO 6336-2 nominal contact stress sigma_H0 of a spur pair (no profile shift)."""
    ZH = math.sqrt(2.0 / (math.cos(pressure_angle) ** 2 * math.tan(pressure_angle)))
    ZE = math.sqrt(1.0 / (math.pi * ((1 - nu1 ** 2) / E1 + (1 - nu2 ** 2) / E2)))
    return ZH * ZE * math.sqrt(F_t / (d1 * face) * (u + 1) / u)


@dataclass(frozen=True)
class Contacts:
    """The contacts a gear sees over a cycle (arrays (K,), one row per contact sample).

    rho : radius of curvature of this gear's pitch curve at the contact (mm, > 0 convex).
    rho_mate : the mating gear's, at the same contact.
    F_n : normal tooth force (N).
    tooth : index of this gear's tooth nearest the contact.
    position : where on this gear's pitch curve (arc length, mm) -- for plots.
    E_mate, nu_mate : the mate's elastic constants (MPa, -).
    """

    rho: np.ndarray
    rho_mate: np.ndarray
    F_n: np.ndarray
    tooth: np.ndarray
    position: np.ndarray
    E_mate: np.ndarray
    nu_mate: np.ndarray


@dataclass(frozen=True)
class GearRating:
    """Strength of one gear over the cycle, by the replacement-cylinder method."""

    name: str
    material: str
    teeth: int
    module: float
    face: float
    root_stress: np.ndarray         # (K,) MPa per contact sample
    contact_stress: np.ndarray      # (K,) MPa
    position: np.ndarray            # (K,) arc length of the contact (mm)
    z_eq: np.ndarray                # (K,) equivalent tooth number
    tooth_root_max: np.ndarray      # (teeth,) MPa, 0 where no load was seen
    tooth_contact_max: np.ndarray   # (teeth,) MPa
    sigma_Flim: float
    sigma_Hlim: float
    target_safety: float
    below_table: bool               # some z_eq < 12 (outside the Lewis table)

    @property
    def root_stress_max(self) -> float:
        return float(self.root_stress.max())

    @property
    def contact_stress_max(self) -> float:
        return float(self.contact_stress.max())

    @property
    def safety_bending(self) -> float:
        return self.sigma_Flim / self.root_stress_max if self.root_stress_max > 0 else math.inf

    @property
    def safety_contact(self) -> float:
        return self.sigma_Hlim / self.contact_stress_max if self.contact_stress_max > 0 else math.inf

    @property
    def weakest_tooth(self) -> int:
        """The tooth with the smallest of its two safety factors."""
        with np.errstate(divide="ignore"):
            s = np.minimum(self.sigma_Flim / self.tooth_root_max, self.sigma_Hlim / self.tooth_contact_max)
        return int(np.argmin(s))

    @property
    def face_needed(self) -> float:
        """Face width (mm) for the target safety in both bending (~1/b) and contact (~1/sqrt b)."""
        return self.face * max(self.target_safety / self.safety_bending,
                               (self.target_safety / self.safety_contact) ** 2)

    @property
    def ok(self) -> bool:
        """Both safety factors reach the target, on a Lewis factor inside its table."""
        return min(self.safety_bending, self.safety_contact) >= self.target_safety \
            and not self.below_table


def rate_gear(name: str, contacts: Contacts, *, teeth: int, module: float, face: float,
              pressure_angle: float, material: Material, target_safety: float = 1.0,
              application_factor: float = 1.0) -> GearRating:
    """Root and contact stress at every contact of one gear (material: geargen.materials.Material)."""
    if material.sigma_Flim is None or material.sigma_Hlim is None:
        raise ValueError(f"{material.name}: not rated for gears (no sigma_Flim, sigma_Hlim)")
    c = contacts
    z_eq = 2.0 * c.rho / module
    F_t = c.F_n * math.cos(pressure_angle)
    root = lewis_root_stress(F_t, face, module, z_eq, application_factor)
    sa = math.sin(pressure_angle)
    contact = hertz_contact_stress(c.F_n, face, c.rho * sa, c.rho_mate * sa, material.E, material.nu,
                                   c.E_mate, c.nu_mate, application_factor)
    root_t = np.zeros(teeth)
    cont_t = np.zeros(teeth)
    np.maximum.at(root_t, c.tooth, root)
    np.maximum.at(cont_t, c.tooth, contact)
    return GearRating(name=name, material=material.name, teeth=teeth, module=module, face=face,
                      root_stress=root, contact_stress=contact, position=c.position, z_eq=z_eq,
                      tooth_root_max=root_t, tooth_contact_max=cont_t,
                      sigma_Flim=material.sigma_Flim, sigma_Hlim=material.sigma_Hlim,
                      target_safety=target_safety, below_table=bool(np.any(z_eq < 12)))
