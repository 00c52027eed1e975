"""The options several commands share, declared once: -o, --force, --json, --quiet, --poses, --jobs."""
from __future__ import annotations

import contextlib

from export.formats.json import json_text
from export.progress import reporting, stderr_line
from geargen.errors import ConfigError

#: The interference check's coarse poses per cycle, and the processes, a command line may ask for.
POSES_RANGE, JOBS_RANGE = (36, 100000), (1, 256)


def add_config(p, help: str, nargs=None):
    """The positional CONFIG file."""
    p.add_argument("config", metavar="CONFIG", nargs=nargs, help=help)


def add_common(p, *, output: str | None = None, required: bool = True, default=None,
               metavar: str = "OUT", force: str | None = None, json: str | None = None,
               quiet: str | None = None, jobs: bool = False):
    """Add each shared option whose help text is given."""
    if output:
        p.add_argument("-o", "--output", metavar=metavar, required=required and default is None,
                       default=default, help=output)
    if force:
        p.add_argument("--force", action="store_true", help=force)
    if json:
        p.add_argument("--json", action="store_true", help=json)
    if quiet:
        p.add_argument("--quiet", action="store_true", help=quiet)
    if jobs:
        p.add_argument("--jobs", type=int, help="processes (default: the CPU count); same output")
    return p


def add_poses(p, help: str) -> None:
    p.add_argument("--poses", type=int, default=None, help=help)


def checked_poses(args) -> int | None:
    """``--poses`` within :data:`POSES_RANGE` (None: the config's ``[check].poses``)."""
    return _in_range("--poses", args.poses, POSES_RANGE)


def checked_jobs(args) -> int | None:
    """``--jobs`` within :data:`JOBS_RANGE` (None: the CPU count)."""
    return _in_range("--jobs", args.jobs, JOBS_RANGE)


def _in_range(option: str, value, bounds):       # one message for both
    if value is not None and not bounds[0] <= value <= bounds[1]:
        raise ConfigError(option, value, f"an integer in [{bounds[0]}, {bounds[1]}]")
    return value


def progress_lines(quiet: bool):
    """(context, line printer or None): progress lines on stderr unless ``quiet``."""
    if quiet:
        return contextlib.nullcontext(), None
    return reporting(stderr_line), stderr_line


def print_json(data) -> None:
    """One JSON document on stdout, as geargen writes JSON files (:mod:`export.formats.json`)."""
    print(json_text(data), end="")
