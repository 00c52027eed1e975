"""geargen sweep: the sweep file, byte-identity across worker counts, a real Dask
scheduler losing a worker mid-sweep, resume.  Cases are cheap (pop 16, 3 generations)."""
from __future__ import annotations

import csv
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from geargen.errors import ConfigError

pytest.importorskip("distributed")

from export.sweep import FINISHED, case_seed, load_sweep, sweep  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "export" / "examples" / "planter.toml"


def _write(folder: Path, body: str, name: str = "sweep.toml") -> Path:
    base = EXAMPLE.read_text() + "\n[planter.synthesis]\npop = 16\ngens = 3\n"
    (folder / "base.toml").write_text(base)
    path = folder / name
    path.write_text('base = "base.toml"\nseed = 3\n' + body)
    return path


GRID = '[grid]\n"planter.S0" = [180.0, 200.0]\n"planter.beak.width" = [40.0, 45.0]\n'


def _files(folder: Path) -> dict:
    """Every file's bytes but the wall times (timing.csv, kept out of the comparison)."""
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != "timing.csv"}


def _rows(folder: Path) -> list[dict]:
    with open(folder / "sweep.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def test_sweep_file_grid_order_seeds_and_hashes(tmp_path):
    run = "[run]\nbuild = true\nposes = 90\nanimation = false\n"
    spec = load_sweep(_write(tmp_path, GRID + run))
    assert spec.keys == ("planter.S0", "planter.beak.width")
    assert [c.values for c in spec.cases] == [
        {"planter.S0": 180.0, "planter.beak.width": 40.0},
        {"planter.S0": 180.0, "planter.beak.width": 45.0},
        {"planter.S0": 200.0, "planter.beak.width": 40.0},
        {"planter.S0": 200.0, "planter.beak.width": 45.0}]
    c = spec.cases[2]
    assert c.config["planter"]["S0"] == 200.0 and c.config["planter"]["beak"]["width"] == 40.0
    assert c.config["planter"]["synthesis"] == {"pop": 16, "gens": 3, "seed": case_seed(3, c.values)}
    assert (spec.run.build, spec.run.poses, spec.run.animation) == (True, 90, False)
    assert len({x.input_hash for x in spec.cases}) == 4 and len({x.seed for x in spec.cases}) == 4
    # the seed of a case depends on its values and the sweep seed, not on its position
    one = '[[cases]]\n"planter.S0" = 200.0\n"planter.beak.width" = 40.0\n'
    again = load_sweep(_write(tmp_path, one + run, "one.toml"))
    assert again.cases[0].seed == c.seed and again.cases[0].input_hash == c.input_hash
    # other run options are other inputs: the same case is not reused for them
    assert load_sweep(_write(tmp_path, one, "two.toml")).cases[0].input_hash != c.input_hash


@pytest.mark.parametrize("body, key", [
    ('[grid]\n"planter.S0" = []\n', "sweep.grid.planter.S0"),
    ('[grid]\n"planter..S0" = [1.0]\n', "sweep key"),
    ('[grid]\n"planter.S0" = [1.0]\n[[cases]]\n"planter.S0" = 2.0\n', "sweep"),
    ('[grid]\n"planter.S0" = [1.0]\n[run]\nposes = 5\n', "sweep.run.poses"),
    ('[grid]\n"planter.S0" = [1.0]\n[run]\nspeed = 5\n', "sweep.run.speed"),
    ('[grid]\n"planter.S0" = [180.0, 180.0]\n', "sweep"),
])
def test_bad_sweep_files_name_the_key(tmp_path, body, key):
    with pytest.raises(ConfigError) as e:
        load_sweep(_write(tmp_path, body))
    assert e.value.key == key


# two local clusters and eight cases, about 30 s CPU; the default tier's sweep is the resumed
# one below (cases run on a local cluster, their files, resume and rerun)
@pytest.mark.slow
def test_two_workers_give_the_same_bytes_as_one(tmp_path, monkeypatch):
    import export.sweep.cluster as S
    real, seen = S._client, []

    def counted(workers, scheduler):                 # the cluster really has that many
        client, cluster = real(workers, scheduler)
        client.wait_for_workers(workers)
        seen.append(len(client.scheduler_info()["workers"]))
        return client, cluster
    monkeypatch.setattr(S, "_client", counted)
    path = _write(tmp_path, GRID)
    two = sweep(path, tmp_path / "two", workers=2)
    one = sweep(path, tmp_path / "one", workers=1)
    assert seen == [2, 1]
    assert len(two.rows) == 4 and sorted(two.ran) == sorted(one.ran) and not two.reused
    a, b = _files(tmp_path / "two"), _files(tmp_path / "one")
    assert a.keys() == b.keys() and all(a[k] == b[k] for k in a), \
        [k for k in a if a[k] != b.get(k)]
    rows = _rows(tmp_path / "two")
    assert [(r["planter.S0"], r["planter.beak.width"]) for r in rows] == \
        [("180.0", "40.0"), ("180.0", "45.0"), ("200.0", "40.0"), ("200.0", "45.0")]
    for r in rows:
        assert r["status"] in FINISHED and float(r["deviation_sum"]) > 0 and r["swing_deg"]
        # the row is the case's own pareto.csv: its chosen design is one of the front's rows
        with open(tmp_path / "two" / r["folder"] / "pareto.csv", newline="") as fh:
            front = list(csv.DictReader(fh))
        assert any(float(p["L1"]) == float(r["L1"]) and
                   round(float(p["deviation_sum"]), 6) == float(r["deviation_sum"]) for p in front)
    timing = list(csv.DictReader(open(tmp_path / "two" / "timing.csv")))
    assert [t["ran_now"] for t in timing] == ["true"] * 4 and all(float(t["seconds"]) > 0 for t in timing)


def _stamps(out: Path) -> dict:
    """Each file's (modification time in ns, inode): a rewrite with the same bytes, or an
    atomic replace, changes one of them."""
    return {p.relative_to(out).as_posix(): (p.stat().st_mtime_ns, p.stat().st_ino)
            for p in sorted(out.rglob("*")) if p.is_file()}


def test_resumed_sweep_runs_only_the_missing_cases(tmp_path):
    first = _write(tmp_path, '[[cases]]\n"planter.S0" = 180.0\n[[cases]]\n"planter.S0" = 190.0\n')
    out = tmp_path / "out"
    r1 = sweep(first, out, workers=1)
    assert len(r1.ran) == 2
    before, stamps = _files(out), _stamps(out)
    more = _write(tmp_path, '[[cases]]\n"planter.S0" = 180.0\n[[cases]]\n"planter.S0" = 190.0\n'
                            '[[cases]]\n"planter.S0" = 200.0\n')
    r2 = sweep(more, out, workers=1)
    assert set(r2.reused) == set(r1.ran) and len(r2.ran) == 1 and r2.ran[0] not in r1.ran
    after, stamps_after = _files(out), _stamps(out)
    for name in r1.ran:          # the finished cases were not touched: not even rewritten
        mine = [k for k in before if k.startswith(f"cases/{name}/")]
        assert mine and all(after[k] == before[k] for k in mine)
        assert all(stamps_after[k] == stamps[k] for k in mine)
    # a case lost from disk is run again, and only that one
    import shutil
    shutil.rmtree(out / "cases" / r1.ran[0])
    r3 = sweep(more, out, workers=1)
    assert r3.ran == (r1.ran[0],) and len(r3.reused) == 2
    assert _files(out) == after


def test_a_case_the_validator_refuses_stops_the_sweep_before_any_case_runs(tmp_path):
    """Issue 28: every case's config is validated up front: a value out of range or a grid
    key typo (planter.S00) is one ConfigError naming the key and the case, nothing runs."""
    path = _write(tmp_path, '[[cases]]\n"planter.S0" = 180.0\n[[cases]]\n"planter.S0" = -5.0\n')
    with pytest.raises(ConfigError) as exc:
        sweep(path, tmp_path / "out", workers=1)
    assert exc.value.key == "planter.S0" and "sweep case 2" in str(exc.value)
    assert not (tmp_path / "out").exists()
    typo = _write(tmp_path, '[grid]\n"planter.S00" = [180.0, 200.0]\n')
    with pytest.raises(ConfigError) as exc:
        load_sweep(typo)
    assert exc.value.key.startswith("planter") and "S00" in str(exc.value)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for(predicate, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.mark.slow          # three dask processes and two sweeps: about a minute
def test_scheduler_losing_a_worker_mid_sweep_still_gets_every_case(tmp_path):
    path = _write(tmp_path, '[grid]\n"planter.S0" = [170.0, 180.0, 190.0, 200.0, 210.0, 220.0]\n')
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    started = []

    def start(*args):        # `dask scheduler` / `dask worker`, each in its own process group
        p = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_" + args[0], *args[1:]],
                             env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
        started.append(p)
        return p
    run = watch = None
    try:
        start("scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard")
        workers = [start("worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                         "--name", f"w{k}") for k in range(2)]
        from distributed import Client
        _wait_for(lambda: _connectable(port), 60, "the scheduler")
        watch = Client(address, timeout="30s")   # the test's own view of the scheduler
        _wait_for(lambda: len(watch.scheduler_info()["workers"]) == 2, 60, "two workers")
        w0 = next(a for a, w in watch.scheduler_info()["workers"].items() if w["name"] == "w0")
        run = subprocess.Popen([sys.executable, "-m", "export.cli", "sweep", str(path), "-o",
                                str(tmp_path / "out"), "--scheduler", address],
                               env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
        line = run.stderr.readline()             # the first case is done: both were busy
        assert "1/6 cases done" in line, line
        # w0 holds a case when it is killed (the scheduler must give that case to w1)
        _wait_for(lambda: watch.processing(workers=[w0]).get(w0), 30, "w0 to hold a case")
        workers[0].send_signal(signal.SIGKILL)   # a worker lost mid-sweep
        workers[0].wait(10)
        out, err = run.communicate(timeout=300)
        assert run.returncode in (0, 1), err
        assert out.startswith("6 cases"), out
        rows = _rows(tmp_path / "out")
        assert [r["planter.S0"] for r in rows] == ["170.0", "180.0", "190.0", "200.0", "210.0", "220.0"]
        assert all(r["status"] in FINISHED for r in rows), [(r["status"], r["error"]) for r in rows]
        assert all((tmp_path / "out" / r["folder"] / "case.json").is_file() for r in rows)
        assert not list((tmp_path / "out" / "cases").glob(".*"))   # no half-written case left
    finally:
        if watch is not None:
            watch.close()
        if run is not None and run.poll() is None:
            run.kill()
            run.wait(10)
        for p in started:                        # stop what this test started, by process group
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in started:
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5)
    # the same cases on a fresh local cluster give the same bytes
    one = sweep(path, tmp_path / "local", workers=1)
    assert len(one.rows) == 6
    assert _files(tmp_path / "out") == _files(tmp_path / "local")


def _connectable(port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(0.5)
        return s.connect_ex(("127.0.0.1", port)) == 0


def test_the_docs_sweep_file_is_a_valid_sweep(tmp_path):
    import re
    text = (ROOT / "docs" / "sweeps.md").read_text(encoding="utf-8")
    block = re.search(r"```toml\n(# crops\.toml.*?)```", text, flags=re.S).group(1)
    (tmp_path / "planter.toml").write_text(EXAMPLE.read_text())
    (tmp_path / "crops.toml").write_text(block)
    spec = load_sweep(tmp_path / "crops.toml")
    assert len(spec.cases) == 4 and spec.keys == ("planter.S0", "planter.beak.width")
    assert (spec.run.build, spec.run.poses, spec.run.animation) == (False, 90, False)
