"""The duckbill's timing designed for the planter (SPEC §1c): opening start, rise length and
jaw angle searched within the cam limits to meet the release requirement.

Public API
----------
``SEARCHABLE``: the quantities the search may set (``open_start``, ``fully_open`` - its
rise length after ``open_start`` - and ``jaw_angle``); a ``DuckbillSpec.search`` lists the
ones the user left to it (:mod:`linkage.duckbill_config`: every one not given).
``plan_planting(spec, design, case, seedling, *, forward_speed=None, sense=None, key=...)
-> (DuckbillDesign, PlantingProcess, checks)``
    The duckbill for one planter design and carrier sense, its planting process and the
    release requirement's checks.  With nothing to search, the spec's own timing.

The search: every candidate (open_start 0..60 deg after target 1 in steps of 5, rise 10..60
deg, jaw angle from the one the pot needs up to +6 deg within the hinge limit) is screened on
the cam limits (pressure angle, the pitch curve's convex radius over roller + margin, on
CAM_GRID cam angles) and on a cheap estimate of the process on a 0.5 deg grid of shared
poses (release depth over the required, the bottom tolerance over the release height above
the lowest point, the released-pot clearance over its margin, mm); the ranking keeps the cam
limits first, then the largest smallest margin (a maximin: everything met where it is >= 0).
A finer grid (1 deg, 0.5 deg of jaw) about the best, then the exact
:func:`linkage.process.planting_process` of the best EXACT_BEST decides (the tip-speed limit
counts there).  Candidates whose windows cannot be met are skipped; if none is left, the
spec's own timing is the answer.  The estimates are made for many candidates at once
(:mod:`linkage.duckbill_search`: one jaw angle's cam programs on (candidates, samples)
arrays); the released-pot clearance, most of the cost, is found at the release for every
candidate, then over the rest of its time in the soil best ceiling first (the cheap
margins and the clearance at the release bound a score from above), until EXACT_BEST
scores beat every ceiling left: the answer is the exhaustive search's (``_BOUND = False``).

A timing the config fixes that this design cannot meet (a window missed by some degrees) is
not an input error but the design's verdict: the timing is searched instead and a failed
``planting.timing`` check says which key misses by how much (exit 1, every figure kept).

The search is a pure function of its arguments (about 0.6 s of CPU for the seed case): a
process keeps the last PLANS_KEPT answers, keyed by the arguments' pickled bytes (exact:
-0.0 and 0.0 are different keys), and hands out deep copies, so a caller that changes its
answer changes no later one.  A build asks once; a process that asks again for the same
planter (``geargen assemble`` after ``build`` in one process, a sweep worker whose cases
vary other tables, the test suite) gets the same answer without the search.
"""
from __future__ import annotations

import copy
import math
import pickle
import threading
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from geargen.errors import ConfigError
from linkage.duckbill import check_pot_fits_beak, design_duckbill, duckbill_drive
from linkage.duckbill_cam import CamGeometry, cam_program, follower_pivot
from linkage.duckbill_config import DuckbillSpec
from linkage.duckbill_events import resolve_timing
from linkage.duckbill_search import (Grid, cam_margins, release_indices, released_clearances,
                                     soil_exits)
from linkage.duckbill_jaws import jaw_geometry
from linkage.planter_case import sense_sign
from geargen.verdict import Verdict
from linkage.process import PlantingProcess, planting_process, process_checks

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign
    from linkage.planter_case import PlanterCase, PlanterDesign
    from linkage.seedling_config import Seedling

SEARCHABLE = ("open_start", "fully_open", "jaw_angle")
#: Coarse grid (deg): open_start after target 1, rise length, jaw angle above the needed one.
OPEN_STARTS = np.arange(0.0, 60.01, 5.0)
RISES = np.arange(10.0, 60.01, 5.0)
JAW_EXTRA = (0.0, 1.0, 2.0, 4.0, 6.0)
CAM_GRID = 720              # cam angles for the candidates' pressure angle and curvature
EXACT_BEST = 3              # candidates checked exactly
CLEAR_BATCH = 8             # candidates whose released-pot clearance is estimated at once
PLANS_KEPT = 16             # plan_planting answers a process keeps (module doc)
_plans: dict[bytes, tuple] = {}
_plans_lock = threading.Lock()
_BOUND = True               # False: every candidate scored (the exhaustive reference of the tests)


