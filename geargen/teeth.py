"""Teeth of a non-circular gear: the envelope of a rack cutter rolling on its pitch curve.

Rack coordinates ``(u, v)``: ``u`` along the rack's pitch line, ``v`` along the
gear's outward normal.  Rolling without slip, the rack's pitch line is tangent
to the pitch curve at the pitch point ``P(s)`` and the rack point ``(u, v)``
sits at ``X = P(s) + (u - s) T(s) + v N(s)`` (``T`` CCW tangent, ``N`` outward
normal, ``s`` arc length).  The gear profile is the envelope of the rack
profile over ``s``: a rack point is in contact when its profile normal passes
through the pitch point (the instantaneous centre of the relative motion).

For a straight flank crossing the pitch line at ``u0`` with pressure angle
``alpha`` this gives, in closed form,

    X(s) = P(s) + (u0 - s) cos(alpha) (cos(alpha) T  -/+  sin(alpha) N)

(an exact involute when the pitch curve is a circle).  The envelope has a cusp
(undercut) where ``lambda kappa(s) = tan(alpha)``, ``lambda`` the distance of the
pitch point from the flank's pitch-line crossing and ``kappa`` the curvature.
The root fillet is the envelope of the rack's tip-corner arcs (radius
``fillet * m``), the root the envelope of its tip line (the offset curve at
``-dedendum``), the tip the blank (offset curve at ``+addendum``).

Tooth ``gaps`` are centred at arc lengths ``s = phase + k p`` (``p = pi m``);
the sun is cut with phase 0 and the idler with phase ``p/2`` so that, at every
contact, a sun gap faces an idler tooth.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from geargen import tolerances as tol
from geargen.errors import ConcavePitchCurveError, PointedToothError
from geargen.pitch import PitchCurve
from geargen.polyline import (adaptive_sample, polygon_area, remove_loops, segment_intersections,
                              short_edge_mask)
from geargen.rack import RackCutter

#: Vertex kinds of a generated outline.
TIP, FLANK, FILLET, ROOT, JOIN = 0, 1, 2, 3, 4


@dataclass(frozen=True)
class GearProfile:
    """A generated gear outline in its pitch-curve (CCW polar plot) frame.

    Attributes
    ----------
    name : str
    role : {"idler", "sun"}
    teeth : int
    cutter : RackCutter
    curve : PitchCurve
    phase : float
        Arc length (mm) of the centre of gap 0.
    outline : ndarray (M, 2)
        Closed CCW outline (first vertex not repeated), mm.
    kind : ndarray (M,) int8
        TIP, FLANK, FILLET, ROOT or JOIN (an intersection vertex) per vertex.
    gap : ndarray (M,) int
        Index of the tooth gap the vertex belongs to (tip lands take the gap before).
    s : ndarray (M,)
        Rolling arc length at which the vertex was generated (mm), monotone.
    undercut : ndarray (z, 2) bool
        Per gap: [CCW-facing flank of the tooth before it, CW-facing flank of the tooth after it].
    top_land : ndarray (z,)
        Top land (mm) of the tooth after gap k (between gap k and k+1).
    mirror : bool
        True when the part's body is this outline mirrored (y -> -y): the idler.
    warnings : tuple of str
    """

    name: str
    role: str
    teeth: int
    cutter: RackCutter
    curve: PitchCurve = field(repr=False)
    phase: float
    outline: np.ndarray = field(repr=False)
    kind: np.ndarray = field(repr=False)
    gap: np.ndarray = field(repr=False)
    s: np.ndarray = field(repr=False)
    undercut: np.ndarray = field(repr=False)
    top_land: np.ndarray = field(repr=False)
    mirror: bool
    tolerance: float
    warnings: tuple = ()
    undercut_share: np.ndarray | None = field(default=None, repr=False)

    @property
    def undercut_share_max(self) -> float:
        """The largest share of a flank lost to undercut (0 without one)."""
        return 0.0 if self.undercut_share is None else float(self.undercut_share.max())

    @property
    def module(self) -> float:
        return self.cutter.module

    @property
    def undercut_flanks(self) -> int:
        return int(self.undercut.sum())

    @property
    def top_land_min(self) -> float:
        return float(self.top_land.min())

    @cached_property
    def body(self) -> np.ndarray:
        """The part outline in its body frame (mirrored for the idler), CCW, (M, 2)."""
        if not self.mirror:
            return self.outline
        return (self.outline * np.array([1.0, -1.0]))[::-1]

    @property
    def body_kind(self) -> np.ndarray:
        return self.kind[::-1] if self.mirror else self.kind

    @cached_property
    def body_gap(self) -> np.ndarray:
        """Gap index per body vertex."""
        return self.gap[::-1] if self.mirror else self.gap

    @cached_property
    def body_gap_ranges(self) -> np.ndarray:
        """``(z, 2)`` start and stop body index of each gap's contiguous run."""
        g = self.body_gap
        starts = np.nonzero(np.concatenate([[True], g[1:] != g[:-1]]))[0]
        stops = np.concatenate([starts[1:], [g.size]])
        out = np.zeros((self.teeth, 2), dtype=int)
        out[g[starts]] = np.stack([starts, stops], axis=1)
        return out

    def body_pitch(self, samples: int = 720) -> np.ndarray:
        """The pitch curve in the body frame, (samples, 2), for the REFERENCE layer."""
        chi = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
        xy = self.curve.polar(chi).xy
        return xy * np.array([1.0, -1.0]) if self.mirror else xy

    @property
    def area(self) -> float:
        return polygon_area(self.outline)

    def radii(self) -> tuple[float, float]:
        """Smallest and largest vertex radius (mm)."""
        r = np.hypot(self.outline[:, 0], self.outline[:, 1])
        return float(r.min()), float(r.max())


