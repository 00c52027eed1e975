"""The duckbill's drive: follower lever -> push rod -> yoke -> two links -> the jaws (SPEC §1b).

Why a push rod and a yoke (not a cable): the roller's lever sits at the planet centre and
the jaws 200 mm away at the tip, both on the one rigid planting arm.  A rod is a two-force
member that pushes and pulls, so the return spring at the follower closes the jaws through
it and no second spring is needed to keep a cable taut; it has no sheath friction (a Bowden
cable loses ~ e^(mu theta) of its pull round its bends and stretches under load); every
joint is a pin a workshop can ream.  A yoke sliding along the beak axis with two equal
links to one horn on each jaw opens the two jaws exactly symmetrically (mirror images),
which a single four-bar to one jaw cannot.

Geometry (all in the arm frame of :mod:`linkage.duckbill`, mm, rad):

- the follower lever (pivot P, lever angle alpha) carries a *horn* of radius ``r1`` at
  ``alpha + horn_offset``: pin A = P + r1 u(alpha + horn_offset);
- the *push rod* (length ``Lr``) joins A to the yoke's rod pin S, which slides on the beak
  axis: S = T + y e_y (T the tip, e_y the beak frame's y axis in the arm frame);
- the *yoke* carries two link pins at (+-b, y - c) in the beak frame;
- each *link* (length ``Ll``) joins a link pin to the horn pin of its jaw, radius ``r2``
  from the jaw's hinge h: Hp = h + r2 u(phi0 + delta) (left jaw; the right one mirrors it).

The drive is designed at mid-stroke (half the jaw angle): the jaw horn square to the link,
the link along the slide, the follower horn square to the rod, so every transmission angle
is 90 deg there.  Both loops are solved in closed form (circle-line and circle-circle
intersections); their derivatives come from the loops' implicit equations
f = |Z(out) - X(in)|^2 - L^2 = 0:

    out'  = -f_x / f_y,    out'' = -(f_xx + 2 f_xy out' + f_yy out'^2) / f_y.

``jaw_angle(alpha)`` gives delta and its first two derivatives in alpha; the process model
uses it where it used the constant ``jaw_ratio`` (which now only sets the drive's ratio at
mid-stroke, r1 = jaw_ratio x r2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from geargen.errors import ConfigError
from linkage.duckbill_config import DriveSpec


def _u(a):
    a = np.asarray(a, float)
    return np.stack([np.cos(a), np.sin(a)], axis=-1)


def _J(v):
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def loop_derivatives(w: np.ndarray, X1: np.ndarray, X2: np.ndarray, Z1: np.ndarray, Z2: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """d out/d in and d2 out/d in2 of |Z(out) - X(in)| = L (w = Z - X; 1, 2: derivatives)."""
    fx = -2.0 * _dot(w, X1)
    fy = 2.0 * _dot(w, Z1)
    fxx = 2.0 * (_dot(X1, X1) - _dot(w, X2))
    fyy = 2.0 * (_dot(Z1, Z1) + _dot(w, Z2))
    fxy = -2.0 * _dot(X1, Z1)
    with np.errstate(divide="ignore", invalid="ignore"):   # a dead point: inf, nan
        d1 = -fx / fy
        d2 = -(fxx + 2.0 * fxy * d1 + fyy * d1 ** 2) / fy
    return d1, d2


def fold_angle(r: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Transmission angle (rad, in [0, pi/2]) between a link's radius ``r`` and its coupler ``c``."""
    cosang = np.abs(_dot(r, c)) / (np.linalg.norm(r, axis=-1) * np.linalg.norm(c, axis=-1))
    return np.arccos(np.clip(cosang, 0.0, 1.0))


