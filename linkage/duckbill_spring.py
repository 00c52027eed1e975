"""The duckbill's return spring and the forces through it: cam contact, soil on the jaws, pins.

Why a torsion spring at the follower pivot (not an extension spring between the jaws):
the jaws' inside is the pot's path (it drops in from the rear and leaves past the tip), so a
spring across them would be in the way, and the two horn pins are ~10 mm apart, too close
for an extension spring's travel; a helical torsion spring wound over the follower's pivot
pin keeps the roller on the cam directly, closes the jaws through the push rod (a two-force
member that pulls as well as pushes), preloads every pin of the drive in one direction over
the whole cycle (no rattle as loads reverse), and is a catalogue part.

Model (one degree of freedom relative to the arm, the lever angle alpha; the arm's motion is
prescribed by the carrier).  By virtual work in alpha, on every body b moving on the arm:

    F_c n.dC/dalpha + M_spring + Q_soil + sum_b [-(m a_G . dG/dalpha + I eps dtheta/dalpha)
                                                 - m g dG_y/dalpha] = 0

with a_G, eps the absolute accelerations (arm motion included), n the cam's outward normal at
the roller, M_spring = k (theta0 + s) the spring's closing torque (s = alpha_closed - alpha)
and Q_soil the soil's moment on the jaws.  The cam can only push: F_c >= 0, else the roller
jumps.  The spring is designed (wire from a standard series, coils, preload) so that F_c stays
above ``min_contact_force`` with every inertia force at ``speed_factor`` x the design speed.

Soil on the jaws: the soil model of ``[soil]`` (:func:`linkage.soil.jaw_face_pressure`, the
same soil the beak works in): at-rest pressure K_0 gamma z on each jaw's buried outer face,
rising to Rankine's passive K_p gamma z + 2 c sqrt(K_p) as the face opens into the soil (rate
regularised like the beak's terms), integrated over the face across the row.

Spring (Shigley's Mechanical Engineering Design, 10th ed., §10-12 and §10-13):
rate per turn k' = d^4 E / (10.8 D N_a) (eq. 10-51), N_a = N_b + (l1 + l2) / (3 pi D)
(eq. 10-48), bending stress sigma = K_i 32 M / (pi d^3) with K_i = (4C^2 - C - 1) / (4C(C - 1))
(eq. 10-43), S_ut = A / d^m with A = 2211 MPa mm^m, m = 0.145 for music wire ASTM A228 /
EN 10270-1 SH (Table 10-4), static limit S_y = 0.78 S_ut (eq. 10-57), fatigue: S_r = 0.50 S_ut
at 10^6 cycles unpeened (Table 10-10) to a Gerber endurance S_e, then Gerber's factor of safety
(eq. 10-60/10-61); the coil diameter under wind-up D' = N_b D / (N_b + theta/2pi) (eq. 10-53)
must clear the pin by 10 %.  E = 196.5 GPa (Table 10-5).

Units inside: m, kg, s, N (inputs mm converted), like :mod:`linkage.planar_dynamics`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import cross2, perp
from geargen.verdict import Verdict
from linkage.duckbill_config import SpringSpec
from linkage.duckbill_forces import DuckbillForces, duckbill_forces
from linkage.planar_dynamics import MM
from linkage.machine import GRAVITY

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign
    from linkage.planter_case import PlanterCase, PlanterDesign
    from linkage.soil_params import SoilParams

#: Music wire ASTM A228 / EN 10270-1 SH (Shigley Tables 10-4, 10-5).
WIRE_A, WIRE_M, WIRE_E = 2211.0, 0.145, 196500.0       # MPa mm^m, -, MPa
#: Preferred wire diameters (mm), EN 10270-1 / ISO 22034 series.
WIRE_SERIES = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.5, 2.8, 3.0,
               3.2, 3.5, 4.0, 4.5, 5.0)


# ------------------------------------------------------------------------------- spring
def wire_strength(d: float) -> float:
    """S_ut (MPa) of music wire of diameter d mm (Shigley Table 10-4)."""
    return WIRE_A / d ** WIRE_M


def coil_factor(C: float) -> float:
    """K_i, inner-fibre bending stress factor of a torsion spring (Shigley eq. 10-43)."""
    return (4.0 * C * C - C - 1.0) / (4.0 * C * (C - 1.0))


def gerber_safety(sigma_a: float, sigma_m: float, S_ut: float, S_r: float) -> float:
    """Gerber factor of safety with the repeated-bending strength S_r (Shigley eq. 10-60/61)."""
    S_e = 0.5 * S_r / (1.0 - (0.5 * S_r / S_ut) ** 2)
    if sigma_a <= 0:
        return float("inf")
    r = sigma_a / sigma_m if sigma_m > 0 else float("inf")
    if not math.isfinite(r):
        return S_e / sigma_a
    S_a = r * r * S_ut ** 2 / (2.0 * S_e) * (-1.0 + math.sqrt(1.0 + (2.0 * S_e / (r * S_ut)) ** 2))
    return S_a / sigma_a


@dataclass(frozen=True)
class TorsionSpring:
    """A helical torsion spring over the follower's pivot pin (mm, N, deg as named)."""
    wire: float                 # d
    mean_diameter: float        # D
    body_turns: float           # N_b
    active_turns: float         # N_a (legs included)
    leg_length: float
    rate: float                 # N mm / rad
    preload_angle: float        # rad of wind-up with the jaws closed
    stroke: float               # rad, follower swing
    pin_diameter: float

    @property
    def index(self) -> float:
        return self.mean_diameter / self.wire

    @property
    def body_length(self) -> float:
        """Close-wound body length (mm): d (N_b + 1)."""
        return self.wire * (self.body_turns + 1.0)

    def torque(self, swing: ArrayLike) -> np.ndarray:
        """Closing torque (N mm) at follower swing ``swing`` (rad)."""
        return self.rate * (self.preload_angle + np.asarray(swing, float))

    def stress(self, torque: ArrayLike) -> np.ndarray:
        return coil_factor(self.index) * 32.0 * np.asarray(torque) / (math.pi * self.wire ** 3)

    @property
    def inner_diameter_wound(self) -> float:
        """Inside diameter at the full wind-up (Shigley eq. 10-53)."""
        turns = (self.preload_angle + self.stroke) / (2.0 * math.pi)
        return self.body_turns * self.mean_diameter / (self.body_turns + turns) - self.wire

    def checks(self, fatigue_safety: float) -> dict:
        S_ut = wire_strength(self.wire)
        s_lo = float(self.stress(self.torque(0.0)))
        s_hi = float(self.stress(self.torque(self.stroke)))
        n_f = gerber_safety(0.5 * (s_hi - s_lo), 0.5 * (s_hi + s_lo), S_ut, 0.50 * S_ut)
        return {"S_ut_MPa": S_ut, "S_y_MPa": 0.78 * S_ut, "stress_min_MPa": s_lo,
                "stress_max_MPa": s_hi, "static_safety": 0.78 * S_ut / s_hi,
                "fatigue_safety": n_f, "fatigue_safety_required": fatigue_safety,
                "inner_diameter_wound_mm": self.inner_diameter_wound,
                "ok": bool(s_hi <= 0.78 * S_ut and n_f >= fatigue_safety
                           and self.inner_diameter_wound >= self.pin_diameter / 0.9
                           and 3.0 <= self.body_turns <= 40.0 and 4.0 <= self.index <= 12.0)}


