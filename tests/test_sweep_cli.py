"""geargen sweep without Dask, and bad input, on the command line."""
import sys

from export.cli import main


def test_sweep_without_dask_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    """A valid sweep file (the file is validated first, before Dask is looked for)."""
    monkeypatch.setitem(sys.modules, "distributed", None)       # import distributed fails
    assert main(["sweep", str(_sweep_file(tmp_path)), "-o", str(tmp_path / "o")]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and 'pip install "dask[distributed]"' in err
    assert not (tmp_path / "o").exists()


def test_bad_sweep_file_is_one_line_exit_2(tmp_path, capsys):
    import pytest
    pytest.importorskip("distributed")
    (tmp_path / "s.toml").write_text('base = "missing.toml"\n[grid]\n"planter.S0" = [1.0]\n')
    assert main(["sweep", str(tmp_path / "s.toml"), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "sweep.base" in err and "missing.toml" in err
    assert not (tmp_path / "o").exists()


def _sweep_file(folder):
    from tests.helpers import EXAMPLES
    (folder / "base.toml").write_text((EXAMPLES / "planter.toml").read_text())
    (folder / "s.toml").write_text('base = "base.toml"\n[grid]\n"planter.S0" = [180.0]\n')
    return folder / "s.toml"


def test_a_sweep_into_a_folder_another_sweep_writes_exits_3_and_touches_nothing(tmp_path, capsys):
    """The other sweep holds the lock: its half-written case is not deleted, nothing runs."""
    import pytest
    pytest.importorskip("distributed")
    from export.formats.folders import OutputLock
    out = tmp_path / "o"
    partial = out / "cases" / ".case-000.partial-abc"
    partial.mkdir(parents=True)
    (out / "sweep.json").write_text("{}\n")
    with OutputLock(out):
        assert main(["sweep", str(_sweep_file(tmp_path)), "-o", str(out)]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "locked" in err
    assert partial.is_dir() and sorted(p.name for p in out.iterdir()) == ["cases", "sweep.json"]


def test_sweep_into_the_working_folder_is_refused(tmp_path, capsys, monkeypatch):
    import pytest
    pytest.importorskip("distributed")
    sweep_file = _sweep_file(tmp_path)
    (tmp_path / "sweep.json").write_text("{}\n")    # even an earlier sweep's folder: not "."
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", str(sweep_file), "-o", "."]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not ., .. or a root" in err
    assert not (tmp_path / "cases").exists()


def test_a_scheduler_that_is_no_address_is_exit_2_before_anything(tmp_path, capsys):
    import pytest
    pytest.importorskip("distributed")
    for bad in ("notaurl", "tcp://", "http//x:1", "tcp://host"):
        assert main(["sweep", str(_sweep_file(tmp_path)), "-o", str(tmp_path / "o"),
                     "--scheduler", bad]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"--scheduler = '{bad}'" in err
        assert "a Dask scheduler address such as tcp://HOST:8786" in err
    assert not (tmp_path / "o").exists()


def test_an_unreachable_scheduler_is_exit_3_naming_the_address(tmp_path, capsys):
    """Nobody listens on the port: exit 3 within the 5 s connect timeout, the address named
    (was '(unknown path)' after 30 s), and no output folder left (it held sweep.json and an
    empty cases/)."""
    import socket

    import pytest
    pytest.importorskip("distributed")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    assert main(["sweep", str(_sweep_file(tmp_path)), "-o", str(tmp_path / "o"),
                 "--scheduler", address]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and address in err and "within 5 s" in err
    assert not (tmp_path / "o").exists()


def test_a_server_that_is_no_scheduler_is_exit_3_naming_the_address(tmp_path, capsys):
    """Something else answers on the port (a web server's reply, read by Dask as a frame
    length, was an internal error: MemoryError of 3 EiB): exit 3 naming it, nothing left."""
    import socket
    import threading

    import pytest
    pytest.importorskip("distributed")
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"

    def answer():                       # every connection gets an HTTP error and is closed
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            with conn:
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 4)
    threading.Thread(target=answer, daemon=True).start()
    try:
        assert main(["sweep", str(_sweep_file(tmp_path)), "-o", str(tmp_path / "o"),
                     "--scheduler", address]) == 3
    finally:
        server.close()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and address in err and "no Dask scheduler answers there" in err
    assert not (tmp_path / "o").exists()


def test_another_sweep_s_folder_needs_force(tmp_path, capsys):
    """A different sweep into an existing sweep folder would replace its sweep.csv and
    sweep.json: exit 2 naming what it holds, unless --force."""
    import json

    import pytest
    pytest.importorskip("distributed")
    out = tmp_path / "o"
    out.mkdir()
    (out / "sweep.json").write_text(json.dumps({"generator": "geargen sweep", "sweep": "crops.toml",
                                                "base": "lettuce.toml", "cases": [{}] * 6}))
    (out / "sweep.csv").write_text("theirs\n")
    assert main(["sweep", str(_sweep_file(tmp_path)), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another sweep (crops.toml on lettuce.toml, 6 cases)" in err
    assert "--force" in err and (out / "sweep.csv").read_text() == "theirs\n"


def test_an_interrupted_sweep_says_what_it_kept(capsys):
    """The interrupt line of a sweep names the finished cases kept (not 'no output was
    written'); any other command's still says nothing was written."""
    import signal

    from export.cli.edge import _stopped
    assert _stopped(signal.SIGTERM, "2 of 4 finished cases are kept in o/cases") == 128 + 15
    assert capsys.readouterr().err == ("geargen: stopped by SIGTERM; 2 of 4 finished cases are "
                                       "kept in o/cases\n")
    _stopped(signal.SIGINT)
    assert capsys.readouterr().err == "geargen: interrupted; no output was written\n"


def test_a_build_case_s_key_figures_for_the_catalogue():
    from export.sweep import FIGURES, key_figures
    summary = {"planter": {"depth": 98.7, "hole_width": 75.7},
               "machine": {"plants_per_min_per_row": 90.0}, "loads": {"power_W": 3.2},
               "strength": [{"safety_bending": 5.5, "safety_contact": 1.4},
                            {"safety_bending": 2.0, "safety_contact": 1.9}],
               "failed": [{"id": "strength.sun", "check": "gear sun: safety", "why": "x"},
                          {"id": "planter.bound.hole_width", "check": "hole", "why": "y"}]}
    assert key_figures(summary) == {"depth_mm": 98.7, "hole_width_mm": 75.7, "plants_per_min": 90.0,
                                    "power_W": 3.2, "min_safety": 1.4,
                                    "failed": "strength.sun; planter.bound.hole_width"}
    assert set(key_figures({})) == set(FIGURES) and key_figures({})["failed"] == ""
