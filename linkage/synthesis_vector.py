"""The synthesis's design vector: ``[L1, L2, psi_a, psi_b, phi_1..phi_n, chi_1..chi_n]``
in mm and degrees, its bounds (``[planter.synthesis.bounds]``), its columns and its
conversions to and from designs (:class:`linkage.planter_case.PlanterDesign`, one design in
config units; :class:`linkage.planter.DesignBatch`, a batch in radians).
"""
from __future__ import annotations

import numpy as np

from linkage.planter import DesignBatch
from linkage.planter_case import PlanterDesign


def design_columns(n: int) -> list[str]:
    return ["L1", "L2", "psi_a", "psi_b"] + [f"phi_{j}" for j in range(1, n + 1)] + \
        [f"chi_{j}" for j in range(1, n + 1)]


def batch_from_vectors(X: np.ndarray, n: int) -> DesignBatch:
    """Design vectors (N, 4 + 2n) in mm/deg -> a batch in radians."""
    return DesignBatch(L1=X[:, 0], L2=X[:, 1], psi_a=np.radians(X[:, 2]),
                       psi_b=np.radians(X[:, 3]), phi=np.radians(X[:, 4:4 + n]),
                       chi=np.radians(X[:, 4 + n:4 + 2 * n]))


def design_from_vector(x: np.ndarray, n: int) -> PlanterDesign:
    xs = [float(v) for v in x]
    return PlanterDesign(L1=xs[0], L2=xs[1], psi_a=xs[2], psi_b=xs[3],
                         phi=tuple(xs[4:4 + n]), chi=tuple(xs[4 + n:4 + 2 * n]))


def vector_from_design(d: PlanterDesign) -> np.ndarray:
    return np.array([d.L1, d.L2, d.psi_a, d.psi_b, *d.phi, *d.chi], float)


def knot_gaps(knots: np.ndarray) -> np.ndarray:
    """Smallest gap (deg) between consecutive knots of each row, 0 and 360 included."""
    N = len(knots)
    return np.diff(np.concatenate([np.zeros((N, 1)), knots, np.full((N, 1), 360.0)], axis=1),
                   axis=1).min(axis=1)
