import fcntl
import os
import pickle

import pytest

from geargen.config import load_toml
from tests.helpers import EXAMPLES, SEED_DESIGN


#: The modules that cost most (CPU seconds, default tier, measured on 2 cores at 671e9c3:
#: 101, 81, 83, 53, 44, 35, 33, 28, 25, 23, 22, ...), handed to the two xdist workers first
#: and longest first, the others after them in their usual order: the workers then end
#: together instead of one running a heavy module alone at the end (pyproject: --dist
#: loadfile, each module whole on one worker).  test_build, which builds the session's seed
#: package, goes first, so that the other worker has modules that do not need it to run
#: meanwhile.  Only the order changes; no test depends on it.
HEAVY_FIRST = ("test_build.py", "test_synthesis.py", "test_interference.py", "test_fidelity.py",
               "test_gear_train.py", "test_build_twice.py", "test_build_verdicts.py",
               "test_interference_broad.py", "test_sweep.py", "test_types.py",
               "test_cli_edge.py", "test_assembly.py", "test_parts.py", "test_arcs.py",
               "test_planting_plan_memo.py", "test_follower_dynamics.py", "test_build_stages.py",
               "test_duckbill.py", "test_planter_clearance_refined.py")


def pytest_configure(config):
    # pytest-xdist >= 3.8 hands the modules out in collection order when its reordering (by
    # the number of tests a module has, which put the one-test heavy modules last) is off;
    # older versions always reorder, and the order below only counts among equals
    if getattr(config.option, "loadscopereorder", None) is not None:
        config.option.loadscopereorder = False


def pytest_collection_modifyitems(config, items):
    rank = {name: k for k, name in enumerate(HEAVY_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))     # stable


@pytest.fixture(scope="session")
def seed_package(tmp_path_factory):
    """The built-in seed case's fabrication package (``geargen build``), built once for the
    whole run, ``(folder, BuildResult)``: by the first test process that asks, the others
    (pytest-xdist workers) wait for it and read the same folder.  Tests only read it; a
    test that changes a package copies it first."""
    from export.build import build
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent                  # the run's folder, shared by its workers
    out, done = base / "seed-package", base / "seed-package.pickle"
    with open(base / "seed-package.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)    # released when the file closes
        if not done.exists():
            done.write_bytes(pickle.dumps(build(None, out)))
        return out, pickle.loads(done.read_bytes())


@pytest.fixture
def seed_design():
    return SEED_DESIGN


@pytest.fixture
def planter_example_path():
    return EXAMPLES / "planter.toml"


@pytest.fixture
def planter_example():
    return load_toml(EXAMPLES / "planter.toml")
