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
spec's own timing is the answer.

A timing the config fixes that this design cannot meet (a window missed by some degrees) is
not an input error but the design's verdict: the timing is searched instead and a failed
``planting.timing`` check says which key misses by how much (exit 1, every figure kept).

The search is a pure function of its arguments (about 4 s of CPU for the seed case): a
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
from linkage.duckbill_cam import CamGeometry, follower_pivot, cam_program
from linkage.duckbill_config import DuckbillSpec
from linkage.duckbill_events import resolve_timing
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
PLANS_KEPT = 16             # plan_planting answers a process keeps (module doc)
_plans: dict[bytes, tuple] = {}
_plans_lock = threading.Lock()
_BOUND = True               # False: every candidate scored (the exhaustive reference of the tests)


class _Grid:
    """Poses of one design on a grid of time after target 1 (shared by every candidate)."""

    def __init__(self, design, case, jaws, sense, step_deg=0.5, span_deg=240.0):
        from linkage.duckbill_jaws import beak_frame
        from linkage.planter import DesignBatch, planter_pose, soil_frame
        self.tau = np.radians(np.arange(0.0, span_deg + 1e-9, step_deg))
        chi = sense * self.tau
        self.law = design.law()
        pose = planter_pose(DesignBatch.of(design), case.planting_point, chi, self.law)
        self.tip = pose.tip[0]
        self.soil_tip = soil_frame(self.tip, pose.Phi[0], case.S0, case.travel_direction)
        self.ex, self.ey = beak_frame(design, case, pose.arm_angle[0])
        self.beta = self.law.beta(chi)
        self.sense = sense


def _release_index(grid, spec, jaws, seedling, rest, cam, timing, drive):
    """(jaw angles on the grid, index of the estimated release) of a candidate: the first
    pose at or after the opening start where the clear opening takes the pot; None if none."""
    from linkage.process import release_opening
    delta = drive.jaw_angle(cam.follower(grid.beta)[0])[0]
    t_os = grid.sense * timing.chi[0]
    need = seedling.top_diameter + spec.pot_clearance
    open_ = (release_opening(jaws, rest, delta, spec.jaw_slit) >= need) & (grid.tau >= t_os - 1e-12)
    if not open_.any():
        return None
    return delta, int(np.argmax(open_))


def _released_clearance(grid, spec, jaws, case, seedling, delta, k):
    """Cheap estimate of the released pot's clearance (mm) from the release (grid index k)
    until the open jaws are out of the soil."""
    from linkage.process import face_sheet, pot_clearance, pot_outline
    t = grid.tau
    landing = grid.soil_tip[k]
    left = jaws.open_left(face_sheet(jaws, spec.jaw_slit), delta)            # (J, 4, 2)
    outline = jaws.open_left(jaws.left_outline(), delta)
    def world(q, base, sl=slice(None)):
        return (base[sl, None, :] + q[..., :1] * grid.ex[sl, None, :]
                + q[..., 1:] * grid.ey[sl, None, :])
    low = np.minimum(world(outline, grid.tip)[..., 1].min(-1),
                     world(outline * np.array([-1.0, 1.0]), grid.tip)[..., 1].min(-1))
    out = np.nonzero((low >= case.soil_y) & (np.arange(t.size) > k))[0]
    end = out[0] + 1 if out.size else t.size
    sl = slice(k, end)
    L = world(left[sl], grid.soil_tip, sl)
    R = world(left[sl] * np.array([-1.0, 1.0]), grid.soil_tip, sl)
    return float(pot_clearance(L, R, pot_outline(seedling, landing)).min())


