"""The duckbill's jaws as sheet metal (seed 000 Fig. 1 parts 7-8): the bent jaw's flange
and face sections in the beak frame, and the flat pattern a press brake bends.

The jaws are sheet metal: a face strip along the wedge's outer edge and two
side flanges bent at 90 deg, each carrying the hinge hole.  The flat pattern
uses an inside bend radius equal to the sheet thickness (:func:`bend_radius`) and a K-factor of
0.44: each bend takes the bend deduction ``BD = 2 (R + t) - pi/2 (R + K t)``
off the face, so the flat's total length equals the bent sheet's neutral length.
Bend lines are open LINE entities on their own layer ``BEND`` (never cut); the flat
pattern files are written by :mod:`export.formats.flat_pattern`.

A press brake needs a flange at least R + t wide (the bend's outside radius; a
narrower one lies inside the bend zone and cannot be formed): the flange runs along
the face edge only where it is R + t and :data:`FLANGE_END_MARGIN` wide or wider
(:func:`flange_span`), ending square to the bend.
Where a flange ends and the face edge goes on, a bend relief (a slot one sheet
thick, through the bend zone and one thickness into the face) keeps the bend from
tearing the face; beyond the reliefs the face is not bent and reaches the jaw's
full depth (a tab in the flat, the face strip of the bent STL).
"""
from __future__ import annotations

import math

import numpy as np

from export.parts import geometry as g2
from export.parts.drive import flange_horn
from export.parts.geometry import Profile
from export.parts.joints import Fit, hole
from geargen import solid_kernel as kernel
from linkage.duckbill import DuckbillDesign

K_FACTOR = 0.44


def _hinge_hole(d: DuckbillDesign) -> float:
    """The jaw's hinge hole: the jaw turns on its pin, the running fit
    (``export.parts.duckbill.fits``)."""
    return Fit(d.spec.pin_diameter, "running").hole_diameter


def bend_radius(t: float) -> float:
    """Inside bend radius of the jaws' sheet: one thickness (the one definition every bend
    figure here uses)."""
    return t


def bend_allowance(t: float) -> float:
    """Length of the neutral fibre through a 90 deg bend with inside radius
    :func:`bend_radius`, K = 0.44 (mm)."""
    return 0.5 * math.pi * (bend_radius(t) + K_FACTOR * t)


def bend_note(t: float) -> str:
    """What the press brake needs, written beside each bend line on layer BEND."""
    return (f"BEND UP 90 DEG, INSIDE R {bend_radius(t):g}, K {K_FACTOR:g}, SHEET {t:g} "
            f"(LINE AT THE BEND ZONE CENTRE, ALLOWANCE {bend_allowance(t):.4f}; "
            f"RELIEFS {t:g} WIDE AT THE LINE'S ENDS)")


def bend_deduction(t: float) -> float:
    """Bend deduction of a 90 deg bend with inside radius :func:`bend_radius` and K = 0.44 (mm)."""
    R = bend_radius(t)
    return 2.0 * (R + t) - 0.5 * math.pi * (R + K_FACTOR * t)


def _edge_frame(d: DuckbillDesign):
    """(E, e_hat, n_in, L): the left face edge's start at the slit, its direction to the
    rear corner, the normal into the jaw (towards the axis) and its length (beak frame)."""
    j, s = d.jaws, d.spec
    w, h, g = j.width, j.length, 0.5 * s.jaw_slit
    E = np.array([g, g * 2.0 * h / w])
    B = np.array([0.5 * w, h])
    L = float(np.hypot(*(B - E)))
    e_hat = (B - E) / L
    n_in = np.array([-e_hat[1], e_hat[0]])
    if np.dot(n_in, np.array([g, h]) - E) < 0:
        n_in = -n_in
    return E, e_hat, n_in, L


#: How much wider than R + t each flange is at its square ends (mm): a flange cut 0.05 mm
#: narrow (a laser's tolerance) still reaches past the bend zone, and the ear's cut line
#: (R + t off the face) crosses the square end 0.05 mm below its corner instead of running
#: through it.  Through it, the corner was a vertex on another ring's edge: manifold3d 3.0
#: kept it twice in the section and the jaw's STL had an open seam there (4.0 merged them).
FLANGE_END_MARGIN = 0.05


