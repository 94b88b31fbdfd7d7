"""Vectorized assembly of the state-dependent FvK tangent and residual.

:class:`TangentKernel` is the fast twin of the decorated forms in :mod:`annulus.engine.forms`.
``skfem.asm`` evaluates a bilinear form once per pair of local basis functions
(a Python loop of ``Nbfun_u x Nbfun_v`` iterations) and then converts a fresh COO
matrix to CSR; in a Newton loop both are repeated although neither the basis nor
the sparsity pattern changes.  The kernel instead caches, once per space and
material,

- the basis gradients at the quadrature points, laid out element-major so that
  the element matrices of all elements are a few ``einsum``/``matmul`` calls, and
- the CSR pattern of the full tangent with, for every local entry, its position
  in the CSR ``data`` array, so that assembly is one ``np.bincount``.

With ``a = grad w``, ``b = grad dw``, ``c = grad z``, ``C_Y`` the plane-stress law
of modulus ``Y' = Y / (1 - nu^2)`` and ``sym grad v`` the membrane test strain, the
state-dependent blocks are

    K_uw = int sym grad v : C_Y sym(a (x) b)
    K_ww = int c . (D + N) b,   D = Y' [(1 - nu)/2 |a|^2 I + (1 + nu)/2 a (x) a],

where ``D`` is ``slope_tangent`` written out (``sym(a (x) b) : C_Y sym(a (x) c)
= c . D b``) and ``N`` is ``stress_tangent``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import asm

from . import forms
from .material import Material
from .space import FvKSpace


def _positions(keys: np.ndarray, rows: np.ndarray, cols: np.ndarray, n: int) -> np.ndarray:
    """Indices into CSR ``data`` of entries ``(rows, cols)``, given the sorted CSR keys."""
    return np.searchsorted(keys, rows.astype(np.int64) * n + cols)


class TangentKernel:
    """Cached bases and CSR pattern for the FvK tangent ``[[K_uu, K_uw], [K_uw^T, K_ww]]``.

    Build it once per space and material; :meth:`tangent` and :meth:`state_residual`
    then take only the quadrature-point fields of a state.

    Parameters
    ----------
    space : FvKSpace
        Membrane and bending bases; their quadrature rules must coincide (they do
        for :class:`~annulus.engine.space.FvKSpace`).
    material : Material
        Supplies ``Y' = Y / (1 - nu^2)`` and ``nu`` of the membrane law ``C_Y``.
    K_membrane, K_bending : sparse matrix, optional
        The state-independent blocks ``int C_Y sym grad du : sym grad v`` and
        ``int C_B grad grad dw : grad grad z``.  Assembled from :mod:`annulus.engine.forms`
        when omitted; pass :class:`FvKProblem`'s to avoid assembling them twice.

    Notes
    -----
    The matrices returned by :meth:`tangent` share the cached, read-only ``indptr``
    and ``indices`` arrays: only ``data`` is new per call.  Operations that edit a
    pattern in place (``eliminate_zeros``, ``prune``) therefore raise instead of
    corrupting the cache; copy the matrix first if that is needed.
    """

    def __init__(
        self,
        space: FvKSpace,
        material: Material,
        K_membrane: sp.spmatrix | None = None,
        K_bending: sp.spmatrix | None = None,
    ) -> None:
        ub, wb = space.membrane_basis, space.bending_basis
        if ub.dx.shape != wb.dx.shape or not np.array_equal(ub.dx, wb.dx):
            raise ValueError("membrane and bending bases must share one quadrature rule")
        if K_membrane is None:
            K_membrane = asm(forms.membrane_tangent(material), ub)
        if K_bending is None:
            K_bending = asm(forms.bending_tangent(material), wb)
        self.n_u, self.n_w = ub.N, wb.N
        self.modulus = material.Y / (1.0 - material.nu**2)
        self.nu = material.nu
        nel, nqp = ub.dx.shape
        self._dx = ub.dx
        # Element-major layouts make each element matrix one small matmul over the
        # flattened (component, quadrature point) axis; dx sits in the membrane side.
        grad_v = np.stack([field[0].grad for field in ub.basis]) * ub.dx
        voigt = np.stack(
            [grad_v[:, 0, 0], grad_v[:, 1, 1], 0.5 * (grad_v[:, 0, 1] + grad_v[:, 1, 0])]
        )
        self._sym_grad_v = np.ascontiguousarray(voigt.transpose(2, 1, 0, 3)).reshape(
            nel, ub.Nbfun, 3 * nqp
        )
        grad_z = np.stack([field[0].grad for field in wb.basis])
        self._grad_z = np.ascontiguousarray(grad_z.transpose(2, 0, 1, 3))
        # grad u of a state is a batched matvec: element e's (component, point) rows
        # against its Nbfun_u coefficients.
        grad_u = np.stack([field[0].grad for field in ub.basis])
        self._grad_v = np.ascontiguousarray(grad_u.transpose(3, 1, 2, 4, 0)).reshape(
            nel, 4 * nqp, ub.Nbfun
        )
        self._grad_z_rows = np.ascontiguousarray(grad_z.transpose(2, 1, 3, 0)).reshape(
            nel, 2 * nqp, wb.Nbfun
        )
        self._u_dofs = np.ascontiguousarray(ub.element_dofs.T)
        self._w_dofs = np.ascontiguousarray(wb.element_dofs.T)
        self._build_pattern(K_membrane.tocoo(), K_bending.tocoo())

    def _build_pattern(self, K_membrane: sp.coo_matrix, K_bending: sp.coo_matrix) -> None:
        n_u, n = self.n_u, self.n_u + self.n_w
        u = self._u_dofs[:, :, None]
        w = n_u + self._w_dofs
        # Local entries in the order of the flattened element matrices of element_matrices:
        # K_uw (e, i, j), then the same values at the transposed positions, then K_ww (e, i, j).
        uw_rows, uw_cols = np.broadcast_arrays(u, w[:, None, :])
        ww_rows, ww_cols = np.broadcast_arrays(w[:, :, None], w[:, None, :])
        rows = np.concatenate([uw_rows.ravel(), uw_cols.ravel(), ww_rows.ravel()])
        cols = np.concatenate([uw_cols.ravel(), uw_rows.ravel(), ww_cols.ravel()])
        all_rows = np.concatenate([rows, K_membrane.row, n_u + K_bending.row])
        all_cols = np.concatenate([cols, K_membrane.col, n_u + K_bending.col])
        pattern = sp.csr_matrix((np.ones(all_rows.size), (all_rows, all_cols)), shape=(n, n))
        pattern.sum_duplicates()
        indptr, indices = pattern.indptr, pattern.indices
        keys = np.repeat(np.arange(n, dtype=np.int64), np.diff(indptr)) * n + indices
        self._perm = _positions(keys, rows, cols, n)
        nnz = indices.size
        self._constant_data = np.bincount(
            _positions(keys, K_membrane.row, K_membrane.col, n), K_membrane.data, nnz
        ) + np.bincount(
            _positions(keys, n_u + K_bending.row, n_u + K_bending.col, n), K_bending.data, nnz
        )
        indptr.flags.writeable = False
        indices.flags.writeable = False
        self.indptr, self.indices = indptr, indices

    def element_matrices(self, grad_w: np.ndarray, N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State-dependent element matrices of all elements at once.

        Parameters
        ----------
        grad_w : ndarray, shape (2, nel, nqp)
            ``a = grad w`` at the quadrature points.
        N : ndarray, shape (2, 2, nel, nqp)
            Membrane stress resultant at the quadrature points.

        Returns
        -------
        k_uw : ndarray, shape (nel, Nbfun_u, Nbfun_w)
            ``k_uw[e, i, j] = int_e sym grad v_i : C_Y sym(a (x) grad dw_j)``.
        k_ww : ndarray, shape (nel, Nbfun_w, Nbfun_w)
            ``k_ww[e, i, j] = int_e grad z_i . (D + N) grad dw_j`` (slope plus stress
            stiffness, ``D`` as in the module docstring).
        """
        b0, b1 = self._grad_z[:, :, 0], self._grad_z[:, :, 1]
        nel, nbw, nqp = b0.shape
        a0, a1 = grad_w[0][:, None], grad_w[1][:, None]
        # Voigt stress of C_Y sym(a (x) b_j) = Y' [(1 - nu) sym(a (x) b_j) + nu (a . b_j) I];
        # the shear is doubled because _sym_grad_v stores the tensor component sym grad v_01.
        Y, nu = self.modulus, self.nu
        stress = np.empty((nel, nbw, 3, nqp))
        stress[:, :, 0] = (Y * a0) * b0 + (Y * nu * a1) * b1
        stress[:, :, 1] = (Y * nu * a0) * b0 + (Y * a1) * b1
        stress[:, :, 2] = (Y * (1.0 - nu) * a1) * b0 + (Y * (1.0 - nu) * a0) * b1
        k_uw = self._sym_grad_v @ stress.reshape(nel, nbw, 3 * nqp).transpose(0, 2, 1)

        a0, a1 = grad_w
        isotropic = 0.5 * Y * (1.0 - nu) * (a0 * a0 + a1 * a1)
        aligned = 0.5 * Y * (1.0 + nu)
        G00 = (aligned * a0 * a0 + isotropic + N[0, 0]) * self._dx
        G11 = (aligned * a1 * a1 + isotropic + N[1, 1]) * self._dx
        G01 = (aligned * a0 * a1 + N[0, 1]) * self._dx
        G10 = (aligned * a0 * a1 + N[1, 0]) * self._dx
        G_b = np.empty((nel, nbw, 2, nqp))
        G_b[:, :, 0] = G00[:, None] * b0 + G01[:, None] * b1
        G_b[:, :, 1] = G10[:, None] * b0 + G11[:, None] * b1
        b = self._grad_z.reshape(nel, nbw, 2 * nqp)
        k_ww = b @ G_b.reshape(nel, nbw, 2 * nqp).transpose(0, 2, 1)
        return k_uw, k_ww

    def gradients(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``grad u`` and ``grad w`` of a state at the quadrature points.

        ``grad u(x_q) = sum_j u_j grad phi_j(x_q)`` over each element's basis functions:
        what ``basis.interpolate(u).grad`` returns, without the values and Hessians that
        scikit-fem's :class:`~skfem.element.DiscreteField` also evaluates.

        Parameters
        ----------
        u, w : ndarray, shapes (n_u,), (n_w,)
            Membrane and bending DOFs.

        Returns
        -------
        grad_u : ndarray, shape (2, 2, nel, nqp)
        grad_w : ndarray, shape (2, nel, nqp)
        """
        nel, nqp = self._dx.shape
        grad_u = np.matmul(self._grad_v, u[self._u_dofs][:, :, None])
        grad_w = np.matmul(self._grad_z_rows, w[self._w_dofs][:, :, None])
        return (grad_u.reshape(nel, 2, 2, nqp).transpose(1, 2, 0, 3),
                grad_w.reshape(nel, 2, nqp).transpose(1, 0, 2))

    def stretching_energy(self, eps: np.ndarray, N: np.ndarray) -> float:
        """``int N : eps / 2`` (``forms.stretching_energy`` with ``N = C_Y eps``), in J."""
        return 0.5 * float(np.sum(np.einsum("abeq,abeq->eq", N, eps) * self._dx))

    def tangent(self, grad_w: np.ndarray, N: np.ndarray) -> sp.csr_matrix:
        """Full tangent ``[[K_membrane, K_uw], [K_uw^T, K_bending + K_ww]]`` on the cached pattern.

        Parameters
        ----------
        grad_w : ndarray, shape (2, nel, nqp)
            ``grad w`` at the quadrature points.
        N : ndarray, shape (2, 2, nel, nqp)
            Membrane stress resultant at the quadrature points.

        Returns
        -------
        scipy.sparse.csr_matrix, shape (n_u + n_w, n_u + n_w)
            Canonical CSR (sorted, no duplicates); ``indptr``/``indices`` are the cached ones.
        """
        k_uw, k_ww = self.element_matrices(grad_w, N)
        k_uw = k_uw.ravel()
        values = np.concatenate([k_uw, k_uw, k_ww.ravel()])
        data = np.bincount(self._perm, values, self._constant_data.size)
        data += self._constant_data
        n = self.n_u + self.n_w
        K = sp.csr_matrix((data, self.indices, self.indptr), shape=(n, n), copy=False)
        K.has_canonical_format = True
        return K

    def state_residual(self, grad_w: np.ndarray, N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Membrane parts of the residual, ``int N : sym grad v`` and ``int (N grad w) . grad z``.

        Parameters
        ----------
        grad_w : ndarray, shape (2, nel, nqp)
            ``grad w`` at the quadrature points.
        N : ndarray, shape (2, 2, nel, nqp)
            Membrane stress resultant at the quadrature points.

        Returns
        -------
        r_u : ndarray, shape (n_u,)
            In-plane force balance (``forms.membrane_residual``).
        r_w : ndarray, shape (n_w,)
            Out-of-plane force of the membrane stress (``forms.slope_residual``); the
            bending and pressure terms stay with the caller.
        """
        nel, nqp = self._dx.shape
        N_voigt = np.stack([N[0, 0], N[1, 1], N[0, 1] + N[1, 0]], axis=1).reshape(nel, 3 * nqp)
        r_u = np.einsum("eik,ek->ei", self._sym_grad_v, N_voigt)
        N_a = np.einsum("abeq,beq->eaq", N, grad_w) * self._dx[:, None, :]
        r_w = np.einsum("ejaq,eaq->ej", self._grad_z, N_a)
        return (
            np.bincount(self._u_dofs.ravel(), r_u.ravel(), self.n_u),
            np.bincount(self._w_dofs.ravel(), r_w.ravel(), self.n_w),
        )
