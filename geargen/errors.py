"""geargen's errors: one module, one tree (each is a ValueError, as they were before).

The gear errors (:class:`GearError` and its kinds) and the configuration's user errors
(:class:`ConfigError`, :class:`ConfigErrors`: exit code 2).  The command line maps each
to a one-line user error naming the key to change (``export/cli``); nothing is
classified by its message.  Every error survives pickling (a forked ``--jobs`` worker
or a Dask worker hands it back to the parent as it was raised).
"""
from __future__ import annotations

from typing import Any


class _Sentinel:
    """A marker value that pickles as itself (by its module-level name)."""

    def __init__(self, name: str):
        self._name = name

    def __repr__(self) -> str:
        return self._name

    def __reduce__(self) -> str:
        return self._name


#: A key with no value in the config (a value shown as "(missing)").
_MISSING = _Sentinel("_MISSING")
#: The "value" of an error about a whole file (no "= value" in its text).
_WHOLE_FILE = _Sentinel("_WHOLE_FILE")


class GearError(ValueError):
    """A gear that cannot be made from the given inputs."""


class ConcavePitchCurveError(GearError):
    """The pitch curve is concave somewhere: a rack cannot generate it."""


class PointedToothError(GearError):
    """The flanks cross below the tip curve (no top land): reduce the addendum or the backlash."""


class BoreError(GearError):
    """The bore leaves no web between it and the tooth roots."""


class ConfigError(ValueError):
    """A user error in a configuration value.

    Parameters
    ----------
    key : str
        Dotted key, e.g. ``planter.design.L1``.
    value : Any
        The offending value (``None`` when missing).
    allowed : str
        What would be accepted, e.g. ``"a number > 0 (mm)"``.
    """

    def __init__(self, key: str, value: Any, allowed: str):
        self.key, self.value, self.allowed = key, value, allowed
        shown = key if key.isprintable() else repr(key)[1:-1]     # a key with a newline stays one line
        text = f"{shown}: {allowed}" if value is _WHOLE_FILE else f"{shown} = {_show(value)}: {allowed}"
        super().__init__(text)

    def __reduce__(self):
        return type(self), (self.key, self.value, self.allowed)

    @property
    def errors(self) -> tuple["ConfigError", ...]:
        """Every error this one reports, in the order found: itself (:class:`ConfigErrors`:
        all it holds)."""
        return (self,)

    @classmethod
    def file(cls, path: str, problem: str) -> "ConfigError":
        """An error about a whole file (unreadable, not TOML, not CSV)."""
        return cls(path, _WHOLE_FILE, problem)


#: The most errors one validation lists (a runaway generator's config would list thousands).
MAX_ERRORS = 20


class ConfigErrors(ConfigError):
    """Several user errors found in one validation, in the order found (at most
    :data:`MAX_ERRORS`); ``key``/``value``/``allowed`` are the first one's, ``errors`` all
    of them.  The command line prints one line per error."""

    def __init__(self, errors):
        errors = tuple(errors)[:MAX_ERRORS]
        first = errors[0]
        self.key, self.value, self.allowed = first.key, first.value, first.allowed
        self._errors = errors
        ValueError.__init__(self, "; ".join(str(e) for e in errors))

    def __reduce__(self):
        return type(self), (self._errors,)

    @property
    def errors(self) -> tuple[ConfigError, ...]:
        return self._errors


def _show(value: Any) -> str:
    if value is _MISSING:
        return "(missing)"
    if isinstance(value, float):
        return f"{value:g}"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
