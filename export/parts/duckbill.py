"""Parts of the duckbill (seed 000 Fig. 1 parts 5-8): cam, follower, roller, jaws, pins, plate.

Each part in its own frame (mm):

================  ==========================================================
part              frame
================  ==========================================================
cam               cam frame: origin the planet centre (cam bore), SPEC §1b
follower          lever pivot; x towards the roller centre when closed
roller            roller axle
jaw_left/right    beak frame: origin the closed tip, y up the beak axis, x towards
                  the left jaw; the right jaw is the mirror image
hinge_pin         pin axis
fixing_plate      beak frame (holds both hinge pins; one plate each side of the jaws)
return_spring     pivot pin axis (the torsion spring's close-wound body on the pin)
================  ==========================================================

The jaws' sheet metal (flanges, bend reliefs, flat patterns) is in :mod:`export.parts.jaws`.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from export.parts import geometry as g2
from export.parts.geometry import Part, Prism, Profile, rigid, rigid_about
from export.parts import drive
from export.parts.jaws import (_flange_circles, _flange_section, _strip_section, mirror_x,
                               relief_depth)
from export.parts.joints import Fit, hole, pin_section
from geargen.errors import ConfigError
from linkage.duckbill import DuckbillDesign

#: Beaks on one planter (one per branch): each has a cam, a follower with its roller and
#: two jaws; two hinge pins and two fixing plates (each part's ``quantity``).
BEAKS = 2
#: Material role of each duckbill part (``[parts.planter.materials]`` names the material).
ROLES = {"planter.cam": "cam", "planter.follower": "follower", "planter.roller": "roller",
         "planter.jaw_left": "jaw", "planter.jaw_right": "jaw", "planter.hinge_pin": "hinge_pin",
         "planter.fixing_plate": "fixing_plate", "planter.pivot_pin": "hinge_pin",
         "planter.roller_axle": "hinge_pin", "planter.return_spring": "spring",
         "planter.fixing_plate_back": "fixing_plate", **drive.ROLES}


def fits(d: DuckbillDesign) -> dict:
    """The fit of each of the duckbill's pins (export.parts.joints): running where a part
    turns on its pin, fixed where the pin is held."""
    n = d.spec.pin_diameter
    return {"running": Fit(n, "running"), "fixed": Fit(n, "fixed")}


def bolt_centres(d: DuckbillDesign) -> list[tuple[float, float]]:
    """The fixing plate's two bolt holes (beak frame): on the axis above the jaws."""
    s, j = d.spec, d.jaws
    hole_r = 0.5 * s.fixing_hole_diameter
    top = j.length + 2.5 * s.pin_diameter + 10.0
    return [(0.0, top), (0.0, top - 2.0 * hole_r - 6.0)]


def arm_holes(d: DuckbillDesign, design, case) -> list[tuple[tuple[float, float], float]]:
    """Holes the duckbill needs in the planting arm (arm frame): the follower's pivot pin
    (held in the arm: the fixed fit's hole) and the fixing plate's two bolts."""
    rot = math.radians(case.beak.attitude - design.psi_b) + 0.5 * math.pi
    ex = np.array([math.cos(rot), math.sin(rot)])
    ey = np.array([-ex[1], ex[0]])
    T = np.array([design.L2, 0.0])
    px, py = d.cam.pivot
    out = [((float(px), float(py)), fits(d)["fixed"].hole_diameter)]
    for x, y in bolt_centres(d):
        c = T + x * ex + y * ey
        out.append(((float(c[0]), float(c[1])), d.spec.fixing_hole_diameter))
    return out


KEY = "planter.duckbill"


