"""Part solids of the crank-rocker + guide-rail seedling picker (SPEC §3, §4).

Parts (ids ``picker.<name>``), each in its own frame (the picker's D frame:
origin at the rocker pivot D, A at (d, 0), y up):

==========  ===========================================  ==================
part        frame origin / x axis                        joined to
==========  ===========================================  ==================
frame       D / +x (fixed)                               crank, rocker, block
crank       A / A -> B                                   frame (A), coupler (B)
coupler     C / C -> B                                   crank (B), rocker (C)
rocker      D / D -> C (with the upper rocker D -> E)    frame (D), coupler, rail (E)
rail        E / E -> F                                   rocker (E), block (slides), claw bar
block       F / along the rail                           frame (F), rail
claw_bar    E / E -> F (rigid with the rail)             rail, claws
claws       E / E -> F (rigid with the rail)             claw bar
==========  ===========================================  ==================

Layer stacking along z (t = link_thickness, s = layer_gap)::

    frame       [-s - frame_thickness, -s]
    crank, rocker (layer 1)   [0, t]
    coupler     (layer 2)     [t + s, 2t + s]
    rail        (layer 3)     [2t + 2s, 3t + 2s]; the block's side pieces in the same
                              layer, its cheeks one gap behind and in front
    claw bar    from the rail's front face forward across the row; claws at the row
                positions of :func:`linkage.picker.claw_row`, centred on the bar

Every joint has its pin (``pin_A`` .. ``pin_F``, ISO 2338 m6, in the frame of the part that
holds it: H7 there, E8 in the part that turns on it; export.parts.joints).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from export.parts import geometry as g2
from export.parts.assembly import PIN_JOINTS, picker_cycle, picker_transforms
from export.parts.geometry import Part, PartSet, Prism, Profile
from export.parts.joints import FIT_RANGE, Fit, hole, pin_section
from export.parts.config import CheckConfig, PickerParts
from geargen.errors import ConfigError
from linkage.picker import PickerDesign, claw_row

COLORS = {"frame": (120, 120, 130, 255), "crank": (200, 80, 60, 255),
          "coupler": (220, 170, 60, 255), "rocker": (90, 140, 200, 255),
          "rail": (80, 170, 90, 255), "block": (60, 60, 60, 255), "claw": (170, 90, 170, 255),
          "pin": (60, 60, 60, 255),
          "tray": (150, 110, 70, 200)}


@dataclass(frozen=True)
class PickerDims:
    link_w: float
    pin_d: float
    z: dict[str, tuple[float, float]]
    row_z: np.ndarray          # claw z positions (mm)
    rail_x: tuple[float, float]  # rail extent along its own x (mm)


#: Pairs joined to each other (never swept) and why.
PICKER_JOINS = {
    ("picker.frame", "picker.crank"): "crank pivot A",
    ("picker.crank", "picker.coupler"): "pin B",
    ("picker.coupler", "picker.rocker"): "pin C",
    ("picker.frame", "picker.rocker"): "rocker pivot D",
    ("picker.rocker", "picker.rail"): "rail hinge E",
    ("picker.rail", "picker.block"): "rail slides in the block",
    ("picker.frame", "picker.block"): "block pivot F",
    ("picker.rail", "picker.claw_bar"): "claw bar bolted to the rail's front face",
    ("picker.claw_bar", "picker.claws"): "claws fixed to the bar",
}


def _pin_joins() -> dict:
    """Each joint's pin with the part that holds it and the part that turns on it."""
    out = {}
    for j, (held, turns) in PIN_JOINTS.items():
        out[(f"picker.{held}", f"picker.pin_{j}")] = f"pin {j} held in the {held} (H7/m6)"
        out[(f"picker.{turns}", f"picker.pin_{j}")] = f"the {turns} turns on pin {j} (E8/m6)"
    return out


PICKER_JOINS.update(_pin_joins())


