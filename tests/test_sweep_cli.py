"""geargen sweep without Dask, and bad input, on the command line."""
import sys

from export.cli import main


def test_sweep_without_dask_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)       # import distributed fails
    (tmp_path / "s.toml").write_text('base = "b.toml"\n[grid]\n"planter.S0" = [1.0]\n')
    assert main(["sweep", str(tmp_path / "s.toml"), "-o", str(tmp_path / "o")]) == 3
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
