"""The planter's five-gear train: sun, two idlers, two planets on one carrier.

Conventions (shared with the planter model in ``linkage``):

- the sun is fixed to the frame at ``origin`` (A0); the carrier's world angle is
  ``theta_c(chi) = psi_a + Phi(chi)``;
- in the carrier frame idler 1 is at ``a`` along the carrier, planet 1 at ``2a``;
  idler 2 and planet 2 at ``-a`` and ``-2a`` (carrier direction + pi);
- relative to the carrier the sun turns ``-Phi(chi)``, idler 1 turns ``+chi``,
  planet 1 turns ``-beta(chi)``, ``beta(chi) = Phi(chi + pi) - Phi(pi)``;
- branch 2 is branch 1 half a carrier turn later: idler 2 is in state ``chi2``
  with ``Phi(chi2) = Phi(chi) + pi``.

Body frames are those of :mod:`geargen.gears` (sun/planet: CCW polar plot;
idlers: its mirror image).  World rotations of the bodies, which place every
contact on the carrier line:

==========  ===================  ======================================
gear        centre               rotation (rad, CCW)
==========  ===================  ======================================
sun         A0                   psi_a                       (fixed)
idler 1     A0 + a u(theta_c)    theta_c + pi + chi
planet 1    A0 + 2a u(theta_c)   theta_c + pi - omega - beta(chi)
idler 2     A0 - a u(theta_c)    theta_c + chi2
planet 2    A0 - 2a u(theta_c)   theta_c - omega - beta(chi2)
==========  ===================  ======================================

so the planet-1 world rotation is ``Phi - beta`` plus a constant, as the
planting arm ``psi_b + Phi - beta`` requires.  Both idlers are the same part
and both planets are the sun's shape; every mesh is the sun/idler pair at law
parameter ``chi``, ``chi + pi``, ``chi2`` or ``chi2 + pi``, so any tooth count
that closes the pitch curves phases all four meshes (reported, and verified
with the actual outlines at their world poses).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterable, Sequence

import numpy as np

from geargen import tolerances as tol
from geargen.gears import GearPair, build_pair
from geargen.mesh import MeshVerification, Pose, verify_mesh
from geargen.pitch import sun_pitch_curve
from geargen.teeth import GearProfile
from geargen.rack import RackCutter
from geargen.transmission import TWO_PI, TransmissionLaw, second_branch_chi

GEAR_NAMES = ("sun", "idler1", "planet1", "idler2", "planet2")
MESHES = (("sun-idler1", "sun", "idler1"), ("planet1-idler1", "planet1", "idler1"),
          ("sun-idler2", "sun", "idler2"), ("planet2-idler2", "planet2", "idler2"))


@dataclass(frozen=True)
class TrainPose:
    """World placement of the five gears at one input angle.

    Attributes
    ----------
    chi : float
        Idler-1 angle relative to the carrier (rad), the law's parameter.
    chi2 : float
        Idler-2 state (rad).
    carrier_angle : float
        theta_c (rad).
    poses : dict name -> Pose
    """

    chi: float
    chi2: float
    carrier_angle: float
    poses: dict


@dataclass(frozen=True)
class PlanterTrain:
    """The generated five-gear train and its verification.

    Attributes
    ----------
    pair : GearPair
        Sun (= planet) and idler shapes, sizing and the pair's own check.
    psi_a : float
        Carrier angle at chi = 0 (rad).
    origin : tuple
        A0 (mm).
    verification : tuple of MeshVerification
        The four meshes (see ``MESHES``) through a full turn, world poses.
    """

    law: TransmissionLaw = field(repr=False)
    pair: GearPair
    psi_a: float
    origin: tuple
    verification: tuple

    @property
    def center_distance(self) -> float:
        return self.pair.center_distance

    def profile(self, name: str, verify: bool = False) -> GearProfile:
        if name.startswith("idler"):
            return self.pair.verify_idler if verify else self.pair.idler
        return self.pair.verify_sun if verify else self.pair.sun

    def pose(self, chi: float) -> TrainPose:
        """Poses of all five gears at idler angle ``chi`` (rad)."""
        return train_pose(self.law, self.center_distance, self.psi_a, chi, self.origin)

    def installation(self, chi: float = 0.0) -> dict:
        """Installation angles and tooth phasing at the assembly pose (degrees, pitches).

        For each gear: centre, world rotation of its body (deg) -- its phase mark
        (body +x: the sun's gap 0 / the idler's tooth 0) points that way -- and,
        for each mesh, where the contact falls in tooth pitches from that mark
        (fraction 0 = a sun gap centre facing an idler tooth centre).
        """
        tp = self.pose(chi)
        p, L = self.pair.cutter.pitch, self.pair.sun.curve.perimeter
        gears = {n: {"center": [float(v) for v in tp.poses[n].center],
                     "rotation_deg": float(np.degrees(np.mod(tp.poses[n].rotation, TWO_PI)))}
                 for n in GEAR_NAMES}
        params = {"sun-idler1": tp.chi, "planet1-idler1": tp.chi + math.pi,
                  "sun-idler2": tp.chi2, "planet2-idler2": tp.chi2 + math.pi}
        meshes = {}
        for name, param in params.items():
            s = float(np.mod(self.pair.sun.curve.arclength(np.array([param]))[0], L))
            meshes[name] = {"law_parameter_deg": float(np.degrees(param)),
                            "contact_pitches": s / p, "contact_phase": (s / p) % 1.0}
        s1, s2 = (float(self.pair.sun.curve.arclength(np.array([c]))[0]) for c in (tp.chi, tp.chi2))
        return {"chi_deg": float(np.degrees(chi)), "chi2_deg": float(np.degrees(tp.chi2)),
                "carrier_deg": float(np.degrees(tp.carrier_angle)), "gears": gears,
                "meshes": meshes,
                "sun_contacts_apart_pitches": (s2 - s1) / p,
                "phasing": ("both idlers are one part and sit at the law's states chi and chi2; "
                            "each mesh is the sun/idler pair at its own law parameter, so the "
                            f"z = {self.pair.teeth} teeth phase at all four meshes")}


def train_pose(law: TransmissionLaw, a: float, psi_a: float, chi: float,
               origin: tuple[float, float] = (0.0, 0.0)) -> TrainPose:
    """World poses of the five bodies at idler angle ``chi`` (see module doc)."""
    chi = float(chi)
    phi = float(law.phi(np.array([chi]))[0])
    chi2 = float(second_branch_chi(law, np.array([chi]))[0])
    omega = float(law.omega)                        # (one law: a number)
    beta1 = float(law.beta(np.array([chi]))[0])
    beta2 = float(law.beta(np.array([chi2]))[0])
    th = psi_a + phi
    u = np.array([math.cos(th), math.sin(th)])
    o = np.asarray(origin, dtype=float)
    poses = {
        "sun": Pose(tuple(o), psi_a),
        "idler1": Pose(tuple(o + a * u), th + math.pi + chi),
        "planet1": Pose(tuple(o + 2 * a * u), th + math.pi - omega - beta1),
        "idler2": Pose(tuple(o - a * u), th + chi2),
        "planet2": Pose(tuple(o - 2 * a * u), th - omega - beta2),
    }
    return TrainPose(chi=chi, chi2=chi2, carrier_angle=th, poses=poses)


def verify_train(train: PlanterTrain, poses_per_pitch: int = tol.VERIFY_POSES_PER_PITCH,
                 profiles: dict[str, GearProfile] | None = None,
                 mapper: Callable[[Callable, Sequence], Iterable] | None = None
                 ) -> tuple[MeshVerification, ...]:
    """All four meshes through a full turn, outlines placed at their world poses.

    ``profiles`` (gear name -> GearProfile), when given, replaces the train's own
    outlines for those gears, e.g. the outlines read back from the shipped files.
    ``mapper(fn, items) -> list`` runs the four meshes (independent of each other), e.g.
    on several processes; default: one after the other.
    """
    profiles = profiles or {}
    law, a = train.law, train.center_distance
    z = train.pair.teeth
    curve = train.pair.sun.curve
    chi = curve.chi_at(np.arange(poses_per_pitch * z) * (curve.perimeter / (poses_per_pitch * z)))
    tps = [train.pose(c) for c in chi]
    params = {"sun-idler1": lambda tp: tp.chi, "planet1-idler1": lambda tp: tp.chi + math.pi,
              "sun-idler2": lambda tp: tp.chi2, "planet2-idler2": lambda tp: tp.chi2 + math.pi}

    def one(mesh):
        name, ga, gb = mesh
        prm = np.array([params[name](tp) for tp in tps])
        s_c = curve.arclength(prm)
        r_a = sun_pitch_curve(law, a, prm).r
        poses = [(float(c), float(s), tp.poses[ga], tp.poses[gb], float(r))
                 for c, s, r, tp in zip(chi, s_c, r_a, tps)]
        return verify_mesh(name, profiles.get(ga) or train.profile(ga, True),
                           profiles.get(gb) or train.profile(gb, True), poses,
                           tol.overlap_area_tolerance(train.pair.cutter.module))
    return tuple(mapper(one, MESHES) if mapper is not None else map(one, MESHES))


def build_train(law: TransmissionLaw, center_distance: float, cutter: RackCutter, psi_a: float,
                teeth: int | None = None, size_mode: str = "keep-center",
                origin: tuple[float, float] = (0.0, 0.0),
                tolerance: float = tol.CHORDAL_TOLERANCE, verify: bool = True,
                poses_per_pitch: int = tol.VERIFY_POSES_PER_PITCH) -> PlanterTrain:
    """Size, cut and (optionally) verify the five-gear train.

    Parameters
    ----------
    law : TransmissionLaw
        The planter's law (radians).
    center_distance : float
        a = L1 / 2 (mm); ``size_mode="keep-center"`` (default) keeps it and
        adjusts the module, since L1 is a design variable of the mechanism.
    cutter : RackCutter
        Its module is the requested one.
    psi_a : float
        Carrier angle at chi = 0 (rad).
    """
    pair = build_pair(law, center_distance, cutter, teeth, size_mode, tolerance, verify=False)
    train = PlanterTrain(law=law, pair=pair, psi_a=float(psi_a),
                         origin=tuple(float(v) for v in origin), verification=())
    if verify:
        train = PlanterTrain(law=law, pair=pair, psi_a=float(psi_a), origin=train.origin,
                             verification=verify_train(train, poses_per_pitch))
    return train