def _rack_offsets(c: RackCutter):
    a = c.alpha
    ca, sa = math.cos(a), math.sin(a)
    m = c.module
    rho = c.fillet * m
    vc = c.fillet_center_v
    uc = c.fillet_center_u
    v_t = c.flank_bottom_v
    v_top = (c.addendum + 0.6) * m          # beyond the blank, trimmed by the tip curve
    return dict(ca=ca, sa=sa, rho=rho, vc=vc, uc=uc, w0=c.half_width, v_t=v_t,
                v_top=v_top, hf=c.dedendum * m, ha=c.addendum * m)


def flank_cusps(curve: PitchCurve, cutter: RackCutter, gap_centers: np.ndarray,
                samples: int = 64, bisections: int = 40) -> np.ndarray:
    """Depth parameter of each flank's first envelope cusp (undercut), or NaN.

    Along a flank's dedendum contacts the pitch point sits ``lambda`` (mm)
    from the flank's pitch-line crossing; the envelope is singular where
    ``lambda kappa(s) = tan(alpha)`` first happens going down the flank.

    Returns
    -------
    ndarray (z, 2)
        ``lambda`` at the cusp for [left, right] flank of every gap; NaN where the
        flank reaches the fillet without a cusp (no undercut).
    """
    k = _rack_offsets(cutter)
    t_a = math.tan(cutter.alpha)
    lam_t = -k["v_t"] / (k["ca"] * k["sa"])
    lam = np.linspace(0.0, lam_t, samples)
    out = np.full((gap_centers.size, 2), np.nan)
    for side, (base, sign) in enumerate(((gap_centers - k["w0"], 1.0), (gap_centers + k["w0"], -1.0))):
        def g(l):                      # lambda kappa - tan(alpha) at depth l, shape like l
            s = base[:, None] + sign * l
            return l * curve.frame(s.ravel())[3].reshape(s.shape) - t_a
        val = g(np.broadcast_to(lam, (base.size, samples)))
        hit = val >= 0
        has = hit.any(axis=1)
        if not has.any():
            continue
        j = np.argmax(hit, axis=1)                       # first sample at or past the cusp
        lo = lam[np.maximum(j - 1, 0)].astype(float)
        hi = lam[j].astype(float)
        for _ in range(bisections):
            mid = 0.5 * (lo + hi)
            past = g(mid[:, None])[:, 0] >= 0
            hi = np.where(past, mid, hi)
            lo = np.where(past, lo, mid)
        out[has, side] = hi[has]
    return out


def undercut_share(cutter: RackCutter, cusps: np.ndarray) -> np.ndarray:
    """Per flank (as :func:`flank_cusps`), the share of the generating rack flank's
    height (from the gear's tip line, +h_a, down to the flank/fillet tangency, v_t)
    that lies below the envelope's cusp: the involute the undercut removes.  0 where
    there is no cusp.  A lower bound: the fillet trochoid that crosses the flank above
    the cusp removes a little more."""
    k = _rack_offsets(cutter)
    bottom = -k["v_t"]                                 # depth of the tangency (mm, > 0)
    cusp_depth = np.nan_to_num(cusps, nan=np.inf) * k["ca"] * k["sa"]
    return np.clip((bottom - np.minimum(cusp_depth, bottom)) / (k["ha"] + bottom), 0.0, 1.0)


