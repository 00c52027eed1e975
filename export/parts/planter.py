"""Part solids of the planetary non-circular gear planting mechanism (SPEC §1, §4).

Parts (ids ``planter.<name>``), each in its own frame:

======================  =================================================  =========
part                    frame origin / x axis                              moves as
======================  =================================================  =========
frame                   A0 / the sun's x axis (psi_a from +x)              fixed
housing                 A0 / along the carrier towards idler 1, planet 1   carrier
sun, idler1..2, planet  gear centre / the gear engine's body frame         gear
sun_shaft, *_shaft      shaft axis                                         its gear
arm1, arm2              planet centre / towards the beak tip (x = L2)      arm
cam1, cam2              planet centre / the cam frame (SPEC §1b)           housing
follower1, follower2    lever pivot / towards the roller                   its cam
roller1, roller2        roller axle                                        its lever
jaw_left1 .. right2     closed beak tip / beak frame (y up the axis)       jaw hinge
======================  =================================================  =========

The duckbill's shapes and poses are in :mod:`export.parts.duckbill`; the jaws
replace the solid beak wedge (closed, they are that wedge).

Layer stacking along z (mm, +z towards the viewer, the frame at the back)::

    frame plate      [-frame_gap - frame_thickness, -frame_gap]
    housing back     [0, t]                               t = plate_thickness
    gears            [t + g, t + g + face]                g = axial_gap
    housing wall     [t, t + 2g + face]
    housing front    [t + 2g + face, H]                   H = 2t + 2g + face
    cam, roller      [H, H + cam_thickness] (roller 1 mm off the housing plate)
    follower lever   [H + cam_thickness + 1, ... + lever_thickness]
    return spring    [lever top + 0.5, ... + body length] on the pivot pin (with a spring)
    arms             [H + S + max(arm_gap, spring room), ... + arm_thickness], S = the cam and
                     lever stack, the spring room its body + 0.5 mm each end (arm 2 one layer
                     further out with ``arm_layers = "split"``)
    beaks (jaws)     [arm z0 + beak_z_offset, ... + beak_depth]: from the arm's back face
                     forward (a negative ``beak_z_offset`` reaches back into the housing's
                     planes, where the beak would have to miss the housing in the plane)

Gears are cut by the gear engine (:func:`geargen.train.build_train`) with the
centre distance fixed at a = L1/2 (``size_mode = "keep-center"`` adjusts the
module).  ``gear_source = "pitch"`` extrudes the pitch curves instead, marked
as placeholders.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from export.parts import geometry as g2
from export.parts.assembly import SEEDLING, planter_cycle, planter_transforms
from export.parts.drive import drive_layers, drive_room
from export.parts.duckbill import (PLATE_THICKNESS, arm_holes, duckbill_joins, duckbill_layers,
                                   duckbill_parts, duckbill_stack, model_parts, spring_room)
from export.parts.geometry import Part, PartSet, Prism, Profile
from export.parts.joints import hole
from export.parts.config import CheckConfig, GearSettings, PlanterParts, gear_settings, parts_and_check
from geargen.errors import ConfigError
from geargen.gears import GearPair
from geargen.pitch import idler_pitch_curve, sun_pitch_curve, turn_samples
from geargen.errors import ConcavePitchCurveError
from geargen.train import PlanterTrain, build_train
from linkage.duckbill import DuckbillDesign
from linkage.duckbill_timing import plan_planting
from linkage.planter import DesignBatch, hinge_A0
from linkage.planter_config import PlanterConfig

COLORS = {"frame": (120, 120, 130, 255), "housing": (90, 140, 200, 160),
          "gear": (220, 170, 60, 255), "shaft": (60, 60, 60, 255),
          "arm": (200, 80, 60, 255), "beak": (80, 170, 90, 255), "seedling": (40, 160, 40, 255)}


@dataclass(frozen=True)
class PlanterDims:
    """Every derived dimension of the planter's parts (mm).

    Attributes
    ----------
    a : centre distance L1/2.
    module, teeth : of the gear pair (after sizing).
    r_tip_sun, r_tip_idler, r_root_min : gear tip radii (max) and smallest root radius.
    face, shaft_d, bore_d, arm_w, beak_depth : widths; bore_d is the keyed/clamped bore
        (= shaft), run_bore_d the housing's running bores (shaft + bore_clearance).
    z : dict of layer name -> (z0, z1).
    beak_local : (3, 2) beak wedge (tip, rear corners) in the arm frame.
    """

    a: float
    module: float
    teeth: int
    sizing: str
    r_tip_sun: float
    r_tip_idler: float
    r_root_min: float
    face: float
    shaft_d: float
    bore_d: float
    run_bore_d: float
    arm_w: float
    beak_depth: float
    frame_w: float
    z: dict[str, tuple[float, float]]
    beak_local: np.ndarray


#: The arm's rounded end stops this far above the beak's rear (mm): clear of the jaws' flanges.
ARM_END_CLEARANCE = 2.0

#: Pairs joined to each other (never swept) and why.
PLANTER_JOINS = {
    ("planter.frame", "planter.sun_shaft"): "shaft clamped in the frame",
    ("planter.housing", "planter.sun_shaft"): "housing turns on the sun shaft (bearing)",
    ("planter.housing", "planter.idler1_shaft"): "shaft in housing bearings",
    ("planter.housing", "planter.idler2_shaft"): "shaft in housing bearings",
    ("planter.housing", "planter.planet1_shaft"): "shaft in housing bearings",
    ("planter.housing", "planter.planet2_shaft"): "shaft in housing bearings",
    ("planter.sun", "planter.sun_shaft"): "gear keyed on its shaft",
    ("planter.idler1", "planter.idler1_shaft"): "gear keyed on its shaft",
    ("planter.idler2", "planter.idler2_shaft"): "gear keyed on its shaft",
    ("planter.planet1", "planter.planet1_shaft"): "gear keyed on its shaft",
    ("planter.planet2", "planter.planet2_shaft"): "gear keyed on its shaft",
    ("planter.arm1", "planter.planet1_shaft"): "arm clamped on the planet shaft",
    ("planter.arm2", "planter.planet2_shaft"): "arm clamped on the planet shaft",
}
PLANTER_JOINS.update(duckbill_joins())      # the duckbill's joined pairs
#: Gear pairs in mesh: checked in 2D by the gear engine, not as 3D solids.
PLANTER_MESHES = {
    ("planter.sun", "planter.idler1"): "in mesh (gear engine mesh check)",
    ("planter.sun", "planter.idler2"): "in mesh (gear engine mesh check)",
    ("planter.idler1", "planter.planet1"): "in mesh (gear engine mesh check)",
    ("planter.idler2", "planter.planet2"): "in mesh (gear engine mesh check)",
}


@dataclass(frozen=True)
class PlanterModel(PartSet):
    """The planter's parts, dimensions, gear pair and the config they came from
    (a :class:`export.parts.mechanism.Mechanism`)."""

    kind: ClassVar[str] = "planter"
    angle_label: ClassVar[str] = "carrier turn from target 1 (deg)"
    angle_title: ClassVar[str] = "carrier turn from target 1"

    cfg: PlanterConfig
    settings: PlanterParts
    gears: GearSettings
    dims: PlanterDims
    parts: tuple[Part, ...]
    pair: GearPair | None            # None for placeholder gears
    A0: tuple[float, float]
    train: PlanterTrain | None = None    # None for placeholder gears
    duckbill: DuckbillDesign | None = None  # cam, follower and jaws (SPEC §1b)
    duckbill_shapes: tuple[Part, ...] = ()  # the duckbill's parts, one of each shape (files)
    #: the return spring's design (linkage.duckbill_spring.DuckbillSpringResult) whose spring
    #: is a part of the model (export.pipeline.duckbill_spring.machine_spring), None without
    spring: object = None

    joins: ClassVar[dict[tuple[str, str], str]] = PLANTER_JOINS
    meshes: ClassVar[dict[tuple[str, str], str]] = PLANTER_MESHES
    #: the frame and the sun clamped in it on its shaft (the table above: "fixed")
    fixed: ClassVar[frozenset[str]] = frozenset({"planter.frame", "planter.sun",
                                                 "planter.sun_shaft"})
    #: the check object the interference sweep adds (:func:`seedling_part`), posed by
    #: :func:`export.parts.assembly.planter_transforms`
    seedling: ClassVar[str] = SEEDLING
    #: the parts that planted that seedling (beak 2's jaws): not swept against it, since beak 2
    #: against the seedling of beak 1 is the same geometry half a turn later
    planted_seedling: ClassVar[tuple[str, ...]] = ("planter.jaw_left2", "planter.jaw_right2")
    cycle = staticmethod(planter_cycle)
    transforms = planter_transforms

    @property
    def bodies(self) -> dict[str, str]:
        # linkage.planter_motions names each moving piece as the part is named here, without
        # the "planter." prefix (test_parts checks every one against the part's pose)
        return {n: n.removeprefix("planter.") for n in self.names if n not in self.fixed}

    def dimensions(self) -> dict:
        d = self.dims
        return {"center_distance": d.a, "module": d.module, "teeth": d.teeth,
                "gear_sizing": d.sizing, "gear_face": d.face,
                "shaft_diameter": d.shaft_d, "bore_diameter": d.bore_d,
                "running_bore_diameter": d.run_bore_d,
                "arm_width": d.arm_w, "beak_depth": d.beak_depth,
                "layers_z": {k: list(v) for k, v in d.z.items()},
                "A0": list(self.A0)}


def _gear_outlines(cfg: PlanterConfig, gs: GearSettings, source: str, train=None):
    """(sun body, idler body, train or None, module, teeth, sizing text) in body frames.

    The teeth come from the gear engine's five-gear train
    (:func:`geargen.train.build_train`, centre distance a = L1/2); ``train``, when
    given, is that train already cut (the build cuts it once and reuses it).
    """
    law = cfg.design.law()
    a = cfg.design.center_distance
    if source == "pitch":
        chi = turn_samples(720)
        sun = sun_pitch_curve(law, a, chi).xy
        idler = idler_pitch_curve(law, a, chi).xy * np.array([1.0, -1.0])
        return sun, idler[::-1], None, gs.module, 0, "placeholder: pitch curves (no teeth)"
    g = gs.config
    A0 = hinge_A0(DesignBatch.of(cfg.design), cfg.case.planting_point)[0]
    if train is not None:
        pair = train.pair
        return (pair.sun.body, pair.idler.body, train, pair.cutter.module, pair.teeth,
                pair.sizing.change)
    try:
        train = build_train(law, g.requested_center_distance(a), g.cutter(),
                            math.radians(cfg.design.psi_a), teeth=g.teeth,
                            size_mode=g.resolved_size_mode, origin=tuple(A0),
                            tolerance=g.tolerance, verify=False,
                            poses_per_pitch=g.verify_poses_per_pitch)
    except ConcavePitchCurveError as exc:
        raise ConfigError("planter.design", "phi/chi", f"convex pitch curves ({exc})") from None
    pair = train.pair
    return (pair.sun.body, pair.idler.body, train, pair.cutter.module, pair.teeth,
            pair.sizing.change)


def gear_shaft_face(pp: PlanterParts, gs: GearSettings, module: float, r_root: float):
    """(shaft = gear bore diameter, gear face width) in mm: the one place they are
    resolved, for the parts and for ``geargen gears`` on a planter config."""
    face = pp.gear_face if pp.gear_face is not None else (
        gs.face_width if gs.face_width is not None else round(8.0 * module, 1))
    shaft_d = pp.shaft_diameter if pp.shaft_diameter is not None else (
        gs.bore if gs.bore else float(max(4.0, math.floor(0.5 * r_root))))
    return shaft_d, face


def planter_gear_bore_face(config: dict, pair) -> tuple[float, float]:
    """Bore and face width of the planter's gears for a whole config (as the parts cut them)."""
    pp = parts_and_check(config)[0].planter
    r_root = float(min(np.hypot(*pair.sun.body.T).min(), np.hypot(*pair.idler.body.T).min()))
    return gear_shaft_face(pp, gear_settings(config), pair.cutter.module, r_root)