def spring_of(d: float, rate: float, preload: float, stroke: float, pin: float,
              leg: float) -> TorsionSpring:
    """The torsion spring of wire ``d`` with ``rate`` (N mm/rad) whose inside diameter at full
    wind-up clears ``pin`` by 10 %: D and N_b solved together (a few fixed-point steps)."""
    turns = (preload + stroke) / (2.0 * math.pi)
    D = pin / 0.9 + d + 0.5
    Nb = 10.0
    for _ in range(50):
        Na = d ** 4 * WIRE_E / (10.8 * D * 2.0 * math.pi * rate)
        Nb = max(Na - 2.0 * leg / (3.0 * math.pi * D), 0.5)
        D_new = max((pin / 0.9 + d) * (Nb + turns) / Nb, pin / 0.9 + d + 0.5)
        if abs(D_new - D) < 1e-9:
            break
        D = D_new
    Na = Nb + 2.0 * leg / (3.0 * math.pi * D)
    return TorsionSpring(wire=d, mean_diameter=D, body_turns=Nb, active_turns=Na, leg_length=leg,
                         rate=rate, preload_angle=preload, stroke=stroke, pin_diameter=pin)


def required_torque(forces: DuckbillForces, spec: SpringSpec) -> np.ndarray:
    """Spring torque (N m) that keeps ``min_contact_force`` with the inertia at speed_factor."""
    return (spec.min_contact_force * forces.lever_arm - forces.q_soil - forces.q_gravity
            - spec.speed_factor ** 2 * forces.q_inertia)


