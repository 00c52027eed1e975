"""One home per name: geargen's code imports every name of geargen, linkage and export from
the module that defines it, not from another module that imports it in turn (a re-export
is a second place for one thing; a package's ``__init__`` that gathers its modules' public
names is the one exception). Read from the sources with ast."""
from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("geargen", "linkage", "export")


def module_file(module: str, root: Path = ROOT) -> Path | None:
    p = root.joinpath(*module.split("."))
    for f in (p.with_suffix(".py"), p / "__init__.py"):
        if f.exists():
            return f
    return None


@cache
def defined(path: Path) -> frozenset[str]:
    """Names a module binds itself at its top level (defs, classes, assignments, also under
    an if or a try), not the names it imports."""
    names: set[str] = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        for n in ast.walk(node) if isinstance(node, (ast.If, ast.Try)) else [node]:
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.add(n.name)
            elif isinstance(n, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
                targets = n.targets if isinstance(n, ast.Assign) else [n.target]
                names.update(x.id for t in targets for x in ast.walk(t) if isinstance(x, ast.Name))
    return frozenset(names)


def absolute(node: ast.ImportFrom, path: Path) -> str | None:
    """The dotted module a from-import of the file at ``path`` (relative to the root) names,
    a relative one (``from .rail import x``) resolved against the file's package."""
    if node.level == 0:
        return node.module
    package = list(path.with_suffix("").parts)[:-1]      # a module's, or an __init__'s own
    base = package[:len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else [])) or None


def second_hand_imports(root: Path = ROOT, packages: tuple[str, ...] = PACKAGES) -> list[str]:
    bad = []
    for package in packages:
        for f in sorted((root / package).rglob("*.py")):
            for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
                if not isinstance(node, ast.ImportFrom):
                    continue
                module = absolute(node, f.relative_to(root))
                if not (module and module.split(".")[0] in packages):
                    continue
                source = module_file(module, root)
                if source is None or source.name == "__init__.py":
                    continue
                for alias in node.names:
                    if alias.name not in defined(source) and \
                            module_file(f"{module}.{alias.name}", root) is None:
                        bad.append(f"{f.relative_to(root).as_posix()}:{node.lineno}: "
                                   f"{alias.name} from {module}")
    return bad


def test_every_name_is_imported_from_its_home():
    assert second_hand_imports() == []


def test_the_rule_finds_a_re_export_and_passes_the_home_and_a_package(tmp_path):
    """Absolute and relative imports alike."""
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from pkg.home import X\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "home.py").write_text("if True:\n    X = 1\ndef f():\n    pass\n")
    (pkg / "middle.py").write_text("from pkg.home import X, f\n")          # its own use
    (pkg / "user.py").write_text("from pkg.home import X\nfrom pkg import X as Y\n"
                                 "from pkg import sub\nfrom pkg.middle import f\n")
    (pkg / "sub" / "near.py").write_text("from ..home import f\nfrom ..middle import X\n"
                                         "from . import near\n")
    assert second_hand_imports(tmp_path, ("pkg",)) == ["pkg/sub/near.py:2: X from pkg.middle",
                                                       "pkg/user.py:4: f from pkg.middle"]