def _cam(spec, design, case, jaws, sense, os_deg, fo_deg, jaw_deg, key, cache):
    """(cam margin, cam, timing, drive) of a candidate on CAM_GRID samples; None where its
    windows cannot be met."""
    jaw_open = math.radians(jaw_deg)
    if jaw_deg not in cache:
        try:
            cache[jaw_deg] = resolve_timing(replace(spec, timing=(0.0, 1.0) + tuple(spec.timing[2:])),
                                            design, case, jaws, jaw_open, key, sense)
        except ConfigError:
            cache[jaw_deg] = None
    base = cache[jaw_deg]
    if base is None:
        return None
    law = cache["law"]          # the design's, built once per search
    os_, fo = math.radians(os_deg), math.radians(fo_deg)
    if not (0 <= os_ < fo < sense * base.soil_exit):
        return None
    chi = (sense * os_, sense * fo) + base.chi[2:]
    timing = replace(base, chi=chi, gamma=tuple(float(v) for v in law.beta(np.array(chi))))
    pivot, alpha_c = follower_pivot(spec)
    if not math.isfinite(alpha_c):
        return None
    drive_key = ("drive", jaw_deg)
    if drive_key not in cache:
        try:
            cache[drive_key] = duckbill_drive(spec, design, case, jaws, pivot, alpha_c, jaw_open, key)
        except ConfigError:
            cache[drive_key] = None
    drive = cache[drive_key]
    if drive is None:
        return None
    program = cam_program(timing, drive.swing_open, spec)
    cam = CamGeometry(program=program, pivot=pivot, lever=spec.lever_length,
                      base_radius=spec.base_radius, roller_radius=spec.roller_radius,
                      alpha_closed=alpha_c)
    g = np.linspace(0.0, 2.0 * math.pi, CAM_GRID, endpoint=False)
    pressure = math.degrees(float(cam.pressure_angle(g).max()))
    kmax = float(cam.pitch_curvature(g).max())
    rho = 1.0 / kmax if kmax > 0 else 1e9
    return (min(spec.pressure_angle_limit - pressure,
                rho - spec.roller_radius - spec.curvature_margin), cam, timing, drive)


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
    from linkage.process import _in_soil_bottom, pot_rest_height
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
    grid = _Grid(design, case, jaws, sense)
    cache: dict = {"law": grid.law}
    scores: dict = {}

    def candidates(starts, rises, jaws_deg):
        for j in jaws_deg:
            for o in ([os_fixed] if os_fixed is not None else starts):
                for r in ([None] if fo_fixed is not None else rises):
                    yield (float(o), float(fo_fixed if r is None else o + r), float(j))

    top: list = []              # the EXACT_BEST best scores so far, best first

    def score(cands):
        for c in cands:
            if c in scores:
                continue
            cam = _cam(spec, design, case, jaws, sense, *c, key, cache)
            if cam is None:
                continue
            if _BOUND and len(top) == EXACT_BEST and (cam[0] >= 0.0, math.inf) < top[-1][:2]:
                continue                # outside the cam limits, behind EXACT_BEST within them
            rel = _release_index(grid, spec, jaws, seedling, rest, cam[1], cam[2], cam[3])
            if rel is None:
                continue
            tip_y = float(grid.tip[rel[1], 1])
            above = [req.bottom_tolerance - (tip_y - bottom_y)]
            deep = [] if need_depth is None else [(case.soil_y - tip_y) - need_depth]
            # min(margins) <= min(the two cheap ones): a candidate that cannot reach the
            # EXACT_BEST best even so is never chosen nor checked exactly, so its clearance
            # (most of a candidate's cost) is not estimated; the answer is the exhaustive one
            ceiling = (cam[0] >= 0.0, min(above + deep), -c[0], -c[1], -c[2])
            if _BOUND and len(top) == EXACT_BEST and all(map(math.isfinite, above + deep)) \
                    and ceiling < top[-1]:
                continue
            clear = _released_clearance(grid, spec, jaws, case, seedling, *rel)
            scores[c] = (cam[0] >= 0.0, min(above + [clear - req.clearance] + deep),
                         -c[0], -c[1], -c[2])
            top[:] = sorted(top + [scores[c]], reverse=True)[:EXACT_BEST]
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
