"""Sweep shapes: part profiles simplified and cut into chunks with bounding circles.

A profile's rings are simplified (Douglas-Peucker, ``sweep_tolerance``), long
edges are split (so chunk circles stay tight), and the boundary is cut into
chunks of ``CHUNK`` edges, each with a bounding circle, grouped ``GROUP`` at a
time under a second level of circles.  :mod:`export.interference.search` prunes
with these circles.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from export.parts.geometry import Profile

#: Boundary edges per chunk (bounding circle) of a sweep shape.
CHUNK = 8
#: Chunks per group (the upper level of the two-level bounding-circle tree).
GROUP = 4
#: Edges longer than this are split for the sweep, so chunk circles stay tight (mm).
MAX_EDGE = 1.0


def simplify_ring(xy: np.ndarray, tol: float) -> np.ndarray:
    """Douglas-Peucker simplification of a closed ring; deviation <= ``tol`` (mm)."""
    n = len(xy)
    if tol <= 0 or n <= 8:
        return xy
    i0 = 0
    i1 = int(np.argmax(np.hypot(*(xy - xy[0]).T)))
    keep = np.zeros(n, bool)
    keep[[i0, i1]] = True
    closed = np.vstack([xy, xy[:1]])
    stack = [(i0, i1), (i1, n)]
    while stack:
        s, e = stack.pop()
        if e - s < 2:
            continue
        p, q = closed[s], closed[e]
        seg = closed[s + 1:e]
        d = q - p
        L = math.hypot(*d)
        if L == 0:
            dist = np.hypot(*(seg - p).T)
        else:
            dist = np.abs(d[0] * (seg[:, 1] - p[1]) - d[1] * (seg[:, 0] - p[0])) / L
        k = int(np.argmax(dist))
        if dist[k] > tol:
            m = s + 1 + k
            keep[m % n] = True
            stack += [(s, m), (m, e)]
    out = xy[keep]
    return out if len(out) >= 3 else xy


def _split_long_edges(xy: np.ndarray, max_len: float) -> np.ndarray:
    """Insert vertices so no edge of the closed ring is longer than ``max_len``."""
    nxt = np.roll(xy, -1, axis=0)
    L = np.hypot(*(nxt - xy).T)
    n = np.maximum(1, np.ceil(L / max_len).astype(int))
    if n.max() == 1:
        return xy
    out = [xy[i] + (nxt[i] - xy[i]) * (np.arange(n[i])[:, None] / n[i]) for i in range(len(xy))]
    return np.concatenate(out)


@dataclass(frozen=True)
class SweepShape:
    """A profile prepared for the sweep: boundary chunks with bounding circles.

    Attributes
    ----------
    pts : ndarray (nc, CHUNK + 1, 2)
        Consecutive boundary vertices per chunk (its CHUNK edges join them;
        short chunks repeat their last vertex, giving zero-length edges).
    ab, L2 : ndarray (nc, CHUNK, 2), (nc, CHUNK)
        Edge vectors and squared lengths.
    centre, radius : ndarray (nc, 2), (nc,)
        Bounding circle per chunk.
    edges : ndarray (S, 2, 2)
        All edges (point-in-region tests).
    probe : ndarray (P, 2)
        One vertex of each outer ring (wholly-inside tests).
    c_all, r_all : bounding circle of the whole profile.
    r_cover : float
        Radius about ``c_all`` of a circle holding every chunk and group circle (the
        broad phase's bound: no chunk or group bound of the search is below its).
    """

    pts: np.ndarray
    ab: np.ndarray
    L2: np.ndarray
    centre: np.ndarray
    radius: np.ndarray
    edges: np.ndarray
    probe: np.ndarray
    c_all: np.ndarray
    r_all: float
    profile: Profile
    members: np.ndarray             # (ng, GROUP) chunk indices per group (padded by repeats)
    g_centre: np.ndarray            # (ng, 2)
    g_radius: np.ndarray            # (ng,)
    r_cover: float = 0.0

    @classmethod
    def shared(cls, profile: Profile, tol: float) -> "SweepShape":
        """:meth:`of`, made once per profile and tolerance: the build's sweeps (the machine
        stage's combined one, the check's planter and picker ones, the clearance curves)
        share the shapes of the parts they have in common.  Kept on the profile (frozen:
        its fields never change), so it lives as long as the profile."""
        memo = profile.__dict__.setdefault("_sweep_shapes", {})
        if tol not in memo:
            memo[tol] = cls.of(profile, tol)
        return memo[tol]

    @classmethod
    def of(cls, profile: Profile, tol: float) -> "SweepShape":
        chunks, edges_all = [], []
        for ring in profile.rings:
            r = _split_long_edges(simplify_ring(ring, tol), MAX_EDGE)
            closed = np.vstack([r, r[:1]])
            edges_all.append(np.stack([closed[:-1], closed[1:]], axis=1))
            for s in range(0, len(r), CHUNK):
                c = closed[s:s + CHUNK + 1]
                if len(c) < CHUNK + 1:
                    c = np.concatenate([c, np.repeat(c[-1:], CHUNK + 1 - len(c), axis=0)])
                chunks.append(c)
        pts = np.stack(chunks)
        centre, radius = _bounding_circles(pts)
        ab = pts[:, 1:] - pts[:, :-1]
        edges = np.concatenate(edges_all)
        v = edges[:, 0]
        c_all = 0.5 * (v.min(axis=0) + v.max(axis=0))
        nc = len(pts)
        members = np.minimum(np.arange(0, nc, GROUP)[:, None] + np.arange(GROUP)[None, :], nc - 1)
        g_centre, g_radius = _bounding_circles(pts[members].reshape(len(members), -1, 2))
        probes = np.array([r[0] for r in profile.outer]) if profile.outer else edges[:1, 0]
        r_all = float(np.hypot(*(v - c_all).T).max())
        r_cover = max(r_all, float((np.hypot(*(centre - c_all).T) + radius).max()),
                      float((np.hypot(*(g_centre - c_all).T) + g_radius).max()))
        return cls(pts=pts, ab=ab, L2=np.einsum("nci,nci->nc", ab, ab), centre=centre,
                   radius=radius, edges=edges, probe=probes, c_all=c_all,
                   r_all=r_all, profile=profile,
                   members=members, g_centre=g_centre, g_radius=g_radius, r_cover=r_cover)


def _bounding_circles(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centre (n, 2) of the bounding box and radius (n,) holding each point set of (n, m, 2)."""
    lo, hi = pts.min(axis=1), pts.max(axis=1)
    centre = 0.5 * (lo + hi)
    return centre, np.hypot(*(pts - centre[:, None]).transpose(2, 0, 1)).max(axis=1)
