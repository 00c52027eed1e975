"""The duckbill drive's parts (SPEC §1b): push rod, yoke, two links, their pins, and the
features the drive cuts into the follower lever, the jaws' back flanges and the back fixing
plate.  The kinematics are :mod:`linkage.duckbill_drive`'s; the poses are
:func:`linkage.duckbill_poses.drive_poses` (the one description of where each body is).

Layout (arm frame, z the planter's axis; seed figures in brackets):

- the follower's *horn pin* is held in a lobe of the lever, ``r1`` from its pivot, and
  reaches back out of the lever's layer into the *rod*'s layer behind it (the cam's plane,
  clear of the cam's profile radially [3.0 mm]): the pivot pin and the return spring are in
  front of the lever, so nothing else crosses the rod's eye;
- the *yoke* slides on the beak axis in the layer right behind the back fixing plate, on
  two *guide studs* (held in the yoke) running in two straight slots of the plate; it holds
  the rod pin and the two link pins;
- the *links* lie behind the yoke; each holds a *jaw horn pin* that turns in the jaw's back
  flange and passes the back fixing plate through an arc slot round the hinge.

Every pin is an ISO 2338 parallel pin of ``[planter.duckbill.drive] pin_diameter`` mm (seed 4),
m6, held H7 in one part and
running E8 in the other (:mod:`export.parts.joints`); circlips retain them (not drawn).  The
bolts of the back fixing plate become screws from the arm's front face into tapped M5 holes
of the plate, so no screw head stands in the yoke's layer.
"""
from __future__ import annotations

import math

import numpy as np

from export.parts import geometry as g2
from export.parts.geometry import Part, Prism, Profile, rigid
from export.parts.joints import Fit, hole, pin_section
from geargen.errors import ConfigError
from geargen import solid_kernel as kernel
from linkage.duckbill import DuckbillDesign
from linkage.duckbill_poses import GUIDE_STUDS, drive_poses, yoke_pins

#: Radial play of a jaw horn pin in the back fixing plate's arc slot, each side (mm).
ARC_SLOT_PLAY = 0.5
#: Axial gap between the drive's layers, and between them and their neighbours (mm).
DRIVE_GAP = 1.0
#: How far a pin stands out of the part that turns on it, for a circlip (DIN 6799 E-clip
#: groove and clip on a 4 mm pin: about 1.5 mm).
CLIP_ROOM = 1.5
#: Least web (mm) left between two holes of a drive part or round a hole in a bar.
MIN_WEB = 1.0
#: Tap drill of the back fixing plate's M5 screw holes (ISO 2306, M5 x 0.8: 4.2 mm).
TAP_DRILL_M5 = 4.2
#: Material role of each drive part (``[parts.planter.materials]``).
ROLES = {"planter.push_rod": "follower", "planter.yoke": "follower", "planter.link": "follower",
         "planter.horn_pin": "hinge_pin", "planter.rod_pin": "hinge_pin",
         "planter.link_pin": "hinge_pin", "planter.guide_stud": "hinge_pin",
         "planter.jaw_horn_pin": "hinge_pin"}


def drive_fits(d: DuckbillDesign) -> dict:
    """The fits of the drive's pins (``[planter.duckbill.drive] pin_diameter``)."""
    n = d.spec.drive.pin_diameter
    return {"running": Fit(n, "running"), "fixed": Fit(n, "fixed")}


def follower_horn(d: DuckbillDesign) -> tuple[float, float]:
    """The horn pin's centre in the follower lever's frame (x towards the roller)."""
    dv = d.drive
    return (dv.r1 * math.cos(float(dv.horn_offset)), dv.r1 * math.sin(float(dv.horn_offset)))


def jaw_horn(d: DuckbillDesign) -> tuple[float, float]:
    """The left jaw's horn pin centre, beak frame, jaws closed."""
    dv = d.drive
    e, H = d.jaws.hinge
    return (e + dv.r2 * math.cos(float(dv.phi0)), H + dv.r2 * math.sin(float(dv.phi0)))


def strokes(d: DuckbillDesign, samples: int = 721) -> tuple[tuple[float, float], tuple[float, float]]:
    """((y_lo, y_hi) of the yoke's rod pin on the beak axis, (delta_lo, delta_hi) of the jaw
    angle, rad) over the cam's whole swing (base circle to full lift)."""
    dv = d.drive
    alpha = d.cam.alpha_closed - d.cam.program.lift * np.linspace(0.0, 1.0, samples)
    y = dv.yoke(alpha)[0]
    delta = dv.jaw_angle(alpha)[0]
    return (float(y.min()), float(y.max())), (float(delta.min()), float(delta.max()))


