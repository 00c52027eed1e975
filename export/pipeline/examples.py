"""The example configs, with every key's allowed range taken from the validator itself.

The files in ``export/examples/`` are templates: ``{range}`` in a key's comment
(and any key line without a comment) is filled with the text the validator
records for that key while it reads the example (``geargen.config.recording_ranges``),
so a comment can never allow what the validator refuses.
"""
from __future__ import annotations

import re
from importlib import resources

from export.config import build_config
from geargen.config import parse_toml, recording_ranges
from geargen.errors import ConfigError

_HEADER = re.compile(r"^\s*(#\s*)?(\[\[?)\s*([A-Za-z0-9_.]+)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^(#\s*)?([A-Za-z_][A-Za-z0-9_]*)\s*=\s*[^#]*")


def validator_ranges(template: str, source: str = "example") -> dict:
    """Dotted key -> allowed text, as the validator reads the example's config."""
    data = parse_toml(template, source=source)
    with recording_ranges() as ranges:
        build_config(data, need="none")
    return dict(ranges)


def key_lines(template: str):
    """(line number, dotted key, commented out) of every key line of a template.

    A ``[[table]]`` header starts a new array entry: its keys are ``table[i].key``.
    Commented-out table headers (``# [gears.table]``) are skipped with their
    commented-out keys.
    """
    table, skip = "", False
    counts: dict[str, int] = {}                 # entries of each [[table]] seen so far
    for n, line in enumerate(template.splitlines()):
        h = _HEADER.match(line)
        if h and (h.group(1) is None or h.group(3).count(".") or h.group(2) == "[["):
            if h.group(1):
                skip = True
                continue
            skip = False
            name = h.group(3)
            if h.group(2) == "[[":
                counts[name] = counts.get(name, -1) + 1
                table = f"{name}[{counts[name]}]"
            else:
                table = name
            continue
        m = _KEY.match(line)
        if m and not (skip and m.group(1)):      # active keys still belong to ``table``
            yield n, f"{table}.{m.group(2)}" if table else m.group(2), m.group(1) is not None


def render(template: str, source: str = "example") -> str:
    """Fill every ``{range}`` (and every comment-less key line) from the validator."""
    ranges = validator_ranges(template, source)
    lines = template.splitlines()
    for n, key, _ in key_lines(template):
        if key not in ranges:
            if "{range}" in lines[n]:
                raise KeyError(f"{source}: {key} has {{range}} but the validator reads no such key")
            continue
        allowed = ranges[key]
        if "{range}" in lines[n]:
            lines[n] = lines[n].replace("{range}", allowed)
        elif "#" not in lines[n][1:]:
            lines[n] = f"{lines[n].rstrip():<34s}# {allowed}"
        else:
            raise KeyError(f"{source}: {key} has a comment without {{range}}")
    return "\n".join(lines) + "\n"


def example_names() -> list[str]:
    """The names ``geargen example`` knows (the templates in ``export/examples/``)."""
    files = resources.files("export") / "examples"
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml"))


def example_text(name: str) -> str:
    """The example config ``name``, every range filled in from the validator."""
    names = example_names()
    if name not in names:
        raise ConfigError("NAME", name, "one of " + ", ".join(names))
    template = (resources.files("export") / "examples" / f"{name}.toml").read_text(encoding="utf-8")
    return render(template, source=f"example {name}")
