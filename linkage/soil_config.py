"""The ``[soil]`` table: which soil the beak works in, and how it was calibrated.

Routes, one at a time (SPEC §4b; :mod:`linkage.soil` for the model):

- ``preset``: a named soil ("tilled sandy loam", seed 000's field, default; "firm loam");
- ``cone_index`` (MPa, a penetrometer reading at ``reference_depth``): the preset's texture
  with the cohesion that reads that cone index;
- ``bin_table`` (CSV of depth mm, speed mm/s, force N of a narrow vertical blade
  ``bin_blade_width`` mm wide dragged horizontally in a soil bin): cohesion and friction
  angle fitted to it (:func:`fit_soil_bin`);
- ``cohesion`` (kPa) given directly.

Any of the texture's figures (unit weight, friction angles, adhesion ratio), the wedge
factor and the creep speed may be overridden.  Pure but for reading the CSV.
"""
from __future__ import annotations

import csv
import math
from dataclasses import replace
from typing import Any
from pathlib import Path
from typing import TYPE_CHECKING

from geargen.config import Table, record_range
from geargen.errors import ConfigError
from linkage.soil_params import (CONE_INDEX_RANGE, PRESET_CONE_INDEX, SoilParams,
                                 calibrate_cone_index, soil_preset)

if TYPE_CHECKING:     # numpy: loaded only to read and fit a soil-bin table
    import numpy as np

ROUTES = ("cone_index", "bin_table", "cohesion")


def read_soil_bin(path: str | Path) -> np.ndarray:
    """(N, 3) depth mm, speed mm/s, force N from a CSV (optional header line; ``#`` comments)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, ValueError) as exc:          # ValueError: undecodable, a NUL in the path
        raise ConfigError.file(str(path), f"cannot read the soil-bin table ({exc})") from None
    rows = [(n, r) for n, r in enumerate(csv.reader(text.splitlines()), 1)
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if rows and [c.strip().lower() for c in rows[0][1]] == ["depth", "speed", "force"]:
        rows = rows[1:]
    out = []
    for n, row in rows:
        try:
            if len(row) != 3:
                raise ValueError
            vals = [float(c) for c in row]
            if not all(math.isfinite(v) for v in vals) or vals[0] <= 0 or vals[1] <= 0:
                raise ValueError
        except ValueError:
            raise ConfigError.file(str(path), f"line {n}: expected depth > 0 (mm), speed > 0 "
                                              f"(mm/s), force (N), got {row!r}") from None
        out.append(vals)
    if len(out) < 2 or len({r[0] for r in out}) < 2:
        raise ConfigError.file(str(path), "needs rows at two depths at least (depth, speed, force)")
    import numpy as np
    return np.array(out)


def fit_soil_bin(base: SoilParams, table: np.ndarray, blade_width: float) -> SoilParams:
    """Cohesion and friction angle from a drag table: F / (b s(v)) = A d^2 + B d with
    A = gamma K_p / 2, B = 2 c sqrt(K_p) (the lateral term of :mod:`linkage.soil` on a blade
    too thin for side friction), by linear least squares; then K_p = 2 A / gamma."""
    import numpy as np
    from linkage.soil import regularised
    d, v, F = table[:, 0], table[:, 1], table[:, 2]
    y = F / (blade_width * regularised(v, base.creep_speed))
    (A, B), *_ = np.linalg.lstsq(np.column_stack([d * d, d]), y, rcond=None)
    K_p = 2.0 * A / base.gamma
    if not (K_p > 1.0) or B < 0:
        raise ValueError(f"the soil-bin table gives K_p = {K_p:.4g} and 2 c sqrt(K_p) = "
                         f"{B:.4g} N/mm^2: not a cohesive-frictional soil (K_p > 1, c >= 0)")
    phi = 2.0 * math.degrees(math.atan(math.sqrt(K_p))) - 90.0
    return replace(base, friction_angle=phi, cohesion=B / (2.0 * math.sqrt(K_p)) * 1e3,
                   name=f"{base.name}, fitted to a soil-bin table")


def soil_from_table(t: Table) -> SoilParams:
    """Read and validate ``[soil]`` (pass ``Table(data.get("soil", {}), "soil")``)."""
    name = t.string("preset", "tilled sandy loam", choices=tuple(PRESET_CONE_INDEX))
    base = soil_preset(name)
    texture: dict[str, Any] = {}       # SoilParams' number fields by name
    for key, attr, lo, hi, unit in (("unit_weight", "unit_weight", 5.0, 25.0, "kN/m^3"),
                                    ("friction_angle", "friction_angle", 5.0, 50.0, "deg"),
                                    ("metal_friction_angle", "metal_friction_angle", 0.0, 45.0, "deg"),
                                    ("adhesion_ratio", "adhesion_ratio", 0.0, 1.0, ""),
                                    ("wedge_factor", "wedge_factor", 0.1, 5.0, ""),
                                    ("creep_speed", "creep_speed", 0.01, 1000.0, "mm/s"),
                                    ("reference_depth", "reference_depth", 10.0, 500.0, "mm")):
        value = t.number(key, None, lo=lo, hi=hi, unit=unit, lo_open=key == "creep_speed")
        if value is not None:
            texture[attr] = value
    base = replace(base, **texture)
    given = [k for k in ROUTES if t.has(k)]
    if len(given) > 1:
        raise ConfigError(t.key(given[1]), t.raw(given[1]),
                          f"one calibration route at a time; {t.key(given[0])} is given too")
    cone = t.number("cone_index", None, lo=CONE_INDEX_RANGE[0], hi=CONE_INDEX_RANGE[1], unit="MPa")
    record_range(t.key("bin_table"), "a CSV file of depth (mm), speed (mm/s), force (N) rows")
    bin_path = t.string("bin_table", None)
    blade = t.number("bin_blade_width", 45.0, lo=1.0, hi=1000.0, unit="mm")
    cohesion = t.number("cohesion", None, lo=0.0, hi=200.0, unit="kPa")
    t.done()
    if cone is not None:
        try:
            return calibrate_cone_index(base, cone, name=f"{name} texture, cone index {cone:g} MPa")
        except ValueError as exc:
            raise ConfigError(t.key("cone_index"), cone, str(exc)) from None
    if bin_path is not None:
        table = read_soil_bin(bin_path)
        try:
            return fit_soil_bin(base, table, blade)
        except ValueError as exc:
            raise ConfigError(t.key("bin_table"), bin_path, str(exc)) from None
    if cohesion is not None:
        return replace(base, cohesion=cohesion, name=f"{name} texture, cohesion {cohesion:g} kPa")
    if texture:         # the texture changed: keep the preset's cone index, recalibrate c
        try:
            return calibrate_cone_index(base, PRESET_CONE_INDEX[name][1], name=f"{name} (modified)")
        except ValueError as exc:
            raise ConfigError(t.key("preset"), name, f"with this texture: {exc}; give "
                                                     "cohesion or cone_index") from None
    return base
