"""docs/config.md: every config key the validator reads, what it allows and its default.

Generated, never written by hand: the shipped examples (``export/examples/``) are read by
the validator under :class:`geargen.config.recording_ranges`, which records each key's
allowed text (the same text the examples' comments carry) and the default its reader
passes.  ``geargen example --reference`` prints it; a test fails when docs/config.md is
not what it prints.
"""
from __future__ import annotations

import re
from importlib import resources

from export.config import build_config
from export.pipeline.examples import example_names
from geargen.config import parse_toml, recording_ranges
from geargen.errors import _MISSING

HEADER = """# Configuration reference

Generated from the validator: `geargen example --reference > docs/config.md` (do not edit;
`tests/test_config_docs.py` fails when this file is stale). Every key the validator reads
while it reads the shipped examples, what it allows (the validator's own text, as in the
examples' comments) and its default: *required* where its reader has none (in its
context: a requirement's keys by its kind), *depends on the config* where the readers of
two examples default it differently. `[]` stands for any entry of an array of tables
(`[[...]]`). The examples (`geargen example NAME`): {names}."""

_INDEX = re.compile(r"\[\d+\]")


def _default_text(value) -> str:
    if value is _MISSING:
        return "*required*"
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.10g}"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_default_text(v) for v in value) + "]"
    return str(value)


def recorded_keys() -> dict:
    """Dotted key (array indices as ``[]``) -> (allowed text, default text), in the order
    the validator reads them, the seed example first."""
    names = example_names()
    order = (["seed"] if "seed" in names else []) + [n for n in names if n != "seed"]
    keys: dict = {}
    for name in order:
        text = (resources.files("export") / "examples" / f"{name}.toml").read_text(encoding="utf-8")
        with recording_ranges() as ranges:
            build_config(parse_toml(text, source=f"example {name}"), need="none")
        for key, allowed in ranges.items():
            generic = _INDEX.sub("[]", key)
            default = _default_text(ranges.defaults.get(key, _MISSING))
            if generic not in keys:
                keys[generic] = (allowed, default)
            elif keys[generic][1] != default:
                keys[generic] = (keys[generic][0], "*depends on the config*")
    return keys


def config_reference() -> str:
    """The text of docs/config.md."""
    esc = lambda s: s.replace("|", "\\|")                             # noqa: E731
    sections: dict = {}
    for key, (allowed, default) in recorded_keys().items():
        table = key.rsplit(".", 1)[0] if "." in key else ""
        sections.setdefault(table, []).append((key, allowed, default))
    out = [HEADER.format(names=", ".join(example_names()))]
    for table, rows in sections.items():
        out.append(f"\n## `[{table}]`\n" if table else "\n## top level\n")
        out.append("| key | allowed | default |\n|---|---|---|")
        out += [f"| `{k}` | {esc(a)} | {esc(d)} |" for k, a, d in rows]
    return "\n".join(out) + "\n"
