"""The full-cycle interference sweep of an assembly of prismatic parts.

Every part is a union of prisms (a plane profile extruded along z), and both
mechanisms move in the xy plane.  For two prisms whose z ranges are ``dz``
apart (``dz = 0`` when they overlap) and whose profiles are ``d`` apart in the
plane, the 3D clearance is exactly ``sqrt(dz^2 + d^2)``; where the profiles
overlap by area ``S`` and the z ranges overlap by ``h`` the overlap volume is
``S h``.  So the sweep works on plane profiles, vectorised over poses with
numpy, and manifold3d confirms the answers on the real solids: ``min_gap`` at
each pair's worst angle and the intersection volume ``(A ^ B).volume()`` of
colliding pairs.

Per pair of prisms, at K poses:

1. **Prefilter** by z layer (``dz`` beyond ``search_length`` is never swept).
2. **Distance** of the plane profiles (:mod:`export.interference.search`: chunk
   circles, exact segment distances best first, inside tests) on the simplified
   sweep shapes (:mod:`export.interference.shapes`).
3. **Refinement** (pairs whose coarse minimum is below ``refine_below``): a
   bracketed grid search over the angle between the coarse neighbours of the
   minimum (``REFINE_ROUNDS`` rounds of ``REFINE_POINTS`` points each, all pairs
   at once), and bisection of the ends of every collision range.

Outlines are simplified (Douglas-Peucker, ``sweep_tolerance``) for the sweep:
reported clearances are within ``2 x sweep_tolerance`` of the exact outlines,
and the manifold3d check on the full solids is reported beside them.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from export.interference.results import Collision, PairResult, SweepResult
from export.interference.search import (PerPoseBound, SharedBound, distance, pose_lower_bounds,
                                        relative)
from export.interference.shapes import SweepShape
from export.parts.config import CheckConfig
from export.parts.geometry import Profile, apply, place
from export.progress import silent, tick
from geargen import solid_kernel as kernel
from export import workers
from export.workers import fork_map

__all__ = ["Collision", "PairResult", "PendingSweep", "SweepResult", "Sweeper", "overlap_volume",
           "sweep"]

#: Poses per block of the coarse sweep (bounds memory for large ``poses``).
POSE_BLOCK = 2048
REFINE_ROUNDS = 3
REFINE_POINTS = 9
BISECT_STEPS = 8


@dataclass(frozen=True)
class _PrismTask:
    ia: int
    ib: int
    pa: int
    pb: int
    dz: float
    zover: float


class Sweeper:
    """Sweeps a set of parts over the angles of a pose function.

    Parameters
    ----------
    parts : list of Part
    pose_fn : callable ``angles_deg (K,) -> {name: (K, 3, 3)}``
    pairs : list of (name_a, name_b)
        The pairs to sweep.
    """

    def __init__(self, parts, pose_fn, pairs, *, sweep_tolerance=0.02, contact_tolerance=0.05,
                 search_length=1000.0, far=math.inf, per_pose=False, cull=True):
        self.far = far
        self.cull = cull
        self.per_pose = per_pose
        self.parts = list(parts)
        self.index = {p.name: k for k, p in enumerate(self.parts)}
        self.pose_fn = pose_fn
        self.pairs = list(pairs)
        self.tol = contact_tolerance
        self.search = search_length
        self.shapes = [[SweepShape.shared(pr.profile, sweep_tolerance) for pr in p.prisms]
                       for p in self.parts]
        self.tasks = {}
        for a, b in self.pairs:
            ia, ib = self.index[a], self.index[b]
            lst = []
            for pa, A in enumerate(self.parts[ia].prisms):
                for pb, B in enumerate(self.parts[ib].prisms):
                    dz = max(0.0, max(A.z0, B.z0) - min(A.z1, B.z1))
                    zover = max(0.0, min(A.z1, B.z1) - max(A.z0, B.z0))
                    if dz <= self.search:
                        lst.append(_PrismTask(ia, ib, pa, pb, dz, zover))
            self.tasks[(a, b)] = sorted(lst, key=lambda t: t.dz)
        self.counter = {"segment_pairs": 0, "poses": 0, "culled_layers": 0}

    def clearance(self, pair, T: dict) -> np.ndarray:
        """3D clearance of a pair at the poses of ``T`` (K,), capped at search_length.

        With ``per_pose=False`` (the coarse sweep) only the minimum over the poses
        is exact, and every pose at or below ``contact_tolerance``; elsewhere the
        value is only known to be above the minimum (a :class:`SharedBound` search
        shares one bound between all poses).  With ``per_pose=True`` every pose is exact
        (clearance-against-angle curves).

        Poses are processed in blocks of ``POSE_BLOCK`` to bound memory.
        """
        K = next(iter(T.values())).shape[0]
        if K > POSE_BLOCK:
            return np.concatenate([self.clearance(pair, {n: v[s:s + POSE_BLOCK] for n, v in T.items()
                                                         if n in pair})
                                   for s in range(0, K, POSE_BLOCK)])
        a, b = pair
        R = relative(T[a], T[b])
        rigid = K > 1 and float(np.abs(R - R[:1]).max()) < 1e-9
        if rigid:                       # same rigid body: one pose tells it all
            R = R[:1]
        best = self._every_pose(pair, R) if self.per_pose else self._least(pair, R)
        return np.broadcast_to(np.minimum(best, self.search), (K,)).copy()

    def _least(self, pair, R: np.ndarray) -> np.ndarray:
        """Clearance exact at its minimum over the poses and at every contact (shared bound).

        Broad phase: a layer whose 3D lower bound (its pose bounds and z gap) exceeds
        both the best minimum so far and the contact tolerance can neither lower the
        minimum, move its pose, nor add a contact: it is skipped (a pair no layer of
        which comes within ``search_length`` is settled so, at ``search_length``).
        """
        best = np.full(R.shape[0], self.search)
        for task in self.tasks[pair]:          # sorted by z gap
            A = self.shapes[task.ia][task.pa]
            B = self.shapes[task.ib][task.pb]
            if task.dz > self.tol and task.dz >= best.min():
                break                   # cannot lower the minimum nor collide
            if self.cull and self._layer_bound(A, B, R, task.dz) > max(float(best.min()), self.tol):
                self.counter["culled_layers"] += 1
                continue
            if task.dz > self.tol:
                # only the minimum over poses matters: stop as soon as overlap is seen
                d = distance(A, B, R, SharedBound(0.0, stop_at_zero=True, far=self.far),
                             self.counter, self.cull)
            else:
                d = distance(A, B, R, SharedBound(self.tol, far=self.far), self.counter, self.cull)
            best = np.minimum(best, np.sqrt(task.dz ** 2 + d ** 2))
        return best

    @staticmethod
    def _layer_bound(A, B, R: np.ndarray, dz: float) -> float:
        """A lower bound of the 3D clearance of two prisms over the poses of ``R``."""
        return math.hypot(dz, max(0.0, float(pose_lower_bounds(A, B, R).min())))

    def _every_pose(self, pair, R: np.ndarray) -> np.ndarray:
        """Clearance exact at every pose (per-pose bounds)."""
        best = np.full(R.shape[0], self.search)
        # cheap upper bounds first (overlap in another layer, nearest group pair),
        # so the exact pass can prune against every pose's final neighbourhood
        for task in self.tasks[pair]:
            u = distance(self.shapes[task.ia][task.pa], self.shapes[task.ib][task.pb], R,
                         PerPoseBound(seed_only=True), self.counter)
            best = np.minimum(best, np.sqrt(task.dz ** 2 + u ** 2))
        for task in self.tasks[pair]:          # sorted by z gap
            live = np.nonzero(best > task.dz)[0]
            if live.size == 0:
                break                   # no pose can get closer than this layer gap
            # only plane distances that would lower a pose's clearance are resolved
            cap = np.sqrt(best[live] ** 2 - task.dz ** 2)
            d = distance(self.shapes[task.ia][task.pa], self.shapes[task.ib][task.pb], R[live],
                         PerPoseBound(cap), self.counter, self.cull)
            best[live] = np.minimum(best[live], np.sqrt(task.dz ** 2 + d ** 2))
        return best

    def clearances(self, pairs: list, poses: list, label: str | None = None) -> list:
        """``[clearance(pair, T) for pair, T in zip(pairs, poses)]`` on the build's jobs
        (:func:`export.workers.fork_map`; each pair's curve depends on it alone, so the
        same bits whichever process computes it); the counters are added up.
        ``label``: progress lines ("label: n %").
        """
        def one(k):
            before = dict(self.counter)
            c = self.clearance(pairs[k], poses[k])
            return c, {n: v - before[n] for n, v in self.counter.items()}
        start = dict(self.counter)
        report = None if label is None else (lambda done, total: tick(label, done, total))
        out = fork_map(one, range(len(pairs)), after_each=report)
        for n in self.counter:      # this process counted its own items already: start over
            self.counter[n] = start[n] + sum(delta[n] for _, delta in out)
        return [c for c, _ in out]

    def run(self, angles: np.ndarray, refine: bool = True, refine_below: float = 25.0,
            period: float = 360.0):
        """Coarse sweep, refinement: ({pair: [min, angle, refined]}, {pair: coarse curve (K,)}, poses)."""
        K = angles.size
        T = self.pose_fn(angles)
        self.counter["poses"] += K
        # the long step: report the time left
        curves = dict(zip(self.pairs, self.clearances(
            self.pairs, [T] * len(self.pairs),
            f"sweeping {len(self.pairs)} part pairs over {K} poses")))
        out = {}
        todo = []
        for pair, c in curves.items():
            k = int(np.argmin(c))
            out[pair] = [float(c[k]), float(angles[k]), False]
            if refine and c[k] < refine_below and c[k] > self.tol:
                todo.append(pair)
        if todo:
            self._refine(todo, out, period / K)
            for pair in todo:       # a refined minimum stays in the swept turn's range
                out[pair][1] = float(angles[0] + (out[pair][1] - angles[0]) % period)
        return out, curves, T

    def _refine(self, todo: list, out: dict, step: float) -> None:
        """Bracketed grid search around each pair's coarse minimum (all pairs at once), in ``out``."""
        lo = {p: out[p][1] - step for p in todo}
        width = 2 * step
        for _ in range(REFINE_ROUNDS):
            grid = np.linspace(0.0, 1.0, REFINE_POINTS)
            angs = np.concatenate([lo[p] + width * grid for p in todo])
            T2 = self.pose_fn(angs)             # one pose evaluation for all pairs
            self.counter["poses"] += angs.size
            slices = [slice(n * REFINE_POINTS, (n + 1) * REFINE_POINTS) for n in range(len(todo))]
            curves = self.clearances(todo, [{k: v[sl] for k, v in T2.items() if k in p}
                                            for p, sl in zip(todo, slices)])
            for p, sl, c in zip(todo, slices, curves):
                k = int(np.argmin(c))
                if c[k] < out[p][0]:
                    out[p][0], out[p][1] = float(c[k]), float(angs[sl][k])
                out[p][2] = True
                lo[p] = out[p][1] - width / (REFINE_POINTS - 1)
            width = 2 * width / (REFINE_POINTS - 1)

    def bisect_edge(self, pair, clean_angle: float, hit_angle: float) -> float:
        """Angle where the pair starts to interfere, between a clean and a hitting angle."""
        lo, hi = clean_angle, hit_angle
        for _ in range(BISECT_STEPS):
            mid = 0.5 * (lo + hi)
            c = self.clearance(pair, self.pose_fn(np.array([mid])))[0]
            self.counter["poses"] += 1
            if c <= self.tol:
                hi = mid
            else:
                lo = mid
        return hi


