"""Closed 1:1 transmission functions phi(chi) of a non-circular gear pair.

In the carrier frame, when the idler (driver) turns ``chi`` the sun (driven)
turns ``phi(chi)``.  A law is closed when ``phi(chi + 2 pi) = phi(chi) + 2 pi``
(quasi-periodic) and valid when its ratio ``phi'(chi)`` is positive everywhere.
All angles are radians.  Every law evaluates vectorised; the spline law also
holds a batch of ``N`` designs at once (knots of shape ``(N, n)``), which is how
the synthesis evaluates a whole population in one call.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

TWO_PI = 2.0 * math.pi


def within_turn(chi: np.ndarray) -> np.ndarray:
    """``chi`` reduced into one turn, [0, 2 pi]: np.mod's numbers (the same bits on
    -2 pi..8 pi, tested; beyond, within an ulp of chi, and a hundred turns out a few
    1e-14 below zero where np.mod gives 2 pi) at a seventh to a third of its cost
    (the refinement's (400, 12..60) arrays to the grid's (400, 180)), which the synthesis
    pays on every point at which it evaluates a law."""
    if np.ndim(chi) == 0:
        return chi - TWO_PI * np.floor(chi / TWO_PI)
    turns = np.floor(np.divide(chi, TWO_PI))
    turns *= TWO_PI
    return np.subtract(chi, turns, out=turns)


def second_branch_chi(law: "TransmissionLaw", chi: ArrayLike) -> np.ndarray:
    """Branch-2 idler state chi2 when branch 1 is at ``chi``: Phi(chi2) = Phi(chi) + pi.

    The second idler meshes the sun on the opposite side, half a carrier turn on.
    """
    return law.inverse(law.phi(chi) + math.pi)


class TransmissionLaw:
    """A quasi-periodic map chi -> phi with analytic derivatives up to order 3.

    Subclasses implement :meth:`_deviation`, returning the periodic part
    ``g = phi - chi`` (or its derivative of the given order) at ``c`` in ``[0, 2 pi)``.
    """

    #: Number of designs held; ``None`` for a single law.
    batch: int | None = None

    def _deviation(self, c: np.ndarray, order: int) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def _prepare(self, chi) -> np.ndarray:
        chi = np.asarray(chi, dtype=float)
        if self.batch is not None and chi.ndim <= 1:
            chi = np.broadcast_to(chi, (self.batch,) + chi.shape)
        return chi

    def derivative(self, chi: ArrayLike, order: int = 0) -> np.ndarray:
        """Phi (order 0) or its ``order``-th derivative at ``chi``.

        Parameters
        ----------
        chi : array_like
            Idler angles (rad): shape ``(M,)``; for a batch also ``(N, M)``.
        order : int
            0, 1, 2 or 3.

        Returns
        -------
        ndarray
            Shape ``(M,)`` for a single law, ``(N, M)`` for a batch.
        """
        if order not in (0, 1, 2, 3):
            raise ValueError("order must be 0..3")
        chi = self._prepare(chi)
        g = self._deviation(within_turn(chi), order)
        if order == 0:
            return chi + g
        if order == 1:
            return 1.0 + g
        return g

    def derivatives(self, chi: ArrayLike, orders: tuple[int, ...] = (0, 1, 2, 3)
                    ) -> tuple[np.ndarray, ...]:
        """Several orders at once (the spline law finds its intervals only once)."""
        chi = np.asarray(chi, dtype=float)
        # mod before broadcasting: a batch shares one grid of (M,) angles
        c = self._prepare(within_turn(chi))
        chi = self._prepare(chi)
        gs = self._deviations(c, tuple(orders))
        return tuple(chi + g if k == 0 else (1.0 + g if k == 1 else g)
                     for k, g in zip(orders, gs))

    def _deviations(self, c, orders):
        return tuple(self._deviation(c, k) for k in orders)

    def phi(self, chi: ArrayLike) -> np.ndarray:
        """Sun angle Phi(chi) (rad), quasi-periodically extended."""
        return self.derivative(chi, 0)

    def ratio(self, chi: ArrayLike) -> np.ndarray:
        """Ratio i(chi) = phi'(chi): sun speed over idler speed."""
        return self.derivative(chi, 1)

    @property
    def omega(self) -> float | np.ndarray:
        """omega = Phi(pi), the sun's turn while the idler makes half a turn.

        A float, or shape ``(N,)`` for a batch.
        """
        value = self.phi(np.array([math.pi]))[..., 0]
        return value if self.batch is not None else float(value)

    def beta(self, chi: ArrayLike) -> np.ndarray:
        """Planet turn relative to the carrier: beta(chi) = Phi(chi + pi) - omega."""
        chi = self._prepare(chi)
        return self.phi(chi + math.pi) - np.asarray(self.omega)[..., None] \
            if self.batch is not None else self.phi(chi + math.pi) - self.omega

    def inverse(self, phi: ArrayLike, iterations: int = 60) -> np.ndarray:
        """chi with Phi(chi) = phi, by safeguarded Newton steps (Phi is increasing).

        ``phi`` has the shape :meth:`derivative` returns; requires a valid law.
        """
        phi = self._prepare(phi)
        laps = np.floor(phi / TWO_PI)
        target = phi - laps * TWO_PI                 # in [0, 2 pi): chi in [0, 2 pi) too
        lo, hi = np.zeros_like(target), np.full_like(target, TWO_PI)
        chi = target.copy()
        for _ in range(iterations):
            f = self.phi(chi) - target
            lo = np.where(f < 0, chi, lo)
            hi = np.where(f > 0, chi, hi)
            step = chi - f / self.ratio(chi)
            inside = (step > lo) & (step < hi)
            chi_new = np.where(inside, step, 0.5 * (lo + hi))
            if np.all(np.abs(chi_new - chi) < 1e-15):
                chi = chi_new
                break
            chi = chi_new
        return chi + laps * TWO_PI

    def min_ratio(self, samples: int = 2048) -> float | np.ndarray:
        """Smallest ratio over a turn (shape ``(N,)`` for a batch)."""
        chi = np.linspace(0.0, TWO_PI, samples, endpoint=False)
        return self.ratio(chi).min(axis=-1)


