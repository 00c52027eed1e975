"""JSON as geargen writes it, everywhere: one flag set, so every data file reads the same.

Keys sorted (the bytes do not depend on the order a dict was filled in), two-space
indent, no NaN or infinity (they are not JSON; a non-finite number is a bug upstream),
UTF-8, one trailing newline.
"""
from __future__ import annotations

import json
import math
from pathlib import Path


def json_number(value, digits: int = 6) -> float | None:
    """``value`` rounded to ``digits`` for a JSON file, or None where it is not finite
    (JSON has no NaN or infinity)."""
    value = float(value)
    return round(value, digits) if math.isfinite(value) else None


def json_text(data) -> str:
    """``data`` as geargen's JSON text (what :func:`write_json` writes)."""
    return json.dumps(data, indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_json(path: str | Path, data) -> Path:
    """Write ``data`` to ``path`` as :func:`json_text`; returns the path."""
    path = Path(path)
    path.write_text(json_text(data), encoding="utf-8")
    return path
