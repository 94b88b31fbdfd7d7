"""Preconditioned conjugate gradients with a negative-curvature exit.

Along a path of load steps the tangent ``A`` of one Newton iteration differs little from
the tangent of the last converged state, whose factorization ``F`` (the one that
certified that state a minimum) is at hand.  Conjugate gradients preconditioned by ``F``
then solve ``A p = b`` in a few iterations, each a product with ``A`` and a solve with
``F`` -- at this project's sizes about a fiftieth of a factorization (docs/performance.md).
This is Nocedal & Wright's (2006) Algorithm 5.3 with the test of their Algorithm 7.1
(line-search Newton-CG): a search direction ``d`` with ``d.A d <= 0`` shows that ``A`` is
not positive definite, and the iteration stops.  In the code's names:

    Given A, b, the preconditioner solve M(.) = F^{-1}(.), tol and max_iterations:
    x = 0, res = b, z = M(res), d = z
    for k = 1, ..., max_iterations:
      if d.A d <= 0: stop, negative curvature
      a = res.z / d.A d;  x = x + a d;  res = res - a A d
      z = M(res)
      if res.z <= tol^2 b.M(b): stop, converged
      d = z + (res.z / res_old.z_old) d
    stop, not converged

``res.z = res.F^{-1} res`` is the residual's squared ``F^{-1}``-norm, which CG reduces
monotonically in the ``A``-norm of the error; the test is relative to the start's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


@dataclass(frozen=True)
class KrylovSolve:
    """Outcome of :func:`preconditioned_cg`.

    Attributes
    ----------
    x : ndarray
        The last iterate (the solution when ``converged``).
    converged : bool
        True when the relative residual reached the tolerance.
    negative_curvature : bool
        True when a direction with ``d.A d <= 0`` was met: ``A`` is not positive definite.
    iterations : int
        Products with ``A`` computed.
    """

    x: np.ndarray
    converged: bool
    negative_curvature: bool
    iterations: int


def preconditioned_cg(
    A: sp.spmatrix, b: np.ndarray, precondition: Callable[[np.ndarray], np.ndarray],
    tol: float, max_iterations: int,
) -> KrylovSolve:
    """Solve ``A x = b`` by conjugate gradients preconditioned by ``precondition``.

    Parameters
    ----------
    A : sparse matrix
        Symmetric matrix, expected positive definite.
    b : ndarray
        Right-hand side.
    precondition : callable
        ``z = M^{-1} res`` for a symmetric positive definite ``M`` (e.g. a factorization's
        ``solve``).
    tol : float
        Relative tolerance on the residual's ``M^{-1}``-norm.
    max_iterations : int
        Largest number of products with ``A``.

    Returns
    -------
    KrylovSolve
        The iterate and how the iteration ended.
    """
    x = np.zeros_like(b, dtype=float)
    res = np.array(b, dtype=float)
    z = precondition(res)
    rz = start = float(res @ z)
    if start <= 0.0:  # b = 0 (or M not positive definite): x = 0 is the answer
        return KrylovSolve(x, start == 0.0, False, 0)
    d = z.copy()
    for k in range(1, max_iterations + 1):
        Ad = A @ d
        curvature = float(d @ Ad)
        if curvature <= 0.0:
            return KrylovSolve(x, False, True, k)
        a = rz / curvature
        x += a * d
        res -= a * Ad
        z = precondition(res)
        rz, rz_old = float(res @ z), rz
        if rz <= tol**2 * start:
            return KrylovSolve(x, True, False, k)
        d = z + (rz / rz_old) * d
    return KrylovSolve(x, False, False, max_iterations)
