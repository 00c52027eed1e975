"""The type checker finds no errors: ``python -m mypy`` (mypy pinned in the test extra,
configured by pyproject's ``[tool.mypy]``) on geargen/, linkage/ and export/, less the
modules named in :data:`NOT_YET_CHECKED`; and every public function of geargen/ and
linkage/ annotated (parameters and return), less :data:`NOT_YET_ANNOTATED`."""
from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["mypy"]


def _mypy(*targets: str) -> str:
    """mypy's report on ``targets`` (the configured ``files`` when none); fails with it."""
    if importlib.util.find_spec("mypy") is None:
        pytest.skip("mypy is not installed (pip install -e '.[test]')")
    run = subprocess.run([sys.executable, "-m", "mypy", *targets], cwd=ROOT,
                         capture_output=True, text=True)
    report = run.stdout + run.stderr
    assert run.returncode == 0, report
    assert report.strip().splitlines()[-1].startswith("Success: no issues found in"), report
    return report


#: Modules whose errors mypy does not report yet (pyproject's ignore_errors overrides):
#: none left (#26 brought the last ones to zero errors).  The set only shrinks.
NOT_YET_CHECKED: set[str] = set()


def test_the_not_yet_checked_modules_are_the_named_ones():
    assert CONFIG["files"] == ["geargen", "linkage", "export"]
    hidden = {m for o in CONFIG.get("overrides", []) if o.get("ignore_errors")
              for m in o["module"]}
    assert hidden == NOT_YET_CHECKED


def test_mypy_finds_no_errors_in_geargen_and_linkage():
    # the strictest set (every public function annotated); export/ imports are not followed
    # from here (nothing below export/ imports it): about 10 s from a cold cache
    print(_mypy("geargen", "linkage"))


@pytest.mark.slow
def test_mypy_finds_no_errors_in_all_configured_packages():
    # geargen/, linkage/ and export/ (163 files): about 35 s from a cold cache
    print(_mypy())


def _sources(target: str) -> list[Path]:
    path = ROOT / target
    return sorted(path.rglob("*.py")) if path.is_dir() else [path]


def _unannotated(path: Path) -> list[str]:
    """The public functions and methods of ``path`` missing a parameter or return annotation."""
    out: list[str] = []

    def visit(body: list[ast.stmt], prefix: str, in_class: bool) -> None:
        for node in body:
            if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                visit(node.body, f"{prefix}{node.name}.", True)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                    and not node.name.startswith("_"):
                a = node.args
                params = a.posonlyargs + a.args + a.kwonlyargs
                static = any(isinstance(d, ast.Name) and d.id == "staticmethod"
                             for d in node.decorator_list)
                if in_class and not static and params:
                    params = params[1:]                         # self, cls
                params += [p for p in (a.vararg, a.kwarg) if p is not None]
                bad = [p.arg for p in params if p.annotation is None]
                bad += ["return"] if node.returns is None else []
                if bad:
                    out.append(f"{path.relative_to(ROOT)}:{node.lineno} {prefix}{node.name}: "
                               + ", ".join(bad))

    visit(ast.parse(path.read_text(encoding="utf-8")).body, "", False)
    return out


#: Modules of geargen/ and linkage/ whose public functions are not all annotated yet (each
#: still has one missing: the set only shrinks).  None left.
NOT_YET_ANNOTATED: set[str] = set()


def test_every_public_function_of_geargen_and_linkage_is_annotated():
    missing: dict[str, list[str]] = {}
    for target in ("geargen", "linkage"):
        for path in _sources(target):
            missing[path.relative_to(ROOT).as_posix()] = _unannotated(path)
    unlisted = [m for name, found in missing.items() if name not in NOT_YET_ANNOTATED
                for m in found]
    assert not unlisted, "\n".join(unlisted)
    done = sorted(name for name in NOT_YET_ANNOTATED if not missing.get(name))
    assert not done, f"annotated now (or gone): take off NOT_YET_ANNOTATED: {done}"
