"""The duckbill's four events -- open_start, fully_open, close_start, closed -- resolved from
their design terms (``[planter.duckbill]`` timing: a number, "target N", "soil exit",
"depth D", each with an optional offset) to idler and cam angles, every window checked
(SPEC §1b).  The search of the terms for the release is :mod:`linkage.duckbill_timing`.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Callable

import numpy as np

from geargen.errors import ConfigError
from linkage.cam_laws import TWO_PI
from linkage.duckbill_config import EVENTS, TIMING_FORMS, DuckbillSpec
from linkage.duckbill_jaws import JawGeometry, jaw_polygons
from linkage.planter import DesignBatch, planter_pose
from linkage.planter_case import PlanterCase, PlanterDesign

#: One event's design term (the forms of TIMING_FORMS).
TIMING_TERM = re.compile(
    r"^\s*(?:(?P<target>target\s+(?P<n>\d+))|(?P<exit>soil\s+exit)|"
    r"(?P<depth>depth\s+(?P<d>\d+(?:\.\d*)?)))\s*(?:(?P<sign>[+-])\s*(?P<off>\d+(?:\.\d*)?))?\s*$")


@dataclass(frozen=True)
class DuckbillTiming:
    """The four events in idler angle chi (rad, 0 at target 1) and cam angle gamma (rad).

    ``sense`` is the carrier's (:mod:`linkage.process`): +1 when time runs with chi
    ("ccw"), -1 against it ("cw"); the events come in time order, so for "cw" their
    chi fall from 0.  ``after`` gives them as the idler turn after target 1 in time.
    """
    chi: tuple[float, float, float, float]
    gamma: tuple[float, float, float, float]
    soil_exit: float          # chi where the open beak has left the soil after target 1
    receiving: float          # chi of the receiving point (target receiving_target)
    receiving_target: int
    sense: int = 1

    @property
    def after(self) -> tuple[float, ...]:
        """The events as the idler turn after target 1 in time (rad)."""
        return tuple(self.sense * c for c in self.chi)


def _tip_y(design: PlanterDesign, case: PlanterCase, chi) -> np.ndarray:
    return planter_pose(DesignBatch.of(design), case.planting_point, np.atleast_1d(chi)).tip[0, :, 1]


def _rising_crossing(f, level: float) -> float:
    """First t in (0, 2 pi) after target 1 where ``f(t)`` rises through ``level``."""
    from scipy.optimize import brentq  # here: the validator imports the module
    chi = np.linspace(0.0, TWO_PI, 2881)
    y = f(chi) - level
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if not up.size:
        return float("nan")
    k = up[0]
    return brentq(lambda c: float(f(np.array([c]))[0] - level), chi[k], chi[k + 1], xtol=1e-13)


def open_beak_bottom(design: PlanterDesign, case: PlanterCase, jaws: JawGeometry,
                     delta: float) -> Callable[[float], float]:
    """chi -> lowest y of both jaws opened by ``delta`` (the open beak leaving the soil)."""
    def f(chi):
        chi = np.atleast_1d(chi)
        L, R, _ = jaw_polygons(design, case, jaws, chi, np.full(chi.shape, delta))
        return np.minimum(L[..., 1].min(axis=-1), R[..., 1].min(axis=-1))
    return f


def resolve_timing(spec: DuckbillSpec, design: PlanterDesign, case: PlanterCase,
                   jaws: JawGeometry, jaw_open: float,
                   key: str = "planter.duckbill", sense: int = 1) -> DuckbillTiming:
    """Events in chi from their design terms; ConfigError for any window that cannot be met.

    The terms count in time after target 1 (``sense`` -1: against chi).  "soil
    exit" is where the open beak (both jaws at ``jaw_open``, rad) has left the
    soil entirely: the lowest jaw point rises through the soil line.
    """
    n_targets = design.knots + 1
    knots = (0.0,) + tuple(math.radians(c) if sense > 0 else TWO_PI - math.radians(c)
                           for c in design.chi)
    y1 = float(_tip_y(design, case, 0.0)[0])
    if not y1 < case.soil_y:
        raise ConfigError("planter.soil_y", case.soil_y,
                          f"a soil line above the planting point (tip y = {y1:.2f} mm at target 1)")
    bottom = open_beak_bottom(design, case, jaws, jaw_open)
    exit_ = _rising_crossing(lambda t: bottom(sense * t), case.soil_y)
    if not math.isfinite(exit_):
        top = float(np.max(_tip_y(design, case, np.linspace(0.0, TWO_PI, 721))))
        if top < case.soil_y:        # the path never leaves the soil: the arms are too short
            raise ConfigError("planter.design.L1", design.L1,
                              f"a carrier arm that lifts the beak out of the soil (the tip path "
                              f"tops out at y = {top:.2f} mm, below the soil line "
                              f"planter.soil_y = {case.soil_y:g} mm)")
        raise ConfigError("planter.soil_y", case.soil_y, "a soil line the tip rises through "
                          "after target 1")
    recv_t = spec.receiving_target
    if not 2 <= recv_t <= n_targets:
        raise ConfigError(f"{key}.receiving_target", recv_t, f"a target number in [2, {n_targets}]")
    recv = knots[recv_t - 1]

    def resolve(name, value):
        k = f"{key}.{name}"
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return math.radians(float(value))
        m = TIMING_TERM.match(value) if isinstance(value, str) else None
        if m is None:
            raise ConfigError(k, value, TIMING_FORMS)
        if m["target"]:
            n = int(m["n"])
            if not 1 <= n <= n_targets:
                raise ConfigError(k, value, f"a target number in [1, {n_targets}]")
            base = knots[n - 1]
        elif m["exit"]:
            base = exit_
        else:
            depth = float(m["d"])
            base = _rising_crossing(lambda t: _tip_y(design, case, sense * t), case.soil_y - depth)
            if not math.isfinite(base) or depth > case.soil_y - y1:
                raise ConfigError(k, value, f"a depth the tip rises through after target 1 "
                                  f"(<= {case.soil_y - y1:.2f} mm, the depth of target 1)")
        off = float(m["off"] or 0.0) * (-1.0 if m["sign"] == "-" else 1.0)
        return base + math.radians(off)

    chi = [resolve(name, v) for name, v in zip(EVENTS, spec.timing)]
    os_, fo, cs, cl = chi

    def fail(name, value, need, miss):
        raise ConfigError(f"{key}.{name}", value, f"{need} (misses by {math.degrees(miss):.2f} deg of chi)")

    t = dict(zip(EVENTS, spec.timing))
    # The pot is held until the opening reaches it (its release, judged by the planting
    # process, SPEC 1c), so the jaws may start to part before target 1 -- but only after
    # the pot has dropped in at the receiving point.
    if os_ < recv - TWO_PI:
        fail("open_start", t["open_start"], f"after the receiving point (target {recv_t}, "
             f"{math.degrees(recv) - 360.0:.2f} deg before target 1): the pot drops in first",
             recv - TWO_PI - os_)
    if not fo > os_:
        fail("fully_open", t["fully_open"], f"after open_start (chi = {math.degrees(os_):.2f} deg)",
             os_ - fo)
    if not fo < exit_:
        fail("fully_open", t["fully_open"], f"fully open while the tip is in the soil, before it "
             f"leaves (soil exit at chi = {math.degrees(exit_):.2f} deg)", fo - exit_)
    if cs < exit_:
        fail("close_start", t["close_start"], f"open until the tip is out of the soil: close_start "
             f"at or after the soil exit (chi = {math.degrees(exit_):.2f} deg)", exit_ - cs)
    if not cs >= fo:
        fail("close_start", t["close_start"], "at or after fully_open", fo - cs)
    if not cl > cs:
        fail("closed", t["closed"], f"after close_start (chi = {math.degrees(cs):.2f} deg)", cs - cl)
    if cl > recv:
        fail("closed", t["closed"], f"closed before the receiving point (target {recv_t}, chi = "
             f"{math.degrees(recv):.2f} deg)", cl - recv)
    law = design.law()
    chi = [sense * t for t in chi]
    g = law.beta(np.array(chi))
    gamma = (float(g[0]), float(g[1]), float(g[2]), float(g[3]))
    return DuckbillTiming(chi=tuple(chi), gamma=gamma, soil_exit=sense * exit_,
                          receiving=sense * recv, receiving_target=recv_t, sense=sense)