def design_spring(forces: DuckbillForces, spec: SpringSpec, *, stroke: float,
                  pin_diameter: float) -> TorsionSpring:
    """Rate from the worst sample of the requirement, preload from ``preload_angle``; the
    thinnest wire of the series (or the one given) whose spring passes its checks (the
    thickest tried is returned, failing, when none does)."""
    theta0 = math.radians(spec.preload_angle)
    need = required_torque(forces, spec) / MM                      # N mm
    rate = max(float(np.max(need / (theta0 + forces.swing))), 1e-6)
    wires = (spec.wire_diameter,) if spec.wire_diameter is not None else WIRE_SERIES
    last = None
    for d in wires:
        last = spring_of(d, rate, theta0, stroke, pin_diameter, spec.leg_length)
        if last.checks(spec.fatigue_safety)["ok"]:
            return last
    assert last is not None                      # (wires: one given, or the whole series)
    return last


@dataclass(frozen=True)
class SpringMargin:
    """How far a spring keeps the roller on the cam over a cycle (N, multiples of the speed)."""
    contact_min: float           # smallest roller-cam force at the design speed
    contact_min_fast: float      # ... with the inertia at speed_factor x the design speed
    jump_factor: float           # speed multiple at which the contact force first reaches 0
    min_contact_force: float     # the spec's allowed minimum ...
    speed_factor: float          # ... at this speed multiple
    hertz_max: float | None = None     # MPa, the roller-cam contact's peak (with hertz_factor)
    hertz_limit: float | None = None   # MPa, the cam material's sigma_Hlim

    @property
    def hertz_safety(self) -> float | None:
        """sigma_Hlim over the peak Hertz stress (as a gear's S_H)."""
        if self.hertz_max is None or self.hertz_limit is None:
            return None
        return self.hertz_limit / self.hertz_max if self.hertz_max > 0 else float("inf")

    @property
    def ok(self) -> bool:
        return (self.contact_min_fast >= self.min_contact_force - 1e-9
                and self.jump_factor >= self.speed_factor
                and (self.hertz_safety is None or self.hertz_safety >= 1.0))


def spring_margin(forces: DuckbillForces, spring: TorsionSpring, spec: SpringSpec,
                  hertz_factor: np.ndarray | None = None, hertz_limit: float | None = None
                  ) -> SpringMargin:
    """The margin of ``spring`` (designed for some soil) against ``forces`` (any soil): the
    contact-force minima and the jump speed the spring's checks judge, and with
    ``hertz_factor`` (K,) (MPa per sqrt(N), :attr:`DuckbillSpringResult.hertz_factor`) the
    roller-cam Hertz peak against ``hertz_limit``."""
    M = spring.torque(forces.swing) * MM
    contact = forces.contact_force(M)
    hertz = None
    if hertz_factor is not None:
        hertz = float(np.max(np.asarray(hertz_factor) * np.sqrt(np.maximum(contact, 0.0))))
    return SpringMargin(contact_min=float(contact.min()),
                        contact_min_fast=float(forces.contact_force(M, spec.speed_factor).min()),
                        jump_factor=forces.jump_speed_factor(M),
                        min_contact_force=spec.min_contact_force, speed_factor=spec.speed_factor,
                        hertz_max=hertz, hertz_limit=hertz_limit)


