"""--jobs: independent work on several processes, the same results and bytes whatever N."""
from __future__ import annotations

import json
import os

import numpy as np
import pytest

from export import workers
from export.cli import main
from tests.helpers import EXAMPLES


def _uneven(k):
    """Items whose costs differ (a static split would be unbalanced) and whose values
    depend on the item only; the process id says who ran it."""
    x = np.random.default_rng(k).normal(size=20000 * (1 + k % 5))
    return k, float(np.sort(x)[len(x) // 2]), os.getpid()


def test_fork_map_gives_the_items_results_in_order_on_several_processes():
    import multiprocessing
    started = [multiprocessing.get_context("fork").Event() for _ in range(2)]

    def item(k):
        if k < 2:       # items 0 and 1 wait for each other: two processes must run them
            started[k].set()
            assert started[1 - k].wait(60), "one process ran both first items"
        return _uneven(k)
    serial = [_uneven(k) for k in range(30)]
    with workers.using(2):
        parallel = workers.fork_map(item, range(30))
    assert [r[:2] for r in parallel] == [r[:2] for r in serial]
    assert parallel[0][2] != parallel[1][2]
    with workers.using(1):
        assert {r[2] for r in workers.fork_map(_uneven, range(5))} == {os.getpid()}


def test_fork_map_raises_the_first_failing_items_error_and_reports_progress():
    def item(k):
        if k in (7, 3):
            raise ValueError(f"item {k}")
        return k
    with workers.using(2), pytest.raises(ValueError, match="item 3"):
        workers.fork_map(item, range(12))
    seen = []
    with workers.using(2):
        assert workers.fork_map(lambda k: k * k, range(6),
                                after_each=lambda done, total: seen.append((done, total))) == \
            [k * k for k in range(6)]
    assert seen == [(k, 6) for k in range(1, 7)]


def test_jobs_default_is_the_cpu_count_and_bad_jobs_exit_2(capsys, tmp_path):
    with workers.using(None):
        assert workers.jobs() == workers.cpu_count()
    assert workers.jobs() == 1
    for bad in ("0", "-2", "1000"):
        assert main(["check", str(EXAMPLES / "picker.toml"), "--jobs", bad]) == 2
        err = capsys.readouterr().err
        assert "--jobs" in err and "[1, 256]" in err and "Traceback" not in err


def test_check_is_the_same_with_one_and_two_jobs(capsys):
    out = []
    for jobs in ("1", "2"):
        code = main(["check", str(EXAMPLES / "picker.toml"), "--json", "--quiet", "--poses", "120",
                     "--jobs", jobs])
        data = json.loads(capsys.readouterr().out)
        for s in data["sweeps"]:
            s.pop("seconds")
        out.append((code, data))
    assert out[0] == out[1]


@pytest.mark.slow
def test_the_seed_package_is_the_same_with_one_and_two_jobs(tmp_path):
    from export.build import build
    shas = []
    for jobs in (1, 2):
        r = build(None, tmp_path / f"j{jobs}", jobs=jobs)
        shas.append([(e.path, e.sha256) for e in r.files])
    assert shas[0] == shas[1]


def _write(path, text):
    path.write_text(f"{text} from {os.getpid()}")


def test_in_background_writes_its_file_in_another_process_and_waits_at_the_block_end(tmp_path):
    with workers.using(2):
        workers.in_background(_write, tmp_path / "a.txt", "a")     # a child: a job is free
        workers.in_background(_write, tmp_path / "b.txt", "b")     # here, unless a ended
        workers.finish()
        a, b = ((tmp_path / n).read_text() for n in ("a.txt", "b.txt"))
    assert a != f"a from {os.getpid()}" and a.startswith("a from ")
    assert b.startswith("b from ")
    with workers.using(1):                     # one job: here and now
        workers.in_background(_write, tmp_path / "c.txt", "c")
        assert (tmp_path / "c.txt").read_text() == f"c from {os.getpid()}"
    workers.in_background(_write, tmp_path / "d.txt", "d")         # outside a build: here
    assert (tmp_path / "d.txt").read_text() == f"d from {os.getpid()}"


def test_in_background_errors_are_raised_by_finish_and_a_dead_child_is_named(tmp_path):
    def fail(text):
        raise ValueError(text)
    with pytest.raises(ValueError, match="first"):
        with workers.using(3):                 # both in children: the first started is raised
            workers.in_background(fail, "first")
            workers.in_background(fail, "second")
    with pytest.raises(ValueError, match="here"):
        with workers.using(1):
            workers.in_background(fail, "here")
    with workers.using(2):
        workers.in_background(os._exit, 3)
        with pytest.raises(RuntimeError, match="_exit: the background process died"):
            workers.finish()


def test_the_check_started_ahead_is_the_check():
    """start_check's plane distances on another process, the solids' part after: the same
    report (pairs, minima, poses, contacts, curves) as the check run in one go."""
    from export.pipeline.check import check, start_check
    from export.pipeline.mechanisms import load_checked
    from geargen.config import load_toml
    mech = load_checked(load_toml(EXAMPLES / "picker.toml"))
    direct = check(mech, 120, curves=True)
    with workers.using(2):
        ahead = start_check(mech, 120, curves=True)
        late = check(mech, 120, curves=True, ahead=ahead)
    assert late.as_dict(times=False) == direct.as_dict(times=False)
    assert all("seconds" in s for s in late.as_dict()["sweeps"])
    for a, b in zip(late.results, direct.results):
        assert a.evaluations == b.evaluations and a.stats == b.stats
        assert list(a.curves) == list(b.curves)
        assert all(np.array_equal(a.curves[k], b.curves[k]) for k in a.curves)
