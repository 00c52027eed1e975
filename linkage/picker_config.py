"""The ``[picker]`` table -> :class:`PickerConfig` (the :mod:`linkage.planter_config`
convention: one module reads the table; errors name the dotted key)."""
from __future__ import annotations

from dataclasses import dataclass, field

from geargen.config import Table
from geargen.errors import ConfigError


@dataclass(frozen=True)
class PickerCriteriaConfig:
    """The inputs of seed 001's picker criteria (:mod:`linkage.picker_criteria`); mm, deg, s.

    Attributes
    ----------
    tray_cog_height : (min, max) height h of the loaded tray's centre of gravity above its base
        (seed 001 §2.1, Fig. 7: measured 30.15-69.25 mm over its plant heights and moistures).
    tray_support_distance : l_rt, O to the profile rod's support R along the tray (default
        112.5 = 2.5 cells of 45 mm: the rod in the lowest of six cell rows).
    tray_support_height : l_tq, R above the tray base (not printed in seed 001; 0.97 mm with
        the 112.5 mm above reproduces its alpha = 31.25 deg).
    tray_cell_bottom : the cell's floor width (default 24 mm: with the 45 mm opening and 40 mm
        depth the wall taper is 14.7 deg, seed 001's falling limit 75.3 deg).
    tray_friction_angle : pot on cell wall; 0 (default) counts no friction (the safe side).
    grip_tolerance : the claws grip while within this of the pick point (default 2 mm).
    cylinder_stroke_time : the claw cylinder's stroke closing the needles (default 0.12 s:
        30 mm at 300 mm/s, inside the 50-500 mm/s of small-bore pneumatic cylinders in SMC's
        and Festo's catalogues, plus about 0.02 s valve response).
    throw_speed_limit, throw_accel_limit : the claws' horizontal speed and acceleration at the
        throw (seed 001 §2.3: "close to 0"; defaults 1 mm/s and 0.1 g = 980.665 mm/s^2, under
        which a pot hanging on the needles leans less than atan(0.1) = 5.7 deg).
    """

    tray_cog_height: tuple = (30.15, 69.25)
    tray_support_distance: float = 112.5
    tray_support_height: float = 0.97
    tray_cell_bottom: float = 24.0
    tray_friction_angle: float = 0.0
    grip_tolerance: float = 2.0
    cylinder_stroke_time: float = 0.12
    throw_speed_limit: float = 1.0
    throw_accel_limit: float = 980.665


def _criteria_from_table(t: Table) -> PickerCriteriaConfig:
    d = PickerCriteriaConfig()
    h = t.numbers("tray_cog_height", list(d.tray_cog_height), length=2, lo=0, hi=1000, unit="mm")
    if h[0] > h[1]:
        raise ConfigError(t.key("tray_cog_height"), list(h), "[min, max] with min <= max (mm)")
    return PickerCriteriaConfig(
        tray_cog_height=(float(h[0]), float(h[1])),
        tray_support_distance=t.number("tray_support_distance", d.tray_support_distance, lo=0,
                                       lo_open=True, hi=5000, unit="mm"),
        tray_support_height=t.number("tray_support_height", d.tray_support_height, lo=-1000,
                                     hi=1000, unit="mm"),
        tray_cell_bottom=t.number("tray_cell_bottom", d.tray_cell_bottom, lo=0, hi=1000, unit="mm"),
        tray_friction_angle=t.number("tray_friction_angle", d.tray_friction_angle, lo=0, hi=60,
                                     unit="deg"),
        grip_tolerance=t.number("grip_tolerance", d.grip_tolerance, lo=0, lo_open=True, hi=100,
                                unit="mm"),
        cylinder_stroke_time=t.number("cylinder_stroke_time", d.cylinder_stroke_time, lo=0,
                                      hi=10, unit="s"),
        throw_speed_limit=t.number("throw_speed_limit", d.throw_speed_limit, lo=0, hi=1e5,
                                   unit="mm/s"),
        throw_accel_limit=t.number("throw_accel_limit", d.throw_accel_limit, lo=0, hi=1e6,
                                   unit="mm/s^2"))


@dataclass(frozen=True)
class PickerConfig:
    """The validated ``[picker]`` table (lengths mm, angles deg, speed r/min).

    Either (c, psi, K, gamma_min) for synthesis or (a, b, c, d) directly; the
    other group is None.  Exactly one of alpha0, f1, F defines the rail
    (given several, they must agree); f2 is only a check value.
    """

    c: float
    psi: float | None
    K: float | None
    gamma_min: float | None
    a: float | None
    b: float | None
    d: float | None
    e: float
    alpha0: float | None
    f1: float | None
    F: tuple[float, float] | None
    f2: float | None
    alpha2: float
    tray_angle: float | None
    g: float
    speed_rpm: float
    claws: int
    claw_pitch: float
    pick_at: str
    branch: str
    crank_direction: str
    samples: int
    criteria: PickerCriteriaConfig = field(default_factory=PickerCriteriaConfig)