def _estimates(spec, design, case, jaws, sense, cands, key, cache, grid, opening, need):
    """[(candidate, within the cam limits, jaw angles on the grid, index of the estimated
    release)] of the candidates whose windows can be met and whose jaws release the pot,
    in their order; the cam and the release of one jaw angle's candidates at once
    (:mod:`linkage.duckbill_search`)."""
    groups: dict = {}
    for c in cands:
        groups.setdefault(c[2], []).append(c)
    law = cache["law"]          # the design's, built once per search
    pivot, alpha_c = follower_pivot(spec)
    found = {}
    for jaw_deg, group in groups.items():
        jaw_open = math.radians(jaw_deg)
        if jaw_deg not in cache:
            try:
                cache[jaw_deg] = resolve_timing(
                    replace(spec, timing=(0.0, 1.0) + tuple(spec.timing[2:])),
                    design, case, jaws, jaw_open, key, sense)
            except ConfigError:
                cache[jaw_deg] = None
        base = cache[jaw_deg]
        if base is None:
            continue
        met = [c for c in group
               if 0 <= math.radians(c[0]) < math.radians(c[1]) < sense * base.soil_exit]
        if not met or not math.isfinite(alpha_c):
            continue
        drive_key = ("drive", jaw_deg)
        if drive_key not in cache:
            try:
                cache[drive_key] = duckbill_drive(spec, design, case, jaws, pivot, alpha_c,
                                                  jaw_open, key)
            except ConfigError:
                cache[drive_key] = None
        drive = cache[drive_key]
        if drive is None:
            continue
        chis = [(sense * math.radians(c[0]), sense * math.radians(c[1])) + base.chi[2:]
                for c in met]
        gammas = law.beta(np.array(chis).ravel()).reshape(len(met), -1)
        programs, t_os = [], []
        for chi, gamma in zip(chis, gammas):
            timing = replace(base, chi=chi, gamma=tuple(float(v) for v in gamma))
            programs.append(cam_program(timing, drive.swing_open, spec))
            t_os.append(grid.sense * timing.chi[0])
        cam = CamGeometry(program=programs[0], pivot=pivot, lever=spec.lever_length,
                          base_radius=spec.base_radius, roller_radius=spec.roller_radius,
                          alpha_closed=alpha_c)
        margin = cam_margins(spec, programs, cam, CAM_GRID)
        delta, k = release_indices(grid, programs, cam, drive, np.array(t_os), need, opening)
        for i, c in enumerate(met):
            if k[i] >= 0:
                found[c] = (bool(margin[i] >= 0.0), delta[i], int(k[i]))
    return [(c,) + found[c] for c in cands if c in found]


def _least(margins: list[float]) -> float:
    """The smallest margin, an undefined (nan) one counting as the worst: so a score is never
    above its ceiling (python's min passes over a nan unless it comes first)."""
    return min(-math.inf if math.isnan(v) else v for v in margins)


def _spec_only(spec, design, case, seedling, sense, key, forward_speed):
    d = design_duckbill(spec, design, case, key, seedling=seedling, sense=sense)
    p = planting_process(design, case, d, seedling, forward_speed=forward_speed)
    return d, p, process_checks(p, case)


def plan_planting(spec: DuckbillSpec, design: PlanterDesign, case: PlanterCase,
                  seedling: Seedling, *, forward_speed: float | None = None,
                  sense: int | None = None, key: str = "planter.duckbill"
                  ) -> tuple[DuckbillDesign, PlantingProcess, tuple[Verdict, ...]]:
    """(DuckbillDesign, PlantingProcess, checks) for one design and carrier sense (module doc;
    a repeated question is answered from the process's last PLANS_KEPT answers)."""
    memo = pickle.dumps((spec, design, case, seedling, forward_speed, sense, key), protocol=5)
    with _plans_lock:
        answer = _plans.get(memo)
    if answer is None:                      # (a ConfigError is raised again on every call)
        answer = _plan_planting(spec, design, case, seedling, forward_speed, sense, key)
        with _plans_lock:
            while len(_plans) >= PLANS_KEPT:
                del _plans[next(iter(_plans))]  # the oldest
            _plans[memo] = answer
    return copy.deepcopy(answer)


def _plan_planting(spec, design, case, seedling, forward_speed, sense, key):
    from linkage.duckbill_config import EVENTS
    sense = sense_sign(case.carrier_sense) if sense is None else sense
    missed = []
    while True:
        try:
            d, p, checks = _plan(spec, design, case, seedling, forward_speed, sense, key)
            return d, p, tuple(missed) + tuple(checks)
        except ConfigError as e:
            name = e.key.rsplit(".", 1)[-1]
            if "misses by" not in e.allowed or any(m.id == f"planting.timing.{name}" for m in missed):
                raise                                  # not a window of this design: the input
            # a fixed term this design cannot meet is the design's verdict, not an input
            # error: the default term (and the search) instead, and a failed row says so
            timing = list(spec.timing)
            timing[EVENTS.index(name)] = DuckbillSpec().timing[EVENTS.index(name)]
            spec = replace(spec, timing=tuple(timing),
                           search=tuple(k for k in SEARCHABLE if k in spec.search or k == name
                                        or k != "jaw_angle"))
            missed.append(Verdict(f"planting.timing.{name}", False, f"{e} (the figures are "
                                  f"for the default or searched term instead)", float("nan"),
                                  None, "deg"))


