"""The square plate under uniform load: linear Kirchhoff bending against the series solutions.

A unit square (side ``a = 1``) with all four edges clamped or simply supported
carries a uniform pressure ``q``; the centre deflection is ``w_c = c q a^4 / D``
with ``c`` independent of ``nu`` (on straight edges ``w = 0`` kills ``w_tt``, so the
boundary conditions do not involve ``nu``).  Only the bending stiffness enters: this
is the small-deflection limit of FvK (``tests/test_plate.py`` checks that limit).

Reference values (:func:`series_coefficient`), both from Timoshenko & Woinowsky-Krieger,
*Theory of Plates and Shells* (2nd ed., 1959):

- simply supported, Navier's double series (§30, Eq. 137),
  ``w_c = 16 q / (pi^6 D) sum_{m,n odd} (-1)^((m+n)/2 - 1) / (m n (m^2 + n^2)^2)``
  (Table 8: ``0.00406``);
- clamped, the superposition of §44: the simply supported plate plus edge moments
  ``sum_n M_n sin(n pi s)`` on the four edges, the ``M_n`` chosen so that the edge slope
  vanishes.  Each part is a Lévy single series whose ODE coefficients are solved exactly
  here rather than taken from the book's tables; the truncated moment system converges
  like ``1/N^3`` (Table 35: ``0.00126``; ``0.00126532`` to six digits).

Run with ``annulus validate plate`` or ``python -m validation.plate``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse.linalg as spla
from skfem import asm

from annulus.engine import forms
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.engine.space import FvKSpace

#: Where the reference coefficients come from, by boundary condition.
SOURCES = {
    "simple": "Navier double series, Timoshenko & Woinowsky-Krieger (1959) §30 Eq. 137 "
              "(Table 8: 0.00406)",
    "clamped": "superposition of edge moments on the simply supported plate, Timoshenko & "
               "Woinowsky-Krieger (1959) §44, Levy series solved exactly (Table 35: 0.00126)",
}


def navier_coefficient(terms: int = 400) -> float:
    """``w_c D / (q a^4)`` of the simply supported square, Navier's series over odd ``m, n``."""
    k = np.arange(1, 2 * terms, 2, dtype=float)
    m, n = np.meshgrid(k, k, indexing="ij")
    sign = (-1.0) ** ((m + n) / 2 - 1)
    return float(16 / np.pi**6 * np.sum(sign / (m * n * (m**2 + n**2) ** 2)))


def _levy_basis(beta: float, x: np.ndarray) -> np.ndarray:
    """Homogeneous solutions of ``f'''' - 2 b^2 f'' + b^4 f = 0`` and their derivatives.

    ``e^{-bx}, x e^{-bx}, e^{-b(1-x)}, (1-x) e^{-b(1-x)}`` (bounded by 1 on ``[0, 1]``, so the
    high modes stay well conditioned).  Returns shape ``(3, 4, *x.shape)``: value, first and
    second derivative of each.
    """
    x = np.asarray(x, dtype=float)
    s = 1.0 - x
    ex, es = np.exp(-beta * x), np.exp(-beta * s)
    return np.array([
        [ex, x * ex, es, s * es],
        [-beta * ex, (1 - beta * x) * ex, beta * es, -(1 - beta * s) * es],
        [beta**2 * ex, (beta**2 * x - 2 * beta) * ex, beta**2 * es, (beta**2 * s - 2 * beta) * es],
    ])


def _levy(beta: float, load: float, moment: float, x: np.ndarray, derivative: int = 0):
    """``f`` (or its ``derivative``) at ``x``, the Lévy mode ``sin(b y)`` of a plate with ``D = 1``.

    ``f'''' - 2 b^2 f'' + b^4 f = load`` on ``[0, 1]`` with ``f(0) = f(1) = 0`` and
    ``f''(0) = f''(1) = moment``; the particular solution is ``load / b^4``.
    """
    ends = _levy_basis(beta, np.array([0.0, 1.0]))
    particular = load / beta**4
    matrix = np.vstack([ends[0].T, ends[2].T])
    c = np.linalg.solve(matrix, [-particular, -particular, moment, moment])
    return np.tensordot(c, _levy_basis(beta, x)[derivative], 1) + (
        particular if derivative == 0 else 0.0)


