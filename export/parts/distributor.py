"""The guide and rotary distributor as parts (SPEC §3b), from :mod:`linkage.distributor`.

Files (each part in its own frame, extruded along its z):
- ``turntable`` (plate): disc with the cups' holes and the shaft bore;
- ``floor`` (plate): the stationary disc the bottomless cups slide over, every cup's flap:
  one drop hole over the beak;
- ``cup`` (tube, made ``cups`` times), ``frame`` (plate beside the disc holding floor and axis);
- ``funnel_k`` (one per claw): chute floor, side walls, back wall and vertical outlet, built in
  the funnel's vertical plane (x' along its run, y up, z' across), printed as one body.

In the machine (planter frame, y up, z across the row) the turntable's axis is vertical,
so its parts are placed by 3-D transforms (:func:`posed_solids`); for the planar sweep
(:func:`sweep_parts`) each enters as its side-view silhouette over its whole z extent --
the cups as the envelope of their revolution -- which bounds the part at every turn.
"""
from __future__ import annotations

import math

import numpy as np

from export.parts.geometry import Part, Prism, Profile, ccw, circle_ring, rigid
from geargen import solid_kernel as kernel
from linkage.distributor import FUNNEL_SHEET

#: Shaft bore of the turntable and the floor (mm).
SHAFT_BORE = 20.0
#: Rim of the plates beyond the cups (mm), as in export.pipeline.distributor.
PLATE_RIM = 15.0
#: Sheet of the funnels and the frame plate (mm).
SHEET = FUNNEL_SHEET
FRAME_THICKNESS = 8.0
#: The frame plate stands this far beyond the turntable's edge (mm).
FRAME_GAP = 5.0
COLOR = (120, 170, 200, 255)
POT_COLOR = (150, 110, 60, 255)


