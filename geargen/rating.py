"""Gear rating beyond the peak: per-tooth load spectra, alternating bending, life by Miner.

- **S-N curves** of the shape of ISO 6336-2 (contact, life factor Z_NT) and ISO 6336-3
  (bending, Y_NT): a straight line in log-log from the static point (N_s, f_s) to the knee
  (N_k, 1), flat (the endurance limit) beyond.  Through-hardened and quenched-and-tempered
  steels (ISO's "St, V, GGG perl."): bending 2.5 at 1e4 to 1 at 3e6, contact 1.6 at 1e5 to
  1 at 5e7 (exponents 6.2 and 13.2, the values ISO 6336-6 quotes); case-hardened steels
  (Eh): bending 2.5 at 1e3 to 1 at 3e6, contact as above; plastics: 2 at 1e4 to 1 at 1e7
  (the order of VDI 2736-2's curves at 20-40 degC, indicative; the material's limits are
  its values at 1e7 cycles).  A stress at or above the static point fails in one cycle.
- **Miner's rule** (elementary, ISO 6336-6 Annex A): damage D = sum n_i / N_i, no damage
  below the endurance limit; life = 1 / D per unit of the spectrum.
- **Alternating bending** (ISO 6336-3:2019 clause 9, mean stress influence factor):
  Y_M = 1 / (1 - R (1 - M) / (1 + M)), R = -(smaller)/(larger) flank root stress of the
  tooth, M = 0.4 the mean stress ratio, so Y_M = 0.7 for the fully reversed load of an idler
  (ISO's value for idlers) and 1 for a tooth loaded on one flank only.

Pure math; stresses MPa.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

#: class -> {"F": ((N_static, factor), (N_knee, 1.0)), "H": ...} (see the module docstring).
SN_CURVES: dict[str, dict[str, SNCurve]] = {
    "through-hardened": {"F": ((1e4, 2.5), (3e6, 1.0)), "H": ((1e5, 1.6), (5e7, 1.0))},
    "case-hardened": {"F": ((1e3, 2.5), (3e6, 1.0)), "H": ((1e5, 1.6), (5e7, 1.0))},
    "plastic": {"F": ((1e4, 2.0), (1e7, 1.0)), "H": ((1e4, 2.0), (1e7, 1.0))},
}
#: An S-N curve: ((N_static, static factor), (N_knee, 1.0)).
SNCurve = tuple[tuple[float, float], tuple[float, float]]
#: ISO 6336-3 mean stress ratio M giving Y_M = 0.7 at R = -1.
MEAN_STRESS_RATIO = 0.4


def sn_exponent(curve: SNCurve) -> float:
    """k of N = N_k (sigma_lim / sigma)^k on the sloped part."""
    (Ns, fs), (Nk, _) = curve
    return math.log(Nk / Ns) / math.log(fs)


def cycles_to_failure(stress: ArrayLike, limit: float | np.ndarray, curve: SNCurve) -> np.ndarray:
    """N(sigma) of the S-N curve at endurance limit ``limit`` (inf below it, 1 above static)."""
    (Ns, fs), (Nk, _) = curve
    s = np.asarray(stress, float)
    k = sn_exponent(curve)
    ratio = np.minimum(limit / np.maximum(s, 1e-300), 1.0)     # <= 1: no overflow
    N = np.where(s <= limit, np.inf, Nk * ratio ** k)
    return np.where(s >= fs * limit, 1.0, N)


def miner_damage(stress: ArrayLike, cycles: ArrayLike, limit: float | np.ndarray, curve: SNCurve
                 ) -> np.ndarray:
    """D = sum over the last axis of n_i / N(sigma_i)."""
    return np.sum(np.asarray(cycles, float) / cycles_to_failure(stress, limit, curve), axis=-1)


def mean_stress_factor(ratio: ArrayLike, M: float = MEAN_STRESS_RATIO) -> np.ndarray:
    """Y_M for a stress ratio ``ratio`` = R in [-1, 0] (ISO 6336-3)."""
    R = np.clip(np.asarray(ratio, float), -1.0, 0.0)
    return 1.0 / (1.0 - R * (1.0 - M) / (1.0 + M))


@dataclass(frozen=True)
class ToothSpectrum:
    """One gear's teeth over one cycle: E engagement events per tooth (a mesh each).

    root, contact : (E, teeth) MPa, the stress of each engagement (0: no load).
    flank : (E, teeth) +1/-1, which flank the engagement loads (the sign of its moment
        about the gear's centre).
    load : (E, teeth) N, the largest normal tooth force of the engagement (None: not kept).
    """

    root: np.ndarray
    contact: np.ndarray
    flank: np.ndarray
    load: np.ndarray | None = None

    @property
    def flank_roots(self) -> tuple[np.ndarray, np.ndarray]:
        """Largest root stress per tooth on the + and - flank."""
        plus = np.max(np.where(self.flank > 0, self.root, 0.0), axis=0)
        minus = np.max(np.where(self.flank < 0, self.root, 0.0), axis=0)
        return plus, minus

    @property
    def stress_ratio(self) -> np.ndarray:
        """R per tooth: -(smaller flank's)/(larger flank's) root stress (0: one flank)."""
        p, m = self.flank_roots
        big = np.maximum(p, m)
        return np.where(big > 0, -np.minimum(p, m) / np.where(big > 0, big, 1.0), 0.0)

    @property
    def Y_M(self) -> np.ndarray:
        return mean_stress_factor(self.stress_ratio)


@dataclass(frozen=True)
class ToothLife:
    """Per-tooth safety and life of one gear."""

    Y_M: np.ndarray                 # (teeth,)
    safety_bending: np.ndarray      # (teeth,) sigma_Flim Y_M / max root stress
    safety_bending_no_YM: np.ndarray
    safety_contact: np.ndarray      # (teeth,)
    damage_bending: np.ndarray      # (teeth,) Miner damage per cycle
    damage_contact: np.ndarray
    cycles_per_hour: float

    @property
    def life_hours_per_tooth(self) -> np.ndarray:
        D = np.maximum(self.damage_bending, self.damage_contact)
        with np.errstate(divide="ignore"):
            return np.where(D > 0, 1.0 / np.where(D > 0, D, 1.0) / self.cycles_per_hour, np.inf)

    @property
    def weakest_tooth(self) -> int:
        """The tooth of the shortest life, or (all infinite) of the smallest safety."""
        life = self.life_hours_per_tooth
        if np.isfinite(life).any():
            return int(np.argmin(life))
        return int(np.argmin(np.minimum(self.safety_bending, self.safety_contact)))

    @property
    def life_hours(self) -> float:
        return float(self.life_hours_per_tooth.min())


def tooth_life(spectrum: ToothSpectrum, *, sigma_Flim: float, sigma_Hlim: float,
               life_class: str, cycles_per_hour: float) -> ToothLife:
    """Safety factors and Miner damage per tooth; the bending limit reduced by Y_M."""
    curves = SN_CURVES[life_class]
    ym = spectrum.Y_M
    root_max = spectrum.root.max(axis=0)
    cont_max = spectrum.contact.max(axis=0)
    with np.errstate(divide="ignore"):
        sF = np.where(root_max > 0, sigma_Flim * ym / np.where(root_max > 0, root_max, 1), np.inf)
        sF0 = np.where(root_max > 0, sigma_Flim / np.where(root_max > 0, root_max, 1), np.inf)
        sH = np.where(cont_max > 0, sigma_Hlim / np.where(cont_max > 0, cont_max, 1), np.inf)
    dF = miner_damage(spectrum.root.T, np.ones_like(spectrum.root.T), (sigma_Flim * ym)[:, None],
                      curves["F"])
    dH = miner_damage(spectrum.contact.T, np.ones_like(spectrum.contact.T), sigma_Hlim, curves["H"])
    return ToothLife(Y_M=ym, safety_bending=sF, safety_bending_no_YM=sF0, safety_contact=sH,
                     damage_bending=dF, damage_contact=dH, cycles_per_hour=cycles_per_hour)


def reversal_ranges(angle_deg: ArrayLike, torque: ArrayLike) -> tuple[tuple[float, float], ...]:
    """Runs (from, to, deg) of samples whose torque has the sign opposite to the cycle's
    dominant one (by time), on a periodic sampling: where the teeth change flanks through
    the backlash.  Empty if the sign never changes."""
    a = np.asarray(angle_deg, float)
    t = np.asarray(torque, float)
    sign = np.sign(t)
    dominant = 1.0 if np.sum(sign > 0) >= np.sum(sign < 0) else -1.0
    minority = sign == -dominant
    if not minority.any() or minority.all():
        return ()
    # rotate so that the sampling starts on a dominant sample, then find the runs
    start = int(np.argmin(minority))
    m = np.roll(minority, -start)
    aa = np.roll(a, -start)
    edges = np.diff(np.concatenate([[0], m.astype(int), [0]]))
    begins, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return tuple((float(aa[b]), float(aa[e])) for b, e in zip(begins, ends))