def clamped_coefficient(terms: int = 60) -> float:
    """``w_c D / (q a^4)`` of the clamped square: the moment system truncated at ``terms`` modes.

    Modes ``n = 1, 3, ...``; ``sin(n pi s)`` of a unit load is ``4 / (n pi)``.  By symmetry the
    four edges carry the same moment series ``f''_n = mu_n``.  The slope at ``x = 0`` from the
    moments on ``y = 0, 1`` (``w = sum_k mu_k sin(b_k x) h_k(y)``, slope ``b_k h_k(y)``) is
    projected on ``sin(b_n y)`` by Gauss-Legendre quadrature.
    """
    modes = np.arange(1, 2 * terms, 2)
    betas = modes * np.pi
    loads = 4.0 / (modes * np.pi)
    y, weights = np.polynomial.legendre.leggauss(600)
    y, weights = 0.5 * (y + 1.0), 0.5 * weights
    zero, half = np.array(0.0), np.array(0.5)
    load_slope = np.array([_levy(b, q, 0.0, zero, 1) for b, q in zip(betas, loads, strict=True)])
    unit_slope = np.array([_levy(b, 0.0, 1.0, zero, 1) for b in betas])
    h = np.array([b * _levy(b, 0.0, 1.0, y) for b in betas])
    cross = 2.0 * (np.sin(np.outer(betas, y)) * weights) @ h.T
    mu = np.linalg.solve(np.diag(unit_slope) + cross, -load_slope)
    load_part = np.array([_levy(b, q, 0.0, half) for b, q in zip(betas, loads, strict=True)])
    moment_part = 2.0 * mu * np.array([_levy(b, 0.0, 1.0, half) for b in betas])
    return float(np.sum(np.sin(betas / 2) * (load_part + moment_part)))


@lru_cache
def series_coefficient(bc: str) -> float:
    """The reference ``w_c D / (q a^4)`` for ``bc`` = ``"clamped"`` or ``"simple"``."""
    if bc == "clamped":
        return clamped_coefficient()
    if bc == "simple":
        return navier_coefficient()
    raise ValueError(f"bc must be 'clamped' or 'simple', got {bc!r}")


def boundary_dofs(space: FvKSpace, bc: str) -> np.ndarray:
    """Bending-basis DOFs fixed to zero on the unit square's edges.

    Clamped: ``w = 0`` and ``grad w = 0`` (with Argyris also the second derivatives along
    the edge, ``w_tt = w_nt = 0``, but not ``w_nn``).  Simply supported: ``w = 0`` and, for
    elements with vertex gradients, the tangential slope and curvature ``w_t = w_tt = 0``.
    """
    mesh, basis = space.mesh, space.bending_basis
    names = set(basis.elem.dofnames)
    vertical = mesh.facets_satisfying(lambda p: np.isclose(p[0], 0) | np.isclose(p[0], 1))
    horizontal = mesh.facets_satisfying(lambda p: np.isclose(p[1], 0) | np.isclose(p[1], 1))
    along = {"vertical": ["u_y", "u_yy"], "horizontal": ["u_x", "u_xx"]}
    if bc == "clamped":
        along = {"vertical": ["u_x", "u_y", "u_yy", "u_xy", "u_n"],
                 "horizontal": ["u_x", "u_y", "u_xx", "u_xy", "u_n"]}
    elif bc != "simple":
        raise ValueError(f"bc must be 'clamped' or 'simple', got {bc!r}")
    fixed = [basis.get_dofs(mesh.boundary_facets()).all("u")]
    for facets, key in ((vertical, "vertical"), (horizontal, "horizontal")):
        present = [name for name in along[key] if name in names]
        if present:
            fixed.append(basis.get_dofs(facets).all(present))
    return np.unique(np.concatenate(fixed))


@dataclass
class PlateResult:
    """Centre deflection of the square plate against the series value."""

    bending: str
    bc: str
    n: int
    w_center_coefficient: float
    reference: float
    dofs: int
    wall_s: float

    @property
    def rel_error(self) -> float:
        """``(w_c - reference) / reference``; signed."""
        return (self.w_center_coefficient - self.reference) / self.reference

    def record(self, material: Material) -> dict:
        """The JSON record of ``annulus validate plate``."""
        return {
            "bending": self.bending, "bc": self.bc, "n": self.n, "nu": material.nu,
            "w_center_coefficient": self.w_center_coefficient,
            "reference": self.reference, "reference_source": SOURCES[self.bc],
            "rel_error": self.rel_error, "dofs": self.dofs, "wall_s": self.wall_s,
        }


def run(bending: str = "dkt", bc: str = "clamped", n: int = 16,
        material: Material | None = None) -> PlateResult:
    """Solve the linear Kirchhoff plate on an ``n x n`` mesh of the unit square, ``q = 1``.

    The centre is a mesh vertex for even ``n``; for odd ``n`` the deflection is the
    element's value at the centre point.
    """
    material = material or Material(E=1e6, nu=0.3, t=1e-2)
    tic = time.perf_counter()
    space = FvKSpace(rectangle(1.0, 1.0, n, n), 1, bending)
    basis = space.bending_basis
    K = asm(forms.bending_tangent(material), basis)
    load = asm(forms.pressure_load, basis, p=1.0)
    free = basis.complement_dofs(boundary_dofs(space, bc))
    w = np.zeros(basis.N)
    w[free] = spla.spsolve(K[free][:, free].tocsc(), load[free])
    centre = float((basis.probes(np.array([[0.5], [0.5]])) @ w)[0])
    return PlateResult(bending, bc, n, centre * material.B, series_coefficient(bc), int(basis.N),
                       time.perf_counter() - tic)


if __name__ == "__main__":
    for condition in ("clamped", "simple"):
        out = run(bc=condition)
        print(f"{condition:8s} c = {out.w_center_coefficient:.6e}  reference "
              f"{out.reference:.6e}  rel_error {out.rel_error:+.3e}")
