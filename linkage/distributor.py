"""From six claws to one beak: the seedling guide and the rotary distributor (SPEC §3b).

The picker throws a row of ``n`` pots at once, every crank turn; the planter takes one pot
per beak pass.  Between them (seed 001 Fig. 1: 导苗 guide, 分苗 distributor):

- **Guide**: one funnel per claw.  Its hopper mouth is under the claw at the throw; a
  straight chute (inclined at least ``chute_angle`` to the horizontal, steeper than the
  pot's friction angle on it) leads to a short vertical outlet over the cup the pot is
  for.  The pot falls from the claw onto the chute's top, keeps its velocity along the
  chute, slides with Coulomb friction, turns vertical in the outlet and falls into its cup.
- **Distributor**: ``cups`` bottomless cups on a turntable turning about a vertical axis,
  over a stationary floor plate: the floor is every cup's flap, closed except over one
  drop hole above the beak's receiving point.  The turntable turns one cup pitch per beak
  pass (turntable r/min = 2 carrier r/min / cups), so a cup crosses the hole once per pass,
  and one throw fills the ``n`` consecutive cups under the outlets; the pushed pot drops
  when its footprint is all over the hole and falls, with the cup's tangential speed, into
  the beak.  The hole leads the receiving point by that carry.
- **Phase**: the turntable angle is locked to the carrier (and the picker's crank) so each
  pot reaches the beak opening when the beak is at its receiving pose.  The phase error
  budget is how far the carrier may drift against the turntable before a pot misses.

Frames: the planter's (x, y; y up) and z across the row; the turntable's angle theta is
measured in the (x, z) plane from +x toward +z, and it turns toward +theta.  Times are
seconds from the throw.  Pure math: arrays and frozen dataclasses, no I/O.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from linkage.distributor_config import DistributorConfig
from linkage.machine import GRAVITY
from linkage.seedling_config import Seedling

G_MM = GRAVITY * 1e3                           # mm/s^2
#: Sheet of the funnels (mm): their walls (export.parts.distributor) and their height here.
FUNNEL_SHEET = 2.0


@dataclass(frozen=True)
class Funnel:
    """One claw's way down (mm): ``mouth`` the chute floor's point under the claw (where the
    pot lands), ``outlet`` the top of its vertical outlet."""

    claw: int
    mouth: tuple                # (x, y, z): top of the chute, under the claw
    outlet: tuple               # (x, y, z): top of the vertical outlet
    outlet_bottom: float        # y
    chute_angle: float          # deg to the horizontal
    chute_length: float


@dataclass(frozen=True)
class PotPath:
    """One pot's journey: claw -> funnel -> cup -> beak (s from the throw, mm)."""

    claw: int
    cup: int                    # cup index on the turntable (0 at theta0)
    t_chute: float              # lands on the chute's top
    t_outlet: float             # enters the vertical outlet
    t_cup: float                # its bottom passes the cup's rim
    t_clear: float              # its top leaves the outlet (from t_cup it straddles the gap)
    t_floor: float              # rests on the floor in its cup
    t_release: float            # drops through the hole
    t_beak: float               # its bottom passes the beak opening's plane
    pass_index: int             # which beak pass takes it (0 = the first after the throw)
    cup_margin: float           # mm the pot's footprint stays inside the cup bore
    beak_margin: float          # mm its footprint stays inside the beak opening (filled later)
    closed_margin: float        # carrier deg inside the closed interval (filled later)


