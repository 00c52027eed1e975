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


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _usual_permissions(path: Path, directory: bool) -> None:
    """mkstemp/mkdtemp create private (0600/0700) entries; give outputs the usual mode."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_partials(target: Path) -> None:
    """Delete temporary folders a killed run left beside ``target`` (their process is gone)."""
    for p in target.parent.glob(f".{target.name}.partial-*"):
        try:
            pid = int(p.name.rsplit(".partial-", 1)[1].split("-", 1)[0])
        except ValueError:
            continue
        if p.is_dir() and not _alive(pid):
            shutil.rmtree(p, ignore_errors=True)


@contextlib.contextmanager
def atomic_output_dir(target: str | Path, force: bool = False, replaceable=None):
    """Yield a temporary folder; on success it replaces ``target``.

    Raises ConfigError if ``target`` exists, is not empty and neither ``force``
    is set nor ``replaceable(target)`` says it is an earlier output of ours.
    """
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise ConfigError("output", str(target), "a folder path (a file of that name exists)")
    if target.is_dir() and any(target.iterdir()) and not force and not (
            replaceable is not None and replaceable(target)):
        raise ConfigError("output", str(target), "an empty or new folder (use --force to replace it)")
    target.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_partials(target)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-{os.getpid()}-", dir=target.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _usual_permissions(tmp, directory=True)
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
    _usual_permissions(tmp, directory=False)
    os.replace(tmp, target)
