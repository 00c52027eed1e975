"""``geargen sweep``: many cases of one base config, run on a Dask cluster.

    from export.sweep import sweep
    result = sweep("crops.toml", "out", workers=2)     # or scheduler="tcp://host:8786"
    result.rows, result.ran, result.reused, result.failed

The sweep file (TOML)::

    base = "planter.toml"          # a config, relative to the sweep file
    seed = 1                       # each case's synthesis seed derives from it and the case
    [grid]                         # every combination of these values (in this order) ...
    "planter.S0" = [180.0, 200.0]
    "planter.beak.width" = [40.0, 45.0]
    # ... or a list of cases instead:  [[cases]]  "planter.S0" = 180.0 ...
    [run]
    build = false                  # true: the whole build per case, into CASE/build
    poses = 90                     # the build's interference-check poses (build only)
    animation = false              # the build's GIFs (build only)

Each case is the base with the case's keys set (dotted paths into the config, any key
the config accepts).  Its seed is derived from the sweep seed and the case's values, and
its *input hash* from its whole config and the run options: a case whose hash matches a
finished case in ``OUT/cases`` is not run again (resume), so the results do not depend on
the order cases run in nor on the number of workers.  ``OUT/sweep.csv`` has one row per
case; wall times go to ``OUT/timing.csv`` only, so every other file is the same bytes on
1 or N workers.  A failing case is recorded (status ``failed``, its error) and the sweep
goes on.
"""
from __future__ import annotations

import copy
import csv
import hashlib
import io
import itertools
import json
import logging
import math
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from export.build import build
from export.errors import EnvironmentProblem
from export.formats.folders import OutputLock, check_output_dir
from export.formats.json import write_json
from geargen.config import ConfigError, load_toml
from linkage.synthesis_config import OBJECTIVE_COLUMNS

#: Objective columns of sweep.csv (the chosen design's; empty where a case has none).
OBJECTIVES = ("deviation_sum", "convexity", "swing_deg")
#: Statuses that finish a case for good (a resumed sweep does not run them again).
FINISHED = ("ok", "infeasible", "not clean")
INSTALL_HINT = ('geargen sweep needs Dask: pip install "dask[distributed]" '
                '(or pip install -e ".[sweep]")')
RESULT_FILE = "case.json"
#: Bumped when what a case writes changes, so old results are not reused.
FORMAT = 2
#: A build case's key figures in sweep.csv (what a crop catalogue needs), and for a not
#: clean case the ids of its failed checks.
FIGURES = ("depth_mm", "hole_width_mm", "plants_per_min", "power_W", "min_safety", "failed")


@dataclass(frozen=True)
class RunOptions:
    build: bool = False
    poses: int | None = None
    animation: bool = True

    def as_dict(self) -> dict:
        return {"build": self.build, "poses": self.poses, "animation": self.animation}


@dataclass(frozen=True)
class Case:
    """One case: its index, the values it sets, its full config, seed and input hash."""
    index: int
    values: dict
    config: dict
    seed: int
    input_hash: str

    @property
    def name(self) -> str:
        return f"case-{self.input_hash[:12]}"


@dataclass(frozen=True)
class SweepSpec:
    source: Path
    base: Path
    seed: int
    keys: tuple[str, ...]
    cases: tuple[Case, ...]
    run: RunOptions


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


# ------------------------------------------------------------------------ the sweep file
def _canonical(obj) -> str:
    # the input hash's key: compact on purpose (a hash input, not a file), so not formats/json.py
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def set_key(config: dict, dotted: str, value) -> None:
    """Set ``a.b.c`` in a nested dict, creating tables on the way."""
    parts = dotted.split(".")
    node = config
    for k, part in enumerate(parts[:-1]):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ConfigError(f"sweep key {dotted}", value,
                              f"a key inside a table ({'.'.join(parts[:k + 1])} is a value)")
        node = child
    node[parts[-1]] = value