def _cam_part(d: DuckbillDesign, run_bore_d: float) -> Part:
    """The plate cam: profile minus the planet shaft's running bore and three fixing holes."""
    s = d.spec
    gamma = np.linspace(0.0, 2.0 * math.pi, 1440, endpoint=False)
    prof = d.cam.profile(gamma)
    r_min = d.min_profile_radius
    hole_r = 0.5 * s.fixing_hole_diameter
    # the housing carries the cam: its bore clears the turning planet shaft by 1 mm radially
    cam_bore = run_bore_d + 2.0
    r_bolt = 0.5 * (0.5 * cam_bore + r_min)
    if r_bolt - hole_r - 0.5 * cam_bore < 2.0 or r_min - r_bolt - hole_r < 2.0:
        raise ConfigError(f"{KEY}.base_radius", s.base_radius,
                          f"a cam with room for its bore ({cam_bore:g} mm) and fixing holes "
                          f"({s.fixing_hole_diameter:g} mm): smallest profile radius {r_min:.2f} mm")
    holes = [hole((r_bolt * math.cos(a), r_bolt * math.sin(a)), s.fixing_hole_diameter)
             for a in np.radians([90.0, 210.0, 330.0])]
    cam_sec = g2.polygon(prof[::-1]) - hole((0.0, 0.0), cam_bore) - g2.union(holes)
    circles = [(0.0, 0.0, 0.5 * cam_bore)] + [(r_bolt * math.cos(a), r_bolt * math.sin(a), hole_r)
                                              for a in np.radians([90.0, 210.0, 330.0])]
    return Part("planter.cam", (Prism(Profile.of(cam_sec, circles), 0.0, s.cam_thickness),),
                plate=True, note="plate cam, fixed to the housing, coaxial with the planet",
                role=ROLES["planter.cam"], color=(200, 120, 40, 255), reference=(d.pitch_curve,),
                quantity=BEAKS)


def _follower_parts(d: DuckbillDesign) -> list[Part]:
    """The oscillating follower lever (pivot and roller axle bores) and its roller."""
    s = d.spec
    pin = 0.5 * s.pin_diameter
    run, fix = fits(d)["running"], fits(d)["fixed"]
    # the lever turns on its pivot pin (held in the arm) and holds the roller's axle
    # and holds the drive's horn pin in a lobe beside the pivot
    lobe, horn_hole, horn_circle = drive.lever_lobe(d)
    lever = g2.union([g2.hull_circles([(0.0, 0.0), (s.lever_length, 0.0)],
                                      [0.5 * s.lever_width] * 2), lobe]) - \
        hole((0.0, 0.0), run.hole_diameter) - hole((s.lever_length, 0.0), fix.hole_diameter) - \
        horn_hole
    if s.roller_radius <= pin + 1.5:
        raise ConfigError(f"{KEY}.roller_radius", s.roller_radius,
                          f"> pin_diameter / 2 + 1.5 mm ({pin + 1.5:g} mm) to carry its axle")
    # the running surface: a circle to ROLLER_TOLERANCE (a polygon of 0.05 mm chords made
    # the lever jitter 0.1 deg as it rolled over the corners)
    roller = g2.circle((0.0, 0.0), s.roller_radius, ROLLER_TOLERANCE) - \
        hole((0.0, 0.0), run.hole_diameter)
    lever_holes = ((0.0, 0.0, 0.5 * run.hole_diameter),
                   (s.lever_length, 0.0, 0.5 * fix.hole_diameter), horn_circle)
    return [Part("planter.follower", (Prism(Profile.of(lever, lever_holes), 0.0,
                                            s.lever_thickness),),
                 plate=True, note="oscillating follower lever (pivot, roller axle, drive horn)",
                 role=ROLES["planter.follower"], color=(90, 90, 200, 255), quantity=BEAKS),
            # in the cam's plane, clear of the housing plate by the layer gap
            Part("planter.roller", (Prism(Profile.of(roller, ((0.0, 0.0, 0.5 * run.hole_diameter),
                                                              (0.0, 0.0, s.roller_radius))),
                                          0.0, s.cam_thickness - LAYER_GAP),),
                 plate=True, note="cam roller", role=ROLES["planter.roller"],
                 color=(60, 60, 60, 255), quantity=BEAKS)]


#: The fixing plates' thickness (mm).
PLATE_THICKNESS = 4.0
#: Chord tolerance of the roller's running surface (mm).
ROLLER_TOLERANCE = 0.002


def pin_spans(z: dict) -> dict:
    """z ranges of the follower's pivot pin (the lever's layer through the arms) and the
    roller's axle (the roller's and the lever's layers)."""
    arm_top = max(v[1] for k, v in z.items() if k.startswith("arm"))
    return {"pivot_pin": (z["lever"][0], arm_top), "roller_axle": (z["roller"][0], z["lever"][1])}