@dataclass(frozen=True)
class PickerModel(PartSet):
    """The picker's parts and dimensions and the design they came from
    (a :class:`export.parts.mechanism.Mechanism`)."""

    kind: ClassVar[str] = "picker"
    angle_label: ClassVar[str] = "crank turn from the throwing dead point (deg)"
    angle_title: ClassVar[str] = "crank turn from the throw"

    design: PickerDesign
    settings: PickerParts
    dims: PickerDims
    parts: tuple[Part, ...]

    joins: ClassVar[dict[tuple[str, str], str]] = PICKER_JOINS
    meshes: ClassVar[dict[tuple[str, str], str]] = {}      # no gears
    #: the frame and the pins it holds (A, D, F: :data:`PIN_JOINTS`)
    fixed: ClassVar[frozenset[str]] = frozenset(
        {"picker.frame"} | {f"picker.pin_{j}" for j, (held, _) in PIN_JOINTS.items() if held == "frame"})
    cycle = staticmethod(picker_cycle)
    transforms = picker_transforms

    @property
    def bodies(self) -> dict[str, str]:
        # linkage.picker_loads.picker_motions names each moving piece as the part is named
        # here, without the "picker." prefix (test_parts checks every one against its pose)
        return {n: n.removeprefix("picker.") for n in self.names if n not in self.fixed}

    def dimensions(self) -> dict:
        d = self.dims
        return {"link_width": d.link_w, "pin_diameter": d.pin_d,
                "layers_z": {k: list(v) for k, v in d.z.items()},
                "claw_z": [float(v) for v in d.row_z]}


def _bar(p0, p1, width, bores):
    """A link bar (hull of two circles) minus its pin bores [(centre, diameter)]."""
    s = g2.hull_circles([p0, p1], [width / 2, width / 2])
    return s - _bores(bores)


def _bores(bores):
    """Round holes [(centre, diameter)], faceted outside their circles (joints.hole)."""
    return g2.union([hole(c, dia) for c, dia in bores])


def _circles(bores) -> list:
    return [(float(c[0]), float(c[1]), 0.5 * dia) for c, dia in bores]


def _fit(d: "PickerDims", kind: str) -> Fit:
    """The fit of the picker's pins (ISO 286, export.parts.joints): running or fixed."""
    return Fit(d.pin_d, kind)


def _rect(x0, x1, y0, y1):
    return g2.polygon(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float))


def _bar_x(design: PickerDesign, kp: PickerParts) -> float:
    """x of the claw bar's centre on the rail (rail frame): the claws' length short of the tip."""
    return -design.g + kp.claw_length + kp.bar_size / 2


def _picker_dims(design: PickerDesign, kp: PickerParts) -> PickerDims:
    """Link width, pin bore, layer stacking and the claws' z positions (ConfigError when
    the settings leave no material round a bore or no room for the rail)."""
    c, g = design.c, design.g
    w = kp.link_width if kp.link_width is not None else float(round(max(20.0, c / 6.0)))
    pin = kp.pin_diameter if kp.pin_diameter is not None else float(round(0.4 * w))
    if not FIT_RANGE[0] < pin <= FIT_RANGE[1]:
        raise ConfigError("parts.picker.pin_diameter", pin,
                          f"over {FIT_RANGE[0]:g} up to {FIT_RANGE[1]:g} mm (the ISO 286-2 rows "
                          f"of the pins' fits)")
    if pin >= w - 4.0:
        raise ConfigError("parts.picker.pin_diameter", pin,
                          f"a diameter that leaves 2 mm of link round the bore (< {w - 4:g} mm)")
    if kp.claw_length >= g:
        raise ConfigError("parts.picker.claw_length", kp.claw_length,
                          f"shorter than the rail hinge to claw tip distance g = {g:g} mm")
    if kp.block_width <= kp.rail_width + 1.0 + 4.0:
        raise ConfigError("parts.picker.block_width", kp.block_width,
                          f"wider than the rail + 5 mm ({kp.rail_width + 5:g} mm)")
    t, s = kp.link_thickness, kp.layer_gap
    z = {"frame": (-s - kp.frame_thickness, -s), "layer1": (0.0, t), "layer2": (t + s, 2 * t + s),
         "rail": (2 * t + 2 * s, 3 * t + 2 * s)}
    z["block_back"] = (z["rail"][0] - s - t, z["rail"][0] - s)
    z["block_front"] = (z["rail"][1] + s, z["rail"][1] + s + t)
    rows = claw_row(design)
    margin = 20.0
    width = float(rows.max() - rows.min()) + kp.bar_size + 2 * margin
    z0 = z["rail"][0]
    # the bar is bolted to the rail's front face (it passed through the rail, which had no
    # hole for it: 20 x 20 x 8 = 3200 mm^3 of overlap); the claws stay where they were
    z["claw_bar"] = (z["rail"][1], z0 + width)
    row_z = z0 + width / 2 + rows
    x_end = design.f_max + kp.block_length / 2 + kp.rail_overhang
    return PickerDims(link_w=w, pin_d=pin, z=z, row_z=row_z,
                      rail_x=(_bar_x(design, kp) - kp.bar_size / 2, x_end))


