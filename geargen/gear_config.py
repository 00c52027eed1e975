"""The ``[gears]`` configuration table -> :class:`GearConfig`.

Every key is validated with its unit and range; errors name the dotted key.
Lengths are mm; ``addendum``, ``dedendum`` and ``fillet`` are multiples of the
module (as in gear standards); ``backlash`` is mm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from geargen import tolerances as tol
from geargen.config import Table, read_table_csv, record_range
from geargen.errors import ConfigError
from geargen.rack import RackCutter

if TYPE_CHECKING:         # numpy behind it: loaded when a law is built (law = "table" checks one)
    from geargen.transmission import TransmissionLaw

LAWS = ("planter", "circular", "elliptical", "lobed", "table")
#: How a gear pair is sized (:func:`geargen.gears.size_pair`).
SIZE_MODES = ("keep-module", "keep-center")


@dataclass(frozen=True)
class GearConfig:
    """Validated ``[gears]`` settings (see ``geargen example elliptical``)."""

    law: str = "planter"
    eccentricity: float = 0.3
    lobes: int = 2
    table_chi: tuple = ()
    table_phi: tuple = ()
    module: float = 1.0
    teeth: int | None = None
    center_distance: float | None = None
    size_mode: str | None = None
    pressure_angle: float = 20.0
    addendum: float = 1.0
    dedendum: float = 1.25
    fillet: float = 0.38
    backlash: float = 0.0
    face_width: float = 10.0
    bore: float = 6.0
    tolerance: float = tol.CHORDAL_TOLERANCE
    verify_poses_per_pitch: int = tol.VERIFY_POSES_PER_PITCH

    @property
    def resolved_size_mode(self) -> str:
        """Default: keep the planter's centre distance (L1 is designed), else keep the module."""
        if self.size_mode is not None:
            return self.size_mode
        return "keep-center" if self.law == "planter" else "keep-module"

    def cutter(self) -> RackCutter:
        return RackCutter(self.module, self.pressure_angle, self.addendum, self.dedendum,
                          self.fillet, self.backlash)

    def builtin_law(self) -> TransmissionLaw:
        """The law for every ``law`` except ``"planter"`` (radians)."""
        import numpy as np
        from geargen.transmission import CircularLaw, LobedLaw, PeriodicSplineLaw
        if self.law == "circular":
            return CircularLaw()
        if self.law == "elliptical":
            return LobedLaw(self.eccentricity, 1)
        if self.law == "lobed":
            return LobedLaw(self.eccentricity, self.lobes)
        if self.law == "table":
            return PeriodicSplineLaw.from_table(np.radians(self.table_chi), np.radians(self.table_phi))
        raise ValueError("the planter law comes from [planter.design]")

    def requested_center_distance(self, default: float | None = None) -> float:
        if self.center_distance is not None:
            return self.center_distance
        if default is not None:
            return default
        # with teeth given, m z is the circular-equivalent start; keep-module rescales it exactly
        if self.teeth is None:          # the reader rejects such a config (center_distance required)
            raise ValueError("a center distance needs [gears] center_distance or teeth")
        return self.module * self.teeth


def gears_of(config: dict) -> GearConfig:
    """The ``[gears]`` table of a whole parsed config: THE reader every stage and
    command uses (one set of defaults, :class:`GearConfig`'s, also when the table
    is absent)."""
    return gear_config_from_table(Table(config.get("gears", {}), "gears"))