def _gap_pieces(curve: PitchCurve, c: RackCutter, centers: np.ndarray, tolerance: float,
                cusps: np.ndarray | None = None):
    """Envelope pieces of every gap in CCW order: per gap a list of (xy, kind, s).

    Undercut flanks (``cusps`` not NaN) are generated only down to their cusp:
    the branch beyond it lies inside the cut.
    """
    k = _rack_offsets(c)
    ca, sa, rho, vc, uc, w0 = k["ca"], k["sa"], k["rho"], k["vc"], k["uc"], k["w0"]
    z = centers.size

    # offsets (du, dv) of the contact point from the pitch point, in the rolling
    # frame, for each rack piece; pieces are sampled in chi (no arc-length inversion)
    def left_flank(b, s):
        lam = centers[b] - w0 - s
        return lam * ca * ca, lam * ca * sa

    def right_flank(b, s):
        lam = centers[b] + w0 - s
        return lam * ca * ca, -lam * ca * sa

    def fillet(sign):
        def f(b, s):
            cu = centers[b] + sign * uc
            du, dv = cu - s, np.full_like(s, vc)
            L = np.hypot(du, dv)
            return cu + rho * du / L - s, vc + rho * dv / L
        return f

    def root(b, s):
        return np.zeros_like(s), np.full_like(s, -k["hf"])

    def by_chi(offsets):
        def f(b, chi):
            P, T, N, _, s = curve.frame_chi(chi)
            du, dv = offsets(b, s)
            return P + du[:, None] * T + dv[:, None] * N
        return f

    cl, cr = centers - uc, centers + uc
    d_t = -k["v_t"] / (ca * sa)              # pitch point offset at the flank/fillet tangency
    d_top = k["v_top"] / (ca * sa)
    lam_end = np.full((centers.size, 2), d_t) if cusps is None else np.where(np.isnan(cusps), d_t, cusps)
    spans = [  # (function, start s, end s, kind) in CCW spatial order
        (left_flank, centers - w0 - d_top, centers - w0 + lam_end[:, 0], FLANK),
        (fillet(-1), cl + (-vc) * ca / sa, cl, FILLET),
        (root, cl, cr, ROOT),
        (fillet(+1), cr, cr - (-vc) * ca / sa, FILLET),
        (right_flank, centers + w0 - lam_end[:, 1], centers + w0 + d_top, FLANK),
    ]
    pieces = []
    for f, lo, hi, kind in spans:
        if kind == ROOT and np.all(hi - lo <= 0):
            continue
        sampled = adaptive_sample(by_chi(f), curve.chi_at(lo), curve.chi_at(hi), tolerance)
        pieces.append([(curve.arclength(t), xy, kind) for t, xy in sampled])
    gaps = []
    for g in range(z):
        gaps.append([(p[g][1], np.full(len(p[g][0]), p[g][2], np.int8), p[g][0]) for p in pieces])
    return gaps


