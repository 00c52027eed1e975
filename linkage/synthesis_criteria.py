"""What the synthesis asks of a design: its objectives (the F columns, minimised) and its
constraints (the G columns, feasible where <= 0), computed from a batch's metrics.

Requirements the config declares as objectives become columns of F; those declared as
constraints, and the validity of a design (knot spacing, phi' > 0, rack-cuttable pitch
curves), become columns of G, each with its name beside it (:func:`constraint_table`).
The GA that searches them is :mod:`linkage.synthesis`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from linkage.planter_case import PlanterCase
from linkage.planter_evaluation import PlanterMetrics
from linkage.release_surrogate import ReleasePlan, SampledRelease
from linkage.requirements import RequirementCheck, requirement_checks
from linkage.synthesis_config import SynthesisConfig
from linkage.synthesis_vector import knot_gaps

#: The first G columns say whether a design is a valid mechanism (knot spacing, ratio).
VALIDITY_COLUMNS = 3
VALIDITY_PENALTY = 1e6


@dataclass(frozen=True)
class SynthesisMetrics:
    """The planter's metrics and, with a release plan, the sampled release."""
    planter: PlanterMetrics
    release: SampledRelease | None


def constraint_table(case: PlanterCase, settings: SynthesisConfig, n: int,
                     release: ReleasePlan | None = None) -> list[tuple[str, Callable]]:
    """(name, G column) of every constraint, in G's order: name and column side by side.

    Each column is ``fn(X, metrics) -> (N,)``, feasible where <= 0.  The first
    ``VALIDITY_COLUMNS`` say whether a design is a mechanism at all.
    """
    s = settings
    limit = s.max_deviation
    table = [("knot spacing of phi", lambda X, m: s.min_knot_gap - knot_gaps(X[:, 4:4 + n])),
             ("knot spacing of chi", lambda X, m: s.min_knot_gap - knot_gaps(X[:, 4 + n:])),
             ("ratio phi'(chi) > 0", lambda X, m: s.min_ratio - m.planter.min_ratio),
             ("pitch curves convex enough for a rack cutter",
              lambda X, m: s.min_convexity - m.planter.convexity),
             (f"carrier at least {s.min_housing_clearance:g} mm above the soil",
              lambda X, m: s.min_housing_clearance - m.planter.housing_clearance)]
    # each requirement's G column is its excess over its limit (linkage.requirements judges
    # it, as the report does); the objective positions and coincidences are held within
    # max_deviation.  (kind, role kept (None: all), label, limit (None: its own)), G's order
    kinds = [("position", "objective",
              lambda r: f"position target {r.target} reached within {limit:g} mm (max_deviation)",
              limit),
             ("coincide", "objective",
              lambda r: f"targets {r.targets[0]} and {r.targets[1]} coincide within {limit:g} mm "
                        f"(max_deviation)", limit),
             ("height", None, lambda r: f"height target {r.target} (y >= {r.y_min:g} mm)", None),
             ("position", "constraint",
              lambda r: f"position target {r.target} within {r.tolerance:g} mm", None),
             ("coincide", "constraint",
              lambda r: f"targets {r.targets[0]} and {r.targets[1]} coincide within "
                        f"{r.tolerance:g} mm", None),
             ("attitude", "constraint",
              lambda r: f"attitude at target {r.target} within {r.tolerance:g} deg of {r.angle:g}",
              None),
             ("swing", "constraint",
              lambda r: f"swing over targets {r.segment[0]}-{r.segment[1]} <= {r.max:g} deg", None),
             ("depth", "constraint",
              lambda r: f"planting depth within {r.tolerance:g} mm of {r.depth:g} mm", None)]
    checks = requirement_checks(case)
    table += [(label(c.requirement), _excess_column(c, bound))
              for kind, role, label, bound in kinds
              for c in checks if c.kind == kind and (role is None or c.role == role)]
    table.append((f"each beak at least {s.min_branch_clearance:g} mm from the other arm's "
                  f"centreline", lambda X, m: s.min_branch_clearance - m.planter.branch_clearance))
    r = release
    if r is not None:                 # each design's kept carrier sense (SampledRelease)
        lim = r.spec.drive.transmission_limit     # the drive's own (either sense)
        table.append((f"duckbill drive transmission angles >= {lim:g} deg over the stroke",
                      lambda X, m: lim - m.release.transmission))
        if r.depth is not None:
            table.append((f"pot released at least {r.depth:g} mm deep (sampled)",
                          lambda X, m: r.depth - m.release.kept(m.release.depth)))
        table += [(f"release within {r.bottom_tolerance:g} mm of the path's lowest point "
                   f"(sampled)", lambda X, m: m.release.kept(m.release.above_bottom) -
                   r.bottom_tolerance),
                  (f"open jaws clear the released pot by {r.margin:g} mm (sampled)",
                   lambda X, m: r.margin - m.release.kept(m.release.clearance))]
    return table


def _excess_column(check: RequirementCheck, bound: float | None) -> Callable:
    """The G column of a requirement: its excess over ``bound`` (None: its own limit)."""
    return lambda X, m: check.excess(m.planter, bound)


def objective_columns(names: Sequence[str], case: PlanterCase, m: SynthesisMetrics) -> np.ndarray:
    """F columns (N, n_obj) of the objectives ``names``, minimised."""
    p = m.planter
    cols = []
    for name in names:
        if name == "deviation":
            cols.append(p.deviation_sum)
        elif name == "convexity":
            cols.append(-p.convexity)
        elif name == "swing":
            objective = [k for k, r in enumerate(case.swing_limits) if r.role == "objective"]
            cols.append(p.swings[:, objective].sum(axis=1) if objective else p.swing)
        elif name == "attitude":
            objective = [k for k, r in enumerate(case.attitudes) if r.role == "objective"]
            cols.append(p.attitude_errors[:, objective].sum(axis=1))
        elif name == "depth":
            objective = [k for k, r in enumerate(case.depths) if r.role == "objective"]
            assert p.depth_errors is not None   # (evaluate_planter fills it: (N, 0) if none)
            cols.append(p.depth_errors[:, objective].sum(axis=1))
        elif name == "hole_width":
            assert p.hole_width is not None     # (SynthesisProblem.metrics: with_hole for it)
            cols.append(p.hole_width)
        else:                                   # rho_min
            # (SynthesisProblem.metrics: with_radius for this objective)
            assert p.rho_min_sun is not None and p.rho_min_idler is not None
            cols.append(-np.minimum(p.rho_min_sun, p.rho_min_idler))
    return np.stack(cols, axis=1)


def constraint_columns(table: list[tuple[str, Callable]], X: np.ndarray, m: SynthesisMetrics
                       ) -> np.ndarray:
    """G columns (N, n_constr) of a :func:`constraint_table`; a design is feasible where all
    are <= 0."""
    cols = [fn(X, m) for _, fn in table]
    G = np.stack(cols, axis=1)
    G = np.where(np.isfinite(G), G, VALIDITY_PENALTY)
    # pymoo sums violations; a design that is no valid mechanism at all (knots
    # crossing, ratio <= 0) must never win over one that merely misses a target.
    G[:, :VALIDITY_COLUMNS] = np.where(G[:, :VALIDITY_COLUMNS] > 0,
                                       VALIDITY_PENALTY + G[:, :VALIDITY_COLUMNS],
                                       G[:, :VALIDITY_COLUMNS])
    return G
