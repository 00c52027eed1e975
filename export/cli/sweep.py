"""``geargen sweep SWEEP.toml -o DIR [--workers N | --scheduler ADDRESS] [--json]``.

Runs every case of a sweep file (a base config and the keys to vary) on Dask; see
:mod:`export.sweep` for the file and the outputs.  Exit 0: every case ok; 1: some
case failed, found no feasible design or built not clean (they are named); 2: bad
input; 3: Dask is not installed (the message says how to install it).
"""
from __future__ import annotations

import json
import sys

EXIT_NO_DASK = 3


def add_parser(sub):
    p = sub.add_parser("sweep", help="run many cases of one config on Dask (grid or list)")
    p.add_argument("sweep_file", metavar="SWEEP", help="sweep TOML: base, seed, [grid] or [[cases]], [run]")
    p.add_argument("-o", "--output", metavar="DIR", required=True,
                   help="output folder (an earlier sweep's folder is resumed)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="existing Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    return p


def run(args) -> int:
    from geargen.config import ConfigError
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise ConfigError("--workers", args.workers, "an integer in [1, 1024]")
    try:
        import distributed  # noqa: F401
    except ImportError:
        from export.sweep import INSTALL_HINT
        print(f"geargen: error: {INSTALL_HINT}", file=sys.stderr)
        return EXIT_NO_DASK
    from export.sweep import main_stream, sweep
    result = sweep(args.sweep_file, args.output, workers=args.workers, scheduler=args.scheduler,
                   progress=None if (args.quiet or args.json) else main_stream)
    counts = {}
    for r in result.rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    not_ok = [(r["folder"], r["status"], r.get("error", "")) for r in result.rows if r["status"] != "ok"]
    if args.json:
        print(json.dumps({"out": str(result.out), "cases": len(result.rows), "statuses": counts,
                          "ran": list(result.ran), "reused": list(result.reused),
                          "failed": list(result.failed),
                          "not_ok": [{"folder": f, "status": s, "error": e} for f, s, e in not_ok]},
                         indent=2))
    else:
        print(f"{len(result.rows)} cases ({', '.join(f'{v} {k}' for k, v in sorted(counts.items()))}; "
              f"{len(result.ran)} run now, {len(result.reused)} reused); "
              f"wrote {result.out}/sweep.csv, sweep.png, timing.csv, cases/")
    for folder, status, error in not_ok:
        print(f"geargen sweep: {folder}: {status}" + (f" ({error})" if error else ""), file=sys.stderr)
    return result.exit_code