def _pin_parts(d: DuckbillDesign, z: dict) -> list[Part]:
    """The follower's pivot pin and the roller's axle: ISO 2338 parallel pins held by circlips."""
    fit = fits(d)["fixed"]
    sec = Profile.of(pin_section((0.0, 0.0), fit.pin_diameter))
    out = []
    for name, note in (("pivot_pin", "follower pivot"), ("roller_axle", "roller axle")):
        z0, z1 = pin_spans(z)[name]
        out.append(Part(f"planter.{name}", (Prism(sec, 0.0, z1 - z0),), plate=False,
                        note=f"{note}: ISO 2338 {fit.nominal:g} {fit.pin_class} parallel pin, "
                             f"circlips; fits {fits(d)['running'].label}, {fit.label}",
                        role=ROLES[f"planter.{name}"], color=(60, 60, 60, 255), quantity=BEAKS))
    return out


#: Axial play at each end of the return spring's body between the lever and the arm (mm).
SPRING_END_GAP = 0.5


def spring_room(spring) -> float:
    """Axial room the return spring takes between the lever and the arm (mm): its
    close-wound body (``spring``: linkage.duckbill_spring.TorsionSpring, or None: 0) and
    :data:`SPRING_END_GAP` at each end, rounded up to 0.1 mm (a workshop's spacer)."""
    if spring is None:
        return 0.0
    return math.ceil(10.0 * (spring.body_length + 2.0 * SPRING_END_GAP) - 1e-9) / 10.0


def _spring_part(spring) -> Part:
    """The torsion spring's close-wound body on the follower's pivot pin: the tube the coil
    fills (wire outside and inside diameters at the free state, its body length).  Its two
    legs (one on the lever, one on the arm) are in the note, not in the solid."""
    D, d = spring.mean_diameter, spring.wire
    tol = 0.01
    tube = g2.circle((0.0, 0.0), 0.5 * (D + d), tol) - g2.circle((0.0, 0.0), 0.5 * (D - d), tol)
    rate = spring.rate * math.pi / 180.0
    return Part("planter.return_spring",
                (Prism(Profile.of(tube, ((0.0, 0.0, 0.5 * (D - d)), (0.0, 0.0, 0.5 * (D + d)))),
                       0.0, spring.body_length),),
                plate=False,
                note=f"helical torsion spring (music wire EN 10270-1 SH): wire {d:g} mm, mean "
                     f"diameter {D:.3f} mm, {spring.body_turns:.2f} body turns, close wound "
                     f"{spring.body_length:.2f} mm, legs {spring.leg_length:g} mm (one on the "
                     f"lever, one on the arm, not in the solid), rate {rate:.4f} N mm/deg, "
                     f"wound {math.degrees(spring.preload_angle):g} deg closed; on the follower "
                     f"pivot pin (inside {spring.inner_diameter_wound:.2f} mm wound up)",
                role=ROLES["planter.return_spring"], color=(170, 170, 40, 255), quantity=BEAKS)


def _jaw_parts(d: DuckbillDesign, depth: float) -> list[Part]:
    """Both jaws (bent sheet, sharp corners: the bent STL's mould lines): the face over the
    depth, its ends less the reliefs over :func:`export.parts.jaws.relief_depth`, flanges
    at both ends."""
    t = d.jaws.thickness
    zr = relief_depth(t)
    back = Profile.of(_flange_section(d, horn=True), _flange_circles(d, horn=True))
    flange = Profile.of(_flange_section(d), _flange_circles(d))
    strip = Profile.of(_strip_section(d))
    cut = Profile.of(_strip_section(d, relieved=True))       # the face beside its reliefs
    return [Part(name, (Prism(ct, 0.0, zr, "face relieved"), Prism(st, zr, depth - zr, "face"),
                        Prism(ct, depth - zr, depth, "face relieved"),
                        Prism(bk, 0.0, t, "back flange"),
                        Prism(fl, depth - t, depth, "front flange")), plate=False,
                 note=f"sheet {t:g} mm, bent; flat pattern with bend lines on layer BEND, "
                      f"bend reliefs {t:g} x {zr:g} mm; the back flange carries the drive's "
                      f"horn pin hole",
                 role=ROLES[name], color=(80, 170, 90, 255), quantity=BEAKS)
            for name, bk, fl, st, ct in (("planter.jaw_left", back, flange, strip, cut),
                                         ("planter.jaw_right", mirror_x(back), mirror_x(flange),
                                          mirror_x(strip), mirror_x(cut)))]