def planter_dims(cfg: PlanterConfig, pp: PlanterParts, gs: GearSettings, sun_body, idler_body,
                 module, teeth, sizing, spring=None) -> PlanterDims:
    """``spring``: the return spring (linkage.duckbill_spring.TorsionSpring) the layers make
    room for between the lever and the arm, None for none."""
    design, beak = cfg.design, cfg.case.beak
    a = design.center_distance
    r_sun = np.hypot(*sun_body.T)
    r_idl = np.hypot(*idler_body.T)
    r_root = float(min(r_sun.min(), r_idl.min()))
    chi = turn_samples(720)
    r_pitch_min = float(sun_pitch_curve(design.law(), a, chi).r.min())
    shaft_d, face = gear_shaft_face(pp, gs, module, r_root)
    arm_w = pp.arm_width if pp.arm_width is not None else float(round(0.6 * 2 * r_pitch_min))
    depth = pp.beak_depth if pp.beak_depth is not None else beak.width
    frame_w = pp.frame_width if pp.frame_width is not None else 2 * shaft_d + 40.0
    t, g = pp.plate_thickness, pp.axial_gap
    H = 2 * t + 2 * g + face
    # the cam and lever sit in front of H, the spring's body between the lever and the arm
    arm0 = H + duckbill_stack(cfg.duckbill) + max(pp.arm_gap, spring_room(spring))
    # and the duckbill's drive between the housing and the back fixing plate (seed: 22.3 mm
    # there, 21.5 needed)
    arm0 = max(arm0, H + drive_room(cfg.duckbill.drive.bar_thickness, PLATE_THICKNESS))
    z = {"frame": (-pp.frame_gap - pp.frame_thickness, -pp.frame_gap),
         "housing_back": (0.0, t), "gears": (t + g, t + g + face),
         "housing_wall": (t, t + 2 * g + face), "housing_front": (t + 2 * g + face, H),
         "arm1": (arm0, arm0 + pp.arm_thickness)}
    z["arm2"] = z["arm1"] if pp.arm_layers == "same" else (
        arm0 + pp.arm_thickness + pp.arm_gap, arm0 + 2 * pp.arm_thickness + pp.arm_gap)
    for k in (1, 2):
        z0 = z[f"arm{k}"][0] + pp.beak_z_offset
        z[f"beak{k}"] = (z0, z0 + depth)
    z.update(duckbill_layers(H, cfg.duckbill, spring))
    z.update(drive_layers(z, PLATE_THICKNESS, cfg.duckbill.drive.bar_thickness))
    # beak wedge in the arm frame: its axis makes a fixed angle with the arm
    rel = math.radians(beak.attitude - design.psi_b)
    axis = np.array([math.cos(rel), math.sin(rel)])
    normal = np.array([-axis[1], axis[0]])
    tip = np.array([design.L2, 0.0])
    rear = tip - beak.length * axis
    wedge = np.array([tip, rear + 0.5 * beak.width * normal, rear - 0.5 * beak.width * normal])
    return PlanterDims(a=a, module=module, teeth=teeth, sizing=sizing,
                       r_tip_sun=float(r_sun.max()), r_tip_idler=float(r_idl.max()),
                       r_root_min=r_root, face=face, shaft_d=shaft_d,
                       bore_d=shaft_d, run_bore_d=shaft_d + pp.bore_clearance, arm_w=arm_w, beak_depth=depth,
                       frame_w=frame_w, z=z, beak_local=wedge)


