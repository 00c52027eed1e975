"""``geargen sweep SWEEP.toml -o DIR [--workers N | --scheduler ADDRESS] [--json]``.

Runs every case of a sweep file (a base config and the keys to vary) on Dask; see
:mod:`export.sweep` for the file and the outputs.  Exit 0: every case ok; 1: some
case failed, found no feasible design or built not clean (they are named); 2: bad
input; 3: Dask is not installed (the message says how to install it).
"""
from __future__ import annotations

import sys

from .options import add_common, print_json
from export.errors import EXIT_ENVIRONMENT

EXIT_NO_DASK = EXIT_ENVIRONMENT


def add_parser(sub):
    p = sub.add_parser("sweep", help="run many cases of one config on Dask (grid or list)")
    p.add_argument("sweep_file", metavar="SWEEP", help="sweep TOML: base, seed, [grid] or [[cases]], [run]")
    add_common(p, output="output folder (an earlier sweep's folder is resumed)", metavar="DIR")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="existing Dask scheduler, tcp://HOST:PORT")
    add_common(p, json="print a JSON summary", quiet="no progress lines",
               force="run into a folder holding another sweep or other files")
    return p


def run(args) -> int:
    # the engines load here, not when the parser is built: a usage error or --help
    # does not wait for them
    from export.sweep import (check_scheduler, check_workers, dask_missing, load_sweep,
                              main_stream, sweep, sweep_summary)
    check_workers(args.workers)
    check_scheduler(args.scheduler)
    spec = load_sweep(args.sweep_file)     # every case validated before Dask loads (0.5 s)
    if dask_missing():
        print(f"geargen: error: {dask_missing()}", file=sys.stderr)
        return EXIT_NO_DASK
    result = sweep(spec, args.output, workers=args.workers, scheduler=args.scheduler,
                   progress=None if (args.quiet or args.json) else main_stream, force=args.force)
    s = sweep_summary(result)
    if args.json:
        print_json(s)
    else:
        print(f"{s['cases']} cases ({', '.join(f'{v} {k}' for k, v in sorted(s['statuses'].items()))}; "
              f"{len(result.ran)} run now, {len(result.reused)} reused); "
              f"wrote {result.out}/sweep.csv, sweep.png, timing.csv, cases/")
    for f in s["not_ok"]:
        print(f"geargen sweep: {f['folder']}: {f['status']}" + (f" ({f['error']})" if f["error"] else ""),
              file=sys.stderr)
    return result.exit_code