# ------------------------------------------------------------------------------- contact
def hertz_line(force: ArrayLike, length: float, r1: float, curvature2: ArrayLike, E1: float,
               nu1: float, E2: float,
               nu2: float) -> np.ndarray:
    """Peak line-contact pressure (MPa) of a roller (radius r1 mm) on a surface of signed
    curvature ``curvature2`` (1/mm, convex positive), contact ``length`` mm, load N
    (Johnson, Contact Mechanics, eq. 4.45: p0 = sqrt(P' E* / (pi R)))."""
    E_star = 1.0 / ((1.0 - nu1 ** 2) / E1 + (1.0 - nu2 ** 2) / E2)
    inv_R = 1.0 / r1 + np.asarray(curvature2, float)
    load = np.maximum(np.asarray(force, float), 0.0) / length
    return np.sqrt(load * E_star * inv_R / math.pi)


def profile_curvature(pitch_curvature: ArrayLike, roller_radius: float) -> np.ndarray:
    """Signed curvature (1/mm, convex positive) of the cam profile, the roller's inner offset
    of the pitch curve: radius rho - r where the pitch curve's radius is rho."""
    k = np.asarray(pitch_curvature, float)
    return k / (1.0 - roller_radius * k)


# ------------------------------------------------------------------------------- the whole
@dataclass(frozen=True)
class DuckbillSpringResult:
    """The spring, the contact force over the cycle and the checks (branch 1; branch 2 is the
    same half a turn later)."""
    spec: SpringSpec
    spring: TorsionSpring
    forces: DuckbillForces
    carrier_rpm: float
    spring_torque: np.ndarray        # N m over Phi
    contact: np.ndarray              # N at the design speed
    contact_fast: np.ndarray         # N at speed_factor x
    jump_factor: float
    spring_checks: dict
    hertz: np.ndarray                # MPa
    hertz_factor: np.ndarray         # MPa per sqrt(N): hertz = factor sqrt(contact)
    hertz_limit: float               # MPa (cam material's sigma_Hlim)
    cam_material: str
    pin_forces: dict                 # joint -> (K,) N
    pin_diameter: float
    pin_shear_limit: float           # MPa, yield / sqrt(3) of the pin material
    drive_pin_diameter: float = 0.0  # the drive's pins (push rod, links); 0: pin_diameter
    #: joint of DRIVE_JOINTS -> the longest bending arm of its pins (mm): from the face of
    #: the part that holds the pin to the middle of the part that turns on it; empty: no check
    drive_pin_arms: dict = field(default_factory=dict)

    def _diameter(self, joint: str) -> float:
        return self.drive_pin_diameter if joint in DRIVE_JOINTS and self.drive_pin_diameter \
            else self.pin_diameter

    @property
    def pin_shear(self) -> dict:
        """Shear stress (MPa) at each joint's peak force: the duckbill's pins in double shear
        (a fork each side), the drive's in single shear (lap joints, one part each side)."""
        def planes(joint):
            return 1.0 if joint in DRIVE_JOINTS else 2.0
        return {k: float(np.max(v)) / (planes(k) * math.pi * self._diameter(k) ** 2 / 4.0)
                for k, v in self.pin_forces.items()}

    @property
    def pin_bending(self) -> dict:
        """Bending stress (MPa) of the drive's cantilevered pins at their holder's face:
        32 F a / (pi d^3), F the joint's peak force, a its arm (:attr:`drive_pin_arms`)."""
        return {k: 32.0 * float(np.max(self.pin_forces[k])) * a / (math.pi * self._diameter(k) ** 3)
                for k, a in self.drive_pin_arms.items()}

    @property
    def checks(self) -> tuple[Verdict, ...]:
        """The spring's and the roller's verdicts (stable ids), each with its figure."""
        s, sc = self.spec, self.spring_checks
        cmin, fmin = float(self.contact.min()), float(self.contact_fast.min())
        tau = max(self.pin_shear.values())
        hertz = float(self.hertz.max())
        return (
            Verdict("duckbill.roller_contact", fmin >= s.min_contact_force - 1e-9,
                    f"duckbill roller stays on the cam: contact force min {fmin:.2f} N >= "
                    f"{s.min_contact_force:g} N at {s.speed_factor:g} x design speed "
                    f"({cmin:.2f} N at {self.carrier_rpm:.2f} r/min)", fmin, s.min_contact_force,
                    "N"),
            Verdict("duckbill.jump_speed", self.jump_factor >= s.speed_factor,
                    f"duckbill jump speed {self.jump_factor:.2f} x design >= {s.speed_factor:g}",
                    self.jump_factor, s.speed_factor, "x design speed"),
            # one row for the wire: the stress is its figure; fatigue and fit are in its text
            Verdict("duckbill.spring_stress", bool(sc["ok"]),
                    f"duckbill spring stress {sc['stress_max_MPa']:.0f} MPa <= S_y "
                    f"{sc['S_y_MPa']:.0f} MPa (0.78 S_ut, Shigley eq. 10-57), fatigue safety "
                    f"{sc['fatigue_safety']:.2f} >= {s.fatigue_safety:g} (Gerber), wound ID "
                    f"{sc['inner_diameter_wound_mm']:.2f} mm on the {self.spring.pin_diameter:g} "
                    "mm pin", sc["stress_max_MPa"], sc["S_y_MPa"], "MPa"),
            Verdict("duckbill.roller_hertz", hertz <= self.hertz_limit,
                    f"roller-cam Hertz stress {hertz:.0f} MPa <= {self.cam_material} "
                    f"sigma_Hlim {self.hertz_limit:.0f} MPa", hertz, self.hertz_limit, "MPa"),
            Verdict("duckbill.pin_shear", tau <= self.pin_shear_limit,
                    f"duckbill pins: shear {tau:.1f} MPa <= {self.pin_shear_limit:.0f} MPa "
                    "(yield / sqrt 3; the drive's pins in single shear)", tau,
                    self.pin_shear_limit, "MPa"),
        ) + self._bending_checks()

    def _bending_checks(self) -> tuple[Verdict, ...]:
        if not self.drive_pin_arms:
            return ()
        (joint, sigma), = sorted(self.pin_bending.items(), key=lambda kv: -kv[1])[:1]
        limit = self.pin_shear_limit * math.sqrt(3.0)
        return (Verdict("duckbill.drive_pin_bending", sigma <= limit,
                        f"duckbill drive pins: bending {sigma:.0f} MPa <= {limit:.0f} MPa (yield; "
                        f"{joint}, {self.drive_pin_arms[joint]:.1f} mm from the holder's face)",
                        sigma, limit, "MPa"),)

    @property
    def ok(self) -> bool:
        return all(v.passed for v in self.checks)


