"""Reading and validating configuration tables.

Every user error is a :class:`ConfigError` naming the dotted key, the value
found and what is allowed; the command line turns it into one line and exit
code 2.  Layers build their frozen config dataclasses with :class:`Table`,
which also rejects keys it was never asked for (typos must not pass silently).
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Literal, Sequence, TypeVar, overload

_T = TypeVar("_T")

from geargen.errors import _MISSING, ConfigError, ConfigErrors


#: Physical bounds for this machine class (a planter or picker fits in a few metres;
#: a length beyond them is a typo, not a design).  Every length read with a unit of
#: "mm" and no narrower bound is kept inside +-MAX_LENGTH.
MAX_LENGTH = 10000.0            # mm
#: Input limits: a config is a page of text, not a data set.
MAX_CONFIG_BYTES = 1 << 20      # 1 MiB
MAX_NESTING = 8                 # tables/arrays inside each other
MAX_ARRAY = 10000               # items in one array (table CSVs are read separately)
#: Config keys that name files: resolved against the config file's folder.
PATH_KEYS = (("gears", "table"), ("soil", "bin_table"))


class ErrorCollector:
    """Runs independent validation steps and keeps every ConfigError they raise;
    :meth:`raise_any` raises the one error, or :class:`ConfigErrors` for several."""

    def __init__(self):
        self.errors: list[ConfigError] = []

    def run(self, fn: Callable[..., _T], *args: Any, **kwargs: Any) -> _T | None:
        """``fn(*args, **kwargs)``, or None when it raised a ConfigError (kept)."""
        try:
            return fn(*args, **kwargs)
        except ConfigError as exc:
            seen = {str(e) for e in self.errors}      # two readers of one table: one line
            self.errors.extend(e for e in exc.errors if str(e) not in seen)
            return None

    def raise_any(self) -> None:
        if len(self.errors) == 1:
            raise self.errors[0]
        if self.errors:
            raise ConfigErrors(self.errors)


def load_toml(path: str | Path) -> dict:
    """Read a TOML file; unreadable, oversized or malformed files become ConfigError.

    Relative file paths inside (:data:`PATH_KEYS`) are resolved against the
    config file's folder, so a config works from any working folder.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_CONFIG_BYTES + 1)
    except OSError as exc:
        raise ConfigError.file(str(path), f"cannot read the config file ({exc.strerror})") from None
    if len(raw) > MAX_CONFIG_BYTES:
        raise ConfigError.file(str(path), f"larger than {MAX_CONFIG_BYTES // 1024} KiB "
                                          "(a config is a page of settings)")
    data = parse_toml(raw.decode("utf-8", errors="replace"), source=str(path))
    return resolve_paths(data, path.parent)


def resolve_paths(data: dict, base: Path) -> dict:
    """Make the file-path keys of ``data`` relative to ``base`` (in place; returned)."""
    for table, key in PATH_KEYS:
        t = data.get(table)
        if isinstance(t, dict) and isinstance(t.get(key), str) and t[key]:
            p = Path(t[key]).expanduser()
            t[key] = str(p if p.is_absolute() else base / p)
    return data


def parse_toml(text: str, source: str = "config") -> dict:
    """Parse TOML text (a leading UTF-8 byte-order mark is allowed) within the input limits."""
    text = text.removeprefix("\ufeff")      # Notepad writes a BOM; TOML itself forbids it
    if len(text) > MAX_CONFIG_BYTES:
        raise ConfigError.file(source, f"larger than {MAX_CONFIG_BYTES // 1024} KiB")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError.file(source, f"not valid TOML: {exc}") from None
    except RecursionError:
        raise ConfigError.file(source, f"nested deeper than {MAX_NESTING} levels") from None
    check_shape(data, source)
    return data


def check_shape(value: Any, source: str = "config", key: str = "", depth: int = 0) -> None:
    """Refuse nesting deeper than MAX_NESTING and arrays longer than MAX_ARRAY."""
    if depth > MAX_NESTING:
        raise ConfigError.file(source, f"{key or 'a value'} is nested deeper than "
                                       f"{MAX_NESTING} levels")
    if isinstance(value, dict):
        for k, v in value.items():
            check_shape(v, source, f"{key}.{k}" if key else str(k), depth + 1)
    elif isinstance(value, list):
        if len(value) > MAX_ARRAY:
            raise ConfigError(key, f"({len(value)} items)", f"at most {MAX_ARRAY} items")
        for i, v in enumerate(value):
            check_shape(v, source, f"{key}[{i}]", depth + 1)


