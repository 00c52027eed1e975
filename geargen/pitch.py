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
from numpy.typing import ArrayLike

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


def idler_pitch_curve(law: TransmissionLaw, a: float | np.ndarray, chi: ArrayLike) -> PolarCurve:
    """The driver's (idler's) pitch curve at samples ``chi`` (rad); ``a`` in mm."""
    a = np.asarray(a, dtype=float)[..., None] if np.ndim(a) else float(a)
    i, di, ddi = (law.derivative(chi, k) for k in (1, 2, 3))
    one = 1.0 + i
    chi_b = np.broadcast_to(np.asarray(chi, dtype=float), i.shape)
    return PolarCurve(theta=chi_b, dtheta=np.ones_like(i), ddtheta=np.zeros_like(i),
                      r=a * i / one, dr=a * di / one**2,
                      ddr=a * (ddi / one**2 - 2.0 * di * di / one**3))


def sun_pitch_curve(law: TransmissionLaw, a: float | np.ndarray, chi: ArrayLike) -> PolarCurve:
    """The driven gear's (sun's, planet's) pitch curve at samples ``chi`` (rad)."""
    a = np.asarray(a, dtype=float)[..., None] if np.ndim(a) else float(a)
    phi, i, di, ddi = (law.derivative(chi, k) for k in (0, 1, 2, 3))
    one = 1.0 + i
    return PolarCurve(theta=phi, dtheta=i, ddtheta=di,
                      r=a / one, dr=-a * di / one**2,
                      ddr=-a * (ddi / one**2 - 2.0 * di * di / one**3))