@dataclass(frozen=True)
class Distributor:
    cfg: DistributorConfig
    pot: Seedling               # [seedling]: its top diameter (the widest) sizes the bores
    cups: int
    radius: float               # pitch radius of the cups
    center: tuple               # turntable axis (x, z)
    omega: float                # deg/s toward +theta
    theta0: float               # deg: cup 0's angle at t = 0
    hole_angle: float           # deg: the drop hole's centre
    release_angle: float        # deg: the cup's angle when its pot drops
    floor_top: float            # y of the floor's upper face
    cup_bottom: float
    cup_top: float
    turntable_y: tuple          # (y0, y1) of the turntable plate
    mouth_y: float              # funnel mouths (top of the highest hopper)
    throw_pot_bottom: float     # y of the pots' bottoms at the throw
    funnels: tuple
    receive_point: tuple        # (x, y, z) beak opening at its receiving pose
    beak_period: float          # s between beak passes
    fall_to_beak: float         # s from the hole to the beak opening
    carry: float                # mm the pot is carried along while falling to the beak

    @property
    def bore(self) -> float:
        return self.pot.top_diameter + self.cfg.cup_clearance

    @property
    def cup_outer(self) -> float:
        return self.bore + 2 * self.cfg.cup_wall

    @property
    def pitch(self) -> float:
        return 360.0 / self.cups

    @property
    def rpm(self) -> float:
        return self.omega / 6.0

    def cup_angle(self, cup: ArrayLike, t: ArrayLike) -> np.ndarray:
        return self.theta0 + self.pitch * np.asarray(cup) + self.omega * np.asarray(t, float)

    def cup_xz(self, cup: ArrayLike, t: ArrayLike) -> np.ndarray:
        th = np.radians(self.cup_angle(cup, t))
        return np.stack([self.center[0] + self.radius * np.cos(th),
                         self.center[1] + self.radius * np.sin(th)], axis=-1)


def cup_count(pot: Seedling, cfg: DistributorConfig, claws: int) -> tuple[int, float]:
    """(cups, pitch radius): ``cfg.cups`` or the fewest >= 2 claws whose chord keeps the gap."""
    chord = pot.top_diameter + cfg.cup_clearance + 2 * cfg.cup_wall + cfg.cup_gap
    if cfg.cups:
        n = cfg.cups
        return n, max(cfg.min_radius, chord / (2 * math.sin(math.pi / n)))
    n = 2 * claws
    while chord / (2 * math.sin(math.pi / n)) < cfg.min_radius:
        n += 1
    return n, chord / (2 * math.sin(math.pi / n))


def chute_times(drop: float, angle: float, length: float, friction: float, g: float = G_MM
                ) -> tuple[float, float, float]:
    """(t_fall onto the chute, t_slide, speed along the chute at its end) for a fall of ``drop``
    mm onto a chute at ``angle`` deg, ``length`` mm long: the velocity along it is kept."""
    lam = math.radians(angle)
    v0 = math.sqrt(2 * g * drop)
    t_fall = v0 / g
    u = v0 * math.sin(lam)
    a = g * (math.sin(lam) - friction * math.cos(lam))
    if a <= 0:
        raise ValueError("the chute is not steeper than the pot's friction angle")
    t = (-u + math.sqrt(u * u + 2 * a * length)) / a
    return t_fall, t, u + a * t


def fall_time(v0: float, height: float, g: float = G_MM) -> float:
    """Time to fall ``height`` mm starting downward at ``v0`` mm/s."""
    return (-v0 + math.sqrt(v0 * v0 + 2 * g * height)) / g


def _entry(cfg: DistributorConfig, pot: Seedling, drop: float, rise: float, run: float,
           outlet_top: float, cup_top: float):
    """(chute angle, length, t on the chute, t into the outlet, t half into the cup, t resting on
    the floor) for a pot whose bottom falls ``drop`` onto a chute rising ``rise`` over ``run``."""
    ang = 90.0 if run < 1e-9 else math.degrees(math.atan2(rise, run))
    length = math.hypot(run, rise)
    t_fall, t_slide, v = chute_times(drop, ang, length, cfg.friction)
    v_out = v * math.sin(math.radians(ang))
    t_rim = fall_time(v_out, outlet_top - cup_top)
    v_rim = v_out + G_MM * t_rim
    t_half = t_rim + fall_time(v_rim, 0.5 * pot.height)
    t_clear = t_rim + fall_time(v_rim, pot.height - cfg.outlet_gap)   # its top leaves the outlet
    t_floor = t_rim + fall_time(v_rim, pot.height + cfg.cup_extra_height)
    t0 = t_fall + t_slide
    return ang, length, t_fall, t0, t0 + t_half, t0 + t_floor, t0 + t_rim, t0 + t_clear


