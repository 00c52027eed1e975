"""The ``geargen`` command line.

Each sub-command lives in its own module ``export/cmd_<name>.py`` exposing
``add_parser(subparsers)`` and ``run(args) -> int``.  User errors
(:class:`geargen.config.ConfigError`) become one line on stderr and exit code 2,
never a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from geargen.config import ConfigError

#: Sub-command modules, in the order ``geargen --help`` lists them.
COMMANDS = ["build", "analyze", "synth", "gears", "picker", "parts", "assemble", "check", "sweep", "example"]

EXIT_OK, EXIT_FAIL, EXIT_USAGE = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, like every other user error
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="geargen", description=(
        "Design planetary non-circular gear planting mechanisms and crank-rocker "
        "seedling pickers, and write the files a workshop machines."))
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"export.cmd_{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"export.cmd_{name}":
                continue  # capability not built yet
            raise
        p = module.add_parser(sub)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args._run(args) or 0)
    except ConfigError as exc:
        print(f"geargen: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:  # e.g. piped into `head`
        sys.stderr.close()
        return EXIT_OK
    except KeyboardInterrupt:
        print("geargen: interrupted; no output was written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
