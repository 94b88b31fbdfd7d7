"""Affine constraints ``x = T y + g`` on the state vector.

One mechanism serves every case: Dirichlet values on any DOF set, ties of a
"slave" DOF to a linear combination of free DOFs (periodic and rotated
identifications for cyclic sectors), and a zero-mean condition on a DOF set
(eliminating one DOF of the set).  The minimizer works with the reduced
unknowns ``y``: residual ``T^T R(x)`` and tangent ``T^T K(x) T``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


@dataclass
class AffineConstraint:
    """The affine map ``x = T y + g`` from reduced unknowns ``y`` to full states ``x``.

    Attributes
    ----------
    T : scipy.sparse.csr_matrix
        ``(n, m)`` matrix with full column rank.
    g : ndarray
        ``(n,)`` offset carrying the prescribed values.
    """

    T: sp.csr_matrix
    g: np.ndarray

    def expand(self, y: np.ndarray) -> np.ndarray:
        """Full state ``T y + g``."""
        return self.T @ y + self.g

    def reduce(self, r: np.ndarray) -> np.ndarray:
        """Reduced residual ``T^T r``."""
        return self.T.T @ r

    def reduce_matrix(self, K: sp.spmatrix) -> sp.csr_matrix:
        """Reduced tangent ``T^T K T``."""
        return (self.T.T @ K @ self.T).tocsr()

    def columns_of(self, rows: slice) -> np.ndarray:
        """Reduced unknowns that act only on the full DOFs ``rows``.

        Raises
        ------
        ValueError
            If some unknown acts both inside and outside ``rows``.
        """
        inside = np.zeros(self.T.shape[1], dtype=bool)
        outside = np.zeros(self.T.shape[1], dtype=bool)
        mask = np.zeros(self.T.shape[0], dtype=bool)
        mask[rows] = True
        coo = self.T.tocoo()
        inside[coo.col[mask[coo.row]]] = True
        outside[coo.col[~mask[coo.row]]] = True
        if np.any(inside & outside):
            raise ValueError("constraint couples the DOF block to other DOFs")
        return np.flatnonzero(inside)

    def restrict(self, x: np.ndarray) -> np.ndarray:
        """Reduced unknowns closest to ``x`` in least squares (exact if ``x`` is admissible)."""
        TtT = (self.T.T @ self.T).tocsc()
        return sp.linalg.spsolve(TtT, self.T.T @ (x - self.g))


class Constraints:
    """Collects fixed values and linear ties on ``n`` DOFs; builds an :class:`AffineConstraint`.

    Parameters
    ----------
    n : int
        Length of the full state vector.
    """

    def __init__(self, n: int) -> None:
        self.n = int(n)
        self._fixed: dict[int, float] = {}
        self._ties: dict[int, tuple[np.ndarray, np.ndarray, float]] = {}

    def fix(self, dofs: np.ndarray, values: np.ndarray | float = 0.0) -> Constraints:
        """Prescribe ``x[dofs] = values`` (Dirichlet)."""
        dofs = np.atleast_1d(np.asarray(dofs, dtype=np.int64))
        values = np.broadcast_to(np.asarray(values, dtype=float), dofs.shape)
        if not np.all(np.isfinite(values)):
            raise ValueError("prescribed values must be finite")
        for dof, value in zip(dofs, values, strict=True):
            self._fixed[int(dof)] = float(value)
        return self

    def tie(
        self, slave: int, masters: np.ndarray, coefficients: np.ndarray, offset: float = 0.0
    ) -> Constraints:
        """Impose ``x[slave] = sum_j coefficients[j] x[masters[j]] + offset``."""
        masters = np.atleast_1d(np.asarray(masters, dtype=np.int64))
        coefficients = np.broadcast_to(np.asarray(coefficients, dtype=float), masters.shape)
        self._ties[int(slave)] = (masters, coefficients.copy(), float(offset))
        return self

    def zero_mean(self, dofs: np.ndarray) -> Constraints:
        """Impose ``mean(x[dofs]) = 0`` by eliminating the first DOF of the set."""
        dofs = np.asarray(dofs, dtype=np.int64)
        return self.tie(dofs[0], dofs[1:], -np.ones(dofs.size - 1))

    def build(self) -> AffineConstraint:
        """Assemble ``T`` and ``g``.

        Raises
        ------
        ValueError
            If a DOF is both fixed and tied, or a tie refers to a DOF that is not free.
        """
        both = self._fixed.keys() & self._ties.keys()
        if both:
            raise ValueError(f"DOFs {sorted(both)[:5]} are both fixed and tied")
        constrained = np.zeros(self.n, dtype=bool)
        constrained[list(self._fixed)] = True
        constrained[list(self._ties)] = True
        free = np.flatnonzero(~constrained)
        column = np.full(self.n, -1, dtype=np.int64)
        column[free] = np.arange(free.size)
        rows, cols, vals = [free], [np.arange(free.size)], [np.ones(free.size)]
        g = np.zeros(self.n)
        for dof, value in self._fixed.items():
            g[dof] = value
        for slave, (masters, coefficients, offset) in self._ties.items():
            if np.any(column[masters] < 0):
                raise ValueError(f"tie of DOF {slave} refers to a DOF that is not free")
            rows.append(np.full(masters.size, slave))
            cols.append(column[masters])
            vals.append(coefficients)
            g[slave] = offset
        T = sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(self.n, free.size),
        )
        return AffineConstraint(T, g)
