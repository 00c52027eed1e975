"""The edge of the program: every way a command can end becomes one exit code and at most
one line on stderr (see :mod:`export.errors`); nothing is swallowed, a bug is filed."""
from __future__ import annotations

import signal
import sys
import traceback

from export.errors import (EXIT_BUG, EXIT_ENVIRONMENT, EXIT_FAIL, EXIT_OK, EXIT_USAGE,
                           DesignFailure, EnvironmentProblem,
                           install_signal_handlers, received_signal, write_bug_report)
from geargen.errors import ConfigError


def _say(text: str) -> None:
    print(f"geargen: {text}", file=sys.stderr, flush=True)


def run_command(args) -> int:
    """Run ``args._run(args)`` and map what it raises to its exit code."""
    install_signal_handlers()
    try:
        return int(args._run(args) or 0)
    except ConfigError as exc:
        for error in exc.errors:                          # every error found, one line each
            _say(f"error: {error}")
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
    except KeyboardInterrupt as exc:         # Ctrl-C, or SIGTERM/SIGHUP (Terminated)
        return _stopped(getattr(exc, "signum", signal.SIGINT), getattr(exc, "kept", None))
    except Exception as exc:  # a bug: one line here, the traceback in a file
        signum = received_signal()
        if signum is not None:               # our Terminated, re-raised as something else
            return _stopped(signum)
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


def _stopped(signum: int, kept: str | None = None) -> int:
    """One line: what stopped the command and what it leaves (``kept``, e.g. a sweep's
    finished cases; else nothing was written)."""
    what = "interrupted" if signum == signal.SIGINT else f"stopped by {signal.Signals(signum).name}"
    _say(f"{what}; {kept or 'no output was written'}")
    return 128 + signum
