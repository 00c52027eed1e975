"""Cam motion laws and a dwell-rise-dwell-return program over one cam turn.

A *law* is a normalised rise ``s(u)`` for ``u`` in [0, 1] with s(0) = 0,
s(1) = 1 and zero velocity and acceleration at both ends, so a rise or return
joined to dwells keeps displacement, velocity and acceleration continuous
(jerk is finite).  Each law returns ``(s, s', s'', s''')`` with respect to u.

Peak values (textbook, e.g. Norton "Cam Design and Manufacturing Handbook"):

==================  ===========  ==============
law                 max s'       max |s''|
==================  ===========  ==============
cycloidal           2            2 pi = 6.2832
3-4-5 polynomial    1.875        5.7735
modified sine       1.7596       5.5280
==================  ===========  ==============

A :class:`CamProgram` puts two laws on one periodic cam angle: closed (0)
until ``rise_start``, rising to ``lift`` at ``rise_end``, open until
``return_start``, back to 0 at ``return_end``.  Angles in radians.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from linkage.duckbill_config import LAWS

TWO_PI = 2.0 * math.pi

#: Modified sine: peak acceleration 4 pi^2 / (pi + 4) makes s(1/2) = 1/2.
_MS_A = 4.0 * math.pi ** 2 / (math.pi + 4.0)


def _cycloidal(u):
    w = TWO_PI * u
    return (u - np.sin(w) / TWO_PI, 1.0 - np.cos(w), TWO_PI * np.sin(w),
            TWO_PI ** 2 * np.cos(w))


def _poly345(u):
    return (u ** 3 * (10.0 - 15.0 * u + 6.0 * u * u), 30.0 * u * u * (1.0 - u) ** 2,
            60.0 * u * (1.0 - 3.0 * u + 2.0 * u * u), 60.0 * (1.0 - 6.0 * u + 6.0 * u * u))


def _modified_sine_half(u):
    """The first half (u <= 1/2): a quarter sine of period 1/2, then a sine of period 3/2."""
    A = _MS_A
    k1, k2 = 4.0 * math.pi, 4.0 * math.pi / 3.0
    first = u <= 0.125
    w1 = k1 * u
    s1 = A / k1 * (u - np.sin(w1) / k1)
    v1 = A / k1 * (1.0 - np.cos(w1))
    a1 = A * np.sin(w1)
    j1 = A * k1 * np.cos(w1)
    t = u - 0.125
    w2 = k2 * t
    sv, vv = A / k1 * (0.125 - 1.0 / k1), A / k1          # s and s' at u = 1/8
    s2 = sv + vv * t + A / k2 ** 2 * (1.0 - np.cos(w2))
    v2 = vv + A / k2 * np.sin(w2)
    a2 = A * np.cos(w2)
    j2 = -A * k2 * np.sin(w2)
    return (np.where(first, s1, s2), np.where(first, v1, v2), np.where(first, a1, a2),
            np.where(first, j1, j2))


def _modified_sine(u):
    # Odd symmetry about (1/2, 1/2): s(u) = 1 - s(1 - u).
    upper = u > 0.5
    s, v, a, j = _modified_sine_half(np.where(upper, 1.0 - u, u))
    return (np.where(upper, 1.0 - s, s), v, np.where(upper, -a, a), j)


_FUNCS = {"cycloidal": _cycloidal, "3-4-5": _poly345, "modified-sine": _modified_sine}


def motion_law(name: str, u: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(s, s', s'', s''')`` of the normalised rise ``name`` at ``u`` (clipped to [0, 1])."""
    if name not in _FUNCS:
        raise ValueError(f"unknown motion law {name!r} (one of {', '.join(LAWS)})")
    u = np.clip(np.asarray(u, float), 0.0, 1.0)
    s, v, a, j = _FUNCS[name](u)
    return s, v, a, j


@dataclass(frozen=True)
class CamProgram:
    """Follower displacement over one cam turn: dwell 0, rise, dwell ``lift``, return.

    Attributes
    ----------
    rise_start, rise_end, return_start, return_end : float
        Cam angles (rad), increasing, within one turn: ``rise_start`` in [0, 2 pi)
        and ``return_end`` <= ``rise_start`` + 2 pi.
    lift : float
        Displacement when open (here the follower's swing, rad).
    rise_law, return_law : str
        Names from :data:`LAWS`.
    """

    rise_start: float
    rise_end: float
    return_start: float
    return_end: float
    lift: float
    rise_law: str = "cycloidal"
    return_law: str = "cycloidal"

    def __post_init__(self):
        a = (self.rise_start, self.rise_end, self.return_start, self.return_end)
        if not (a[0] < a[1] <= a[2] < a[3] <= a[0] + TWO_PI):
            raise ValueError(f"cam program angles must increase within one turn: {a}")

    @property
    def rise(self) -> float:
        return self.rise_end - self.rise_start

    @property
    def fall(self) -> float:
        return self.return_end - self.return_start

    def evaluate(self, theta: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Displacement and its first three derivatives in the cam angle ``theta`` (rad).

        Dwells return exactly ``0`` or ``lift`` with zero derivatives.
        """
        t = (np.asarray(theta, float) - self.rise_start) % TWO_PI      # 0 at the rise's start
        h = self.lift
        r_end = self.rise
        f0, f1 = self.return_start - self.rise_start, self.return_end - self.rise_start
        zero = np.zeros_like(t)
        s, v, a, j = zero.copy(), zero.copy(), zero.copy(), zero.copy()
        rising = t < r_end
        if np.any(rising):
            ls = motion_law(self.rise_law, t[rising] / r_end)
            for out, val, p in zip((s, v, a, j), ls, range(4)):
                out[rising] = h * val / r_end ** p
        open_ = (t >= r_end) & (t <= f0)
        s[open_] = h
        falling = (t > f0) & (t < f1)
        if np.any(falling):
            ls = motion_law(self.return_law, (t[falling] - f0) / self.fall)
            for out, val, p in zip((s, v, a, j), ls, range(4)):
                out[falling] = (h if p == 0 else 0.0) - h * val / self.fall ** p
        return s, v, a, j
