"""A small TOML writer for geargen's own configs (tables, arrays of tables, scalars, lists).

Floats are written with ``repr`` so they read back bit for bit.
"""
from __future__ import annotations

import math


def _scalar(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError("TOML has no portable NaN/inf for configs")
        text = repr(v)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_scalar(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _emit(table: dict, path: list[str], lines: list[str], header: str | None) -> None:
    simple = [(k, v) for k, v in table.items() if not isinstance(v, dict) and not _is_table_array(v)]
    if header is not None and (simple or not table):
        lines.append(header)
    for k, v in simple:
        lines.append(f"{_key(k)} = {_scalar(v)}")
    if simple and header is not None:
        lines.append("")
    for k, v in table.items():
        if isinstance(v, dict):
            sub = path + [k]
            _emit(v, sub, lines, "[" + ".".join(_key(p) for p in sub) + "]")
        elif _is_table_array(v):
            sub = path + [k]
            for item in v:
                lines.append("[[" + ".".join(_key(p) for p in sub) + "]]")
                inner = {kk: vv for kk, vv in item.items()}
                for kk, vv in inner.items():
                    if isinstance(vv, dict) or _is_table_array(vv):
                        raise TypeError("nested tables inside arrays of tables are not supported")
                    lines.append(f"{_key(kk)} = {_scalar(vv)}")
                lines.append("")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else _scalar(k)


def dumps(config: dict, comment: str = "") -> str:
    """TOML text for ``config``; ``comment`` lines go on top."""
    lines = [f"# {c}" if c else "#" for c in comment.splitlines()]
    if lines:
        lines.append("")
    _emit(config, [], lines, None)
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"