def _check_dims(d: PlanterDims, pp: PlanterParts):
    if d.run_bore_d >= 2 * d.r_root_min - 2.0:
        raise ConfigError("parts.planter.shaft_diameter", d.shaft_d,
                          f"a diameter that leaves 1 mm of gear body round the bore "
                          f"(< {2 * d.r_root_min - 2.0 - pp.bore_clearance:.1f} mm: the gears' "
                          f"smallest root radius is {d.r_root_min:.2f} mm with {d.teeth} teeth of "
                          f"module {d.module:.4g} mm; a smaller gears.module leaves more body)")
    if d.arm_w <= d.bore_d + 2.0:
        raise ConfigError("parts.planter.arm_width", d.arm_w,
                          f"wider than the planet shaft bore + 2 mm ({d.bore_d + 2:.1f} mm)")


def _gear_parts(d: PlanterDims, pair: GearPair | None, sun_body, idler_body, bore) -> list[Part]:
    """Sun, idlers and planets: body outline minus the shaft bore (gear frames)."""
    placeholder = pair is None
    note = "gear engine: rack-cutter envelope teeth" if not placeholder else \
        "PLACEHOLDER: extruded pitch curve, no teeth"
    ref_sun = pair.sun.body_pitch() if pair is not None else sun_body
    ref_idler = pair.idler.body_pitch() if pair is not None else idler_body
    parts = []
    for name, body, ref in (("sun", sun_body, ref_sun), ("idler1", idler_body, ref_idler),
                            ("idler2", idler_body, ref_idler), ("planet1", sun_body, ref_sun),
                            ("planet2", sun_body, ref_sun)):
        prof = Profile.of(g2.polygon(body) - bore())
        kind = "sun/planet shape" if body is sun_body else "idler shape"
        gear = (pair.sun if body is sun_body else pair.idler) if pair is not None else None
        parts.append(Part(f"planter.{name}", (Prism(prof, *d.z["gears"]),), plate=True,
                          note=f"{kind}; {note}", color=COLORS["gear"], placeholder=placeholder,
                          role=name.rstrip("12"), reference=(ref,), gear=gear,
                          bore=d.bore_d if gear is not None else 0.0))
    return parts


