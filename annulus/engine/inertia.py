"""Inertia of the sheet: the consistent mass matrix of the FvK or the exact state.

The kinetic energy of a sheet of density ``rho`` and thickness ``t`` moving with
velocity ``(du/dt, dw/dt)`` is

    K = rho t / 2 int (|du/dt|^2 + (dw/dt)^2) dA = 1/2 xdot^T M xdot,

so ``M = rho t [[M_u, 0], [0, M_w]]`` with the Gram matrices ``M_u = int u . v`` of the
membrane space and ``M_w = int w z`` of the bending space.  The matrix is consistent
(assembled from the same basis functions as the energy): the Morley element's DOFs are
vertex values and edge-normal slopes, which admit no meaningful row-sum lumping.

In exact kinematics (:mod:`annulus.engine.exact`) the state holds the three Argyris
components of ``u = phi - X``, so ``M = rho t diag(G, G, G)`` with the Argyris Gram
matrix ``G = int phi_i phi_j dA`` taken on the stored, element-size-scaled DOFs
(``G = S G_skfem S``, ``S = diag(ExactSpace.scale)``) that the exact energy acts on.
:func:`mass_matrix` takes either space, so its callers need not know the kinematics.
"""

from __future__ import annotations

import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementTriArgyris, asm
from skfem.helpers import dot

from .exact import ExactSpace
from .material import Material
from .space import FvKSpace

#: Polynomial degree of the Argyris element; a product of two of its basis functions
#: (degree 10 on an affine triangle) is integrated exactly at twice it.
ARGYRIS_DEGREE = 5


@BilinearForm
def displacement_mass(du, v, _):
    """In-plane Gram form ``int du . v dA``."""
    return dot(du, v)


@BilinearForm
def deflection_mass(dw, z, _):
    """Transverse Gram form ``int dw z dA``."""
    return dw * z


def mass_matrix(
    space: FvKSpace | ExactSpace, material: Material, density: float, inplane: bool = True
) -> sp.csr_matrix:
    """Consistent mass matrix ``rho t int (u . v + w z) dA`` of the state of ``space``.

    FvK: the state ``x = [u, w]``; exact (an :class:`~annulus.engine.exact.ExactSpace`):
    ``x = [u_x, u_y, u_z]``, the in-plane block being that of ``(u_x, u_y)``
    (:func:`exact_mass_matrix`).

    Parameters
    ----------
    space : FvKSpace or ExactSpace
        The membrane and bending spaces, or the three Argyris components.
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
    if isinstance(space, ExactSpace):
        return exact_mass_matrix(space, material, density, inplane)
    if not density > 0.0:
        raise ValueError(f"density must be > 0 (kg/m^3), got {density}")
    ub, wb = space.membrane_basis, space.bending_basis
    # Products of two basis functions need twice their order to be integrated exactly.
    order = 2 * max(space.membrane_order, 2)
    M_w = asm(deflection_mass, Basis(space.mesh, wb.elem, intorder=order))
    M_u = (asm(displacement_mass, Basis(space.mesh, ub.elem, intorder=order)) if inplane
           else sp.csr_matrix((space.n_u, space.n_u)))
    return (density * material.t * sp.block_diag([M_u, M_w])).tocsr()


@BilinearForm
def scalar_mass(u, v, _):
    """Scalar Gram form ``int u v dA`` (one Argyris component)."""
    return u * v


def exact_mass_matrix(space: ExactSpace, material: Material, density: float,
                      inplane: bool = True) -> sp.csr_matrix:
    """Consistent mass matrix ``rho t int (u . v) dA`` of the exact state ``[u_x, u_y, u_z]``.

    The Argyris Gram matrix ``G`` is integrated exactly (order ``2 x 5``) and scaled to the
    stored DOFs, ``S G S`` with ``S = diag(space.scale)``, so that ``x^T M x`` is
    ``rho t int |u|^2`` for the field ``u`` the exact energy sees.  Without ``inplane`` the
    ``(u_x, u_y)`` rows hold no entries at all (massless in-plane components, as FvK's).
    Arguments and return are those of :func:`mass_matrix`.
    """
    if not density > 0.0:
        raise ValueError(f"density must be > 0 (kg/m^3), got {density}")
    basis = Basis(space.mesh, ElementTriArgyris(), intorder=2 * ARGYRIS_DEGREE)
    scale = sp.diags(space.scale)
    G = scale @ asm(scalar_mass, basis) @ scale
    inplane_block = G if inplane else sp.csr_matrix((space.n, space.n))
    return (density * material.t * sp.block_diag([inplane_block, inplane_block, G])).tocsr()
