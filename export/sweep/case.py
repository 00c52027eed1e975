"""One case of a sweep, run on a Dask worker: the synthesis (a case with ``[planter]``),
the build (``[run] build = true``), and the row sweep.csv gets from it.

Each case folder is written through :func:`export.formats.folders.atomic_output_dir`
(built beside its target, renamed into place), so a worker killed mid-case leaves no
half case behind.
"""
from __future__ import annotations

import json
import shutil
import time
from pathlib import Path
from typing import Any

from export.build import build
from export.formats.folders import atomic_output_dir
from export.formats.json import write_json
from export.sweep.spec import Case, RunOptions
from linkage.synthesis_config import OBJECTIVE_COLUMNS

#: Objective columns of sweep.csv (the chosen design's; empty where a case has none).
OBJECTIVES = ("deviation_sum", "convexity", "swing_deg")
#: Statuses that finish a case for good (a resumed sweep does not run them again).
FINISHED = ("ok", "infeasible", "not clean")
RESULT_FILE = "case.json"
#: A build case's key figures in sweep.csv (what a crop catalogue needs), and for a not
#: clean case the ids of its failed checks.
FIGURES = ("depth_mm", "hole_width_mm", "plants_per_min", "power_W", "min_safety", "failed")


def run_case(case: Case, run: RunOptions, cases_dir: str) -> dict:
    """Run one case into ``cases_dir/<name>``; return its result row (raises only when
    the case folder cannot be written)."""
    t = time.perf_counter()
    with atomic_output_dir(Path(cases_dir) / case.name, force=True) as tmp:
        row = _case_row(case, run, tmp)
        row.update({"case": case.index, "folder": f"cases/{case.name}", "seed": case.seed,
                    "input_hash": case.input_hash, "values": case.values})
        write_json(tmp / RESULT_FILE, row)
    return {**row, "seconds": time.perf_counter() - t}


def _case_row(case: Case, run: RunOptions, tmp: Path) -> dict:
    """The case's synthesis and build into ``tmp``; its row (a failure is recorded)."""
    row: dict[str, Any] = {"status": "ok", "error": ""}    # sweep.csv's columns: str, float, ...
    try:
        config = case.config
        if "planter" in config:
            # here, not at the top: a sweep file's error is reported before the GA's engines
            # (pymoo, scipy) load
            from export.pipeline.synth import (chosen_config, design_table, synthesise,
                                               write_synthesis)
            cfg, result = synthesise(config)
            write_synthesis(tmp, config, cfg, result)
            objectives = dict(zip((OBJECTIVE_COLUMNS[o] for o in result.objective_names),
                                  (round(float(v), 6) for v in result.F[result.chosen])))
            row.update({k: objectives.get(k, "") for k in OBJECTIVES})
            row.update({"feasible": result.feasible, "pareto_size": int(len(result.X)),
                        **design_table(result)})
            if not result.feasible:
                row["status"] = "infeasible"
            if run.build:
                config = chosen_config(config, result)
        if run.build:
            b = build(config, tmp / "build", poses=run.poses, animation=run.animation, jobs=1)
            row["build"] = "clean" if b.clean else "not clean"
            row.update(key_figures(b.summary))
            if not b.clean and row["status"] == "ok":
                row["status"] = "not clean"
    except Exception as exc:          # a failing case is recorded; the sweep goes on
        row = {"status": "failed", "error": f"{type(exc).__name__}: {exc}".splitlines()[0]}
    return row


def key_figures(summary: dict) -> dict:
    """A build's figures for sweep.csv (:data:`FIGURES`; "" where the build has none):
    planting depth and hole width, plants/min per row, mean input power, the lowest gear
    safety factor, and the failed verdicts' ids ("; "-separated: an id stays the same
    whatever the figures, so a catalogue can count cases by what failed)."""
    planter, machine, loads = (summary.get(k) or {} for k in ("planter", "machine", "loads"))
    safeties = [min(g[k] for k in ("safety_bending", "safety_contact") if g.get(k) is not None)
                for g in summary.get("strength") or () if any(g.get(k) is not None for k in
                                                             ("safety_bending", "safety_contact"))]
    return {"depth_mm": planter.get("depth", ""), "hole_width_mm": planter.get("hole_width", ""),
            "plants_per_min": machine.get("plants_per_min_per_row", ""),
            "power_W": loads.get("power_W", ""), "min_safety": min(safeties) if safeties else "",
            "failed": "; ".join(f["id"] for f in summary.get("failed", ()))}


def failed_row(case: Case, exc: BaseException) -> dict:
    """The row of a case whose task itself died (its worker killed too often)."""
    return {"status": "failed", "case": case.index, "values": case.values,
            "folder": f"cases/{case.name}", "seed": case.seed, "input_hash": case.input_hash,
            "error": f"{type(exc).__name__}: {exc}".splitlines()[0]}


def finished_result(cases_dir: Path, case: Case) -> dict | None:
    """The stored result of a case with the same input hash, if it finished."""
    try:
        row = json.loads((cases_dir / case.name / RESULT_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if row.get("input_hash") != case.input_hash or row.get("status") not in FINISHED:
        return None
    return row


def remove_leftovers(cases_dir: Path) -> None:
    """Delete what killed case writers left in ``cases_dir``: their temporary folders, a
    replaced case not yet removed, their locks (called under the sweep's lock)."""
    for pattern in (".case-*.partial-*", ".case-*.old-*", ".case-*.lock"):
        for p in cases_dir.glob(pattern):
            if p.is_dir():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