def _ranges(mask: np.ndarray) -> list[tuple[int, int]]:
    """Runs of True in a cyclic mask as (first, last) index pairs (may wrap)."""
    K = mask.size
    if mask.all():
        return [(0, K - 1)]
    if not mask.any():
        return []
    start = int(np.argmin(mask))          # a False index: runs cannot wrap past it
    m = np.roll(mask, -start)
    runs, k = [], 0
    while k < K:
        if m[k]:
            j = k
            while j + 1 < K and m[j + 1]:
                j += 1
            runs.append(((k + start) % K, (j + start) % K))
            k = j + 1
        else:
            k += 1
    return runs


def overlap_volume(parts_by_name, a: str, b: str, Ta: np.ndarray, Tb: np.ndarray):
    """(manifold3d intersection volume, plane area x z-overlap volume) at one pose (mm^3)."""
    A, B = parts_by_name[a], parts_by_name[b]
    vol3d = kernel.volume(place(A.solid(), Ta) ^ place(B.solid(), Tb))
    vol2d = 0.0
    for pa in A.prisms:
        for pb in B.prisms:
            h = min(pa.z1, pb.z1) - max(pa.z0, pb.z0)
            if h <= 0:
                continue
            sa = _moved_section(pa.profile, Ta)
            sb = _moved_section(pb.profile, Tb)
            vol2d += kernel.section_area(sa ^ sb) * h
    return float(vol3d), float(vol2d)


