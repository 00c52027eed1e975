"""The mechanisms of a config as part models: what every command and stage works on."""
from __future__ import annotations

from dataclasses import dataclass

from export.config import build_config
from export.interference.checks import seedling_part
from export.parts.config import (CheckConfig, GearSettings, PartsConfig, gear_settings,
                                 parts_and_check)
from export.parts.geometry import Part
from export.parts.mechanism import Mechanism
from export.parts.picker import PickerModel, build_picker, tray_part
from export.parts.planter import PlanterModel, build_planter
from geargen.config import ConfigError, Table
from linkage.picker import design_picker
from linkage.picker_config import picker_config_from_table
from linkage.planter_config import planter_config


@dataclass
class Mechanisms:
    """The models built from one config."""

    planter: PlanterModel | None
    picker: PickerModel | None
    parts: PartsConfig
    check: CheckConfig
    gears: GearSettings | None

    @property
    def models(self) -> list[Mechanism]:
        return [m for m in (self.planter, self.picker) if m is not None]

    def check_objects(self) -> list[Part]:
        out = []
        if self.planter is not None:
            out.append(seedling_part(self.planter, self.check))
        if self.picker is not None:
            out.append(tray_part(self.picker, self.check))
        return out


def load_selected(config: dict, mechanism: str = "all") -> Mechanisms:
    """The mechanisms of ``config``, keeping only ``mechanism`` ("all", "planter", "picker")."""
    mech = load_mechanisms(config, need="any" if mechanism == "all" else mechanism)
    if mechanism == "planter":
        mech.picker = None
    elif mechanism == "picker":
        mech.planter = None
    return mech


def load_mechanisms(config: dict, *, need: str = "any", train=None, duckbill=None) -> Mechanisms:
    """Build every mechanism the config describes.

    Parameters
    ----------
    config : dict
        A parsed TOML config.
    need : {"any", "planter", "picker"}
        Which mechanism must be present (ConfigError otherwise).
    train : geargen.train.PlanterTrain, optional
        The planter's gear train when it is already cut (one train per build).
    duckbill : linkage.duckbill.DuckbillDesign, optional
        The planter's duckbill when it is already designed (the build's duckbill stage).
    """
    parts_cfg, check_cfg = parts_and_check(config)
    gs = None
    planter = picker = None
    if "planter" in config:
        gs = gear_settings(config)
        planter = build_planter(planter_config(config), parts_cfg.planter, gs, train, duckbill)
    if "picker" in config:
        des = design_picker(picker_config_from_table(Table(config["picker"], "picker")))
        picker = build_picker(des, parts_cfg.picker)
    if planter is None and picker is None or (need == "planter" and planter is None) or (
            need == "picker" and picker is None):
        what = "a [planter] or [picker] table" if need == "any" else f"a [{need}] table"
        raise ConfigError.file("config", f"needs {what} (see `geargen example seed`)")
    return Mechanisms(planter=planter, picker=picker, parts=parts_cfg, check=check_cfg, gears=gs)


def load_checked(data: dict, mechanism: str = "all") -> Mechanisms:
    """Validate the whole config, then build the selected mechanism(s) ("all", "planter", "picker")."""
    build_config(data, need="any" if mechanism == "all" else mechanism)
    return load_selected(data, mechanism)
