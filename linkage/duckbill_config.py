"""The ``[planter.duckbill]`` configuration table -> :class:`linkage.duckbill.DuckbillSpec`.

Every key is validated here with its unit and range; errors name the dotted
key.  The table is optional: without it the defaults design the duckbill.
"""
from __future__ import annotations

from geargen.config import ConfigError, Table
from linkage.cam_laws import LAWS
from linkage.duckbill import EVENTS, TIMING_FORMS, DuckbillSpec
from linkage.duckbill_drive import drive_spec_from_table
from linkage.duckbill_spring import spring_spec_from_table

_D = DuckbillSpec()


#: Keys that moved to ``[seedling]`` (one pot for the whole machine) -> their new name.
MOVED = {"pot_diameter": "seedling.top_diameter", "pot_height": "seedling.height"}


def duckbill_spec_from_table(t: Table) -> DuckbillSpec:
    """Read and validate ``[planter.duckbill]`` (``t`` is that table)."""
    for old, new in MOVED.items():
        if t.has(old):
            raise ConfigError(t.key(old), t.raw(old), f"not a duckbill key any more: the pot is "
                              f"the machine's [seedling] table; give {new} there")
    timing = []
    for name, default in zip(EVENTS, _D.timing):
        value = t.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise ConfigError(t.key(name), value, TIMING_FORMS)
        if isinstance(value, (int, float)) and not -360.0 <= value <= 360.0:
            raise ConfigError(t.key(name), value, "an idler angle chi in [-360, 360] deg")
        timing.append(value)
    searchable = ("open_start", "fully_open", "jaw_angle")     # linkage.duckbill_timing
    spec = DuckbillSpec(
        search=tuple(k for k in searchable if not t.has(k)),
        timing=tuple(timing),
        receiving_target=t.number("receiving_target", _D.receiving_target, lo=2,
                                  unit="(target number)", integer=True),
        rise_law=t.string("rise_law", _D.rise_law, choices=LAWS),
        return_law=t.string("return_law", _D.return_law, choices=LAWS),
        pot_clearance=t.number("pot_clearance", _D.pot_clearance, lo=0, unit="mm"),
        hinge_height=t.number("hinge_height", None, lo=0, lo_open=True, unit="mm"),
        hinge_offset=t.number("hinge_offset", None, lo=0, unit="mm"),
        sheet_thickness=t.number("sheet_thickness", _D.sheet_thickness, lo=0.2, hi=5.0, unit="mm"),
        max_jaw_angle=t.number("max_jaw_angle", _D.max_jaw_angle, lo=0, hi=80, lo_open=True,
                               unit="deg"),
        jaw_angle=t.number("jaw_angle", None, lo=0, hi=80, lo_open=True, unit="deg"),
        jaw_ratio=t.number("jaw_ratio", _D.jaw_ratio, lo=0.1, hi=10.0, unit=""),
        base_radius=t.number("base_radius", _D.base_radius, lo=0, lo_open=True, unit="mm"),
        roller_radius=t.number("roller_radius", _D.roller_radius, lo=0, lo_open=True, unit="mm"),
        pivot_distance=t.number("pivot_distance", _D.pivot_distance, lo=0, lo_open=True, unit="mm"),
        pivot_angle=t.number("pivot_angle", _D.pivot_angle, lo=-180, hi=180, unit="deg"),
        lever_length=t.number("lever_length", _D.lever_length, lo=0, lo_open=True, unit="mm"),
        pressure_angle_limit=t.number("pressure_angle_limit", _D.pressure_angle_limit, lo=0,
                                      hi=89, lo_open=True, unit="deg"),
        curvature_margin=t.number("curvature_margin", _D.curvature_margin, lo=0, unit="mm"),
        pin_diameter=t.number("pin_diameter", _D.pin_diameter, lo=1, hi=30, unit="mm"),
        hinge_margin=t.number("hinge_margin", _D.hinge_margin, lo=0, unit="mm"),
        cam_thickness=t.number("cam_thickness", _D.cam_thickness, lo=0, lo_open=True, unit="mm"),
        lever_thickness=t.number("lever_thickness", _D.lever_thickness, lo=0, lo_open=True,
                                 unit="mm"),
        lever_width=t.number("lever_width", _D.lever_width, lo=0, lo_open=True, unit="mm"),
        fixing_hole_diameter=t.number("fixing_hole_diameter", _D.fixing_hole_diameter, lo=1,
                                      hi=30, unit="mm"),
        jaw_slit=t.number("jaw_slit", _D.jaw_slit, lo=0, hi=5, unit="mm"),
        drive=drive_spec_from_table(t.table("drive")),
        spring=spring_spec_from_table(t.table("spring")))
    t.done()
    if spec.roller_radius >= spec.base_radius:
        raise ConfigError(t.key("roller_radius"), spec.roller_radius,
                          f"smaller than base_radius = {spec.base_radius:g} mm")
    if spec.lever_width <= spec.pin_diameter + 2.0:
        raise ConfigError(t.key("lever_width"), spec.lever_width,
                          f"wider than pin_diameter + 2 mm ({spec.pin_diameter + 2:g} mm)")
    return spec


def duckbill_spec(config: dict) -> DuckbillSpec:
    """``[planter.duckbill]`` of a whole parsed config (defaults when absent)."""
    root = Table(config)
    planter = Table(root.raw("planter", {}), "planter")
    return duckbill_spec_from_table(planter.table("duckbill"))