def drive_layers(z: dict, plate_thickness: float, bar_thickness: float) -> dict:
    """z ranges of the drive's layers for branch 1 and 2: the links right behind the back
    fixing plate (their jaw horn pins the shortest reach to the flanges), the yoke behind
    them, the rod behind the follower lever and the yoke: each pin reaches from the part that
    holds it to the next layer only, so its bending arm is a layer's gap and half a bar."""
    out = {}
    t, g = bar_thickness, DRIVE_GAP
    for k in (1, 2):
        top = z[f"beak{k}"][0] - plate_thickness - g
        out[f"links{k}"] = (top - t, top)
        out[f"yoke{k}"] = (top - 2.0 * t - g, top - t - g)
    # the rod's eye lies over the lever's horn and over the yoke's rod pin: behind both
    top = min(z["lever"][0], out["yoke1"][0], out["yoke2"][0]) - g
    out["rod"] = (top - t, top)
    return out


def drive_room(bar_thickness: float, plate_thickness: float) -> float:
    """Axial room (mm) the drive needs from the housing's front face to the beak's back face:
    a layer gap, the pins' circlip room behind the rod, the rod, yoke and links with a gap
    after each, the back fixing plate (:func:`drive_layers`)."""
    return 4.0 * DRIVE_GAP + CLIP_ROOM + 3.0 * bar_thickness + plate_thickness


def lever_lobe(d: DuckbillDesign):
    """(material, hole, circle) the horn adds to the follower lever (lever frame)."""
    c = follower_horn(d)
    w = d.spec.drive.bar_width
    lobe = g2.hull_circles([(0.0, 0.0), c], [0.5 * d.spec.lever_width, 0.5 * w])
    fix = drive_fits(d)["fixed"]
    return lobe, hole(c, fix.hole_diameter), (*c, 0.5 * fix.hole_diameter)


def flange_horn(d: DuckbillDesign, to_uv):
    """(ear, hole, circle) of the horn on the left jaw's back flange: ``to_uv`` maps a beak
    point to the flange's own frame; the circle is in the beak frame."""
    c = jaw_horn(d)
    run = drive_fits(d)["running"]
    w = d.spec.drive.bar_width
    hinge, horn = to_uv(d.jaws.hinge), to_uv(c)
    ear = g2.hull_circles([hinge, horn], [0.5 * d.spec.pin_diameter + 4.0, 0.5 * w])
    return ear, hole(horn, run.hole_diameter), (*c, 0.5 * run.hole_diameter)


def _arc_slot(centre, radius: float, a0: float, a1: float, width: float):
    """A slot of ``width`` along the arc of ``radius`` about ``centre`` from angle a0 to a1,
    round ends; drawn at least its width (inner vertices on their circle, outer ones
    outside theirs)."""
    n = max(8, int(math.ceil(abs(a1 - a0) / math.radians(1.0))))
    t = np.linspace(a0, a1, n + 1)
    step = abs(a1 - a0) / n
    ro, ri = (radius + 0.5 * width) / math.cos(0.5 * step), radius - 0.5 * width
    u = np.column_stack([np.cos(t), np.sin(t)])
    ring = np.vstack([ri * u, ro * u[::-1]]) + np.asarray(centre, float)
    ends = [hole(np.asarray(centre) + radius * np.array([math.cos(a), math.sin(a)]), width)
            for a in (a0, a1)]
    return g2.union([g2.polygon(ring)] + ends)


def plate_features(d: DuckbillDesign) -> tuple[list, object]:
    """What the drive adds to the back fixing plate (beak frame): (hull circles [(c, r)],
    cut region): the guide studs' two straight slots and the jaw horn pins' two arc slots."""
    (y0, y1), (d0, d1) = strokes(d)
    run = drive_fits(d)["running"]
    cuts, grow = [], []
    for gx, gy in GUIDE_STUDS.values():
        a, b = (gx, y0 + gy), (gx, y1 + gy)
        cuts.append(kernel.hull_sections([hole(a, run.hole_diameter), hole(b, run.hole_diameter)]))
        grow += [(a, 0.5 * run.hole_diameter + 3.0), (b, 0.5 * run.hole_diameter + 3.0)]
    e, H = d.jaws.hinge
    dv = d.drive
    width = d.spec.drive.pin_diameter + 2.0 * ARC_SLOT_PLAY
    pad = ARC_SLOT_PLAY / dv.r2               # the slot's ends clear the pin by the play too
    phi = (float(dv.phi0) + d0 - pad, float(dv.phi0) + d1 + pad)
    cuts.append(_arc_slot((e, H), dv.r2, *phi, width))
    cuts.append(_arc_slot((-e, H), dv.r2, math.pi - phi[1], math.pi - phi[0], width))
    return grow, g2.union(cuts)


