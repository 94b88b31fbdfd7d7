"""The discrete Kirchhoff triangle (DKT) as a scikit-fem element.

Batoz, Bathe & Ho, *A study of three-node triangular plate bending elements*,
Int. J. Numer. Meth. Eng. 15 (1980) 1771.  The degrees of freedom are the
deflection and its gradient at the vertices, ``(w, w_x, w_y)``.  The element
does not differentiate a deflection field; it builds a rotation field
``beta_h`` in ``P2^2`` from the vertex values by the discrete Kirchhoff
constraints on each edge ``E = [a, b]`` (tangent ``s``, normal ``n``, length ``l``):

- at the vertices ``beta_h = (w_x, w_y)``;
- at the edge midpoint ``m`` the tangential component is the slope of the cubic
  Hermite interpolant of ``w`` along the edge,
  ``beta_h(m) . s = 3 (w_b - w_a) / (2 l) - (grad w_a + grad w_b) . s / 4``,
- and the normal component varies linearly, ``beta_h(m) . n = (grad w_a + grad w_b) . n / 2``.

Together, with ``e = x_b - x_a`` and ``g = (grad w_a + grad w_b) / 2``,

    beta_h(m) = g + 3 e (w_b - w_a - e . g) / (2 l^2).

The element returns ``beta_h`` as ``grad`` and the curvature ``sym grad beta_h``
as ``hess`` of its basis functions, so the FvK forms of :mod:`annulus.engine.forms`
and the kernel of :mod:`annulus.engine.assembly` use the DKT slope in every term
(docs/theory.md, "The DKT element").  ``value`` is the reduced cubic Hermite
interpolant (Ciarlet's ``P3'``: the cubic Hermite triangle with its centroid
value eliminated so that quadratics are reproduced), used by the load
``int p w``, L2 projections and point values.  Both ``beta_h`` and the value
reproduce every quadratic ``w`` exactly, which is the patch test.

``beta_h`` is not the gradient of any field of the space: the DKT is a
non-conforming, "discrete gradient" element.  Only its vertex values are
continuous between elements; the midpoint values are too, because they depend
on edge data only, so ``beta_h`` is globally continuous.
"""

from __future__ import annotations

import numpy as np
from skfem.element import DiscreteField, Element
from skfem.refdom import RefTri

#: Local edges ``(a, b)`` of a triangle, one P2 midpoint function ``4 l_a l_b`` each.
EDGES = ((0, 1), (1, 2), (2, 0))


def _barycentric(X: np.ndarray) -> np.ndarray:
    """Barycentric coordinates ``(3, ...)`` of reference points ``X`` ``(2, ...)``."""
    return np.array([1.0 - X[0] - X[1], X[0], X[1]])


def midpoint_rotations(vertices: np.ndarray) -> np.ndarray:
    """``beta_h`` at the edge midpoints as linear maps of the nine element DOFs.

    Parameters
    ----------
    vertices : ndarray, shape (2, 3, nel)
        Vertex coordinates of each element.

    Returns
    -------
    ndarray, shape (3, 2, 9, nel)
        ``C[k, c, i]``: component ``c`` of ``beta_h`` at the midpoint of edge ``EDGES[k]``
        per unit of local DOF ``i = 3 * vertex + (0: w, 1: w_x, 2: w_y)``.
    """
    nel = vertices.shape[2]
    C = np.zeros((3, 2, 9, nel))
    for k, (a, b) in enumerate(EDGES):
        e = vertices[:, b] - vertices[:, a]
        scale = 1.5 / np.sum(e * e, axis=0)
        for c in range(2):
            C[k, c, 3 * b] += scale * e[c]
            C[k, c, 3 * a] -= scale * e[c]
            for vertex in (a, b):
                for d in range(2):
                    # beta_c += g_c - 3 e_c (e . g) / (2 l^2), g = half the sum of the slopes
                    C[k, c, 3 * vertex + 1 + d] += 0.5 * ((c == d) - scale * e[c] * e[d])
    return C


class ElementTriDKT(Element):
    """The discrete Kirchhoff triangle: DOFs ``(w, w_x, w_y)`` at each vertex.

    ``grad`` of a basis function is its DKT rotation ``beta_h`` (P2), ``hess`` is
    ``sym grad beta_h`` (P1) and ``value`` is the reduced cubic Hermite interpolant.
    Affine meshes only (:class:`skfem.MeshTri`).
    """

    nodal_dofs = 3
    maxdeg = 3
    dofnames = ["u", "u_x", "u_y"]
    doflocs = np.array([[0.0, 0.0]] * 3 + [[1.0, 0.0]] * 3 + [[0.0, 1.0]] * 3)
    refdom = RefTri

    def gbasis(self, mapping, X: np.ndarray, i: int, tind: np.ndarray | None = None):
        """Basis function ``i`` at the reference points ``X`` of the elements ``tind``."""
        if not 0 <= i < 9:
            self._index_error()
        mesh = mapping.mesh
        if tind is None:
            tind = np.arange(mesh.t.shape[1])
        vertices = mesh.p[:, mesh.t[:, tind]]
        invDF = mapping.invDF(X, tind)
        shape = invDF.shape[2:]
        lam = np.broadcast_to(_barycentric(X), (3, *shape)) if X.ndim == 3 else (
            np.broadcast_to(_barycentric(X)[:, None, :], (3, *shape)))
        # Physical gradients of the barycentric coordinates (constant on affine elements).
        dlam_ref = np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
        dlam = np.einsum("ij...,ki->kj...", invDF, dlam_ref)
        node, kind = divmod(i, 3)

        # beta_h = sum_v l_v (2 l_v - 1) beta_v + sum_k 4 l_a l_b beta_k
        beta = np.zeros((2, *shape))
        dbeta = np.zeros((2, 2, *shape))
        if kind:
            phi = lam[node] * (2 * lam[node] - 1)
            dphi = (4 * lam[node] - 1) * dlam[node]
            beta[kind - 1] += phi
            dbeta[kind - 1] += dphi
        C = midpoint_rotations(vertices)[:, :, i][..., None]  # (3, 2, nel, 1)
        for k, (a, b) in enumerate(EDGES):
            phi = 4 * lam[a] * lam[b]
            dphi = 4 * (lam[a] * dlam[b] + lam[b] * dlam[a])
            beta += C[k] * phi
            dbeta += C[k][:, None] * dphi
        return (DiscreteField(value=self._value(lam, vertices, node, kind), grad=beta,
                              hess=0.5 * (dbeta + dbeta.transpose(1, 0, *range(2, dbeta.ndim)))),)

    @staticmethod
    def _value(lam: np.ndarray, vertices: np.ndarray, node: int, kind: int) -> np.ndarray:
        """Reduced cubic Hermite basis (Ciarlet, *The FEM for Elliptic Problems*, §2.2).

        The cubic Hermite triangle's centroid value is replaced by
        ``w(c) = sum_v w_v / 3 + sum_v grad w_v . (c - x_v) / 6``, exact for quadratics.
        """
        bubble = lam[0] * lam[1] * lam[2]
        if kind == 0:
            return -2 * lam[node] ** 3 + 3 * lam[node] ** 2 + 2 * bubble
        out = np.zeros(lam.shape[1:])
        for other in range(3):
            if other != node:
                edge = (vertices[kind - 1, other] - vertices[kind - 1, node])[:, None]
                weight = lam[node] * lam[other] * (2 * lam[node] + lam[other] - 1) + 1.5 * bubble
                out = out + weight * edge
        return out
