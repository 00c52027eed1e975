"""The mechanisms of a config as part models: what every command and stage works on."""
from __future__ import annotations

from dataclasses import dataclass

from export.config import BuildConfig, build_config
from export.parts.config import CheckConfig, GearSettings, PartsConfig
from export.parts.geometry import Part
from export.parts.mechanism import Mechanism
from export.parts.picker import PickerModel, build_picker, tray_part
from export.parts.planter import PlanterModel, build_planter, seedling_part
from export.pipeline.duckbill_spring import with_return_spring
from geargen.errors import ConfigError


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


def load_selected(config, mechanism: str = "all") -> Mechanisms:
    """The mechanisms of ``config``, keeping only ``mechanism`` ("all", "planter", "picker")."""
    mech = load_mechanisms(config, need="any" if mechanism == "all" else mechanism)
    if mechanism == "planter":
        mech.picker = None
    elif mechanism == "picker":
        mech.planter = None
    return mech


def load_mechanisms(config, *, need: str = "any", train=None, duckbill=None) -> Mechanisms:
    """Build every mechanism the config describes.

    Parameters
    ----------
    config : BuildConfig or dict
        The validated config (:func:`export.config.build_config`), whose parsed tables
        the models are built from (one reading of each table); a parsed TOML dict is
        validated first.
    need : {"any", "planter", "picker"}
        Which mechanism must be present (ConfigError otherwise).
    train : geargen.train.PlanterTrain, optional
        The planter's gear train when it is already cut (one train per build).
    duckbill : linkage.duckbill.DuckbillDesign, optional
        The planter's duckbill when it is already designed (the build's duckbill stage).
    """
    settings = config if isinstance(config, BuildConfig) else build_config(config)
    planter = picker = None
    if settings.planter is not None:
        # (export.config.check_config reads the gear settings whenever there is a [planter])
        assert settings.gear_settings is not None
        planter = build_planter(settings.planter, settings.parts.planter, settings.gear_settings,
                                train, duckbill)
    if settings.picker_design is not None:
        picker = build_picker(settings.picker_design, settings.parts.picker)
    if planter is not None:
        planter = with_return_spring(settings, planter, picker)
    if planter is None and picker is None or (need == "planter" and planter is None) or (
            need == "picker" and picker is None):
        what = "a [planter] or [picker] table" if need == "any" else f"a [{need}] table"
        raise ConfigError.file("config", f"needs {what} (see `geargen example seed`)")
    return Mechanisms(planter=planter, picker=picker, parts=settings.parts,
                      check=settings.check, gears=settings.gear_settings)


def load_checked(data: dict, mechanism: str = "all") -> Mechanisms:
    """Validate the whole config, then build the selected mechanism(s) ("all", "planter", "picker")."""
    return load_selected(build_config(data, need="any" if mechanism == "all" else mechanism),
                         mechanism)
