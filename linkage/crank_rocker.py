"""Crank-rocker four-bar: synthesis, Grashof check, dead points, kinematics.

Frame (SPEC section 3): origin at the rocker pivot D, crank pivot A at (d, 0).
Crank AB = a at angle delta1 (from +x, about A), coupler BC = b whose angle
delta2 is the direction C -> B, rocker DC = c at angle delta3 (about D).  Loop:
``(d, 0) + a u(delta1) = c u(delta3) + b u(delta2)`` with u(t) = (cos t, sin t).

The assembly branch ``branch = +1`` puts C on the left of the ray D -> B
(counter-clockwise from it); for the usual layout (A on +x) that is "C above
the frame line" at both dead points.  ``branch = -1`` is its mirror image.

All angles are radians; lengths are in the user's unit (mm).
Pure math: no file I/O.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import BranchError, InfeasibleDesign

__all__ = [
    "CrankRocker", "CrankRockerAnalysis", "FourBarMotion",
    "theta_from_K", "K_from_theta", "grashof_check", "analyse_crank_rocker",
    "synthesize_crank_rocker", "synthesize_k1", "transmission_angle", "fourbar_kinematics",
]


def theta_from_K(K: float) -> float:
    """Crank angle between the two dead positions, theta = pi (K - 1)/(K + 1) (rad)."""
    return math.pi * (K - 1.0) / (K + 1.0)


def K_from_theta(theta: float) -> float:
    """Time ratio K = (pi + |theta|)/(pi - |theta|)."""
    t = abs(theta)
    return (math.pi + t) / (math.pi - t)


@dataclass(frozen=True)
class CrankRocker:
    """Link lengths of a crank-rocker and its assembly branch (+1 or -1)."""

    a: float
    b: float
    c: float
    d: float
    branch: int = 1


@dataclass(frozen=True)
class CrankRockerAnalysis:
    """Derived properties of a crank-rocker (angles in rad).

    Attributes
    ----------
    psi : float
        Rocker swing between the dead points.
    theta : float
        Signed crank angle between the dead positions: the crank turns
        pi + theta from the folded to the extended dead point counter-clockwise.
    K : float
        Time ratio of the two strokes, >= 1.
    mu_min, mu_max : float
        Range of the coupler-rocker angle BCD (at crank angles pi and 0).
    gamma_min, gamma_max : float
        Range of the transmission angle min(mu, pi - mu).
    crank_folded, crank_extended : float
        delta1 at the folded (AC = b - a) and extended (AC = b + a) dead points.
    rocker_folded, rocker_extended : float
        delta3 at those dead points.
    grashof : str
        Human-readable Grashof inequality, e.g. ``"s + l = 752 < p + q = 790"``.
    """

    psi: float
    theta: float
    K: float
    mu_min: float
    mu_max: float
    gamma_min: float
    gamma_max: float
    crank_folded: float
    crank_extended: float
    rocker_folded: float
    rocker_extended: float
    grashof: str


def grashof_check(a: float, b: float, c: float, d: float) -> str | None:
    """Why (a, b, c, d) is not a crank-rocker with crank a, or None if it is.

    The crank turns fully iff the coupler-rocker dyad closes for every crank
    position: d - a > |b - c| and d + a < b + c (strict, so that the linkage
    never reaches a change point where the branch could flip).  Equivalent to
    Grashof (s + l < p + q) with the crank the shortest link.
    """
    for name, v in (("a", a), ("b", b), ("c", c), ("d", d)):
        if not (math.isfinite(v) and v > 0):
            return f"{name} must be a positive finite length"
    tol = 1e-12 * max(a, b, c, d)
    if not d + a < b + c - tol:
        return (f"d + a = {d + a:.6g} >= b + c = {b + c:.6g}: the crank cannot pass the "
                "extended dead point (not a crank-rocker)")
    if not d - a > abs(b - c) + tol:
        return (f"d - a = {d - a:.6g} <= |b - c| = {abs(b - c):.6g}: the crank cannot pass the "
                "folded dead point (not a crank-rocker)")
    return None


def _grashof_text(a, b, c, d) -> str:
    links = sorted([a, b, c, d])
    return (f"s + l = {links[0] + links[3]:.6g} < p + q = {links[1] + links[2]:.6g}, "
            f"crank a = {a:.6g} shortest: crank-rocker")


def _tri_angle(p, q, r):
    """Angle between sides p and q of a triangle with opposite side r (rad), vectorised.

    atan2(4 * area, p^2 + q^2 - r^2) with Kahan's stable Heron area: accurate
    also for needle-like triangles, where arccos loses half the digits.
    Returns NaN where no triangle exists.
    """
    p, q, r = np.broadcast_arrays(*(np.asarray(v, float) for v in (p, q, r)))
    x = np.maximum(np.maximum(p, q), r)
    z = np.minimum(np.minimum(p, q), r)
    y = p + q + r - x - z
    with np.errstate(invalid="ignore"):
        prod = (x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z))
        area4 = np.sqrt(prod)          # NaN if the triangle inequality fails
    ang = np.arctan2(area4, (p - r) * (p + r) + q * q)
    return np.where(prod >= 0, ang, np.nan)


def _forward_arrays(a, b, c, d):
    """Vectorised psi, signed theta and gamma_min for arrays of lengths (branch +1)."""
    a, b, c, d = np.broadcast_arrays(*(np.asarray(v, float) for v in (a, b, c, d)))
    ok = (a > 0) & (d - a > np.abs(b - c)) & (d + a < b + c)
    with np.errstate(invalid="ignore", divide="ignore"):
        pf = _tri_angle(c, d, b - a)
        pe = _tri_angle(c, d, b + a)
        psi = pe - pf
        vfx, vfy = c * np.cos(pf) - d, c * np.sin(pf)
        vex, vey = c * np.cos(pe) - d, c * np.sin(pe)
        theta = np.arctan2(vfx * vey - vfy * vex, vfx * vex + vfy * vey)
        mu_min = _tri_angle(b, c, d - a)
        mu_max = _tri_angle(b, c, d + a)
        gmin = np.minimum(mu_min, np.pi - mu_max)
    return ok, psi, theta, gmin


def analyse_crank_rocker(cr: CrankRocker) -> CrankRockerAnalysis:
    """Forward analysis: swing, time ratio, transmission-angle range, dead points.

    Raises
    ------
    InfeasibleDesign
        If the lengths do not form a crank-rocker (param ``"d"``).
    """
    a, b, c, d, s = cr.a, cr.b, cr.c, cr.d, cr.branch
    if s not in (1, -1):
        raise InfeasibleDesign("branch", s, "+1 or -1")
    why = grashof_check(a, b, c, d)
    if why:
        raise InfeasibleDesign("d", d, why)
    pf = float(_tri_angle(c, d, b - a))
    pe = float(_tri_angle(c, d, b + a))
    rf, re = s * pf, s * pe
    cf = np.array([c * math.cos(rf) - d, c * math.sin(rf)])   # C_folded - A
    ce = np.array([c * math.cos(re) - d, c * math.sin(re)])   # C_extended - A
    theta = math.atan2(cf[0] * ce[1] - cf[1] * ce[0], float(cf @ ce))
    mu_min = float(_tri_angle(b, c, d - a))
    mu_max = float(_tri_angle(b, c, d + a))
    gmin = min(mu_min, math.pi - mu_max)
    if mu_min <= math.pi / 2 <= mu_max:
        gmax = math.pi / 2
    else:
        gmax = max(min(mu_min, math.pi - mu_min), min(mu_max, math.pi - mu_max))
    return CrankRockerAnalysis(
        psi=pe - pf, theta=theta, K=K_from_theta(theta), mu_min=mu_min, mu_max=mu_max,
        gamma_min=gmin, gamma_max=gmax,
        crank_folded=math.atan2(-cf[1], -cf[0]), crank_extended=math.atan2(ce[1], ce[0]),
        rocker_folded=rf, rocker_extended=re, grashof=_grashof_text(a, b, c, d))


def synthesize_k1(c: float, psi: float, gamma_min: float) -> tuple[float, float, float]:
    """Closed-form crank-rocker without quick return (K = 1).

    a = c sin(psi/2); b = c sin(psi/2) cos(psi/2) / sqrt(cos^2 gamma_min - sin^2(psi/2));
    d = b cos(gamma_min) / sin(psi/2).  (Then a^2 + d^2 = b^2 + c^2 and the
    minimum transmission angle arccos(a d / (b c)) equals gamma_min.)

    Parameters
    ----------
    c : float
        Rocker length (> 0).
    psi : float
        Rocker swing (rad), in (0, pi).
    gamma_min : float
        Minimum transmission angle (rad), in (0, pi/2 - psi/2).

    Returns
    -------
    (a, b, d) : tuple of float

    Raises
    ------
    InfeasibleDesign
        If gamma_min >= 90 deg - psi/2 (param ``"gamma_min"``).
    """
    _check_basic(c, psi, gamma_min)
    limit = math.pi / 2 - psi / 2
    if not gamma_min < limit:
        raise InfeasibleDesign(
            "gamma_min", round(math.degrees(gamma_min), 6),
            f"< 90 - psi/2 = {math.degrees(limit):g} deg for a crank-rocker with K = 1 "
            f"and psi = {math.degrees(psi):g} deg")
    sh, ch = math.sin(psi / 2), math.cos(psi / 2)
    a = c * sh
    b = c * sh * ch / math.sqrt(math.cos(gamma_min) ** 2 - sh * sh)
    d = b * math.cos(gamma_min) / sh
    return a, b, d


def _check_basic(c, psi, gamma_min):
    if not (math.isfinite(c) and c > 0):
        raise InfeasibleDesign("c", c, "a length > 0")
    if not (0 < psi < math.pi):
        raise InfeasibleDesign("psi", round(math.degrees(psi), 6), "in (0, 180) deg")
    if not (0 < gamma_min < math.pi / 2):
        raise InfeasibleDesign("gamma_min", round(math.degrees(gamma_min), 6), "in (0, 90) deg")


def _family(c, psi, theta, t, side):
    """Crank-rockers with swing psi and dead-point crank angle theta, by t = b - a.

    Classical construction: the rocker's dead positions C1 (folded) and C2
    (extended) lie on the rocker circle, chord s = 2 c sin(psi/2); A sees the
    chord under theta, at distance t from C1 and L from C2 (on side ``side``
    of the chord; D is on side -1).  Returns arrays a, b, d.
    """
    s = 2 * c * math.sin(psi / 2)
    h = c * math.cos(psi / 2)
    st, ct = math.sin(theta), math.cos(theta)
    with np.errstate(invalid="ignore"):
        sl = t * st / s                      # sin of the angle A C2 C1 (law of sines)
        cl = np.sqrt(1.0 - sl * sl)
        L = t * ct + s * cl
        xa = s / 2 - L * cl                  # A = C2 + L u(pi - side * lambda)
        ya = side * L * sl
        d = np.hypot(xa, ya + h)
    return (L - t) / 2, (L + t) / 2, d


def synthesize_crank_rocker(c: float, psi: float, K: float, gamma_min: float
                            ) -> tuple[float, float, float]:
    """Crank-rocker with rocker c, swing psi, time ratio K and min transmission angle.

    K = 1 uses :func:`synthesize_k1`.  Otherwise the classical construction
    (see :func:`_family`) gives a one-parameter family per side of the chord,
    parameterised by t = b - a; every member is checked by forward analysis
    (swing and theta exact, Grashof), and gamma_min(t) = target is solved with
    Brent's method.  Of all roots the most compact (smallest b + d) is
    returned: it is the one that tends to the K = 1 solution as K -> 1.

    Parameters
    ----------
    c : float
        Rocker length.
    psi : float
        Rocker swing (rad), (0, pi).
    K : float
        Time ratio, >= 1.
    gamma_min : float
        Minimum transmission angle (rad).

    Returns
    -------
    (a, b, d) : tuple of float

    Raises
    ------
    InfeasibleDesign
        With the largest achievable gamma_min when the target is out of reach.
    """
    from scipy.optimize import brentq, minimize_scalar  # here: the validator imports the module
    _check_basic(c, psi, gamma_min)
    if not (math.isfinite(K) and K >= 1):
        raise InfeasibleDesign("K", K, ">= 1")
    if K == 1.0:
        return synthesize_k1(c, psi, gamma_min)
    theta = theta_from_K(K)
    s = 2 * c * math.sin(psi / 2)
    t_hi = s / math.sin(theta)
    # geometric grid over t in (0, t_hi), fine near both ends (t_hi is huge for K near 1)
    low = np.geomspace(1e-6 * s, t_hi / 2, 3000)
    t_grid = np.concatenate([low, t_hi - np.geomspace(1e-6 * s, t_hi / 2, 1000)[::-1][1:]])
    best = None
    best_gamma = -1.0

    def gam(t, side):
        a, b, d = _family(c, psi, theta, np.asarray([t]), side)
        ok, ps, th, g = _forward_arrays(a, b, c, d)
        good = ok & (np.abs(ps - psi) < 1e-9) & (np.abs(np.abs(th) - theta) < 1e-9)
        return float(g[0]) if good[0] else float("nan")

    for side in (1.0, -1.0):
        a, b, d = _family(c, psi, theta, t_grid, side)
        ok, ps, th, g = _forward_arrays(a, b, c, d)
        good = ok & (np.abs(ps - psi) < 1e-7) & (np.abs(np.abs(th) - theta) < 1e-7)
        g = np.where(good, g, np.nan)
        if np.any(good):
            best_gamma = max(best_gamma, float(np.nanmax(g)))
        f = g - gamma_min
        idx = np.nonzero(good[:-1] & good[1:] & (np.sign(f[:-1]) != np.sign(f[1:])))[0]
        for i in idx:
            try:
                t0 = brentq(lambda t: gam(t, side) - gamma_min, t_grid[i], t_grid[i + 1],
                            xtol=1e-13 * s, rtol=1e-15, maxiter=200)
            except ValueError:
                continue
            a0, b0, d0 = (float(v[0]) for v in _family(c, psi, theta, np.asarray([t0]), side))
            if not math.isfinite(gam(t0, side)):
                continue
            if best is None or b0 + d0 < best[1] + best[2]:
                best = (a0, b0, d0)
    if best is None:
        if best_gamma > 0:
            res = minimize_scalar(
                lambda x: -max(np.nan_to_num(gam(x, 1.0), nan=0.0),
                               np.nan_to_num(gam(x, -1.0), nan=0.0)),
                bounds=(t_grid[0], t_grid[-1]), method="bounded")
            best_gamma = max(best_gamma, -float(res.fun))
            reason = (f"at most {math.degrees(best_gamma):.4g} deg is reachable with "
                      f"psi = {math.degrees(psi):g} deg and K = {K:g}")
        else:
            reason = f"no crank-rocker has psi = {math.degrees(psi):g} deg and K = {K:g}"
        raise InfeasibleDesign("gamma_min", round(math.degrees(gamma_min), 6), reason)
    return best


def transmission_angle(cr: CrankRocker, delta1: np.ndarray) -> np.ndarray:
    """Transmission angle gamma = min(mu, pi - mu) (rad), mu = angle BCD.

    Parameters
    ----------
    delta1 : ndarray, shape (M,)
        Crank angles (rad).

    Returns
    -------
    ndarray, shape (M,)
    """
    a, b, c, d = cr.a, cr.b, cr.c, cr.d
    bd = np.sqrt(a * a + d * d + 2 * a * d * np.cos(np.asarray(delta1, float)))
    mu = _tri_angle(b, c, bd)
    return np.minimum(mu, np.pi - mu)


@dataclass(frozen=True)
class FourBarMotion:
    """Four-bar state at M crank samples (angles rad, lengths mm, time s).

    Attributes
    ----------
    B, C : ndarray, shape (M, 2)
        Joint positions (D at the origin, A at (d, 0)).
    delta1, delta2, delta3 : ndarray, shape (M,)
        Crank, coupler (direction C -> B) and rocker angles.
    omega1, omega2, omega3 : ndarray, shape (M,)
        Angular velocities (rad/s).
    eps1, eps2, eps3 : ndarray, shape (M,)
        Angular accelerations (rad/s^2).
    mu : ndarray, shape (M,)
        Coupler-rocker angle BCD (rad).
    """

    B: np.ndarray
    C: np.ndarray
    delta1: np.ndarray
    delta2: np.ndarray
    delta3: np.ndarray
    omega1: np.ndarray
    omega2: np.ndarray
    omega3: np.ndarray
    eps1: np.ndarray
    eps2: np.ndarray
    eps3: np.ndarray
    mu: np.ndarray


def fourbar_kinematics(cr: CrankRocker, delta1: np.ndarray, omega1: float,
                       eps1: float = 0.0) -> FourBarMotion:
    """Analytic positions, velocities and accelerations of the crank-rocker.

    Position: with P = B - D, cos(eta) = (c^2 + |P|^2 - b^2)/(2 c |P|) and
    delta3 = arg(P) + branch * eta.  Velocity and acceleration from the
    differentiated loop equation, projected on u(delta2) and u(delta3):

    omega3 = a w1 sin(d1 - d2) / (c sin(d3 - d2)),
    omega2 = a w1 sin(d3 - d1) / (b sin(d3 - d2)),
    eps3 = [a e1 sin(d1-d2) + a w1^2 cos(d1-d2) - b w2^2 - c w3^2 cos(d3-d2)] / (c sin(d3-d2)),
    eps2 = [a e1 sin(d3-d1) - a w1^2 cos(d1-d3) + c w3^2 + b w2^2 cos(d2-d3)] / (b sin(d3-d2)).

    Parameters
    ----------
    cr : CrankRocker
    delta1 : ndarray, shape (M,)
        Crank angles (rad).
    omega1, eps1 : float
        Crank angular velocity (rad/s, signed) and acceleration (rad/s^2).

    Returns
    -------
    FourBarMotion

    Raises
    ------
    BranchError
        If the dyad cannot close at some sample, or the branch would flip
        (C on line DB); the check runs at every sample.
    """
    a, b, c, d, sgn = cr.a, cr.b, cr.c, cr.d, cr.branch
    d1 = np.asarray(delta1, dtype=float).reshape(-1)
    B = np.column_stack([d + a * np.cos(d1), a * np.sin(d1)])
    r = np.hypot(B[:, 0], B[:, 1])
    eta = _tri_angle(c, r, b)                      # angle B D C
    bad = ~((eta > 1e-9) & (eta < np.pi - 1e-9))   # NaN (cannot close) or folded flat
    if np.any(bad):
        i = int(np.nonzero(bad)[0][0])
        raise BranchError(f"the coupler and rocker cannot close (or fold flat, where the branch "
                          f"could flip) at crank angle {math.degrees(d1[i]):.6g} deg")
    d3 = np.arctan2(B[:, 1], B[:, 0]) + sgn * eta
    C = np.column_stack([c * np.cos(d3), c * np.sin(d3)])
    CB = B - C
    d2 = np.arctan2(CB[:, 1], CB[:, 0])
    # branch check at every sample: C stays on the configured side of D -> B, loop closes
    side = np.sign(B[:, 0] * C[:, 1] - B[:, 1] * C[:, 0])
    closure = np.abs(np.hypot(CB[:, 0], CB[:, 1]) - b)
    if np.any(side != sgn) or np.any(closure > 1e-9 * max(a, b, c, d)):
        i = int(np.nonzero((side != sgn) | (closure > 1e-9 * max(a, b, c, d)))[0][0])
        raise BranchError(f"assembly branch lost at crank angle {math.degrees(d1[i]):.6g} deg")
    s32 = np.sin(d3 - d2)
    w1 = np.full_like(d1, float(omega1))
    e1 = np.full_like(d1, float(eps1))
    w3 = a * w1 * np.sin(d1 - d2) / (c * s32)
    w2 = a * w1 * np.sin(d3 - d1) / (b * s32)
    e3 = (a * e1 * np.sin(d1 - d2) + a * w1 ** 2 * np.cos(d1 - d2) - b * w2 ** 2
          - c * w3 ** 2 * np.cos(d3 - d2)) / (c * s32)
    e2 = (a * e1 * np.sin(d3 - d1) - a * w1 ** 2 * np.cos(d1 - d3) + c * w3 ** 2
          + b * w2 ** 2 * np.cos(d2 - d3)) / (b * s32)
    mu = _tri_angle(b, c, r)
    return FourBarMotion(B=B, C=C, delta1=d1, delta2=d2, delta3=d3, omega1=w1, omega2=w2,
                         omega3=w3, eps1=e1, eps2=e2, eps3=e3, mu=mu)
