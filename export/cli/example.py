"""``geargen example NAME``: print a ready configuration; ``--reference``: every key's
reference (docs/config.md).

Every key's comment gives the range the validator enforces, filled in from the
validator itself (:mod:`export.pipeline.examples`, :mod:`export.pipeline.config_docs`).
"""
from __future__ import annotations

from export.pipeline.examples import example_names, example_text


def add_parser(sub):
    p = sub.add_parser("example", help="print a ready configuration (planter, picker, ...)")
    p.add_argument("name", metavar="NAME", nargs="?",
                   help="one of: " + ", ".join(example_names()))
    p.add_argument("--reference", action="store_true",
                   help="print every config key, what it allows and its default (docs/config.md)")
    return p


def run(args) -> int:
    if args.reference:
        from export.pipeline.config_docs import config_reference
        print(config_reference(), end="")
        return 0
    print(example_text(args.name), end="")
    return 0
