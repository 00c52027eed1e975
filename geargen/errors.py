"""geargen's errors: one module, one tree (each is a ValueError, as they were before).

The command line maps each to a one-line user error naming the key to change
(``export/cli``); nothing is classified by its message.
"""
from __future__ import annotations


class GearError(ValueError):
    """A gear that cannot be made from the given inputs."""


class ConcavePitchCurveError(GearError):
    """The pitch curve is concave somewhere: a rack cannot generate it."""


class PointedToothError(GearError):
    """The flanks cross below the tip curve (no top land): reduce the addendum or the backlash."""


class BoreError(GearError):
    """The bore leaves no web between it and the tooth roots."""
