"""Inertia of the sheet: the consistent mass matrix of the FvK state ``x = [u, w]``.

The kinetic energy of a sheet of density ``rho`` and thickness ``t`` moving with
velocity ``(du/dt, dw/dt)`` is

    K = rho t / 2 int (|du/dt|^2 + (dw/dt)^2) dA = 1/2 xdot^T M xdot,

so ``M = rho t [[M_u, 0], [0, M_w]]`` with the Gram matrices ``M_u = int u . v`` of the
membrane space and ``M_w = int w z`` of the bending space.  The matrix is consistent
(assembled from the same basis functions as the energy): the Morley element's DOFs are
vertex values and edge-normal slopes, which admit no meaningful row-sum lumping.
"""

from __future__ import annotations

import scipy.sparse as sp
from skfem import Basis, BilinearForm, asm
from skfem.helpers import dot

from .material import Material
from .space import FvKSpace


@BilinearForm
def displacement_mass(du, v, _):
    """In-plane Gram form ``int du . v dA``."""
    return dot(du, v)


@BilinearForm
def deflection_mass(dw, z, _):
    """Transverse Gram form ``int dw z dA``."""
    return dw * z


def mass_matrix(
    space: FvKSpace, material: Material, density: float, inplane: bool = True
) -> sp.csr_matrix:
    """Consistent mass matrix ``rho t int (u . v + w z) dA`` on the state ``x = [u, w]``.

    Parameters
    ----------
    space : FvKSpace
        The membrane and bending spaces.
    material : Material
        Supplies the thickness ``t``.
    density : float
        Mass density ``rho`` in kg/m^3.
    inplane : bool, optional
        Include the in-plane block ``M_u``; without it the membrane is massless (its
        motion quasi-static), which leaves the energy's exact membrane relaxation valid
        for the incremental potential (docs/dynamics.md).

    Returns
    -------
    scipy.sparse.csr_matrix
        Symmetric positive semidefinite ``(space.size, space.size)`` matrix, in kg.
    """
    if not density > 0.0:
        raise ValueError(f"density must be > 0 (kg/m^3), got {density}")
    ub, wb = space.membrane_basis, space.bending_basis
    # Products of two basis functions need twice their order to be integrated exactly.
    order = 2 * max(space.membrane_order, 2)
    M_w = asm(deflection_mass, Basis(space.mesh, wb.elem, intorder=order))
    M_u = (asm(displacement_mass, Basis(space.mesh, ub.elem, intorder=order)) if inplane
           else sp.csr_matrix((space.n_u, space.n_u)))
    return (density * material.t * sp.block_diag([M_u, M_w])).tocsr()
