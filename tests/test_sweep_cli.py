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