#: How many of the tightest same-layer pairs get an exact clearance curve.
CURVE_PAIRS = 6
CURVE_POSES = 180
CURVE_MAX_CLEARANCE = 100.0   # mm


def _moved_section(profile: Profile, T: np.ndarray) -> kernel.Section:
    return kernel.section([apply(T, r) for r in profile.rings], "non_zero")


def sweep(mechanism: str, parts, pose_fn, pairs, excluded, angles, *, check, period=360.0,
          angle_name="deg", verify_3d: bool = True, refine_below: float = 25.0,
          curves: bool = False, cull: bool = True, ahead: bool = False):
    """Sweep ``pairs`` over ``angles`` (deg) and collect a :class:`SweepResult`.

    Parameters
    ----------
    parts : list of Part
        Assembly parts plus check objects (seedling, tray) that appear in ``pairs``.
    pose_fn : callable
        Angles (deg, (K,)) -> {name: (K, 3, 3)}.
    check : export.parts.config.CheckConfig
    verify_3d : bool
        Also measure each pair's clearance at its worst angle with manifold3d
        ``min_gap`` on the full solids (pairs closer than ``refine_below``).
    curves : bool
        Also compute exact clearance-against-angle curves of the tightest pairs
        (``SweepResult.curves``; the build's report plots them).
    cull : bool
        The broad phase (:class:`Sweeper`); False searches every layer at every pose
        (the same results: the tests' reference).
    ahead : bool
        Return a :class:`PendingSweep`, prepared: :func:`start_sweeps` computes its plane
        distances (the coarse sweep, the refinement, the curves: numpy only) on a free
        job while the caller goes on, and its ``result()`` adds the solids' part
        (collision volumes, ``min_gap``) here.  The same result.
    """
    angles = np.asarray(angles, float)
    sw = Sweeper(parts, pose_fn, pairs, sweep_tolerance=check.sweep_tolerance,
                 contact_tolerance=check.contact_tolerance, search_length=check.search_length,
                 far=refine_below, cull=cull)
    pending = PendingSweep(mechanism=mechanism, sweeper=sw, parts=parts, pose_fn=pose_fn,
                           excluded=list(excluded), angles=angles, check=check, period=period,
                           angle_name=angle_name, verify_3d=verify_3d, refine_below=refine_below,
                           curves=curves, cull=cull)
    return pending if ahead else pending.result()


