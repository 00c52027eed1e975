"""The ``[planter.duckbill]`` configuration table -> :class:`DuckbillSpec` (the duckbill's
spec, with its four ``EVENTS`` and the forms of their terms; designed by
:func:`linkage.duckbill.design_duckbill`).

Every key is validated here with its unit and range; errors name the dotted
key.  The table is optional: without it the defaults design the duckbill.
"""
from __future__ import annotations

from dataclasses import dataclass

from geargen.config import Table, record_range
from geargen.errors import ConfigError

#: The cam's motion laws by name (:mod:`linkage.cam_laws` computes them).
LAWS = ("cycloidal", "3-4-5", "modified-sine")
EVENTS = ("open_start", "fully_open", "close_start", "closed")
TIMING_FORMS = ('a number (idler angle chi, deg from target 1), "target N", "soil exit", '
                '"depth D" (first chi after target 1 where the rising tip is D mm below the '
                'soil line), each optionally followed by "+ X" or "- X" (deg of chi)')


@dataclass(frozen=True)
class DriveSpec:
    """``[planter.duckbill.drive]``, validated (mm)."""
    jaw_horn: float = 7.0          # r2: hinge to the horn pin on each jaw
    link_length: float = 16.0      # Ll: yoke link pin to jaw horn pin
    yoke_offset: float = 10.0      # c: rod pin above the link pins on the yoke (beak axis)
    transmission_limit: float = 40.0   # deg, smallest transmission angle allowed
    bar_width: float = 8.0         # rod, links and horns: flat bar width (the 4 mm pins' eyes) ...
    bar_thickness: float = 4.0     # ... and thickness (mass and parts)
    density: float = 7850.0        # kg/m^3, steel bar (the drive's links' masses)
    #: the drive's pins (ISO 2338 m6), mm: the follower horn sits jaw_ratio x jaw_horn from
    #: the Ø pin_diameter pivot, and a 6 mm horn pin would leave 0.98 mm of lever between
    #: the holes on the seed (4 mm: 1.98 mm)
    pin_diameter: float = 4.0


@dataclass(frozen=True)
class SpringSpec:
    """``[planter.duckbill.spring]``, validated."""
    wire_diameter: float | None = None   # mm; None: the smallest of WIRE_SERIES that passes
    preload_angle: float = 90.0          # deg of wind-up with the jaws closed
    leg_length: float = 15.0             # mm, each leg (one on the lever, one on a pin in the arm)
    min_contact_force: float = 5.0       # N, smallest roller-cam force allowed ...
    speed_factor: float = 1.5            # ... at this multiple of the design speed
    fatigue_safety: float = 1.2          # Gerber factor of safety required


@dataclass(frozen=True)
class DuckbillSpec:
    """``[planter.duckbill]``, validated (lengths mm, angles deg as in the config)."""
    timing: tuple = ("target 1", "target 1 + 40", "soil exit", "target 3 - 15")
    receiving_target: int = 3
    rise_law: str = "cycloidal"
    return_law: str = "cycloidal"
    pot_clearance: float = 3.0            # diametral, over the pot ([seedling]) at release
    hinge_height: float | None = None     # from the tip along the axis; None: length - hinge_margin
    hinge_offset: float | None = None     # from the axis; None: hinge_margin inside the outer edge
    sheet_thickness: float = 1.0
    max_jaw_angle: float = 30.0
    jaw_angle: float | None = None        # None: the angle the pot needs, rounded up to 0.5 deg
    jaw_ratio: float = 1.0                # the drive's ratio at mid-stroke (follower horn / jaw horn)
    base_radius: float = 45.0
    roller_radius: float = 6.0
    pivot_distance: float = 51.5          # ~ sqrt(base^2 + lever^2): lever square to the radius when closed
    pivot_angle: float = 0.0
    lever_length: float = 25.0
    pressure_angle_limit: float = 35.0
    curvature_margin: float = 3.0
    # parts (export/parts/duckbill.py)
    pin_diameter: float = 6.0             # hinge pins, lever pivot and roller axle
    hinge_margin: float = 8.0             # default hinge: this far inside the jaw's flange edges
    cam_thickness: float = 8.0
    lever_thickness: float = 5.0
    lever_width: float = 14.0
    fixing_hole_diameter: float = 5.5     # cam to housing, fixing plate to arm
    jaw_slit: float = 0.5                 # gap between the closed jaws' flanges at the axis
    drive: DriveSpec = DriveSpec()        # [planter.duckbill.drive]
    spring: SpringSpec = SpringSpec()     # [planter.duckbill.spring] (linkage.duckbill_spring)
    #: what linkage.duckbill_timing searches (open_start, fully_open, jaw_angle): the config
    #: reader lists those the user left out; built in code, nothing is searched
    search: tuple = ()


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
        record_range(t.key(name), TIMING_FORMS)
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


def drive_spec_from_table(t: Table) -> DriveSpec:
    """Read ``[planter.duckbill.drive]`` (``t`` a geargen.config.Table)."""
    D = DriveSpec()
    spec = DriveSpec(
        jaw_horn=t.number("jaw_horn", D.jaw_horn, lo=2.0, hi=50.0, unit="mm"),
        link_length=t.number("link_length", D.link_length, lo=5.0, hi=100.0, unit="mm"),
        yoke_offset=t.number("yoke_offset", D.yoke_offset, lo=5.0, hi=50.0, unit="mm"),
        transmission_limit=t.number("transmission_limit", D.transmission_limit, lo=0, hi=90,
                                    unit="deg"),
        bar_width=t.number("bar_width", D.bar_width, lo=3.0, hi=40.0, unit="mm"),
        bar_thickness=t.number("bar_thickness", D.bar_thickness, lo=1.0, hi=20.0, unit="mm"),
        density=t.number("density", D.density, lo=500.0, hi=20000.0, unit="kg/m^3"),
        pin_diameter=t.number("pin_diameter", D.pin_diameter, lo=4.0, hi=12.0, unit="mm"))
    t.done()
    return spec


def spring_spec_from_table(t: Table) -> SpringSpec:
    D = SpringSpec()
    spec = SpringSpec(
        wire_diameter=t.number("wire_diameter", None, lo=0.3, hi=8.0, unit="mm"),
        preload_angle=t.number("preload_angle", D.preload_angle, lo=5.0, hi=360.0, unit="deg"),
        leg_length=t.number("leg_length", D.leg_length, lo=3.0, hi=100.0, unit="mm"),
        min_contact_force=t.number("min_contact_force", D.min_contact_force, lo=0.0, hi=1000.0,
                                   unit="N"),
        speed_factor=t.number("speed_factor", D.speed_factor, lo=1.0, hi=5.0, unit=""),
        fatigue_safety=t.number("fatigue_safety", D.fatigue_safety, lo=1.0, hi=5.0, unit=""))
    t.done()
    return spec
