"""Sanity bounds on the planter's objectives, applied by ``build`` and ``analyze``.

The synthesis minimises its objectives (deviation from the soil targets, in-soil
swing, hole width) and ``[planter.synthesis] max_deviation`` bounds them only
there; an analysed or built design with no bound could be "clean" while its beak
enters the soil 117 mm from its target and cuts a 184 mm hole (the seed design at
``S0 = 600``).  ``[planter.bounds]`` says how far an objective may go before the
machine cannot work (MISSED with its figure and limit):

- ``deviation`` (mm, default half the beak width): an objective position or coincide
  target missed by more than this puts the beak outside the hole it opens (the beak's
  half width is the hole's own scale).  The seed design: 16.07 mm of 22.5.
- ``hole_width`` (x beak width, default 2.0): the hole the beak cuts, along the
  travel (SPEC §1 "Beak and hole"), against the beak's width at its length.  Seed
  000's theoretical 62.28 mm for a 45 mm beak is 1.38; the seed design's 75.72 mm 1.68;
  a hole twice the beak's width no longer holds the pot upright.
- ``swing`` (deg, default 60): the arm's swing while in the soil (the in-soil
  segment); the seed design swings 45.4 deg.  Beyond 60 deg the beak ploughs rather
  than pierces.  These are engineering judgements, not cited coefficients: documented
  inputs with their ranges, to be set from field trials.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from geargen.config import Table
from geargen.verdict import Verdict

if TYPE_CHECKING:
    from linkage.planter_case import PlanterCase
    from linkage.planter_evaluation import PlanterMetrics


@dataclass(frozen=True)
class PlanterBounds:
    """``[planter.bounds]``; ``deviation`` None: half the beak width."""
    deviation: float | None = None         # mm
    hole_width: float = 2.0                # x beak width
    swing: float = 60.0                    # deg


def planter_bounds_from_table(t: Table) -> PlanterBounds:
    b = PlanterBounds(
        deviation=t.number("deviation", None, lo=0, lo_open=True, hi=1000, unit="mm"),
        hole_width=t.number("hole_width", 2.0, lo=0, lo_open=True, hi=100, unit="x beak width"),
        swing=t.number("swing", 60.0, lo=0, lo_open=True, hi=360, unit="deg"))
    t.done()
    return b


@dataclass(frozen=True)
class BoundRow:
    """One bound on one objective: its check name, figure, limit and the failure text."""
    check: str
    value: float
    limit: float
    ok: bool
    why: str                    # what failed, with figure and limit ("" when ok)
    id: str = ""                # stable: "planter.bound.target_4", ".hole_width", ...
    unit: str = "mm"

    def verdict(self) -> Verdict:
        return Verdict(self.id, self.ok, f"planter bound: {self.check}", self.value, self.limit,
                       self.unit, why=self.why or None)

    def as_dict(self) -> dict:
        return {"check": self.check, "value": float(self.value), "limit": float(self.limit),
                "ok": self.ok, **({"why": self.why} if not self.ok else {})}


def bound_rows(case: PlanterCase, bounds: PlanterBounds, metrics: PlanterMetrics, k: int = 0
               ) -> list[BoundRow]:
    """Every objective of ``case`` against its bound, for design ``k`` of ``metrics``
    (:class:`linkage.planter_evaluation.PlanterMetrics`); constraints have their own limits."""
    import numpy as np        # here: the [planter.bounds] reader above needs none
    rows = []
    width = case.beak.width
    dev = bounds.deviation if bounds.deviation is not None else width / 2.0
    dev_src = f"{dev:g} mm" + (" (half the beak width)" if bounds.deviation is None else "")
    for j, r in enumerate(case.positions):
        if r.role != "objective":
            continue
        e = float(metrics.position_errors[k, j])
        ok = bool(np.isfinite(e) and e <= dev)
        rows.append(BoundRow(f"target {r.target} within {dev:g} mm of its {r.frame}-frame point",
                             e, dev, ok, "" if ok else
                             f"target {r.target} deviation {e:.1f} mm > bound {dev_src}",
                             f"planter.bound.target_{r.target}"))
    for j, pair in enumerate(case.coincidences):
        if pair.role != "objective":
            continue
        e = float(metrics.coincidence_errors[k, j])
        ok = bool(np.isfinite(e) and e <= dev)
        a, b = pair.targets
        rows.append(BoundRow(f"targets {a} and {b} within {dev:g} mm of each other", e, dev, ok,
                             "" if ok else f"targets {a} and {b} {e:.1f} mm apart > bound {dev_src}",
                             f"planter.bound.targets_{a}_{b}"))
    if metrics.hole_width is not None:
        h, limit = float(metrics.hole_width[k]), bounds.hole_width * width
        ok = bool(np.isfinite(h) and h <= limit)
        rows.append(BoundRow(f"hole width within {bounds.hole_width:g} x the beak width", h, limit,
                             ok, "" if ok else f"hole width {h:.1f} mm > bound {limit:g} mm "
                             f"({bounds.hole_width:g} x beak width {width:g} mm)",
                             "planter.bound.hole_width"))
    s = float(metrics.swing[k])                 # the in-soil swing, whether or not minimised
    ok = bool(np.isfinite(s) and s <= bounds.swing)
    rows.append(BoundRow(f"in-soil swing within {bounds.swing:g} deg", s, bounds.swing, ok,
                             "" if ok else f"in-soil swing {s:.1f} deg > bound {bounds.swing:g} deg",
                             "planter.bound.swing", "deg"))
    return _unique_ids(rows)


def _unique_ids(rows: list[BoundRow]) -> list[BoundRow]:
    """Two objectives on one target (in two frames, say) would share an id: the second
    gets ``_2``, the third ``_3``, in the config's order (a verdict id names one check)."""
    seen: dict[str, int] = {}
    out = []
    for r in rows:
        seen[r.id] = seen.get(r.id, 0) + 1
        out.append(r if seen[r.id] == 1 else replace(r, id=f"{r.id}_{seen[r.id]}"))
    return out
