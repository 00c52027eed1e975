"""The soil's state, its presets and the cone-index calibration (SPEC §4b; the model is
:mod:`linkage.soil`'s docstring). Plain numbers: the ``[soil]`` reader validates and
calibrates a soil without loading numpy, which only :meth:`SoilParams.bearing_pressure` uses
(for arrays of depths). The model is :mod:`linkage.soil`; every name here is imported from
this module, its one home.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import ArrayLike


@dataclass(frozen=True)
class SoilParams:
    """The soil's state (see the module docstring).

    Attributes
    ----------
    name : what the soil is (a preset's name or "user").
    unit_weight : bulk unit weight gamma, kN/m^3.
    cohesion : c, kPa.
    friction_angle : internal friction angle phi, deg (> 0).
    metal_friction_angle : soil-steel friction angle delta, deg.
    adhesion_ratio : soil-steel adhesion c_a over c.
    wedge_factor : tip bearing pressure of the beak's wedge over q(d) of the cone.
    creep_speed : v_e of the rate regularisation, mm/s.
    reference_depth : z_ref, the depth the cone index is read at, mm.
    source : where the figures come from.
    """

    name: str
    unit_weight: float
    cohesion: float
    friction_angle: float
    metal_friction_angle: float
    adhesion_ratio: float = 0.5
    wedge_factor: float = 1.0
    creep_speed: float = 5.0
    reference_depth: float = 100.0
    source: str = ""

    # ---- derived coefficients (dimensionless)
    @property
    def K_p(self) -> float:
        return math.tan(math.radians(45.0 + 0.5 * self.friction_angle)) ** 2

    @property
    def K_0(self) -> float:
        return 1.0 - math.sin(math.radians(self.friction_angle))

    @property
    def N_q(self) -> float:
        return math.exp(math.pi * math.tan(math.radians(self.friction_angle))) * self.K_p

    @property
    def N_c(self) -> float:
        t = math.tan(math.radians(self.friction_angle))
        return (self.N_q - 1.0) / t if t > 0 else 2.0 + math.pi

    # ---- SI-per-mm values
    @property
    def gamma(self) -> float:
        """N/mm^3."""
        return self.unit_weight * 1e-6

    @property
    def c(self) -> float:
        """N/mm^2."""
        return self.cohesion * 1e-3

    @property
    def adhesion(self) -> float:
        """c_a, N/mm^2."""
        return self.adhesion_ratio * self.c

    def bearing_pressure(self, depth: ArrayLike) -> np.ndarray:
        """q(z) = c N_c + gamma z N_q (MPa) at depth z (mm)."""
        import numpy as np
        return self.c * self.N_c + self.gamma * np.asarray(depth, float) * self.N_q

    @property
    def cone_index(self) -> float:
        """The cone index this soil reads at the reference depth, MPa."""
        return float(self.bearing_pressure(self.reference_depth))

    def as_dict(self) -> dict:
        return {"name": self.name, "unit_weight_kN_m3": self.unit_weight,
                "cohesion_kPa": self.cohesion, "friction_angle_deg": self.friction_angle,
                "metal_friction_angle_deg": self.metal_friction_angle,
                "adhesion_ratio": self.adhesion_ratio, "wedge_factor": self.wedge_factor,
                "creep_speed_mm_s": self.creep_speed, "reference_depth_mm": self.reference_depth,
                "cone_index_MPa": self.cone_index, "K_p": self.K_p, "K_0": self.K_0,
                "N_c": self.N_c, "N_q": self.N_q, "source": self.source}


def calibrate_cone_index(base: SoilParams, cone_index: float, name: str | None = None) -> SoilParams:
    """``base`` with the cohesion that makes its cone index ``cone_index`` (MPa) at z_ref:
    c = (q_c - gamma z_ref N_q) / N_c (ValueError if q_c is below the friction part alone)."""
    c = (cone_index - base.gamma * base.reference_depth * base.N_q) / base.N_c
    if c < 0:
        raise ValueError(f"a cone index of {cone_index:g} MPa is below gamma z_ref N_q = "
                         f"{base.gamma * base.reference_depth * base.N_q:.4g} MPa of a cohesionless "
                         f"soil with phi = {base.friction_angle:g} deg")
    return replace(base, cohesion=c * 1e3, name=name or f"{base.name}, cone index {cone_index:g} MPa")


#: Soil textures (the state but the cohesion, which the cone index sets):
#: unit weight, friction angles and adhesion of McKyes, *Soil Cutting and Tillage* (1985),
#: ch. 2 and Table 2.1 (sandy loam phi 28-33 deg, soil-steel delta about 2/3 phi, c_a about
#: c / 2), Wong, *Theory of Ground Vehicles* (4th ed. 2008) Table 2.3 (sandy loam c 1.7-5 kPa,
#: phi 29-31 deg); cone indices of ASABE EP542 / S313.3 readings: a freshly tilled seedbed
#: 0.1-0.5 MPa, a firm untilled loam 1-2 MPa (2 MPa is the usual root-growth limit, Taylor and
#: Gardner 1963).
SANDY_LOAM = SoilParams(name="tilled sandy loam", unit_weight=14.0, cohesion=0.0,
                        friction_angle=30.0, metal_friction_angle=22.0,
                        source="McKyes 1985 Table 2.1; Wong 2008 Table 2.3; ASABE EP542")
FIRM_LOAM = SoilParams(name="firm loam", unit_weight=17.0, cohesion=0.0, friction_angle=32.0,
                       metal_friction_angle=24.0,
                       source="McKyes 1985 Table 2.1; ASABE EP542; Taylor and Gardner 1963")
#: preset name -> (texture, cone index MPa at z_ref = 100 mm).
#: Seed 000's field (its §4: a sandy soil, "松软" soft and loose) reads about 0.1 MPa: the
#: cohesion this gives, 2.5 kPa, lies inside Wong's 1.7-5 kPa for sandy loam.
PRESET_CONE_INDEX = {"tilled sandy loam": (SANDY_LOAM, 0.1), "firm loam": (FIRM_LOAM, 1.0)}
#: The documented range of soil strength (cone index, MPa) of the safety curve.
CONE_INDEX_RANGE = (0.05, 2.0)


def soil_preset(name: str) -> SoilParams:
    """A preset soil: its texture calibrated to its cone index."""
    texture, q_c = PRESET_CONE_INDEX[name]
    return calibrate_cone_index(texture, q_c, name=name)
