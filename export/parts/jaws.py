"""The duckbill's jaws as sheet metal (seed 000 Fig. 1 parts 7-8): the bent jaw's flange
and face sections in the beak frame, and the flat pattern a press brake bends.

The jaws are sheet metal: a face strip along the wedge's outer edge and two
side flanges bent at 90 deg, each carrying the hinge hole.  The flat pattern
uses an inside bend radius equal to the sheet thickness and a K-factor of
0.44: each bend takes the bend deduction ``BD = 2 (R + t) - pi/2 (R + K t)``
off the face, so the flat's total length equals the bent sheet's neutral length.
Bend lines are open LINE entities on their own layer ``BEND`` (never cut); the flat
pattern files are written by :mod:`export.formats.flat_pattern`.

A press brake needs a flange at least R + t wide (the bend's outside radius; a
narrower one lies inside the bend zone and cannot be formed): the flange runs along
the face edge only where it is (:func:`flange_span`), ending square to the bend.
Where a flange ends and the face edge goes on, a bend relief (a slot one sheet
thick, through the bend zone and one thickness into the face) keeps the bend from
tearing the face; beyond the reliefs the face is not bent and reaches the jaw's
full depth (a tab in the flat, the face strip of the bent STL).
"""
from __future__ import annotations

import math

import numpy as np

from export.parts import geometry as g2
from export.parts.geometry import Profile
from export.parts.joints import Fit, hole
from geargen import solid_kernel as kernel
from linkage.duckbill import DuckbillDesign

K_FACTOR = 0.44


def _hinge_hole(d: DuckbillDesign) -> float:
    """The jaw's hinge hole: the jaw turns on its pin, the running fit
    (``export.parts.duckbill.fits``)."""
    return Fit(d.spec.pin_diameter, "running").hole_diameter


def bend_allowance(t: float) -> float:
    """Length of the neutral fibre through a 90 deg bend with inside radius t, K = 0.44 (mm)."""
    return 0.5 * math.pi * (t + K_FACTOR * t)


def bend_note(t: float) -> str:
    """What the press brake needs, written beside each bend line on layer BEND."""
    return (f"BEND UP 90 DEG, INSIDE R {t:g}, K {K_FACTOR:g}, SHEET {t:g} "
            f"(LINE AT THE BEND ZONE CENTRE, ALLOWANCE {bend_allowance(t):.4f}; "
            f"RELIEFS {t:g} WIDE AT THE LINE'S ENDS)")


def bend_deduction(t: float) -> float:
    """Bend deduction of a 90 deg bend with inside radius t and K = 0.44 (mm)."""
    R = t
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


def flange_span(d: DuckbillDesign) -> tuple[float, float]:
    """(u_lo, u_hi): where along the face edge (mm from the slit end) the left flange is at
    least R + t wide.  The half wedge narrows to nothing at the slit (its edge meets the
    slit at the half angle) and at the hinge's height (the flange's top meets the edge at
    90 deg - the half angle)."""
    j = d.jaws
    t = j.thickness
    E, e_hat, _, _ = _edge_frame(d)
    k = 2.0 * j.length / j.width
    top = min(j.hinge[1], j.length)
    u_top = float((np.array([top / k, top]) - E) @ e_hat)
    at_slit = math.acos(float(e_hat[1]))               # edge vs the slit (x = const)
    at_top = math.acos(float(e_hat[0]))                # edge vs the flange's top (y = const)
    w = bend_radius(t) + t
    return w / math.tan(at_slit), u_top - w / math.tan(at_top)


def bend_radius(t: float) -> float:
    """Inside bend radius of the jaws' sheet: one thickness."""
    return t


def _flange_section(d: DuckbillDesign):
    """Left jaw's side flange in the beak frame: the half wedge (slit at the axis) up to the
    hinge's height, where it is at least R + t wide (:func:`flange_span`, square ends), and
    an ear round the hinge hole.

    Nothing of the flange lies above the hinge near the axis: such material would swing
    inwards, into the other jaw, as the jaws open.
    """
    j, s = d.jaws, d.spec
    g = 0.5 * s.jaw_slit
    e, H = j.hinge
    top = min(H, j.length)
    E, e_hat, n_in, _ = _edge_frame(d)
    u_lo, u_hi = flange_span(d)
    w = bend_radius(j.thickness) + j.thickness
    # the half wedge between the two square ends: on the edge, w in, up the slit, along the top
    flange = g2.polygon(np.array([E + u_lo * e_hat, E + u_hi * e_hat, E + u_hi * e_hat + w * n_in,
                                  [g, top], E + u_lo * e_hat + w * n_in]))
    # the ear round the hinge, kept R + t off the edge (out of the bend zone) beyond the span
    far = 2.0 * (j.length + j.width)
    keep = g2.polygon(np.array([E - far * e_hat + w * n_in, E + far * e_hat + w * n_in,
                                E + far * e_hat + far * n_in, E - far * e_hat + far * n_in]))
    ear = g2.circle((e, H), 0.5 * s.pin_diameter + 4.0) ^ keep       # intersection
    return g2.union([flange, ear]) - hole((e, H), _hinge_hole(d))