#: The joints of :func:`pin_forces` that are the drive's pins (``[planter.duckbill.drive]
#: pin_diameter``); the others are the duckbill's (``pin_diameter``).
DRIVE_JOINTS = ("push rod pins", "link pins")


def pin_forces(f: DuckbillForces, contact: np.ndarray, gravity: float = GRAVITY
               ) -> dict[str, np.ndarray]:
    """Force (N, magnitudes over the cycle) at each pin joint of the duckbill."""
    g = np.array([0.0, -gravity])
    out = {"roller axle": np.abs(contact)}
    rod = -f.q_jaw_side / f.rod_gain                  # N, compression positive
    out["push rod pins"] = np.abs(rod)
    net = np.zeros_like(f.normal)
    for name in ("follower", "roller", "follower_horn", "horn_pin"):
        if name in f.inertia:
            m, c, _ = f.inertia[name]
            net += m * (f.motions[name].point(c)[2] - g)
    pivot = net - contact[:, None] * f.normal + rod[:, None] * f.rod_dir
    out["follower pivot"] = np.linalg.norm(pivot, axis=1)
    links, hinges = [], []
    for side in ("left", "right"):
        jaw, horn, link = (f.motions[f"jaw_{side}"], f.motions[f"jaw_horn_{side}"],
                           f.motions[f"link_{side}"])
        hinge = horn.origin
        Q = np.zeros(f.Phi.size)
        net = np.zeros_like(f.normal)
        for name, mo in ((f"jaw_{side}", jaw), (f"jaw_horn_{side}", horn)):
            if name not in f.inertia:
                continue
            m, c, I = f.inertia[name]
            G, _, a = mo.point(c)
            Q += -(m * np.einsum("ij,ij->i", a - g, perp(G - hinge)) + I * mo.alpha)
            net += m * (a - g)
        F, P = f.soil_forces[f"jaw_{side}"]
        Q += cross2(P - hinge, F)
        # the horn pin: the drive's part where the model has it, else the bar's end
        pin = f.motions.get(f"jaw_horn_pin_{side}")
        Hp = pin.origin if pin is not None else \
            horn.point((f.inertia[f"jaw_horn_{side}"][1][0] * 2.0, 0.0))[0]
        lhat = link.origin - Hp
        lhat /= np.linalg.norm(lhat, axis=1)[:, None]
        FL = -Q / np.einsum("ij,ij->i", lhat, perp(Hp - hinge))
        links.append(np.abs(FL))
        hinges.append(np.linalg.norm(net - F - FL[:, None] * lhat, axis=1))
    out["link pins"] = np.maximum(*links)
    out["jaw hinge pins"] = np.maximum(*hinges)
    return out