def _housing_part(pp: PlanterParts, d: PlanterDims) -> Part:
    """Back plate, side wall and front plate round the five gears (carrier frame)."""
    a, z, m = d.a, d.z, pp.housing_margin
    run_bore = lambda c: g2.circle(c, d.run_bore_d / 2)     # noqa: E731
    centres = [(-2 * a, 0.0), (-a, 0.0), (0.0, 0.0), (a, 0.0), (2 * a, 0.0)]
    radii = [d.r_tip_sun + m, d.r_tip_idler + m, d.r_tip_sun + m, d.r_tip_idler + m, d.r_tip_sun + m]
    cavity = g2.hull_circles(centres, radii)
    outer = g2.hull_circles(centres, [r + pp.wall_thickness for r in radii])
    shaft_pos = [(-2 * a, 0.0), (-a, 0.0), (a, 0.0), (2 * a, 0.0)]
    back = outer - g2.union([run_bore(c) for c in shaft_pos + [(0.0, 0.0)]])
    front = outer - g2.union([run_bore(c) for c in shaft_pos])
    return Part("planter.housing", (
        Prism(Profile.of(back), *z["housing_back"], "back"),
        Prism(Profile.of(outer - cavity), *z["housing_wall"], "wall"),
        Prism(Profile.of(front), *z["housing_front"], "front")),
        plate=False, plate_stack=True, role="housing", note="three plates: back, wall, front",
        color=COLORS["housing"])


