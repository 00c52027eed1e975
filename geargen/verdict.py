"""One verdict: a check with a stable id, its figure and its limit as numbers.

Every check geargen makes, from the planting process in :mod:`linkage` to the files'
read-back in :mod:`export`, is a :class:`Verdict`.  A pipeline script or a sweep asks
``verdict.id == "planting.depth"`` and reads ``figure`` against ``limit``; the
sentence in ``text`` (the report's row, with the figures in it) may change with
every number, the id never does.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

#: A limit: one number, a (low, high) range, or None for a check that has no figure to
#: compare (e.g. "the pot leaves the beak", "distributor phase-locked").
Limit = float | tuple[float, float] | None


@dataclass(frozen=True)
class Verdict:
    """``id``: stable dotted name (``"speed_chain"``, ``"duckbill.pressure_angle"``);
    ``passed``; ``text``: the check as the report states it, with its figures;
    ``figure`` and ``limit``: the judged number and what it was judged against (None
    where the check has no single number); ``unit`` of both; ``why``: what failed, with
    figure and limit, when the text alone does not read as the failure (None: the
    text is read as the failure, :func:`failure_text`)."""
    id: str
    passed: bool
    text: str
    figure: float | None = None
    limit: Limit = None
    unit: str = ""
    why: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "passed", bool(self.passed))   # numpy bools are not JSON

    @property
    def failure(self) -> str:
        """What this verdict says when it fails: its ``why``, or its text as the failure."""
        return self.why or failure_text(self.text)


def all_passed(verdicts: Iterable[Verdict]) -> bool:
    return all(v.passed for v in verdicts)


def duplicate_ids(verdicts: Iterable[Verdict]) -> list[str]:
    """Ids that occur more than once (sorted): a build whose verdicts share an id is a bug."""
    seen: set[str] = set()
    twice: set[str] = set()
    for v in verdicts:
        (twice if v.id in seen else seen).add(v.id)
    return sorted(twice)


#: A check name's comparison and what it reads as when the check failed.
NEGATED = {" >= ": " < ", " <= ": " > ", " > ": " <= ", " < ": " >= ", " = ": " != "}
#: Words by which a check name already says it failed.
FAILURE_WORDS = ("MISSED", "FAIL", "NOT ", "not met")


def failure_text(name: str) -> str:
    """A failed check's name, which states the condition it should have met, read as the
    failure: its one comparison outside brackets negated ("roller-cam Hertz stress 1159 MPa
    <= ... 770 MPa" -> "... 1159 MPa > ... 770 MPa"); a name with none or several (which
    part failed is not known here) gets "not met: " before it; a name that already says
    it failed is kept."""
    if any(w in name for w in FAILURE_WORDS):
        return name
    depth, found = 0, []
    for i, ch in enumerate(name):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif depth == 0:
            found += [(i, op) for op in NEGATED if name.startswith(op, i)]
    if len(found) != 1:
        return f"not met: {name}"
    (i, op), = found
    return name[:i] + NEGATED[op] + name[i + len(op):]