def analyse_duckbill_spring(duck: DuckbillDesign, design: PlanterDesign, case: PlanterCase,
                            inertia: dict, *, carrier_rpm: float,
                            spec: SpringSpec, width_mm: float, materials: dict,
                            contact_length: float, samples: int = 720,
                            soil: SoilParams | None = None,
                            drive_pin_arms: dict | None = None) -> DuckbillSpringResult:
    """Design the spring for ``duck`` at ``carrier_rpm`` and check the duckbill's forces.

    ``materials``: role -> geargen.materials.Material for "cam", "roller", "hinge_pin";
    ``soil``: linkage.soil_params.SoilParams of ``[soil]`` (default the tilled sandy loam preset);
    ``drive_pin_arms``: the drive's pins' bending arms (mm, per joint of :data:`DRIVE_JOINTS`)
    from the parts' layers, None: no bending check.
    """
    Phi = 2.0 * math.pi * np.arange(samples) / samples
    f = duckbill_forces(duck, design, case, inertia, carrier_rpm=carrier_rpm, Phi=Phi,
                        width_mm=width_mm, soil=soil)
    spring = design_spring(f, spec, stroke=duck.cam.program.lift,
                           pin_diameter=duck.spec.pin_diameter)
    M = spring.torque(f.swing) * MM                                 # N m
    contact = f.contact_force(M)
    fast = f.contact_force(M, spec.speed_factor)
    gamma = law_gamma_of(duck, design, Phi)
    kappa = profile_curvature(duck.cam.pitch_curvature(gamma), duck.spec.roller_radius)
    cam_m, rol_m, pin_m = materials["cam"], materials["roller"], materials["hinge_pin"]
    hertz = hertz_line(contact, contact_length, duck.spec.roller_radius, kappa, rol_m.E, rol_m.nu,
                       cam_m.E, cam_m.nu)
    per_root_newton = hertz_line(np.ones_like(contact), contact_length, duck.spec.roller_radius,
                                 kappa, rol_m.E, rol_m.nu, cam_m.E, cam_m.nu)
    return DuckbillSpringResult(
        spec=spec, spring=spring, forces=f, carrier_rpm=carrier_rpm, spring_torque=M,
        contact=contact, contact_fast=fast, jump_factor=f.jump_speed_factor(M),
        spring_checks=spring.checks(spec.fatigue_safety), hertz=hertz, hertz_factor=per_root_newton,
        hertz_limit=float(cam_m.sigma_Hlim if cam_m.sigma_Hlim is not None
                          else 2.0 * cam_m.yield_strength),
        cam_material=cam_m.name, pin_forces=pin_forces(f, contact),
        pin_diameter=duck.spec.pin_diameter, pin_shear_limit=pin_m.yield_strength / math.sqrt(3.0),
        drive_pin_diameter=duck.spec.drive.pin_diameter, drive_pin_arms=dict(drive_pin_arms or {}))


def law_gamma_of(duck: DuckbillDesign, design: PlanterDesign, Phi: ArrayLike) -> np.ndarray:
    """Cam angle of branch 1 at carrier turns ``Phi``."""
    law = design.law()
    chi = law.inverse(np.asarray(Phi, float))
    return law.phi(chi + math.pi) - law.omega
