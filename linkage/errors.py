"""linkage's errors: one module (each is a ValueError; the command line maps them to
exit codes in ``export/cli/edge.py``).  Every error survives pickling (a ``--jobs`` or
Dask worker hands it back as it was raised).

Configuration errors are :class:`geargen.errors.ConfigError` (exit 2), raised by the
tables' readers here as everywhere.
"""
from __future__ import annotations


class InfeasibleDesign(ValueError):
    """A requirement that no linkage can meet.

    Parameters
    ----------
    param : str
        Name of the offending input (``"gamma_min"``, ``"K"``, ``"a"``, ...).
    value : float
        Its value, in the unit the user gave (degrees for angles).
    reason : str
        What would be accepted and why.
    """

    def __init__(self, param: str, value, reason: str):
        self.param, self.value, self.reason = param, value, reason
        super().__init__(f"{param} = {value}: {reason}")

    def __reduce__(self):
        return type(self), (self.param, self.value, self.reason)


class BranchError(ValueError):
    """The linkage cannot be assembled, or would change assembly branch, at a sample."""