def gear_config_from_table(t: Table) -> GearConfig:
    """Read and validate ``[gears]``."""
    law = t.string("law", "planter", choices=LAWS)
    ecc = t.number("eccentricity", 0.3, lo=0.0, hi=0.9, hi_open=True)
    lobes = t.number("lobes", 2, lo=1, hi=12, integer=True)
    chi: tuple[float, ...] = ()
    phi: tuple[float, ...] = ()
    if law == "table":
        if isinstance(t.data.get("table"), str):
            # a CSV file of chi, phi rows (deg); load_toml made it relative to the config
            chi_raw, phi_raw = read_table_csv(t.raw("table"))
            tt = Table({"chi": list(chi_raw), "phi": list(phi_raw)}, t.key("table"))
        else:
            tt = t.table("table", required=True)
        chi = tt.numbers("chi", min_length=3, lo=0, hi=360, hi_open=True, unit="deg", increasing=True)
        phi = tt.numbers("phi", min_length=3, lo=0, hi=360, hi_open=True, unit="deg", increasing=True)
        tt.done()
        if len(chi) != len(phi):
            raise ConfigError(tt.key("phi"), list(phi), f"as many values as chi ({len(chi)})")
    else:
        t.raw("table", None)
    module = t.number("module", 1.0, lo=0.05, hi=50, unit="mm")
    teeth = t.number("teeth", None, lo=3, hi=2000, integer=True)
    a = t.number("center_distance", None, lo=0, lo_open=True, unit="mm")
    mode = t.string("size_mode", None, choices=SIZE_MODES)
    alpha = t.number("pressure_angle", 20.0, lo=10, hi=35, unit="deg")
    ha = t.number("addendum", 1.0, lo=0, hi=2, lo_open=True, unit="x module")
    hf = t.number("dedendum", 1.25, lo=0, hi=2.5, lo_open=True, unit="x module")
    rho = t.number("fillet", 0.38, lo=0, hi=0.5, unit="x module")
    # its upper bound depends on the module (checked below): say so in the range text
    record_range(t.key("backlash"), "a number >= 0 mm, below a quarter pitch (pi x module / 4)")
    backlash = t.number("backlash", 0.0, lo=0, unit="mm")
    face = t.number("face_width", 10.0, lo=0, lo_open=True, hi=1000, unit="mm")
    bore = t.number("bore", 6.0, lo=0, unit="mm (diameter; 0 = none)")
    tolerance = t.number("tolerance", tol.CHORDAL_TOLERANCE, lo=1e-5, hi=0.1, unit="mm")
    poses = t.number("verify_poses_per_pitch", tol.VERIFY_POSES_PER_PITCH, lo=1, hi=200, integer=True)
    t.done()
    if law in ("circular", "elliptical", "lobed", "table") and a is None and teeth is None:
        raise ConfigError(t.key("center_distance"), None,
                          f"required for law = \"{law}\" unless teeth is given (mm, > 0)")
    if hf <= rho:
        raise ConfigError(t.key("fillet"), rho, f"less than dedendum ({hf:g} x module)")
    cfg = GearConfig(law=law, eccentricity=ecc, lobes=lobes, table_chi=chi, table_phi=phi,
                     module=module, teeth=teeth, center_distance=a, size_mode=mode,
                     pressure_angle=alpha, addendum=ha, dedendum=hf, fillet=rho,
                     backlash=backlash, face_width=face, bore=bore, tolerance=tolerance,
                     verify_poses_per_pitch=poses)
    # cross-key rules name the key that is wrong: the backlash is judged against the
    # module's pitch before the rack is built, so it is never blamed on the fillet
    quarter = math.pi * module / 4
    if backlash >= quarter:
        raise ConfigError(t.key("backlash"), backlash,
                          f"in [0, {quarter:.4g}) mm: less than a quarter pitch "
                          f"(pi x gears.module / 4 at module {module:g} mm)")
    try:
        cfg.cutter()
    except ValueError as exc:
        raise ConfigError(t.key("fillet"), rho, f"a valid rack ({exc})") from None
    if law == "table":
        try:
            lw = cfg.builtin_law()
        except ValueError as exc:
            raise ConfigError(t.key("table"), "chi/phi", str(exc)) from None
        if lw.min_ratio() <= 0:
            raise ConfigError(t.key("table.phi"), list(phi), "a table whose spline ratio phi'(chi) stays > 0")
    return cfg
