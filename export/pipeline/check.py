"""The interference check as a pipeline step (``geargen check``, ``geargen assemble``)."""
from __future__ import annotations

from export.config import build_config
from export.pipeline.parts import Mechanisms, load_selected


def load_checked(data: dict, mechanism: str = "all") -> Mechanisms:
    """Validate the whole config, then build the selected mechanism(s) ("all", "planter", "picker")."""
    build_config(data, need="any" if mechanism == "all" else mechanism)
    return load_selected(data, mechanism)