@dataclass(frozen=True)
class DuckbillDrive:
    """A designed drive (arm frame for the rod loop, beak frame for the jaw loop; mm, rad)."""
    spec: DriveSpec
    pivot: tuple[float, float]       # P, follower pivot (arm frame)
    # tip, beak_rot, horn_offset, rod, phi0, rod_root, swing_open: one drive's numbers, or
    # of design_drives' many beaks, arrays of one per beak (a column: (N, 1), tip (N, 1, 2))
    tip: tuple[float, float] | np.ndarray   # T, beak tip (arm frame)
    beak_rot: float | np.ndarray     # beak frame x axis angle in the arm frame
    hinge: tuple[float, float]       # left jaw hinge (beak frame)
    r1: float                        # follower horn
    horn_offset: float | np.ndarray  # follower horn angle - lever angle
    rod: float | np.ndarray          # Lr
    r2: float                        # jaw horn
    phi0: float | np.ndarray         # left jaw horn angle at delta = 0 (beak frame)
    b: float                         # yoke link pins at x = +-b
    c: float                         # link pins c below the rod pin
    link: float                      # Ll
    rod_root: float | np.ndarray     # +-1: branch of the rod loop
    jaw_root: float                  # +-1: branch of the jaw loop
    alpha_closed: float
    jaw_open: float                  # rad, jaw angle at full opening
    swing_open: float | np.ndarray   # rad, follower swing that gives it

    # ---- frames
    @property
    def ex(self) -> np.ndarray:
        return _u(self.beak_rot)

    @property
    def ey(self) -> np.ndarray:
        return _u(self.beak_rot + 0.5 * math.pi)

    # ---- rod loop: lever angle -> yoke position y (beak frame, rod pin)
    def horn_pin(self, alpha: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A (..., 2) and its first and second alpha-derivatives, arm frame."""
        th = np.asarray(alpha, float) + self.horn_offset
        u = _u(th)
        return np.asarray(self.pivot) + self.r1 * u, self.r1 * _J(u), -self.r1 * u

    def yoke(self, alpha: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(y, dy/dalpha, d2y/dalpha2) of the rod pin along the beak axis."""
        A, A1, A2 = self.horn_pin(alpha)
        d = A - np.asarray(self.tip)
        along, across = _dot(d, self.ey), _dot(d, self.ex)
        disc = self.rod ** 2 - across ** 2
        y = along + self.rod_root * np.sqrt(np.maximum(disc, 0.0))
        S = np.asarray(self.tip) + y[..., None] * self.ey
        ey = np.broadcast_to(self.ey, S.shape)
        y1, y2 = loop_derivatives(S - A, A1, A2, ey, np.zeros_like(S))
        return y, y1, y2

    def rod_pin(self, y: ArrayLike) -> np.ndarray:
        """S (..., 2), arm frame."""
        return np.asarray(self.tip) + np.asarray(y, float)[..., None] * self.ey

    # ---- jaw loop: yoke position -> jaw angle
    def jaw_horn_pin(self, delta: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hp (..., 2) of the left jaw, beak frame, and its delta-derivatives."""
        u = _u(self.phi0 + np.asarray(delta, float))
        return np.asarray(self.hinge) + self.r2 * u, self.r2 * _J(u), -self.r2 * u

    def link_pin(self, y: ArrayLike) -> np.ndarray:
        y = np.asarray(y, float)
        return np.stack([np.full(y.shape, self.b), y - self.c], axis=-1)

    def jaw_of_yoke(self, y: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(delta, d delta/dy, d2 delta/dy2) of the left jaw (the right one turns -delta)."""
        Y = self.link_pin(y)
        d = Y - np.asarray(self.hinge)
        D = np.linalg.norm(d, axis=-1)
        a = (self.r2 ** 2 - self.link ** 2 + D ** 2) / (2.0 * D)
        h = np.sqrt(np.maximum(self.r2 ** 2 - a ** 2, 0.0))
        dh = d / D[..., None]
        Hp = np.asarray(self.hinge) + a[..., None] * dh + (self.jaw_root * h)[..., None] * _J(dh)
        rel = Hp - np.asarray(self.hinge)
        delta = np.angle(np.exp(1j * (np.arctan2(rel[..., 1], rel[..., 0]) - self.phi0)))
        _, H1, H2 = self.jaw_horn_pin(delta)
        X1 = np.broadcast_to(np.array([0.0, 1.0]), Y.shape)
        d1, d2 = loop_derivatives(Hp - Y, X1, np.zeros_like(Y), H1, H2)
        return delta, d1, d2

    # ---- the whole drive
    def jaw_angle(self, alpha: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(delta, d delta/d alpha, d2 delta/d alpha2) at lever angles ``alpha``."""
        y, y1, y2 = self.yoke(alpha)
        dl, dy1, dy2 = self.jaw_of_yoke(y)
        with np.errstate(invalid="ignore"):                    # inf at a dead point
            return dl, dy1 * y1, dy2 * y1 ** 2 + dy1 * y2

    def jaw_of_swing(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Jaw angle at follower swing s (= alpha_closed - alpha) and d delta/ds."""
        dl, d1, _ = self.jaw_angle(self.alpha_closed - np.asarray(s, float))
        return dl, -d1

    def transmission_angles(self, alpha: ArrayLike) -> dict[str, np.ndarray]:
        """Transmission angle (rad) at each of the drive's four pin joints."""
        A, _, _ = self.horn_pin(alpha)
        y, _, _ = self.yoke(alpha)
        S = self.rod_pin(y)
        delta, _, _ = self.jaw_of_yoke(y)
        Hp, _, _ = self.jaw_horn_pin(delta)
        Y = self.link_pin(y)
        P, h = np.asarray(self.pivot), np.asarray(self.hinge)
        ex_b = np.broadcast_to(np.array([1.0, 0.0]), Y.shape)
        return {"follower horn - rod": fold_angle(A - P, S - A),
                "rod - yoke slide": fold_angle(np.broadcast_to(self.ex, S.shape), S - A),
                "yoke slide - link": fold_angle(ex_b, Hp - Y),
                "link - jaw horn": fold_angle(Hp - h, Hp - Y)}

    def closed_error(self) -> float:
        """Jaw angle (rad) the drive gives with the lever on the base circle (0 by design)."""
        return float(self.jaw_angle(np.array([self.alpha_closed]))[0][0])


#: Why a drive cannot be built (design_drives' fault codes, 0: it can).
FAULTS = {1: "the follower horn (jaw_ratio x jaw_horn) reaches past the yoke",
          2: "the push rod meets the yoke's slide square to it: it cannot drive the yoke",
          3: "the drive's jaw loop folds before it opens the jaws to the jaw angle"}


def design_drives(spec: DriveSpec, *, jaw_ratio: float, pivot: tuple[float, float],
                  alpha_closed: float, tip: ArrayLike, beak_rot: ArrayLike,
                  hinge: tuple[float, float], jaw_open: float) -> tuple[DuckbillDrive, np.ndarray]:
    """The drive of each of N beaks (``tip`` (N, 2), ``beak_rot`` (N,)) for one follower at
    ``pivot`` and jaws hinged at ``hinge`` opening ``jaw_open``, and (N,) whether it can be
    built (:data:`FAULTS`: 0 where it can): a DuckbillDrive whose per-beak fields are (N, 1)
    arrays, so that every method
    broadcasts over the beaks and a trailing axis of lever angles.  Its ``swing_open`` is
    :func:`_newton_swing`'s (nan where the jaws never reach ``jaw_open``).

    Built at mid-stroke (see the module docstring); then shifted so delta = 0 exactly with
    the lever on the base circle.  One implementation for the design of a drive and for
    the synthesis's check of a population's drives."""
    e, H = hinge
    r2 = spec.jaw_horn
    r1 = jaw_ratio * r2
    T = np.atleast_2d(np.asarray(tip, float))
    rot = np.atleast_1d(np.asarray(beak_rot, float))
    ey = _u(rot + 0.5 * math.pi)
    P = np.asarray(pivot, float)
    s_mid = 0.5 * jaw_open / jaw_ratio
    a_mid = alpha_closed - s_mid
    d_mid = 0.5 * jaw_open
    phi0 = math.pi - d_mid                       # horn towards the axis at mid-stroke
    y_mid = H + spec.link_length + spec.yoke_offset
    S = T + y_mid * ey
    dist = np.linalg.norm(S - P, axis=-1)
    fault = np.where(r1 < dist, 0, 1)
    base = np.arctan2((S - P)[:, 1], (S - P)[:, 0])
    pick: tuple[tuple[np.ndarray, ...], np.ndarray] | None = None
    with np.errstate(divide="ignore", invalid="ignore"):
        for sign in (1.0, -1.0):                 # the later tangent wins where both push
            th = base + sign * np.arccos(np.clip(r1 / dist, -1.0, 1.0))
            u = _u(th)
            A = P + r1 * u
            y1, _ = loop_derivatives(S - A, r1 * _J(u), -r1 * u, ey, np.zeros_like(S))
            # opening (alpha falling) must push the yoke towards the tip
            this = (th, np.linalg.norm(S - A, axis=-1), np.where(_dot(S - A, ey) >= 0, 1.0, -1.0))
            pushes = y1 > 0
            pick = (this, pushes) if pick is None else \
                (tuple(np.where(pushes, t, q) for t, q in zip(this, pick[0])), pushes | pick[1])
    assert pick is not None                      # (the loop above ran)
    (th, Lr, rod_root), pushes = pick
    fault = np.where((fault == 0) & ~pushes, 2, fault)
    col = lambda v: np.asarray(v, float)[:, None]                         # noqa: E731
    drv = DuckbillDrive(spec=spec, pivot=tuple(P), tip=T[:, None, :], beak_rot=col(rot),
                        hinge=(e, H), r1=r1, horn_offset=col(th - a_mid), rod=col(Lr), r2=r2,
                        phi0=phi0, b=e - r2, c=spec.yoke_offset, link=spec.link_length,
                        rod_root=col(rod_root), jaw_root=1.0, alpha_closed=alpha_closed,
                        jaw_open=jaw_open, swing_open=float("nan"))
    # the jaw loop's branch (the beak frame's, the same for every beak): through mid-stroke
    for root in (1.0, -1.0):
        trial = _with(drv, jaw_root=root)
        if abs(float(trial.jaw_of_yoke(np.array([y_mid]))[0][0]) - d_mid) < 1e-9:
            drv = trial
            break
    with np.errstate(divide="ignore", invalid="ignore"):
        # closed exactly at the base circle: the jaw horn's zero where the closed lever puts it
        drv = _with(drv, phi0=drv.phi0 + drv.jaw_angle(np.array([alpha_closed]))[0])
        swing = _newton_swing(drv, jaw_open)
    fault = np.where((fault == 0) & ~np.isfinite(swing), 3, fault)
    return _with(drv, swing_open=swing[:, None]), fault


def design_drive(spec: DriveSpec, *, jaw_ratio: float, pivot: tuple[float, float],
                 alpha_closed: float, tip: tuple[float, float], beak_rot: float,
                 hinge: tuple[float, float], jaw_open: float, pin_diameter: float,
                 key: str = "planter.duckbill.drive") -> DuckbillDrive:
    """The drive for a follower at ``pivot`` and jaws hinged at ``hinge`` opening
    ``jaw_open`` (:func:`design_drives` for one beak, its swing refined by brentq).
    ConfigError when the horns, yoke and links do not fit."""
    e, H = hinge
    r2 = spec.jaw_horn
    if e - r2 < 0.5 * pin_diameter + 1.0:
        raise ConfigError(f"{key}.jaw_horn", r2, f"a horn that leaves the yoke's link pins apart: "
                          f"< hinge offset {e:.2f} - pin_diameter / 2 - 1 = "
                          f"{e - 0.5 * pin_diameter - 1.0:.2f} mm")
    ey = _u(beak_rot + 0.5 * math.pi)
    S = np.asarray(tip, float) + (H + spec.link_length + spec.yoke_offset) * ey
    dist = float(np.linalg.norm(S - np.asarray(pivot, float)))
    if not jaw_ratio * r2 < dist:
        raise ConfigError("planter.duckbill.jaw_ratio", jaw_ratio,
                          f"a follower horn (jaw_ratio x jaw_horn) shorter than the pivot's "
                          f"distance to the yoke, {dist:.1f} mm")
    many, fault = design_drives(spec, jaw_ratio=jaw_ratio, pivot=pivot, alpha_closed=alpha_closed,
                             tip=[tip], beak_rot=[beak_rot], hinge=hinge, jaw_open=jaw_open)
    if fault[0] == 2:
        raise ConfigError(f"{key}.jaw_horn", r2, "a push rod that drives the yoke along the beak "
                          "axis: the rod from the follower meets the slide square to it")
    one = lambda v: float(np.asarray(v).ravel()[0])                        # noqa: E731
    drv = _with(many, tip=tuple(np.asarray(many.tip)[0, 0]), beak_rot=one(many.beak_rot),
                horn_offset=one(many.horn_offset), rod=one(many.rod), phi0=one(many.phi0),
                rod_root=one(many.rod_root))
    swing = _inverse_swing(drv, jaw_open)
    if not math.isfinite(swing):
        raise ConfigError(f"{key}.jaw_horn", r2, f"a drive that reaches the jaw angle "
                          f"{math.degrees(jaw_open):.2f} deg")
    return _with(drv, swing_open=swing)


def _beaks(d: DuckbillDrive, keep: np.ndarray) -> DuckbillDrive:
    """The drive of the beaks ``keep`` selects, of a drive of :func:`design_drives`."""
    n = np.shape(d.horn_offset)[0]
    return _with(d, **{f: v[keep] for f in ("tip", "beak_rot", "horn_offset", "rod",
                                             "rod_root", "phi0", "swing_open")
                       if np.ndim(v := getattr(d, f)) and np.shape(v)[0] == n})


def _with(d: DuckbillDrive, **kw) -> DuckbillDrive:
    from dataclasses import replace
    return replace(d, **kw)


def _inverse_swing(d: DuckbillDrive, delta: float) -> float:
    """Follower swing (rad) that opens the jaws to ``delta`` (monotonic over the stroke)."""
    from scipy.optimize import brentq  # here: the validator imports the module
    f = lambda s: float(d.jaw_of_swing(np.array([s]))[0][0]) - delta      # noqa: E731
    hi = 4.0 * delta / max(d.r1 / d.r2, 1e-9)
    grid = np.linspace(0.0, hi, 401)
    vals = d.jaw_of_swing(grid)[0] - delta
    up = np.nonzero((vals[:-1] < 0) & (vals[1:] >= 0))[0]
    if not up.size:
        return float("nan")
    k = up[0]
    return brentq(f, grid[k], grid[k + 1], xtol=1e-15)


def _newton_swing(d: DuckbillDrive, delta: float, steps: int = 12) -> np.ndarray:
    """(N,) follower swing opening the jaws of a drive of N beaks to ``delta``: Newton's
    iteration on the drive's own d delta/ds from the linear ratio's swing, at most a dozen
    steps, each beak only while its step exceeds 1e-13 rad (of the synthesis's first 400
    designs, 376 still move after one step, 72 after four, none after eight: 12.1 -> 9.6 ms
    CPU for the drive column).  Nan where it leaves (0, 4 delta / ratio] or has
    not converged to 1e-12 rad: the jaw loop folds on the way (a horn angle wrapping past
    +-pi), and such a drive is refused.  Measured on 3000 random beaks: of 2919 drives
    :func:`design_drive` builds, Newton missed 279, whose smallest transmission angle
    is at most 27.8 deg, all below the default limit of 40."""
    hi = 4.0 * delta / max(d.r1 / d.r2, 1e-9)
    s = np.full(np.shape(d.horn_offset)[0], delta * d.r2 / d.r1)
    live, sub = np.arange(s.size), d
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(steps):
            # only the beaks still moving: most converge in 4 steps, a folding one never
            dl, slope = sub.jaw_of_swing(s[live][:, None])
            new = np.clip(s[live] - (dl[:, 0] - delta) / slope[:, 0], 0.0, hi)
            moving = np.abs(new - s[live]) > 1e-13
            s[live] = new
            if not moving.all():
                live, sub = live[moving], _beaks(sub, moving)
            if not live.size:
                break
        dl, _ = d.jaw_of_swing(s[:, None])
    good = np.isfinite(s) & (s > 0.0) & (np.abs(dl[:, 0] - delta) < 1e-12)
    return np.where(good, s, np.nan)


def drive_report(d: DuckbillDrive, samples: int = 401) -> dict:
    """Transmission angles over the stroke (closed to fully open): minimum per joint (deg);
    per beak ((N,) arrays) for a drive of :func:`design_drives`."""
    s = np.asarray(d.swing_open) * np.linspace(0.0, 1.0, samples)
    mu = d.transmission_angles(d.alpha_closed - s)
    out = {k: np.degrees(v.min(axis=-1)) for k, v in mu.items()}
    return {k: float(v) if np.ndim(v) == 0 else v for k, v in out.items()}