def start_sweeps(pending: list) -> None:
    """The plane phases of the ``pending`` sweeps, one after the other on one free job
    (:func:`export.workers.submit`; here and now when none is free)."""
    def planes():
        with silent():                  # its lines would cut into the foreground's
            return [p.plane_phase() for p in pending]
    together = workers.submit(planes)
    for k, p in enumerate(pending):
        p.numbers = (together, k)


@dataclass
class PendingSweep:
    """A sweep whose plane distances may still be computing (``sweep(ahead=True)``)."""

    mechanism: str
    sweeper: "Sweeper"
    parts: list
    pose_fn: Callable
    excluded: list
    angles: np.ndarray
    check: CheckConfig
    period: float
    angle_name: str
    verify_3d: bool
    refine_below: float
    curves: bool
    cull: bool
    numbers: tuple | None = None    # (workers.Pending of a list, index) once started

    def plane_phase(self) -> tuple:
        """The sweep's numpy part: (best, coarse curves, poses, counter, curve angles,
        curves, seconds)."""
        sw, check, angles = self.sweeper, self.check, self.angles
        t0 = time.perf_counter()
        best, coarse, T = sw.run(angles, refine=check.refine, refine_below=self.refine_below,
                                 period=self.period)
        curve_angles, curve_data = (_clearance_curves(self.parts, self.pose_fn,
                                                      _curve_rows(sw, best, coarse, check), T,
                                                      angles, check, self.cull)
                                    if self.curves else (None, {}))
        return best, coarse, T, dict(sw.counter), curve_angles, curve_data, \
            time.perf_counter() - t0

    def result(self) -> SweepResult:
        sw, check = self.sweeper, self.check
        numbers = self.plane_phase() if self.numbers is None else \
            self.numbers[0].result()[self.numbers[1]]
        best, coarse, T, counter, curve_angles, curve_data, seconds = numbers
        sw.counter = counter
        t0 = time.perf_counter()
        by_name = {p.name: p for p in self.parts}
        results = [_pair_result(sw, pair, best[pair], coarse[pair], T, self.angles, by_name,
                                check, self.period, self.refine_below) for pair in sw.pairs]
        seconds += time.perf_counter() - t0
        if self.verify_3d:
            _verify_3d(results, self.pose_fn, by_name, self.refine_below)
        return SweepResult(mechanism=self.mechanism, angle_name=self.angle_name,
                           poses=int(self.angles.size), pairs=results, excluded=self.excluded,
                           contact_tolerance=check.contact_tolerance,
                           warn_clearance=check.warn_clearance, seconds=seconds,
                           evaluations=sw.counter["poses"],
                           stats={"segment_pairs": sw.counter["segment_pairs"],
                                  "culled_layers": sw.counter["culled_layers"],
                                  "prism_pairs": sum(len(v) for v in sw.tasks.values())},
                           angles=curve_angles, curves=curve_data)


