"""The ``geargen`` command line.

Each sub-command lives in its own module ``export/cli/<name>.py`` exposing
``add_parser(subparsers)`` and ``run(args) -> int``: argparse, one pipeline call,
print.  The options several commands share are :mod:`export.cli.options`.  Every way a run can end is
one exit code and at most one line on stderr, never a traceback (see
:mod:`export.errors`): user errors (:class:`geargen.config.ConfigError`) exit 2,
environment errors (permission, disk full, a locked path) exit 3, internal bugs
exit 70 with the traceback in a file (``--debug`` prints it instead).
"""
from __future__ import annotations

import argparse
import importlib
import signal
import sys
import traceback
from importlib import metadata

from geargen.config import ConfigError
from export.errors import (EXIT_BUG, EXIT_CODES_TEXT, EXIT_ENVIRONMENT, EXIT_FAIL, EXIT_OK,
                           EXIT_USAGE, DesignFailure, EnvironmentProblem, Terminated,
                           install_signal_handlers, write_bug_report)

#: Sub-command modules, in the order ``geargen --help`` lists them.
COMMANDS = ["build", "analyze", "synth", "gears", "picker", "parts", "assemble", "check", "sweep", "example"]

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_FAIL", "EXIT_USAGE", "EXIT_ENVIRONMENT",
           "EXIT_BUG"]


def version() -> str:
    try:
        return metadata.version("geargen")
    except metadata.PackageNotFoundError:  # not installed (a bare checkout on PYTHONPATH)
        return "0.1.0"


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, like every other user error
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="geargen", description=(
        "Design planetary non-circular gear planting mechanisms and crank-rocker "
        "seedling pickers, and write the files a workshop machines."),
        epilog=EXIT_CODES_TEXT, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"geargen {version()}")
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


def _say(text: str) -> None:
    print(f"geargen: {text}", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return EXIT_USAGE
    install_signal_handlers()
    try:
        return int(args._run(args) or 0)
    except ConfigError as exc:
        _say(f"error: {exc}")
        return EXIT_USAGE
    except DesignFailure as exc:
        _say(f"design fails: {exc}")
        return EXIT_FAIL
    except EnvironmentProblem as exc:
        _say(f"error: {exc}")
        return EXIT_ENVIRONMENT
    except BrokenPipeError:  # e.g. piped into `head`
        sys.stderr.close()
        return EXIT_OK
    except OSError as exc:   # permission, disk full, busy path ... (not an input error)
        _say(f"error: {EnvironmentProblem.from_os_error(exc)}")
        return EXIT_ENVIRONMENT
    except Terminated as exc:
        _say(f"stopped by {signal.Signals(exc.signum).name}; no output was written")
        return 128 + exc.signum
    except KeyboardInterrupt:
        _say("interrupted; no output was written")
        return 130
    except Exception as exc:  # a bug: one line here, the traceback in a file
        text = traceback.format_exc()
        if getattr(args, "debug", False):
            sys.stderr.write(text)
            return EXIT_BUG
        try:
            where = f"the traceback is in {write_bug_report(text)}"
        except OSError:
            where = "run again with --debug to see the traceback"
        _say(f"internal error (a bug in geargen, please report it): "
             f"{type(exc).__name__}: {str(exc).splitlines()[0][:200] if str(exc) else ''}; "
             f"{where}")
        return EXIT_BUG


