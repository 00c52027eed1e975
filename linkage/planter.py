"""Kinematic model of the single-row planetary non-circular gear planting mechanism.

SPEC §1 (seed 000, eq. 1-5 and 12, as corrected there).  The carrier turns
about the fixed hinge A0; in one row it carries the sun (fixed to the frame,
centre A0), an idler and a planet; the planet carries the planting arm of
length ``L2`` ending at the beak tip R::

    A0   = P1 - L1 u(psi_a) - L2 u(psi_b)
    R(x) = A0 + L1 u(psi_a + Phi(x)) + L2 u(psi_b + Phi(x) - beta(x))

Everything is vectorised over ``N`` designs (a :class:`DesignBatch`) and ``M``
idler angles.  This module holds the kinematics; the design and the case (the requirements)
live in :mod:`linkage.planter_case`; :mod:`linkage.planter_evaluation` judges a batch
of designs against a case in one vectorised pass, and :mod:`linkage.planter_clearance` is its
beak-to-arm clearance between the two branches.  Lengths are mm; the design dataclass holds degrees (the config's
units) and the batch radians (the maths' units).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from geargen.pitch import turn_samples
from geargen.transmission import TWO_PI, PeriodicSplineLaw, TransmissionLaw, within_turn
# the design and the requirements, numpy-free for the config readers (their home)
from linkage.planter_case import Beak, PlanterCase, PlanterDesign


@dataclass(frozen=True)
class DesignBatch:
    """``N`` designs with the same number of knots ``n``, in radians.

    Attributes
    ----------
    L1, L2, psi_a, psi_b : ndarray, shape (N,)
    phi, chi : ndarray, shape (N, n)
    """

    L1: np.ndarray
    L2: np.ndarray
    psi_a: np.ndarray
    psi_b: np.ndarray
    phi: np.ndarray
    chi: np.ndarray

    @classmethod
    def of(cls, *designs: PlanterDesign) -> "DesignBatch":
        return cls(L1=np.array([d.L1 for d in designs], float),
                   L2=np.array([d.L2 for d in designs], float),
                   psi_a=np.radians([d.psi_a for d in designs]),
                   psi_b=np.radians([d.psi_b for d in designs]),
                   phi=np.radians([d.phi for d in designs]),
                   chi=np.radians([d.chi for d in designs]))

    @property
    def size(self) -> int:
        return self.L1.shape[0]

    def design(self, k: int) -> PlanterDesign:
        """Design ``k`` back in config units."""
        return PlanterDesign(L1=float(self.L1[k]), L2=float(self.L2[k]),
                             psi_a=float(np.degrees(self.psi_a[k])),
                             psi_b=float(np.degrees(self.psi_b[k])),
                             phi=tuple(float(v) for v in np.degrees(self.phi[k])),
                             chi=tuple(float(v) for v in np.degrees(self.chi[k])))

    def law(self) -> PeriodicSplineLaw:
        return PeriodicSplineLaw(self.chi, self.phi)


# --------------------------------------------------------------------------- kinematics
def _u(theta):
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def hinge_A0(designs: DesignBatch, planting_point: ArrayLike) -> np.ndarray:
    """Fixed hinge A0 (mm), shape (N, 2) (seed eq. 4)."""
    p1 = np.asarray(planting_point, float)
    return p1 - designs.L1[:, None] * _u(designs.psi_a) - designs.L2[:, None] * _u(designs.psi_b)


@dataclass(frozen=True)
class PlanterPose:
    """State of every design at idler angles ``chi`` (arrays (N, M) unless noted).

    Attributes
    ----------
    chi : idler angle relative to the carrier (rad).
    Phi : carrier turn from target 1 (rad); the carrier angle is psi_a + Phi.
    beta : planet turn relative to the carrier (rad).
    arm_angle : absolute angle of the planting arm, psi_b + Phi - beta (rad).
    planet : planet centre (mm), (N, M, 2).
    tip : beak tip R (mm), (N, M, 2).
    """
    chi: np.ndarray
    Phi: np.ndarray
    beta: np.ndarray
    arm_angle: np.ndarray
    planet: np.ndarray
    tip: np.ndarray


def _carrier_and_arm(designs: DesignBatch, chi, law):
    """(chi, Phi, beta, carrier angle, arm angle), each (N, M): angles only, no positions."""
    chi = np.broadcast_to(np.asarray(chi, float), (designs.size,) + np.shape(chi)[-1:]) \
        if np.ndim(chi) <= 1 else np.asarray(chi, float)
    # one law evaluation for Phi(chi), Phi(chi + pi) and omega = Phi(pi): beta
    M = chi.shape[-1]
    both = law.phi(np.concatenate([chi, chi + math.pi, np.full(chi.shape[:-1] + (1,), math.pi)],
                                  axis=-1))
    Phi = both[..., :M]
    beta = both[..., M:2 * M] - both[..., 2 * M:]
    carrier = designs.psi_a[:, None] + Phi
    arm = designs.psi_b[:, None] + Phi - beta
    return chi, Phi, beta, carrier, arm


def planter_pose(designs: DesignBatch, planting_point: ArrayLike, chi: ArrayLike,
                 law: TransmissionLaw | None = None) -> PlanterPose:
    """Branch-1 pose at idler angles ``chi`` (rad), shape (M,) or (N, M) (seed eq. 5)."""
    law = law if law is not None else designs.law()
    chis, Phi, beta, carrier, arm = _carrier_and_arm(designs, chi, law)
    a0 = hinge_A0(designs, planting_point)[:, None, :]
    planet = a0 + designs.L1[:, None, None] * _u(carrier)
    tip = planet + designs.L2[:, None, None] * _u(arm)
    return PlanterPose(chi=chis, Phi=Phi, beta=beta, arm_angle=arm, planet=planet, tip=tip)


def soil_frame(points: np.ndarray, Phi: ArrayLike, S0: float, travel_direction: ArrayLike
               ) -> np.ndarray:
    """Machine-frame points (..., 2) at carrier turns Phi (...) seen from the soil."""
    d = np.asarray(travel_direction, float)
    d = d / np.linalg.norm(d)
    return points + (S0 * np.asarray(Phi)[..., None] / TWO_PI) * d


def segment_chi(designs: DesignBatch, segment: tuple[int, int], samples: int) -> np.ndarray:
    """Idler angles (N, samples) running from one target to another.

    Targets are numbered 1..n+1 with target 1 at chi = 0 and target j at knot
    j-1; a segment from a later to an earlier target runs through the seam.
    """
    start, end = segment
    N = designs.size
    knots = np.concatenate([np.zeros((N, 1)), designs.chi], axis=1)
    lo, hi = knots[:, start - 1], knots[:, end - 1]
    lo = np.where(start > end, lo - TWO_PI, lo) if start != end else lo
    if start == end:
        hi = lo + TWO_PI
    s = np.linspace(0.0, 1.0, samples)
    return lo[:, None] + (hi - lo)[:, None] * s


def beak_corners(designs: DesignBatch, beak: Beak, pose: PlanterPose) -> np.ndarray:
    """Wedge vertices (tip, two rear corners), shape (N, M, 3, 2)."""
    axis = _u(beak_axis_angle(designs, beak, pose.arm_angle))       # from arm towards tip
    normal = np.stack([-axis[..., 1], axis[..., 0]], axis=-1)
    rear = pose.tip - beak.length * axis
    half = 0.5 * beak.width * normal
    return np.stack([pose.tip, rear + half, rear - half], axis=-2)


def beak_axis_angle(designs: DesignBatch, beak: Beak, arm_angle: np.ndarray) -> np.ndarray:
    """Direction (rad) from the arm towards the tip; equals ``beak.attitude`` at target 1."""
    return arm_angle - designs.psi_b[:, None] + beak.attitude * np.pi / 180.0


def hole_width(designs: DesignBatch, case: PlanterCase, samples: int = 1440,
               law: TransmissionLaw | None = None) -> np.ndarray:
    """Span along the soil line, in the soil frame, of all the beak cuts below it (mm), (N,).

    The wedge is clipped against the half-plane below the soil line at each
    sample; the soil-frame x extent of all clipped pieces is the hole.
    """
    law = law if law is not None else designs.law()
    # One turn centred on the in-soil segment, so the travel shift is continuous
    # while the beak is in the soil (it passes the seam at target 1).
    seg = segment_chi(designs, case.in_soil, 2)
    centre = seg.mean(axis=-1, keepdims=True)
    chi = centre - np.pi + turn_samples(samples)[None, :]
    pose = planter_pose(designs, case.planting_point, chi, law)
    tri = beak_corners(designs, case.beak, pose)                      # (N, M, 3, 2)
    tri = soil_frame(tri, pose.Phi[..., None], case.S0, case.travel_direction)
    x, y = tri[..., 0], tri[..., 1]
    below = y < case.soil_y
    cand_lo = np.where(below, x, np.inf).min(axis=-1)
    cand_hi = np.where(below, x, -np.inf).max(axis=-1)
    x2, y2 = np.roll(x, -1, axis=-1), np.roll(y, -1, axis=-1)
    crosses = (y - case.soil_y) * (y2 - case.soil_y) < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (case.soil_y - y) / (y2 - y)
    xc = x + t * (x2 - x)
    cand_lo = np.minimum(cand_lo, np.where(crosses, xc, np.inf).min(axis=-1))
    cand_hi = np.maximum(cand_hi, np.where(crosses, xc, -np.inf).max(axis=-1))
    lo, hi = cand_lo.min(axis=-1), cand_hi.max(axis=-1)
    return np.where(np.isfinite(lo) & np.isfinite(hi), hi - lo, 0.0)

def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Angles (rad) wrapped into [-pi, pi)."""
    return (angle + np.pi) % TWO_PI - np.pi


def cos_sin(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin (float64 arrays) taken in single precision after a double-precision
    reduction into one turn: within 3e-7 (tested), 1e-4 mm on a 300 mm arm, at a
    seventh (the refinement's small arrays) to a third (the grid's) of double
    precision's cost here (numpy's float64 sine is not vectorised on this build); for
    the clearance's geometry only, where millimetres are judged."""
    a = within_turn(angle).astype(np.float32)
    return np.cos(a).astype(float), np.sin(a, out=a).astype(float)