def _link_parts(design: PickerDesign, d: PickerDims) -> list[Part]:
    """Crank (A frame), coupler (C frame) and the two-armed rocker (D frame)."""
    a, b, c, e = design.a, design.b, design.c, design.e
    w, z = d.link_w, d.z
    run, fix = _fit(d, "running").hole_diameter, _fit(d, "fixed").hole_diameter
    bores = {"crank": [((0, 0), run), ((a, 0), fix)], "coupler": [((0, 0), run), ((b, 0), run)]}
    crank = Profile.of(_bar((0, 0), (a, 0), w, bores["crank"]), _circles(bores["crank"]))
    coupler = Profile.of(_bar((0, 0), (b, 0), w, bores["coupler"]), _circles(bores["coupler"]))
    E = (e * math.cos(design.beta0), e * math.sin(design.beta0))
    rocker_bores = [((0, 0), run), ((c, 0), fix), (E, fix)]
    rocker = g2.union([g2.hull_circles([(0, 0), (c, 0)], [w / 2, w / 2]),
                       g2.hull_circles([(0, 0), E], [w / 2, w / 2])]) - _bores(rocker_bores)
    return [Part("picker.crank", (Prism(crank, *z["layer1"]),), role="crank",
                 color=COLORS["crank"], note=f"AB = {a:.3f} mm"),
            Part("picker.coupler", (Prism(coupler, *z["layer2"]),), role="coupler",
                 color=COLORS["coupler"], note=f"BC = {b:.3f} mm"),
            Part("picker.rocker", (Prism(Profile.of(rocker, _circles(rocker_bores)), *z["layer1"]),),
                 role="rocker",
                 color=COLORS["rocker"], note=f"CD = {c:g} mm, DE = {e:g} mm, "
                 f"beta0 = {math.degrees(design.beta0):.3f} deg")]


def _rail_parts(design: PickerDesign, kp: PickerParts, d: PickerDims) -> list[Part]:
    """The rail (from the claw bar to beyond F at the longest slide) and its pivot block:
    side pieces either side of the rail slot, cheeks behind and in front."""
    z, rw = d.z, kp.rail_width
    run = [((0.0, 0.0), _fit(d, "running").hole_diameter)]
    rail = _rect(*d.rail_x, -rw / 2, rw / 2) - _bores(run)
    L, W = kp.block_length, kp.block_width
    slot = rw + 1.0
    sides = _rect(-L / 2, L / 2, -W / 2, W / 2) - _rect(-L, L, -slot / 2, slot / 2)
    cheek = _rect(-L / 2, L / 2, -W / 2, W / 2)
    back = cheek - _bores(run)
    return [Part("picker.rail", (Prism(Profile.of(rail, _circles(run)), *z["rail"]),), role="rail",
                 color=COLORS["rail"],
                 note=f"slides {design.f_min:.1f} .. {design.f_max:.1f} mm through the block"),
            Part("picker.block", (Prism(Profile.of(back, _circles(run)), *z["block_back"],
                                        "back cheek"),
                                  Prism(Profile.of(sides), *z["rail"], "sides"),
                                  Prism(Profile.of(cheek), *z["block_front"], "front cheek")),
                 plate=False, plate_stack=True, role="block", color=COLORS["block"],
                 note="rail slides in its slot; pivots at F")]


def _claw_parts(design: PickerDesign, kp: PickerParts, d: PickerDims) -> list[Part]:
    """The claw bar across the row and the claw fingers at the row positions; the claws
    start in front of the block's front cheek so they can pass under it."""
    bs, x_bar = kp.bar_size, _bar_x(design, kp)
    bar = _rect(x_bar - bs / 2, x_bar + bs / 2, -bs / 2, bs / 2)
    cw, tip = kp.claw_width, -design.g
    finger = g2.polygon(np.array([[tip, -cw / 4], [tip + 10.0, -cw / 2], [x_bar - bs / 2, -cw / 2],
                                  [x_bar - bs / 2, cw / 2], [tip + 10.0, cw / 2], [tip, cw / 4]]))
    fp = Profile.of(finger)
    ct = kp.claw_thickness
    return [Part("picker.claw_bar", (Prism(Profile.of(bar), *d.z["claw_bar"]),), plate=False,
                 role="claw_bar", color=COLORS["claw"],
                 note=f"{design.claws} claws at {design.claw_pitch:g} mm"),
            Part("picker.claws", tuple(Prism(fp, zc - ct / 2, zc + ct / 2, f"claw {n + 1}")
                                       for n, zc in enumerate(d.row_z)),
                 plate=False, role="claws", color=COLORS["claw"],
                 note="claw fingers (one plate profile)")]


