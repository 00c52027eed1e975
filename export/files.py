"""Writing an output folder all at once.

Outputs are built in a hidden temporary folder beside the target and moved into
place only when complete, so an interrupted or failed run never leaves a
half-written target behind.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from geargen.config import ConfigError


@contextlib.contextmanager
def atomic_output_dir(target: str | Path, force: bool = False):
    """Yield a temporary folder; on success it replaces ``target``.

    Raises ConfigError if ``target`` exists, is not empty and ``force`` is false.
    """
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise ConfigError("output", str(target), "a folder path (a file of that name exists)")
    if target.is_dir() and any(target.iterdir()) and not force:
        raise ConfigError("output", str(target), "an empty or new folder (use --force to replace it)")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old-{os.getpid()}")
        target.rename(old)
    tmp.rename(target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def atomic_output_file(target: str | Path):
    """Yield a temporary file path in the target's folder; renamed on success."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{target.name}.partial-", dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, target)
