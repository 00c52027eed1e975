#!/usr/bin/env python3
"""Benchmark of ``geargen build``: this code against a pinned earlier one, and the cheap build.

In one run, the seed case is built by the code of ``--ref`` (default 5c8fe06, the code
before the build was made faster; its files extracted with ``git archive`` into a temporary
folder) and by this repository's code, alternately, ``--repeat`` times each (default
3), every build in a fresh child process and folder (the two codes cannot share one
interpreter: the same package names).  Then this code's cheap build
(``--poses 90 --no-animation``) against its default.  Prints each build's per-stage
wall times (from its progress lines) and its CPU seconds (the build process and its
children), the medians, the ratios old / new, and whether every build wrote the same
files (the manifests' sha256 lists).
The machine is shared and noisy: compare the ratios of one run, not times across runs
(each build's line gives the load average after it).
Run from the repository root:  python bench/build.py [--ref REF] [--repeat N] [--jobs N]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: One build in a child process: sys.argv = [root, out, options as JSON]; prints one JSON line.
CHILD = r"""
import inspect, json, resource, sys, time
root, out, opts = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
sys.path.insert(0, root)
import export.build
from export.build import build
assert export.build.__file__.startswith(root), (export.build.__file__, root)
if "jobs" not in inspect.signature(build).parameters:
    opts.pop("jobs", None)
stages = {}
def progress(line):
    # "[4/8] machine done in 12.3 s; about ..." -> {"machine": 12.3}
    if "] " in line and " done in " in line:
        name, rest = line.split("] ", 1)[1].split(" done in ", 1)
        stages[name] = float(rest.split(" s", 1)[0])
t = time.perf_counter()
r = build(None, out, progress=progress, **opts)
wall = time.perf_counter() - t
use = [resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
cpu = sum(u.ru_utime + u.ru_stime for u in use)
files = json.load(open(f"{out}/manifest.json"))["files"]
print(json.dumps({"wall": wall, "cpu": cpu, "stages": stages, "clean": r.clean,
                  "sha": sorted((f["path"], f["sha256"]) for f in files)}))
"""


def run_build(root: Path, out: Path, opts: dict) -> dict:
    p = subprocess.run([sys.executable, "-c", CHILD, str(root), str(out), json.dumps(opts)],
                       capture_output=True, text=True, cwd=root)
    if p.returncode != 0:
        raise SystemExit(f"build in {root} failed:\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def median(runs, key=None):
    return statistics.median(key(r) if key else r for r in runs)


def table(label_runs: dict) -> None:
    names = []
    for runs in label_runs.values():
        for r in runs:
            names += [n for n in r["stages"] if n not in names]
    labels = list(label_runs)
    print(f"  {'stage (median wall s)':28s}" + "".join(f"{lab:>14s}" for lab in labels)
          + ("   ratio" if len(labels) == 2 else ""))
    rows = [(n, lambda r, n=n: r["stages"].get(n, 0.0)) for n in names] + \
        [("whole build (wall)", lambda r: r["wall"]), ("CPU seconds", lambda r: r["cpu"])]
    for name, key in rows:
        vals = [median(runs, key) for runs in label_runs.values()]
        ratio = f"{vals[0] / vals[1]:8.2f}" if len(vals) == 2 and vals[1] > 0 else ""
        print(f"  {name:28s}" + "".join(f"{v:14.1f}" for v in vals) + ratio)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default="5c8fe06", help="the earlier code (a git ref)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=None, help="this code's --jobs (default CPU count)")
    ap.add_argument("--no-cheap", action="store_true", help="skip the cheap build")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="geargen-bench-build-") as tmp:
        tmp = Path(tmp)
        ref = tmp / "ref"
        ref.mkdir()
        # the ref's files only (git archive): the repository's worktree list stays as it is
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.ref],
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(ref)], input=archive, check=True)
        runs = {f"{args.ref}": [], "this code": []}
        for k in range(args.repeat):
            for label, root, opts in ((args.ref, ref, {}),
                                      ("this code", ROOT, {"jobs": args.jobs})):
                r = run_build(root, tmp / f"{label.replace(' ', '_')}-{k}", opts)
                runs[label].append(r)
                print(f"{label:12s} run {k + 1}: {r['wall']:6.1f} s wall, {r['cpu']:6.1f} s CPU"
                      f" ({'clean' if r['clean'] else 'NOT CLEAN'}); load average "
                      + " ".join(f"{v:.2f}" for v in os.getloadavg()), flush=True)
        print(f"default build of the seed case, {args.ref} against this code "
              f"(median of {args.repeat}):")
        table(runs)
        for label, rs in runs.items():     # the ref writes an earlier package: per code
            shas = {json.dumps(r["sha"]) for r in rs}
            print(f"{label}: manifests (every file's sha256) of the {len(rs)} builds",
                  "identical" if len(shas) == 1 else f"differ: {len(shas)} different",
                  f"({len(rs[0]['sha'])} files)")
        old, new = (median(rs, lambda r: r["wall"]) for rs in runs.values())
        print(f"speed-up {args.ref} / this code: {old / new:.2f}x (wall, median)")
        if not args.no_cheap:
            cheap = [run_build(ROOT, tmp / f"cheap-{k}", {"jobs": args.jobs, "poses": 90,
                                                          "animation": False})
                     for k in range(args.repeat)]
            print("this code: default build against --poses 90 --no-animation:")
            table({"default": runs["this code"], "cheap": cheap})


if __name__ == "__main__":
    main()