def flange_end_width(t: float) -> float:
    """The flange's width at each square end (mm): R + t and :data:`FLANGE_END_MARGIN`."""
    return bend_radius(t) + t + FLANGE_END_MARGIN


def flange_span(d: DuckbillDesign) -> tuple[float, float]:
    """(u_lo, u_hi): where along the face edge (mm from the slit end) the left flange is at
    least :func:`flange_end_width` wide.  The half wedge narrows to nothing at the slit (its
    edge meets the slit at the half angle) and at the hinge's height (the flange's top meets
    the edge at 90 deg - the half angle)."""
    j = d.jaws
    t = j.thickness
    E, e_hat, _, _ = _edge_frame(d)
    k = 2.0 * j.length / j.width
    top = min(j.hinge[1], j.length)
    u_top = float((np.array([top / k, top]) - E) @ e_hat)
    at_slit = math.acos(float(e_hat[1]))               # edge vs the slit (x = const)
    at_top = math.acos(float(e_hat[0]))                # edge vs the flange's top (y = const)
    w = flange_end_width(t)
    return w / math.tan(at_slit), u_top - w / math.tan(at_top)


def _flange_uv(d: DuckbillDesign, horn: bool = False):
    """Left jaw's side flange in the edge frame (u along the face edge from its slit end,
    v from the face's outer mould line into the jaw): the half wedge up to the hinge's
    height where it is wider than R + t (:func:`flange_span`, square ends), and an ear
    round the hinge hole kept R + t off the face (out of the bend zone) beyond the span.

    Nothing of the flange lies above the hinge near the axis: such material would swing
    inwards, into the other jaw, as the jaws open.  The flat pattern takes this section as
    it is (v = 0 exactly on the face's end), the bent jaw turned into the beak frame.
    ``horn``: the back flange, with the drive's horn ear and hole
    (:func:`export.parts.drive.flange_horn`; its ear lies at the hinge's height, towards the
    axis, and swings down and out as the jaw opens).
    """
    j, s = d.jaws, d.spec
    t = j.thickness
    E, e_hat, n_in, _ = _edge_frame(d)

    def uv(p):
        r = np.asarray(p, float) - E
        return float(r @ e_hat), float(r @ n_in)

    u_lo, u_hi = flange_span(d)
    w, we = bend_radius(t) + t, flange_end_width(t)
    # the half wedge between the two square ends: on the edge, we in (on the top line at the
    # upper end, on the slit at the lower), along the top, down the slit
    wedge = g2.polygon(np.array([[u_lo, 0.0], [u_hi, 0.0], [u_hi, we],
                                 uv([0.5 * s.jaw_slit, min(j.hinge[1], j.length)]), [u_lo, we]]))
    far = 2.0 * (j.length + j.width)
    keep = g2.polygon(np.array([[-far, w], [far, w], [far, far], [-far, far]]))
    hinge = uv(j.hinge)
    ear = g2.circle(hinge, 0.5 * s.pin_diameter + 4.0) ^ keep       # intersection
    if not horn:
        return g2.union([wedge, ear]) - hole(hinge, _hinge_hole(d))
    horn_ear, horn_hole, _ = flange_horn(d, uv)
    return g2.union([wedge, ear, horn_ear ^ keep]) - hole(hinge, _hinge_hole(d)) - horn_hole


def _to_beak(d: DuckbillDesign, region):
    """A region of the edge frame (u, v) turned into the beak frame."""
    E, e_hat, n_in, _ = _edge_frame(d)
    rings = [E + r[:, :1] * e_hat + r[:, 1:] * n_in for r in kernel.section_rings(region)]
    return kernel.section(rings, "even_odd")


def _flange_section(d: DuckbillDesign, horn: bool = False):
    """Left jaw's side flange in the beak frame (:func:`_flange_uv` turned into it)."""
    return _to_beak(d, _flange_uv(d, horn))


def relief_depth(t: float) -> float:
    """How far a bend relief reaches from the flange's outer mould line (mm): through the
    bend (R + t) and one thickness into the face."""
    return bend_radius(t) + 2.0 * t