def design_distributor(cfg: DistributorConfig, pot: Seedling, claw_z: ArrayLike, *,
                       receive_point: Sequence[float], beak_period: float, floor_min: float,
                       throw_pot_bottom: float | None = None
                       ) -> tuple[Distributor, tuple[PotPath, ...]]:
    """The guide and distributor for claws at ``claw_z`` (z of each claw, mm) over a beak whose
    opening is at ``receive_point`` (x, y, z) every ``beak_period`` s.  ``floor_min``: lowest
    allowed y of the floor's underside; ``throw_pot_bottom``: the pots' bottoms at the throw
    (y), None = as low as the guide allows.

    The pots reach the beak opening ``beak_period`` apart from ``paths[0].t_beak`` on: the
    carrier is phased to that (a beak at its receiving pose then).

    Returns (Distributor, paths by claw).  Raises ValueError with the reason when the pots'
    bottoms at the throw are too low or a chute is not steep enough.
    """
    zs = np.asarray(claw_z, float)
    n = zs.size
    cups, R = cup_count(pot, cfg, n)
    p = 360.0 / cups
    omega = p / beak_period
    w = math.radians(omega)
    xr, yr, zr = (float(v) for v in receive_point)
    floor_top = floor_min + cfg.plate_thickness
    cup_bottom = floor_top + cfg.floor_gap
    cup_top = cup_bottom + pot.height + cfg.cup_extra_height
    mid = 0.5 * (cup_bottom + cup_top)
    tt = (mid - 0.5 * cfg.plate_thickness, mid + 0.5 * cfg.plate_thickness)
    # the drop: the pot, pushed by its cup's trailing wall (cup_clearance/2 behind the cup's
    # centre), drops when its footprint is all over the hole (hole_clearance/2 before the
    # hole's centre) and falls with the tangential speed w R; it lands on the receiving point
    t_drop = fall_time(0.0, floor_top - yr)
    rel = -math.degrees(math.atan(w * t_drop))           # pot centre's angle at release
    Rl = R * math.hypot(1.0, w * t_drop)                 # the landing point's radius
    center = (xr - Rl, zr)
    release_cup = rel + math.degrees(0.5 * cfg.cup_clearance / R)
    hole = rel + math.degrees(0.5 * cfg.hole_clearance / R)
    # funnels: claws by z order into consecutive cups centred opposite the hole (theta = 180);
    # the lowest z (largest theta) is the first to reach the hole.  Cup of rank r: -r.
    order = np.argsort(zs, kind="stable")
    fill = 180.0 + ((n - 1) / 2.0 - np.arange(n)) * p    # cup angle at entry, by rank
    cup_of = (-np.arange(n)) % cups
    outlet_top = cup_top + cfg.outlet_gap + cfg.outlet_length
    tan_min = math.tan(math.radians(cfg.chute_angle))
    ang = fill.copy()
    for _ in range(8):                                    # outlets follow the cups' entry times
        xz = np.stack([center[0] + R * np.cos(np.radians(ang)),
                       center[1] + R * np.sin(np.radians(ang))], axis=1)
        x_claw = float(xz[:, 0].mean())
        runs = np.hypot(xz[:, 0] - x_claw, xz[:, 1] - zs[order])
        # the back wall stands half a channel up-slope of the landing point: the funnel's
        # highest edge.  The longest chute at the least angle sets it (and so the throw
        # height); every shorter chute is raised, steeper, until its back wall's rim is as
        # high: its hopper then stands above the outer chutes converging under it (each at its
        # own least angle, the seed's funnels 1/2 and 5/6 overlapped by 486 and 606 mm^3)
        back = 0.5 * (pot.top_diameter + cfg.outlet_clearance) + FUNNEL_SHEET
        rim = outlet_top + float(runs.max() + back) * tan_min
        with np.errstate(divide="ignore", invalid="ignore"):
            tops = np.where(runs > 1e-9, (rim + back * outlet_top / runs) / (1.0 + back / runs),
                            outlet_top)
        mouth_y = rim + cfg.hopper_height
        lowest = mouth_y + cfg.mouth_gap
        pb = lowest if throw_pot_bottom is None else float(throw_pot_bottom)
        if pb < lowest - 1e-9:
            raise ValueError(f"the pots' bottoms at the throw must be at least {lowest:.1f} mm "
                             f"high (y) to clear the guide's funnel mouths; they are at {pb:.1f}")
        ent = [_entry(cfg, pot, pb - tops[r], tops[r] - outlet_top, float(runs[r]), outlet_top,
                      cup_top) for r in range(n)]
        t_half = np.array([e[4] for e in ent])
        theta0 = float(fill[0] - omega * t_half[0])
        new = theta0 + p * (-np.arange(n)) + omega * t_half
        if np.max(np.abs(new - ang)) < 1e-9:
            break
        ang = new
    d = Distributor(cfg=cfg, pot=pot, cups=cups, radius=R, center=center, omega=omega,
                    theta0=theta0 % 360.0, hole_angle=hole, release_angle=release_cup,
                    floor_top=floor_top, cup_bottom=cup_bottom, cup_top=cup_top, turntable_y=tt,
                    mouth_y=mouth_y, throw_pot_bottom=pb, funnels=(),
                    receive_point=(xr, yr, zr), beak_period=beak_period, fall_to_beak=t_drop,
                    carry=w * R * t_drop)
    funnels, paths = [], []
    for r, k in enumerate(order):
        a, length, t_chute, t_outlet, _, t_floor, t_rim, t_clear = ent[r]
        t_rel = release_times(d, int(cup_of[r]), t_floor)
        ts = np.linspace(t_rim, t_clear, 33)
        off = np.hypot(*(d.cup_xz(int(cup_of[r]), ts) - xz[r]).T).max()
        funnels.append(Funnel(claw=int(k), mouth=(x_claw, float(tops[r]), float(zs[k])),
                              outlet=(float(xz[r, 0]), outlet_top, float(xz[r, 1])),
                              outlet_bottom=outlet_top - cfg.outlet_length, chute_angle=a,
                              chute_length=length))
        paths.append(PotPath(claw=int(k), cup=int(cup_of[r]), t_chute=t_chute, t_outlet=t_outlet,
                             t_cup=t_rim, t_clear=t_clear, t_floor=t_floor, t_release=t_rel,
                             t_beak=t_rel + t_drop, pass_index=r,
                             cup_margin=0.5 * (cfg.cup_clearance - cfg.outlet_clearance) - off,
                             beak_margin=math.nan, closed_margin=math.nan))
    funnels.sort(key=lambda f: f.claw)
    paths.sort(key=lambda q: q.claw)
    return replace(d, funnels=tuple(funnels)), tuple(paths)


