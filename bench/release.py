#!/usr/bin/env python3
"""The release surrogate against the exact check, on designs from real synthesis runs.

Runs the synthesis (the example's requirements, with the release plan) and keeps every
design the GA evaluated that is a valid mechanism meeting every other constraint (the
designs the release columns decide about); draws ``--designs`` of them (default 2400,
evenly over the run) and judges each by the surrogate (one vectorised call, as the GA
does) and by :func:`linkage.release_check.check_release`, one design at a time.

Prints the false-feasible and false-infeasible counts of each release requirement and
of the three together, and the worst errors in mm (the clearance's where the exact
check finds the jaws clear of the pot; where they touch it reports 0 and the surrogate
a penetration, which is consistent whenever the surrogate is <= 0).
Run from the repository root:  python bench/release.py [--designs N] [--seed S]
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from geargen.config import load_toml  # noqa: E402
from linkage.planter_config import planter_config  # noqa: E402
from linkage.release_check import check_release  # noqa: E402
from linkage.release_surrogate import default_requirement, plan_release  # noqa: E402
from linkage.synthesis import (PlanterProblem, SynthesisConfig, design_from_vector,  # noqa: E402
                               run_synthesis)

EXAMPLE = Path(__file__).resolve().parent.parent / "export" / "examples" / "planter.toml"


def collect(cfg, plan, settings):
    """Every design the GA evaluated, with its G, in the order evaluated."""
    seen_X, seen_G = [], []
    evaluate = PlanterProblem._evaluate

    def recording(self, X, out, *args, **kwargs):
        evaluate(self, X, out, *args, **kwargs)
        seen_X.append(np.array(X))
        seen_G.append(np.array(out["G"]))
    PlanterProblem._evaluate = recording
    try:
        result = run_synthesis(cfg.case, cfg.design.knots, settings, release=plan)
    finally:
        PlanterProblem._evaluate = evaluate
    return result, np.concatenate(seen_X), np.concatenate(seen_G)


def main(count: int = 2400, seed: int = 1) -> None:
    cfg = planter_config(load_toml(EXAMPLE))
    plan = plan_release(cfg.duckbill, cfg.case, default_requirement(cfg.case))
    settings = SynthesisConfig(seed=seed)
    t = time.perf_counter()
    result, X, G = collect(cfg, plan, settings)
    problem = result.problem
    release_cols = len(problem.constraint_names) - 3
    others_ok = (G[:, :release_cols] <= 0).all(axis=1)
    X = X[others_ok]
    _, keep = np.unique(X, axis=0, return_index=True)
    X = X[np.sort(keep)]
    pick = np.unique(np.linspace(0, len(X) - 1, min(count, len(X))).round().astype(int))
    X = X[pick]
    print(f"{len(pick)} designs (of {others_ok.sum()} evaluated that meet every other constraint) "
          f"from a {result.generations}-generation run, {time.perf_counter() - t:.0f} s")
    with np.errstate(all="ignore"):
        sampled = problem.metrics(X).release
    t = time.perf_counter()
    checks = [check_release(plan, cfg.case, design_from_vector(x, problem.n)) for x in X]
    print(f"exact check: {1e3 * (time.perf_counter() - t) / len(X):.1f} ms per design")
    req = plan.requirement
    exact = {"depth": np.array([c.depth for c in checks]),
             "clearance": np.array([c.best_clearance for c in checks]),
             "bottom": np.array([c.above_bottom for c in checks])}
    surr = {"depth": sampled.depth, "clearance": sampled.best_clearance,
            "bottom": sampled.above_bottom}
    ok_exact = {"depth": exact["depth"] >= req.depth, "clearance": exact["clearance"] >= req.margin,
                "bottom": exact["bottom"] <= req.bottom_tolerance}
    ok_surr = {"depth": surr["depth"] >= req.depth, "clearance": surr["clearance"] >= req.margin,
               "bottom": surr["bottom"] <= req.bottom_tolerance}
    for name in ("depth", "bottom", "clearance"):
        ff = int((ok_surr[name] & ~ok_exact[name]).sum())
        fi = int((~ok_surr[name] & ok_exact[name]).sum())
        if name == "clearance":
            clear = exact[name] > 0
            err = surr[name][clear] - exact[name][clear]
            inconsistent = int(((surr[name] > 0) & ~clear).sum())
            worst = (f"surrogate - exact where the jaws clear the pot ({clear.sum()} designs): "
                     f"{err.min():+.3f} .. {err.max():+.3f} mm; where they touch it the "
                     f"surrogate is > 0 on {inconsistent}")
        else:
            err = surr[name] - exact[name]
            worst = f"surrogate - exact {err.min():+.4f} .. {err.max():+.4f} mm"
        print(f"{name:9s}: exact passes {ok_exact[name].sum():5d}, surrogate {ok_surr[name].sum():5d}; "
              f"false-feasible {ff}, false-infeasible {fi}; {worst}")
    all_e = ok_exact["depth"] & ok_exact["clearance"] & ok_exact["bottom"]
    all_s = ok_surr["depth"] & ok_surr["clearance"] & ok_surr["bottom"]
    sense_agree = float(np.mean(np.array([c.sense for c in checks]) == sampled.sense))
    print(f"all three: exact passes {all_e.sum()}, surrogate {all_s.sum()}; false-feasible "
          f"{int((all_s & ~all_e).sum())}, false-infeasible {int((~all_s & all_e).sum())}; "
          f"better exit agrees on {100 * sense_agree:.1f} %")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(count=int(args[args.index("--designs") + 1]) if "--designs" in args else 2400,
         seed=int(args[args.index("--seed") + 1]) if "--seed" in args else 1)
