"""Freed memory kept for reuse during the synthesis (linkage.heap): fewer page faults,
the same numbers.  Each case runs in a fresh interpreter, as the setting is per process."""
import json
import platform
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = """
import json, resource, sys
import numpy as np
from pathlib import Path
from geargen.config import load_toml
from linkage.planter_config import planter_config
from linkage.synthesis import NearIdentitySampling, PlanterProblem, SortedKnots, SynthesisConfig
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
def test_kept_memory_removes_the_page_faults_and_changes_no_number():
    plain, kept = _run("plain"), _run("keep")
    assert kept["kept"] is True
    # A 400-design evaluation takes tens of MB of (400, 180) temporaries: without the
    # setting its pages are faulted in afresh on every call, with it they are reused.
    assert plain["faults"] > 500
    assert kept["faults"] < plain["faults"] / 10
    assert kept["F"] == plain["F"] and kept["G"] == plain["G"]
