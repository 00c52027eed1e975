#!/usr/bin/env python3
"""Benchmark of a cheap build: ``build --poses 90 --no-animation`` against the default.

Both builds of the built-in seed case run back to back in this process (default
first), into fresh folders; prints each wall time and their ratio.
Run from the repository root:  python bench/build.py
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from export.build import build  # noqa: E402


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="geargen-bench-build-") as tmp:
        times = {}
        for name, kw in (("default", {}), ("--poses 90 --no-animation", {"poses": 90, "animation": False})):
            t = time.perf_counter()
            r = build(None, Path(tmp) / name.replace(" ", "_"), **kw)
            times[name] = time.perf_counter() - t
            print(f"build {name:26s} {times[name]:6.1f} s  ({len(r.files)} files, "
                  f"{'clean' if r.clean else 'NOT CLEAN'})", flush=True)
        print(f"cheap build / default build {times['--poses 90 --no-animation'] / times['default']:.2f}")


if __name__ == "__main__":
    main()
