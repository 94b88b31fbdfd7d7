"""Finite-element spaces of the FvK sheet: in-plane displacement ``u`` and deflection ``w``.

The state vector is ``x = [u, w]``: first the vector-Lagrange membrane DOFs,
then the bending-element DOFs.  The energy code only asks the bending basis
for ``grad`` and ``hess`` of ``w`` at the quadrature points, so any scikit-fem
triangle element that provides second derivatives plugs in through
:data:`BENDING_ELEMENTS` without touching :mod:`annulus.engine.forms`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from skfem import (
    Basis,
    ElementTriArgyris,
    ElementTriMorley,
    ElementTriP1,
    ElementTriP2,
    ElementTriP3,
    ElementVector,
    MeshTri,
)

from .dkt import ElementTriDKT

#: Bending elements by name, with the quadrature order used with them.
#: Morley (quadratic, non-conforming) is the default; Argyris (quintic, C1-conforming)
#: is the conforming reference; DKT (vertex DOFs, P2 discrete gradient,
#: :mod:`annulus.engine.dkt`) is the engineering thin-plate triangle.  Orders are
#: chosen so that the FvK energy of a P3 membrane is integrated exactly: a quartic
#: with Morley's P1 slopes, a polynomial of degree 8 with the P2 slopes of DKT.
BENDING_ELEMENTS: dict[str, tuple[type, int]] = {
    "morley": (ElementTriMorley, 4),
    "dkt": (ElementTriDKT, 8),
    "argyris": (ElementTriArgyris, 8),
}

#: Lagrange elements for each component of the membrane displacement, by order.
MEMBRANE_ELEMENTS: dict[int, type] = {1: ElementTriP1, 2: ElementTriP2, 3: ElementTriP3}


@dataclass
class FvKSpace:
    """Membrane (vector Lagrange ``P<membrane_order>``) and bending spaces on one triangle mesh.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Triangulation of the reference (flat) sheet, lengths in m.
    membrane_order : int
        Polynomial order of the in-plane displacement, 1, 2 or 3.
    bending : str
        Name of the bending element, a key of :data:`BENDING_ELEMENTS`.
    """

    mesh: MeshTri
    membrane_order: int = 3
    bending: str = "morley"
    membrane_basis: Basis = field(init=False)
    bending_basis: Basis = field(init=False)

    def __post_init__(self) -> None:
        if self.membrane_order not in MEMBRANE_ELEMENTS:
            raise ValueError(
                f"membrane_order must be one of {sorted(MEMBRANE_ELEMENTS)}, "
                f"got {self.membrane_order!r}"
            )
        if self.bending not in BENDING_ELEMENTS:
            raise ValueError(
                f"bending element must be one of {sorted(BENDING_ELEMENTS)}, got {self.bending!r}"
            )
        element, intorder = BENDING_ELEMENTS[self.bending]
        membrane = ElementVector(MEMBRANE_ELEMENTS[self.membrane_order]())
        self.membrane_basis = Basis(self.mesh, membrane, intorder=intorder)
        self.bending_basis = Basis(self.mesh, element(), intorder=intorder)

    @property
    def n_u(self) -> int:
        """Number of membrane DOFs."""
        return self.membrane_basis.N

    @property
    def n_w(self) -> int:
        """Number of bending DOFs."""
        return self.bending_basis.N

    @property
    def size(self) -> int:
        """Length of the state vector ``x = [u, w]``."""
        return self.n_u + self.n_w

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Split a state vector into its membrane and bending parts (views)."""
        return x[: self.n_u], x[self.n_u :]

    def join(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Concatenate membrane and bending DOF vectors into a state vector."""
        return np.concatenate([u, w])

    def w_dofs(self, dofs: np.ndarray) -> np.ndarray:
        """Global state indices of the given bending-basis DOFs."""
        return self.n_u + np.asarray(dofs, dtype=np.int64)

    def interpolate_u(self, fun: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """Lagrange interpolant of ``fun(x) -> (2, npoints)`` in the membrane space."""
        basis = self.membrane_basis
        values = np.asarray(fun(basis.doflocs))
        out = np.zeros(basis.N)
        for component, name in enumerate(("u^1", "u^2")):
            dofs = basis.get_dofs(elements=True).all(name)
            out[dofs] = values[component, dofs]
        return out

    def project_w(self, fun: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """L2 projection of ``fun(x) -> (npoints,)`` onto the bending space.

        Exact, to round-off, for a ``fun`` that lies in the space (e.g. any
        quadratic for Morley and DKT), which is how boundary values are built.
        """
        return self.bending_basis.project(fun)