def release_times(d: Distributor, cup: int, after: float) -> float:
    """First time >= ``after`` at which ``cup``'s angle is the release angle (mod 360)."""
    a = float(d.cup_angle(cup, after))
    return after + ((d.release_angle - a) % 360.0) / d.omega


def beak_margins(d: Distributor, paths: Sequence[PotPath], opening: Callable[[np.ndarray], np.ndarray],
                 carrier_turn: Callable[[np.ndarray], np.ndarray],
                 closed: tuple[float, float] | None, width: float, depth: float,
                 drift: float | np.ndarray = 0.0, iterations: int = 4
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each pot's capture by the beak, its carrier ``drift`` (deg, scalar or array) added.

    ``opening(Phi_deg)`` -> (..., 2) beak-1 opening centre; ``carrier_turn(t)`` -> carrier turn
    (deg) at t (s); ``closed`` (lo, hi) carrier turns (deg, beak 1) of the closed jaws, or None.
    The pot falls from the hole with its cup's tangential speed; it is caught where its bottom
    meets the opening's plane (found by fixed-point iteration: the opening hardly moves up or
    down near the top of its path).  Returns (in-plane margin mm, across-row margin mm,
    closed margin deg), each (pots, drifts): the pot's footprint inside the opening's
    width x depth, and the carrier turn inside the closed interval.
    """
    drifts = np.atleast_1d(np.asarray(drift, float))
    w = math.radians(d.omega)
    inplane, across, shut = [], [], []
    for q in paths:
        a = math.radians(float(d.cup_angle(q.cup, q.t_release)) - math.degrees(
            0.5 * d.cfg.cup_clearance / d.radius))
        P = np.array([d.center[0] + d.radius * math.cos(a), d.center[1] + d.radius * math.sin(a)])
        V = w * d.radius * np.array([-math.sin(a), math.cos(a)])
        beak2 = 180.0 * (q.pass_index % 2)
        t = np.full(drifts.shape, q.t_beak)
        for _ in range(iterations):
            phi = carrier_turn(t) + drifts - beak2
            y = opening(phi)[..., 1]
            t = q.t_release + np.sqrt(2.0 * np.maximum(d.floor_top - y, 0.0) / G_MM)
        phi = carrier_turn(t) + drifts - beak2
        o = opening(phi)
        land = P[None, :] + V[None, :] * (t - q.t_release)[:, None]
        inplane.append(0.5 * (width - d.pot.top_diameter) - np.abs(land[:, 0] - o[:, 0]))
        across.append(0.5 * (depth - d.pot.top_diameter) - np.abs(land[:, 1] - d.receive_point[2]))
        if closed is None:
            shut.append(np.full(drifts.shape, np.inf))
        else:
            lo, hi = closed
            rel = (phi - lo) % 360.0
            span = (hi - lo) % 360.0 or 360.0
            shut.append(np.where(rel <= span, np.minimum(rel, span - rel), -np.minimum(
                rel - span, 360.0 - rel)))
    return np.array(inplane), np.array(across), np.array(shut)


def phase_budget(d: Distributor, paths: Sequence[PotPath], opening: Callable[[np.ndarray], np.ndarray],
                 carrier_turn: Callable[[np.ndarray], np.ndarray],
                 closed: tuple[float, float] | None, width: float, depth: float,
                 reach: float = 60.0, step: float = 0.01) -> tuple[float, float]:
    """(lead, lag) carrier degrees the carrier may drift against the turntable (negative,
    positive) before any pot misses the open beak's opening or meets it open."""
    drift = np.arange(-reach, reach + step / 2, step)
    a, b, c = beak_margins(d, paths, opening, carrier_turn, closed, width, depth, drift)
    ok = np.asarray((a >= 0).all(axis=0) & (b >= 0).all(axis=0) & (c >= 0).all(axis=0))
    i0 = int(np.argmin(np.abs(drift)))
    if not ok[i0]:
        return 0.0, 0.0
    lo = i0
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    hi = i0
    while hi < drift.size - 1 and ok[hi + 1]:
        hi += 1
    return float(drift[lo]), float(drift[hi])


