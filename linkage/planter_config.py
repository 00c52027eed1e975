"""The ``[planter]`` configuration table -> :class:`PlanterCase` and :class:`PlanterDesign`.

Every key is validated here, with its unit and range; errors name the dotted key.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from geargen.config import Table, record_range
from geargen.errors import ConfigError
from linkage.duckbill_config import DuckbillSpec
from linkage.planter_bounds import PlanterBounds, planter_bounds_from_table
from linkage.planter_case import (SENSES, AttitudeTarget, Beak, CoincideTarget, DepthTarget,
                                  HeightTarget, PlanterCase, PlanterDesign, PositionTarget,
                                  ReleaseRequirement, SwingLimit)
from linkage.seedling_config import Seedling, seedling_config

if TYPE_CHECKING:     # numpy behind it: the ratio check (below) is the one rule that needs it
    from geargen.transmission import PeriodicSplineLaw

#: Keys of ``[planter]`` read by other layers (the synthesis reads ``synthesis``).
OTHER_PLANTER_KEYS = ("synthesis",)
ROLES = ("objective", "constraint")
RATIO_SAMPLES = 4096
KINDS = ("position", "height", "coincide", "attitude", "swing", "depth", "release")
#: A design has a handful of requirements; thousands are a runaway generator.
MAX_REQUIREMENTS = 100


@dataclass(frozen=True)
class PlanterConfig:
    design: PlanterDesign
    case: PlanterCase
    duckbill: DuckbillSpec = DuckbillSpec()     # [planter.duckbill] (SPEC §1b)
    bounds: PlanterBounds = PlanterBounds()     # [planter.bounds]: objectives' sanity bounds
    seedling: Seedling = Seedling()             # [seedling] (SPEC §1c), the machine's one pot


def planter_design_from_table(t: Table) -> PlanterDesign:
    """Read and validate ``[planter.design]``, including phi'(chi) > 0 over the turn."""
    L1 = t.number("L1", lo=0, lo_open=True, unit="mm")
    L2 = t.number("L2", lo=0, lo_open=True, unit="mm")
    psi_a = t.number("psi_a", lo=-360, hi=360, unit="deg")
    psi_b = t.number("psi_b", lo=-360, hi=360, unit="deg")
    phi = t.numbers("phi", min_length=1, lo=0, hi=360, lo_open=True, hi_open=True,
                    unit="deg", increasing=True)
    chi = t.numbers("chi", min_length=1, lo=0, hi=360, lo_open=True, hi_open=True,
                    unit="deg", increasing=True)
    t.done()
    if len(chi) != len(phi):
        raise ConfigError(t.key("chi"), list(chi), f"as many knots as phi ({len(phi)})")
    design = PlanterDesign(L1=L1, L2=L2, psi_a=psi_a, psi_b=psi_b, phi=phi, chi=chi)
    check_ratio_positive(design.law(), f"{t.key('phi')}, {t.key('chi')}",
                         {"phi": list(phi), "chi": list(chi)})
    return design


def check_ratio_positive(law: PeriodicSplineLaw, key: str, value: object) -> None:
    """Refuse a law whose ratio phi'(chi) is not positive over the whole turn."""
    import numpy as np
    chi = np.linspace(0.0, 2.0 * math.pi, RATIO_SAMPLES, endpoint=False)
    ratio = law.ratio(chi)
    k = int(np.argmin(ratio))
    if not ratio[k] > 0:
        raise ConfigError(key, value, (
            f"knots whose spline has ratio phi'(chi) > 0 over the whole turn "
            f"(it is {ratio[k]:.4g} at chi = {math.degrees(chi[k]):.1f} deg; "
            f"space the phi and chi knots more evenly)"))


def _target(t: Table, name: str, n_targets: int, first: int = 1) -> int:
    return t.number(name, lo=first, hi=n_targets, unit="(target number)", integer=True)


def _pair(t: Table, name: str, n_targets: int, default=None) -> tuple[int, int]:
    record_range(t.key(name), f"two different target numbers in [1, {n_targets}]")
    value = t.raw(name, default)
    ok = (isinstance(value, (list, tuple)) and len(value) == 2 and
          all(isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= n_targets
              for v in value))
    if not ok or value[0] == value[1]:
        raise ConfigError(t.key(name), value, f"two different target numbers in [1, {n_targets}]")
    return int(value[0]), int(value[1])


def _role(t: Table, default: str) -> str:
    return t.string("role", default, choices=ROLES)


