"""The ``[distributor]`` table -> :class:`DistributorConfig` (errors name
the dotted key; every key optional).  The drive and phase are ``[machine]`` keys."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from geargen.config import Table
from geargen.errors import ConfigError


@dataclass(frozen=True)
class DistributorConfig:
    """``[distributor]`` (mm, deg, s).

    Attributes
    ----------
    cups : cups on the turntable; 0 = the fewest whose pitch keeps ``cup_gap`` between cups
        with the pitch radius at least ``min_radius``.
    cup_clearance : cup bore minus the pot's top diameter.
    outlet_clearance : the funnel outlet's bore minus the pot's diameter (< cup_clearance).
    hole_clearance : the floor's drop hole minus the pot's diameter.
    cup_wall, cup_gap : cup tube wall; least gap between neighbouring cups.
    cup_extra_height : cup height above the pot's.
    min_radius : least pitch radius of the cups.
    plate_thickness : turntable and floor plates.
    floor_gap : cups' bottoms above the floor.
    outlet_gap : funnel outlets' bottoms above the cups' tops.
    outlet_length : vertical outlet tube of each funnel.
    hopper_height : each funnel's side walls above its chute floor (the hopper under the claw).
    mouth_gap : the pot's bottom at the throw above the funnel mouth.
    chute_angle : least chute inclination to the horizontal.
    friction : Coulomb friction of the pot on the chute (peat plug on HDPE / stainless sheet,
        0.4-0.6 in plug-seedling handling studies; measure it for your substrate).
    clearance_below : the floor's underside above the highest point the planter's parts reach
        under the distributor.
    """

    cups: int = 0
    cup_clearance: float = 14.0
    outlet_clearance: float = 6.0
    hole_clearance: float = 6.0
    cup_wall: float = 3.0
    cup_gap: float = 10.0
    cup_extra_height: float = 10.0
    min_radius: float = 120.0
    plate_thickness: float = 6.0
    floor_gap: float = 1.0
    outlet_gap: float = 5.0
    outlet_length: float = 20.0
    hopper_height: float = 45.0
    mouth_gap: float = 10.0
    chute_angle: float = 55.0
    friction: float = 0.5
    clearance_below: float = 10.0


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