def relief_depth(t: float) -> float:
    """How far a bend relief reaches from the flange's outer mould line (mm): through the
    bend (R + t) and one thickness into the face."""
    return bend_radius(t) + 2.0 * t


def _relief_boxes(d: DuckbillDesign) -> list:
    """The two reliefs of the left face in the beak frame (plan): one sheet thickness wide
    along the edge outside each end of the flange, across the face's thickness."""
    t = d.jaws.thickness
    E, e_hat, n_in, _ = _edge_frame(d)
    u_lo, u_hi = flange_span(d)
    out = []
    for a, b in ((u_lo - t, u_lo), (u_hi, u_hi + t)):
        out.append(g2.polygon(np.array([E + a * e_hat - 0.5 * n_in, E + b * e_hat - 0.5 * n_in,
                                        E + b * e_hat + 3.0 * t * n_in,
                                        E + a * e_hat + 3.0 * t * n_in])))
    return out


def _flange_circles(d: DuckbillDesign) -> tuple:
    """The left flange's round hole (beak frame): the hinge, at the running fit."""
    return ((*d.jaws.hinge, 0.5 * _hinge_hole(d)),)


def _strip_section(d: DuckbillDesign, relieved: bool = False):
    """Left jaw's face (the sheet along the wedge's outer edge), in the beak frame."""
    j, s = d.jaws, d.spec
    w, h, t, g = j.width, j.length, j.thickness, 0.5 * s.jaw_slit
    a = j.half_angle
    k = 2.0 * h / w
    strip = g2.polygon(np.array([[g, g * k], [0.5 * w, h], [0.5 * w - t / math.cos(a), h],
                                 [g, t / math.sin(a) + g * k]]))
    return strip - g2.union(_relief_boxes(d)) if relieved else strip


def jaw_flat_pattern(d: DuckbillDesign, depth: float):
    """(flat profile, bend lines [(p0, p1), ...]) of the left jaw (the right one is its mirror).

    Flat frame: u along the face edge from the slit end, y across the face (the lower
    flange below y = 0, the upper above y = D).  The bends run over the flanges' span
    (:func:`flange_span`); outside it the face is a tab reaching the full depth, with a
    relief between tab and flange (one thickness wide, :func:`relief_depth` from the
    flange's outer mould line)."""
    j = d.jaws
    t = j.thickness
    E, e_hat, n_in, L = _edge_frame(d)
    bd = bend_deduction(t)
    D = depth - 2.0 * bd                                # the face between the two bends
    u_lo, u_hi = flange_span(d)
    face = g2.polygon(np.array([[0.0, 0.0], [L, 0.0], [L, D], [0.0, D]]))
    # unbent beyond the reliefs: the face's ends reach the jaw's outer depth
    tabs = [g2.polygon(np.array([[a, -bd], [b, -bd], [b, D + bd], [a, D + bd]]))
            for a, b in ((0.0, u_lo - t), (u_hi + t, L))]
    # the reliefs: from the flange side to relief_depth past the outer mould line (at the
    # flange's tangent line y = -(R + t) in the flat, the face's at -(R + t) + BA)
    y_face = -(bend_radius(t) + t) + bend_allowance(t)
    reach = y_face + (relief_depth(t) - bend_radius(t) - t)
    w = bend_radius(t) + t
    slots = [g2.polygon(np.array([[a, -w], [b, -w], [b, reach], [a, reach]]))
             for a, b in ((u_lo - t, u_lo), (u_hi, u_hi + t))]
    slots += [g2.polygon(np.array([[a, D - reach], [b, D - reach], [b, D + w], [a, D + w]]))
              for a, b in ((u_lo - t, u_lo), (u_hi, u_hi + t))]
    pieces = [g2.union([face] + tabs) - g2.union(slots)]
    circles = []
    for side in (-1.0, 1.0):
        for cx, cy, cr in _flange_circles(d):
            u, v = (np.array([cx, cy]) - E) @ e_hat, (np.array([cx, cy]) - E) @ n_in
            circles.append((float(u), float(-v if side < 0 else D + v), cr))
        rings = []
        for ring in kernel.section_rings(_flange_section(d)):
            r = ring - E
            u, v = r @ e_hat, r @ n_in
            y = -v if side < 0 else D + v
            rings.append(np.column_stack([u, y]))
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


def jaw_flat_patterns(d: DuckbillDesign, depth: float) -> list[tuple[str, Profile, list]]:
    """(part name, flat profile, bend lines) of both jaws: the right one is the left's mirror."""
    flat, bends = jaw_flat_pattern(d, depth)
    mbends = [((-a[0], a[1]), (-b[0], b[1])) for a, b in bends]
    return [("planter.jaw_left", flat, bends), ("planter.jaw_right", mirror_x(flat), mbends)]