def _rect(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def disc_radius(d) -> float:
    return d.radius + 0.5 * d.cup_outer + PLATE_RIM


def _disc(d, holes) -> Profile:
    return Profile((circle_ring((0.0, 0.0), disc_radius(d)),
                    circle_ring((0.0, 0.0), 0.5 * SHAFT_BORE)[::-1],
                    *[h[::-1] for h in holes]))


def _funnel_frame(d, f):
    """(origin, run unit (x, z), run length, rise) of a funnel's plane frame."""
    run = np.array([f.outlet[0] - f.mouth[0], f.outlet[2] - f.mouth[2]])
    L = float(np.hypot(*run))
    u = run / L if L > 1e-9 else np.array([1.0, 0.0])
    return np.array(f.mouth, float), u, L, f.mouth[1] - f.outlet[1]


def funnel_prisms(d, f) -> tuple:
    """The funnel in its plane frame (origin at the landing point on the chute floor): three
    slabs across the channel -- a side wall, the middle (chute floor, back wall and the
    outlet's two walls, united in the plane), the other side wall -- stacked like the
    housing's plates (a 2-D union per slab keeps the body clean)."""
    _, _, L, H = _funnel_frame(d, f)
    w = 0.5 * (d.pot.top_diameter + d.cfg.outlet_clearance)        # half the channel's width
    t, hw = SHEET, d.cfg.hopper_height
    tl = H / L if L > 1e-9 else 0.0                            # the floor's slope

    def fl(x):                                                 # the floor's top at x'
        return -x * tl
    tv = t * math.hypot(1.0, tl)                               # vertical thickness of the floor
    back = -(w + t)                                            # back wall's outer face (x')
    xo = L - w                                                 # outlet's near wall, inner face
    yo = -H                                                    # outlet top
    ybot = yo - d.cfg.outlet_length
    # the middle: back wall, chute floor and the outlet's near wall as one ring; the far wall
    # (joined to them through the side walls)
    chute = np.array([[back, fl(back) - tv], [xo - t, fl(xo - t) - tv], [xo - t, ybot], [xo, ybot],
                      [xo, fl(xo)], [back + t, fl(back + t)], [back + t, fl(back) + hw],
                      [back, fl(back) + hw]])
    far = _rect(L + w, ybot, L + w + t, yo + hw)
    middle = Profile((ccw(chute), far))
    side = Profile((ccw(np.array([
        [back, fl(back) - tv], [xo - t, fl(xo - t) - tv], [xo - t, ybot], [L + w + t, ybot],
        [L + w + t, yo + hw], [back, fl(back) + hw]])),))
    wt = w + t
    return (Prism(side, -wt, -w, "side wall"), Prism(middle, -w, w, "chute"),
            Prism(side, w, wt, "side wall"))


def file_parts(d, material: str) -> list[Part]:
    """The distributor's parts in their own frames (what the workshop cuts and prints)."""
    t = d.cfg.plate_thickness
    holes = [circle_ring((d.radius * math.cos(a), d.radius * math.sin(a)), 0.5 * d.cup_outer)
             for a in np.radians(d.pitch * np.arange(d.cups))]
    ha = -math.radians(d.hole_angle)          # the part's y is the machine's -z (see _axis_to_y)
    hole = circle_ring((d.radius * math.cos(ha), d.radius * math.sin(ha)),
                       0.5 * (d.pot.top_diameter + d.cfg.hole_clearance))
    ring = Profile((circle_ring((0.0, 0.0), 0.5 * d.cup_outer),
                    circle_ring((0.0, 0.0), 0.5 * d.bore)[::-1]))
    fh, fw = frame_size(d)
    frame = Profile((_rect(0.0, 0.0, fw, fh),
                     circle_ring((0.5 * fw, 15.0), 4.0)[::-1],
                     circle_ring((0.5 * fw, fh - 15.0), 4.0)[::-1]))
    parts = [Part("distributor.turntable", (Prism(_disc(d, holes), 0.0, t),), plate=True,
                  material=material, color=COLOR, note="turns about the vertical axis"),
             Part("distributor.floor", (Prism(_disc(d, [hole]), 0.0, t),), plate=True,
                  material=material, color=COLOR, note="fixed: the cups' flap, one drop hole"),
             Part("distributor.cup", (Prism(ring, 0.0, d.cup_top - d.cup_bottom),), plate=False,
                  material=material, color=COLOR, quantity=d.cups, note="bottomless cup"),
             Part("distributor.frame", (Prism(frame, 0.0, FRAME_THICKNESS),), plate=True,
                  material=material, color=COLOR, note="fixed: holds the floor and the axis")]
    for f in d.funnels:
        parts.append(Part(f"distributor.funnel_{f.claw + 1}", funnel_prisms(d, f), plate=False,
                          material=material, color=COLOR, note=f"guide funnel of claw {f.claw + 1}"))
    return parts


def frame_size(d) -> tuple[float, float]:
    """(height, width) of the frame plate: from the floor's underside to the cups' tops, as
    wide as the turntable."""
    return d.cup_top + 10.0 - (d.floor_top - d.cfg.plate_thickness), 2.0 * disc_radius(d)


# ---------------------------------------------------------------------- machine frame
def _axis_to_y(cx: float, y0: float, cz: float) -> np.ndarray:
    """3x4 rigid: a part frame with z up (its plate's normal) -> machine (x, y, z): its x along
    x, its y along -z, origin at (cx, y0, cz); a part angle a is the machine's theta = -a."""
    return np.array([[1.0, 0.0, 0.0, cx], [0.0, 0.0, 1.0, y0], [0.0, -1.0, 0.0, cz]])


def _funnel_to_machine(d, f) -> np.ndarray:
    o, u, _, _ = _funnel_frame(d, f)
    ux, uz = u
    # x' -> (ux, 0, uz), y' -> y, z' -> (-uz, 0, ux): a rotation (determinant 1)
    return np.array([[ux, 0.0, -uz, o[0]], [0.0, 1.0, 0.0, o[1]], [uz, 0.0, ux, o[2]]])


def posed_solids(d, parts: list[Part], t: float):
    """(name, solid, rgba) of every distributor part at time t (s from the throw)."""
    by = {p.name: p for p in parts}
    cx, cz = d.center
    out = []
    a = -math.radians(float(d.cup_angle(0, t)))     # part angle of the machine's theta
    spin = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0],
                     [0.0, 0.0, 1.0]])
    M = _axis_to_y(cx, d.turntable_y[0], cz)
    tt = kernel.transformed(by["distributor.turntable"].solid(), np.hstack([spin, np.zeros((3, 1))]))
    out.append(("distributor.turntable", kernel.transformed(tt, M), COLOR))
    out.append(("distributor.floor", kernel.transformed(
        by["distributor.floor"].solid(), _axis_to_y(cx, d.floor_top - d.cfg.plate_thickness, cz)),
        COLOR))
    cup = by["distributor.cup"].solid()
    for k in range(d.cups):
        x, z = d.cup_xz(k, t)
        out.append((f"distributor.cup_{k}", kernel.transformed(cup, _axis_to_y(x, d.cup_bottom, z)),
                    COLOR))
    fh, fw = frame_size(d)
    x0 = cx + disc_radius(d) + FRAME_GAP
    # the frame stands in the (y, z) plane: its x along -z, its y along y, its z along x
    Mf = np.array([[0.0, 0.0, 1.0, x0], [0.0, 1.0, 0.0, d.floor_top - d.cfg.plate_thickness],
                   [-1.0, 0.0, 0.0, cz + 0.5 * fw]])
    out.append(("distributor.frame", kernel.transformed(by["distributor.frame"].solid(), Mf), COLOR))
    for f in d.funnels:
        name = f"distributor.funnel_{f.claw + 1}"
        out.append((name, kernel.transformed(by[name].solid(), _funnel_to_machine(d, f)), COLOR))
    return out


