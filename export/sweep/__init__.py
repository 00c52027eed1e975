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

The package, one job a module (each imports only those above it):

* :mod:`export.sweep.spec` -- the sweep file: its cases, their configs, seeds and hashes;
* :mod:`export.sweep.case` -- one case on a worker (synthesis, build, its row);
* :mod:`export.sweep.tables` -- sweep.json, sweep.csv, timing.csv;
* :mod:`export.sweep.cluster` -- the Dask face (imported lazily: a sweep file's error comes
  before ``distributed`` loads);
* :mod:`export.sweep.run` -- the sweep: its folder's rules, resume, the run, the outputs.
"""
from export.sweep.spec import (FORMAT, Case, RunOptions, SweepSpec, case_seed, load_sweep,
                               set_key)
from export.sweep.case import (FIGURES, FINISHED, OBJECTIVES, RESULT_FILE, finished_result,
                               key_figures, run_case)
from export.sweep.tables import sweep_csv
from export.sweep.cluster import (INSTALL_HINT, SCHEDULER_SCHEMES, SCHEDULER_TIMEOUT,
                                  check_scheduler, check_workers, dask_missing)
from export.sweep.run import SweepResult, main_stream, sweep, sweep_summary

__all__ = ["FIGURES", "FINISHED", "FORMAT", "INSTALL_HINT", "OBJECTIVES", "RESULT_FILE",
           "SCHEDULER_SCHEMES", "SCHEDULER_TIMEOUT", "Case", "RunOptions", "SweepResult",
           "SweepSpec", "case_seed", "check_scheduler", "check_workers", "dask_missing",
           "finished_result", "key_figures", "load_sweep", "main_stream", "run_case",
           "set_key", "sweep", "sweep_csv", "sweep_summary"]