def _bar(length: float, w: float, hole_a: float, hole_b: float):
    sec = g2.hull_circles([(0.0, 0.0), (length, 0.0)], [0.5 * w] * 2) - \
        hole((0.0, 0.0), hole_a) - hole((length, 0.0), hole_b)
    return Profile.of(sec, ((0.0, 0.0, 0.5 * hole_a), (length, 0.0, 0.5 * hole_b)))


def drive_spans(z: dict, k: int, flange_t: float) -> dict:
    """(z0, z1) of each of branch ``k``'s drive instances (:func:`drive_layers`' ``z``; the
    jaws' sheet ``flange_t``): the bars in their layers; each pin from the part that holds it
    to the part that turns on it, standing :data:`CLIP_ROOM` out of it for its circlip where
    nothing else keeps that part on."""
    yk, lk, rod = z[f"yoke{k}"], z[f"links{k}"], z["rod"]
    b0, lever1 = z[f"beak{k}"][0], z["lever"][1]
    out = {"push_rod": rod, "yoke": yk, "link_left": lk, "link_right": lk,
           # the horn pin stops short of the lever's front face, where the spring starts
           "horn_pin": (rod[0] - CLIP_ROOM, lever1 - 0.5 * DRIVE_GAP),
           "rod_pin": (rod[0] - CLIP_ROOM, yk[1])}
    for side in ("left", "right"):
        out[f"link_pin_{side}"] = (yk[0], lk[1])        # the back fixing plate keeps the link on
        out[f"guide_stud_{side}"] = (yk[0], b0 - DRIVE_GAP)        # short of the arm's face
        out[f"jaw_horn_pin_{side}"] = (lk[0], b0 + flange_t + 1.0)
    return out


def pin_arms(z: dict, flange_t: float) -> dict:
    """The drive's pins' longest bending arms (mm) per joint of
    :data:`linkage.duckbill_spring.DRIVE_JOINTS`: from the face of the part that holds a pin
    to the middle of the part that turns on it (branch 1; both branches' layers are alike)."""
    yk, lk, rod = z["yoke1"], z["links1"], z["rod"]
    mid = lambda r: 0.5 * (r[0] + r[1])                                    # noqa: E731
    flange = z["beak1"][0] + 0.5 * flange_t
    return {"push rod pins": max(z["lever"][0] - mid(rod), yk[0] - mid(rod)),
            "link pins": max(mid(lk) - yk[1], flange - lk[1])}


#: Each drive instance's shape (one file each).
SHAPES = {"push_rod": "push_rod", "yoke": "yoke", "link_left": "link", "link_right": "link",
          "horn_pin": "horn_pin", "rod_pin": "rod_pin",
          **{f"{p}_{s}": p for s in ("left", "right")
             for p in ("link_pin", "guide_stud", "jaw_horn_pin")}}
NOTES = {"horn_pin": "follower horn: held in the lever, the rod turns on it",
         "rod_pin": "rod pin: held in the yoke, the rod turns on it",
         "link_pin": "link pin: held in the yoke, the link turns on it (the back fixing plate "
                     "keeps the link on)",
         "guide_stud": "guide stud: held in the yoke, slides in the back fixing plate's "
                       "straight slot",
         "jaw_horn_pin": "jaw horn pin: held in the link, turns in the jaw's back flange, "
                         "through the back fixing plate's arc slot"}