def _check_key(key) -> str:
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        raise ConfigError("sweep key", key, 'a dotted config key such as "planter.S0"')
    return key


def case_seed(sweep_seed: int, values: dict) -> int:
    """The synthesis seed of a case: from the sweep seed and the case's values only."""
    digest = hashlib.sha256(f"{sweep_seed}:{_canonical(values)}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def _case_values(data: dict) -> tuple[tuple[str, ...], list[dict]]:
    """(varied keys, one dict of values per case) from ``[grid]`` or ``[[cases]]``."""
    grid, listed = data.get("grid"), data.get("cases")
    if (grid is None) == (listed is None):
        raise ConfigError("sweep", sorted(data), "exactly one of [grid] or [[cases]]")
    if grid is not None:
        if not isinstance(grid, dict) or not grid:
            raise ConfigError("sweep.grid", grid, "a table of key = [values]")
        for k, v in grid.items():
            _check_key(k)
            if not isinstance(v, list) or not v:
                raise ConfigError(f"sweep.grid.{k}", v, "a non-empty list of values")
        keys = tuple(grid)
        return keys, [dict(zip(keys, combo)) for combo in itertools.product(*grid.values())]
    if not isinstance(listed, list) or not listed or not all(isinstance(c, dict) and c
                                                             for c in listed):
        raise ConfigError("sweep.cases", listed, "a list of [[cases]] tables, each non-empty")
    keys = tuple(dict.fromkeys(k for c in listed for k in c))
    for k in keys:
        _check_key(k)
    return keys, [dict(c) for c in listed]


def _run_options(data: dict) -> RunOptions:
    """``[run]``: build, poses, animation."""
    run_t = data.get("run", {})
    if not isinstance(run_t, dict):
        raise ConfigError("sweep.run", run_t, "a table")
    for k in run_t:
        if k not in ("build", "poses", "animation"):
            raise ConfigError(f"sweep.run.{k}", run_t[k], "one of build, poses, animation")
    for k in ("build", "animation"):
        if k in run_t and not isinstance(run_t[k], bool):
            raise ConfigError(f"sweep.run.{k}", run_t[k], "true or false")
    poses = run_t.get("poses")
    if poses is not None and (isinstance(poses, bool) or not isinstance(poses, int)
                              or not 36 <= poses <= 100000):
        raise ConfigError("sweep.run.poses", poses, "an integer in [36, 100000]")
    return RunOptions(build=run_t.get("build", False), poses=poses,
                      animation=run_t.get("animation", True))


def _cases(base_config: dict, values: list[dict], seed: int, run: RunOptions) -> tuple[Case, ...]:
    """Each case's config (the base with its keys set), seed and input hash; repeats refused."""
    seen, cases = {}, []
    for index, v in enumerate(values, 1):
        config = copy.deepcopy(base_config)
        for k, value in v.items():
            set_key(config, k, value)
        seed_ = case_seed(seed, v)
        if "planter" in config and "planter.synthesis.seed" not in v:   # a varied seed is kept
            set_key(config, "planter.synthesis.seed", seed_)
        elif "planter.synthesis.seed" in v:
            seed_ = v["planter.synthesis.seed"]
        _check_case_config(config, index, v)
        h = hashlib.sha256(_canonical({"format": FORMAT, "config": config,
                                       "run": run.as_dict()}).encode()).hexdigest()
        if h in seen:
            raise ConfigError("sweep", v, f"distinct cases (case {index} repeats case {seen[h]})")
        seen[h] = index
        cases.append(Case(index=index, values=v, config=config, seed=seed_, input_hash=h))
    return tuple(cases)


def _check_case_config(config: dict, index: int, values: dict) -> None:
    """Each case's whole config validated before anything runs: a grid key typo
    (``planter.S00``) or a value out of range is exit 2 up front, naming the key, not a
    failure of every case."""
    from export.config import build_config, check_synthesis_reach
    try:
        check_synthesis_reach(build_config(config, need="none"))   # a planter case synthesises
    except ConfigError as exc:
        first = exc.errors[0]
        raise ConfigError(first.key, first.value, f"{first.allowed} (in sweep case {index}: "
                          + ", ".join(f"{k} = {v!r}" for k, v in values.items()) + ")") from None


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file (ConfigError naming the key on bad input)."""
    path = Path(path)
    data = load_toml(path)
    allowed = {"base", "seed", "grid", "cases", "run"}
    for k in data:
        if k not in allowed:
            raise ConfigError(f"sweep.{k}", data[k], "one of " + ", ".join(sorted(allowed)))
    base = data.get("base")
    if not isinstance(base, str) or not base:
        raise ConfigError("sweep.base", base, "a config file path, relative to the sweep file")
    base_path = (path.parent / base).resolve()
    if not base_path.is_file():
        raise ConfigError("sweep.base", base, f"an existing file (looked for {base_path})")
    seed = data.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ConfigError("sweep.seed", seed, "an integer in [0, 2^32)")
    keys, values = _case_values(data)
    run = _run_options(data)
    base_config = load_toml(base_path)
    if "planter" not in base_config and not run.build:
        raise ConfigError("sweep.run.build", run.build,
                          "true for a base without [planter] (there is nothing to synthesise)")
    return SweepSpec(source=path, base=base_path, seed=seed, keys=keys,
                     cases=_cases(base_config, values, seed, run), run=run)


# ------------------------------------------------------------------------ one case (worker)
def run_case(case: Case, run: RunOptions, cases_dir: str) -> dict:
    """Run one case into ``cases_dir/<name>``; return its result row (never raises).

    Runs on a Dask worker.  The case folder is written beside its target and
    renamed into place, so a worker killed mid-case leaves no half case behind.
    """
    target = Path(cases_dir) / case.name
    tmp = Path(tempfile.mkdtemp(prefix=f".{case.name}.partial-", dir=cases_dir))
    t = time.perf_counter()
    row = {"status": "ok", "error": ""}
    try:
        config = case.config
        if "planter" in config:
            # here, not at the top: a sweep file's error is reported before the GA's engines
            # (pymoo, scipy) load
            from export.pipeline.synth import (chosen_config, design_table, synthesise,
                                               write_synthesis)
            cfg, result = synthesise(config)
            write_synthesis(tmp, config, cfg, result)
            objectives = dict(zip((_column(o) for o in result.objective_names),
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
    row.update({"case": case.index, "folder": f"cases/{case.name}", "seed": case.seed,
                "input_hash": case.input_hash, "values": case.values})
    write_json(tmp / RESULT_FILE, row)
    os.chmod(tmp, 0o777 & ~_umask())
    if target.exists():
        shutil.rmtree(target)
    tmp.rename(target)
    return {**row, "seconds": time.perf_counter() - t}


def key_figures(summary: dict) -> dict:
    """A build's figures for sweep.csv (:data:`FIGURES`; "" where the build has none):
    planting depth and hole width, plants/min per row, mean input power, the lowest gear
    safety factor, and the failed checks (their names, "; "-separated)."""
    planter, machine, loads = (summary.get(k) or {} for k in ("planter", "machine", "loads"))
    safeties = [min(g[k] for k in ("safety_bending", "safety_contact") if g.get(k) is not None)
                for g in summary.get("strength") or () if any(g.get(k) is not None for k in
                                                             ("safety_bending", "safety_contact"))]
    return {"depth_mm": planter.get("depth", ""), "hole_width_mm": planter.get("hole_width", ""),
            "plants_per_min": machine.get("plants_per_min_per_row", ""),
            "power_W": loads.get("power_W", ""), "min_safety": min(safeties) if safeties else "",
            "failed": "; ".join(f["check"] for f in summary.get("failed", ()))}


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _column(objective: str) -> str:
    return OBJECTIVE_COLUMNS[objective]


def finished_result(cases_dir: Path, case: Case) -> dict | None:
    """The stored result of a case with the same input hash, if it finished."""
    try:
        row = json.loads((cases_dir / case.name / RESULT_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if row.get("input_hash") != case.input_hash or row.get("status") not in FINISHED:
        return None
    return row


# ------------------------------------------------------------------------ outputs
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


def _format_eta(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    return f"{seconds // 60} min {seconds % 60:02d} s" if seconds >= 60 else f"{seconds} s"


#: Seconds a --scheduler address has to answer before the sweep gives up (exit 3): a
#: scheduler answers a connection in milliseconds; with start-up the command ends in 10 s.
SCHEDULER_TIMEOUT = 5
#: Address schemes Dask's comm layer speaks.
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")


def check_scheduler(address: str | None) -> None:
    """``--scheduler``: a Dask address ``SCHEME://HOST:PORT`` (exit 2 otherwise)."""
    if address is None:
        return
    from urllib.parse import urlsplit
    allowed = "a Dask scheduler address such as tcp://HOST:8786"
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError:
        raise ConfigError("--scheduler", address, allowed) from None
    if parts.scheme not in SCHEDULER_SCHEMES or not parts.hostname or (
            parts.scheme != "inproc" and port is None):
        raise ConfigError("--scheduler", address, allowed)


def _client(workers: int | None, scheduler: str | None):
    """A Dask client: on ``scheduler``, or on a LocalCluster of worker processes."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise ModuleNotFoundError(INSTALL_HINT) from exc
    for name in ("distributed", "distributed.nanny", "distributed.scheduler", "distributed.worker"):
        logging.getLogger(name).setLevel(logging.ERROR)
    if scheduler:
        _reachable(scheduler)
        try:
            return Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT}s"), None
        except Exception as exc:    # refused, timed out, or something else answered: a web
            # server's reply read as a Dask frame length is a MemoryError of exabytes
            raise EnvironmentProblem(scheduler, f"no Dask scheduler answers there within "
                                     f"{SCHEDULER_TIMEOUT} s ({type(exc).__name__})") from None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _reachable(scheduler: str) -> None:
    """A TCP address takes a connection, else exit 3 at once: Dask retries a refused
    connection until its timeout (a scheduler may be starting), 10 s with start-up."""
    import socket
    from urllib.parse import urlsplit
    parts = urlsplit(scheduler)
    if parts.scheme not in ("tcp", "tls", "ws", "wss"):
        return
    try:
        socket.create_connection((parts.hostname, parts.port), timeout=SCHEDULER_TIMEOUT).close()
    except OSError as exc:
        raise EnvironmentProblem(scheduler, f"no Dask scheduler answers there within "
                                 f"{SCHEDULER_TIMEOUT} s ({exc.strerror or type(exc).__name__})"
                                 ) from None


def _worker_path():
    """Make spawned worker processes import this very geargen (not another install)."""
    root = str(Path(__file__).resolve().parent.parent)
    old = os.environ.get("PYTHONPATH")
    parts = [p for p in (old or "").split(os.pathsep) if p]
    if root not in parts:
        os.environ["PYTHONPATH"] = os.pathsep.join([root] + parts)
    return old


def _run_on_dask(todo, spec: SweepSpec, cases_dir: Path, rows: dict, seconds: dict, n_reused: int,
                 workers, scheduler, say) -> list[str]:
    """Run the cases ``todo`` on Dask, filling ``rows`` and ``seconds``; the names run."""
    total = len(spec.cases)
    ran = []
    old_path = _worker_path()
    client, cluster = _client(workers, scheduler)   # ModuleNotFoundError with the hint: no Dask
    try:
        from distributed import as_completed        # optional: the sweep alone needs Dask
        futures = {client.submit(run_case, c, spec.run, str(cases_dir.resolve()),
                                 key=f"geargen-case-{c.input_hash}", pure=False,
                                 retries=2): c for c in todo}
        start, done = time.perf_counter(), 0
        for fut in as_completed(futures):
            c = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:      # the task itself died (e.g. killed too often)
                row = {"status": "failed", "case": c.index, "values": c.values,
                       "folder": f"cases/{c.name}", "seed": c.seed,
                       "input_hash": c.input_hash,
                       "error": f"{type(exc).__name__}: {exc}".splitlines()[0],
                       "seconds": float("nan")}
            seconds[c.index] = row.pop("seconds")
            rows[c.index] = row
            ran.append(c.name)
            done += 1
            elapsed = time.perf_counter() - start
            eta = elapsed / done * (len(todo) - done)
            say(f"{done + n_reused}/{total} cases done (case {c.index}: {row['status']}"
                + (f", {row['error']}" if row.get("error") else "") +
                f"); ETA {_format_eta(eta)}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        if old_path is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old_path
        for p in cases_dir.glob(".case-*.partial-*"):   # no half-written case is left
            shutil.rmtree(p, ignore_errors=True)
    return ran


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
        check_output_dir(out, force=force, replaceable=lambda folder: _same_sweep(folder, spec))
        fresh = not out.exists() or not any(out.iterdir())
        try:
            return _sweep_locked(spec, out, workers, scheduler, progress or (lambda message: None))
        except KeyboardInterrupt as exc:      # Ctrl-C or SIGTERM: say what is kept
            kept = sum(1 for c in spec.cases if finished_result(out / "cases", c) is not None)
            exc.kept = (f"{kept} of {len(spec.cases)} finished cases are kept in {out}/cases "
                        f"(run the sweep again to resume); sweep.csv was not written")
            raise
        except (EnvironmentProblem, ModuleNotFoundError):
            # no scheduler, no Dask: a folder this sweep made and ran nothing into goes again
            if fresh and all(finished_result(out / "cases", c) is None for c in spec.cases):
                shutil.rmtree(out, ignore_errors=True)
            raise


def _same_sweep(folder: Path, spec: SweepSpec) -> bool | str:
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
    for p in cases_dir.glob(".case-*.partial-*"):     # a killed sweep's: this one holds the lock
        shutil.rmtree(p, ignore_errors=True)
    write_json(out / "sweep.json",
               {"generator": "geargen sweep", "sweep": spec.source.name, "base": spec.base.name,
                "seed": spec.seed, "keys": list(spec.keys), "run": spec.run.as_dict(),
                "cases": [{"case": c.index, "values": c.values, "folder": f"cases/{c.name}",
                           "input_hash": c.input_hash} for c in spec.cases]})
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
    ran = _run_on_dask(todo, spec, cases_dir, rows, seconds, len(reused), workers, scheduler,
                       say) if todo else []
    ordered = tuple(rows[c.index] for c in spec.cases)
    (out / "sweep.csv").write_text(sweep_csv(spec, ordered), encoding="utf-8")
    from export.plots.sweep import plot_sweep     # matplotlib loads only when drawing
    plot_sweep(out / "sweep.png", spec, ordered, OBJECTIVES)
    _write_timing(out / "timing.csv", spec, seconds)
    failed = tuple(c.name for c in spec.cases if rows[c.index]["status"] == "failed")
    return SweepResult(out=out, spec=spec, rows=ordered, ran=tuple(sorted(ran)),
                       reused=tuple(reused), failed=failed)


def _write_timing(path: Path, spec: SweepSpec, seconds: dict) -> None:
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


def check_workers(workers: int | None) -> None:
    """``--workers``: a local cluster of 1 to 1024 processes."""
    if workers is not None and not 1 <= workers <= 1024:
        raise ConfigError("--workers", workers, "an integer in [1, 1024]")


def dask_missing() -> str | None:
    """None when Dask's ``distributed`` imports, else how to install it."""
    try:
        import distributed  # noqa: F401  (optional: the sweep alone needs Dask)
    except ImportError:
        return INSTALL_HINT
    return None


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
