"""Writing an output folder all at once.

Outputs are built in a hidden temporary folder beside the target and moved into
place only when complete, so an interrupted or failed run never leaves a
half-written target behind.  The target is checked before any work starts
(a usable name, not the working folder or one above it, writable, the --force
rule) and locked while it is written, so a second writer fails at once.
"""
from __future__ import annotations

import contextlib
import errno
import os
import shutil
import tempfile
from pathlib import Path

from geargen.errors import ConfigError
from export.errors import EnvironmentProblem, OutputExistsError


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


def _refuse_special(target: Path, what: str) -> None:
    """``-o .``, ``-o ..``, ``-o /``: replacing the working folder (or one above it) is refused."""
    if target.name in ("", ".", ".."):
        raise ConfigError("output", str(target), f"a {what} name (not ., .. or a root); "
                                                 f"e.g. -o out")
    try:
        resolved, cwd = target.resolve(), Path.cwd().resolve()
    except OSError as exc:
        raise EnvironmentProblem.from_os_error(exc, target) from None
    if resolved == cwd or resolved in cwd.parents:
        raise ConfigError("output", str(target), f"a {what} that does not hold the working "
                                                 "folder (it would be replaced); e.g. -o out")


def _writable_tree(folder: Path) -> None:
    """Every folder inside ``folder`` must be writable, or replacing it would fail halfway."""
    for root, dirs, _ in os.walk(folder):
        if not os.access(root, os.W_OK | os.X_OK):
            raise EnvironmentProblem(root, "permission denied (it cannot be replaced)")


def _make_parent(target: Path) -> None:
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise ConfigError("output", str(target), "a path whose parent is a folder") from None
    except OSError as exc:
        raise EnvironmentProblem.from_os_error(exc, target.parent) from None
    if not os.access(target.parent, os.W_OK | os.X_OK):
        raise EnvironmentProblem(target.parent, "permission denied (cannot write there)")


def resolve_link(target: Path) -> Path:
    """A symbolic link given as the output is followed to its target (the lock, the
    --force rule and the replacement are on the real folder; the link stays a link)."""
    if not target.is_symlink():
        return target
    real = Path(os.path.realpath(target))
    if real.is_symlink() or (real.exists() and not real.is_dir()):
        raise ConfigError("output", str(target), f"a folder or a link to one (it links to {real})")
    return real


def check_output_dir(target: str | Path, force: bool = False, replaceable=None) -> Path:
    """Refuse a bad output folder before any work: exit 2 (user) or 3 (environment).

    ``replaceable(target)``: True when a non-empty ``target`` may be replaced without
    ``force`` (an earlier output of ours), else False or the reason (a str naming the
    foreign or edited file), which the refusal repeats.  A symbolic link is resolved
    first (:func:`resolve_link`); the returned path is the real folder.
    """
    target = resolve_link(Path(target))
    _refuse_special(target, "folder")
    if target.exists() and not target.is_dir():
        raise ConfigError("output", str(target), "a folder path (a file of that name exists)")
    if target.is_dir():
        try:
            nonempty = any(target.iterdir())
        except OSError as exc:
            raise EnvironmentProblem.from_os_error(exc, target) from None
        verdict = replaceable(target) if nonempty and not force and replaceable else None
        if nonempty and not force and verdict is not True:
            what = "an empty or new folder" + (
                ", or an unchanged earlier package" if replaceable else "") + (
                f" ({verdict})" if isinstance(verdict, str) else "")
            raise OutputExistsError("output", str(target), f"{what} (use --force to replace it)")
        _writable_tree(target)
    _make_parent(target)
    return target


def check_output_file(target: str | Path, force: bool = True) -> Path:
    """The same rules for a file output: an existing file is replaced only with ``force``."""
    target = Path(target)
    _refuse_special(target, "file")
    if target.is_dir():
        raise ConfigError("output", str(target), "a file path (a folder of that name exists)")
    if target.exists() and not force:
        raise OutputExistsError("output", str(target), "a new file (use --force to replace it)")
    _make_parent(target)
    return target


class OutputLock:
    """An exclusive lock on ``.NAME.lock`` beside the target, held while it is written.

    A second writer of the same target fails at once (EnvironmentProblem, exit 3)
    instead of silently overwriting the first one's results.
    """

    def __init__(self, target: Path):
        self.target = Path(target)
        self.path = self.target.with_name(f".{self.target.name}.lock")
        self.fd: int | None = None

    def acquire(self) -> "OutputLock":
        import fcntl          # POSIX only: imported where the lock is taken
        for _ in range(20):
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise EnvironmentProblem.from_os_error(exc, self.path) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise EnvironmentProblem(self.target, "locked: another geargen run is "
                                             "writing it; wait for it or choose another "
                                             "output") from None
                raise EnvironmentProblem.from_os_error(exc, self.path) from None
            # the previous holder may have removed the file between our open and lock
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self.fd = fd
                return self
            os.close(fd)
        raise EnvironmentProblem(self.path, "cannot take the lock (it keeps being replaced)")

    def release(self) -> None:
        if self.fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.path)       # while still holding it (see acquire)
            os.close(self.fd)
            self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
        return False


@contextlib.contextmanager
def atomic_output_dir(target: str | Path, force: bool = False, replaceable=None):
    """Yield a temporary folder; on success it replaces ``target``.

    Raises ConfigError if ``target`` exists, is not empty and neither ``force``
    is set nor ``replaceable(target)`` says it is an earlier output of ours;
    EnvironmentProblem if it cannot be written or another run holds its lock.
    """
    target = check_output_dir(target, force, replaceable)
    with OutputLock(target):
        remove_stale_partials(target)
        try:
            tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-{os.getpid()}-",
                                        dir=target.parent))
        except OSError as exc:
            raise EnvironmentProblem.from_os_error(exc, target.parent) from None
        try:
            try:
                yield tmp
            except OSError as exc:        # disk full, quota ...: name the output if the OS did not
                if isinstance(exc, BrokenPipeError):
                    raise
                raise EnvironmentProblem.from_os_error(exc, exc.filename or target) from None
            _usual_permissions(tmp, directory=True)
            old = None
            if target.exists():
                old = target.with_name(f".{target.name}.old-{os.getpid()}")
                target.rename(old)
            try:
                tmp.rename(target)
            except BaseException:
                if old is not None:
                    old.rename(target)           # put the previous package back
                raise
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        if old is not None:
            problems = []
            shutil.rmtree(old, onerror=lambda f, p, e: problems.append((p, e[1])))
            if problems:
                p, e = problems[0]
                raise EnvironmentProblem(p, f"the new output is in place but the previous one "
                                            f"could not be removed from {old} ({e})")


@contextlib.contextmanager
def atomic_output_file(target: str | Path, force: bool = True):
    """Yield a temporary file path in the target's folder; renamed on success.

    With ``force`` False an existing file is refused (the folders' --force rule).
    """
    target = check_output_file(target, force)
    with OutputLock(target):
        if target.exists() and not force:
            raise OutputExistsError("output", str(target), "a new file (use --force to replace it)")
        try:
            fd, name = tempfile.mkstemp(prefix=f".{target.name}.partial-", dir=target.parent)
        except OSError as exc:
            raise EnvironmentProblem.from_os_error(exc, target.parent) from None
        os.close(fd)
        tmp = Path(name)
        try:
            try:
                yield tmp
            except OSError as exc:
                if isinstance(exc, BrokenPipeError):
                    raise
                raise EnvironmentProblem.from_os_error(exc, exc.filename or target) from None
            _usual_permissions(tmp, directory=False)
            os.replace(tmp, target)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
