"""``geargen example NAME``: print a ready configuration.

Every key's comment gives the range the validator enforces, filled in from the
validator itself (:mod:`export.pipeline.examples`).
"""
from __future__ import annotations

from export.pipeline.examples import example_names, example_text


def add_parser(sub):
    p = sub.add_parser("example", help="print a ready configuration (planter, picker, ...)")
    p.add_argument("name", metavar="NAME", help="one of: " + ", ".join(example_names()))
    return p


def run(args) -> int:
    print(example_text(args.name), end="")
    return 0
