"""Errors at the edge of the program, each with its own exit code (see ``geargen --help``).

0 clean; 1 a design that fails a check; 2 a user error (:class:`geargen.errors.ConfigError`);
3 an environment error (:class:`EnvironmentProblem`: permission, disk full, a busy or
locked path); 70 an internal bug (the traceback goes to a file); 128 + N a signal.
"""
from __future__ import annotations

import errno
import os
import signal
import tempfile

from geargen.errors import ConfigError

EXIT_OK, EXIT_FAIL, EXIT_USAGE, EXIT_ENVIRONMENT, EXIT_BUG = 0, 1, 2, 3, 70

EXIT_CODES_TEXT = """exit codes:
  0    clean: every check passed
  1    a design that fails a check (interference, a missed requirement, a mesh overlap)
  2    a user error: bad config, option or output path (one line naming the key)
  3    an environment error: permission, disk full, busy or locked path (one line naming it)
  70   an internal bug: one line naming the file that holds the traceback (--debug shows it)
  130  interrupted (Ctrl-C); 143 SIGTERM, 129 SIGHUP: nothing half-written is left behind"""


class OutputExistsError(ConfigError):
    """The output (folder or file) exists and may not be replaced without ``--force``: exit 2."""


class DesignFailure(Exception):
    """The input is valid but the design cannot pass (e.g. no feasible synthesis): exit 1."""


class EnvironmentProblem(Exception):
    """The machine, not the input, stopped the run: one line naming the path and the cause."""

    def __init__(self, path, cause: str):
        self.path, self.cause = str(path), cause
        super().__init__(f"{self.path}: {cause}")

    def __reduce__(self):
        return type(self), (self.path, self.cause)

    @classmethod
    def from_os_error(cls, exc: OSError, path=None) -> "EnvironmentProblem":
        where = path or exc.filename or "(unknown path)"
        cause = exc.strerror or (errno.errorcode.get(exc.errno or 0) if exc.errno else None) \
            or str(exc)
        hint = {errno.EACCES: "; choose a folder you may write to",
                errno.EPERM: "; choose a folder you may write to",
                errno.EROFS: "; choose a writable file system",
                errno.ENOSPC: "; free some space or write elsewhere",
                errno.EDQUOT: "; free some space or write elsewhere",
                errno.EBUSY: "; choose another output path"}.get(exc.errno or 0, "")
        return cls(where, f"{cause}{hint}")


class ReadbackError(ValueError):
    """A gear DXF whose outline cannot be taken for the gear's: the meshes cannot be
    verified on it (``formats/fidelity.py``)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread so every clean-up runs as for Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


#: The SIGTERM/SIGHUP received, if any: library code that catches the raised Terminated
#: and raises something else (pyparsing, inside an import, wraps it in a RuntimeError)
#: must still end the run as that signal, not as a bug.
_received: list[int] = []


def received_signal() -> int | None:
    """The termination signal this process received (None if none)."""
    return _received[0] if _received else None


def install_signal_handlers() -> None:
    """SIGTERM and SIGHUP unwind like Ctrl-C (temporary folders are removed); Ctrl-C
    raises KeyboardInterrupt again (the command line's start-up handler exits quietly)."""

    def handler(signum, frame):
        _received.append(signum)
        raise Terminated(signum)

    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    except (ValueError, OSError):
        pass

    for name in ("SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is not None:
            try:
                signal.signal(sig, handler)
            except (ValueError, OSError):     # not the main thread, or not allowed
                pass


def write_bug_report(text: str) -> str:
    """Write a traceback to a file in the temp folder and return its path."""
    fd, name = tempfile.mkstemp(prefix="geargen-bug-", suffix=".txt")
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)
    return name