@dataclass(frozen=True)
class CircularLaw(TransmissionLaw):
    """phi = chi: two equal circular gears."""

    def _deviation(self, c, order):
        return np.zeros_like(c)


@dataclass(frozen=True)
class LobedLaw(TransmissionLaw):
    """n-lobed law; ``lobes = 1`` is two equal ellipses turning about their foci.

    ``i(chi) = (1 - e^2) / (1 + e^2 - 2 e cos(n chi))``, integrated in closed form:
    ``phi = chi + (2/n) atan2((k - 1) s c, c^2 + k s^2)`` with
    ``s, c = sin, cos(n chi / 2)`` and ``k = (1 + e)/(1 - e)``.  For ``n = 1``
    the idler's pitch curve is ``r = A (1 - e^2)/(1 - e cos chi)`` with ``a = 2A``.
    """

    eccentricity: float
    lobes: int = 1

    def __post_init__(self):
        if not 0.0 <= self.eccentricity < 1.0:
            raise ValueError("eccentricity must be in [0, 1)")
        if int(self.lobes) != self.lobes or self.lobes < 1:
            raise ValueError("lobes must be a positive integer")

    def _deviation(self, c, order):
        e, n = self.eccentricity, self.lobes
        if order == 0:
            k = (1.0 + e) / (1.0 - e)
            s, co = np.sin(n * c / 2.0), np.cos(n * c / 2.0)
            return (2.0 / n) * np.arctan2((k - 1.0) * s * co, co * co + k * s * s)
        q = 1.0 - e * e
        D = 1.0 + e * e - 2.0 * e * np.cos(n * c)
        if order == 1:
            return q / D - 1.0
        dD = 2.0 * e * n * np.sin(n * c)
        if order == 2:  # i' = -q D' / D^2
            return -q * dD / D**2
        ddD = 2.0 * e * n * n * np.cos(n * c)  # i'' = q (2 D'^2 / D^3 - D'' / D^2)
        return q * (2.0 * dD**2 / D**3 - ddD / D**2)


def EllipticalLaw(eccentricity: float) -> LobedLaw:
    """Two equal ellipses about their foci (the one-lobed law)."""
    return LobedLaw(eccentricity, 1)


