"""The ``geargen`` command line.

One module per sub-command, ``export/cli/<name>.py``: ``add_parser(subparsers)`` and
``run(args) -> int`` (argparse, one pipeline call, print); shared options in
:mod:`export.cli.options`; exceptions become exit codes in :mod:`export.cli.edge`.
"""
from __future__ import annotations

from export.startup import install_startup_handlers

install_startup_handlers()        # Ctrl-C while the command line loads: one line, no traceback
import argparse  # noqa: E402  (after the handlers: an import can take a second)
import importlib  # noqa: E402

from export.errors import EXIT_CODES_TEXT, EXIT_USAGE  # noqa: E402
from export.versions import geargen_version  # noqa: E402
from linkage.heap import keep_freed_memory  # noqa: E402

from .edge import run_command  # noqa: E402

#: Sub-command modules, in the order ``geargen --help`` lists them.
COMMANDS = ["build", "analyze", "synth", "gears", "picker", "parts", "assemble", "check", "sweep", "example"]


class _Parser(argparse.ArgumentParser):
    # what --version prints, looked up when asked (importlib.metadata: ~30 ms of start-up)
    version = property(lambda self: f"geargen {geargen_version()}")

    def error(self, message):  # one line, exit 2, like every other user error
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="geargen", description=(
        "Design planetary non-circular gear planting mechanisms and crank-rocker "
        "seedling pickers, and write the files a workshop machines."),
        epilog=EXIT_CODES_TEXT, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version")      # prints parser.version
    parser.add_argument("--debug", action="store_true",
                        help="on an internal error, print the traceback instead of filing it")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        module = importlib.import_module(f"export.cli.{name}")   # a missing command is a bug
        p = module.add_parser(sub)
        line = sub._choices_actions[-1].help or ""
        if not p.description:
            p.description = line[:1].upper() + line[1:] + "."
        p.epilog = EXIT_CODES_TEXT
        p.formatter_class = argparse.RawDescriptionHelpFormatter
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="on an internal error, print the traceback")
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return EXIT_USAGE
    # the command line owns its process: the synthesis's grid temporaries reuse the heap
    # (glibc's malloc thresholds, process-wide; API callers opt in themselves)
    keep_freed_memory()
    return run_command(args)