def _hinge_parts(d: DuckbillDesign, depth: float, plate_thickness: float) -> list[Part]:
    """The hinge pin and the fixing plate (one each side of the jaws), beak frame."""
    s, j = d.spec, d.jaws
    pin = 0.5 * s.pin_diameter
    fix = fits(d)["fixed"]
    pin_sec = pin_section((0.0, 0.0), fix.pin_diameter)
    e, H = j.hinge
    top, low = bolt_centres(d)
    hull_c, hull_r = [(e, H), (-e, H), top], [pin + 6.0, pin + 6.0, pin + 8.0]
    pins = g2.union([hole((e, H), fix.hole_diameter), hole((-e, H), fix.hole_diameter)])
    plate = g2.hull_circles(hull_c, hull_r) - pins - \
        hole(top, s.fixing_hole_diameter) - hole(low, s.fixing_hole_diameter)
    # the back plate guides the drive's yoke and lets the jaw horn pins through; its screws
    # come from the arm's front face into tapped holes (no head in the yoke's layer)
    grow, cuts = drive.plate_features(d)
    tap = drive.TAP_DRILL_M5
    back = g2.hull_circles(hull_c + [c for c, _ in grow], hull_r + [r for _, r in grow]) - \
        pins - hole(top, tap) - hole(low, tap) - cuts
    # a stub pin through each fixing plate and the jaw's flange beside it: a pin across the
    # whole beak would stand in the pot's path (the hinges are 24.5 mm apart, the pot 30 mm)
    return [Part("planter.hinge_pin", (Prism(Profile.of(pin_sec), -plate_thickness,
                                             d.jaws.thickness + 1.0),),
                 plate=False, note=f"stub hinge pin through a fixing plate and a jaw flange: "
                                   f"ISO 2338 {fix.nominal:g} {fix.pin_class}, circlip; fits "
                                   f"{fits(d)['running'].label} (jaws), {fix.label} (plates)",
                 role=ROLES["planter.hinge_pin"], color=(60, 60, 60, 255), quantity=4 * BEAKS),
            Part("planter.fixing_plate", (Prism(Profile.of(plate, (
                (e, H, 0.5 * fix.hole_diameter), (-e, H, 0.5 * fix.hole_diameter),
                (*top, 0.5 * s.fixing_hole_diameter), (*low, 0.5 * s.fixing_hole_diameter))),
                0.0, plate_thickness),),
                 plate=True, note=f"beak fixing plate, front: hinge pin holes, two "
                                  f"{s.fixing_hole_diameter:g} mm holes (ISO 273 medium for M5)",
                 role=ROLES["planter.fixing_plate"], color=(120, 120, 130, 255),
                 quantity=BEAKS),
            Part("planter.fixing_plate_back", (Prism(Profile.of(back, (
                (e, H, 0.5 * fix.hole_diameter), (-e, H, 0.5 * fix.hole_diameter),
                (*top, 0.5 * tap), (*low, 0.5 * tap))), 0.0, plate_thickness),),
                 plate=True, note=f"beak fixing plate, back (on the arm): hinge pin holes, two "
                                  f"ISO 4762 M5 x 12 screws from the arm's front face into "
                                  f"tapped M5 holes (tap drill {tap:g} mm, ISO 2306), the "
                                  f"yoke's two guide slots and the jaw horn pins' arc slots "
                                  f"({drive.ARC_SLOT_PLAY:g} mm play)",
                 role=ROLES["planter.fixing_plate_back"], color=(120, 120, 130, 255),
                 quantity=BEAKS)]


def duckbill_parts(d: DuckbillDesign, run_bore_d: float, depth: float, material, z: dict,
                   plate_thickness: float = PLATE_THICKNESS, spring=None) -> list[Part]:
    """The duckbill's parts (one of each shape; its ``quantity`` says how many).

    ``material``: part role (:data:`ROLES`) -> material name, e.g. ``PlanterParts.material``;
    ``spring``: the return spring (linkage.duckbill_spring.TorsionSpring), None for none.
    """
    parts = ([_cam_part(d, run_bore_d)] + _follower_parts(d) + _jaw_parts(d, depth)
             + _hinge_parts(d, depth, plate_thickness) + _pin_parts(d, z)
             + ([_spring_part(spring)] if spring is not None else [])
             + drive.drive_parts(d, z, plate_thickness, d.jaws.thickness))
    return [replace(p, material=material(p.role)) for p in parts]


