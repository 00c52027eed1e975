"""Multi-objective synthesis of the planter under hybrid kinematic conditions (SPEC §1).

A pymoo :class:`~pymoo.core.problem.Problem` (the one module that imports pymoo) that evaluates the whole
population in one vectorised call of :func:`linkage.planter_evaluation.evaluate_planter`
and writes the named arrays ``out["F"]`` and ``out["G"]`` (``G <= 0`` feasible).
The design vector is ``[L1, L2, psi_a, psi_b, phi_1..phi_n, chi_1..chi_n]``
in mm and degrees (:mod:`linkage.synthesis_vector`); the settings are
``[planter.synthesis]`` (:mod:`linkage.synthesis_config`).  Requirements the config declares as objectives become
columns of F; those declared as constraints, and the validity of a design
(knot spacing, phi' > 0, rack-cuttable pitch curves), become columns of G.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable, TextIO

import numpy as np
from numpy.typing import ArrayLike
from pymoo.core.callback import Callback
from pymoo.core.problem import Problem
from pymoo.core.repair import Repair
from pymoo.core.sampling import Sampling
from pymoo.core.termination import Termination

from geargen.errors import ConfigError
from linkage.planter_case import PlanterCase, PlanterDesign
from linkage.planter_evaluation import evaluate_planter
from linkage.release_check import ReleaseCheck, check_front, least_missing
from linkage.release_surrogate import ReleasePlan, sampled_release
from linkage.synthesis_config import (MAXIMISED, SynthesisConfig, check_objectives_have_requirements,
                                      default_objectives)
from linkage.synthesis_criteria import (VALIDITY_COLUMNS, VALIDITY_PENALTY, SynthesisMetrics,
                                        constraint_columns, constraint_table, objective_columns)
from linkage.synthesis_vector import batch_from_vectors, design_from_vector

#: How many of the least-violating designs a run with no feasible design reports.
INFEASIBLE_REPORTED = 20
#: deg: the smallest spacing the repair keeps between knots and from 0 and 360.
KNOT_EPSILON = 1e-6


# --------------------------------------------------------------------------- problem
class PlanterProblem(Problem):
    """The planter synthesis as a pymoo problem, vectorised over the population.

    Parameters
    ----------
    case : PlanterCase
        Requirements; its targets fix the number of knots ``n = targets - 1``.
    n_knots : int
    settings : SynthesisConfig
    """

    def __init__(self, case: PlanterCase, n_knots: int, settings: SynthesisConfig,
                 release: ReleasePlan | None = None):
        self.case, self.n, self.settings, self.release = case, n_knots, settings, release
        self.objective_names = settings.objectives or default_objectives(case)
        check_objectives_have_requirements(self.objective_names, case)
        b = settings.bounds
        xl = [b.L1[0], b.L2[0], b.psi_a[0], b.psi_b[0]] + [b.knots[0]] * (2 * n_knots)
        xu = [b.L1[1], b.L2[1], b.psi_a[1], b.psi_b[1]] + [b.knots[1]] * (2 * n_knots)
        self._constraints = constraint_table(case, settings, n_knots, release)
        self.constraint_names = [name for name, _ in self._constraints]
        self.evaluations = 0
        super().__init__(n_var=4 + 2 * n_knots, n_obj=len(self.objective_names),
                         n_ieq_constr=len(self.constraint_names), xl=np.array(xl),
                         xu=np.array(xu))

    def metrics(self, X: np.ndarray) -> SynthesisMetrics:
        designs = batch_from_vectors(X, self.n)
        m = evaluate_planter(self.case, designs, with_hole="hole_width" in self.objective_names,
                             with_path=False, with_radius="rho_min" in self.objective_names)
        assert m.grid is not None                    # (evaluate_planter always sets it)
        release = None if self.release is None else \
            sampled_release(self.release, self.case, designs, *m.grid)
        return SynthesisMetrics(m, release)

    def objectives_of(self, m: SynthesisMetrics) -> np.ndarray:
        """F columns (N, n_obj), minimised."""
        return objective_columns(self.objective_names, self.case, m)

    def constraints_of(self, X: np.ndarray, m: SynthesisMetrics) -> np.ndarray:
        """G columns (N, n_constr); a design is feasible where all are <= 0."""
        return constraint_columns(self._constraints, X, m)

    def _evaluate(self, X, out, *args, **kwargs):
        with np.errstate(all="ignore"):
            m = self.metrics(X)
            F = self.objectives_of(m)
        self.evaluations += len(X)
        out["F"] = np.where(np.isfinite(F), F, 1e9)
        out["G"] = self.constraints_of(X, m)


class SortedKnots(Repair):
    """Keep each knot list increasing, so every individual is a spline that exists."""

    def __init__(self, n: int):
        super().__init__()
        self.n = n

    def _do(self, problem, X, **kwargs):
        X = np.array(X, dtype=float, copy=True)
        n = self.n
        lo, hi = problem.xl[4], problem.xu[4]
        # Strictly inside (0, 360) and strictly increasing, even where a variation
        # operator clipped two knots onto the same bound.
        step = KNOT_EPSILON * np.arange(1, n + 1)
        for block in (slice(4, 4 + n), slice(4 + n, 4 + 2 * n)):
            k = np.sort(X[:, block], axis=1)
            k = np.maximum(k, max(lo, 0.0) + step)
            k = np.maximum.accumulate(k - step, axis=1) + step
            X[:, block] = np.minimum(k, min(hi, 360.0) - step[::-1])
        return X


class NearIdentitySampling(Sampling):
    """Initial designs whose phi knots lie near their chi knots (ratio near 1).

    A uniform draw of both knot lists gives mostly negative ratios; drawing
    phi as chi plus a spread keeps most of the first population valid.
    """

    def __init__(self, n: int, spread_deg: float = 25.0):
        super().__init__()
        self.n, self.spread = n, spread_deg

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        rng = random_state if random_state is not None else np.random.default_rng()
        n, xl, xu = self.n, problem.xl, problem.xu
        X = xl + rng.random((n_samples, problem.n_var)) * (xu - xl)
        chi = np.sort(X[:, 4 + n:], axis=1)
        phi = np.sort(np.clip(chi + rng.normal(0.0, self.spread, chi.shape), xl[4], xu[4]), axis=1)
        X[:, 4:4 + n], X[:, 4 + n:] = phi, chi
        return X


def objectives_and_violations(pop: Any) -> tuple[np.ndarray, np.ndarray]:
    """F (P, n_obj) and CV (P,) of a pymoo population, read from its individuals directly
    (the same arrays as ``pop.get``, which looks each key up by name on every individual:
    0.44 against 0.18 ms for 400, on every generation's stall check)."""
    return np.array([ind.F for ind in pop]), np.array([ind.CV[0] for ind in pop])


class Progress(Callback):
    """Prints generation, best value of each objective among feasible designs, elapsed time."""

    def __init__(self, names, stream, every: int = 10, total: int | None = None):
        super().__init__()
        self.names, self.stream, self.every, self.total = names, stream, every, total
        self.start = time.perf_counter()
        self.generations = 0

    def notify(self, algorithm: Any) -> None:
        gen = algorithm.n_gen
        self.generations = gen
        if self.stream is None or (gen % self.every and gen != 1):
            return
        F, cv = objectives_and_violations(algorithm.pop)
        ok = cv <= 0
        if ok.any():
            best = F[ok].min(axis=0)
            shown = ", ".join(f"{n} {(-v if n in MAXIMISED else v):.3f}"
                              for n, v in zip(self.names, best))
        else:
            shown = f"no feasible design yet (smallest violation {cv.min():.3g})"
        elapsed = time.perf_counter() - self.start
        left = ""
        if self.total:                     # at most total generations (a stall stops earlier)
            left = f", at most {elapsed / gen * max(self.total - gen, 0):.0f} s left"
        print(f"gen {gen:4d}/{'?' if self.total is None else self.total}  {shown}  [{elapsed:.1f} s{left}]",
              file=self.stream, flush=True)


class StallTermination(Termination):
    """Stop at ``n_max_gen``, or when the front's best values stop improving.

    The front has stalled when, for ``stall`` generations, no objective's best
    feasible value (nor, before any design is feasible, the smallest violation)
    improved by more than ``rtol`` of its range in the population.
    """

    def __init__(self, n_max_gen: int, stall: int, rtol: float = 1e-3):
        super().__init__()
        self.n_max_gen, self.stall, self.rtol = n_max_gen, stall, rtol
        self.best = None
        self.last_improvement = 0

    def _update(self, algorithm):
        gen = algorithm.n_gen or 0
        pop = algorithm.pop
        if pop is not None and len(pop):
            F, cv = objectives_and_violations(pop)
            ok = cv <= 0
            now = F[ok].min(axis=0) if ok.any() else np.array([cv.min()])
            scale = (np.ptp(F[ok], axis=0) if ok.sum() > 1 else np.abs(now)) + 1e-12
            if self.best is None or self.best.shape != now.shape or \
                    np.any(now < self.best - self.rtol * scale):
                self.best = now if self.best is None or self.best.shape != now.shape \
                    else np.minimum(self.best, now)
                self.last_improvement = gen
        if gen - self.last_improvement >= self.stall:
            return 1.0
        return min(1.0, gen / self.n_max_gen)


def make_algorithm(settings: SynthesisConfig, n: int, n_obj: int) -> Any:
    """The configured pymoo algorithm, with the knot-aware sampling and repair."""
    common = dict(pop_size=settings.pop, sampling=NearIdentitySampling(n), repair=SortedKnots(n),
                  eliminate_duplicates=True)
    name = settings.algorithm
    if name in ("nsga3", "unsga3"):
        from pymoo.algorithms.moo.nsga3 import NSGA3
        from pymoo.algorithms.moo.unsga3 import UNSGA3
        from pymoo.util.ref_dirs import get_reference_directions
        parts = {1: 1, 2: 99, 3: 12, 4: 7}.get(n_obj, 4)
        refs = get_reference_directions("das-dennis", n_obj, n_partitions=parts)
        return (NSGA3 if name == "nsga3" else UNSGA3)(ref_dirs=refs, **common)
    if name == "spea2":
        from pymoo.algorithms.moo.spea2 import SPEA2
        return SPEA2(**common)
    if name == "smsemoa":
        from pymoo.algorithms.moo.sms import SMSEMOA
        return SMSEMOA(**common)
    from pymoo.algorithms.moo.nsga2 import NSGA2
    return NSGA2(**common)


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class SynthesisResult:
    """What a run found; no files are touched here.

    Attributes
    ----------
    X : (P, 4 + 2n) Pareto designs (mm, deg), sorted by the first objective.
    F : (P, n_obj) their objectives, in the user's sense (convexity and rho_min positive).
    CV : (P,) constraint violation (0 for feasible designs).
    G : (P, n_constr) constraint values.
    chosen : index into X of the selected design.
    feasible : whether any feasible design was found.
    """
    problem: PlanterProblem
    X: np.ndarray
    F: np.ndarray
    CV: np.ndarray
    G: np.ndarray
    chosen: int
    feasible: bool
    generations: int
    evaluations: int
    seconds: float
    release_checks: tuple[ReleaseCheck, ...] | None = None   # the exact check, per design

    @property
    def objective_names(self) -> tuple[str, ...]:
        return self.problem.objective_names

    @property
    def release_passed(self) -> np.ndarray:
        """(P,) whether each design passes the exact release check (all, without a plan)."""
        if self.release_checks is None:
            return np.ones(len(self.X), bool)
        return np.array([c.passes for c in self.release_checks], bool)

    @property
    def planned(self) -> bool:
        """Feasible, and some design passes the exact release check."""
        return self.feasible and bool(self.release_passed.any())

    def release_misses(self) -> list[tuple[str, float | None]]:
        """With no design passing the exact check: what the design that misses least
        misses, each with by how much (None where the check has no figure)."""
        if self.release_checks is None or self.release_passed.any():
            return []
        return least_missing(self.release_checks)

    def design(self, k: int | None = None) -> PlanterDesign:
        return design_from_vector(self.X[self.chosen if k is None else k], self.problem.n)

    def unmet(self) -> list[tuple[str, float]]:
        """Requirements no design met, with the smallest violation found (when infeasible)."""
        if self.feasible:
            return []
        G = self.G.copy()
        G[:, :VALIDITY_COLUMNS] = np.where(G[:, :VALIDITY_COLUMNS] >= VALIDITY_PENALTY / 2,
                                           G[:, :VALIDITY_COLUMNS] - VALIDITY_PENALTY,
                                           G[:, :VALIDITY_COLUMNS])
        best = np.maximum(G, 0.0).min(axis=0)
        return [(name, float(v)) for name, v in zip(self.problem.constraint_names, best) if v > 0]


def reevaluate(problem: PlanterProblem, X: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """F, G and the worst target miss of each design, without the GA's 1e9 stand-ins.

    In one batch: a design's numbers do not depend on the other designs in its
    batch (tested bit for bit), so ``geargen analyze``, which evaluates one design
    alone, reproduces the reported numbers exactly.  The target miss is the largest
    error of the position and coincidence objectives (mm; 0 where there are none).
    """
    case = problem.case
    with np.errstate(all="ignore"):
        m = problem.metrics(X)
        F = problem.objectives_of(m)
        G = problem.constraints_of(X, m)
    errors = [m.planter.position_errors[:, k] for k, r in enumerate(case.positions)
              if r.role == "objective"]
    errors += [m.planter.coincidence_errors[:, k] for k, r in enumerate(case.coincidences)
               if r.role == "objective"]
    miss = np.max(np.stack(errors, axis=1), axis=1) if errors else np.zeros(len(X))
    return F, G, miss


def exact_release_checks(problem: PlanterProblem, X: np.ndarray,
                         map_fn: Callable[..., Iterable] = map
                         ) -> tuple[ReleaseCheck, ...]:
    """The exact release check of each design (:func:`linkage.release_check.check_front`)."""
    with np.errstate(all="ignore"):
        sampled = problem.metrics(X).release
    if problem.release is None or sampled is None:
        raise ValueError("exact release checks need a problem with a release requirement")
    return check_front(problem.release, problem.case,
                       [design_from_vector(x, problem.n) for x in X], sampled, map_fn)


def select_design(F_min: np.ndarray, weights: ArrayLike | None = None) -> int:
    """Index of the knee point (or the best weighted compromise) of a front.

    Objectives are normalised to [0, 1] over the front; the knee is the point
    farthest below the hyperplane through the normalised extremes
    (sum f = 1), i.e. the smallest equal-weight sum.  ``weights`` replaces the
    equal weights.  Ties go to the lower index, so the choice is deterministic.
    """
    lo, hi = F_min.min(axis=0), F_min.max(axis=0)
    span = np.where(hi - lo > 1e-12, hi - lo, 1.0)
    norm = (F_min - lo) / span
    w = np.ones(F_min.shape[1]) if weights is None else np.asarray(weights, float)
    return int(np.argmin(norm @ w))


def run_synthesis(case: PlanterCase, n_knots: int, settings: SynthesisConfig,
                  progress_stream: TextIO | None = None, release: ReleasePlan | None = None,
                  map_fn: Callable[..., Iterable] = map) -> SynthesisResult:
    """Run the GA; return the Pareto set and the chosen design.

    With a ``release`` plan the GA's constraints include the sampled release, every
    reported design is checked exactly (:func:`linkage.release_check.check_release`) and
    the design is chosen among those that pass; ``map_fn(fn, items)`` spreads those checks
    (the command line's export.workers.fork_map: both cores).

    No files are touched and no process setting is changed: a command line that wants
    the faster heap calls :func:`linkage.heap.keep_freed_memory` itself (``geargen`` does).
    """
    from pymoo.optimize import minimize

    if settings.weights is not None:
        n_obj = len(settings.objectives or default_objectives(case))
        if len(settings.weights) != n_obj:
            raise ConfigError("planter.synthesis.weights", list(settings.weights),
                              f"{n_obj} weights, one per objective")
    span = settings.bounds.knots[1] - settings.bounds.knots[0]
    if (n_knots + 1) * settings.min_knot_gap > span + 1e-9:
        raise ConfigError("planter.synthesis.min_knot_gap", settings.min_knot_gap,
                          f"at most {span / (n_knots + 1):g} deg: {n_knots} knots must fit, "
                          f"spaced by it, within bounds.knots")
    problem = PlanterProblem(case, n_knots, settings, release)
    algorithm = make_algorithm(settings, n_knots, problem.n_obj)
    termination = StallTermination(settings.gens, settings.stall)
    start = time.perf_counter()
    progress = Progress(problem.objective_names, progress_stream, total=settings.gens)
    res = minimize(problem, algorithm, termination, seed=settings.seed, verbose=False,
                   callback=progress, copy_algorithm=False)
    seconds = time.perf_counter() - start
    opt = res.opt
    if opt is None or len(opt) == 0:
        # Nothing feasible: report the least-violating designs of the last population.
        pop = res.algorithm.pop
        opt = pop[np.argsort(pop.get("CV")[:, 0], kind="stable")[:INFEASIBLE_REPORTED]]
    X = np.atleast_2d(opt.get("X"))
    F = np.atleast_2d(opt.get("F"))
    G = np.atleast_2d(opt.get("G"))
    CV = np.atleast_1d(opt.get("CV")).reshape(-1)
    feasible = bool(np.any(CV <= 0))
    if feasible:
        keep = CV <= 0
        X, F, G, CV = X[keep], F[keep], G[keep], CV[keep]
    # Judge each reported design on its own, exactly as `geargen analyze` will.
    F, G, miss = reevaluate(problem, X)
    CV = np.maximum(G, 0.0).sum(axis=1)
    if feasible and np.any(CV <= 0):
        keep = CV <= 0
        X, F, G, CV, miss = X[keep], F[keep], G[keep], CV[keep], miss[keep]
    order = np.lexsort(tuple(X.T[::-1]) + (F[:, 0],))   # by objective 1, ties by design
    X, F, G, CV, miss = X[order], F[order], G[order], CV[order], miss[order]
    checks = None if release is None else exact_release_checks(problem, X, map_fn=map_fn)
    passed = np.ones(len(X), bool) if checks is None else np.array([c.passes for c in checks])
    if feasible and passed.any():
        # The choice is made among the designs that pass the exact release check and
        # hit every target within the tolerance a workshop would accept; the knee of
        # all that pass otherwise.
        hits = np.flatnonzero((miss <= settings.target_tolerance) & passed)
        pool = hits if len(hits) else np.flatnonzero(passed)
        chosen = int(pool[select_design(F[pool], settings.weights)])
    else:
        chosen = int(np.argmin(CV))
    sign = np.array([-1.0 if n in MAXIMISED else 1.0 for n in problem.objective_names])
    return SynthesisResult(problem=problem, X=X, F=F * sign, CV=CV, G=G, chosen=chosen,
                           feasible=feasible, generations=progress.generations,
                           evaluations=problem.evaluations, seconds=seconds,
                           release_checks=checks)
