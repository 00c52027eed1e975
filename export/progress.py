"""Progress lines with an estimate of the time left, on stderr (silent with --quiet).

Long loops call :func:`tick` (``done`` of ``total``); the command line installs a
reporter with :func:`reporting` and nothing is printed without one, so library
callers and ``--quiet`` runs stay silent.  Lines are throttled to one every
``EVERY`` seconds per loop, so a 100000-pose sweep does not flood the terminal.
"""
from __future__ import annotations

import contextlib
import sys
import time

EVERY = 2.0   # s between two lines of one loop

_reporter = None


class Reporter:
    def __init__(self, say):
        self.say = say
        self.loops: dict[str, tuple[float, float]] = {}   # name -> (start, last line)

    def tick(self, what: str, done: int, total: int) -> None:
        now = time.perf_counter()
        start, last = self.loops.setdefault(what, (now, now))
        if done <= 0 or total <= 0:
            return
        if done < total and now - last < EVERY:
            return
        self.loops[what] = (start, now)
        elapsed = now - start
        if done >= total:
            self.loops.pop(what, None)
            if elapsed >= EVERY:
                self.say(f"{what}: done in {elapsed:.0f} s")
            return
        left = elapsed / done * (total - done)
        self.say(f"{what}: {100 * done / total:.0f}% ({done}/{total}), "
                 f"about {eta_text(left)} left")


def eta_text(seconds: float) -> str:
    if seconds < 60:
        return f"{max(seconds, 1):.0f} s"
    return f"{seconds // 60:.0f} min {seconds % 60:02.0f} s"


def tick(what: str, done: int, total: int) -> None:
    """Report ``done`` of ``total`` steps of the loop ``what`` (no-op without a reporter)."""
    if _reporter is not None:
        _reporter.tick(what, done, total)


def active() -> bool:
    return _reporter is not None


@contextlib.contextmanager
def reporting(say=None):
    """Install a reporter (``say`` prints one line; default: stderr) for the ``with`` block."""
    global _reporter
    saved = _reporter
    _reporter = Reporter(say or stderr_line)
    try:
        yield _reporter
    finally:
        _reporter = saved


@contextlib.contextmanager
def silent():
    """No progress lines in the ``with`` block (work done in the background: its lines
    would cut into the foreground's)."""
    global _reporter
    saved, _reporter = _reporter, None
    try:
        yield
    finally:
        _reporter = saved


#: The prefix of every progress line the command line prints.
PREFIX = "geargen: "


def stderr_line(text: str) -> None:
    print(f"{PREFIX}{text}", file=sys.stderr, flush=True)


class PrefixedStream:
    """A text stream that writes each complete line to ``stream`` with :data:`PREFIX` and
    ``label`` in front (a library's own progress prints, e.g. the synthesis' generations,
    get the one prefix of every progress line)."""

    def __init__(self, stream, label: str = ""):
        self.stream, self.head, self.buf = stream, PREFIX + label, ""

    def write(self, text: str) -> int:
        self.buf += text
        *lines, self.buf = self.buf.split("\n")
        for line in lines:
            self.stream.write(f"{self.head}{line}\n")
        return len(text)

    def flush(self) -> None:
        self.stream.flush()


class StageClock:
    """``[k/N] name`` lines for a sequence of stages, with the time left.

    The estimate weights the stages by their usual share of a build (measured on
    the seed case) and scales that by how long the finished stages took on this run.
    Until the finished stages carry :data:`MIN_SHARE` of the weight it says nothing:
    the first, short stages (the interpreter warming up, a cache filling) say little
    of this machine's speed, and a guess from them was off by a factor of four.
    """

    #: Share of the weight the finished stages must carry before an estimate is given.
    MIN_SHARE = 0.3

    def __init__(self, stages: list[tuple[str, float]], say):
        self.names = [n for n, _ in stages]
        self.weights = [w for _, w in stages]
        self.say = say
        self.spent = 0.0            # seconds in the finished stages that carry weight
        self.done_weight = 0.0

    def begin(self, k: int) -> None:
        self.t = time.perf_counter()
        self.say(f"[{k + 1}/{len(self.names)}] {self.names[k]} ...")

    def end(self, k: int) -> None:
        now = time.perf_counter()
        if self.weights[k] > 0:
            self.done_weight += self.weights[k]
            self.spent += now - self.t
        left_w = sum(self.weights[k + 1:])
        tail = ""
        meaningful = self.done_weight >= self.MIN_SHARE * sum(self.weights)
        if left_w > 0 and meaningful and self.spent > 0:
            tail = f"; about {eta_text(self.spent / self.done_weight * left_w)} left"
        self.say(f"[{k + 1}/{len(self.names)}] {self.names[k]} done in {now - self.t:.1f} s{tail}")