def relief_spans(d: DuckbillDesign) -> tuple[tuple[float, float], tuple[float, float]]:
    """The two reliefs along the left face edge (mm from its slit end): one sheet thickness
    wide outside each end of the flange's span."""
    t = d.jaws.thickness
    u_lo, u_hi = flange_span(d)
    return (u_lo - t, u_lo), (u_hi, u_hi + t)


def _along(d: DuckbillDesign, a: float, b: float):
    """The plan band a <= u <= b along the left face edge (ends square to it, far past the
    jaw across it): a relief's cut through the face."""
    j = d.jaws
    E, e_hat, n_in, _ = _edge_frame(d)
    far = 2.0 * (j.length + j.width)
    return g2.polygon(np.array([E + a * e_hat - far * n_in, E + b * e_hat - far * n_in,
                                E + b * e_hat + far * n_in, E + a * e_hat + far * n_in]))


def _flange_circles(d: DuckbillDesign, horn: bool = False) -> tuple:
    """The left flange's round holes (beak frame): the hinge, at the running fit, and on the
    back flange (``horn``) the drive's horn pin hole."""
    out: tuple = ((*d.jaws.hinge, 0.5 * _hinge_hole(d)),)
    if horn:
        out += (flange_horn(d, lambda p: p)[2],)
    return out


def face_ends(d: DuckbillDesign) -> tuple[float, float]:
    """(u_tip, u_rear): where the left face's outer surface ends along its edge (mm from the
    wedge's corner at the slit).  The tip's outer corner is the wedge's: the sheet is cut
    square there and its end ground to the slit plane (:func:`tip_bevel`), so the closed
    jaws meet on it.  The rear end is cut square with its inner corner at the jaw's length,
    its outer corner t tan a inside the wedge's (a the half angle)."""
    j = d.jaws
    _, _, _, L = _edge_frame(d)
    return 0.0, L - j.thickness * math.tan(j.half_angle)


def tip_bevel(d: DuckbillDesign) -> tuple[float, float]:
    """(angle deg, length mm): the face's tip end ground from square to the slit plane.
    The square end runs along the face's normal, the slit plane at the half angle a to the
    face edge: the bevel is 90 deg - a off square (a to the outside face; seed 75.96 and
    14.04 deg), taking t tan(90 deg - a) = t / tan a off the sheet's inside along the edge
    (seed 4.000 mm of a 1 mm sheet), nothing off the outside corner."""
    j = d.jaws
    return 90.0 - math.degrees(j.half_angle), j.thickness / math.tan(j.half_angle)


def tip_note(d: DuckbillDesign) -> str:
    """What the workshop does to the face's tip end after cutting, written beside it: the
    bevel off square and, the same face, its angle to the outside face (the sharp tip's)."""
    angle, length = tip_bevel(d)
    return (f"TIP END: GRIND TO THE SLIT PLANE, BEVEL {angle:.2f} DEG OFF SQUARE "
            f"({90.0 - angle:.2f} DEG TO THE OUTSIDE FACE), "
            f"{length:.3f} OFF THE INSIDE (THE SIDE THE FLANGES BEND TO)")


def _strip_section(d: DuckbillDesign, relieved: bool = False):
    """Left jaw's face (the sheet along the wedge's outer edge: its tip end on the slit
    plane, its rear end square, :func:`face_ends`), in the beak frame; ``relieved``: less
    the reliefs (:func:`relief_spans`, square to the edge)."""
    j, s = d.jaws, d.spec
    t, g = j.thickness, 0.5 * s.jaw_slit
    E, e_hat, n_in, _ = _edge_frame(d)
    _, u1 = face_ends(d)
    rear = E + u1 * e_hat
    strip = g2.polygon(np.array([E, rear, rear + t * n_in,
                                 [g, t / math.sin(j.half_angle) + E[1]]]))
    if not relieved:
        return strip
    return strip - g2.union([_along(d, a, b) for a, b in relief_spans(d)])


