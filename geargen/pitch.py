"""Pitch curves of a 1:1 non-circular pair at centre distance ``a``.

With ratio ``i(chi) = phi'(chi)`` the idler (driver) has radius
``r_i = a i / (1 + i)`` at its polar angle ``chi``; the sun (driven, and the
planet, which is the same part) has ``r_s = a / (1 + i)`` at polar angle
``phi(chi)``.  Both curves are parametrised by ``chi``; every function here is
vectorised over samples and, for batched laws, over designs.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from geargen.transmission import TWO_PI, TransmissionLaw


@dataclass(frozen=True)
class PolarCurve:
    """A closed pitch curve sampled by the common parameter ``chi``.

    Attributes (arrays of shape ``(M,)``, or ``(N, M)`` for a batch)
    ----------
    theta, dtheta, ddtheta : polar angle (rad) and its chi-derivatives.
    r, dr, ddr : radius (mm) and its chi-derivatives.
    """

    theta: np.ndarray
    dtheta: np.ndarray
    ddtheta: np.ndarray
    r: np.ndarray
    dr: np.ndarray
    ddr: np.ndarray

    @property
    def xy(self) -> np.ndarray:
        """Points (mm), shape ``(..., M, 2)``."""
        return np.stack([self.r * np.cos(self.theta), self.r * np.sin(self.theta)], axis=-1)

    @property
    def speed(self) -> np.ndarray:
        """Arc length per unit chi, ``ds/dchi`` (mm/rad)."""
        return np.sqrt(self.dr**2 + (self.r * self.dtheta) ** 2)

    @functools.cached_property
    def curvature(self) -> np.ndarray:
        """Signed curvature (1/mm), positive where the curve is convex."""
        r, dr, ddr, t1, t2 = self.r, self.dr, self.ddr, self.dtheta, self.ddtheta
        rt1 = r * t1
        num = t1 * (rt1 * rt1 + 2.0 * dr * dr - r * ddr) + r * dr * t2
        s2 = dr * dr + rt1 * rt1
        return num / (s2 * np.sqrt(s2))


def idler_pitch_curve(law: TransmissionLaw, a, chi) -> PolarCurve:
    """The driver's (idler's) pitch curve at samples ``chi`` (rad); ``a`` in mm."""
    a = np.asarray(a, dtype=float)[..., None] if np.ndim(a) else float(a)
    i, di, ddi = (law.derivative(chi, k) for k in (1, 2, 3))
    one = 1.0 + i
    chi_b = np.broadcast_to(np.asarray(chi, dtype=float), i.shape)
    return PolarCurve(theta=chi_b, dtheta=np.ones_like(i), ddtheta=np.zeros_like(i),
                      r=a * i / one, dr=a * di / one**2,
                      ddr=a * (ddi / one**2 - 2.0 * di * di / one**3))


def sun_pitch_curve(law: TransmissionLaw, a, chi) -> PolarCurve:
    """The driven gear's (sun's, planet's) pitch curve at samples ``chi`` (rad)."""
    a = np.asarray(a, dtype=float)[..., None] if np.ndim(a) else float(a)
    phi, i, di, ddi = (law.derivative(chi, k) for k in (0, 1, 2, 3))
    one = 1.0 + i
    return PolarCurve(theta=phi, dtheta=i, ddtheta=di,
                      r=a / one, dr=-a * di / one**2,
                      ddr=-a * (ddi / one**2 - 2.0 * di * di / one**3))


def pair_pitch_curves(law: TransmissionLaw, a, chi) -> tuple[PolarCurve, PolarCurve]:
    """(sun, idler) pitch curves from one evaluation of the law (the synthesis's hot path)."""
    return pitch_curves_from_derivatives(a, chi, *law.derivatives(chi, (0, 1, 2, 3)))


def pitch_curves_from_derivatives(a, chi, phi, i, di, ddi) -> tuple[PolarCurve, PolarCurve]:
    """(sun, idler) from phi and the ratio's derivatives i, i', i'' already evaluated at chi."""
    a = np.asarray(a, dtype=float)[..., None] if np.ndim(a) else float(a)
    inv = 1.0 / (1.0 + i)
    r_sun = a * inv
    a_inv2 = r_sun * inv
    dr = a_inv2 * di                                  # r_idler = a - r_sun
    ddr = a_inv2 * (ddi - 2.0 * di * di * inv)
    sun = PolarCurve(theta=phi, dtheta=i, ddtheta=di, r=r_sun, dr=-dr, ddr=-ddr)
    # The idler's polar angle is chi itself: theta' = 1 and theta'' = 0 as scalars.
    idler = PolarCurve(theta=np.broadcast_to(np.asarray(chi, dtype=float), i.shape),
                       dtheta=1.0, ddtheta=0.0, r=a - r_sun, dr=dr, ddr=ddr)
    return sun, idler


def turn_samples(count: int) -> np.ndarray:
    """``count`` equally spaced idler angles over one turn, endpoint excluded."""
    return np.linspace(0.0, TWO_PI, count, endpoint=False)


def perimeter(curve: PolarCurve) -> np.ndarray:
    """Perimeter (mm) of a curve sampled uniformly over one turn of chi.

    The rectangle rule is spectrally accurate for smooth periodic integrands.
    """
    m = curve.r.shape[-1]
    return curve.speed.sum(axis=-1) * (TWO_PI / m)


def convexity(curve: PolarCurve, a) -> np.ndarray:
    """Convexity value k = min(curvature) * a/2: 1 for circles, <= 0 if concave somewhere."""
    return curve.curvature.min(axis=-1) * (np.asarray(a, dtype=float) / 2.0)


def min_radius_of_curvature(curve: PolarCurve) -> np.ndarray:
    """Smallest radius of curvature (mm) over the convex stretches; inf if none is convex.

    Concave stretches are reported by :func:`convexity`; where the curve is
    concave a rack cannot generate it, so only convex radii limit the cutter.
    """
    k = curve.curvature
    kmax = np.max(np.where(k > 0, k, 0.0), axis=-1)
    with np.errstate(divide="ignore"):
        return np.where(kmax > 0, 1.0 / np.where(kmax > 0, kmax, 1.0), math.inf)
