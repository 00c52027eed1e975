"""The ``[planter.synthesis]`` table -> :class:`SynthesisConfig`: the search, its
objectives and validity limits (the GA itself: :mod:`linkage.synthesis`).

The :mod:`linkage.planter_config` convention: one function reads the table of a
whole parsed config file; errors name the dotted key.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.planter_case import PlanterCase

OBJECTIVES = ("deviation", "convexity", "swing", "attitude", "hole_width", "rho_min", "depth")
ALGORITHMS = ("nsga2", "nsga3", "unsga3", "spea2", "smsemoa")

#: Human names for objective columns (as in pareto.csv) and how to read them back.
OBJECTIVE_COLUMNS = {"deviation": "deviation_sum", "convexity": "convexity",
                     "swing": "swing_deg", "attitude": "attitude_error_deg",
                     "hole_width": "hole_width", "rho_min": "rho_min",
                     "depth": "depth_error"}
#: Objectives that are maximised (pymoo minimises their negative).
MAXIMISED = ("convexity", "rho_min")


#: ``[planter.synthesis.bounds]``: the design vector's bounds (mm, deg;
#: :mod:`linkage.synthesis_vector`).
@dataclass(frozen=True)
class Bounds:
    L1: tuple[float, float] = (100.0, 130.0)
    L2: tuple[float, float] = (180.0, 240.0)
    psi_a: tuple[float, float] = (-180.0, 180.0)
    psi_b: tuple[float, float] = (-180.0, 180.0)
    knots: tuple[float, float] = (0.0, 360.0)


@dataclass(frozen=True)
class SynthesisConfig:
    """``[planter.synthesis]``: the search, its objectives and validity limits."""
    algorithm: str = "nsga2"
    pop: int = 400
    gens: int = 150
    stall: int = 40
    seed: int = 1
    objectives: tuple[str, ...] | None = None      # None: derived from the requirements
    weights: tuple[float, ...] | None = None       # None: the knee point
    min_convexity: float = 0.05
    min_ratio: float = 0.05
    min_knot_gap: float = 5.0
    max_deviation: float = 10.0                    # mm per target; beyond it the target is missed
    min_housing_clearance: float = 50.0            # mm of the carrier circle above the soil
    target_tolerance: float = 2.5                  # mm per target, for choosing the design
    min_branch_clearance: float = 25.0             # mm from a beak to the other arm's centreline
    bounds: Bounds = field(default_factory=Bounds)


def _interval(t: Table, name: str, default, lo=None, hi=None, unit="", lo_open=False
              ) -> tuple[float, float]:
    v = t.numbers(name, list(default), length=2, lo=lo, hi=hi, unit=unit, lo_open=lo_open)
    if not v[0] < v[1]:
        raise ConfigError(t.key(name), list(v), "[low, high] with low < high")
    return v


def synthesis_config_from_table(t: Table) -> SynthesisConfig:
    """Read ``[planter.synthesis]`` (``t`` is that table; it may be empty)."""
    b = t.table("bounds")
    bounds = Bounds(L1=_interval(b, "L1", Bounds.L1, lo=0, lo_open=True, unit="mm"),
                    L2=_interval(b, "L2", Bounds.L2, lo=0, lo_open=True, unit="mm"),
                    psi_a=_interval(b, "psi_a", Bounds.psi_a, -360, 360, "deg"),
                    psi_b=_interval(b, "psi_b", Bounds.psi_b, -360, 360, "deg"),
                    knots=_interval(b, "knots", Bounds.knots, 0, 360, "deg"))
    b.done()
    objectives = t.raw("objectives", None)
    if objectives is not None:
        if (not isinstance(objectives, list) or not objectives or
                any(o not in OBJECTIVES for o in objectives) or len(set(objectives)) != len(objectives)):
            raise ConfigError(t.key("objectives"), objectives,
                              "a list of distinct names from " + ", ".join(OBJECTIVES))
        objectives = tuple(objectives)
    weights = t.numbers("weights", None, lo=0)
    if weights is not None and not any(w > 0 for w in weights):
        raise ConfigError(t.key("weights"), list(weights), "weights >= 0, at least one > 0")
    cfg = SynthesisConfig(
        algorithm=t.string("algorithm", "nsga2", choices=ALGORITHMS),
        pop=t.number("pop", 400, lo=8, hi=100000, integer=True),
        gens=t.number("gens", 150, lo=1, hi=100000, integer=True),
        stall=t.number("stall", 40, lo=1, hi=100000, integer=True),
        seed=t.number("seed", 1, lo=0, hi=2**32 - 1, integer=True),
        objectives=objectives, weights=weights,
        min_convexity=t.number("min_convexity", 0.05, lo=-10, hi=1),
        min_ratio=t.number("min_ratio", 0.05, lo=0, lo_open=True, hi=1),
        min_knot_gap=t.number("min_knot_gap", 5.0, lo=0, lo_open=True, hi=60, unit="deg"),
        max_deviation=t.number("max_deviation", 10.0, lo=0, lo_open=True, unit="mm"),
        min_housing_clearance=t.number("min_housing_clearance", 50.0, unit="mm"),
        target_tolerance=t.number("target_tolerance", 2.5, lo=0, unit="mm"),
        min_branch_clearance=t.number("min_branch_clearance", 25.0, lo=0, unit="mm"),
        bounds=bounds)
    t.done()
    return cfg


def synthesis_config(config: dict, overrides: dict | None = None) -> SynthesisConfig:
    """SynthesisConfig from ``[planter.synthesis]``; non-None ``overrides`` win (CLI flags)."""
    data = dict(Table(config.get("planter", {}).get("synthesis", {}), "planter.synthesis").data)
    data.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return synthesis_config_from_table(Table(data, "planter.synthesis"))


def default_objectives(case: PlanterCase) -> tuple[str, ...]:
    """The seed's f1, f2, f3 where the requirements ask for them, plus any others declared."""
    names = []
    if any(r.role == "objective" for r in case.positions + case.coincidences):
        names.append("deviation")
    names.append("convexity")
    if any(r.role == "objective" for r in case.swing_limits):
        names.append("swing")
    if any(r.role == "objective" for r in case.attitudes):
        names.append("attitude")
    if any(r.role == "objective" for r in case.depths):
        names.append("depth")
    return tuple(names)


def check_objectives_have_requirements(names: Iterable[str], case: PlanterCase) -> None:
    """An objective that no requirement feeds would be a constant: refuse it."""
    needs = {"deviation": (case.positions + case.coincidences, "a position or coincide"),
             "swing": (case.swing_limits, "a swing"), "attitude": (case.attitudes, "an attitude"),
             "depth": (case.depths, "a depth")}
    for name in names:
        if name in needs and not any(r.role == "objective" for r in needs[name][0]):
            raise ConfigError("planter.synthesis.objectives", list(names),
                              f'"{name}" needs {needs[name][1]} requirement with role = "objective"')