def with_phase(d: Distributor, paths: Sequence[PotPath], phase: float, first_beak: float
               ) -> tuple[Distributor, tuple[PotPath, ...]]:
    """The distributor with its turntable ``phase`` deg ahead of the design and each pot's
    path re-timed (release, beak, pass, cup margin); the carrier stays phased to the
    design's first arrival ``first_beak``."""
    d2 = replace(d, theta0=(d.theta0 + phase) % 360.0)
    out = []
    by_claw = {f.claw: f for f in d.funnels}
    for q in paths:
        f = by_claw[q.claw]
        ts = np.linspace(q.t_cup, q.t_clear, 33)
        off = np.hypot(*(d2.cup_xz(q.cup, ts) - np.array([f.outlet[0], f.outlet[2]])).T).max()
        t_rel = release_times(d2, q.cup, q.t_floor)
        t_beak = t_rel + d.fall_to_beak
        out.append(replace(q, t_release=t_rel, t_beak=t_beak,
                           pass_index=int(math.floor((t_beak - first_beak) / d.beak_period + 0.5)),
                           cup_margin=0.5 * (d.cfg.cup_clearance - d.cfg.outlet_clearance) - off))
    return d2, tuple(out)


def pot_centre(d: Distributor, q: PotPath, tau: ArrayLike,
               opening: Callable[[np.ndarray], np.ndarray] | None = None, ride: float = 0.5
               ) -> np.ndarray:
    """Centre (x, y, z) of pot ``q`` at ``tau`` s after its throw, by the design's model (NaN
    where it is not between the claw and ``ride`` s in the beak); ``opening(tau)`` -> (K, 2)
    the opening of the beak that takes it (None: not shown in the beak)."""
    taus = np.atleast_1d(np.asarray(tau, float))
    f = next(f for f in d.funnels if f.claw == q.claw)
    h2 = 0.5 * d.pot.height
    out = np.full((taus.size, 3), np.nan)
    mouth, outlet = np.array(f.mouth, float), np.array(f.outlet, float)
    # falling onto the chute
    m = (taus >= 0) & (taus < q.t_chute)
    if m.any():
        out[m] = np.column_stack([np.full(m.sum(), mouth[0]),
                                  d.throw_pot_bottom + h2 - 0.5 * G_MM * taus[m] ** 2,
                                  np.full(m.sum(), mouth[2])])
    # sliding down the chute
    m = (taus >= q.t_chute) & (taus < q.t_outlet)
    if m.any():
        lam = math.radians(f.chute_angle)
        u = G_MM * q.t_chute * math.sin(lam)
        a = G_MM * (math.sin(lam) - d.cfg.friction * math.cos(lam))
        s = u * (taus[m] - q.t_chute) + 0.5 * a * (taus[m] - q.t_chute) ** 2
        frac = np.clip(s / f.chute_length, 0.0, 1.0)[:, None]
        out[m] = mouth + frac * (outlet - mouth) + [0.0, h2, 0.0]
    # down the outlet into the cup (its bottom reaches the floor at t_floor)
    m = (taus >= q.t_outlet) & (taus < q.t_floor)
    if m.any():
        k = (taus[m] - q.t_outlet) / (q.t_floor - q.t_outlet)
        y = outlet[1] + k * (d.floor_top - outlet[1])
        out[m] = np.column_stack([np.full(k.size, outlet[0]), y + h2, np.full(k.size, outlet[2])])
    # riding in its cup, behind the cup's centre
    m = (taus >= q.t_floor) & (taus < q.t_release)
    if m.any():
        th = np.radians(d.cup_angle(q.cup, taus[m])) - 0.5 * d.cfg.cup_clearance / d.radius
        out[m] = np.column_stack([d.center[0] + d.radius * np.cos(th),
                                  np.full(th.size, d.floor_top + h2),
                                  d.center[1] + d.radius * np.sin(th)])
    # falling into the beak with the cup's tangential speed
    m = (taus >= q.t_release) & (taus < q.t_beak)
    if m.any():
        a0 = math.radians(float(d.cup_angle(q.cup, q.t_release))) - \
            0.5 * d.cfg.cup_clearance / d.radius
        v = math.radians(d.omega) * d.radius
        dt = taus[m] - q.t_release
        out[m] = np.column_stack([d.center[0] + d.radius * math.cos(a0) - v * math.sin(a0) * dt,
                                  d.floor_top + h2 - 0.5 * G_MM * dt ** 2,
                                  d.center[1] + d.radius * math.sin(a0) + v * math.cos(a0) * dt])
    if opening is not None:
        m = (taus >= q.t_beak) & (taus < q.t_beak + ride)
        if m.any():
            o = opening(taus[m])
            out[m] = np.column_stack([o[:, 0], o[:, 1] - h2, np.full(o.shape[0], d.receive_point[2])])
    return out