def _join_gap(pieces, undercut_lr):
    """Concatenate a gap's pieces; at an undercut flank the fillet starts at its
    point nearest the cusp (its stretch before that lies in the swallowtail,
    inside the cut), and any remaining crossing is removed by the caller."""
    pieces = list(pieces)
    fl = [n for n, (_, kind, _) in enumerate(pieces) if kind[0] == FILLET]

    def nearest_on(xy, q):
        """Segment index and point of polyline ``xy`` nearest to ``q``."""
        a, d = xy[:-1], np.diff(xy, axis=0)
        t = np.clip(np.einsum("ij,ij->i", q - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
        p = a + t[:, None] * d
        k = int(np.argmin(np.hypot(*(p - q).T)))
        return k, p[k]

    def cut(piece, k, t, q, keep_tail):
        """Split a piece at the point ``q`` on segment ``k`` (fraction ``t``)."""
        xy, kind, s = piece
        sq = s[k] + t * (s[k + 1] - s[k])
        if keep_tail:
            return (np.vstack([q, xy[k + 1:]]), np.concatenate([[JOIN], kind[k + 1:]]),
                    np.concatenate([[sq], s[k + 1:]]))
        return (np.vstack([xy[:k + 1], q]), np.concatenate([kind[:k + 1], [JOIN]]),
                np.concatenate([s[:k + 1], [sq]]))

    # where the fillet envelope crosses the flank above its cusp, both are cut at
    # the crossing (the swallowtail between is inside the cut); where it passes
    # the cusp without a resolvable crossing, it starts at its point nearest the cusp
    if undercut_lr[0] and fl:
        n = fl[0]
        F, Fi = pieces[n - 1], pieces[n]
        i, j, ta, tb = segment_intersections(F[0], Fi[0])
        if i.size:
            m = int(np.argmin(j + tb))
            q = F[0][i[m]] + ta[m] * (F[0][i[m] + 1] - F[0][i[m]])
            pieces[n - 1] = cut(F, i[m], ta[m], q, keep_tail=False)
            pieces[n] = cut(Fi, j[m], tb[m], q, keep_tail=True)
        else:
            k, q = nearest_on(Fi[0], F[0][-1])
            pieces[n] = cut(Fi, k, 0.0, q, keep_tail=True)
    if undercut_lr[1] and fl:
        n = fl[-1]
        Fi, F = pieces[n], pieces[n + 1]
        j, i, tb, ta = segment_intersections(Fi[0], F[0])
        if i.size:
            m = int(np.argmax(j + tb))
            q = F[0][i[m]] + ta[m] * (F[0][i[m] + 1] - F[0][i[m]])
            pieces[n] = cut(Fi, j[m], tb[m], q, keep_tail=False)
            pieces[n + 1] = cut(F, i[m], ta[m], q, keep_tail=True)
        else:
            k, q = nearest_on(Fi[0], F[0][0])
            pieces[n] = cut(Fi, k, 1.0, q, keep_tail=False)
    xy = np.concatenate([p[0] for p in pieces])
    kind = np.concatenate([p[1] for p in pieces])
    s = np.concatenate([p[2] for p in pieces])
    # pieces meet end to start: drop the repeated junction vertices
    keep = np.concatenate([[True], np.hypot(*np.diff(xy, axis=0).T) > 1e-12])
    return xy[keep], kind[keep], s[keep]


def generate_gear(curve: PitchCurve, teeth: int, cutter: RackCutter, *, phase: float = 0.0,
                  tolerance: float = tol.CHORDAL_TOLERANCE, name: str = "",
                  mirror: bool | None = None) -> GearProfile:
    """Cut a gear on ``curve`` with ``teeth`` teeth by rolling ``cutter`` on it.

    Parameters
    ----------
    curve : PitchCurve
        Its perimeter must equal ``pi m z`` (see :func:`geargen.gears.size_pair`).
    teeth : int
    cutter : RackCutter
    phase : float
        Arc length of gap 0's centre (mm).
    tolerance : float
        Chordal tolerance of the outline (mm).
    mirror : bool, optional
        Body is the mirror image (default: True for the idler).

    Raises
    ------
    ConcavePitchCurveError
        If the pitch curve has a concave stretch.
    ValueError
        If the perimeter does not match ``pi m z``.
    """
    p = cutter.pitch
    L = curve.perimeter
    if abs(L - p * teeth) > tol.TOOTH_COUNT_RTOL * L * 1e3:
        raise ValueError(f"perimeter {L:.9g} mm != pi m z = {p * teeth:.9g} mm")
    s_check = np.linspace(0.0, L, 4096, endpoint=False)
    kappa = curve.frame(s_check)[3]
    if kappa.min() <= 0:
        bad = s_check[kappa <= 0]
        chi = np.degrees(curve.chi_at(bad[[0, -1]]))
        raise ConcavePitchCurveError(
            f"{name or curve.role} pitch curve is concave for chi in about "
            f"[{chi[0]:.1f}, {chi[1]:.1f}] deg (min curvature {kappa.min():.4g} 1/mm): "
            "a rack cutter cannot generate it; change the law or use a pinion-shaper "
            "cutter (not implemented)")
    warnings = []
    rho_min = 1.0 / kappa.max()
    if cutter.dedendum * cutter.module >= rho_min:
        warnings.append(f"dedendum {cutter.dedendum * cutter.module:.4g} mm exceeds the smallest "
                        f"pitch radius of curvature {rho_min:.4g} mm: root loops trimmed")
    centers = phase + p * np.arange(teeth)
    cusps = flank_cusps(curve, cutter, centers)
    undercut = np.isfinite(cusps)
    share = undercut_share(cutter, cusps)
    gaps = [_join_gap(pcs, undercut[g]) for g, pcs in enumerate(
        _gap_pieces(curve, cutter, centers, tolerance, cusps))]

    # tip curve (blank) sampled over one turn plus a pitch either side
    ha = cutter.addendum * cutter.module

    def tip_f(b, chi):
        P, T, N, _, _ = curve.frame_chi(chi)
        return P + ha * N
    tip_chi, tip_xy = adaptive_sample(tip_f, curve.chi_at(np.array([phase - 1.5 * p])),
                                      curve.chi_at(np.array([phase + L + 1.5 * p])), tolerance,
                                      n0=8 * teeth)[0]
    tip_s = curve.arclength(tip_chi)

    trimmed = []
    for g, (xy, kind, s) in enumerate(gaps):
        xy, kind, s, inserted = remove_loops(xy, kind, s)
        kind[inserted] = JOIN
        w = (tip_s > centers[g] - p) & (tip_s < centers[g] + p)
        idx = np.nonzero(w)[0]
        tip_local = tip_xy[idx[0] - 1: idx[-1] + 2]
        tip_local_s = tip_s[idx[0] - 1: idx[-1] + 2]
        i, j, ta, tb = segment_intersections(xy, tip_local)
        if i.size < 2:
            raise ValueError(f"gap {g}: flanks do not reach the tip curve (tooth too thin?)")
        first, last = np.argmin(i + ta), np.argmax(i + ta)
        pa = xy[i[first]] + ta[first] * (xy[i[first] + 1] - xy[i[first]])
        pb = xy[i[last]] + ta[last] * (xy[i[last] + 1] - xy[i[last]])
        sa_tip = tip_local_s[j[first]] + tb[first] * (tip_local_s[j[first] + 1] - tip_local_s[j[first]])
        sb_tip = tip_local_s[j[last]] + tb[last] * (tip_local_s[j[last] + 1] - tip_local_s[j[last]])
        seg = slice(i[first] + 1, i[last] + 1)
        trimmed.append(dict(xy=np.vstack([pa, xy[seg], pb]),
                            kind=np.concatenate([[JOIN], kind[seg], [JOIN]]).astype(np.int8),
                            s=np.concatenate([[s[i[first]]], s[seg], [s[i[last]]]]),
                            tip_a=sa_tip, tip_b=sb_tip))

    out_xy, out_kind, out_gap, out_s, top_land = [], [], [], [], np.zeros(teeth)
    for g, t in enumerate(trimmed):
        nxt = trimmed[(g + 1) % teeth]
        sa_next = nxt["tip_a"] + (L if g == teeth - 1 else 0.0)
        out_xy.append(t["xy"])
        out_kind.append(t["kind"])
        out_gap.append(np.full(len(t["xy"]), g))
        out_s.append(t["s"])
        inside = (tip_s > t["tip_b"]) & (tip_s < sa_next)
        land = tip_xy[inside]
        out_xy.append(land)
        out_kind.append(np.full(len(land), TIP, np.int8))
        out_gap.append(np.full(len(land), g))
        out_s.append(tip_s[inside])
        if sa_next > t["tip_b"]:
            pts = np.vstack([t["xy"][-1], land, nxt["xy"][0]])
            top_land[g] = float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
        else:
            top_land[g] = sa_next - t["tip_b"]     # negative: pointed, flanks cross below the tip
    if np.any(top_land <= 0):
        raise PointedToothError(f"pointed teeth (flanks cross below the tip curve, top land "
                                f"{top_land.min():.4g} mm): reduce the addendum or the backlash")
    if top_land.min() < tol.top_land_warning(cutter.module):
        warnings.append(f"top land {top_land.min():.4g} mm < {tol.TOP_LAND_MIN_MODULE} m")
    n_under = int(undercut.sum())
    if n_under:
        warnings.append(f"{n_under} of {2 * teeth} flanks undercut")
    outline, kind = np.concatenate(out_xy), np.concatenate(out_kind)
    # no edge a float32 STL would collapse (a JOIN can land nanometres from a sample)
    keep = short_edge_mask(outline, tol.min_edge(tolerance, float(np.hypot(*outline.T).max())),
                           fixed=kind == JOIN)
    return GearProfile(name=name or curve.role, role=curve.role, teeth=teeth, cutter=cutter,
                       curve=curve, phase=phase, outline=outline[keep],
                       kind=kind[keep], gap=np.concatenate(out_gap)[keep],
                       s=np.concatenate(out_s)[keep], undercut=undercut, top_land=top_land,
                       mirror=(curve.role == "idler") if mirror is None else mirror,
                       tolerance=tolerance, warnings=tuple(warnings), undercut_share=share)
