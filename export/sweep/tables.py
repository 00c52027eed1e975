"""The sweep's tables: ``sweep.json`` (what the sweep is: its file, base, seed, keys and
cases), ``sweep.csv`` (one row per case) and ``timing.csv`` (the wall times, kept apart so
every other file is the same bytes on 1 or N workers)."""
from __future__ import annotations

import csv
import io
from pathlib import Path

from export.formats.json import write_json
from export.sweep.case import FIGURES, OBJECTIVES
from export.sweep.spec import SweepSpec


def write_sweep_json(path: Path, spec: SweepSpec) -> None:
    """sweep.json: the sweep file and base config it runs, and each case's folder and hash
    (how a later sweep knows the folder is its own, :func:`export.sweep.run.same_sweep`)."""
    write_json(path, {"generator": "geargen sweep", "sweep": spec.source.name,
                      "base": spec.base.name, "seed": spec.seed, "keys": list(spec.keys),
                      "run": spec.run.as_dict(),
                      "cases": [{"case": c.index, "values": c.values,
                                 "folder": f"cases/{c.name}", "input_hash": c.input_hash}
                                for c in spec.cases]})


def _cell(v) -> str:
    if v is None or v == "":
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return " ".join(_cell(x) for x in v)
    return str(v)


def sweep_csv(spec: SweepSpec, rows) -> str:
    """One row per case: varied values, status, the chosen design and its objectives."""
    head = (["case"] + list(spec.keys) + ["status"] + list(OBJECTIVES) +
            ["feasible", "pareto_size"] + (["build", *FIGURES] if spec.run.build else []) +
            ["L1", "L2", "psi_a", "psi_b", "phi", "chi", "seed", "folder", "input_hash", "error"])
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(head)
    for r in rows:
        w.writerow([_cell(r.get("values", {}).get(h)) if h in spec.keys else _cell(r.get(h))
                    for h in head])
    return buf.getvalue()


def write_sweep_csv(path: Path, spec: SweepSpec, rows) -> None:
    path.write_text(sweep_csv(spec, rows), encoding="utf-8")


def write_timing(path: Path, spec: SweepSpec, seconds: dict) -> None:
    """timing.csv: each case's wall time (this run's, else the earlier run's); not byte-compared."""
    old_times = _read_timing(path)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["case", "folder", "seconds", "ran_now"])
        for c in spec.cases:
            s = seconds.get(c.index, old_times.get(f"cases/{c.name}"))
            w.writerow([c.index, f"cases/{c.name}", "" if s is None else f"{s:.2f}",
                        "true" if c.index in seconds else "false"])


def _read_timing(path: Path) -> dict:
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            return {r["folder"]: float(r["seconds"]) for r in csv.DictReader(fh)
                    if r.get("seconds")}
    except (OSError, ValueError, KeyError):
        return {}
