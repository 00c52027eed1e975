"""The ``[planter.synthesis]`` table -> :class:`linkage.synthesis.SynthesisConfig`.

The :mod:`linkage.planter_config` convention: one function reads the table of a
whole parsed config file; errors name the dotted key.
"""
from __future__ import annotations

from geargen.config import Table
from linkage.synthesis import SynthesisConfig, synthesis_config_from_table


def synthesis_config(config: dict, overrides: dict | None = None) -> SynthesisConfig:
    """SynthesisConfig from ``[planter.synthesis]``; non-None ``overrides`` win (CLI flags)."""
    data = dict(Table(config.get("planter", {}).get("synthesis", {}), "planter.synthesis").data)
    data.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return synthesis_config_from_table(Table(data, "planter.synthesis"))
