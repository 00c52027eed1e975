"""Freed memory kept for reuse during the synthesis (linkage.heap): the same numbers, and
only the command line sets it.  Each case runs in a fresh interpreter, as the setting is
per process.  How many page faults it saves is the kernel's business (allocator, memory
pressure, huge pages), so it is measured by ``bench/heap.py``, not asserted here."""
import json
import platform
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: Also run by bench/heap.py, which prints the page faults it counts.
SCRIPT = """
import json, resource, sys
import numpy as np
from pathlib import Path
from geargen.config import load_toml
from linkage.planter_config import planter_config
from linkage.synthesis import NearIdentitySampling, PlanterProblem, SortedKnots
from linkage.synthesis_config import SynthesisConfig
from linkage.heap import keep_freed_memory
cfg = planter_config(load_toml(Path(sys.argv[1])))
n = cfg.design.knots
problem = PlanterProblem(cfg.case, n, SynthesisConfig())
X = SortedKnots(n)._do(problem, NearIdentitySampling(n)._do(problem, 400,
                       random_state=np.random.default_rng(4)))
kept = keep_freed_memory() if sys.argv[2] == "keep" else None
for _ in range(3):                      # the first call takes the memory, the later reuse it
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    out = {}
    problem._evaluate(X, out)
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
print(json.dumps({"kept": kept, "faults": faults,
                  "F": out["F"].tolist(), "G": out["G"].tolist()}))
"""


def _run(mode):
    r = subprocess.run([sys.executable, "-c", SCRIPT, str(ROOT / "export" / "examples" /
                                                          "planter.toml"), mode],
                       check=False, capture_output=True, text=True, cwd=ROOT, timeout=300,
                       env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc's mallopt only")
def test_kept_memory_changes_no_number():
    plain, kept = _run("plain"), _run("keep")
    assert plain["kept"] is None and kept["kept"] is True
    assert kept["F"] == plain["F"] and kept["G"] == plain["G"]


def test_the_api_leaves_the_allocator_alone_and_the_command_line_sets_it():
    probe = ("import sys\nimport linkage.heap as h\nimport linkage.synthesis, export.build\n"
             "print(bool(h._done))\nfrom export.cli import main\n"
             "main(['example', 'planter'])\nprint(h._done)")
    r = subprocess.run([sys.executable, "-c", probe], check=False, capture_output=True,
                       text=True, cwd=ROOT, timeout=120,
                       env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert lines[0] == "False"          # importing the API sets nothing
    assert lines[-1] == "[True]"        # the command line did