def drive_parts(d: DuckbillDesign, z: dict, plate_thickness: float, flange_t: float) -> list[Part]:
    """The drive's shapes: rod, yoke, link (two per beak) and its five pins (their lengths
    from the layers ``z``, :func:`drive_layers`)."""
    dv, s = d.drive, d.spec.drive
    w, t = s.bar_width, s.bar_thickness
    run, fix = drive_fits(d)["running"], drive_fits(d)["fixed"]
    key = "planter.duckbill.drive"
    pivot = Fit(d.spec.pin_diameter, "running").hole_diameter
    web = dv.r1 - 0.5 * pivot - 0.5 * fix.hole_diameter
    if web < MIN_WEB:
        raise ConfigError(f"{key}.pin_diameter", s.pin_diameter,
                          f"a horn pin that leaves {MIN_WEB:g} mm of lever beside the pivot's hole "
                          f"(the horn is {dv.r1:g} mm from it: <= "
                          f"{2.0 * (dv.r1 - 0.5 * pivot - MIN_WEB):.2f} mm)")
    if 0.5 * (w - run.hole_diameter) < MIN_WEB:
        raise ConfigError(f"{key}.bar_width", w, f"bars that leave {MIN_WEB:g} mm round their "
                          f"{s.pin_diameter:g} mm pins' holes: >= {run.hole_diameter + 2 * MIN_WEB:.2f} mm")
    pins = yoke_pins(d)
    yoke = g2.hull_circles(list(pins.values()), [0.5 * w] * len(pins)) - \
        g2.union([hole(c, fix.hole_diameter) for c in pins.values()])
    yoke_p = Profile.of(yoke, tuple((*c, 0.5 * fix.hole_diameter) for c in pins.values()))
    spans = drive_spans(z, 1, flange_t)
    sec = Profile.of(pin_section((0.0, 0.0), fix.pin_diameter))
    count = {"horn_pin": 1, "rod_pin": 1, "link_pin": 2, "guide_stud": 2, "jaw_horn_pin": 2}
    std = f"ISO 2338 {fix.nominal:g} {fix.pin_class} parallel pin, circlips; fits {run.label}, {fix.label}"
    out = [Part("planter.push_rod", (Prism(_bar(float(dv.rod), w, run.hole_diameter,
                                                run.hole_diameter), 0.0, t),), plate=True,
                note=f"push rod, follower horn to yoke: {float(dv.rod):.3f} mm between pins",
                role=ROLES["planter.push_rod"], color=(150, 90, 200, 255), quantity=2),
           Part("planter.yoke", (Prism(yoke_p, 0.0, t),), plate=True,
                note="yoke: rod pin, two link pins, two guide studs; slides on the beak axis",
                role=ROLES["planter.yoke"], color=(150, 90, 200, 255), quantity=2),
           Part("planter.link", (Prism(_bar(dv.link, w, run.hole_diameter, fix.hole_diameter),
                                       0.0, t),), plate=True,
                note=f"link, yoke to jaw horn: {dv.link:g} mm between pins",
                role=ROLES["planter.link"], color=(150, 90, 200, 255), quantity=4)]
    for name, note in NOTES.items():
        z0, z1 = spans[name if name in spans else f"{name}_left"]
        out.append(Part(f"planter.{name}", (Prism(sec, 0.0, z1 - z0),), plate=False,
                        note=f"{note}: {std}", role=ROLES[f"planter.{name}"],
                        color=(60, 60, 60, 255), quantity=2 * count[name]))
    return out


def drive_instances(shapes: dict, z: dict, k: int) -> list[tuple[str, str, float]]:
    """(instance, shape, z0) of branch ``k``'s drive parts.  ConfigError where a pin of
    branch k would need another length than its shape's (arms in two layers)."""
    spans = drive_spans(z, k, 0.0)
    out = []
    for name, shape in SHAPES.items():
        z0, z1 = spans[name]
        src = shapes[f"planter.{shape}"].prisms[0]
        if not name.startswith("jaw_horn_pin") and abs((z1 - z0) - (src.z1 - src.z0)) > 1e-9:
            raise ConfigError("parts.planter.arm_layers", "split",
                              '"same" with the duckbill\'s drive: its rod and pins are laid out '
                              "for both arms in one layer")
        out.append((name, shape, z0))
    return out


def drive_transforms(d: DuckbillDesign, alpha: np.ndarray, T_arm: np.ndarray, k: int) -> dict:
    """Transforms (K, 3, 3) of branch ``k``'s drive instances at lever angles ``alpha``
    (:func:`linkage.duckbill_poses.drive_poses` on the arm)."""
    return {f"planter.{name}{k}": T_arm @ rigid(p.theta, p.r[:, 0], p.r[:, 1])
            for name, p in drive_poses(d, alpha).items()}


def drive_joins(k: int) -> dict:
    """Pairs of branch ``k``'s drive instances joined by design, and why."""
    run, fix = "running fit E8/m6", "held, fit H7/m6"
    j = {(f"planter.follower{k}", f"planter.horn_pin{k}"): f"horn pin held in the lever ({fix})",
         (f"planter.push_rod{k}", f"planter.horn_pin{k}"): f"rod turns on the horn pin ({run})",
         (f"planter.push_rod{k}", f"planter.rod_pin{k}"): f"rod turns on the rod pin ({run})",
         (f"planter.yoke{k}", f"planter.rod_pin{k}"): f"rod pin held in the yoke ({fix})"}
    for side in ("left", "right"):
        j[(f"planter.yoke{k}", f"planter.link_pin_{side}{k}")] = f"link pin held in the yoke ({fix})"
        j[(f"planter.link_{side}{k}", f"planter.link_pin_{side}{k}")] = \
            f"link turns on its yoke pin ({run})"
        j[(f"planter.link_{side}{k}", f"planter.jaw_horn_pin_{side}{k}")] = \
            f"jaw horn pin held in the link ({fix})"
        j[(f"planter.jaw_{side}{k}", f"planter.jaw_horn_pin_{side}{k}")] = \
            f"jaw turns on its horn pin ({run})"
        j[(f"planter.yoke{k}", f"planter.guide_stud_{side}{k}")] = f"guide stud held in the yoke ({fix})"
        j[(f"planter.fixing_plate_back{k}", f"planter.guide_stud_{side}{k}")] = \
            f"guide stud slides in the plate's straight slot ({run} across it)"
    return j