def _requirement(t: Table, n_targets: int, in_soil):
    kind = t.string("kind", choices=KINDS)
    req: (PositionTarget | HeightTarget | CoincideTarget | AttitudeTarget | DepthTarget
          | ReleaseRequirement | SwingLimit)
    if kind == "position":
        req = PositionTarget(
            target=_target(t, "target", n_targets, 2), x=t.number("x", unit="mm"),
            y=t.number("y", unit="mm"),
            frame=t.string("frame", "machine", choices=("machine", "soil")),
            role=_role(t, "objective"), tolerance=t.number("tolerance", 0.0, lo=0, unit="mm"),
            lap=t.number("lap", None, lo=-1, hi=1, integer=True))
    elif kind == "height":
        req = HeightTarget(target=_target(t, "target", n_targets, 2), y_min=t.number("y_min", unit="mm"))
    elif kind == "coincide":
        pair = _pair(t, "targets", n_targets)
        record_range(t.key("laps"), "two revolutions, each -1, 0 or 1")
        laps = t.raw("laps", None)
        if laps is not None and not (isinstance(laps, list) and len(laps) == 2 and
                                     all(v in (-1, 0, 1) and not isinstance(v, bool) for v in laps)):
            raise ConfigError(t.key("laps"), laps, "two revolutions, each -1, 0 or 1")
        req = CoincideTarget(targets=pair, role=_role(t, "objective"),
                             tolerance=t.number("tolerance", 0.0, lo=0, unit="mm"),
                             laps=tuple(laps) if laps else None)
    elif kind == "attitude":
        req = AttitudeTarget(target=_target(t, "target", n_targets), angle=t.number(
            "angle", lo=-360, hi=360, unit="deg"), role=_role(t, "constraint"),
            tolerance=t.number("tolerance", 5.0, lo=0, hi=180, unit="deg"))
    elif kind == "depth":
        req = DepthTarget(depth=t.number("depth", lo=0, lo_open=True, hi=1000, unit="mm"),
                          role=_role(t, "constraint"),
                          tolerance=t.number("tolerance", 5.0, lo=0, hi=1000, unit="mm"))
    elif kind == "release":
        req = ReleaseRequirement(
            depth=t.number("depth", None, lo=0, lo_open=True, hi=1000, unit="mm"),
            bottom_tolerance=t.number("bottom_tolerance", 5.0, lo=0, hi=1000, unit="mm"),
            clearance=t.number("clearance", 1.0, lo=-100, hi=100, unit="mm"),
            max_tip_speed=t.number("max_tip_speed", None, lo=0, hi=10000, unit="mm/s"))
    else:
        req = SwingLimit(segment=_pair(t, "segment", n_targets, list(in_soil)),
                         role=_role(t, "objective"),
                         max=t.number("max", 180.0, lo=0, lo_open=True, hi=360, unit="deg"))
    t.done()
    return kind, req


def planter_config_from_table(t: Table, seedling: Seedling = Seedling()) -> PlanterConfig:
    """Read the whole ``[planter]`` table (``t`` is that table; ``seedling`` the pot)."""
    design = planter_design_from_table(t.table("design", required=True))
    n_targets = design.knots + 1
    point = t.numbers("planting_point", [65.5, -278.0], length=2, unit="mm")
    S0 = t.number("S0", 180.0, lo=0, lo_open=True, unit="mm")
    direction = t.numbers("travel_direction", [-1.0, 0.0], length=2, lo=-1000, hi=1000)
    if math.hypot(*direction) < 1e-9:
        raise ConfigError(t.key("travel_direction"), list(direction), "a non-zero 2D vector")
    soil_y = t.number("soil_y", -198.0, unit="mm")
    sense = t.string("carrier_sense", "cw", choices=SENSES)
    in_soil = _pair(t, "in_soil", n_targets, [n_targets, 2])
    bt = t.table("beak")
    beak = Beak(width=bt.number("width", 45.0, lo=0, lo_open=True, unit="mm"),
                length=bt.number("length", 90.0, lo=0, lo_open=True, unit="mm"),
                attitude=bt.number("attitude", -90.0, lo=-180, hi=180, unit="deg"))
    bt.done()
    groups: dict[str, list] = {k: [] for k in KINDS}
    reqs = t.tables("requirements")
    if len(reqs) > MAX_REQUIREMENTS:
        raise ConfigError(t.key("requirements"), f"({len(reqs)} tables)",
                          f"at most {MAX_REQUIREMENTS} requirements")
    for rt in reqs:
        kind, req = _requirement(rt, n_targets, in_soil)
        groups[kind].append(req)
    from linkage.duckbill_config import duckbill_spec_from_table
    duckbill = duckbill_spec_from_table(t.table("duckbill"))
    bounds = planter_bounds_from_table(t.table("bounds"))
    t.done(OTHER_PLANTER_KEYS)
    if len(groups["release"]) > 1:
        raise ConfigError(t.key("requirements"), f"({len(groups['release'])} release tables)",
                          'at most one requirement of kind = "release"')
    case = PlanterCase(planting_point=point, S0=S0, travel_direction=direction, soil_y=soil_y,
                       in_soil=in_soil, beak=beak, positions=tuple(groups["position"]),
                       heights=tuple(groups["height"]), coincidences=tuple(groups["coincide"]),
                       attitudes=tuple(groups["attitude"]), swing_limits=tuple(groups["swing"]),
                       depths=tuple(groups["depth"]), carrier_sense=sense,
                       release=groups["release"][0] if groups["release"] else None)
    return PlanterConfig(design=design, case=case, duckbill=duckbill, bounds=bounds,
                         seedling=seedling)


def planter_config(config: dict) -> PlanterConfig:
    """``[planter]`` of a whole parsed config file."""
    root = Table(config)
    if not root.has("planter"):
        raise ConfigError("planter", None, "a [planter] table (see `geargen example planter`)")
    return planter_config_from_table(root.table("planter"), seedling_config(config))
