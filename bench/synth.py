#!/usr/bin/env python3
"""Benchmark of the planter synthesis (issue: vectorised pymoo problem).

Prints, in one process (the machine is noisy, so only ratios are meaningful):
  1. evaluations per second of the vectorised problem (whole population per call);
  2. the same model evaluated one individual at a time, the straightforward way
     (scipy's periodic CubicSpline per design, numpy over the sample angles),
     and geargen's own code called with one design at a time;
  3. the floor: pymoo's own NSGA-II (same algorithm object: pop, sampling, repair,
     duplicate elimination) on a zero-cost problem of the same shapes (n_var, n_obj,
     n_constr) for the same number of generations, against a full default `synth`
     run; evaluations per second and the share of the run spent in evaluation.
     Each pair runs back to back, ``--repeat`` times (default 3), timed in CPU time
     of this process (wall time also shown); the last line is ``floor ratio X.XX``,
     the median of the pairs' ratios (goal <= 1.5).
With the release planned (the synthesis's default since issue 22; ``--old``: without it).
``--quality``: one default run with and one without the release, the fronts' hypervolume
on the old objectives.
Run from the repository root:  python bench/synth.py [--no-full] [--repeat N] [--old] [--quality]
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from geargen.config import load_toml  # noqa: E402
from geargen.planar import triangle_segment_distance  # noqa: E402
from linkage.planter_config import planter_config  # noqa: E402
from linkage.planter_evaluation import GRID_SAMPLES  # noqa: E402
from linkage import synthesis  # noqa: E402
from linkage.release_surrogate import plan_release  # noqa: E402
from linkage.synthesis import (NearIdentitySampling, PlanterProblem, SortedKnots,  # noqa: E402
                               make_algorithm, run_synthesis)
from linkage.synthesis_config import SynthesisConfig  # noqa: E402
from linkage.synthesis_criteria import VALIDITY_PENALTY  # noqa: E402
from pymoo.core.problem import Problem  # noqa: E402

EXAMPLE = Path(__file__).resolve().parent.parent / "export" / "examples" / "planter.toml"


def straightforward_evaluation(x, case, n, settings):
    """F and G of one design, written plainly (scipy spline, numpy over angles only).

    Same model and same outputs as PlanterProblem: F = (deviation sum, -convexity,
    in-soil swing), G = (knot spacing x2, ratio, convexity, carrier height, per-target
    deviation limits, height targets, beak clear of the other arm).
    """
    L1, L2, pa, pb = x[0], x[1], math.radians(x[2]), math.radians(x[3])
    phi, chi = np.radians(x[4:4 + n]), np.radians(x[4 + n:])
    g = CubicSpline(np.r_[0, chi, 2 * np.pi], np.r_[0, phi - chi, 0], bc_type="periodic")
    Phi = lambda c: c + g(np.mod(c, 2 * np.pi))                   # noqa: E731
    om = Phi(math.pi)
    beta = lambda c: Phi(c + math.pi) - om                         # noqa: E731
    u = lambda t: np.array([math.cos(t), math.sin(t)])             # noqa: E731
    a0 = np.array(case.planting_point) - L1 * u(pa) - L2 * u(pb)
    d = np.array(case.travel_direction) / np.linalg.norm(case.travel_direction)
    knots = np.r_[0, chi]

    def tip(c):
        return a0 + L1 * u(pa + Phi(c)) + L2 * u(pb + Phi(c) - beta(c))

    errors = []
    for r in case.positions:
        c = knots[r.target - 1]
        p = tip(c)
        if r.frame == "soil":
            p = p + case.S0 * (Phi(c) + case.soil_lap(r.target) * 2 * np.pi) / (2 * np.pi) * d
        errors.append(float(np.hypot(*(p - [r.x, r.y]))))
    s, e = case.in_soil
    seg = np.linspace(knots[s - 1] - 2 * np.pi, knots[e - 1], 2001)
    arm = pb + Phi(seg) - beta(seg)
    swing = math.degrees(arm.max() - arm.min())
    c = np.r_[np.linspace(0, 2 * np.pi, 4 * GRID_SAMPLES, endpoint=False), knots, knots - 1e-9]
    i, di, ddi = 1 + g(np.mod(c, 2 * np.pi), 1), g(np.mod(c, 2 * np.pi), 2), g(np.mod(c, 2 * np.pi), 3)
    a = L1 / 2
    ks = []
    for r, dr, ddr, t1, t2 in ((a / (1 + i), -a * di / (1 + i) ** 2,
                                -a * (ddi / (1 + i) ** 2 - 2 * di * di / (1 + i) ** 3), i, di),
                               (a * i / (1 + i), a * di / (1 + i) ** 2,
                                a * (ddi / (1 + i) ** 2 - 2 * di * di / (1 + i) ** 3), 1.0, 0.0)):
        k = (r * r * t1 ** 3 + 2 * dr * dr * t1 - r * ddr * t1 + r * dr * t2) / \
            (dr * dr + (r * t1) ** 2) ** 1.5
        ks.append(k.min() * a / 2)
    F = [sum(errors), -min(ks), swing]
    gaps = lambda k: np.diff(np.r_[0.0, k, 360.0]).min()          # noqa: E731
    G = [settings.min_knot_gap - gaps(x[4:4 + n]), settings.min_knot_gap - gaps(x[4 + n:]),
         settings.min_ratio - i.min(), settings.min_convexity - min(ks),
         settings.min_housing_clearance - (a0[1] - L1 - case.soil_y)]
    G += [err - settings.max_deviation for err in errors]
    G += [r.y_min - tip(knots[r.target - 1])[1] for r in case.heights]
    # beak vs the other arm: branch 2 is branch 1 half a carrier turn later
    grid = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    Phi_g = Phi(grid)
    chi2 = np.interp(Phi_g + math.pi, np.r_[Phi_g, Phi_g + 2 * np.pi], np.r_[grid, grid + 2 * np.pi])
    att = math.radians(case.beak.attitude)

    def frame(c):
        car, armang = pa + Phi(c), pb + Phi(c) - beta(c)
        planet = a0 + L1 * np.c_[np.cos(car), np.sin(car)]
        tipp = planet + L2 * np.c_[np.cos(armang), np.sin(armang)]
        ax = np.c_[np.cos(armang - pb + att), np.sin(armang - pb + att)]
        return planet, tipp, tipp - case.beak.length * ax, np.c_[-ax[:, 1], ax[:, 0]]
    _, tip1, mount1, n1 = frame(grid)
    planet2, _, mount2, _ = frame(chi2)
    wedge = np.stack([tip1, mount1 + 0.5 * case.beak.width * n1,
                      mount1 - 0.5 * case.beak.width * n1], axis=1)
    G.append(settings.min_branch_clearance -
             triangle_segment_distance(wedge, planet2, mount2).min())
    return np.array(F), np.array(G)


def rate(fn, count, repeat):
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return count / best


def main(full: bool = True, repeat: int = 3, release: bool = True) -> None:
    cfg = planter_config(load_toml(EXAMPLE))
    n = cfg.design.knots
    problem = PlanterProblem(cfg.case, n, SynthesisConfig())
    rng = np.random.default_rng(7)
    X = SortedKnots(n)._do(problem, NearIdentitySampling(n)._do(problem, 400, random_state=rng))

    def vectorised():
        out = {}
        problem._evaluate(X, out)
        return out

    def plain():
        return [straightforward_evaluation(x, cfg.case, n, problem.settings) for x in X]

    def own_one_at_a_time():
        for x in X[:, None, :]:
            problem._evaluate(x, {})

    out = vectorised()
    m = problem.metrics(X).planter
    valid = (m.min_ratio > problem.settings.min_ratio) & (m.convexity > 0)
    ref = plain()
    G = out["G"]
    G = np.where(G > VALIDITY_PENALTY / 2, G - VALIDITY_PENALTY, G)
    dF = np.abs(np.array([f for f, _ in ref])[valid] - out["F"][valid]).max(axis=0)
    dG = np.abs(np.array([g for _, g in ref])[valid] - G[valid]).max()
    v = rate(vectorised, len(X), 5)
    s = rate(plain, len(X), 2)
    o = rate(own_one_at_a_time, len(X), 2)
    print(f"population 400, {n} knots, {valid.sum()} valid designs compared: max |F_vectorised - "
          f"F_plain| = {', '.join(f'{d:.1e}' for d in dF)} (deviation, -convexity, swing); "
          f"max |G - G_plain| = {dG:.1e}")
    print(f"vectorised problem          {v:10.0f} evaluations/s")
    print(f"per-individual (scipy)      {s:10.0f} evaluations/s   ratio {v / s:6.1f}x  (goal >= 30x)")
    print(f"per-individual (own, N=1)   {o:10.0f} evaluations/s   ratio {v / o:6.1f}x")
    planned = PlanterProblem(cfg.case, n, SynthesisConfig(),
                             plan_release(cfg.duckbill, cfg.case, cfg.seedling))
    with np.errstate(all="ignore"):
        p = rate(lambda: planned._evaluate(X, {}), len(X), 5)
    print(f"with the release surrogate  {p:10.0f} evaluations/s   its cost +{100 * (v / p - 1):.0f} % "
          f"of the evaluation")
    if full:
        floor(cfg, n, repeat, plan_release(cfg.duckbill, cfg.case, cfg.seedling) if release
              else None)


class ZeroCost(Problem):
    """The synthesis problem's shapes and bounds, at no cost: F and G are slices of X.

    G mixes feasible and infeasible designs (about a quarter feasible at random), F
    three of the variables, so the non-dominated sorting has real fronts to sort.
    """

    def __init__(self, like):
        super().__init__(n_var=like.n_var, n_obj=like.n_obj, n_ieq_constr=like.n_ieq_constr,
                         xl=like.xl, xu=like.xu)

    def _evaluate(self, X, out, *args, **kwargs):
        Z = (X - self.xl) / (self.xu - self.xl)
        out["F"] = Z[:, :self.n_obj]
        out["G"] = np.tile(Z, 2)[:, :self.n_ieq_constr] - 0.9


def floor(cfg, n, repeat, release=None):
    """Full default runs against pymoo's own cost, back to back in this process.

    Times are this process's CPU time (the runs are single-threaded): on a machine
    shared with other jobs, wall time measures the neighbours as much as the code.
    Wall times are printed too.  With a ``release`` plan (the default: the synthesis
    plans the planting process) the GA runs with the release constraints; the exact
    release check of the front after the run is not the GA's loop and is skipped here
    (``bench/release.py`` and ``--quality`` time it).
    """
    from pymoo.optimize import minimize
    settings = SynthesisConfig()
    spent = [0.0]
    evaluate = PlanterProblem._evaluate
    exact = synthesis.exact_release_checks

    def timed(self, X, out, *args, **kwargs):        # CPU time spent inside the evaluation
        t = time.process_time()
        evaluate(self, X, out, *args, **kwargs)
        spent[0] += time.process_time() - t
    ratios = []
    for k in range(repeat):
        spent[0] = 0.0
        PlanterProblem._evaluate = timed
        synthesis.exact_release_checks = lambda problem, X, **_: None     # see the docstring
        try:
            t, w = time.process_time(), time.perf_counter()
            r = run_synthesis(cfg.case, n, settings, release=release)
            cpu, wall = time.process_time() - t, time.perf_counter() - w
        finally:
            PlanterProblem._evaluate = evaluate
            synthesis.exact_release_checks = exact
        like = PlanterProblem(cfg.case, n, settings, release)
        t, w = time.process_time(), time.perf_counter()
        minimize(ZeroCost(like), make_algorithm(settings, n, like.n_obj), ("n_gen", r.generations),
                 seed=settings.seed, verbose=False)
        base, base_wall = time.process_time() - t, time.perf_counter() - w
        ratios.append(cpu / base)
        print(f"run {k + 1}: zero-cost NSGA-II {base:5.2f} s, synth {cpu:5.2f} s CPU "
              f"(wall {base_wall:.2f} s, {wall:.2f} s; {r.generations} generations, "
              f"{r.evaluations} evaluations, {len(r.X)} Pareto designs): ratio {cpu / base:4.2f}; "
              f"{r.evaluations / spent[0]:6.0f} evaluations/s, "
              f"{100 * spent[0] / cpu:4.1f} % of the run in evaluation", flush=True)
    print(f"floor ratio {float(np.median(ratios)):.2f}")
    return r


def quality(cfg, n):
    """The default run's front with the release planned against the one without, on the
    old objectives (deviation sum, -convexity, swing): hypervolume from a fixed reference
    point, each front normalised by the same bounds (pymoo's HV indicator)."""
    from pymoo.indicators.hv import HV
    settings = SynthesisConfig()
    fronts = {}
    for name, plan in (("without the release", None), ("with the release", plan_release(
            cfg.duckbill, cfg.case, cfg.seedling))):
        t = time.process_time()
        r = run_synthesis(cfg.case, n, settings, release=plan)
        F = r.F * np.array([1.0, -1.0, 1.0])                   # minimised: -convexity
        if plan is not None:
            F = F[r.release_passed]
            print(f"{r.release_passed.sum()} of {len(r.X)} pass the exact release check; the "
                  f"run with it {time.process_time() - t:.1f} s CPU", flush=True)
        fronts[name] = F
    ref = np.array([2.0 * settings.max_deviation, -settings.min_convexity, 90.0])
    ideal = np.min([F.min(axis=0) for F in fronts.values()], axis=0)
    hv = HV(ref_point=np.ones(3))
    for name, F in fronts.items():
        Z = (F - ideal) / (ref - ideal)
        best = F.min(axis=0)
        print(f"front {name}: {len(F)} designs, best deviation {best[0]:.3f} mm, convexity "
              f"{-best[1]:.3f}, swing {best[2]:.2f} deg; hypervolume {hv(Z):.4f} (reference "
              f"deviation {ref[0]:g} mm, convexity {-ref[1]:g}, swing {ref[2]:g} deg)")


if __name__ == "__main__":
    args = sys.argv[1:]
    repeat = int(args[args.index("--repeat") + 1]) if "--repeat" in args else 3
    if "--quality" in args:
        cfg = planter_config(load_toml(EXAMPLE))
        quality(cfg, cfg.design.knots)
    else:
        main(full="--no-full" not in args, repeat=repeat, release="--old" not in args)
