"""The sweep itself: the output folder's rules (checked, locked, another sweep's folder
only with --force), the cases already finished there reused, the rest run on Dask, then
the tables and the figure written."""
from __future__ import annotations

import json
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from export.errors import EnvironmentProblem
from export.formats.folders import OutputLock, check_output_dir
from export.sweep.case import OBJECTIVES, finished_result, remove_leftovers
from export.sweep.cluster import check_scheduler, run_on_dask
from export.sweep.spec import SweepSpec, load_sweep
from export.sweep.tables import write_sweep_csv, write_sweep_json, write_timing


@dataclass(frozen=True)
class SweepResult:
    out: Path
    spec: SweepSpec
    rows: tuple[dict, ...]           # one per case, in case order (sweep.csv)
    ran: tuple[str, ...]             # case names run now
    reused: tuple[str, ...]          # case names found finished in OUT
    failed: tuple[str, ...]          # case names whose status is "failed"

    @property
    def exit_code(self) -> int:
        return 0 if all(r["status"] == "ok" for r in self.rows) else 1


def sweep(sweep_file: str | Path | SweepSpec, out: str | Path, *, workers: int | None = None,
          scheduler: str | None = None, progress: Callable[[str], None] | None = None,
          force: bool = False) -> SweepResult:
    """Run every case of ``sweep_file`` into ``out`` (resuming finished cases).

    Parameters
    ----------
    sweep_file : path or SweepSpec
        The sweep file, or one already read by :func:`load_sweep`.
    workers : int, optional
        Worker processes of the LocalCluster (default: one per core).
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://HOST:PORT``); then ``workers``
        is ignored.
    progress : callable, optional
        Called with one line per finished case (done of total, ETA).
    force : bool
        Run into a folder that holds something else: another sweep's folder (its
        sweep.csv/sweep.json are replaced, cases with the same input hash reused) or a
        non-empty folder of anything.

    The sweep functions start worker processes that import the calling script again
    (multiprocessing's spawn): call ``sweep`` under ``if __name__ == "__main__":``.

    Raises
    ------
    ConfigError
        For a bad sweep file (nothing is run then).
    ModuleNotFoundError
        Without Dask (the message says how to install it).
    export.errors.EnvironmentProblem
        When ``out`` cannot be written or another sweep holds its lock (exit 3).
    """
    check_scheduler(scheduler)
    spec = sweep_file if isinstance(sweep_file, SweepSpec) else load_sweep(sweep_file)
    out = check_output_dir(out, force=True)     # -o ., a file, no permission (contents below)
    with OutputLock(out):           # a second sweep into the same folder exits 3 at once
        # whose folder it is, asked under the lock (another sweep may be writing it)
        check_output_dir(out, force=force, replaceable=lambda folder: same_sweep(folder, spec))
        fresh = not out.exists() or not any(out.iterdir())
        try:
            return _sweep_locked(spec, out, workers, scheduler, progress or (lambda message: None))
        except KeyboardInterrupt as exc:      # Ctrl-C or SIGTERM: say what is kept
            kept = sum(1 for c in spec.cases if finished_result(out / "cases", c) is not None)
            # (an attribute of this one exception, read by export.cli.edge with getattr)
            setattr(exc, "kept", f"{kept} of {len(spec.cases)} finished cases are kept in "
                    f"{out}/cases (run the sweep again to resume); sweep.csv was not written")
            raise
        except (EnvironmentProblem, ModuleNotFoundError):
            # no scheduler, no Dask: a folder this sweep made and ran nothing into goes again
            if fresh and all(finished_result(out / "cases", c) is None for c in spec.cases):
                shutil.rmtree(out, ignore_errors=True)
            raise


def same_sweep(folder: Path, spec: SweepSpec) -> bool | str:
    """True when ``folder`` is this sweep's own (resumed, or extended with more cases): its
    sweep.json names the same sweep file and base config; else why not (the --force rule)."""
    try:
        old = json.loads((folder / "sweep.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "it is not a sweep's folder (no readable sweep.json)"
    if not isinstance(old, dict):
        return "its sweep.json is not a sweep's"
    if (old.get("sweep"), old.get("base")) == (spec.source.name, spec.base.name):
        return True
    return (f"it holds another sweep ({old.get('sweep')} on {old.get('base')}, "
            f"{len(old.get('cases') or [])} cases), whose sweep.csv and sweep.json this one "
            f"would replace")


def _sweep_locked(spec: SweepSpec, out: Path, workers, scheduler, say) -> SweepResult:
    cases_dir = out / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    remove_leftovers(cases_dir)                  # a killed sweep's: this one holds the lock
    write_sweep_json(out / "sweep.json", spec)
    rows: dict[int, dict] = {}
    seconds: dict[int, float] = {}
    reused = []
    todo = []
    for c in spec.cases:
        row = finished_result(cases_dir, c)
        if row is None:
            todo.append(c)
        else:
            rows[c.index] = row
            reused.append(c.name)
    total = len(spec.cases)
    if reused:
        say(f"{len(reused)} of {total} cases already finished in {out}; running {len(todo)}")
    ran = run_on_dask(todo, spec, cases_dir, rows, seconds, len(reused), workers, scheduler,
                      say) if todo else []
    ordered = tuple(rows[c.index] for c in spec.cases)
    write_sweep_csv(out / "sweep.csv", spec, ordered)
    from export.plots.sweep import plot_sweep     # matplotlib loads only when drawing
    plot_sweep(out / "sweep.png", spec, ordered, OBJECTIVES)
    write_timing(out / "timing.csv", spec, seconds)
    failed = tuple(c.name for c in spec.cases if rows[c.index]["status"] == "failed")
    return SweepResult(out=out, spec=spec, rows=ordered, ran=tuple(sorted(ran)),
                       reused=tuple(reused), failed=failed)


def sweep_summary(result: SweepResult) -> dict:
    """What ``geargen sweep --json`` prints: counts per status and the cases not ok."""
    counts: dict[str, int] = {}
    for r in result.rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return {"out": str(result.out), "cases": len(result.rows), "statuses": counts,
            "ran": list(result.ran), "reused": list(result.reused), "failed": list(result.failed),
            "not_ok": [{"folder": r["folder"], "status": r["status"], "error": r.get("error", "")}
                       for r in result.rows if r["status"] != "ok"]}


def main_stream(message: str) -> None:
    print(f"geargen sweep: {message}", file=sys.stderr, flush=True)
