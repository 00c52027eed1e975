"""Meshing verification: place two tooth outlines at their poses and measure.

For a pose of gear A (centre ``cA``, rotation ``qA``) and gear B, the local
teeth of both (those within a few pitches of the contact, selected by their
rolling arc length) are placed in the world and

- their overlap area is measured by polygon intersection (the solid
  kernel's cross-sections, Clipper2 underneath);
- the angular play of A about its centre is found exactly for the polygons:
  the first vertex-to-edge contact when A turns by ``+delta`` and by ``-delta``
  (circle/segment intersections, both ways round).

From the play ``delta+ >= 0 >= delta-`` we report the backlash
``(delta+ - delta-) r_A`` at A's pitch point and the transmission error
``(delta+ + delta-) / 2`` (the deviation of the middle of the play from the
law; zero for conjugate teeth whatever their thinning).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from geargen import solid_kernel as kernel
from geargen import tolerances as tol
from geargen.planar import point_segment_distance, segment_distance
from geargen.teeth import GearProfile
from geargen.rack import RackCutter

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Pose:
    """World placement of a gear body: centre (mm) and rotation (rad, CCW)."""

    center: tuple
    rotation: float

    def apply(self, xy: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.rotation), math.sin(self.rotation)
        return xy @ np.array([[c, s], [-s, c]]) + np.asarray(self.center, dtype=float)


def local_chain(gear: GearProfile, s_contact: float, window: float) -> np.ndarray:
    """Body vertices of the tooth gaps within ``window`` (mm) of the contact.

    Gaps are taken whole (each gap with the tip land after it), so the chain is
    contiguous along the outline; the outline's seam is handled.  Shape (K, 2).
    """
    p = gear.cutter.pitch
    z = gear.teeth
    k_c = int(round((s_contact - gear.phase) / p))
    w = max(int(math.ceil(window / p)), 1)
    wanted = np.mod(np.arange(k_c - w, k_c + w + 1), z)
    ranges = gear.body_gap_ranges[wanted]
    ranges = ranges[np.argsort(ranges[:, 0])]
    # the gaps are contiguous along the outline except across its start
    breaks = np.nonzero(ranges[1:, 0] != ranges[:-1, 1])[0]
    if breaks.size:
        k = int(breaks[0]) + 1
        ranges = np.concatenate([ranges[k:], ranges[:k]])
    idx = np.concatenate([np.arange(a, b) for a, b in ranges])
    return gear.body[idx]


def _sector(chain: np.ndarray, center) -> kernel.Section:
    poly = np.vstack([np.asarray(center, dtype=float)[None, :], chain])
    return kernel.section([poly], "non_zero")


#: Boundaries this far apart (mm) give two sectors that are apart for the solid kernel too
#: (Clipper2 rounds their vertices to 1e-8 mm): their intersection is empty, area 0.
APART = 1e-6
#: Lower bounds at most this are measured exactly (2 x APART: the bounds' own rounding).
_OPEN = 2.0 * APART
#: Segments per chunk of the chains' bounding circles; poses per block of :func:`sectors_apart`.
_CHUNK = 16
_POSE_BLOCK = 64


def _chunks(chains: np.ndarray):
    """Open chains (K, L, 2): their segments in chunks (K, C, _CHUNK, 2) (starts, ends; the
    last chunk padded with copies of the last segment), each segment's middle and half
    length (its bounding circle) and each chunk's bounding circle: centre x, y and
    radius (K, C) (about the middle of the box of the chunk's starts and last end, which
    are all its segments' ends)."""
    a, b = chains[:, :-1], chains[:, 1:]
    pad = -a.shape[1] % _CHUNK
    if pad:
        a = np.concatenate([a, np.repeat(a[:, -1:], pad, axis=1)], axis=1)
        b = np.concatenate([b, np.repeat(b[:, -1:], pad, axis=1)], axis=1)
    K = a.shape[0]
    a, b = a.reshape(K, -1, _CHUNK, 2), b.reshape(K, -1, _CHUNK, 2)
    m = 0.5 * (a + b)
    h = 0.5 * np.hypot(b[..., 0] - a[..., 0], b[..., 1] - a[..., 1])
    ax, ay = np.ascontiguousarray(a[..., 0]), np.ascontiguousarray(a[..., 1])
    ex, ey = b[:, :, -1, 0], b[:, :, -1, 1]
    cx = 0.5 * (np.minimum(ax.min(axis=2), ex) + np.maximum(ax.max(axis=2), ex))
    cy = 0.5 * (np.minimum(ay.min(axis=2), ey) + np.maximum(ay.max(axis=2), ey))
    r = np.maximum(np.hypot(ax - cx[..., None], ay - cy[..., None]).max(axis=2),
                   np.hypot(ex - cx, ey - cy))
    return a, b, m, h, (cx, cy), r


def _winding(points: np.ndarray, rings: np.ndarray) -> np.ndarray:
    """Winding numbers (K,) of closed rings (K, n, 2) about points (K, 2) not on them."""
    a, b = rings, np.roll(rings, -1, axis=1)
    px, py = points[:, None, 0], points[:, None, 1]
    side = (b[..., 0] - a[..., 0]) * (py - a[..., 1]) - (px - a[..., 0]) * (b[..., 1] - a[..., 1])
    up = (a[..., 1] <= py) & (b[..., 1] > py) & (side > 0)
    down = (a[..., 1] > py) & (b[..., 1] <= py) & (side < 0)
    return np.count_nonzero(up, axis=1) - np.count_nonzero(down, axis=1)


def _chains_near(P, Q, near: np.ndarray) -> None:
    """Mark in ``near`` (K,) the poses where two chunked chains come within
    :data:`APART`: chunk circles, then segment circles, then the exact distance."""
    ap, bp, mp, hp, cp, rp = P
    aq, bq, mq, hq, cq, rq = Q
    k, i, j = np.nonzero(np.hypot(cp[0][:, :, None] - cq[0][:, None, :],
                                  cp[1][:, :, None] - cq[1][:, None, :])
                         - rp[:, :, None] - rq[:, None, :] <= _OPEN)
    if not k.size:
        return
    lb = (np.hypot(mp[k, i][:, :, None, 0] - mq[k, j][:, None, :, 0],
                   mp[k, i][:, :, None, 1] - mq[k, j][:, None, :, 1])
          - hp[k, i][:, :, None] - hq[k, j][:, None, :])                # (n, CHUNK, CHUNK)
    t, u, v = np.nonzero(lb <= _OPEN)
    if t.size:
        kt, it, jt = k[t], i[t], j[t]
        d = segment_distance(ap[kt, it, u], bp[kt, it, u], aq[kt, jt, v], bq[kt, jt, v])
        near[kt[d <= APART]] = True


def _sides_near(seg_a: np.ndarray, seg_b: np.ndarray, Q, near: np.ndarray) -> None:
    """Mark in ``near`` (K,) the poses where a chunked chain comes within :data:`APART` of
    one of the segments ``seg_a``-``seg_b`` (K, S, 2) (the other sector's radial sides)."""
    a, b, m, h, c, r = Q
    k, s, i = np.nonzero(point_segment_distance(np.stack(c, axis=-1)[:, None], seg_a[:, :, None],
                                                seg_b[:, :, None]) - r[:, None] <= _OPEN)
    if not k.size:
        return
    lb = point_segment_distance(m[k, i], seg_a[k, s][:, None], seg_b[k, s][:, None]) - h[k, i]
    t, u = np.nonzero(lb <= _OPEN)
    if t.size:
        kt, st, it = k[t], s[t], i[t]
        d = segment_distance(seg_a[kt, st], seg_b[kt, st], a[kt, it, u], b[kt, it, u])
        near[kt[d <= APART]] = True


def _padded(chains: Sequence[np.ndarray]) -> np.ndarray:
    """Chains of different lengths as one (K, L, 2) array, each padded with copies of its
    last vertex (zero-length segments: the same boundary)."""
    L = max(len(c) for c in chains)
    return np.stack([np.concatenate([c, np.repeat(c[-1:], L - len(c), axis=0)]) for c in chains])


def sectors_apart(centers_a: np.ndarray, chains_a: Sequence[np.ndarray], centers_b: np.ndarray,
                  chains_b: Sequence[np.ndarray]) -> np.ndarray:
    """(K,) bool: are the sectors (closed rings centre + chain, non-zero regions) of each
    pose certainly disjoint, their boundaries more than :data:`APART` apart?

    Boundaries that do not meet leave each ring in one face of the other's complement,
    where the other's winding number is constant; both zero (tested at one vertex) means
    neither region reaches into the other.  The boundary distance is bounded below by
    the chains' chunk and segment circles and measured exactly where those do not settle
    it; each sector's two radial sides are measured against the other's chain and sides.
    """
    K = len(chains_a)
    out = np.zeros(K, bool)
    for s in range(0, K, _POSE_BLOCK):
        sl = slice(s, s + _POSE_BLOCK)
        ca, cb = _padded(chains_a[sl]), _padded(chains_b[sl])
        oa, ob = np.asarray(centers_a[sl], float), np.asarray(centers_b[sl], float)
        P, Q = _chunks(ca), _chunks(cb)
        side_a0, side_a1 = np.stack([oa, oa], axis=1), ca[:, [0, -1]]
        side_b0, side_b1 = np.stack([ob, ob], axis=1), cb[:, [0, -1]]
        near = segment_distance(side_a0[:, :, None], side_a1[:, :, None], side_b0[:, None],
                                side_b1[:, None]).min(axis=(1, 2)) <= APART
        _chains_near(P, Q, near)
        _sides_near(side_a0, side_a1, Q, near)
        _sides_near(side_b0, side_b1, P, near)
        ring_a = np.concatenate([oa[:, None], ca], axis=1)
        ring_b = np.concatenate([ob[:, None], cb], axis=1)
        out[sl] = ~near & (_winding(ob, ring_a) == 0) & (_winding(oa, ring_b) == 0)
    return out


def overlap_area(chain_a: np.ndarray, center_a: ArrayLike, chain_b: np.ndarray,
                 center_b: ArrayLike) -> float:
    """Intersection area (mm^2) of two local sectors (chain + own centre), by the solid
    kernel.  (:func:`verify_mesh` skips the poses :func:`sectors_apart` settles: 0.)"""
    return kernel.section_area(_sector(chain_a, center_a) ^ _sector(chain_b, center_b))


def _circle_hits(points, center, seg0, seg1, max_angle):
    """Rotation angles taking each point (about ``center``) onto each segment.

    Returns an array of angles (rad) in ``(-max_angle, max_angle)``: for every
    point ``q`` and segment, the rotations ``delta`` with ``R(delta) q`` on it.
    """
    q = points - center
    R2 = np.einsum("ij,ij->i", q, q)
    th_q = np.arctan2(q[:, 1], q[:, 0])
    e0, e1 = seg0 - center, seg1 - center
    d = e1 - e0
    dd = np.einsum("ij,ij->i", d, d)
    r0 = np.einsum("ij,ij->i", e0, e0)
    r1 = np.einsum("ij,ij->i", e1, e1)
    # radial range of each segment: [closest distance, farthest endpoint]
    tc = np.clip(-np.einsum("ij,ij->i", e0, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    pc = e0 + tc[:, None] * d
    rmin2 = np.einsum("ij,ij->i", pc, pc)
    rmax2 = np.maximum(r0, r1)
    # the pairs whose circle meets the segment's radial range, rmin^2 <= R^2 <= rmax^2:
    # with the points sorted by R^2, each segment's points are one run of them
    order = np.argsort(R2, kind="stable")
    rs = R2[order]
    lo = np.searchsorted(rs, rmin2, side="left")
    counts = np.searchsorted(rs, rmax2, side="right") - lo
    counts = np.maximum(counts, 0)
    j = np.repeat(np.arange(rmin2.size), counts)
    offs = np.arange(j.size) - np.repeat(np.cumsum(counts) - counts, counts)
    i = order[np.repeat(lo, counts) + offs]
    # cheap angular prune before the exact solve: the segment must come within
    # max_angle of the point's polar angle (half its own angular extent allowed)
    mid = 0.5 * (e0 + e1)
    th_mid = np.arctan2(mid[:, 1], mid[:, 0])
    half = 0.5 * np.sqrt(dd) / np.sqrt(np.maximum(rmin2, 1e-300)) + 1e-12
    dth = np.abs(np.mod(th_mid[j] - th_q[i] + math.pi, TWO_PI) - math.pi)
    keep = dth <= max_angle + half[j]
    i, j = i[keep], j[keep]
    if i.size == 0:
        return np.zeros(0)
    A = dd[j]
    B = 2.0 * np.einsum("ij,ij->i", e0[j], d[j])
    C = r0[j] - R2[i]
    disc = np.maximum(B * B - 4.0 * A * C, 0.0)
    sq = np.sqrt(disc)
    out = []
    for t in ((-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A)):
        good = (t >= 0.0) & (t <= 1.0)
        p = e0[j[good]] + t[good, None] * d[j[good]]
        ang = np.arctan2(p[:, 1], p[:, 0]) - th_q[i[good]]
        ang = np.mod(ang + math.pi, TWO_PI) - math.pi
        out.append(ang[np.abs(ang) < max_angle])
    return np.concatenate(out)


def angular_play(chain_a: np.ndarray, center_a: ArrayLike, chain_b: np.ndarray, max_angle: float
                 ) -> tuple[float, float]:
    """Smallest turns ``(delta+, delta-)`` of A about its centre that touch B.

    Both chains are open polylines in world coordinates.  Only contacts within
    ``|delta| < max_angle`` are searched: ``delta+ = inf`` (or ``delta- = -inf``)
    when there is none.
    """
    c = np.asarray(center_a, dtype=float)
    hits = np.concatenate([
        _circle_hits(chain_a, c, chain_b[:-1], chain_b[1:], max_angle),
        -_circle_hits(chain_b, c, chain_a[:-1], chain_a[1:], max_angle),
    ])
    pos = hits[hits > 0]
    neg = hits[hits < 0]
    zero = np.any(hits == 0)
    dp = 0.0 if zero else (pos.min() if pos.size else math.inf)
    dn = 0.0 if zero else (neg.max() if neg.size else -math.inf)
    return float(dp), float(dn)


@dataclass(frozen=True)
class MeshVerification:
    """A mesh checked through a full turn (arrays over the K sample poses).

    Attributes
    ----------
    name : str
    chi : ndarray (K,)
        Law parameter of each pose (rad).
    overlap : ndarray (K,)
        Overlap area (mm^2).
    play_pos, play_neg : ndarray (K,)
        Angular play of gear A (rad).
    backlash : ndarray (K,)
        Circumferential backlash at A's pitch point (mm).
    transmission_error : ndarray (K,)
        Mid-play deviation of gear A from the law (rad).
    contact_ratio : ndarray (K,)
        Local equivalent-spur contact-ratio estimate.
    overlap_tolerance : float
        Overlap area counted as zero (mm^2).
    """

    name: str
    chi: np.ndarray = field(repr=False)
    overlap: np.ndarray = field(repr=False)
    play_pos: np.ndarray = field(repr=False)
    play_neg: np.ndarray = field(repr=False)
    backlash: np.ndarray = field(repr=False)
    transmission_error: np.ndarray = field(repr=False)
    contact_ratio: np.ndarray = field(repr=False)
    overlap_tolerance: float

    @property
    def max_overlap_area(self) -> float:
        return float(self.overlap.max())

    @property
    def min_backlash(self) -> float:
        return float(self.backlash.min())

    @property
    def max_transmission_error(self) -> float:
        return float(np.abs(self.transmission_error).max())

    @property
    def contact_ratio_min(self) -> float:
        return float(self.contact_ratio.min())

    @property
    def ok(self) -> bool:
        """No overlap beyond tolerance and play found on both sides at every pose."""
        return bool(self.max_overlap_area <= self.overlap_tolerance
                    and np.all(np.isfinite(self.play_pos)) and np.all(np.isfinite(self.play_neg)))

    def summary(self) -> dict:
        return {"name": self.name, "poses": int(self.chi.size),
                "max_overlap_area": self.max_overlap_area,
                "overlap_tolerance": self.overlap_tolerance,
                "min_backlash": self.min_backlash,
                "max_backlash": float(self.backlash.max()),
                "max_transmission_error": self.max_transmission_error,
                "contact_ratio_min": self.contact_ratio_min,
                "contact_ratio_mean": float(self.contact_ratio.mean()),
                "ok": self.ok}


def mesh_summary(checks: Sequence[MeshVerification]) -> dict:
    """The worst values over a set of mesh verifications, and each mesh's own summary.

    ``checks``: a non-empty sequence of :class:`MeshVerification` (e.g. a train's
    four meshes).  The one aggregation used by the gears command, the build's gear
    section and the interference check's gear-mesh row.
    """
    return {
        "max_overlap_area": max(v.max_overlap_area for v in checks),
        "overlap_tolerance": checks[0].overlap_tolerance,
        "min_backlash": min(v.min_backlash for v in checks),
        "max_transmission_error": max(v.max_transmission_error for v in checks),
        "contact_ratio_min": min(v.contact_ratio_min for v in checks),
        "ok": all(v.ok for v in checks),
        "meshes": [v.summary() for v in checks],
    }


def contact_ratio_estimate(kappa_a: np.ndarray, kappa_b: np.ndarray, cutter: RackCutter
                           ) -> np.ndarray:
    """Contact ratio of the equivalent spur pair of local pitch radii ``1/kappa``.

    ``eps = [sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - (r1 + r2) sin a] / (pi m cos a)``
    with ``r = 1/kappa``, ``ra = r + ha m``, ``rb = r cos a``.
    """
    a, m = cutter.alpha, cutter.module
    ha = cutter.addendum * m
    r1, r2 = 1.0 / np.asarray(kappa_a), 1.0 / np.asarray(kappa_b)
    path = (np.sqrt((r1 + ha) ** 2 - (r1 * math.cos(a)) ** 2)
            + np.sqrt((r2 + ha) ** 2 - (r2 * math.cos(a)) ** 2) - (r1 + r2) * math.sin(a))
    return path / (math.pi * m * math.cos(a))


def verify_mesh(name: str, gear_a: GearProfile, gear_b: GearProfile,
                poses: Iterable[tuple[float, float, Pose, Pose, float]], overlap_tolerance: float,
                window_pitches: float = 2.0, play_window_pitches: float = 1.0) -> MeshVerification:
    """Check a mesh at a sequence of poses.

    Overlap is measured on the gaps within ``window_pitches`` of the contact,
    the angular play on those within ``play_window_pitches``.

    Parameters
    ----------
    poses : iterable of (chi, s_contact, pose_a, pose_b, r_a)
        Law parameter, rolling arc length at the contact (mm), the two world
        poses and gear A's pitch radius at the contact (mm).
    """
    p = gear_a.cutter.pitch
    window, play_window = window_pitches * p, play_window_pitches * p
    play_limit = tol.play_search_limit(gear_a.cutter.backlash, gear_a.cutter.module)
    poses = list(poses)
    rows, wide = [], []
    for chi_i, s_i, pa, pb, r_i in poses:
        wide.append((pa.apply(local_chain(gear_a, s_i, window)),
                     pb.apply(local_chain(gear_b, s_i, window))))
        # first contacts under rotation lie on the teeth next to the pitch point
        # (contact ratio < 3); a narrower chain keeps the pair search small
        pa_chain = pa.apply(local_chain(gear_a, s_i, play_window))
        pb_chain = pb.apply(local_chain(gear_b, s_i, play_window))
        dp_i, dn_i = angular_play(pa_chain, pa.center, pb_chain, max_angle=play_limit / r_i)
        rows.append((chi_i, dp_i, dn_i, r_i, s_i))
    centers = [(pa.center, pb.center) for _, _, pa, pb, _ in poses]
    apart = sectors_apart(np.array([c[0] for c in centers], float), [w[0] for w in wide],
                          np.array([c[1] for c in centers], float), [w[1] for w in wide])
    # sectors certainly apart overlap by nothing; the kernel measures the others
    areas = [0.0 if ok else overlap_area(ca, ctr[0], cb, ctr[1])
             for ok, (ca, cb), ctr in zip(apart, wide, centers)]
    table = [(row[0], area) + row[1:] for row, area in zip(rows, areas)]
    chi, area, dp, dn, r_a, s_c = (np.array(v) for v in zip(*table))
    ka = gear_a.curve.frame(s_c)[3]
    kb = gear_b.curve.frame(s_c)[3]
    return MeshVerification(name=name, chi=chi, overlap=area, play_pos=dp, play_neg=dn,
                            backlash=(dp - dn) * r_a, transmission_error=0.5 * (dp + dn),
                            contact_ratio=contact_ratio_estimate(ka, kb, gear_a.cutter),
                            overlap_tolerance=overlap_tolerance)
