"""Rocker-rail design: the triangle E1 F E2 of the seed's Fig. 9 (seed eq. 1).

The upper rocker DE = e swings by ``swing`` about D, from E1 (picking) to E2
(throwing).  The rail is hinged at E and slides through a block pivoting at
the fixed point F.  At picking the rail makes the angle alpha2 with DE1
(alpha2 = 90 deg: E moves along the rail, square to the tray); between the two
dead points the rail swings by alpha0 (angle E1 F E2).  The lengths FE1 = f1
and FE2 = f2 are the rail's working lengths, alpha1 the angle D E2 F.

Local frame used here (the picker places it, see :mod:`linkage.picker`):
D = (0, 0), E1 = (e, 0), E2 = e u(swing), F = E1 + f1 u(pi - alpha2), so the
rocker turns counter-clockwise from pick to throw and F lies beyond the chord
E1 E2, away from D.

With kappa = alpha2 - (90 deg - swing/2) the angle E2 E1 F and the chord
s = 2 e sin(swing/2), the law of sines gives
f1 = s sin(kappa + alpha0)/sin(alpha0),  f2 = s sin(kappa)/sin(alpha0).
For alpha2 = 90 deg these are SPEC's f1 = e sin(psi) + e (1 - cos psi) cot(alpha0),
f2 = e (1 - cos psi)/sin(alpha0).

Angles in radians, lengths in mm.  Pure math, no I/O.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InfeasibleDesign

__all__ = ["RailGeometry", "rail_from_alpha0", "rail_from_f1", "rail_from_DF"]


@dataclass(frozen=True)
class RailGeometry:
    """Rail triangle in the local frame (angles rad, lengths mm).

    Attributes
    ----------
    e, swing, alpha2 : float
        Inputs: upper-rocker length, its swing, rail angle to DE at picking.
    alpha0 : float
        Rail swing between picking and throwing (angle E1 F E2).
    f1, f2 : float
        Working rail lengths FE1 (picking) and FE2 (throwing).
    alpha1 : float
        Angle D E2 F at throwing.
    F_local : tuple of float
        F in the local frame (D origin, E1 on +x, rocker turning +).
    DF : float
        Distance D -> F.
    """

    e: float
    swing: float
    alpha2: float
    alpha0: float
    f1: float
    f2: float
    alpha1: float
    F_local: tuple[float, float]
    DF: float


def _kappa(e, swing, alpha2):
    if not (math.isfinite(e) and e > 0):
        raise InfeasibleDesign("e", e, "a length > 0 (mm)")
    if not (0 < swing < math.pi):
        raise InfeasibleDesign("psi", round(math.degrees(swing), 6), "a swing in (0, 180) deg")
    if not (0 < alpha2 < math.pi):
        raise InfeasibleDesign("alpha2", round(math.degrees(alpha2), 6), "in (0, 180) deg")
    kappa = alpha2 - (math.pi / 2 - swing / 2)
    if not kappa > 0:
        raise InfeasibleDesign(
            "alpha2", round(math.degrees(alpha2), 6),
            f"> 90 - swing/2 = {90 - math.degrees(swing) / 2:g} deg (otherwise F cannot lie "
            "beyond the chord E1 E2 and the rail cannot swing between the dead points)")
    return kappa, 2 * e * math.sin(swing / 2)


def _finish(e, swing, alpha2, f1) -> RailGeometry:
    fx = e + f1 * math.cos(math.pi - alpha2)
    fy = f1 * math.sin(math.pi - alpha2)
    e2x, e2y = e * math.cos(swing), e * math.sin(swing)
    f2 = math.hypot(fx - e2x, fy - e2y)
    if not f2 > 1e-9 * e:
        raise InfeasibleDesign("f1", f1, "F would coincide with E at the throw")
    # alpha0: angle E1 F E2;  alpha1: angle D E2 F
    v1 = (e - fx, -fy)
    v2 = (e2x - fx, e2y - fy)
    alpha0 = math.atan2(abs(v1[0] * v2[1] - v1[1] * v2[0]), v1[0] * v2[0] + v1[1] * v2[1])
    w1 = (-e2x, -e2y)
    w2 = (fx - e2x, fy - e2y)
    alpha1 = math.atan2(abs(w1[0] * w2[1] - w1[1] * w2[0]), w1[0] * w2[0] + w1[1] * w2[1])
    return RailGeometry(e=e, swing=swing, alpha2=alpha2, alpha0=alpha0, f1=f1, f2=f2,
                        alpha1=alpha1, F_local=(fx, fy), DF=math.hypot(fx, fy))


def rail_from_alpha0(e: float, swing: float, alpha0: float, alpha2: float = math.pi / 2
                     ) -> RailGeometry:
    """Rail triangle from the rail swing alpha0 (rad).

    Raises
    ------
    InfeasibleDesign
        If alpha0 is not in (0, 180 deg - kappa) (param ``"alpha0"``).
    """
    kappa, s = _kappa(e, swing, alpha2)
    if not (0 < alpha0 < math.pi - kappa):
        raise InfeasibleDesign(
            "alpha0", round(math.degrees(alpha0), 6),
            f"in (0, {180 - math.degrees(kappa):.6g}) deg for e = {e:g} mm, swing "
            f"{math.degrees(swing):.6g} deg, alpha2 = {math.degrees(alpha2):.6g} deg")
    f1 = s * math.sin(kappa + alpha0) / math.sin(alpha0)
    return _finish(e, swing, alpha2, f1)


def rail_from_f1(e: float, swing: float, f1: float, alpha2: float = math.pi / 2) -> RailGeometry:
    """Rail triangle from the picking length f1 = FE1 (mm)."""
    _kappa(e, swing, alpha2)
    if not (math.isfinite(f1) and f1 > 0):
        raise InfeasibleDesign("f1", f1, "a length > 0 (mm)")
    return _finish(e, swing, alpha2, f1)


def rail_from_DF(e: float, swing: float, DF: float, alpha2: float = math.pi / 2) -> RailGeometry:
    """Rail triangle from the distance |DF| (F given as a point).

    Triangle D E1 F: DF^2 = e^2 + f1^2 - 2 e f1 cos(alpha2), so
    f1 = e cos(alpha2) + sqrt(DF^2 - e^2 sin^2(alpha2)).
    """
    _kappa(e, swing, alpha2)
    disc = DF * DF - (e * math.sin(alpha2)) ** 2
    f1 = e * math.cos(alpha2) + math.sqrt(disc) if disc >= 0 else float("nan")
    other = e * math.cos(alpha2) - math.sqrt(disc) if disc >= 0 else float("nan")
    if math.isfinite(other) and other > 0 and f1 - other > 1e-9 * e:
        # F inside the upper rocker's circle: two rail lengths reach it from E1.
        raise InfeasibleDesign(
            "F", round(DF, 6),
            f"ambiguous: |DF| = {DF:.6g} mm < e = {e:g} mm gives two rail lengths, "
            f"f1 = {other:.6g} or {f1:.6g} mm; give f1 instead of F")
    if not (math.isfinite(f1) and f1 > 0):
        raise InfeasibleDesign(
            "F", round(DF, 6),
            f"|DF| = {DF:.6g} mm too small: with e = {e:g} mm and alpha2 = "
            f"{math.degrees(alpha2):g} deg it must exceed {e * math.sin(alpha2) if alpha2 <= math.pi / 2 else e:.6g} mm")
    return _finish(e, swing, alpha2, f1)