# ------------------------------------------------------------------------------ in the machine
#: Axial gap between the duckbill's layers (mm): cam face to lever, housing plate to roller.
LAYER_GAP = 1.0


def duckbill_stack(spec) -> float:
    """Axial room the cam and lever take between the housing front plate and the arms (mm)."""
    return spec.cam_thickness + LAYER_GAP + spec.lever_thickness


def duckbill_layers(H: float, spec, spring=None) -> dict:
    """z ranges: cam on the housing front plate (z = H), roller in its plane, lever in front,
    and the return spring's body (``spring``, when given) on the pivot pin in front of the
    lever, :data:`SPRING_END_GAP` clear of it and of the arm."""
    c1 = H + spec.cam_thickness
    lever = (c1 + LAYER_GAP, c1 + LAYER_GAP + spec.lever_thickness)
    out = {"cam": (H, c1), "roller": (H + LAYER_GAP, c1), "lever": lever}
    if spring is not None:
        out["spring"] = (lever[1] + SPRING_END_GAP, lever[1] + SPRING_END_GAP + spring.body_length)
    return out


def model_parts(shapes, z: dict) -> list[Part]:
    """Posed instances of the duckbill's ``shapes`` (:func:`duckbill_parts`) for the
    assembly and the sweep, per branch k = 1, 2.

    The shapes' files are written once by the duckbill parts stage, so these carry
    ``files = False`` and the ``shape`` they are.
    """
    shapes = {p.name: p for p in shapes}
    spans = pin_spans(z)
    out = []
    for k in (1, 2):
        b0, b1 = z[f"beak{k}"]
        # the front stubs: the same pin the other way round, from the front plate's face in
        front = b1 + PLATE_THICKNESS - shapes["planter.hinge_pin"].prisms[0].z1
        for name, shape, z0 in (
                ("cam", "cam", z["cam"][0]), ("roller", "roller", z["roller"][0]),
                ("follower", "follower", z["lever"][0]), ("jaw_left", "jaw_left", b0),
                ("jaw_right", "jaw_right", b0), ("pivot_pin", "pivot_pin", spans["pivot_pin"][0]),
                ("roller_axle", "roller_axle", spans["roller_axle"][0]),
                ("hinge_pin_left_back", "hinge_pin", b0), ("hinge_pin_right_back", "hinge_pin", b0),
                ("hinge_pin_left_front", "hinge_pin", front), ("hinge_pin_right_front", "hinge_pin", front),
                ("fixing_plate_back", "fixing_plate_back", b0 - PLATE_THICKNESS),
                ("fixing_plate_front", "fixing_plate", b1),
                ("return_spring", "return_spring", z.get("spring", (0.0,))[0]),
                *drive.drive_instances(shapes, z, k)):
            if shape == "return_spring" and f"planter.{shape}" not in shapes:
                continue                                # no spring designed (no [machine])
            src = shapes[f"planter.{shape}"]
            prisms = tuple(Prism(p.profile, p.z0 + z0, p.z1 + z0, p.label) for p in src.prisms)
            out.append(Part(f"planter.{name}{k}", prisms, plate=src.plate, material=src.material,
                            note=src.note + f" (branch {k})", color=src.color, role=src.role,
                            files=False, shape=src.name))
    return out