def _shaft_parts(d: PlanterDims, gear_tol: float) -> list[Part]:
    """Shafts, each in its own gear's frame (the sun shaft is fixed with the sun)."""
    z = d.z
    shaft = lambda: Profile.of(g2.circle((0.0, 0.0), d.shaft_d / 2, gear_tol))      # noqa: E731
    part = lambda name, z0, z1, note: Part(f"planter.{name}", (Prism(shaft(), z0, z1),),  # noqa
                                           plate=False, role="shaft", note=note,
                                           color=COLORS["shaft"])
    return ([part("sun_shaft", z["frame"][0], z["gears"][1], "fixed: frame -> sun")]
            + [part(f"idler{k}_shaft", 0.0, z["housing_front"][1], "housing bearings -> idler")
               for k in (1, 2)]
            + [part(f"planet{k}_shaft", 0.0, z[f"arm{k}"][1],
                    f"housing bearings -> planet {k} -> arm {k}") for k in (1, 2)])


def _arm_parts(cfg: PlanterConfig, d: PlanterDims, gear_tol: float, duck) -> list[Part]:
    """The two arms (arm frame), planet bore to just above the beak's rear: the jaws turn
    between the fixing plates, the back one bolted to the arm's back face; holes for the
    follower's pivot pin and the plate's two bolts."""
    wedge = d.beak_local
    rear_c = 0.5 * (wedge[1] + wedge[2])
    up = (rear_c - wedge[0]) / np.linalg.norm(rear_c - wedge[0])      # up the beak axis
    end = rear_c + (0.5 * d.arm_w + ARM_END_CLEARANCE) * up
    drilled = arm_holes(duck, cfg.design, cfg.case)
    holes = [hole(c, dia) for c, dia in drilled]
    # the planet shaft's bore faceted outside its circle: the arm turns with the shaft at its
    # own angle, so equal polygons (the frame's clamp) would overlap at their corners
    # (0.091 mm^3 per arm); the clamp closes the chordal play (<= the gears' tolerance)
    arm_prof = Profile.of(g2.hull_circles([(0.0, 0.0), tuple(end)], [d.arm_w / 2] * 2)
                          - hole((0.0, 0.0), d.bore_d, gear_tol) - g2.union(holes),
                          [(0.0, 0.0, 0.5 * d.bore_d)] + [(*c, 0.5 * dia) for c, dia in drilled])
    return [Part(f"planter.arm{k}", (Prism(arm_prof, *d.z[f"arm{k}"]),), plate=True, role="arm",
                 note=f"L2 = {cfg.design.L2:g} mm to the beak tip", color=COLORS["arm"])
            for k in (1, 2)]


