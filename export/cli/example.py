"""``geargen example NAME``: print a ready configuration.

Every key's comment gives the range the validator enforces, filled in from the
validator itself (:mod:`export.pipeline.examples`).
"""
from __future__ import annotations

from importlib import resources

from geargen.config import ConfigError


def example_names() -> list[str]:
    files = resources.files("export") / "examples"
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml"))


def example_text(name: str) -> str:
    names = example_names()
    if name not in names:
        raise ConfigError("NAME", name, "one of " + ", ".join(names))
    from export.pipeline.examples import render
    template = (resources.files("export") / "examples" / f"{name}.toml").read_text(encoding="utf-8")
    return render(template, source=f"example {name}")


def add_parser(sub):
    p = sub.add_parser("example", help="print a ready configuration (planter, picker, ...)")
    p.add_argument("name", metavar="NAME", help="one of: " + ", ".join(example_names()))
    return p


def run(args) -> int:
    print(example_text(args.name), end="")
    return 0
