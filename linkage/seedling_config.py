"""The ``[seedling]`` table: one pot seedling for the whole machine (SPEC §1c).

The picker's tray and claws, the duckbill, the planted-seedling check object and
the loads all read this one pot (the :mod:`linkage.planter_config` convention:
one module reads the table; errors name the dotted key).

Default: a plug of seed 000's 128-cell tray (seed 000 §4 transplants "128 plants
a tray" and prints no sizes; SPEC §1b: "a 128-cell tray pot is about 25-30 mm
across").  The figures are those of a common 8 x 16-cell, 540 x 280 mm plug
tray: a 30 mm square-ish top opening tapering to about 15 mm at the cell floor,
40 mm deep (the duckbill's former ``pot_height``); 30 g the planted plug with
its plant (the former ``[machine] seedling_mass``); plant 100 mm tall from the
pot's bottom with a 20 mm canopy (the former planted-seedling check object).
They are documented inputs, not measurements: measure the tray in use.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from geargen.config import Table
from geargen.errors import ConfigError

if TYPE_CHECKING:     # numpy: only width_at (arrays of heights) needs it, not the reader
    import numpy as np
    from numpy.typing import ArrayLike


@dataclass(frozen=True)
class Seedling:
    """One pot seedling (lengths mm, mass kg).

    The pot is a frustum: ``top_diameter`` across its top face, ``bottom_diameter``
    across its floor, ``height`` between them; in the plane of motion it is the
    trapezoid of its axial section.  ``plant_height`` is measured from the pot's
    bottom to the top of the leaves, ``canopy_diameter`` across the leaves.
    """

    top_diameter: float = 30.0
    bottom_diameter: float = 15.0
    height: float = 40.0
    mass: float = 0.03
    plant_height: float = 100.0
    canopy_diameter: float = 20.0

    def width_at(self, z: ArrayLike) -> np.ndarray:
        """Pot width (mm) at height ``z`` above its bottom (linear taper, clipped to the pot)."""
        import numpy as np
        f = np.clip(np.asarray(z, float) / self.height, 0.0, 1.0)
        return self.bottom_diameter + (self.top_diameter - self.bottom_diameter) * f


KEY = "seedling"


def seedling_from_table(t: Table) -> Seedling:
    """Read and validate ``[seedling]`` (``t`` is that table; absent: the defaults)."""
    d = Seedling()
    s = Seedling(
        top_diameter=t.number("top_diameter", d.top_diameter, lo=1, hi=300, unit="mm"),
        bottom_diameter=t.number("bottom_diameter", d.bottom_diameter, lo=1, hi=300, unit="mm"),
        height=t.number("height", d.height, lo=1, hi=500, unit="mm"),
        mass=t.number("mass", d.mass, lo=0, hi=5, unit="kg"),
        plant_height=t.number("plant_height", d.plant_height, lo=1, hi=2000, unit="mm"),
        canopy_diameter=t.number("canopy_diameter", d.canopy_diameter, lo=1, hi=1000, unit="mm"))
    t.done()
    if s.bottom_diameter > s.top_diameter:
        raise ConfigError(t.key("bottom_diameter"), s.bottom_diameter,
                          f"at most top_diameter = {s.top_diameter:g} mm (a plug tapers "
                          f"towards its floor)")
    if s.plant_height < s.height:
        raise ConfigError(t.key("plant_height"), s.plant_height,
                          f"at least the pot's height = {s.height:g} mm (measured from the "
                          f"pot's bottom)")
    return s


def seedling_config(config: dict) -> Seedling:
    """``[seedling]`` of a whole parsed config (defaults when absent)."""
    return seedling_from_table(Table(config).table(KEY))