def pair_convexity(i: np.ndarray, di: np.ndarray, ddi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convexity values k = curvature * a/2 of the sun's and the idler's pitch curves,
    from the ratio i = phi' and its derivatives i', i'' at the same idler angles.

    With u = 1 + i, r_sun = a/u and r_idler = a i/u, the polar curvature formula
    reduces to k_sun = u^3 (i^3 u + i i'' - i'^2) / (2 Q^1.5) and k_idler = u^3 (i^2 u
    + 2 i'^2 - i i'') / (2 Q^1.5), Q = i'^2 + i^2 u^2: independent of a, one shared
    denominator, a third of the operations of the two curves' curvatures (the tests
    compare it with :attr:`PolarCurve.curvature`); the synthesis takes it on every
    design's grid.
    """
    u = 1.0 + i
    iu = i * u
    q = di * di                                          # i'^2
    Q = iu * iu
    Q += q
    scale = np.sqrt(Q)
    scale *= Q
    np.divide(0.5, scale, out=scale)
    scale *= u
    scale *= u
    scale *= u                                           # u^3 / (2 Q^1.5)
    iddi = i * ddi
    i2u = np.multiply(i, iu, out=iu)                     # i^2 u
    k_sun = i2u * i
    k_sun += iddi
    k_sun -= q
    k_sun *= scale
    k_idler = np.add(i2u, q, out=i2u)
    k_idler += q
    k_idler -= iddi
    k_idler *= scale
    return k_sun, k_idler


def turn_samples(count: int) -> np.ndarray:
    """``count`` equally spaced idler angles over one turn, endpoint excluded."""
    return np.linspace(0.0, TWO_PI, count, endpoint=False)


def perimeter(curve: PolarCurve) -> np.ndarray:
    """Perimeter (mm) of a curve sampled uniformly over one turn of chi.

    The rectangle rule is spectrally accurate for smooth periodic integrands.
    """
    m = curve.r.shape[-1]
    return curve.speed.sum(axis=-1) * (TWO_PI / m)


def convexity(curve: PolarCurve, a: float | np.ndarray) -> np.ndarray:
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


# --------------------------------------------------------------------------
# Arc-length parametrised pitch curves (used by tooth generation and meshing)
# --------------------------------------------------------------------------

from geargen import tolerances as _tol  # noqa: E402

ROLES = ("idler", "sun")


def _polar(law: TransmissionLaw, a: float, role: str, chi) -> PolarCurve:
    if role == "idler":
        return idler_pitch_curve(law, a, chi)
    if role == "sun":
        return sun_pitch_curve(law, a, chi)
    raise ValueError(f"role must be one of {ROLES}")


class PitchCurve:
    """One closed pitch curve of a single (non-batched) law, by arc length.

    The curve is the CCW polar plot ``r(theta)`` of the idler (``theta = chi``)
    or the sun/planet (``theta = phi(chi)``).  Arc length ``s`` is measured
    CCW from the point ``chi = 0``; because the two curves of a pair roll
    without slip, ``s(chi)`` is the same function for both roles, which is what
    makes tooth positions in ``s`` a common coordinate of the pair.

    Parameters
    ----------
    law : TransmissionLaw
        A single law (``law.batch is None``).
    center_distance : float
        Centre distance ``a`` (mm).
    role : {"idler", "sun"}
    """

    def __init__(self, law: TransmissionLaw, center_distance: float, role: str):
        if law.batch is not None:
            raise ValueError("PitchCurve needs a single law, not a batch")
        if role not in ROLES:
            raise ValueError(f"role must be one of {ROLES}")
        self.law = law
        self.center_distance = float(center_distance)
        self.role = role
        K, G = _tol.ARC_INTERVALS, _tol.ARC_GAUSS_POINTS
        self._h = TWO_PI / K
        self._gx, self._gw = np.polynomial.legendre.leggauss(G)
        nodes = (np.arange(K)[:, None] + (self._gx[None, :] + 1.0) / 2.0) * self._h
        speed = self.polar(nodes.ravel()).speed.reshape(K, G)
        pieces = speed @ self._gw * (self._h / 2.0)
        self._s_nodes = np.concatenate([[0.0], np.cumsum(pieces)])   # (K + 1,)
        #: Perimeter (mm).
        self.perimeter = float(self._s_nodes[-1])

    def polar(self, chi: ArrayLike) -> PolarCurve:
        """Polar samples at parameters ``chi`` (rad), shape ``(M,)``."""
        return _polar(self.law, self.center_distance, self.role, chi)

    def arclength(self, chi: ArrayLike) -> np.ndarray:
        """Arc length ``s(chi)`` (mm), quasi-periodic: ``s(chi + 2 pi) = s + L``."""
        chi = np.asarray(chi, dtype=float)
        turns = np.floor(chi / TWO_PI)
        c = chi - turns * TWO_PI
        k = np.minimum((c / self._h).astype(int), _tol.ARC_INTERVALS - 1)
        c0 = k * self._h
        half = (c - c0) / 2.0
        nodes = c0[..., None] + half[..., None] * (self._gx + 1.0)
        speed = self.polar(nodes.reshape(-1)).speed.reshape(nodes.shape)
        return turns * self.perimeter + self._s_nodes[k] + (speed @ self._gw) * half

    def chi_at(self, s: ArrayLike) -> np.ndarray:
        """Inverse of :meth:`arclength` (Newton from the tabulated guess)."""
        s = np.asarray(s, dtype=float)
        turns = np.floor(s / self.perimeter)
        sr = s - turns * self.perimeter
        grid = np.arange(_tol.ARC_INTERVALS + 1) * self._h
        chi = np.interp(sr, self._s_nodes, grid)
        for _ in range(_tol.ARC_NEWTON_ITERATIONS):
            step = (self.arclength(chi) - sr) / self.polar(chi).speed
            chi = chi - step
            if np.max(np.abs(step), initial=0.0) < _tol.ARC_NEWTON_STEP:
                break
        return chi + turns * TWO_PI

    def frame(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Point, unit tangent (CCW), outward unit normal and curvature at ``s``.

        Parameters
        ----------
        s : array_like, shape (M,)
            Arc lengths (mm).

        Returns
        -------
        P, T, N : ndarray, shape (M, 2)
        kappa : ndarray, shape (M,)
            Signed curvature (1/mm), positive where convex.
        """
        P, T, N, kappa, _ = self.frame_chi(self.chi_at(s), with_arclength=False)
        return P, T, N, kappa

    def frame_chi(self, chi: ArrayLike, with_arclength: bool = True
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
        """Like :meth:`frame` at parameters ``chi``; also returns ``s(chi)`` (or None)."""
        chi = np.asarray(chi, dtype=float)
        c = self.polar(chi)
        u = np.stack([np.cos(c.theta), np.sin(c.theta)], axis=-1)
        w = np.stack([-u[..., 1], u[..., 0]], axis=-1)
        P = c.r[..., None] * u
        dP = c.dr[..., None] * u + (c.r * c.dtheta)[..., None] * w
        T = dP / c.speed[..., None]
        N = np.stack([T[..., 1], -T[..., 0]], axis=-1)
        return P, T, N, c.curvature, (self.arclength(chi) if with_arclength else None)


def closure_error(law: TransmissionLaw, center_distance: float) -> float:
    """Largest gap (mm) between the start and end of both pitch curves over a turn.

    Zero (to rounding) for any quasi-periodic law; a table law that does not
    return to ``phi = chi + 2 pi`` would show its mismatch here.
    """
    ends = np.array([0.0, TWO_PI])
    gaps = []
    for role in ROLES:
        xy = _polar(law, center_distance, role, ends).xy
        gaps.append(float(np.hypot(*(xy[1] - xy[0]))))
    return max(gaps)
