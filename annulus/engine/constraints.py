"""Affine constraints ``x = T y + g`` on the state vector.

One mechanism serves every case: Dirichlet values on any DOF set, ties of a
"slave" DOF to a linear combination of free DOFs (periodic and rotated
identifications for cyclic sectors), and a zero-mean condition on a DOF set
(eliminating one DOF of the set).  The minimizer works with the reduced
unknowns ``y``: residual ``T^T R(x)`` and tangent ``T^T K(x) T``.

The reduced tangent is linear in the values of ``K``: on a fixed pattern of ``K``
(the tangent kernel's, :mod:`annulus.engine.assembly`), ``T^T K T`` is a fixed
sparse map of ``K.data`` onto a fixed pattern.  :class:`Reduction` builds that map
once per pattern (and per ``T``); each Newton iteration then only refills values,
instead of a sparse triple product with its symbolic phase and format conversions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp


class Reduction:
    """``T^T K T`` as a fixed linear map of ``K.data``, for one ``T`` and one pattern of ``K``.

    Entry ``(a, b)`` of ``A = T^T K T`` is ``sum_(i, j) T[i, a] K[i, j] T[j, b]``.
    Listing every product ``T[i, a] T[j, b]`` once gives ``A.data = S K.data`` with a
    sparse ``S`` of shape ``(nnz(A), nnz(K))``.  Entries of ``A`` that equal one
    entry of ``K`` (a free DOF against a free DOF: all but the rows touched by ties)
    are a gather, ``A.data[simple] = K.data[source]``, which is exact; only the
    others go through ``S``.  The pattern of ``A`` is structural (it keeps entries
    whose value happens to be zero), so it does not change between iterations and
    a fill-reducing ordering computed for it stays valid
    (:func:`annulus.engine.linalg.factorize`).

    Parameters
    ----------
    T : scipy.sparse.csr_matrix
        ``(n, m)`` constraint matrix.
    K : scipy.sparse.csr_matrix
        ``(n, n)`` matrix in canonical CSR form whose pattern the map is built for.
    """

    def __init__(self, T: sp.csr_matrix, K: sp.csr_matrix) -> None:
        T = sp.csr_matrix(T)
        m = T.shape[1]
        K = K.tocoo()
        per_row = np.diff(T.indptr)
        count = per_row[K.row] * per_row[K.col]
        entry = np.repeat(np.arange(K.nnz), count)
        # Position of each product within its K entry: s = p * count_col + q.
        s = np.arange(entry.size) - np.repeat(np.cumsum(count) - count, count)
        ncol = per_row[K.col][entry]
        ta = T.indptr[K.row[entry]] + s // ncol
        tb = T.indptr[K.col[entry]] + s % ncol
        a, b = T.indices[ta], T.indices[tb]
        coefficient = T.data[ta] * T.data[tb]
        # CSC order of A: by column b, then row a.
        keys, position = np.unique(b.astype(np.int64) * m + a, return_inverse=True)
        columns, rows = np.divmod(keys, m)
        self.indptr = np.searchsorted(columns, np.arange(m + 1)).astype(np.int32)
        self.indices = rows.astype(np.int32)
        contributions = np.bincount(position, minlength=keys.size)
        simple = (contributions[position] == 1) & (coefficient == 1.0)
        index = np.int32 if max(keys.size, K.nnz) < 2**31 else np.int64
        self._simple, self._source = position[simple].astype(index), entry[simple].astype(index)
        general = ~simple
        self._map = sp.csr_matrix(
            (coefficient[general], (position[general], entry[general])), shape=(keys.size, K.nnz)
        )
        self.shape = (m, m)
        for array in (self.indptr, self.indices):
            array.flags.writeable = False

    def __call__(self, K: sp.csr_matrix) -> sp.csc_matrix:
        """``T^T K T`` for a ``K`` on the pattern the map was built for (canonical CSR)."""
        data = self._map @ K.data
        data[self._simple] = K.data[self._source]
        A = sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape, copy=False)
        A.has_canonical_format = True
        return A


#: Reductions of the last few (T, pattern of K) pairs: a load step builds a new
#: AffineConstraint with the same T, and should not rebuild the map.
_REDUCTIONS: list[tuple[tuple, sp.csr_matrix, Reduction]] = []
_KEEP = 4


def _same_pattern(A: sp.csr_matrix, B: sp.csr_matrix) -> bool:
    if A.shape != B.shape or A.nnz != B.nnz:
        return False
    if A.indices is B.indices and A.indptr is B.indptr:
        return True
    return np.array_equal(A.indptr, B.indptr) and np.array_equal(A.indices, B.indices)


def _reduction(key: tuple, T: sp.csr_matrix, K: sp.csr_matrix) -> Reduction:
    for i, (cached_key, pattern, reduction) in enumerate(_REDUCTIONS):
        if cached_key == key and _same_pattern(pattern, K):
            _REDUCTIONS.insert(0, _REDUCTIONS.pop(i))
            return reduction
    reduction = Reduction(T, K)
    # Only the pattern is kept (a copy unless it is read-only, as the kernel's is).
    indices, indptr = (a if not a.flags.writeable else a.copy() for a in (K.indices, K.indptr))
    pattern = sp.csr_matrix((np.empty(indices.size), indices, indptr), shape=K.shape,
                            copy=False)
    _REDUCTIONS.insert(0, (key, pattern, reduction))
    del _REDUCTIONS[_KEEP:]
    return reduction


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
    _key: tuple | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def key(self) -> tuple:
        """Hashable identity of ``T`` (shape and entries); equal for equal ``T``."""
        if self._key is None:
            T = self.T
            self._key = (T.shape, hash((T.indptr.tobytes(), T.indices.tobytes(),
                                        T.data.tobytes())))
        return self._key

    def expand(self, y: np.ndarray) -> np.ndarray:
        """Full state ``T y + g``."""
        return self.T @ y + self.g

    def reduce(self, r: np.ndarray) -> np.ndarray:
        """Reduced residual ``T^T r``."""
        return self.T.T @ r

    def reduce_matrix(self, K: sp.spmatrix) -> sp.csc_matrix:
        """Reduced tangent ``T^T K T``, in CSC form on a pattern that depends only on ``K``'s.

        A ``K`` in canonical CSR form (the tangent kernel's) goes through a cached
        :class:`Reduction`; the returned matrices then share one read-only pattern.
        """
        K = K if K.format == "csr" else K.tocsr()
        if not K.has_canonical_format:
            K = K.copy()
            K.sum_duplicates()
        return _reduction(self.key, self.T, K)(K)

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