def _frame_part(design: PickerDesign, kp: PickerParts, d: PickerDims) -> Part:
    """The frame plate round the fixed pivots A, D, F."""
    pts = [(0.0, 0.0), (design.d, 0.0), tuple(design.F)]
    fm = kp.frame_margin
    bores = [(p, _fit(d, "fixed").hole_diameter) for p in pts]
    frame = g2.hull_circles(pts, [fm] * 3) - _bores(bores)
    return Part("picker.frame", (Prism(Profile.of(frame, _circles(bores)), *d.z["frame"]),),
                role="frame", color=COLORS["frame"], note="pivots A, D, F")


def pin_spans(d: "PickerDims") -> dict:
    """z range of each joint's pin: through the layers of the two parts it joins (the block's
    pin F only to its back cheek: the rail slides past F in front of it)."""
    z = d.z
    return {"A": (z["frame"][0], z["layer1"][1]), "B": (z["layer1"][0], z["layer2"][1]),
            "C": (z["layer1"][0], z["layer2"][1]), "D": (z["frame"][0], z["layer1"][1]),
            "E": (z["layer1"][0], z["rail"][1]), "F": (z["frame"][0], z["block_back"][1])}


def _pin_parts(design: PickerDesign, d: PickerDims) -> list[Part]:
    """The joints' pins (each in its own frame, on its axis; posed with the part that holds
    it, export.parts.assembly.pin_points): ISO 2338 m6 parallel pins held by circlips."""
    fit = _fit(d, "fixed")
    sec = Profile.of(pin_section((0.0, 0.0), fit.pin_diameter))
    out = []
    spans = pin_spans(d)
    for j in PIN_JOINTS:                            # A .. F, the joints' order
        z0, z1 = spans[j]
        held, turns = PIN_JOINTS[j]
        out.append(Part(f"picker.pin_{j}", (Prism(sec, z0, z1),), plate=False, role="pin",
                        color=COLORS["pin"],
                        note=f"joint {j}: ISO 2338 {fit.nominal:g} {fit.pin_class} parallel pin "
                             f"held in the {held} ({fit.label}), the {turns} turns on it "
                             f"({_fit(d, 'running').label}); circlips"))
    return out


def build_picker(design: PickerDesign, kp: PickerParts) -> PickerModel:
    """All picker parts from the designed picker and ``[parts.picker]``."""
    d = _picker_dims(design, kp)
    parts = ([_frame_part(design, kp, d)] + _link_parts(design, d) + _rail_parts(design, kp, d)
             + _claw_parts(design, kp, d) + _pin_parts(design, d))
    # materials by part role from [parts.picker.materials]
    return PickerModel(design=design, settings=kp, dims=d,
                       parts=tuple(replace(p, material=kp.material(p.role)) for p in parts))


def tray_part(model: PickerModel, check: CheckConfig) -> Part:
    """The seedling tray at the picking dead point, as a check object.

    Tray frame: origin at the claw tip at picking, x along the rail towards E
    (out of the tray), y along the tray surface in the plane of motion.  The
    tray surface is at x = insertion; its cells (``tray_cell`` square, walls
    ``tray_wall``, depth ``tray_depth``, floor ``tray_wall`` thick) are
    pockets; in each claw's z slice the claw enters the cell centred on it; the
    walls between cells across the row are full slabs.
    """
    ck = check
    x1 = ck.insertion
    x0 = x1 - ck.tray_depth - ck.tray_wall
    pitch = ck.tray_cell + ck.tray_wall
    n = 3
    Y = (n + 0.5) * pitch
    slab = _rect(x0, x1, -Y, Y)
    pockets = g2.union([_rect(x1 - ck.tray_depth, x1 + 1.0, k * pitch - ck.tray_cell / 2,
                              k * pitch + ck.tray_cell / 2) for k in range(-n, n + 1)])
    cells = Profile.of(slab - pockets)
    wall = Profile.of(slab)
    prisms = []
    for k, zc in enumerate(model.dims.row_z):
        h = ck.tray_cell / 2
        prisms.append(Prism(cells, zc - h, zc + h, f"cells of claw {k + 1}"))
        prisms.append(Prism(wall, zc - h - ck.tray_wall, zc - h, f"wall before claw {k + 1}"))
        prisms.append(Prism(wall, zc + h, zc + h + ck.tray_wall, f"wall after claw {k + 1}"))
    return Part("picker.tray", tuple(prisms), plate=False, color=COLORS["tray"],
                note="check object: seedling tray at the picking dead point")