def _pair_result(sw: Sweeper, pair, best, coarse: np.ndarray, T: dict, angles: np.ndarray,
                 by_name: dict, check, period: float, refine_below: float) -> PairResult:
    """One pair's result: its (refined) minimum and its collision ranges with their overlaps."""
    a, b = pair
    mn, ang, refined = best
    zg = _z_gap(sw, pair, check)
    res = PairResult(a=a, b=b, min_clearance=mn, angle=ang, refined=refined, z_gap=zg,
                     approximate=mn > refine_below and mn > zg + 1e-9)
    mask = coarse <= check.contact_tolerance
    K = angles.size
    for first, last in _ranges(mask):
        start, end = float(angles[first]), float(angles[last])
        if check.refine and not mask.all():
            start = sw.bisect_edge(pair, float(angles[(first - 1) % K]) if first > 0 else
                                   float(angles[-1]) - period, start)
            end = sw.bisect_edge(pair, float(angles[(last + 1) % K]) if last < K - 1 else
                                 float(angles[0]) + period, end)
        idx = np.arange(first, first + ((last - first) % K) + 1) % K
        pick = idx[np.linspace(0, idx.size - 1, min(idx.size, 12)).round().astype(int)]
        vols = [overlap_volume(by_name, a, b, T[a][k], T[b][k]) for k in pick]
        kmax = int(np.argmax([v[0] for v in vols]))
        res.collisions.append(Collision(start=start, end=end, overlap_volume=vols[kmax][0],
                                        angle_max=float(angles[pick[kmax]]),
                                        overlap_area_volume=vols[kmax][1]))
    if res.collisions:
        res.min_clearance = 0.0
    return res


def _z_gap(sw: Sweeper, pair, check) -> float:
    """The least z gap of a pair's layers (0: they share one)."""
    return min((t.dz for t in sw.tasks[pair]), default=check.search_length)


def _curve_rows(sw: Sweeper, best: dict, coarse: dict, check) -> list:
    """(pair, z gap, least clearance) per pair as its :class:`PairResult` reports them (0
    with a contact: a collision range), in the sweep's pair order."""
    return [(pair, _z_gap(sw, pair, check),
             0.0 if bool((coarse[pair] <= check.contact_tolerance).any()) else best[pair][0])
            for pair in sw.pairs]


def _clearance_curves(parts, pose_fn, rows: list, T: dict, angles: np.ndarray, check,
                      cull: bool = True):
    """Exact clearance-against-angle curves of the tightest pairs that share a layer.

    The coarse sweep's curves are exact only at their minimum (a shared-bound
    search, and clearance() stops at the minimum's layer gap), so these use the
    per-pose search (``Sweeper(per_pose=True)``).  They are drawn, not judged: at
    most CURVE_POSES poses, pairs within CURVE_MAX_CLEARANCE.  ``rows``: (pair, z gap,
    least clearance) (:func:`_curve_rows`).  Returns (angles, {pair: (K,) mm}).
    """
    tight = sorted((r for r in rows if r[1] <= 1e-9 and r[2] <= CURVE_MAX_CLEARANCE),
                   key=lambda r: r[2])
    tight_pairs = [r[0] for r in tight[:CURVE_PAIRS]]
    exact = Sweeper(parts, pose_fn, tight_pairs, sweep_tolerance=check.sweep_tolerance,
                    contact_tolerance=check.contact_tolerance,
                    search_length=check.search_length, per_pose=True, cull=cull)
    every = max(1, int(np.ceil(angles.size / CURVE_POSES)))
    curves = exact.clearances(tight_pairs, [{n: T[n][::every] for n in pair} for pair in tight_pairs])
    return angles[::every], dict(zip(tight_pairs, curves))


def _verify_3d(results: list, pose_fn, by_name: dict, refine_below: float) -> None:
    """manifold3d ``min_gap`` on the full solids at each in-plane pair's worst angle.

    Only clearances below ``refine_below`` that are not a pure axial gap; min_gap's
    search length is kept just above the expected answer (it is slow when large).
    """
    close = [r for r in results if r.min_clearance < refine_below and not r.collisions
             and r.min_clearance > r.z_gap + 1e-9]
    if close:
        Tv = pose_fn(np.array([r.angle for r in close]))
        for n, r in enumerate(close):
            sa = place(by_name[r.a].solid(), Tv[r.a][n])
            sb = place(by_name[r.b].solid(), Tv[r.b][n])
            r.min_gap_3d = kernel.min_gap(sa, sb, r.min_clearance + 1.0)
