"""The command line's layout rules (issue 11) and its typed errors at the edge."""
from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

from export.cli import build_parser, main
from export.errors import OutputExistsError
from export.pipeline.examples import example_text
from geargen.errors import ConfigError
from geargen.errors import BoreError, ConcavePitchCurveError, PointedToothError

ROOT = Path(__file__).resolve().parent.parent


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


def _sources():
    for pkg in ("export", "geargen", "linkage"):
        yield from sorted((ROOT / pkg).rglob("*.py"))


def test_only_the_console_entry_imports_the_cli_and_only_the_cli_imports_argparse():
    importers, argparse_users = [], []
    for path in _sources():
        rel = path.relative_to(ROOT).as_posix()
        names = _imports(path)
        if any(n == "export.cli" or n.startswith("export.cli.") for n in names):
            importers.append(rel)
        if "argparse" in names and not rel.startswith("export/cli/"):
            argparse_users.append(rel)
    assert importers == ["export/cli/__main__.py"]
    assert argparse_users == []


def test_every_command_module_is_thin():
    lengths = {p.name: len(p.read_text(encoding="utf-8").splitlines())
               for p in (ROOT / "export" / "cli").glob("*.py")}
    assert lengths and max(lengths.values()) <= 66, lengths


def test_a_command_that_fails_to_import_is_not_skipped(monkeypatch):
    real = importlib.import_module

    def gone(name, *a, **k):
        if name == "export.cli.sweep":
            raise ModuleNotFoundError("No module named 'export.cli.sweep'", name=name)
        return real(name, *a, **k)
    monkeypatch.setattr(importlib, "import_module", gone)
    with pytest.raises(ModuleNotFoundError):
        build_parser()


def test_typed_errors_keep_their_old_bases():
    assert issubclass(OutputExistsError, ConfigError)
    for cls in (BoreError, ConcavePitchCurveError, PointedToothError):
        assert issubclass(cls, ValueError)
    from geargen.teeth import ConcavePitchCurveError as old   # the old name still imports
    assert old is ConcavePitchCurveError


def _gears(tmp_path, capsys, *replacements):
    text = example_text("elliptical")
    for old, new in replacements:
        assert old in text
        text = text.replace(old, new)
    cfg = tmp_path / "g.toml"
    cfg.write_text(text, encoding="utf-8")
    code = main(["gears", str(cfg), "-o", str(tmp_path / "out")])
    return code, capsys.readouterr().err.strip().splitlines()[-1]


def test_pointed_teeth_are_blamed_on_the_addendum(tmp_path, capsys):
    code, line = _gears(tmp_path, capsys, ("\naddendum = 1.0 ", "\naddendum = 2.0 "),
                        ("\nteeth = 31 ", "\nteeth = 12 "))
    assert code == 2
    assert line.startswith("geargen: error: gears.addendum = 2: pointed teeth")
    assert not (tmp_path / "out").exists()


def test_a_bore_without_a_web_is_blamed_on_the_bore(tmp_path, capsys):
    code, line = _gears(tmp_path, capsys, ("\nbore = 6.0 ", "\nbore = 25.0 "))
    assert code == 2
    assert line.startswith("geargen: error: gears.bore = 25: sun: bore 25 mm leaves no web")
    assert not (tmp_path / "out").exists()


def test_an_existing_output_folder_is_its_own_error_and_exit_2(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "theirs.txt").write_text("x")
    from export.formats.folders import check_output_dir
    with pytest.raises(OutputExistsError):
        check_output_dir(out)
    cfg = tmp_path / "p.toml"
    cfg.write_text(example_text("picker"), encoding="utf-8")
    assert main(["picker", str(cfg), "-o", str(out)]) == 2
    assert "an empty or new folder (use --force to replace it)" in capsys.readouterr().err
    assert (out / "theirs.txt").read_text() == "x"