class PeriodicSplineLaw(TransmissionLaw):
    """The planter's law: a periodic cubic spline through design knots.

    The spline interpolates ``g = phi - chi`` through ``(0, 0)``,
    ``(chi_j, phi_j - chi_j)`` and ``(2 pi, 0)`` with periodic end conditions, so
    the ratio and its derivatives are continuous across the seam.

    Parameters
    ----------
    chi, phi : array_like
        Knot angles (rad), strictly increasing inside ``(0, 2 pi)``: shape ``(n,)``
        for one design or ``(N, n)`` for a batch of ``N`` designs.
    """

    def __init__(self, chi, phi):
        chi = np.asarray(chi, dtype=float)
        phi = np.asarray(phi, dtype=float)
        if chi.shape != phi.shape or chi.ndim not in (1, 2) or chi.shape[-1] < 1:
            raise ValueError("chi and phi must have the same shape (n,) or (N, n)")
        self.batch = None if chi.ndim == 1 else chi.shape[0]
        c2 = np.atleast_2d(chi)
        p2 = np.atleast_2d(phi)
        N, n = c2.shape
        x = np.concatenate([np.zeros((N, 1)), c2, np.full((N, 1), TWO_PI)], axis=1)
        y = np.concatenate([np.zeros((N, 1)), p2 - c2, np.zeros((N, 1))], axis=1)
        h = np.diff(x, axis=1)                                  # (N, K), K = n + 1
        if np.any(h <= 0):
            raise ValueError("knots must be strictly increasing inside (0, 2 pi)")
        K = n + 1
        slope = np.diff(y, axis=1) / h                          # (N, K)
        # Periodic second-derivative system, cyclic in the K interior nodes 0..K-1.
        h_prev = np.roll(h, 1, axis=1)
        A = np.zeros((N, K, K))
        rows = np.arange(K)
        A[:, rows, rows] = 2.0 * (h_prev + h)
        A[:, rows, (rows + 1) % K] += h
        A[:, rows, (rows - 1) % K] += h_prev
        rhs = 6.0 * (slope - np.roll(slope, 1, axis=1))
        M = np.linalg.solve(A, rhs[..., None])[..., 0]          # (N, K)
        M_next = np.roll(M, -1, axis=1)
        coef = np.stack([y[:, :-1],
                         slope - h * (2.0 * M + M_next) / 6.0,
                         M / 2.0,
                         (M_next - M) / (6.0 * h)], axis=-1)     # (N, K, 4)
        self.knots_chi = chi
        self.knots_phi = phi
        self._x = x                                             # (N, K + 1)
        self._coef = coef
        self._x_start = np.ascontiguousarray(x[:, :-1]).ravel()   # flat, for take()
        self._coef_flat = tuple(np.ascontiguousarray(coef[..., k]).ravel() for k in range(4))
        self._row_start = (np.arange(N) * K)[:, None]             # flat index of a row's piece 0

    @classmethod
    def from_table(cls, chi: ArrayLike, phi: ArrayLike) -> "PeriodicSplineLaw":
        """A sampled law from a table of (chi, phi) over one turn (rad).

        The table is shifted so its first pair is (0, 0); pairs at the end of the
        turn (chi >= 2 pi) are dropped, as the closure supplies them.
        """
        c = np.asarray(chi, dtype=float)
        p = np.asarray(phi, dtype=float)
        c, p = c - c[0], p - p[0]
        keep = (c > 0) & (c < TWO_PI - 1e-12)
        return cls(c[keep], p[keep])

    def _deviation(self, c, order):
        return self._deviations(c, (order,))[0]

    def _deviations(self, c, orders):
        squeeze = self.batch is None
        c2 = c.reshape(1, -1) if squeeze else c
        N, K = self._coef.shape[:2]
        inner = self._x[:, 1:-1]
        shared = _shared_sorted_row(c2)
        if shared is not None:
            # One sorted grid for every design (the synthesis's grid): each design's
            # pieces are runs of it, so one searchsorted of the knots and a repeat
            # gather the same coefficients as the comparisons and takes below.
            pos = np.searchsorted(shared, inner.ravel(), side="left").reshape(N, -1)
            ends = np.concatenate([np.zeros((N, 1), np.intp), pos,
                                   np.full((N, 1), shared.size, np.intp)], axis=1)
            counts = np.diff(ends, axis=1).ravel()
            t = (c2 - np.repeat(self._x_start, counts).reshape(c2.shape))
            a, b, cc, d = (np.repeat(coef, counts).reshape(c2.shape)
                           for coef in self._coef_flat)
        else:
            # each point's piece, as a flat index: the row's first piece plus the
            # number of its knots at or below the point (n comparisons over (N, M))
            flat = (c2 >= inner[:, :1]) + self._row_start
            for j in range(1, inner.shape[1]):
                flat += c2 >= inner[:, j:j + 1]
            t = self._x_start.take(flat)
            t = np.subtract(c2, t, out=t)
            a, b, cc, d = (coef.take(flat) for coef in self._coef_flat)
        out = []
        for order in orders:
            # (in place: the refinement's states call this twice a stage; the same
            # operations in the same order as the plain expressions, the same bits)
            if order == 0:
                v = t * d                        # a + t (b + t (cc + t d))
                v += cc
                v *= t
                v += b
                v *= t
                v += a
            elif order == 1:
                v = t * 3.0                      # b + t (2 cc + 3 t d)
                v *= d
                v += 2.0 * cc
                v *= t
                v += b
            elif order == 2:
                v = 2.0 * cc + 6.0 * t * d
            else:
                v = 6.0 * d
            out.append(v.reshape(c.shape) if squeeze else v)
        return tuple(out)


def _shared_sorted_row(c2: np.ndarray):
    """The one row of ``c2`` (N, M) if every row is it (a broadcast 1-D grid) and it is
    non-decreasing; else None.  Only a broadcast view is recognised (no comparison of rows)."""
    if c2.ndim != 2 or c2.shape[0] < 2 or c2.strides[0] != 0 or c2.shape[1] < 2:
        return None
    row = c2[0]
    return row if bool(np.all(row[1:] >= row[:-1])) else None