def read_table_csv(path: str | Path, columns: tuple[str, str] = ("chi", "phi")
                   ) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Two numeric columns of a CSV file (an optional header line naming them).

    Blank lines and lines starting with ``#`` are skipped.  Any other problem is
    a ConfigError naming the file and the line.
    """
    import csv

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError.file(str(path), f"cannot read the CSV table ({exc})") from None
    first, second = [], []
    rows = [(n, r) for n, r in enumerate(csv.reader(text.splitlines()), 1)
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if rows and [c.strip().lower() for c in rows[0][1]] == list(columns):
        rows = rows[1:]
    for n, row in rows:
        try:
            if len(row) != 2:
                raise ValueError
            a, b = (float(c) for c in row)
            if not (math.isfinite(a) and math.isfinite(b)):
                raise ValueError
        except ValueError:
            raise ConfigError.file(str(path), f"line {n}: expected two finite numbers "
                                              f"{columns[0]}, {columns[1]} (deg), got {row!r}") from None
        first.append(a)
        second.append(b)
    if not first:
        raise ConfigError.file(str(path), f"no rows of {columns[0]}, {columns[1]}")
    return tuple(first), tuple(second)


def _range_text(lo, hi, lo_open, hi_open, unit) -> str:
    parts = []
    if lo is not None and hi is not None:
        parts.append(f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}")
    elif lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    elif hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    text = " ".join(parts)
    return f"{text} {unit}".strip() if unit else text


def physical_bounds(lo: float | None, hi: float | None, unit: str
                    ) -> tuple[float | None, float | None]:
    """Lengths (unit "mm...") without a bound get +-MAX_LENGTH: 1e12 mm is not a length."""
    if unit.startswith("mm"):
        if hi is None:
            hi = MAX_LENGTH
        if lo is None:
            lo = -MAX_LENGTH
    return lo, hi


class RecordedRanges(dict):
    """Dotted key (``a.b[2].c``) -> allowed text, and ``defaults``: dotted key -> the
    default the reader used where the key was absent or could have been."""

    def __init__(self):
        super().__init__()
        self.defaults: dict = {}


#: Set by :func:`recording_ranges`.
_RANGES: RecordedRanges | None = None


def record_range(key: str, allowed: str) -> None:
    if _RANGES is not None:
        _RANGES.setdefault(key, allowed)


class recording_ranges:
    """``with recording_ranges() as ranges:`` collects what each validated key allows
    (and its default, ``ranges.defaults``).

    The example configs print these texts, so their comments are the validator's; so
    does docs/config.md (:mod:`export.pipeline.config_docs`).
    """

    def __enter__(self) -> RecordedRanges:
        global _RANGES
        self._saved, _RANGES = _RANGES, RecordedRanges()
        return _RANGES

    def __exit__(self, *exc):
        global _RANGES
        _RANGES = self._saved
        return False


def check_range(key: str, value: float, lo: float | None = None, hi: float | None = None,
                lo_open: bool = False, hi_open: bool = False,
                unit: str = "", what: str = "a number") -> float:
    """Raise ConfigError unless ``value`` is finite and inside the interval (an integer
    is shown as written, not as its float: ``18446744073709551615``, not ``1.84467e+19``)."""
    try:
        ok = math.isfinite(value)
    except OverflowError:                    # an integer beyond any float
        ok = False
    if ok and lo is not None:
        ok = value > lo if lo_open else value >= lo
    if ok and hi is not None:
        ok = value < hi if hi_open else value <= hi
    if not ok:
        rng = _range_text(lo, hi, lo_open, hi_open, unit)
        raise ConfigError(key, value, f"{what} {rng}".strip() if rng else f"a finite {what}")
    return value


@dataclass
class Table:
    """A config table being read, with its dotted path and the keys used.

    Call :meth:`done` at the end so that unknown keys are reported.
    """

    data: dict
    path: str = ""

    def __post_init__(self):
        if not isinstance(self.data, dict):
            raise ConfigError(self.path or "config", self.data, "a table")
        self._used: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default: Any = _MISSING) -> Any:
        self._used.add(name)
        if _RANGES is not None:
            _RANGES.defaults.setdefault(self.key(name), default)
        if name not in self.data:
            if default is _MISSING:
                raise ConfigError(self.key(name), _MISSING, "required")
            return default
        return self.data[name]

    # The checker's view of number/numbers/string: a default of None is the only way to get
    # None back (a missing key without a default raises); integer=True gives an int.
    @overload
    def number(self, name: str, default: None, *, lo: float | None = ..., hi: float | None = ...,
               lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
               integer: Literal[True]) -> int | None: ...
    @overload
    def number(self, name: str, default: None, *, lo: float | None = ..., hi: float | None = ...,
               lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
               integer: Literal[False] = ...) -> float | None: ...
    @overload
    def number(self, name: str, default: float = ..., *, lo: float | None = ...,
               hi: float | None = ..., lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
               integer: Literal[True]) -> int: ...
    @overload
    def number(self, name: str, default: float = ..., *, lo: float | None = ...,
               hi: float | None = ..., lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
               integer: Literal[False] = ...) -> float: ...

    def number(self, name: str, default: Any = _MISSING, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False, hi_open: bool = False,
               unit: str = "", integer: bool = False) -> float | int | None:
        lo, hi = physical_bounds(lo, hi, unit)
        what = "an integer" if integer else "a number"
        record_range(self.key(name), f"{what} {_range_text(lo, hi, lo_open, hi_open, unit)}".strip())
        value = self.raw(name, default)
        if value is None and default is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                integer and not isinstance(value, int)):
            rng = _range_text(lo, hi, lo_open, hi_open, unit)
            hint = ""
            if integer and isinstance(value, float) and math.isfinite(value) and value.is_integer():
                hint = f" (write {int(value)}, without a decimal point)"
            raise ConfigError(self.key(name), value, f"{what} {rng}".strip() + hint)
        check_range(self.key(name), value, lo, hi, lo_open, hi_open, unit, what)
        return int(value) if integer else float(value)

    def boolean(self, name: str, default: Any = _MISSING) -> bool:
        record_range(self.key(name), "true or false")
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise ConfigError(self.key(name), value, "true or false")
        return value

    @overload
    def string(self, name: str, default: None, *,
               choices: Sequence[str] | None = ...) -> str | None: ...
    @overload
    def string(self, name: str, default: str = ..., *,
               choices: Sequence[str] | None = ...) -> str: ...

    def string(self, name: str, default: Any = _MISSING, *,
               choices: Sequence[str] | None = None) -> str | None:
        if choices:
            record_range(self.key(name), "one of " + ", ".join(f'"{c}"' for c in choices))
        value = self.raw(name, default)
        if value is None and default is None:
            return None
        if not isinstance(value, str) or (choices is not None and value not in choices):
            allowed = "one of " + ", ".join(f'"{c}"' for c in choices) if choices else "a string"
            raise ConfigError(self.key(name), value, allowed)
        return value

    @overload
    def numbers(self, name: str, default: None, *, length: Literal[2],
                min_length: int = ..., lo: float | None = ..., hi: float | None = ...,
                lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
                increasing: bool = ...) -> tuple[float, float] | None: ...
    @overload
    def numbers(self, name: str, default: Sequence[float] = ..., *, length: Literal[2],
                min_length: int = ..., lo: float | None = ..., hi: float | None = ...,
                lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
                increasing: bool = ...) -> tuple[float, float]: ...
    @overload
    def numbers(self, name: str, default: None, *, length: int | None = ...,
                min_length: int = ..., lo: float | None = ..., hi: float | None = ...,
                lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
                increasing: bool = ...) -> tuple[float, ...] | None: ...
    @overload
    def numbers(self, name: str, default: Sequence[float] = ..., *, length: int | None = ...,
                min_length: int = ..., lo: float | None = ..., hi: float | None = ...,
                lo_open: bool = ..., hi_open: bool = ..., unit: str = ...,
                increasing: bool = ...) -> tuple[float, ...]: ...

    def numbers(self, name: str, default: Any = _MISSING, *, length: int | None = None,
                min_length: int = 0, lo: float | None = None, hi: float | None = None,
                lo_open: bool = False, hi_open: bool = False,
                unit: str = "", increasing: bool = False) -> tuple[float, ...] | None:
        # (length=2 gives a pair, typed as one for the checker)
        """A list of numbers, optionally of fixed length, bounded, strictly increasing."""
        lo, hi = physical_bounds(lo, hi, unit)
        rng = _range_text(lo, hi, lo_open, hi_open, unit)
        record_range(self.key(name), f"numbers {rng}".strip())
        value = self.raw(name, default)
        if value is None and default is None:
            return None
        shape = f"{length} numbers" if length is not None else (
            f"a list of at least {min_length} numbers" if min_length > 1 else "a list of numbers")
        allowed = f"{shape} {rng}".strip()
        if increasing:
            allowed += ", strictly increasing"
        if not isinstance(value, (list, tuple)) or any(
                isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
            raise ConfigError(self.key(name), value, allowed)
        if (length is not None and len(value) != length) or len(value) < min_length:
            raise ConfigError(self.key(name), value, allowed)
        for i, v in enumerate(value):
            check_range(f"{self.key(name)}[{i}]", v, lo, hi, lo_open, hi_open, unit)
        if increasing:
            for i in range(1, len(value)):
                if not value[i] > value[i - 1]:
                    raise ConfigError(self.key(name), list(value), allowed)
        return tuple(float(v) for v in value)

    def table(self, name: str, required: bool = False) -> "Table":
        if required and name not in self.data:
            raise ConfigError(self.key(name), _MISSING, "a table (required)")
        return Table(self.raw(name, {}), self.key(name))

    def tables(self, name: str) -> list["Table"]:
        """An array of tables (``[[name]]``)."""
        value = self.raw(name, [])
        if not isinstance(value, list) or any(not isinstance(v, dict) for v in value):
            raise ConfigError(self.key(name), value, "an array of tables ([[...]])")
        return [Table(v, f"{self.key(name)}[{i}]") for i, v in enumerate(value)]

    def done(self, also_allowed: Iterable[str] = ()) -> None:
        """Reject keys that were never read."""
        unknown = sorted(set(self.data) - self._used - set(also_allowed))
        if unknown:
            known = sorted(self._used | set(also_allowed))
            raise ConfigError(self.key(unknown[0]), self.data[unknown[0]],
                              "unknown key; known keys here: " + ", ".join(known))