def duckbill_transforms(model, law, chi1, chi2, p1, p2, carrier) -> dict:
    """Transforms (K, 3, 3) of the duckbill instances; jaws at their opening for each pose."""
    d = model.duckbill
    cfg = model.cfg
    design, case = cfg.design, cfg.case
    A0 = np.asarray(model.A0)
    a = model.dims.a
    out = {}
    rel = math.radians(design.psi_b - design.psi_a)
    e, Hh = d.jaws.hinge
    beak_rot = math.radians(case.beak.attitude - design.psi_b) + 0.5 * math.pi   # ex in arm frame
    for k, chi, p, off, extra in ((1, chi1, p1, 2 * a, 0.0), (2, chi2, p2, -2 * a, math.pi)):
        cam_gamma = law.beta(chi)
        alpha, _, _ = d.cam.follower(cam_gamma)
        delta = d.drive.jaw_angle(alpha)[0]
        centre = A0 + off * np.stack([np.cos(carrier), np.sin(carrier)], axis=-1)
        out[f"planter.cam{k}"] = rigid(carrier + rel + extra, centre[:, 0], centre[:, 1])
        T_arm = rigid(p.arm_angle[0], p.planet[0, :, 0], p.planet[0, :, 1])
        P = np.asarray(d.cam.pivot)
        C = d.cam.roller_centre(alpha)
        out[f"planter.follower{k}"] = T_arm @ rigid(alpha, np.full_like(alpha, P[0]),
                                                    np.full_like(alpha, P[1]))
        out[f"planter.roller{k}"] = T_arm @ rigid(alpha, C[:, 0], C[:, 1])
        T_beak = T_arm @ rigid(np.full_like(alpha, beak_rot), np.full_like(alpha, design.L2),
                               np.zeros_like(alpha))
        # held in the arm: it does not turn with the lever
        out[f"planter.pivot_pin{k}"] = T_arm @ rigid(np.zeros_like(alpha), np.full_like(alpha, P[0]),
                                                     np.full_like(alpha, P[1]))
        out[f"planter.roller_axle{k}"] = out[f"planter.roller{k}"]
        out[f"planter.return_spring{k}"] = out[f"planter.pivot_pin{k}"]   # its body on the pin
        out[f"planter.fixing_plate_back{k}"] = out[f"planter.fixing_plate_front{k}"] = T_beak
        for name, sgn in (("jaw_left", 1.0), ("jaw_right", -1.0)):
            turn = rigid_about(sgn * delta, (sgn * e, Hh))      # the jaw about its hinge
            out[f"planter.{name}{k}"] = T_beak @ turn
            side = name.split("_")[1]
            at = T_beak @ rigid(np.zeros_like(alpha), np.full_like(alpha, sgn * e),
                                np.full_like(alpha, Hh))
            out[f"planter.hinge_pin_{side}_back{k}"] = out[f"planter.hinge_pin_{side}_front{k}"] = at
        out.update(drive.drive_transforms(d, alpha, T_arm, k))
    return out


#: Pairs of duckbill instances joined by design (never swept), per branch.
def duckbill_joins() -> dict:
    j = {}
    for k in (1, 2):
        j[("planter.housing", f"planter.cam{k}")] = "cam bolted to the housing front plate"
        j[(f"planter.cam{k}", f"planter.roller{k}")] = \
            "roller rides on the cam (contact verified by the independent contact check)"
        j[(f"planter.follower{k}", f"planter.roller{k}")] = "roller beside its lever, on one axle"
        run, fix = "running fit E8/m6", "held, fit H7/m6"
        j[(f"planter.arm{k}", f"planter.pivot_pin{k}")] = f"follower pivot pin in the arm ({fix})"
        j[(f"planter.follower{k}", f"planter.pivot_pin{k}")] = f"lever turns on its pivot pin ({run})"
        j[(f"planter.follower{k}", f"planter.roller_axle{k}")] = f"roller axle in the lever ({fix})"
        j[(f"planter.roller{k}", f"planter.roller_axle{k}")] = f"roller turns on its axle ({run})"
        j[(f"planter.arm{k}", f"planter.fixing_plate_back{k}")] = \
            "fixing plate bolted to the arm's back face (2 x ISO 4762 M5)"
        for side in ("left", "right"):
            for plate in ("back", "front"):
                pin = f"planter.hinge_pin_{side}_{plate}{k}"
                j[(f"planter.jaw_{side}{k}", pin)] = f"jaw turns on its hinge pin ({run})"
                j[(f"planter.fixing_plate_{plate}{k}", pin)] = f"hinge pin held in the plate ({fix})"
                j[(f"planter.fixing_plate_{plate}{k}", f"planter.jaw_{side}{k}")] = \
                    "jaw flange turns against the fixing plate's face (the hinge)"
        j.update(drive.drive_joins(k))
    return j