def picker_config_from_table(table: Table) -> PickerConfig:
    """Read and validate a ``[picker]`` table (pass ``Table(data, "picker")``).

    Raises
    ------
    ConfigError
        Naming the key and what is allowed, for every bad or conflicting value.
    """
    t = table
    direct = [k for k in ("a", "b", "d") if t.has(k)]
    synth = [k for k in ("psi", "K", "gamma_min") if t.has(k)]
    c = t.number("c", lo=0, lo_open=True, unit="mm")
    a: float | None
    b: float | None
    d: float | None
    psi: float | None
    K: float | None
    if direct:
        if synth:
            raise ConfigError(t.key(synth[0]), t.data[synth[0]],
                              "not allowed with a, b, c, d given directly (psi, K and gamma_min "
                              "are then derived); give either c, psi, K, gamma_min or a, b, c, d")
        a = t.number("a", lo=0, lo_open=True, unit="mm")
        b = t.number("b", lo=0, lo_open=True, unit="mm")
        d = t.number("d", lo=0, lo_open=True, unit="mm")
        # (read though absent, so each key's range is known to `geargen example`)
        psi = t.number("psi", None, lo=0, hi=180, lo_open=True, hi_open=True, unit="deg")
        K = t.number("K", None, lo=1, hi=10, hi_open=True)
        gamma_min = t.number("gamma_min", None, lo=0, hi=90, lo_open=True, hi_open=True, unit="deg")
    else:
        a = t.number("a", None, lo=0, lo_open=True, unit="mm")      # all absent here
        b = t.number("b", None, lo=0, lo_open=True, unit="mm")
        d = t.number("d", None, lo=0, lo_open=True, unit="mm")
        psi = t.number("psi", lo=0, hi=180, lo_open=True, hi_open=True, unit="deg")
        K = t.number("K", 1.0, lo=1, hi=10, hi_open=True)
        gamma_min = t.number("gamma_min", lo=0, hi=90, lo_open=True, hi_open=True, unit="deg")
    e = t.number("e", lo=0, lo_open=True, unit="mm")
    rail_keys = [k for k in ("alpha0", "f1", "F") if t.has(k)]
    if not rail_keys:
        raise ConfigError(t.key("alpha0"), None,
                          "required: give the rail swing alpha0 (deg), or f1 (mm), or F = [x, y] (mm)")
    alpha0 = t.number("alpha0", None, lo=0, hi=180, lo_open=True, hi_open=True, unit="deg")
    f1 = t.number("f1", None, lo=0, lo_open=True, unit="mm")
    F = t.numbers("F", None, length=2, unit="mm")
    f2 = t.number("f2", None, lo=0, lo_open=True, unit="mm")
    alpha2 = t.number("alpha2", 90.0, lo=0, hi=180, lo_open=True, hi_open=True, unit="deg")
    tray_angle = t.number("tray_angle", None if F is not None else 50.0, lo=0, hi=90,
                          lo_open=True, hi_open=True, unit="deg")
    g = t.number("g", lo=0, unit="mm")
    speed = t.number("speed_rpm", lo=0, hi=600, lo_open=True, unit="r/min")
    claws = t.number("claws", 6, lo=1, hi=100, integer=True)
    pitch = t.number("claw_pitch", 90.0, lo=0, lo_open=True, unit="mm")
    pick_at = t.string("pick_at", "folded", choices=("folded", "extended"))
    branch = t.string("branch", "up", choices=("up", "down"))
    direction = t.string("crank_direction", "ccw", choices=("ccw", "cw"))
    samples = t.number("samples", 720, lo=8, hi=200000, integer=True)
    criteria = _criteria_from_table(t)
    t.done()
    return PickerConfig(c=c, psi=psi, K=K, gamma_min=gamma_min, a=a, b=b, d=d, e=e,
                        alpha0=alpha0, f1=f1, F=F, f2=f2, alpha2=alpha2, tray_angle=tray_angle,
                        g=g, speed_rpm=speed, claws=claws, claw_pitch=pitch, pick_at=pick_at,
                        branch=branch, crank_direction=direction, samples=samples,
                        criteria=criteria)


def picker_config(config: dict) -> PickerConfig:
    """``[picker]`` of a whole parsed config file."""
    if "picker" not in config:
        raise ConfigError("picker", None, "a [picker] table is required (see: geargen example picker)")
    return picker_config_from_table(Table(config["picker"], "picker"))
