"""One config, read once: every table validated before any computation.

:func:`build_config` reads a parsed TOML dict with each table's own reader
(``linkage.planter_config``, the synthesis settings, ``geargen.gear_config``,
the picker reader and its closed-form design, ``export.parts.config``) and
returns a frozen :class:`BuildConfig`.  Unknown top-level tables are errors, so a
typo such as ``[chek]`` cannot silently fall back to the defaults; a user error
anywhere is found before the planter, the synthesis or the gears do any work, and
before numpy loads unless a rule that computes runs first (the planter law's ratio, a
table law, a soil-bin fit: they import it themselves): :func:`check_config` holds the
rules that need no engine, :func:`design_config` the ones that do (the beak's jaw angle and
the picker's closed-form design, scipy).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from export.parts.config import (CheckConfig, GearSettings, PartsConfig, gear_settings,
                                 parts_and_check)
from geargen.config import ErrorCollector, Table, load_toml
from geargen.errors import ConfigError
from geargen.gear_config import GearConfig, gears_of
from linkage.distributor_config import DistributorConfig, distributor_config_from_table
from linkage.machine import MachineConfig, machine_config_from_table
from linkage.soil_params import SoilParams
from linkage.soil_config import soil_from_table
from linkage.picker_config import PickerConfig, picker_config
from linkage.planter_config import PlanterConfig, planter_config, planter_design_from_table
from linkage.seedling_config import Seedling, seedling_config

if TYPE_CHECKING:
    from linkage.picker import PickerDesign           # numpy, scipy: design_config imports it
    from linkage.synthesis_config import SynthesisConfig

#: The top-level tables a config may hold.
KNOWN_TABLES = ("planter", "gears", "picker", "parts", "check", "machine", "materials", "soil",
                "distributor", "seedling")


@dataclass(frozen=True)
class BuildConfig:
    """The validated config; ``data`` is the parsed TOML the stages still read from."""

    data: dict
    planter: PlanterConfig | None
    synthesis: SynthesisConfig | None
    gears: GearConfig | None                # [gears] as the engine reads it
    gear_settings: GearSettings | None      # what the parts take
    picker: PickerConfig | None
    picker_design: PickerDesign | None      # closed form, cheap
    parts: PartsConfig
    check: CheckConfig
    machine: MachineConfig | None = None
    soil: SoilParams | None = None          # [soil]; read with [machine]
    distributor: DistributorConfig | None = None     # [distributor], with [machine] and [picker]

    @property
    def mechanisms(self) -> tuple[str, ...]:
        return tuple(k for k, v in (("planter", self.planter), ("picker", self.picker))
                     if v is not None)


def check_tables(data: dict) -> None:
    """Refuse top-level keys that are no known table (``[chek]`` for ``[check]``)."""
    if not isinstance(data, dict):
        raise ConfigError("config", data, "a TOML table")
    for key in data:
        if key not in KNOWN_TABLES:
            raise ConfigError(key, data[key] if not isinstance(data[key], dict) else "(table)",
                              "unknown table; known tables: " + ", ".join(KNOWN_TABLES))
        if not isinstance(data[key], dict):
            raise ConfigError(key, data[key], f"a table ([{key}])")


def gears_planter_design(data: dict):
    """``[planter.design]`` alone, as ``gears.law = "planter"`` takes it (``geargen gears``
    reads no other planter table)."""
    planter = data.get("planter")
    if not isinstance(planter, dict) or "design" not in planter:
        raise ConfigError("planter.design", None,
                          'a [planter.design] table (required by gears.law = "planter")')
    return planter_design_from_table(Table(planter["design"], "planter.design"))


def check_synthesis_reach(settings: BuildConfig) -> None:
    """Cross-table rule for a run that synthesises the planter: a depth requirement no
    design it may choose can meet. The tip is at most L1 + L2 below the carrier centre,
    which the synthesis keeps ``min_housing_clearance`` + L1 above the soil line, so no
    design plants deeper than the upper bound of L2 minus that clearance (seed defaults:
    240 - 50 = 190 mm)."""
    planter, synthesis = settings.planter, settings.synthesis
    if planter is None or synthesis is None or not planter.case.depths:
        return
    reach = synthesis.bounds.L2[1] - synthesis.min_housing_clearance
    tables = settings.data["planter"].get("requirements", [])
    where = [k for k, t in enumerate(tables) if isinstance(t, dict) and t.get("kind") == "depth"]
    for k, r in zip(where, planter.case.depths):
        if r.depth - (r.tolerance if r.role == "constraint" else 0.0) > reach:
            raise ConfigError(
                f"planter.requirements[{k}].depth", r.depth,
                f"at most {reach:g} mm" + (f" + tolerance {r.tolerance:g} mm"
                                           if r.role == "constraint" else "")
                + " for a synthesis: the tip is at most L1 + L2 below the carrier, which stays L1 + "
                f"{synthesis.min_housing_clearance:g} mm above the soil (min_housing_clearance), "
                f"and L2 <= {synthesis.bounds.L2[1]:g} mm (planter.synthesis.bounds.L2)")


#: The most teeth a gear may get (``[gears].teeth``'s own bound): a larger derived count means a
#: module far too small for the centre distance, and the cutting would take hours.
MAX_TEETH = 2000


def check_tooth_count(gears, planter) -> None:
    """Cross-key rule: the centre distance over the module sets the tooth count (z ~ a / m
    for a pair of equal gears whose radii sum to a); name the module when it is too small."""
    if gears.teeth is not None:
        return
    a = gears.center_distance
    if a is None and planter is not None:
        a = planter.design.center_distance
    if a is not None and a / gears.module > MAX_TEETH:
        raise ConfigError("gears.module", gears.module,
                          f"at least {a / MAX_TEETH:.4g} mm for a centre distance of {a:g} mm "
                          f"(at most {MAX_TEETH} teeth per gear)")


def check_seedling_fits(seedling: Seedling, planter, picker, parts, check, machine) -> None:
    """Cross-key rules of the one pot (SPEC §1c): the tray cell holds it, the claws enter
    their own cells and grip it, the guide passes it (the beak, a root-finding:
    :func:`design_config`).  Each error names both keys."""
    top, h = seedling.top_diameter, seedling.height
    if picker is not None:
        if check.tray_cell < top:
            raise ConfigError("check.tray_cell", check.tray_cell,
                              f"a tray cell that takes the pot: at least seedling.top_diameter "
                              f"= {top:g} mm")
        if check.tray_depth < h:
            raise ConfigError("check.tray_depth", check.tray_depth,
                              f"a tray cell as deep as the pot: at least seedling.height = {h:g} mm")
        if check.insertion >= h:
            raise ConfigError("check.insertion", check.insertion,
                              f"claws that grip inside the pot: less than seedling.height = {h:g} mm")
        kp = parts.picker
        if max(kp.claw_width, kp.claw_thickness) >= top:
            key, value = ("claw_width", kp.claw_width) if kp.claw_width >= kp.claw_thickness \
                else ("claw_thickness", kp.claw_thickness)
            raise ConfigError(f"parts.picker.{key}", value,
                              f"a claw finger that enters the pot: below seedling.top_diameter "
                              f"= {top:g} mm")
        pitch = check.tray_cell + check.tray_wall
        if picker.claw_pitch < pitch:
            raise ConfigError("picker.claw_pitch", picker.claw_pitch,
                              f"claws spread over separate cells: at least check.tray_cell + "
                              f"tray_wall = {pitch:g} mm (the cell takes seedling.top_diameter "
                              f"= {top:g} mm)")
    if machine is not None and machine.drop_height is not None and machine.guide_width < top:
        raise ConfigError("machine.guide_width", machine.guide_width,
                          f"a guide the pot falls through: at least seedling.top_diameter "
                          f"= {top:g} mm")


def validated_config(path, need: str = "any", synthesis: bool = False) -> dict:
    """The config file parsed and put through every rule that needs no computation
    (:func:`check_config`; with ``synthesis`` :func:`check_synthesis_reach` too): what a
    command does before its own option checks and before it imports its engine, so a user
    error costs no engine's import (numpy only where a rule computes; the pipeline
    validates again: a few milliseconds)."""
    data = load_toml(path)
    checked = check_config(data, need=need)
    if synthesis:
        check_synthesis_reach(checked)
    return data


def build_config(data: dict, *, need: str = "any") -> BuildConfig:
    """Validate the whole config: :func:`check_config`, then :func:`design_config`."""
    return design_config(check_config(data, need=need))


def design_config(checked: BuildConfig) -> BuildConfig:
    """The rules that need a computation: the pot through the open beak (the jaw angle it
    needs, a root) and the picker's closed-form design (infeasible demands are user
    errors). Both solve with scipy (about 0.45 s CPU to import), so they come after every
    other rule, and after a command's cheap checks such as its ``-o``."""
    if checked.planter is not None:
        from linkage.duckbill import check_pot_fits_beak
        check_pot_fits_beak(checked.planter.duckbill, checked.planter.case,
                            seedling_config(checked.data))
    if checked.picker is None:
        return checked
    from linkage.picker import design_picker
    return replace(checked, picker_design=design_picker(checked.picker))


