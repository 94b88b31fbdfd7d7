"""Sparse symmetric factorization with inertia: CHOLMOD when installed, else SuperLU.

One factorization of the FvK tangent gives the Newton step and, through its
inertia, certifies (or refutes) that a converged state is a local minimum: by
Sylvester's law of inertia the number of negative pivots of ``P^T A P = L D L^T``
equals the number of negative eigenvalues of ``A``.  Two backends provide it:

``"cholmod"``
    CHOLMOD through the optional package scikit-sparse.  A supernodal Cholesky
    ``L L^T`` is tried first; it succeeds exactly when ``A`` is positive
    definite (zero negative pivots), which is the common case in Newton
    iterations near a minimum.  When it fails, a simplicial ``L D L^T`` in the
    same fill-reducing ordering counts the negative entries of ``D``.
``"superlu"``
    scipy's SuperLU in symmetric mode (minimum degree on ``A + A^T``, diagonal
    pivots only), so that ``U = D L^T`` and the signs of ``diag(U)`` are those
    of ``D``.  Needs nothing beyond scipy.

The default is ``"cholmod"`` when scikit-sparse is importable (it factorizes
the annulus tangents faster, see ``docs/linear_solvers.md``), else
``"superlu"``; the environment variable ``ANNULUS_LINEAR_SOLVER``, read at
import, overrides it.

Neither backend pivots for stability, so the factorization of an indefinite
matrix can be inaccurate when a pivot is tiny; callers rely on it for
indefinite matrices mainly to count negative pivots.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

try:
    from sksparse.cholmod import CholmodNotPositiveDefiniteError, analyze
except ImportError:  # scikit-sparse is an optional dependency
    analyze = None

BACKENDS = ("cholmod", "superlu")
ENVIRONMENT_VARIABLE = "ANNULUS_LINEAR_SOLVER"


def available_backends() -> tuple[str, ...]:
    """Names of the backends usable in this environment, fastest first."""
    return tuple(name for name in BACKENDS if name != "cholmod" or analyze is not None)


def _default_backend() -> str:
    requested = os.environ.get(ENVIRONMENT_VARIABLE, "").strip().lower()
    if not requested:
        return available_backends()[0]
    if requested not in BACKENDS:
        raise ValueError(f"{ENVIRONMENT_VARIABLE}={requested!r}: expected one of {BACKENDS}")
    if requested not in available_backends():
        raise ImportError(
            f"{ENVIRONMENT_VARIABLE}={requested!r} needs scikit-sparse (pip install "
            "'annulus[cholmod]', with the system package libsuitesparse-dev)"
        )
    return requested


DEFAULT_BACKEND = _default_backend()

#: Pivots below this fraction of the largest one count as zero: the matrix is singular.
#: The physical pivots of the FvK tangent span about ``12 h^2 / t^2`` (bending over
#: stretching), far above it; a rigid mode left unconstrained gives a round-off pivot.
SINGULAR_PIVOT = 1e-14


def _singular(pivots: np.ndarray) -> bool:
    scale = np.abs(pivots).max(initial=0.0)
    return not np.all(np.isfinite(pivots)) or np.any(np.abs(pivots) <= SINGULAR_PIVOT * scale)


@dataclass(frozen=True)
class Factorization:
    """A symmetric factorization of ``A`` and its inertia.

    Attributes
    ----------
    negative_pivots : int
        Number of negative pivots, which equals the number of negative
        eigenvalues of ``A``.
    backend : str
        Name of the backend that computed it.
    """

    negative_pivots: int
    backend: str
    _solve: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    #: ``(p, L, d)`` with ``A[p][:, p] = L diag(d) L^T`` (``L`` unit lower triangular, CSR),
    #: kept for indefinite ``A`` only: see :func:`modified_solve` and
    #: :func:`negative_curvature_direction`.
    ldl: tuple[np.ndarray, sp.csr_matrix, np.ndarray] | None = field(default=None, repr=False)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve ``A x = b``.

        Parameters
        ----------
        b : ndarray
            Right-hand side, of shape ``(n,)`` or ``(n, k)``.

        Returns
        -------
        ndarray
            The solution, of the same shape as ``b``.
        """
        return self._solve(b)


