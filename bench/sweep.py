#!/usr/bin/env python3
"""Benchmark of ``geargen sweep`` on Dask: cases per minute with 1 and with 2 workers.

In one process, the same sweep (the planter example, ``--cases`` values of S0,
synthesis pop 200 x 60 generations each) runs on a LocalCluster of 1 worker and
then of 2 workers, each into a fresh folder (nothing is reused).  The cluster's
start and the workers' first imports are timed apart from the sweep (a fixed cost
that a longer sweep spreads thinner).  Prints cases/min of each, their ratio (on 2
free cores expect >= 1.7) with and without the start, and whether both runs wrote
the same bytes.
Run from the repository root:  python bench/sweep.py [--cases N]
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from export.sweep import sweep  # noqa: E402


def files(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != "timing.csv"}


def _warm():
    """Import what a case needs (pymoo, scipy, matplotlib) on a worker, once."""
    import export.pipeline.synth  # noqa: F401
    import export.plots.sweep  # noqa: F401
    import linkage.synthesis  # noqa: F401
    return True


def main(cases: int = 12) -> None:
    import logging
    from distributed import Client, LocalCluster
    with tempfile.TemporaryDirectory(prefix="geargen-bench-sweep-") as tmp:
        tmp = Path(tmp)
        base = (ROOT / "export" / "examples" / "planter.toml").read_text(encoding="utf-8")
        (tmp / "base.toml").write_text(base + "\n[planter.synthesis]\npop = 200\ngens = 60\n", encoding="utf-8")
        values = ", ".join(f"{170.0 + 2.5 * k:.1f}" for k in range(cases))
        (tmp / "sweep.toml").write_text(f'base = "base.toml"\nseed = 1\n[grid]\n"planter.S0" = [{values}]\n', encoding="utf-8")
        rates, whole, runs = {}, {}, {}
        for workers in (1, 2):
            t0 = time.perf_counter()
            os.environ["PYTHONPATH"] = str(ROOT)
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = Client(cluster)
            client.run(_warm)
            t1 = time.perf_counter()
            r = sweep(tmp / "sweep.toml", tmp / f"w{workers}", scheduler=cluster.scheduler_address)
            t2 = time.perf_counter()
            client.close()
            cluster.close()
            done = len(r.ran) - len(r.failed)            # a failed case is not a case done
            runs[workers] = r
            rates[workers] = done / (t2 - t1) * 60.0
            whole[workers] = done / (t2 - t0) * 60.0
            print(f"{workers} worker{'s' if workers > 1 else ' '}: cluster start and imports "
                  f"{t1 - t0:5.1f} s; {done} cases in {t2 - t1:6.1f} s = "
                  f"{rates[workers]:5.1f} cases/min ({whole[workers]:5.1f} with the start); "
                  f"{len(r.failed)} failed", flush=True)
        failed = len(runs[1].failed) + len(runs[2].failed)
        same = f"not compared ({failed} cases failed)" if failed else \
            files(tmp / "w1") == files(tmp / "w2")
        print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}; "
              f"same bytes on 1 and 2 workers: {same}")
        if not (whole[1] and rates[1]):
            print("speed-up: none (no case finished on 1 worker)")
            return
        print(f"speed-up with the cluster start: {whole[2] / whole[1]:.2f}x")
        print(f"speed-up 2 workers / 1 worker {rates[2] / rates[1]:.2f}x (goal >= 1.7 on 2 free cores)")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args[args.index("--cases") + 1]) if "--cases" in args else 12)