def check_config(data: dict, *, need: str = "any") -> BuildConfig:
    """Every table, every key, cross-key rules: all that needs no computation (the
    result's ``picker_design`` is None; :func:`design_config` adds it).

    Parameters
    ----------
    data : dict
        Parsed TOML (``geargen.config.load_toml``).
    need : {"any", "planter", "picker", "none"}
        Which mechanism must be present ("none": a gears-only or partial config).

    Raises
    ------
    ConfigError
        The problem found, naming its dotted key; ConfigErrors (a ConfigError) when the
        independent tables hold several (each table's first, up to MAX_ERRORS).
    """
    check_tables(data)
    # independent tables are each validated even when another fails: every error found
    # is reported at once (at most geargen.errors.MAX_ERRORS), not only the first
    found = ErrorCollector()
    planter = synthesis = gears = gsettings = picker = None
    # a broken [seedling] is listed once; the defaults stand in until the errors are raised
    seedling = found.run(seedling_config, data) or Seedling()
    if "planter" in data:
        # pymoo behind these: loaded only for a config with a planter
        from linkage.synthesis_config import check_objectives_have_requirements
        from linkage.synthesis_config import synthesis_config
        planter = found.run(planter_config, data)
        synthesis = found.run(synthesis_config, data)
        if planter is not None and synthesis is not None and synthesis.objectives is not None:
            found.run(check_objectives_have_requirements, synthesis.objectives, planter.case)
    if "gears" in data or "planter" in data:
        gears = found.run(gears_of, data)
        if gears is not None and gears.law == "planter" and "planter" not in data:
            found.errors.append(ConfigError(
                "gears.law", "planter", 'a [planter] table with [planter.design] (law = "planter" '
                "takes its transmission function), or another law"))
    if "planter" in data:
        gsettings = found.run(gear_settings, data)
    if gears is not None and ("planter" not in data or planter is not None):
        found.run(check_tooth_count, gears, planter)
    if "picker" in data:
        picker = found.run(picker_config, data)
    checked = found.run(parts_and_check, data)
    parts, check = checked if checked is not None else (None, None)
    machine = soil = None
    if "soil" in data and "machine" not in data:
        found.errors.append(ConfigError("soil", "(table)",
                                        "needs a [machine] table (the soil loads the machine)"))
    if "machine" in data:
        machine = found.run(machine_config_from_table, Table(data["machine"], "machine"), seedling)
        soil = found.run(soil_from_table, Table(data.get("soil", {}), "soil"))
        if "planter" not in data:
            found.errors.append(ConfigError("machine", "(table)", "needs a [planter] table (the "
                                            "speed chain starts at the planter's S0)"))
    distributor = None
    if "distributor" in data:
        # validated always; used where it has a picker to take from and a machine to feed
        distributor = found.run(distributor_config_from_table,
                                Table(data["distributor"], "distributor"))
        if machine is None or picker is None:
            distributor = None
    found.raise_any()
    assert parts is not None and check is not None      # (else raise_any raised their errors)
    check_seedling_fits(seedling, planter, picker, parts, check, machine)
    if need in ("planter", "picker") and locals()[need] is None:
        raise ConfigError(need, None, f"a [{need}] table (see `geargen example seed`)")
    if need == "any" and planter is None and picker is None:
        raise ConfigError.file("config", "needs a [planter] or [picker] table "
                                         "(see `geargen example seed`)")
    return BuildConfig(data=data, planter=planter, synthesis=synthesis, gears=gears,
                       gear_settings=gsettings, picker=picker, picker_design=None,
                       parts=parts, check=check, machine=machine, soil=soil,
                       distributor=distributor)
