"""The README's whole floor order, read from the README and checked on every import (issue 26).

The README ("Layout") gives the floors top to bottom, ``cli`` → ... → ``geargen``, and the
leaves any room of ``export`` may import. Every module of ``geargen/``, ``linkage/`` and
``export/`` must sit in a room the README names, and every import in it (top-level or inside a
function, absolute or relative) must point to its own floor or one below; a leaf imports no
other room of ``export``; ``geargen`` and ``linkage`` import nothing of ``export``. The order is
parsed from the README's text, so the README cannot say one thing while the code does another.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
PACKAGES = ("export", "geargen", "linkage")


def documented_floors() -> tuple[list[list[str]], list[str]]:
    """(floors top to bottom, each a list of room names; the leaves) as the README states them."""
    text = README.read_text(encoding="utf-8")
    m = re.search(r"Imports point down only, floor by floor:\n\n(.+?)\n\n(.+?) are leaves", text,
                  flags=re.S)
    assert m, "README's Layout section lost its floor line"
    floors = [re.findall(r"`([^`]+)`", part) for part in m.group(1).split("→")]
    leaves = re.findall(r"`([^`]+)`", m.group(2))
    return floors, leaves


def room(module: str) -> str | None:
    """The room of a dotted module name: ``geargen``, ``linkage``, or ``export``'s first part
    (``formats/json.py`` for the JSON policy, a leaf inside ``formats``); None outside."""
    parts = module.split(".")
    if parts[0] in ("geargen", "linkage"):
        return parts[0]
    if parts[0] != "export" or len(parts) == 1:
        return None
    if parts[1:3] == ["formats", "json"]:
        return "formats/json.py"
    return parts[1]


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    names = list(rel.parts)
    return ".".join(names[:-1] if names[-1] == "__init__" else names)


def imports_of(path: Path) -> set[str]:
    """Every module ``path`` imports anywhere in its body, relative imports resolved; for
    ``from X import y`` both X and X.y (y may be a module: ``from export import workers``)."""
    mod = _module_name(path)
    package = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package[:len(package) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            out |= {f"{base}.{a.name}" for a in node.names}
            if node.module or node.level == 0:
                out.add(base)
    return out


def violations(edges: set[tuple[str, str]], floors: list[list[str]],
               leaves: list[str]) -> list[str]:
    """Each (importing room, imported room) pair the floor order forbids, as text."""
    level = {name: i for i, floor in enumerate(floors) for name in floor}
    bad = []
    for src, dst in sorted(edges):
        if src == dst:
            continue
        if src in ("geargen", "linkage") and dst not in ("geargen", "linkage"):
            bad.append(f"{src} imports export's {dst}")
        elif dst in leaves:
            continue
        elif src in leaves:
            if dst not in ("geargen", "linkage"):
                bad.append(f"leaf {src} imports {dst}")
        elif level[dst] < level[src]:
            bad.append(f"{src} (floor {level[src] + 1}) imports {dst} (floor {level[dst] + 1}), "
                       "which is above it")
    return bad


def test_every_import_points_down_the_readme_s_floors():
    floors, leaves = documented_floors()
    names = [n for floor in floors for n in floor] + leaves
    assert len(floors) >= 6 and all(floors) and len(names) == len(set(names)), (floors, leaves)
    assert floors[0] == ["cli"] and floors[-1] == ["geargen"]
    known = set(names)
    edges: set[tuple[str, str]] = set()
    unplaced = set()
    files = [p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))]
    assert len(files) > 150
    for path in files:
        src = room(_module_name(path))
        if src is None:                  # export/__init__.py: the package itself, empty
            assert path == ROOT / "export" / "__init__.py"
            assert not imports_of(path)
            continue
        if src not in known:
            unplaced.add(src)
            continue
        for target in imports_of(path):
            dst = room(target)
            if dst is not None:
                assert dst in known, f"{path.relative_to(ROOT)} imports {target}: not in the README"
                edges.add((src, dst))
    assert not unplaced, f"rooms the README's floor order does not place: {sorted(unplaced)}"
    assert len(edges) > 40
    bad = violations(edges, floors, leaves)
    assert not bad, bad
    # the checker itself catches an upward import, a leaf reaching up and export in linkage
    assert violations({("linkage", "geargen"), ("report", "formats"), ("cli", "geargen")},
                      floors, leaves) == []
    assert len(violations({("parts", "pipeline"), ("geargen", "linkage"), ("progress", "parts"),
                           ("linkage", "errors")}, floors, leaves)) == 4
