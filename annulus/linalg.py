"""Sparse symmetric factorization with inertia, on scipy's SuperLU.

The FvK tangent is symmetric.  SuperLU in symmetric mode (minimum degree on
``A + A^T``, diagonal pivots only) computes ``P^T A P = L U`` with
``U = D L^T``, so the signs of ``diag(U)`` are the signs of the pivots ``D`` and,
by Sylvester's law of inertia, the number of negative pivots equals the number
of negative eigenvalues of ``A``.  One factorization thus gives the Newton step
and certifies (or refutes) that a converged state is a local minimum.  On the
annulus tangents it is also about ten times faster and sparser than SuperLU's
default column ordering (measured in ``docs/performance.md``).

Without pivoting the factorization of an indefinite matrix can be inaccurate;
callers use it for indefinite matrices only to count negative pivots, and
solve only with matrices whose pivots are all positive.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


@dataclass
class Factorization:
    """A symmetric-mode SuperLU factorization and its inertia."""

    lu: spla.SuperLU
    negative_pivots: int

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve ``A x = b``."""
        return self.lu.solve(b)


def factorize(A: sp.spmatrix) -> Factorization | None:
    """Factorize symmetric ``A``; None when it is numerically singular."""
    try:
        lu = spla.splu(
            sp.csc_matrix(A),
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError:
        return None
    pivots = lu.U.diagonal()
    if not np.all(np.isfinite(pivots)) or np.any(pivots == 0.0):
        return None
    return Factorization(lu, int(np.count_nonzero(pivots < 0.0)))
