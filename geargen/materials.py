"""Material table: density, strength and elastic constants by name.

One table feeds the parts list (every part names its material), the part
inertia of the load analysis (volume x density) and the gear strength rating
(bending and contact endurance limits, Young's modulus and Poisson's ratio).

The defaults are typical handbook values, not a supplier's certificate:

- density, yield (0.2 % proof or upper yield), E and nu: EN 10025-2 (S235),
  EN 10083-2/-3 (C45 normalised, 42CrMo4 quenched and tempered, 16 < d <= 40 mm),
  EN 10084 (18CrNiMo7-6), EN 10088-2 (1.4301), EN 10089 (51CrV4 hardened and
  tempered), EN 755-2 (6061-T6, 7075-T6 extrusions), supplier data sheets (POM-C,
  PA66 dry).
- sigma_Flim (tooth-root bending endurance limit) and sigma_Hlim (flank contact
  endurance limit) for steels: ISO 6336-5:2016, quality grade MQ, read at the
  usual hardness of the grade (C45 normalised about 190 HB; 42CrMo4 QT about
  300 HV; 18CrNiMo7-6 case hardened 58-62 HRC).  For plastics: the order of
  magnitude of VDI 2736-2 at about 10^7 load cycles, 20-40 degC, unlubricated
  -- indicative only, use the supplier's curves for a real rating.
- ``None`` for sigma_Flim/sigma_Hlim: the material is not rated for gears
  (structural plate, sheet); a gear made of it is refused by the strength check.

Units: density kg/m^3, stresses and E in MPa (N/mm^2).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from geargen.config import Table
from geargen.errors import ConfigError


@dataclass(frozen=True)
class Material:
    """One material (kg/m^3, MPa)."""

    name: str
    density: float
    yield_strength: float
    sigma_Flim: float | None
    sigma_Hlim: float | None
    E: float
    nu: float
    note: str = ""
    life_class: str | None = None       # S-N curve shape (geargen.rating.SN_CURVES)

    @property
    def gear_rated(self) -> bool:
        return self.sigma_Flim is not None and self.sigma_Hlim is not None

    def as_dict(self) -> dict:
        return {"name": self.name, "density_kg_m3": self.density,
                "yield_MPa": self.yield_strength, "sigma_Flim_MPa": self.sigma_Flim,
                "sigma_Hlim_MPa": self.sigma_Hlim, "E_MPa": self.E, "nu": self.nu,
                "life_class": self.life_class, "note": self.note}


_M = Material
#: The built-in table (see the module docstring for the sources).
DEFAULT_MATERIALS: dict[str, Material] = {m.name: m for m in (
    _M("steel S235", 7850.0, 235.0, None, None, 210000.0, 0.30,
       "structural plate and bar, EN 10025-2"),
    _M("steel C45 normalised", 7850.0, 340.0, 220.0, 470.0, 210000.0, 0.30,
       "EN 10083-2 +N; ISO 6336-5 MQ at ~190 HB", "through-hardened"),
    _M("steel C45 QT", 7850.0, 430.0, 230.0, 560.0, 210000.0, 0.30,
       "EN 10083-2 +QT (16 < d <= 40 mm, Re >= 430 MPa); ISO 6336-5 MQ, through-hardened "
       "carbon steel at ~230 HB", "through-hardened"),
    _M("steel 40Cr QT", 7850.0, 785.0, 290.0, 700.0, 210000.0, 0.30,
       "GB/T 3077 40Cr (about EN 41Cr4) quenched and tempered, Re >= 785 MPa; ISO 6336-5 MQ, "
       "through-hardened alloy steel at ~280 HB", "through-hardened"),
    _M("steel 42CrMo4 QT", 7850.0, 750.0, 310.0, 770.0, 210000.0, 0.30,
       "EN 10083-3 +QT; ISO 6336-5 MQ at ~300 HV", "through-hardened"),
    _M("steel 18CrNiMo7-6 case hardened", 7850.0, 850.0, 500.0, 1500.0, 210000.0, 0.30,
       "EN 10084; ISO 6336-5 MQ, 58-62 HRC case", "case-hardened"),
    _M("spring steel 51CrV4", 7850.0, 1200.0, None, None, 210000.0, 0.30,
       "EN 10089, hardened and tempered"),
    _M("music wire EN 10270-1 SH", 7850.0, 1725.0, None, None, 196500.0, 0.30,
       "spring wire (ASTM A228); yield 0.78 S_ut of a 1 mm wire, S_ut = 2211 / d^0.145 MPa "
       "(Shigley Tables 10-4, 10-6): the spring's own check takes its wire's S_ut"),
    _M("stainless steel 1.4301", 7900.0, 210.0, None, None, 200000.0, 0.30,
       "EN 10088-2 sheet"),
    _M("aluminium 6061-T6", 2700.0, 240.0, None, None, 69000.0, 0.33, "EN 755-2"),
    _M("aluminium 7075-T6", 2810.0, 460.0, None, None, 71700.0, 0.33, "EN 755-2"),
    _M("POM-C", 1410.0, 65.0, 35.0, 40.0, 2800.0, 0.35,
       "acetal copolymer; gear limits indicative (VDI 2736-2 order of magnitude)", "plastic"),
    _M("PA66", 1140.0, 80.0, 30.0, 35.0, 3000.0, 0.39,
       "nylon 66, dry; gear limits indicative (VDI 2736-2 order of magnitude)", "plastic"),
)}

#: ``[materials."name"]`` keys -> (Material field, lo, lo_open, hi, unit).
_KEYS = {"density": ("density", 0.0, True, 30000.0, "kg/m^3"),
         "yield": ("yield_strength", 0.0, True, 1e5, "MPa"),
         "sigma_Flim": ("sigma_Flim", 0.0, True, 1e4, "MPa"),
         "sigma_Hlim": ("sigma_Hlim", 0.0, True, 1e5, "MPa"),
         "E": ("E", 0.0, True, 1e7, "MPa"),
         "nu": ("nu", 0.0, False, 0.5, "")}


def material_table(t: Table) -> dict[str, Material]:
    """The built-in table with ``[materials]`` overrides and additions.

    ``[materials."steel C45 normalised"] sigma_Flim = 200`` overrides one value;
    a new name must give density, yield and E (nu defaults to 0.3; without
    sigma_Flim and sigma_Hlim it is not rated for gears).
    """
    out = dict(DEFAULT_MATERIALS)
    for name in sorted(t.data):
        sub = t.table(name)
        base = out.get(name)
        values: dict[str, Any] = {}     # Material's fields by name: numbers and life_class
        for key, (attr, lo, lo_open, hi, unit) in _KEYS.items():
            if base is None and key in ("density", "yield", "E"):
                values[attr] = sub.number(key, lo=lo, lo_open=lo_open, hi=hi, unit=unit)
            else:
                default = getattr(base, attr) if base is not None else (0.3 if key == "nu" else None)
                values[attr] = sub.number(key, default, lo=lo, lo_open=lo_open, hi=hi, unit=unit)
        note = sub.string("note", base.note if base is not None else "user material")
        values["life_class"] = sub.string(
            "life_class", (base.life_class if base is not None else None) or "through-hardened",
            choices=("through-hardened", "case-hardened", "plastic"))
        sub.done()
        out[name] = replace(base, **values, note=note) if base is not None else \
            Material(name=name, note=note, **values)
    return out


def lookup(table: dict[str, Material], name: Any, key: str) -> Material:
    """The material called ``name`` (ConfigError naming the key and the known names)."""
    if not isinstance(name, str) or name not in table:
        raise ConfigError(key, name, "a material of the table ([materials] adds more): "
                          + ", ".join(f'"{n}"' for n in sorted(table)))
    return table[name]
