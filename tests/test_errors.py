"""One error module per package (geargen/errors.py, linkage/errors.py, export/errors.py),
and every error survives pickling: a ``--jobs`` child (export/workers.py) or a Dask worker
hands the exception back to the parent, which must see the same type, text and fields."""
from __future__ import annotations

import ast
import pickle
from pathlib import Path

import pytest

from export.errors import (DesignFailure, EnvironmentProblem, OutputExistsError, ReadbackError,
                           Terminated)
from geargen.config import Table, load_toml
from geargen.errors import (BoreError, ConcavePitchCurveError, ConfigError, ConfigErrors,
                            GearError, PointedToothError)
from linkage.errors import BranchError, InfeasibleDesign

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("geargen", "linkage", "export")


def _exception_bases() -> set[str]:
    """The names of every exception class defined in the three errors modules, plus the
    builtins they derive from."""
    names = {n for n in dir(__builtins__ if isinstance(__builtins__, dict) else
                            __builtins__.__dict__) if n.endswith(("Error", "Exception"))}
    names |= {"Exception", "BaseException", "KeyboardInterrupt", "Warning"}
    for pkg in PACKAGES:
        tree = ast.parse((ROOT / pkg / "errors.py").read_text(encoding="utf-8"))
        names |= {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    return names


def test_every_exception_class_lives_in_its_packages_errors_module():
    bases, found = _exception_bases(), []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            if path.name == "errors.py" and path.parent.name == pkg:
                continue
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.ClassDef) and any(
                        (b.id if isinstance(b, ast.Name) else
                         b.attr if isinstance(b, ast.Attribute) else "") in bases
                        for b in node.bases):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}")
    assert found == []


ERRORS = [
    GearError("g"), ConcavePitchCurveError("concave at 12.5 deg"), PointedToothError("p"),
    BoreError("b"),
    ConfigError("planter.design.L1", -3.0, "a number > 0 (mm)"),
    ConfigError.file("seed.toml", "not valid TOML: line 3"),
    ConfigErrors([ConfigError("gears.module", 0, "a number > 0 (mm)"),
                  ConfigError("planter.K", None, "in [1, 3]")]),
    InfeasibleDesign("gamma_min", 95.0, "in (0, 90) deg"), BranchError("changes branch at 3"),
    OutputExistsError("out", "out", "exists: use --force to replace it"),
    DesignFailure("no feasible design"), EnvironmentProblem("/ro/out", "Permission denied"),
    ReadbackError("sun.dxf: 2 outlines"), Terminated(15),
]


@pytest.mark.parametrize("exc", ERRORS, ids=lambda e: type(e).__name__)
def test_every_error_round_trips_through_pickle(exc):
    back = pickle.loads(pickle.dumps(exc))
    assert type(back) is type(exc) and str(back) == str(exc) and back.args == exc.args
    fields = ("key", "value", "allowed", "param", "reason", "path", "cause", "signum")
    for name in fields:
        if hasattr(exc, name):
            assert getattr(back, name) == getattr(exc, name), name
    if isinstance(exc, ConfigError):      # each error it holds (exceptions compare by identity)
        assert [(type(e), str(e), e.key) for e in back.errors] == \
            [(type(e), str(e), e.key) for e in exc.errors]


def test_a_missing_keys_error_keeps_its_text_and_value_marker_through_pickle(tmp_path):
    # the "(missing)" marker and a whole-file error's marker are module constants: they
    # come back as themselves, so the text rebuilt on the other side is the same
    with pytest.raises(ConfigError) as missing:
        Table({}, "planter.design").number("L1")
    back = pickle.loads(pickle.dumps(missing.value))
    assert str(back) == str(missing.value) == "planter.design.L1 = (missing): required"
    assert back.value is missing.value.value
    bad = tmp_path / "bad.toml"
    bad.write_text("a = [", encoding="utf-8")
    with pytest.raises(ConfigError) as whole:
        load_toml(bad)
    back = pickle.loads(pickle.dumps(whole.value))
    assert str(back) == str(whole.value) and str(back).startswith(f"{bad}: not valid TOML")
