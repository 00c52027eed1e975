"""Non-circular gear pairs: sizing, generation and verification through a turn.

Body frames (the shapes that are cut):

- the **sun** (and the planet, the same part) is the CCW polar plot of its
  pitch curve: the contact at law parameter ``chi`` is at body angle ``phi(chi)``;
- the **idler** is the *mirror image* of its CCW polar plot (external gears
  counter-rotate): the contact at ``chi`` is at body angle ``-chi``.

Pair pose used for verification (the planter's carrier frame): sun centre at
the origin turned by ``-phi(chi)``, idler centre at ``(a, 0)`` turned by
``pi + chi``; the contact is then at ``(r_s(chi), 0)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from geargen import tolerances as tol
from geargen.mesh import MeshVerification, Pose, verify_mesh
from geargen.pitch import PitchCurve, convexity, idler_pitch_curve, sun_pitch_curve, turn_samples, \
    min_radius_of_curvature
from geargen.gear_config import SIZE_MODES
from geargen.teeth import GearProfile, generate_gear
from geargen.rack import RackCutter
from geargen.transmission import TransmissionLaw

#: ISO 54 modules, series I (preferred) and II (mm).
STANDARD_MODULES_I = (0.1, 0.12, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0,
                      2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 16.0, 20.0, 25.0, 32.0, 40.0, 50.0)
STANDARD_MODULES_II = (0.11, 0.14, 0.18, 0.22, 0.28, 0.35, 0.45, 0.55, 0.7, 0.9, 1.125, 1.375,
                       1.75, 2.25, 2.75, 3.5, 4.5, 5.5, 7.0, 9.0, 11.0, 14.0, 18.0, 22.0, 28.0,
                       36.0, 45.0)


def nearest_standard_module(m: float) -> float:
    """Nearest ISO 54 module (series I preferred on ties)."""
    cands = np.array(STANDARD_MODULES_I + STANDARD_MODULES_II)
    return float(cands[np.argmin(np.abs(np.log(cands / m)))])


@dataclass(frozen=True)
class Sizing:
    """How ``perimeter = pi m z`` was met.

    Attributes
    ----------
    mode : {"keep-module", "keep-center"}
    center_distance, module : float
        Final values (mm).
    teeth : int
    perimeter : float
        Pitch perimeter of both gears (mm), ``= pi m z``.
    requested_center_distance, requested_module : float
    nearest_standard_module : float
    """

    mode: str
    center_distance: float
    module: float
    teeth: int
    perimeter: float
    requested_center_distance: float
    requested_module: float
    nearest_standard_module: float

    @property
    def change(self) -> str:
        if self.mode == "keep-module":
            d = self.center_distance - self.requested_center_distance
            return (f"module {self.module:g} mm kept; centre distance {self.requested_center_distance:.6g}"
                    f" -> {self.center_distance:.6f} mm ({d:+.6f} mm, "
                    f"{100 * d / self.requested_center_distance:+.4f} %)")
        d = self.module - self.requested_module
        return (f"centre distance {self.center_distance:.6g} mm kept; module {self.requested_module:g}"
                f" -> {self.module:.6f} mm ({d:+.6f} mm, {100 * d / self.requested_module:+.4f} %);"
                f" nearest standard module {self.nearest_standard_module:g} mm")


def size_pair(law: TransmissionLaw, center_distance: float, module: float,
              teeth: int | None = None, mode: str = "keep-module") -> Sizing:
    """Choose ``z`` and scale ``a`` or ``m`` so that ``perimeter = pi m z``.

    Parameters
    ----------
    law : TransmissionLaw
    center_distance : float
        Requested centre distance a (mm).
    module : float
        Requested module m (mm).
    teeth : int, optional
        Tooth count; default the integer nearest ``perimeter(a) / (pi m)``.
    mode : {"keep-module", "keep-center"}
    """
    if mode not in SIZE_MODES:
        raise ValueError(f"mode must be one of {SIZE_MODES}")
    unit = PitchCurve(law, 1.0, "sun").perimeter        # perimeter per mm of centre distance
    L = unit * center_distance
    z = int(teeth) if teeth is not None else max(int(round(L / (math.pi * module))), 1)
    if mode == "keep-module":
        a, m = math.pi * module * z / unit, module
    else:
        a, m = center_distance, L / (math.pi * z)
    return Sizing(mode=mode, center_distance=a, module=m, teeth=z, perimeter=unit * a,
                  requested_center_distance=center_distance, requested_module=module,
                  nearest_standard_module=nearest_standard_module(m))


@dataclass(frozen=True)
class PitchReport:
    """Pitch-curve facts of a pair at its final centre distance."""

    perimeter: float
    closure_error: float
    convexity_sun: float
    convexity_idler: float
    rho_min_sun: float
    rho_min_idler: float
    r_range_sun: tuple
    r_range_idler: tuple


def pitch_report(law: TransmissionLaw, a: float, samples: int = 4096) -> PitchReport:
    chi = turn_samples(samples)
    cs, ci = sun_pitch_curve(law, a, chi), idler_pitch_curve(law, a, chi)
    from geargen.pitch import closure_error
    return PitchReport(perimeter=PitchCurve(law, a, "sun").perimeter,
                       closure_error=closure_error(law, a),
                       convexity_sun=float(convexity(cs, a)), convexity_idler=float(convexity(ci, a)),
                       rho_min_sun=float(min_radius_of_curvature(cs)),
                       rho_min_idler=float(min_radius_of_curvature(ci)),
                       r_range_sun=(float(cs.r.min()), float(cs.r.max())),
                       r_range_idler=(float(ci.r.min()), float(ci.r.max())))


@dataclass(frozen=True)
class GearPair:
    """A generated sun/idler pair with its verification through a turn.

    ``sun`` is also the planet's shape.  ``verification`` is computed on
    outlines ``verify_sun``, ``verify_idler`` sampled at
    ``tolerances.verify_tolerance`` (the written ones when those are finer).
    """

    law: TransmissionLaw = field(repr=False)
    sizing: Sizing
    cutter: RackCutter
    pitch: PitchReport
    sun: GearProfile
    idler: GearProfile
    verify_sun: GearProfile = field(repr=False)
    verify_idler: GearProfile = field(repr=False)
    verification: MeshVerification | None

    @property
    def center_distance(self) -> float:
        return self.sizing.center_distance

    @property
    def teeth(self) -> int:
        return self.sizing.teeth


def cut_pair(law: TransmissionLaw, sizing: Sizing, cutter: RackCutter,
             tolerance: float = tol.CHORDAL_TOLERANCE) -> tuple[GearProfile, GearProfile]:
    """Sun (phase 0) and idler (phase p/2) profiles on the sized pitch curves."""
    a, z = sizing.center_distance, sizing.teeth
    sun = generate_gear(PitchCurve(law, a, "sun"), z, cutter, phase=0.0, tolerance=tolerance,
                        name="sun")
    idler = generate_gear(PitchCurve(law, a, "idler"), z, cutter, phase=cutter.pitch / 2.0,
                          tolerance=tolerance, name="idler")
    return sun, idler


def pair_poses(law: TransmissionLaw, sun: GearProfile, chi: np.ndarray
               ) -> list[tuple[float, float, Pose, Pose, float]]:
    """Carrier-frame poses of the pair at parameters ``chi`` (see module doc)."""
    a = sun.curve.center_distance
    phi = law.phi(chi)
    s_c = sun.curve.arclength(chi)
    r_s = sun_pitch_curve(law, a, chi).r
    return [(float(c), float(s), Pose((0.0, 0.0), -float(f)), Pose((a, 0.0), math.pi + float(c)),
             float(r)) for c, f, s, r in zip(chi, phi, s_c, r_s)]


def verify_pair(law: TransmissionLaw, sun: GearProfile, idler: GearProfile,
                poses_per_pitch: int = tol.VERIFY_POSES_PER_PITCH, name: str = "sun-idler"
                ) -> MeshVerification:
    """Mesh sun and idler through a full turn of the law (``poses_per_pitch * z`` poses).

    Poses are equally spaced in rolling arc length so every tooth is visited
    at the same set of phases.
    """
    z = sun.teeth
    s = np.arange(poses_per_pitch * z) * (sun.curve.perimeter / (poses_per_pitch * z))
    chi = sun.curve.chi_at(s)
    return verify_mesh(name, sun, idler, pair_poses(law, sun, chi),
                       tol.overlap_area_tolerance(sun.module))


def build_pair(law: TransmissionLaw, center_distance: float, cutter: RackCutter,
               teeth: int | None = None, size_mode: str = "keep-module",
               tolerance: float = tol.CHORDAL_TOLERANCE, verify: bool = True,
               poses_per_pitch: int = tol.VERIFY_POSES_PER_PITCH) -> GearPair:
    """Size, cut and verify a pair.

    ``cutter.module`` is the requested module; with ``size_mode="keep-center"``
    the returned pair's cutter carries the adjusted module.
    """
    sizing = size_pair(law, center_distance, cutter.module, teeth, size_mode)
    if sizing.module != cutter.module:
        cutter = RackCutter(sizing.module, cutter.pressure_angle, cutter.addendum,
                            cutter.dedendum, cutter.fillet, cutter.backlash)
    sun, idler = cut_pair(law, sizing, cutter, tolerance)
    vtol = tol.verify_tolerance(tolerance, cutter.module)
    vs, vi = (sun, idler) if vtol >= tolerance else cut_pair(law, sizing, cutter, vtol)
    ver = verify_pair(law, vs, vi, poses_per_pitch) if verify else None
    return GearPair(law=law, sizing=sizing, cutter=cutter,
                    pitch=pitch_report(law, sizing.center_distance),
                    sun=sun, idler=idler, verify_sun=vs, verify_idler=vi, verification=ver)