def _plan(spec, design, case, seedling, forward_speed, sense, key):
    from linkage.planter_case import ReleaseRequirement
    from linkage.process import _in_soil_bottom, pot_rest_height, release_opening
    search = tuple(spec.search)
    if not search:
        return _spec_only(spec, design, case, seedling, sense, key, forward_speed)
    jaws = jaw_geometry(spec, case)
    needed = math.ceil(math.degrees(check_pot_fits_beak(spec, case, seedling, key)) * 2 - 1e-9) / 2
    given = dict(zip(("open_start", "fully_open"), spec.timing[:2]))

    def fixed(name):            # a term the user gave, as deg after target 1 (None: searched)
        if name in search:
            return None
        v = given[name]
        if isinstance(v, (int, float)):
            return float(v)
        t = resolve_timing(spec, design, case, jaws, math.radians(spec.jaw_angle or needed),
                           key, sense)
        return math.degrees(sense * t.chi[0 if name == "open_start" else 1])
    os_fixed, fo_fixed = fixed("open_start"), fixed("fully_open")
    jaw_list = [spec.jaw_angle] if "jaw_angle" not in search and spec.jaw_angle is not None \
        else [needed + e for e in JAW_EXTRA if needed + e <= spec.max_jaw_angle] or [needed]
    req = case.release if case.release is not None else ReleaseRequirement()
    need_depth = req.required_depth(case)
    rest = pot_rest_height(jaws, seedling)
    bottom_y = _in_soil_bottom(design, case, design.law())[1]
    grid = Grid(design, case, jaws, sense)
    cache: dict = {"law": grid.law}
    scores: dict = {}

    def candidates(starts, rises, jaws_deg):
        for j in jaws_deg:
            for o in ([os_fixed] if os_fixed is not None else starts):
                for r in ([None] if fo_fixed is not None else rises):
                    yield (float(o), float(fo_fixed if r is None else o + r), float(j))

    top: list = []              # the EXACT_BEST best scores so far, best first
    need = seedling.top_diameter + spec.pot_clearance

    def opening(delta):
        return release_opening(jaws, rest, delta, spec.jaw_slit)

    def score(cands):
        fresh = [c for c in dict.fromkeys(cands) if c not in scores]
        found = _estimates(spec, design, case, jaws, sense, fresh, key, cache, grid, opening,
                           need)
        if not found:
            return
        delta = np.stack([f[2] for f in found])
        k = np.array([f[3] for f in found])
        # the clearance at the release: a ceiling of each score (min(margins) <= min(these))
        at_release = released_clearances(grid, spec, jaws, case, seedling, delta, k, k, k + 1)
        rows = []
        for i, (c, ok, _, _) in enumerate(found):
            tip_y = float(grid.tip[k[i], 1])
            cheap = [req.bottom_tolerance - (tip_y - bottom_y),
                     float(at_release[i]) - req.clearance]
            if need_depth is not None:
                cheap.append((case.soil_y - tip_y) - need_depth)
            rows.append(((ok, _least(cheap), -c[0], -c[1], -c[2]), i, cheap))
        # best ceiling first: once EXACT_BEST scores beat the next ceiling, no candidate
        # left can be chosen nor checked exactly, so the rest of their clearance (most of a
        # candidate's cost) is not estimated; the answer is the exhaustive one
        rows.sort(key=lambda r: r[0], reverse=True)
        new = {}
        done = 0
        while done < len(rows):
            if _BOUND and len(top) == EXACT_BEST and rows[done][0] < top[-1]:
                break                   # (the ceilings fall: none after this one can do better)
            batch = rows[done:done + CLEAR_BATCH]
            done += len(batch)
            i = np.array([r[1] for r in batch])
            rest = released_clearances(grid, spec, jaws, case, seedling, delta[i], k[i],
                                       k[i] + 1, soil_exits(grid, jaws, case, delta[i], k[i]))
            for (ceiling, j, cheap), cl in zip(batch, np.minimum(at_release[i], rest)):
                c = found[j][0]
                new[c] = (ceiling[0], _least(cheap[:1] + [float(cl) - req.clearance] + cheap[2:]),
                          -c[0], -c[1], -c[2])
                top[:] = sorted(top + [new[c]], reverse=True)[:EXACT_BEST]
        scores.update((c, new[c]) for c in fresh if c in new)     # in the candidates' order
    score(candidates(OPEN_STARTS, RISES, jaw_list))
    if not scores:
        return _spec_only(spec, design, case, seedling, sense, key, forward_speed)
    o, f, j = max(scores, key=scores.get)
    score(candidates(np.arange(max(o - 4.0, 0.0), o + 4.01, 1.0),
                     np.arange(max(f - o - 4.0, 4.0), f - o + 4.01, 1.0),
                     sorted({j, max(needed, j - 0.5), min(spec.max_jaw_angle, j + 0.5)})))
    best = sorted(scores, key=scores.get, reverse=True)[:EXACT_BEST]
    exact = []
    for o, f, j in best:
        final = replace(spec, timing=(round(o, 6), round(f, 6)) + tuple(spec.timing[2:]),
                        jaw_angle=j)
        d, p, checks = _spec_only(final, design, case, seedling, sense, key, forward_speed)
        m = [c.figure - c.limit if c.id in ("planting.depth", "planting.released_pot_clearance",
                                           "planting.held_to_target_1")
             else c.limit - c.figure for c in checks if c.limit is not None]
        m = [v if math.isfinite(v) else -1e9 for v in m] + [0.0 if p.released else -1e9]
        exact.append(((d.ok, min(m)), (d, p, checks)))
    return max(exact, key=lambda e: e[0])[1]