def _silhouette(name, solid, note: str) -> Part:
    """A static part in the machine frame: the side view (x, y) of ``solid`` (its convex
    hull's projection) over its whole z extent."""
    v, _ = kernel.mesh_arrays(solid)
    from scipy.spatial import ConvexHull
    xy = v[:, :2]
    ring = xy[ConvexHull(xy).vertices]
    return Part(name, (Prism(Profile((ring,)), float(v[:, 2].min()), float(v[:, 2].max())),),
                plate=False, files=False, color=COLOR, note=note)


def sweep_parts(d, parts: list[Part]) -> list[Part]:
    """The distributor in the machine sweep: static silhouettes (the turntable and the cups
    as the envelope of their turn)."""
    solids = {n: s for n, s, _ in posed_solids(d, parts, 0.0)}
    cx, cz = d.center
    out = []
    rd = disc_radius(d)
    r_c = d.radius + 0.5 * d.cup_outer
    for name, (y0, y1), r in (("distributor.turntable", d.turntable_y, rd),
                              ("distributor.cups", (d.cup_bottom, d.cup_top), r_c)):
        out.append(Part(name, (Prism(Profile((_rect(cx - r, y0, cx + r, y1),)), cz - r, cz + r),),
                        plate=False, files=False, color=COLOR, note="envelope of its turn"))
    for name in ("distributor.floor", "distributor.frame") + tuple(
            f"distributor.funnel_{f.claw + 1}" for f in d.funnels):
        out.append(_silhouette(name, solids[name], "fixed"))
    return out


#: Pairs of :func:`revolved_envelopes` joined by design (never swept) -> why.
DISTRIBUTOR_JOINS = {("distributor.turntable", "distributor.cups"):
                     "joined: the cups sit in the turntable's holes and turn with it"}


def revolved_envelopes(d, parts: list[Part]) -> list:
    """(name, 3-D solid) of the distributor in the machine frame for its own interference
    check: the turntable and the cups as the solids of their revolution about the axis (the
    disc without its cup holes; the annulus the cups sweep, between their bottom and top), the
    floor, the frame and the funnels as posed."""
    cx, cz = d.center
    r_in, r_out = d.radius - 0.5 * d.cup_outer, d.radius + 0.5 * d.cup_outer
    disc = Profile((circle_ring((0.0, 0.0), disc_radius(d)),
                    circle_ring((0.0, 0.0), 0.5 * SHAFT_BORE)[::-1]))
    annulus = Profile((circle_ring((0.0, 0.0), r_out), circle_ring((0.0, 0.0), r_in)[::-1]))
    turning = []
    for name, profile, (y0, y1) in (("distributor.turntable", disc, d.turntable_y),
                                    ("distributor.cups", annulus, (d.cup_bottom, d.cup_top))):
        solid = Prism(profile, 0.0, y1 - y0).solid()
        turning.append((name, kernel.transformed(solid, _axis_to_y(cx, y0, cz))))
    fixed = [(n, s) for n, s, _ in posed_solids(d, parts, 0.0)
             if n != "distributor.turntable" and not n.startswith("distributor.cup_")]
    return turning + fixed


def pot_part(d, k: int) -> Part:
    """Pot k for the animation: its side view (top diameter x height about its centre)."""
    r, h = 0.5 * d.pot.top_diameter, 0.5 * d.pot.height
    return Part(f"pot_{k}", (Prism(Profile((_rect(-r, -h, r, h),)), -r, r),), plate=False,
                files=False, color=POT_COLOR)


def pot_transforms(centres) -> np.ndarray:
    """(K, 3, 3) planar transforms putting a pot's centre at ``centres`` (K, 2); NaN rows
    (the pot not in the machine then) collapse it to nothing at the origin."""
    c = np.asarray(centres, float)
    T = rigid(np.zeros(len(c)), np.nan_to_num(c[:, 0]), np.nan_to_num(c[:, 1]))
    T[np.isnan(c[:, 0])] = 0.0
    return T
