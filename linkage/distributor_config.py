"""The ``[distributor]`` table -> :class:`linkage.distributor.DistributorConfig` (errors name
the dotted key; every key optional).  The drive and phase are ``[machine]`` keys."""
from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

from geargen.config import Table
from geargen.errors import ConfigError
from linkage.distributor import DistributorConfig

_D = DistributorConfig()
#: key -> (lo, hi, unit) of the lengths and angles
_RANGES = {"cup_clearance": (0, 200, "mm"), "outlet_clearance": (0, 200, "mm"),
           "hole_clearance": (0, 200, "mm"), "cup_wall": (0.5, 50, "mm"), "cup_gap": (0, 500, "mm"),
           "cup_extra_height": (0, 500, "mm"), "min_radius": (10, 5000, "mm"),
           "plate_thickness": (1, 100, "mm"), "floor_gap": (0, 50, "mm"),
           "outlet_gap": (0, 100, "mm"), "outlet_length": (0, 500, "mm"),
           "hopper_height": (0, 500, "mm"), "mouth_gap": (0, 500, "mm"),
           "chute_angle": (5, 90, "deg"), "friction": (0, 3, ""), "clearance_below": (0, 1000, "mm")}


def distributor_config_from_table(t: Table) -> DistributorConfig:
    values: dict[str, Any] = {"cups": t.number("cups", _D.cups, lo=0, hi=360, integer=True)}
    for f in fields(DistributorConfig):
        if f.name in _RANGES:
            lo, hi, unit = _RANGES[f.name]
            # the field's default (the default config's value: every one here is a number)
            values[f.name] = t.number(f.name, getattr(_D, f.name), lo=lo, hi=hi, unit=unit)
    t.done()
    cfg = DistributorConfig(**values)
    if 0 < cfg.cups < 2:
        raise ConfigError(t.key("cups"), cfg.cups, "0 (derived) or at least 2")
    if cfg.outlet_clearance >= cfg.cup_clearance:
        raise ConfigError(t.key("outlet_clearance"), cfg.outlet_clearance,
                          f"less than cup_clearance = {cfg.cup_clearance:g} mm (the outlet "
                          "must put the pot inside its cup)")
    if math.tan(math.radians(cfg.chute_angle)) <= cfg.friction:
        raise ConfigError(t.key("chute_angle"), cfg.chute_angle,
                          f"steeper than the pot's friction angle atan({cfg.friction:g}) = "
                          f"{math.degrees(math.atan(cfg.friction)):.1f} deg (the pot must slide)")
    return cfg