def factorize(
    A: sp.spmatrix | sp.sparray, backend: str | None = None, inertia: bool = True
) -> Factorization | None:
    """Factorize symmetric ``A`` and count its negative eigenvalues.

    Parameters
    ----------
    A : sparse matrix
        Symmetric matrix; only its values up to round-off asymmetry matter.
    backend : {"cholmod", "superlu"}, optional
        Backend to use; defaults to :data:`DEFAULT_BACKEND`.
    inertia : bool, optional
        With False, only a positive definite ``A`` is factorized and anything else
        returns None; this skips CHOLMOD's slower LDL^T pass, which only an
        indefinite matrix needs, when the caller just asks "positive definite?".

    Returns
    -------
    Factorization or None
        None when ``A`` is numerically singular (a pivot below ``SINGULAR_PIVOT`` times
        the largest).
    """
    backend = DEFAULT_BACKEND if backend is None else backend
    if backend not in available_backends():
        raise ValueError(f"backend {backend!r} is not available; have {available_backends()}")
    A = sp.csc_matrix(A)
    factor = _factorize_cholmod(A, inertia) if backend == "cholmod" else _factorize_superlu(A)
    if not inertia and factor is not None and factor.negative_pivots:
        return None
    return factor


def _factorize_superlu(A: sp.csc_matrix) -> Factorization | None:
    try:
        lu = spla.splu(
            A,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError:
        return None
    pivots = lu.U.diagonal()
    if _singular(pivots):
        return None
    negative = int(np.count_nonzero(pivots < 0.0))
    # Symmetric mode with diagonal pivots: perm_r == perm_c and U = D L^T.
    ldl = (np.argsort(lu.perm_r), lu.L.tocsr(), pivots) if negative else None
    return Factorization(negative, "superlu", lu.solve, ldl)


def _factorize_cholmod(A: sp.csc_matrix, inertia: bool) -> Factorization | None:
    symbolic = analyze(A, mode="supernodal")
    try:
        symbolic.cholesky_inplace(A)
    except CholmodNotPositiveDefiniteError:
        return _factorize_cholmod_ldl(A, symbolic.P()) if inertia else None
    if _singular(symbolic.D()):
        return None
    return Factorization(0, "cholmod", symbolic.solve_A)


def _factorize_cholmod_ldl(A: sp.csc_matrix, p: np.ndarray) -> Factorization | None:
    # Reusing the supernodal analysis' ordering saves a second fill-reducing ordering.
    Ap = sp.csc_matrix(A[p][:, p])
    try:
        factor = analyze(Ap, mode="simplicial", ordering_method="natural")
        factor.cholesky_inplace(Ap)
    except CholmodNotPositiveDefiniteError:  # LDL^T fails only on a zero pivot
        return None
    d = factor.D()
    if _singular(d):
        return None

    def solve(b: np.ndarray) -> np.ndarray:
        x = np.empty_like(b, dtype=float)
        x[p] = factor.solve_A(b[p])
        return x

    L, _ = factor.L_D()
    return Factorization(int(np.count_nonzero(d < 0.0)), "cholmod", solve,
                         (p, sp.csr_matrix(L), d))


def modified_solve(factor: Factorization, b: np.ndarray, floor: float) -> np.ndarray:
    """Solve ``B x = b`` with the positive definite ``B = P L max(|D|, floor) L^T P^T``.

    The modified-LDL^T matrix of Gill & Murray: ``B = A`` where ``A`` is positive
    definite, and ``-B^{-1} r`` is a descent direction for any gradient ``r``.

    Parameters
    ----------
    factor : Factorization
        An indefinite factorization (``factor.ldl`` is set).
    b : ndarray
        Right-hand side.
    floor : float
        Smallest modified pivot (> 0).
    """
    p, L, d = factor.ldl
    y = spla.spsolve_triangular(L, b[p], lower=True, unit_diagonal=True)
    y /= np.maximum(np.abs(d), floor)
    x = np.empty_like(y)
    x[p] = spla.spsolve_triangular(L.T.tocsr(), y, lower=False, unit_diagonal=True)
    return x


def negative_curvature_direction(factor: Factorization, weights: np.ndarray) -> np.ndarray:
    """A direction ``z`` of negative curvature from an indefinite ``L D L^T``.

    ``z = P L^{-T} e_k`` has ``z^T A z = d_k``; ``k`` is the pivot with the most negative
    ``d_k / weights_k`` (``weights``, e.g. ``|diag A|`` in the factor's ordering, makes the
    choice independent of the scaling of the unknowns).  Moré & Sorensen (1979).
    """
    p, L, d = factor.ldl
    k = int(np.argmin(d / weights[p]))
    e = np.zeros_like(d)
    e[k] = 1.0
    z = np.empty_like(d)
    z[p] = spla.spsolve_triangular(L.T.tocsr(), e, lower=False, unit_diagonal=True)
    return z
