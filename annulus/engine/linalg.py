"""Sparse symmetric factorization with inertia: CHOLMOD or PARDISO when installed, else SuperLU.

One factorization of the FvK tangent gives the Newton step and, through its
inertia, certifies (or refutes) that a converged state is a local minimum: by
Sylvester's law of inertia the number of negative pivots of ``P^T A P = L D L^T``
equals the number of negative eigenvalues of ``A``.  Three backends provide it:

``"cholmod"``
    CHOLMOD through the optional package scikit-sparse.  A supernodal Cholesky
    ``L L^T`` is tried first; it succeeds exactly when ``A`` is positive
    definite (zero negative pivots), which is the common case in Newton
    iterations near a minimum.  When it fails, a simplicial ``L D L^T`` in the
    same fill-reducing ordering counts the negative entries of ``D``.
``"pardiso"``
    Intel MKL PARDISO through the optional package pypardiso (pip wheels, no
    system packages), matrix type -2 (real symmetric indefinite): a supernodal
    ``L D L^T`` with Bunch–Kaufman pivoting in a METIS nested-dissection ordering,
    which reports the inertia itself (``iparm(22)``, ``iparm(23)``).  An indefinite
    ``A`` is refactorized by SuperLU, whose explicit factors callers may need.
``"superlu"``
    scipy's SuperLU in symmetric mode (minimum degree on ``A + A^T``, diagonal
    pivots only), so that ``U = D L^T`` and the signs of ``diag(U)`` are those
    of ``D``.  Needs nothing beyond scipy.

The default is the first importable of ``"cholmod"``, ``"pardiso"`` and
``"superlu"`` (``docs/linear_solvers.md`` has the measurements); the environment
variable ``ANNULUS_LINEAR_SOLVER``, read at import, overrides it.

SuperLU and CHOLMOD do not pivot for stability, so the factorization of an indefinite
matrix can be inaccurate when a pivot is tiny; callers rely on it for
indefinite matrices mainly to count negative pivots.
"""

from __future__ import annotations

import copy
import os
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

try:
    from sksparse.cholmod import CholmodNotPositiveDefiniteError, analyze
except ImportError:  # scikit-sparse is an optional dependency
    analyze = None
try:
    from pypardiso import PyPardisoSolver
    from pypardiso.pardiso_wrapper import PyPardisoError
except ImportError:  # pypardiso is an optional dependency
    PyPardisoSolver = None

BACKENDS = ("cholmod", "pardiso", "superlu")
ENVIRONMENT_VARIABLE = "ANNULUS_LINEAR_SOLVER"
_INSTALLED = {"cholmod": analyze is not None, "pardiso": PyPardisoSolver is not None,
              "superlu": True}
_EXTRAS = {"cholmod": "'annulus[cholmod]', with the system package libsuitesparse-dev",
           "pardiso": "'annulus[pardiso]'"}


def available_backends() -> tuple[str, ...]:
    """Names of the backends usable in this environment, in order of preference."""
    return tuple(name for name in BACKENDS if _INSTALLED[name])


def _default_backend() -> str:
    requested = os.environ.get(ENVIRONMENT_VARIABLE, "").strip().lower()
    if not requested:
        return available_backends()[0]
    if requested not in BACKENDS:
        raise ValueError(f"{ENVIRONMENT_VARIABLE}={requested!r}: expected one of {BACKENDS}")
    if requested not in available_backends():
        raise ImportError(
            f"{ENVIRONMENT_VARIABLE}={requested!r} is not installed (pip install "
            f"{_EXTRAS[requested]})"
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
    backend : {"cholmod", "pardiso", "superlu"}, optional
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
    if backend == "pardiso":
        factor = _factorize_pardiso(A, inertia)
    else:
        A = A if A.format == "csc" else sp.csc_matrix(A)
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


#: Upper-triangle gathers of the last few patterns factorized by PARDISO.
_UPPER: list[tuple[sp.spmatrix, sp.csr_matrix, np.ndarray]] = []


def _upper_triangle(A: sp.spmatrix) -> sp.csr_matrix:
    """``triu(A)`` in CSR form, by a gather cached for ``A``'s pattern."""
    for i, (pattern, upper, source) in enumerate(_UPPER):
        if (pattern.format == A.format and pattern.shape == A.shape and pattern.nnz == A.nnz
                and (pattern.indices is A.indices
                     or (np.array_equal(pattern.indptr, A.indptr)
                         and np.array_equal(pattern.indices, A.indices)))):
            _UPPER.insert(0, _UPPER.pop(i))
            return sp.csr_matrix((A.data[source], upper.indices, upper.indptr), shape=A.shape)
    position = A.copy()
    position.data = np.arange(A.nnz, dtype=float)
    upper = sp.triu(position, format="csr")
    upper.sort_indices()
    source = upper.data.astype(np.int64)
    pattern = A.copy() if A.indices.flags.writeable else A
    _UPPER.insert(0, (pattern, upper, source))
    del _UPPER[2:]
    return sp.csr_matrix((A.data[source], upper.indices, upper.indptr), shape=A.shape)


_PARDISO_TEMPLATE: list = []


def _pardiso_solver():
    """A fresh PARDISO handle; the MKL library is located once (pypardiso searches for it
    on every construction, about 0.4 s)."""
    if not _PARDISO_TEMPLATE:
        # pypardiso compares each solve's matrix with a stored copy of the factorized one
        # (its default below 5e7 nonzeros): 30 ms per solve here, against 0.3 s for hashing.
        template = PyPardisoSolver(mtype=-2)
        # MKL's threaded factorization is not bitwise reproducible, and a resumed run must
        # repeat the uninterrupted one exactly: one thread (numpy's BLAS is not MKL's).
        template.libmkl.MKL_Set_Num_Threads(1)
        _PARDISO_TEMPLATE.append(template)
    solver = copy.copy(_PARDISO_TEMPLATE[0])
    solver.pt = np.zeros_like(solver.pt)  # the handle of this factorization
    solver.iparm = np.zeros_like(solver.iparm)
    return solver


def _factorize_pardiso(A: sp.spmatrix, inertia: bool) -> Factorization | None:
    A = A if A.format in ("csr", "csc") else sp.csr_matrix(A)
    if not A.has_canonical_format:
        A = A.copy()
        A.sum_duplicates()
    upper = _upper_triangle(A)
    if not np.all(np.diff(upper.indptr)):
        return None  # an empty row of the upper triangle: a zero row and column of A
    solver = _pardiso_solver()
    try:
        solver.factorize(upper)
    except PyPardisoError:  # e.g. a zero pivot
        solver.free_memory(everything=True)
        return None
    perturbed = int(solver.get_iparm(14))
    negative = int(solver.get_iparm(23))
    positive = int(solver.get_iparm(22))
    if perturbed or positive + negative != A.shape[0]:
        # PARDISO replaces pivots below 1e-8 ||A|| by that size: A is numerically singular.
        solver.free_memory(everything=True)
        return None
    if negative:
        solver.free_memory(everything=True)
        # A caller that only asks "positive definite?" needs no factors of an indefinite A.
        return _factorize_superlu(sp.csc_matrix(A)) if inertia else None

    def solve(b: np.ndarray) -> np.ndarray:
        x = solver.solve(upper, np.asarray(b, dtype=float))
        return x.reshape(np.shape(b))

    factorization = Factorization(0, "pardiso", solve)
    # pypardiso never frees MKL's factor by itself.
    weakref.finalize(factorization, solver.free_memory, True)
    return factorization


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
