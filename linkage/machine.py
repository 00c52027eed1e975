"""The transplanter as one machine: the ``[machine]`` table and the speed chain (SPEC §4b).

Speed chain: one carrier turn plants two seedlings (two beaks) over S0 of
travel, so at forward speed v (mm/s)

    carrier r/min          = 60 v / S0
    plants/min per row     = 2 x carrier r/min          (= 60 v / plant spacing)
    picker plants/min/row  = claws x crank r/min         (seed 001: 6 x 15 = 90)

The picker must deliver what the planter plants, within the buffer speed_margin
either way: (1 - margin) x planter <= picker <= (1 + margin) x planter.  Under-supply
leaves empty beaks (missed plants); over-supply piles seedlings up in the guide as
surely (with no distributor buffer, margin 0: the rates must be equal).  Seed 000's field figures (80
plants/min, 180 mm/s, 88.5 mm spacing) do not agree with each other; the
chain reports what the design gives.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from geargen.config import Table
from geargen.errors import ConfigError

if TYPE_CHECKING:
    from linkage.seedling_config import Seedling

#: plants/min: rounding allowed when the picker's rate is compared with the planter's.
RATE_SLACK = 1e-9

#: Standard gravity (m/s^2).
GRAVITY = 9.80665


@dataclass(frozen=True)
class MachineConfig:
    """``[machine]`` (mm, s, kg, N).

    Attributes
    ----------
    forward_speed : travel speed of the machine over the soil (mm/s).
    rows : planting rows of the machine (one planter and one picker per row).
    speed_margin : mismatch of the picker's delivery allowed either way, as a fraction of
        the planter's rate (the buffer between them; 0: equal rates).
    beak_width : beak width across the row the soil acts on (mm); None = the beak part's depth.
    seedling_mass : pot seedling carried by the beak from target 3 to target 1 (kg).
    application_factor : K_A on the mesh loads for the gear rating (ISO 6336-6 Table A.1:
        uniform drive, moderate-to-heavy shocks of a soil-engaging tool: 1.5-1.75).
    design_hours : service life the gears are rated for (h of running; Miner's rule).
    target_safety : safety factor the face-width recommendation aims at.
    samples : carrier / crank angles per cycle of the load analysis.
    drop_height : free fall from the claw at the throw to the beak opening at target 3 (mm);
        None = no hand-over placement.
    arrival_window : +- s around the seedling's arrival the beak must stay under the guide.
    picker_D : the picker's rocker pivot D in the planter frame (mm), if the user fixes it;
        None = placed from the drop point.
    reach_tolerance : how far a given picker_D may put the drop point off (mm).
    guide_width : width of the seedling guide's column above the beak (mm).
    guide_clearance : the guide's exit above the highest point the planter sweeps in it (mm).
    distributor_drive : how the distributor's turntable is driven (with a ``[distributor]``):
        "chain" (a roller chain and bevel pair from the carrier's shaft, ratio cups/2 : 1:
        phase-locked, drift only by slack and backlash) or "motor" (its own motor, locked
        to the carrier by a controller); the report gives the phase budget either must hold.
    distributor_phase : turntable angle (deg) added to the designed phase (0: as designed).
    """

    forward_speed: float
    rows: int = 1
    speed_margin: float = 0.0
    beak_width: float | None = None
    seedling_mass: float = 0.03
    application_factor: float = 1.5
    design_hours: float = 2000.0
    target_safety: float = 1.5
    samples: int = 720
    drop_height: float | None = None
    # not a key: build --synth sets it, so that drop_height is a least value the synthesised
    # planter may raise (the picker is placed from it; no other part depends on it)
    drop_height_at_least: bool = False
    arrival_window: float = 0.05
    picker_D: tuple | None = None
    reach_tolerance: float = 1.0
    guide_width: float = 40.0
    guide_clearance: float = 5.0
    distributor_drive: str = "chain"
    distributor_phase: float = 0.0


def machine_config_from_table(t: Table, seedling: Seedling | None = None) -> MachineConfig:
    """Read and validate ``[machine]`` (pass ``Table(data, "machine")``); the seedling's mass
    defaults to the pot of ``[seedling]``."""
    d = MachineConfig(forward_speed=0.0,
                      seedling_mass=seedling.mass if seedling is not None else 0.03)
    if t.has("soil_resistance"):
        raise ConfigError(t.key("soil_resistance"), t.raw("soil_resistance"),
                          "replaced by the [soil] table (an axial and a lateral term with a "
                          "calibration route, SPEC §4b): see `geargen example seed`")
    cfg = MachineConfig(
        forward_speed=t.number("forward_speed", lo=0, lo_open=True, hi=5000, unit="mm/s"),
        rows=t.number("rows", d.rows, lo=1, hi=100, integer=True),
        speed_margin=t.number("speed_margin", d.speed_margin, lo=0, hi=1, hi_open=True),
        beak_width=t.number("beak_width", None, lo=0, lo_open=True, hi=1000, unit="mm"),
        seedling_mass=t.number("seedling_mass", d.seedling_mass, lo=0, hi=10, unit="kg"),
        application_factor=t.number("application_factor", d.application_factor, lo=1, hi=5),
        design_hours=t.number("design_hours", d.design_hours, lo=1, hi=1e6, unit="h"),
        target_safety=t.number("target_safety", d.target_safety, lo=0, lo_open=True, hi=100),
        samples=t.number("samples", d.samples, lo=36, hi=100000, integer=True),
        drop_height=t.number("drop_height", None, lo=0, lo_open=True, hi=5000, unit="mm"),
        arrival_window=t.number("arrival_window", d.arrival_window, lo=0, hi=10, unit="s"),
        picker_D=t.numbers("picker_D", None, length=2, unit="mm"),
        reach_tolerance=t.number("reach_tolerance", d.reach_tolerance, lo=0, hi=1000, unit="mm"),
        guide_width=t.number("guide_width", d.guide_width, lo=0, lo_open=True, hi=1000, unit="mm"),
        guide_clearance=t.number("guide_clearance", d.guide_clearance, lo=0, hi=1000, unit="mm"),
        distributor_drive=t.string("distributor_drive", d.distributor_drive,
                                   choices=("chain", "motor")),
        distributor_phase=t.number("distributor_phase", d.distributor_phase, lo=-360, hi=360,
                                   unit="deg"))
    t.done()
    return cfg


@dataclass(frozen=True)
class SpeedChain:
    """The machine's speeds (r/min, plants/min, mm/s) and the verdict."""

    forward_speed: float
    S0: float
    carrier_rpm: float
    plants_per_min_per_row: float
    plant_spacing: float
    rows: int
    picker_crank_rpm: float | None
    claws: int | None
    picker_plants_per_min_per_row: float | None
    speed_margin: float
    crank_rpm_needed: float | None
    shortfall_per_min: float | None
    excess_per_min: float | None = None      # picker - (1 + margin) x planter (> 0: over)

    @property
    def ok(self) -> bool:
        """The picker delivers what the planter plants, within (1 -+ margin)."""
        return (self.shortfall_per_min is not None and self.shortfall_per_min <= RATE_SLACK
                and self.excess_per_min is not None and self.excess_per_min <= RATE_SLACK)

    @property
    def over(self) -> bool:
        return self.excess_per_min is not None and self.excess_per_min > RATE_SLACK

    def mismatch(self) -> str:
        """What fails, with both rates and the buffer ("" when the rates match)."""
        if self.ok or self.picker_plants_per_min_per_row is None:
            return ""
        p, n, m = self.picker_plants_per_min_per_row, self.plants_per_min_per_row, self.speed_margin
        if self.over:
            return (f"picker delivers {p:.2f} plants/min per row > planter plants {n:.2f} "
                    f"(+{m:.0%} buffer, at most {(1 + m) * n:.2f}): over-supply piles seedlings up; "
                    f"the crank needs {self.crank_rpm_needed:.2f} r/min")
        return (f"picker delivers {p:.2f} plants/min per row < planter plants {n:.2f} "
                f"(-{m:.0%} buffer, at least {(1 - m) * n:.2f}): empty beaks; the crank needs "
                f"{self.crank_rpm_needed:.2f} r/min")

    @property
    def plants_per_min(self) -> float:
        return self.plants_per_min_per_row * self.rows

    def text(self) -> str:
        head = (f"planter {self.plants_per_min_per_row:.2f} plants/min per row "
                f"(carrier {self.carrier_rpm:.2f} r/min at {self.forward_speed:g} mm/s, "
                f"S0 = {self.S0:g} mm)")
        if self.picker_plants_per_min_per_row is None:
            return head + "; no picker"
        tail = (f"; picker {self.claws} claws x {self.picker_crank_rpm:g} r/min = "
                f"{self.picker_plants_per_min_per_row:.2f} plants/min per row")
        if self.ok:
            return head + tail + f" matches (within {self.speed_margin:.0%})"
        return head + tail + f": MISMATCH, {self.mismatch()}"


def carrier_rpm(forward_speed: float, S0: float) -> float:
    """Carrier r/min = 60 v / S0 (v in mm/s, S0 in mm per carrier turn)."""
    return 60.0 * forward_speed / S0


def speed_chain(forward_speed: float, S0: float, claws: int | None = None,
                crank_rpm: float | None = None, rows: int = 1,
                speed_margin: float = 0.0) -> SpeedChain:
    """The speed chain of SPEC §4b (the picker part only when claws and crank_rpm are given)."""
    n = carrier_rpm(forward_speed, S0)
    plants = 2.0 * n
    if claws is None or crank_rpm is None:
        picker = needed = short = excess = None
    else:
        picker = claws * crank_rpm
        short = (1.0 - speed_margin) * plants - picker
        excess = picker - (1.0 + speed_margin) * plants
        needed = plants / claws                      # the crank speed that matches exactly
    return SpeedChain(forward_speed=forward_speed, S0=S0, carrier_rpm=n,
                      plants_per_min_per_row=plants, plant_spacing=S0 / 2.0, rows=rows,
                      picker_crank_rpm=crank_rpm, claws=claws,
                      picker_plants_per_min_per_row=picker, speed_margin=speed_margin,
                      crank_rpm_needed=needed, shortfall_per_min=short, excess_per_min=excess)
