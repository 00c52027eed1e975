#!/usr/bin/env python3
"""Benchmark of ``geargen sweep`` on Dask: cases per minute with 1 and with 2 workers.

In one process, the same sweep (the planter example, ``--cases`` values of S0,
synthesis pop 120 x 40 generations each) runs on a LocalCluster of 1 worker and
then of 2 workers, each into a fresh folder (nothing is reused); the wall time
includes starting the cluster.  Prints cases/min of each, their ratio (on 2 free
cores expect >= 1.7), and whether both runs wrote the same bytes.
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


def main(cases: int = 8) -> None:
    with tempfile.TemporaryDirectory(prefix="geargen-bench-sweep-") as tmp:
        tmp = Path(tmp)
        base = (ROOT / "export" / "examples" / "planter.toml").read_text(encoding="utf-8")
        (tmp / "base.toml").write_text(base + "\n[planter.synthesis]\npop = 120\ngens = 40\n", encoding="utf-8")
        values = ", ".join(f"{170.0 + 5.0 * k:.1f}" for k in range(cases))
        (tmp / "sweep.toml").write_text(f'base = "base.toml"\nseed = 1\n[grid]\n"planter.S0" = [{values}]\n', encoding="utf-8")
        rates = {}
        for workers in (1, 2):
            t = time.perf_counter()
            r = sweep(tmp / "sweep.toml", tmp / f"w{workers}", workers=workers)
            wall = time.perf_counter() - t
            rates[workers] = len(r.ran) / wall * 60.0
            print(f"{workers} worker{'s' if workers > 1 else ' '}: {len(r.ran)} cases in {wall:6.1f} s "
                  f"= {rates[workers]:5.1f} cases/min (cluster start included)", flush=True)
        same = files(tmp / "w1") == files(tmp / "w2")
        print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}; "
              f"same bytes on 1 and 2 workers: {same}")
        print(f"speed-up 2 workers / 1 worker {rates[2] / rates[1]:.2f}x (goal >= 1.7 on 2 free cores)")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args[args.index("--cases") + 1]) if "--cases" in args else 8)