def _frame_part(cfg: PlanterConfig, pp: PlanterParts, d: PlanterDims, bore) -> Part:
    """The frame plate holding the sun shaft (A0 frame, fixed), in the sun's frame turned
    by psi_a, so the clamp bore and the sun shaft coincide."""
    fw = d.frame_w
    up = pp.frame_height * np.array([math.sin(math.radians(cfg.design.psi_a)),
                                     math.cos(math.radians(cfg.design.psi_a))])
    frame = g2.hull_circles([(0.0, 0.0), tuple(up)], [fw / 2, fw / 2]) - bore()
    return Part("planter.frame", (Prism(Profile.of(frame), *d.z["frame"]),), plate=True,
                role="frame", note="holds the sun shaft", color=COLORS["frame"])


def build_planter(cfg: PlanterConfig, pp: PlanterParts, gs: GearSettings,
                  train: PlanterTrain | None = None,
                  duckbill: DuckbillDesign | None = None, spring=None) -> PlanterModel:
    """All planter parts from the design and the ``[parts.planter]`` settings
    (``train``: the five-gear train when already cut, else it is cut here;
    ``duckbill``: the duckbill design when already made, else it is designed here;
    ``spring``: the return spring's design, linkage.duckbill_spring.DuckbillSpringResult,
    whose spring becomes a part on the follower's pivot pin, None for none)."""
    coil = spring.spring if spring is not None else None
    sun_body, idler_body, train, module, teeth, sizing = _gear_outlines(cfg, gs, pp.gear_source,
                                                                        train)
    pair = train.pair if train is not None else None
    d = planter_dims(cfg, pp, gs, sun_body, idler_body, module, teeth, sizing, coil)
    _check_dims(d, pp)
    a0 = hinge_A0(DesignBatch.of(cfg.design), cfg.case.planting_point)[0]
    A0 = (float(a0[0]), float(a0[1]))
    # shafts and the bores they are keyed or clamped in are one polygon, at the gears'
    # chordal tolerance (the gear DXF writes its bore as a CIRCLE; equal polygons keep
    # the unions of the assembly exact)
    gear_tol = pair.sun.tolerance if pair is not None else g2.ARC_TOLERANCE
    bore = lambda: g2.circle((0.0, 0.0), d.bore_d / 2, gear_tol)     # noqa: E731
    # the duckbill (SPEC §1b): cam, roller, follower, pins, fixing plates and the two jaws
    duck = duckbill if duckbill is not None else plan_planting(
        cfg.duckbill, cfg.design, cfg.case, cfg.seedling)[0]
    parts = ([_frame_part(cfg, pp, d, bore), _housing_part(pp, d)]
             + _gear_parts(d, pair, sun_body, idler_body, bore)
             + _shaft_parts(d, gear_tol) + _arm_parts(cfg, d, gear_tol, duck))
    # materials by part role from [parts.planter.materials] (names of the material table)
    parts = [replace(p, material=pp.material(p.role)) for p in parts]
    shapes = tuple(duckbill_parts(duck, d.run_bore_d, d.beak_depth, pp.material, d.z,
                                  spring=coil))
    parts += model_parts(shapes, d.z)
    return PlanterModel(cfg=cfg, settings=pp, gears=gs, dims=d, parts=tuple(parts), pair=pair,
                        A0=A0, train=train, duckbill=duck, duckbill_shapes=shapes, spring=spring)


def seedling_part(model: PlanterModel, check: CheckConfig) -> Part:
    """The seedling planted one spacing earlier: the bounding box of its cylinder.

    The cylinder (axis vertical, diameter d, from the planting point up by h)
    sits on the mid-plane of beak 1.  Against beak 1, whose z range contains
    the axis, the 3D clearance to the cylinder equals the clearance to this box
    (the plane clearance to its side view), so it is exact; against parts in
    other layers the box is conservative (never a larger clearance than the
    cylinder's).
    """
    d, h = check.seedling_diameter, check.seedling_height
    z0, z1 = model.dims.z["beak1"]
    zc = 0.5 * (z0 + z1)
    prof = Profile.of(g2.polygon(np.array([[-d / 2, 0.0], [d / 2, 0.0], [d / 2, h], [-d / 2, h]])))
    return Part(model.seedling, (Prism(prof, zc - d / 2, zc + d / 2),), plate=False,
                note="check object: seedling planted one spacing earlier", color=COLORS["seedling"])
