"""The ``[parts]`` and ``[check]`` tables as frozen dataclasses.

Every dimension has a default derived from the design (``None`` here means
"derive it"; :mod:`export.parts.planter` and :mod:`export.parts.picker` say
how).  Every key is validated with :class:`geargen.config.Table`: unknown keys
and out-of-range values are a :class:`ConfigError` naming the dotted key.

The ``[gears]`` table belongs to the gear engine; :func:`gear_settings` reads
only the keys the parts need from it (a thin adapter, without rejecting the
engine's other keys).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Any

from geargen.config import Table, record_range
from geargen.errors import ConfigError
from geargen.gear_config import GearConfig, gears_of
from geargen.materials import DEFAULT_MATERIALS, lookup, material_table

#: Default material of each part role (names from :mod:`geargen.materials`);
#: ``[parts.planter.materials]`` / ``[parts.picker.materials]`` override them.
PLANTER_MATERIALS = {"frame": "steel S235", "housing": "aluminium 6061-T6",
                     "sun": "steel C45 QT", "idler": "steel C45 QT",
                     "planet": "steel C45 QT", "shaft": "steel C45 normalised",
                     "arm": "aluminium 6061-T6", "beak": "stainless steel 1.4301",
                     # the duckbill (SPEC §1b)
                     "cam": "steel 42CrMo4 QT", "follower": "steel S235", "roller": "steel 42CrMo4 QT",
                     "jaw": "stainless steel 1.4301", "hinge_pin": "steel C45 normalised",
                     "fixing_plate": "steel S235", "spring": "music wire EN 10270-1 SH"}
PICKER_MATERIALS = {"frame": "steel S235", "crank": "steel S235", "coupler": "aluminium 6061-T6",
                    "rocker": "steel S235", "rail": "steel S235", "block": "POM-C",
                    "claw_bar": "steel S235", "claws": "spring steel 51CrV4",
                    "pin": "steel C45 normalised"}


@dataclass(frozen=True)
class PlanterParts:
    """``[parts.planter]`` (mm; ``None`` = derived from the design)."""

    gear_face: float | None = None        # gear face width; default 8 m
    plate_thickness: float = 5.0          # housing front/back plate
    wall_thickness: float = 4.0           # housing side wall
    housing_margin: float = 4.0           # radial room between gear tips and the housing wall
    axial_gap: float = 1.0                # gear face to housing plate
    shaft_diameter: float | None = None   # all five gear shafts; default 0.5 x smallest root radius
    bore_clearance: float = 0.2           # diametral play of the housing's running bores
    arm_width: float | None = None        # planting arm; default 0.6 x sun's smallest pitch diameter
    arm_thickness: float = 8.0
    arm_gap: float = 3.0                  # housing front plate to arms
    arm_layers: str = "same"              # "same": both arms in one plane; "split": arm 2 one layer out
    beak_depth: float | None = None       # beak extent along z; default the beak width
    beak_z_offset: float = 0.0            # beak back face relative to the arm's back face (z)
    frame_thickness: float = 8.0
    frame_gap: float = 3.0                # frame plate to housing back plate
    frame_height: float = 120.0           # frame plate reaches this far above A0
    frame_width: float | None = None      # default 2 x shaft diameter + 40
    gear_source: str = "teeth"            # "teeth" (gear engine) or "pitch" (placeholder: pitch curves)
    materials: tuple = tuple(PLANTER_MATERIALS.items())   # (role, material name) pairs

    def material(self, role: str) -> str:
        return dict(self.materials)[role]


@dataclass(frozen=True)
class PickerParts:
    """``[parts.picker]`` (mm; ``None`` = derived)."""

    link_width: float | None = None       # crank, coupler, rocker; default max(20, c/6)
    link_thickness: float = 8.0
    layer_gap: float = 2.0                # axial gap between link layers
    pin_diameter: float | None = None     # joint pins and bores; default 0.4 x link width
    rail_width: float = 24.0
    rail_overhang: float = 60.0           # rail length beyond F at its longest
    block_length: float = 60.0            # pivot block along the rail
    block_width: float = 44.0
    claw_length: float = 70.0             # claw bar to claw tip
    claw_width: float = 10.0              # claw finger in the plane of motion
    claw_thickness: float = 6.0           # claw finger across the row (z)
    bar_size: float = 20.0                # claw bar cross-section (square)
    frame_thickness: float = 10.0
    frame_margin: float = 40.0            # frame plate beyond the fixed pivots
    materials: tuple = tuple(PICKER_MATERIALS.items())    # (role, material name) pairs

    def material(self, role: str) -> str:
        return dict(self.materials)[role]


@dataclass(frozen=True)
class PartsConfig:
    planter: PlanterParts = field(default_factory=PlanterParts)
    picker: PickerParts = field(default_factory=PickerParts)
    library: dict = field(default_factory=lambda: dict(DEFAULT_MATERIALS))   # name -> Material


@dataclass(frozen=True)
class CheckConfig:
    """``[check]``: the interference sweep."""

    poses: int = 720                      # coarse poses per cycle
    refine: bool = True                   # golden-section refinement near minima, bisection of ranges
    contact_tolerance: float = 0.05       # clearance (mm) at or below which parts interfere
    warn_clearance: float = 1.0           # clearances below this (mm) are listed as tight
    refine_below: float = 25.0            # refine the angle of pairs closer than this (mm)
    sweep_tolerance: float = 0.02         # outline simplification allowed in the sweep (mm)
    search_length: float = 1000.0         # clearances above this (mm) are reported as this
    seedling_diameter: float = 20.0       # seedling planted one spacing earlier (mm)
    seedling_height: float = 100.0        # from the planting point upward (mm)
    tray_cell: float = 45.0               # tray cell opening (mm), square
    tray_wall: float = 3.0                # wall between cells (mm)
    tray_depth: float = 40.0              # cell depth (mm)
    insertion: float = 30.0               # claw tip depth into the cell at picking (mm; seed 001 Fig. 3: about 30)
    gear_mesh: bool = True                # verify the gear meshes (2D, gear engine)
    planter: bool = True
    picker: bool = True


_PLANTER_SPEC = {
    "gear_face": dict(lo=0, lo_open=True), "plate_thickness": dict(lo=0, lo_open=True),
    "wall_thickness": dict(lo=0, lo_open=True), "housing_margin": dict(lo=0),
    "axial_gap": dict(lo=0), "shaft_diameter": dict(lo=0, lo_open=True),
    "bore_clearance": dict(lo=0, hi=5), "arm_width": dict(lo=0, lo_open=True),
    "arm_thickness": dict(lo=0, lo_open=True), "arm_gap": dict(lo=0),
    "beak_depth": dict(lo=0, lo_open=True), "beak_z_offset": dict(lo=-1000),
    "frame_thickness": dict(lo=0, lo_open=True),
    "frame_gap": dict(lo=0), "frame_height": dict(lo=0), "frame_width": dict(lo=0, lo_open=True),
}
_PICKER_SPEC = {
    "link_width": dict(lo=0, lo_open=True), "link_thickness": dict(lo=0, lo_open=True),
    "layer_gap": dict(lo=0), "pin_diameter": dict(lo=0, lo_open=True),
    "rail_width": dict(lo=0, lo_open=True), "rail_overhang": dict(lo=0),
    "block_length": dict(lo=0, lo_open=True), "block_width": dict(lo=0, lo_open=True),
    "claw_length": dict(lo=0, lo_open=True), "claw_width": dict(lo=0, lo_open=True),
    "claw_thickness": dict(lo=0, lo_open=True), "bar_size": dict(lo=0, lo_open=True),
    "frame_thickness": dict(lo=0, lo_open=True), "frame_margin": dict(lo=0),
}


def _read_numbers(t: Table, cls, spec: dict):
    values = {}
    for f in fields(cls):
        if f.name in spec:
            kw: dict[str, Any] = dict(hi=10000.0)
            kw.update(spec[f.name])
            default: Any = f.default            # (a number: every field read here has one)
            values[f.name] = t.number(f.name, default, unit="mm", **kw)
    return values


def _read_materials(t: Table, defaults: dict, library: dict) -> tuple:
    """``[parts.<mechanism>.materials]``: part role -> a material name of the table."""
    mt = t.table("materials")
    out = {}
    for role, name in defaults.items():
        record_range(mt.key(role), "a material of the table (geargen/materials.py's, and "
                                   "[materials] adds more)")
        out[role] = lookup(library, mt.raw(role, name), mt.key(role)).name
    mt.done()
    return tuple(out.items())


#: The planter's gear roles: each must be of a material rated for gears.
GEAR_ROLES = ("sun", "planet", "idler")


def check_gear_materials(materials: dict, library: dict, key: str) -> None:
    """A gear of a material without sigma_Flim and sigma_Hlim is refused when the config is
    read (whether or not ``[machine]`` rates the gears): no gear ships unrated."""
    for role in GEAR_ROLES:
        m = library[materials[role]]
        if not m.gear_rated:
            rated = sorted(n for n, v in library.items() if v.gear_rated)
            raise ConfigError(f"{key}.{role}", m.name,
                              "a material rated for gears (sigma_Flim and sigma_Hlim given): "
                              + ", ".join(f'"{n}"' for n in rated))


def parts_config_from_table(t: Table, library: dict | None = None) -> PartsConfig:
    library = dict(DEFAULT_MATERIALS) if library is None else library
    pt = t.table("planter")
    pv = _read_numbers(pt, PlanterParts, _PLANTER_SPEC)
    pv["arm_layers"] = pt.string("arm_layers", "same", choices=("same", "split"))
    pv["gear_source"] = pt.string("gear_source", "teeth", choices=("teeth", "pitch"))
    pv["materials"] = _read_materials(pt, PLANTER_MATERIALS, library)
    check_gear_materials(dict(pv["materials"]), library, pt.key("materials"))
    pt.done()
    kt = t.table("picker")
    kv = _read_numbers(kt, PickerParts, _PICKER_SPEC)
    kv["materials"] = _read_materials(kt, PICKER_MATERIALS, library)
    kt.done()
    t.done()
    planter = PlanterParts(**pv)
    return PartsConfig(planter=planter, picker=PickerParts(**kv), library=library)


def check_config_from_table(t: Table, seedling=None) -> CheckConfig:
    """``[check]``; the tray's cell and depth and the planted seedling default to the pot of
    ``[seedling]`` (one pot for the machine)."""
    d = CheckConfig()
    if seedling is not None:
        d = replace(d, tray_cell=seedling.top_diameter, tray_depth=seedling.height,
                    seedling_diameter=seedling.canopy_diameter,
                    seedling_height=seedling.plant_height)
    cfg = CheckConfig(
        poses=t.number("poses", d.poses, lo=36, hi=100000, integer=True),
        refine=t.boolean("refine", d.refine),
        contact_tolerance=t.number("contact_tolerance", d.contact_tolerance, lo=0, hi=10, unit="mm"),
        warn_clearance=t.number("warn_clearance", d.warn_clearance, lo=0, hi=1000, unit="mm"),
        refine_below=t.number("refine_below", d.refine_below, lo=0, hi=1e6, unit="mm"),
        sweep_tolerance=t.number("sweep_tolerance", d.sweep_tolerance, lo=0, hi=1, unit="mm"),
        search_length=t.number("search_length", d.search_length, lo=1, hi=1e6, unit="mm"),
        seedling_diameter=t.number("seedling_diameter", d.seedling_diameter, lo=0, lo_open=True,
                                   hi=1000, unit="mm"),
        seedling_height=t.number("seedling_height", d.seedling_height, lo=0, lo_open=True,
                                 hi=2000, unit="mm"),
        tray_cell=t.number("tray_cell", d.tray_cell, lo=0, lo_open=True, hi=1000, unit="mm"),
        tray_wall=t.number("tray_wall", d.tray_wall, lo=0, lo_open=True, hi=100, unit="mm"),
        tray_depth=t.number("tray_depth", d.tray_depth, lo=0, lo_open=True, hi=1000, unit="mm"),
        insertion=t.number("insertion", d.insertion, lo=0, hi=1000, unit="mm"),
        gear_mesh=t.boolean("gear_mesh", d.gear_mesh),
        planter=t.boolean("planter", d.planter),
        picker=t.boolean("picker", d.picker))
    t.done()
    if cfg.insertion >= cfg.tray_depth:
        raise ConfigError(t.key("insertion"), cfg.insertion,
                          f"a depth below tray_depth = {cfg.tray_depth:g} mm")
    return cfg


@dataclass(frozen=True)
class GearSettings:
    """What the parts take from ``[gears]``, read by the gear engine's own validator.

    Attributes
    ----------
    config : geargen.gear_config.GearConfig
    face_width, bore : float or None
        ``[gears].face_width`` / ``bore`` when the config gives them (else the
        parts derive them from the design).
    """

    config: GearConfig
    face_width: float | None = None
    bore: float | None = None

    @property
    def module(self) -> float:
        return self.config.module


def gear_settings(config: dict) -> GearSettings:
    """``[gears]`` via :func:`geargen.gear_config.gears_of` (the one reader, the same
    defaults as ``geargen gears`` and the build's gear stage)."""
    cfg = gears_of(config)
    raw = config.get("gears")
    data = raw if isinstance(raw, dict) else {}
    if cfg.law != "planter":
        raise ConfigError("gears.law", cfg.law,
                          '"planter" when the config builds planter parts (the gears are the '
                          "planter's five-gear train)")
    return GearSettings(config=cfg, face_width=cfg.face_width if "face_width" in data else None,
                        bore=cfg.bore if "bore" in data else None)


def parts_and_check(config: dict) -> tuple[PartsConfig, CheckConfig]:
    root = Table(config)
    parts = parts_config_from_table(root.table("parts"), material_table(root.table("materials")))
    from linkage.seedling_config import seedling_config
    check = check_config_from_table(root.table("check"), seedling_config(config))
    return parts, check