def jaw_flat_pattern(d: DuckbillDesign, depth: float):
    """(flat profile, bend lines [(p0, p1), ...]) of the left jaw (the right one is its mirror).

    Flat frame: u along the face edge from the wedge's corner at the slit (the sheet from
    :func:`face_ends`), y across the face (the lower flange below y = 0, the upper above
    y = D).  The bends run over the flanges' span (:func:`flange_span`); outside it the
    face is a tab reaching the full depth, with a relief between tab and flange (one
    thickness wide, :func:`relief_depth` from the flange's outer mould line)."""
    j = d.jaws
    t = j.thickness
    E, e_hat, n_in, _ = _edge_frame(d)
    bd = bend_deduction(t)
    D = depth - 2.0 * bd                                # the face between the two bends
    u_lo, u_hi = flange_span(d)
    u0, u1 = face_ends(d)
    face = g2.polygon(np.array([[u0, 0.0], [u1, 0.0], [u1, D], [u0, D]]))
    # unbent beyond the reliefs: the face's ends reach the jaw's outer depth
    (a0, a1), (b0, b1) = relief_spans(d)
    tabs = [g2.polygon(np.array([[a, -bd], [b, -bd], [b, D + bd], [a, D + bd]]))
            for a, b in ((u0, a0), (b1, u1))]
    # the reliefs: from the flange side to relief_depth past the outer mould line (at the
    # flange's tangent line y = -(R + t) in the flat, the face's at -(R + t) + BA)
    y_face = -(bend_radius(t) + t) + bend_allowance(t)
    reach = y_face + (relief_depth(t) - bend_radius(t) - t)
    w = bend_radius(t) + t
    slots = [g2.polygon(np.array([[a, -w], [b, -w], [b, reach], [a, reach]]))
             for a, b in relief_spans(d)]
    slots += [g2.polygon(np.array([[a, D - reach], [b, D - reach], [b, D + w], [a, D + w]]))
              for a, b in relief_spans(d)]
    pieces = [g2.union([face] + tabs) - g2.union(slots)]
    circles = []
    for side in (-1.0, 1.0):                    # -1: the back flange (z = 0), with the horn
        for cx, cy, cr in _flange_circles(d, horn=side < 0):
            u, v = (np.array([cx, cy]) - E) @ e_hat, (np.array([cx, cy]) - E) @ n_in
            circles.append((float(u), float(-v if side < 0 else D + v), cr))
        # the flange laid out from the face's end (v = 0 on y = 0 or y = D, exactly)
        rings = [np.column_stack([r[:, 0], -r[:, 1] if side < 0 else D + r[:, 1]])
                 for r in kernel.section_rings(_flange_uv(d, horn=side < 0))]
        pieces.append(kernel.section(rings, "even_odd"))
    flat = g2.union(pieces)
    # each bend zone (its allowance long) starts R + t from the bent flange's outer face line:
    # the line is drawn at its centre
    yb = 0.5 * bend_allowance(t) - (bend_radius(t) + t)
    bends = [((u_lo, yb), (u_hi, yb)), ((u_lo, D - yb), (u_hi, D - yb))]
    return Profile.of(flat, circles), bends


def mirror_x(profile: Profile) -> Profile:
    """The profile mirrored in the y axis (x -> -x), rings kept counter-clockwise outside."""
    return Profile(tuple(r[::-1] * np.array([-1.0, 1.0]) for r in profile.rings),
                   tuple((-x, y, r) for x, y, r in profile.circles))


def jaw_flat_patterns(d: DuckbillDesign, depth: float) -> list[tuple[str, Profile, list, list]]:
    """(part name, flat profile, bend lines, notes) of both jaws: the right one is the
    left's mirror; notes: the tip end's grinding (:func:`tip_note`) beside it, (text, (x, y))."""
    flat, bends = jaw_flat_pattern(d, depth)
    mbends = [((-a[0], a[1]), (-b[0], b[1])) for a, b in bends]
    mid = 0.5 * (depth - 2.0 * bend_deduction(d.jaws.thickness))
    note = tip_note(d)
    return [("planter.jaw_left", flat, bends, [(note, (1.0, mid))]),
            ("planter.jaw_right", mirror_x(flat), mbends, [(note, (-1.0, mid))])]
