"""The guide and distributor's parts against each other (SPEC §3b; issue 24).

The machine sweep (:func:`export.pipeline.check.check_machine`) puts the distributor's parts
against the planter's and the picker's as side-view silhouettes over their whole z extent --
a bound that cannot tell two funnels crossing at different heights apart.  Here they meet
each other in 3-D: manifold3d ``min_gap`` and intersection volumes on the posed solids.  The
turntable and its cups turn about a fixed vertical axis, so they enter as the solids of their
revolution (the disc without its cup holes, the annulus the cups sweep): what they sweep over
a whole turn, so one evaluation bounds every turntable angle and the static pairs are exact.
"""
from __future__ import annotations

import itertools
import time

from export.interference.results import Collision, PairResult, SweepResult
from export.parts.distributor import DISTRIBUTOR_JOINS, revolved_envelopes
from geargen import solid_kernel as kernel


def check_distributor(d, parts, check) -> SweepResult:
    """Every pair of the distributor's parts (``parts``: :func:`export.parts.distributor.
    file_parts`) not joined: the least 3-D gap (capped at ``check.refine_below``, then marked
    approximate) and, where it is at most ``check.contact_tolerance``, the overlap volume."""
    t0 = time.perf_counter()
    solids = revolved_envelopes(d, parts)
    cap = max(check.refine_below, check.warn_clearance)
    pairs, excluded = [], []
    for (a, sa), (b, sb) in itertools.combinations(solids, 2):
        why = DISTRIBUTOR_JOINS.get((a, b)) or DISTRIBUTOR_JOINS.get((b, a))
        if why:
            excluded.append((a, b, why))
            continue
        gap = kernel.min_gap(sa, sb, cap + 1.0)
        r = PairResult(a, b, min_clearance=min(gap, cap), angle=0.0,
                       min_gap_3d=gap if gap < cap else None, approximate=gap >= cap)
        if gap <= check.contact_tolerance:
            vol = kernel.volume(sa ^ sb)
            r.min_clearance = 0.0
            r.collisions.append(Collision(start=0.0, end=360.0, overlap_volume=vol, angle_max=0.0,
                                          overlap_area_volume=vol))
        pairs.append(r)
    return SweepResult(mechanism="distributor",
                       angle_name="turntable turn (deg); the turning parts as the solids of "
                                  "their revolution, so one pose bounds them all",
                       poses=1, pairs=pairs, excluded=excluded,
                       contact_tolerance=check.contact_tolerance,
                       warn_clearance=check.warn_clearance,
                       seconds=time.perf_counter() - t0, evaluations=1,
                       resolution="manifold3d min_gap on the solids, exact up to refine_below; "
                                  "pairs marked approximate are at least that far apart")
