"""The ``[picker]`` table of a whole config file -> :class:`linkage.picker.PickerConfig`.

The :mod:`linkage.planter_config` convention; the keys themselves are read by
:func:`linkage.picker.picker_config_from_table`.
"""
from __future__ import annotations

from geargen.config import ConfigError, Table
from linkage.picker import PickerConfig, picker_config_from_table


def picker_config(config: dict) -> PickerConfig:
    """``[picker]`` of a whole parsed config file."""
    if "picker" not in config:
        raise ConfigError("picker", None, "a [picker] table is required (see: geargen example picker)")
    return picker_config_from_table(Table(config["picker"], "picker"))
