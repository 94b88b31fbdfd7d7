"""Stability of a state: the smallest eigenpair of the reduced tangent.

A stationary point is a local minimum only if ``A = T^T K T`` is positive
definite.  The minimizer certifies this at every converged state from the
inertia of its factorization (:mod:`annulus.engine.linalg`).  This module supplies
the *direction* needed to leave a saddle.  Sylvester's law of inertia lets us
work with the diagonally scaled
``S = D^-1/2 A D^-1/2`` (unit diagonal, dimensionless spectrum) instead.  Its
smallest eigenvalue is found by shift-invert Lanczos (ARPACK) about
``sigma = -0.01``: ``(S - sigma I)^-1`` is positive definite when ``S`` is, and
the eigenvalue nearest ``sigma`` is the smallest one whenever ``lambda_min > -0.02``
or no positive eigenvalue lies closer to ``sigma`` than it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..engine.linalg import factorize


@dataclass
class Stability:
    """Smallest scaled eigenvalue and its eigenvector in reduced unknowns."""

    eigenvalue: float
    vector: np.ndarray


def smallest_eigenpair(
    A: sp.spmatrix, sigma: float = -0.01, max_iterations: int = 200
) -> Stability:
    """Smallest eigenvalue of the diagonally scaled ``A`` with its (unscaled) direction.

    Raises
    ------
    ValueError
        If the shifted matrix is singular or no eigenpair converged.
    """
    scale = 1.0 / np.sqrt(np.maximum(np.abs(A.diagonal()), np.finfo(float).tiny))
    D = sp.diags(scale)
    S = (D @ A @ D).tocsc()
    n = S.shape[0]
    rng = np.random.default_rng(0)
    factor = factorize(S - sigma * sp.identity(n, format="csc"))
    if factor is None:
        raise ValueError("shifted tangent is singular; choose another sigma")
    inverse = spla.LinearOperator(S.shape, matvec=factor.solve, dtype=float)
    # An escape needs a negative-curvature direction, not an accurate eigenvector: a loose
    # tolerance and a bounded iteration count keep clustered spectra from stalling ARPACK.
    try:
        values, vectors = spla.eigsh(S, k=1, sigma=sigma, which="LM", OPinv=inverse,
                                     v0=rng.standard_normal(n), ncv=min(n, 24), tol=1e-6,
                                     maxiter=max_iterations)
    except spla.ArpackNoConvergence as partial:
        if partial.eigenvalues.size == 0:
            raise ValueError("the smallest tangent eigenpair did not converge") from None
        values, vectors = partial.eigenvalues, partial.eigenvectors
    return Stability(float(values[0]), scale * vectors[:, 0])
