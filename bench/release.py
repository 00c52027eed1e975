#!/usr/bin/env python3
"""The release surrogate against the exact check, on designs from real synthesis runs.

Runs the synthesis (the example's requirements, with the release plan) and keeps every
design the GA evaluated that is a valid mechanism meeting every other constraint (the
designs the release columns decide about); draws ``--designs`` of them (default 2400,
evenly over the run) and judges each by the surrogate (one vectorised call, as the GA
does) and by :func:`linkage.release_check.check_release`, one design at a time.

Each design is checked exactly in the carrier sense the surrogate kept, released where it
planned (:func:`linkage.release_check.check_release`: the planting process of
linkage/process.py on the planned duckbill opening).  Prints the false-feasible and
false-infeasible counts of each release requirement and of all the release checks
together (the exact ones include the duckbill's own: cam limits, windows), and the
errors in mm (both clearances are signed: negative where a jaw reaches into the pot).
Run from the repository root:  python bench/release.py [--designs N] [--seed S]
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from geargen.config import load_toml  # noqa: E402
from linkage import synthesis  # noqa: E402
from linkage.planter_config import planter_config  # noqa: E402
from linkage.release_check import check_release  # noqa: E402
from linkage.release_surrogate import SENSE_COLUMNS, plan_release  # noqa: E402
from linkage.synthesis import PlanterProblem, run_synthesis  # noqa: E402
from linkage.synthesis_config import SynthesisConfig  # noqa: E402
from linkage.synthesis_vector import design_from_vector  # noqa: E402

EXAMPLE = Path(__file__).resolve().parent.parent / "export" / "examples" / "seed.toml"


def collect(cfg, plan, settings):
    """Every design the GA evaluated, with its G, in the order evaluated."""
    seen_X, seen_G = [], []
    evaluate = PlanterProblem._evaluate

    def recording(self, X, out, *args, **kwargs):
        evaluate(self, X, out, *args, **kwargs)
        seen_X.append(np.array(X))
        seen_G.append(np.array(out["G"]))
    PlanterProblem._evaluate = recording
    exact = synthesis.exact_release_checks
    synthesis.exact_release_checks = lambda problem, X, **_: None      # the designs are checked below
    try:
        result = run_synthesis(cfg.case, cfg.design.knots, settings, release=plan)
    finally:
        PlanterProblem._evaluate = evaluate
        synthesis.exact_release_checks = exact
    return result, np.concatenate(seen_X), np.concatenate(seen_G)


def main(count: int = 2400, seed: int = 1) -> None:
    cfg = planter_config(load_toml(EXAMPLE))
    plan = plan_release(cfg.duckbill, cfg.case, cfg.seedling)
    settings = SynthesisConfig(seed=seed)
    t = time.perf_counter()
    result, X, G = collect(cfg, plan, settings)
    problem = result.problem
    release_cols = sum(1 for name in problem.constraint_names if name.endswith("(sampled)"))
    others_ok = (G[:, :-release_cols] <= 0).all(axis=1)
    X = X[others_ok]
    _, keep = np.unique(X, axis=0, return_index=True)
    X = X[np.sort(keep)]
    pick = np.unique(np.linspace(0, len(X) - 1, min(count, len(X))).round().astype(int))
    X = X[pick]
    print(f"{len(pick)} designs (of {others_ok.sum()} evaluated that meet every other constraint) "
          f"from a {result.generations}-generation run, {time.perf_counter() - t:.0f} s")
    with np.errstate(all="ignore"):
        s = problem.metrics(X).release
    t = time.perf_counter()
    checks = [check_release(plan, cfg.case, design_from_vector(x, problem.n), SENSE_COLUMNS[s.best[k]],
                            float(s.chi[k, s.best[k]])) for k, x in enumerate(X)]
    print(f"exact check: {(time.perf_counter() - t) / len(X):.3f} s per design (the kept sense)")
    ok = np.array([c.error is None for c in checks])
    print(f"{(~ok).sum()} planned openings the duckbill cannot realise (counted as failing)")
    exact = {name: np.array([c.figure(key) for c in checks]) for name, key in (
        ("depth", "depth"), ("bottom", "release_above_bottom"),
        ("clearance", "released_pot_clearance"))}
    surr = {"depth": s.kept(s.depth), "bottom": s.kept(s.above_bottom),
            "clearance": s.kept(s.clearance)}
    need = {"depth": plan.depth, "bottom": plan.bottom_tolerance, "clearance": plan.margin}
    passes = np.array([c.passes for c in checks])
    for name in ("depth", "bottom", "clearance"):
        if need[name] is None:
            print(f"{name:9s}: no requirement")
            continue
        sign = -1.0 if name == "bottom" else 1.0             # bottom: at most the tolerance
        ok_e = ok & (sign * (exact[name] - need[name]) >= 0)
        ok_s = sign * (surr[name] - need[name]) >= 0
        err = (surr[name] - exact[name])[ok]
        print(f"{name:9s}: exact passes {ok_e.sum():5d}, surrogate {ok_s.sum():5d}; "
              f"false-feasible {int((ok_s & ~ok_e).sum())}, false-infeasible "
              f"{int((~ok_s & ok_e).sum())}; surrogate - exact {err.min():+.4f} .. "
              f"{err.max():+.4f} mm (1st-99th percentile {np.percentile(err, 1):+.4f} .. "
              f"{np.percentile(err, 99):+.4f})")
    all_s = np.ones(len(X), bool)
    for name in ("depth", "bottom", "clearance"):
        if need[name] is not None:
            sign = -1.0 if name == "bottom" else 1.0
            all_s &= sign * (surr[name] - need[name]) >= 0
    print(f"all release checks: exact passes {passes.sum()}, surrogate {all_s.sum()}; "
          f"false-feasible {int((all_s & ~passes).sum())}, false-infeasible "
          f"{int((~all_s & passes).sum())}")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(count=int(args[args.index("--designs") + 1]) if "--designs" in args else 2400,
         seed=int(args[args.index("--seed") + 1]) if "--seed" in args else 1)
