# %% [markdown]
# # A Kirchhoff plate with Morley elements in ~40 lines of scikit-fem
#
# The bending half of the Föppl–von Kármán (FvK) energy is the linear Kirchhoff plate.
# This tutorial builds it from scratch with scikit-fem — mesh, element, weak form, load,
# boundary conditions, solve — on the unit square under a uniform pressure $q$, checks
# that the form on the page is the engine's `annulus.engine.forms.bending_tangent`, and
# measures the convergence of the centre deflection against the classical series
# solutions, clamped and simply supported.
#
# Run it as a script with `python docs/tutorials/01_kirchhoff_plate.py` (a few seconds).
# Importing the file runs nothing: the work lives in functions, which
# `tests/test_tutorials_method.py` calls with assertions.
#
# ## The energy and its weak form
#
# A plate of bending modulus $B = E t^3 / (12 (1 - \nu^2))$ deflected by $w$ has the
# curvature $\kappa = \nabla\nabla w$ and the bending moment
# $M = B\,[(1 - \nu)\,\kappa + \nu\,\operatorname{tr}\kappa\, I]$
# (`annulus.engine.material.bending_moment`). Its energy under the pressure $q$ is
#
# $$
# E[w] = \frac12 \int_\Omega M : \kappa \, dA - \int_\Omega q\, w \, dA ,
# $$
#
# and its first variation in a direction $z$ is the weak form of the plate equation
# $B\,\Delta^2 w = q$:
#
# $$
# a(w, z) = \int_\Omega B\left[(1 - \nu)\, \nabla\nabla w : \nabla\nabla z
#   + \nu\, \Delta w\, \Delta z\right] dA = \int_\Omega q\, z \, dA = \ell(z)
# \quad \text{for all admissible } z .
# $$
#
# ## The Morley element
#
# $a$ needs second derivatives, so a conforming element would have to be $C^1$
# (Argyris, 21 DOFs per triangle). The Morley triangle is the cheapest way round it:
# $w$ is quadratic on each triangle, with six DOFs — the values at the three vertices and
# the normal derivatives at the three edge midpoints. $\nabla w$ jumps across edges, but
# its mean over each edge is continuous, which is enough for the *broken* form
# $a_h(w, z) = \sum_T \int_T \ldots$ (the same integrand, element by element) to converge
# (Morley 1968; Ciarlet, *The Finite Element Method for Elliptic Problems*, §6.2).
# The Hessian is constant on each triangle, so order-2 quadrature integrates $a_h$
# exactly; the engine uses order 4 because the FvK energy of tutorial 2 needs it.
#
# ## Boundary conditions
#
# On a straight edge $w = 0$ also kills the tangential derivatives of $w$ along it, so:
#
# - **clamped** ($w = \partial_n w = 0$): every boundary DOF of the Morley space is zero —
#   the vertex values *and* the midpoint normal slopes;
# - **simply supported** ($w = 0$, $M_{nn} = 0$): only the vertex values are zero; the
#   moment condition is natural (it comes out of the weak form), and the normal slopes
#   stay free.
#
# Neither condition involves $\nu$, so the centre deflection $w_c = c\, q a^4 / B$ has a
# coefficient $c$ independent of $\nu$.

# %%
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla
from skfem import Basis, BilinearForm, ElementTriMorley, LinearForm, asm
from skfem.helpers import dd, ddot, trace

from annulus.engine import forms
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from validation.plate import clamped_coefficient

#: The material of ``validation/plate.py``; ``c`` does not depend on it.
MATERIAL = Material(E=1e6, nu=0.3, t=1e-2)
#: Meshes of the convergence study: ``n x n`` squares, two triangles each.
MESHES = (4, 8, 16, 32)

# %% [markdown]
# ## The plate in scikit-fem
#
# The whole solver. `rectangle` (`annulus.engine.mesh`) cuts each square of an
# $n \times n$ grid into two triangles, with the diagonals alternating in a
# checkerboard. The two decorated functions are the bilinear form $a$ and the load
# $\ell$: `dd(w)` is the (broken) Hessian of the Morley basis function at the quadrature
# points, `trace(dd(w))` its Laplacian. `basis.get_dofs(facets)` returns the DOFs on the
# boundary facets, by name: `"u"` are the vertex values, `"u_n"` the midpoint normal
# slopes.


# %%
def bending_form(material: Material) -> BilinearForm:
    """``a(w, z) = int B [(1 - nu) dd w : dd z + nu tr(dd w) tr(dd z)] dA``."""
    B, nu = material.B, material.nu

    @BilinearForm
    def a(w, z, _):
        return B * ((1.0 - nu) * ddot(dd(w), dd(z)) + nu * trace(dd(w)) * trace(dd(z)))

    return a


@LinearForm
def load(z, w):
    """``l(z) = int q z dA`` with ``q`` passed as a keyword."""
    return w.q * z


def solve_plate(n: int, bc: str, material: Material = MATERIAL, q: float = 1.0):
    """Morley solution of the unit square on an ``n x n`` mesh under the pressure ``q``.

    Parameters
    ----------
    n : int
        Squares per side (even, so that the centre is a mesh vertex).
    bc : {"clamped", "simple"}
        Boundary condition on all four edges.

    Returns
    -------
    basis : skfem.Basis
        The Morley basis on the mesh.
    w : ndarray
        The deflection DOFs (vertex values, then midpoint normal slopes).
    """
    basis = Basis(rectangle(1.0, 1.0, n, n), ElementTriMorley(), intorder=4)
    K = asm(bending_form(material), basis)
    f = asm(load, basis, q=q)
    boundary = basis.get_dofs(basis.mesh.boundary_facets())
    fixed = boundary.all() if bc == "clamped" else boundary.all("u")
    free = basis.complement_dofs(fixed)
    w = np.zeros(basis.N)
    w[free] = spla.spsolve(K[free][:, free].tocsc(), f[free])
    return basis, w


def centre_coefficient(basis: Basis, w: np.ndarray, material: Material = MATERIAL,
                       q: float = 1.0) -> float:
    """``c = w(1/2, 1/2) B / (q a^4)`` with ``a = 1``."""
    return float((basis.probes(np.array([[0.5], [0.5]])) @ w)[0]) * material.B / q


# %% [markdown]
# That is the method: about forty lines, most of them docstrings. The engine writes the
# same form as $\int M(\nabla\nabla w) : \nabla\nabla z\, dA$ with
# $M = B\,[(1-\nu)\kappa + \nu \operatorname{tr}\kappa\, I]$, which expands to the
# integrand above. Assembled on the same basis, the two matrices agree to round-off:


# %%
def engine_form_difference(n: int = 8, material: Material = MATERIAL) -> float:
    """``max |K_page - K_engine| / max |K_engine|`` on an ``n x n`` mesh."""
    basis = Basis(rectangle(1.0, 1.0, n, n), ElementTriMorley(), intorder=4)
    K_page = asm(bending_form(material), basis)
    K_engine = asm(forms.bending_tangent(material), basis)
    return float(abs(K_page - K_engine).max() / abs(K_engine).max())


if __name__ == "__main__":
    print(f"relative difference of the two bending matrices: {engine_form_difference():.1e}")

# %% [markdown]
# ## The reference values
#
# **Simply supported: Navier's double series.** Expanding $q$ in
# $\sin(m\pi x)\sin(n\pi y)$ and dividing by the plate operator's eigenvalue
# $B\pi^4 (m^2 + n^2)^2$ gives (Timoshenko & Woinowsky-Krieger, *Theory of Plates and
# Shells*, 2nd ed. 1959, §30, Eq. 137)
#
# $$
# c_\text{simple} = \frac{16}{\pi^6} \sum_{m, n\ \text{odd}}
#   \frac{(-1)^{(m + n)/2 - 1}}{m\, n\, (m^2 + n^2)^2} = 0.00406235\ldots
# $$
#
# (their Table 8 gives 0.00406). The terms fall like $1/(m n)^3$ along the diagonal, so
# 400 odd terms in each direction leave an error far below the finite-element errors
# measured here.
#
# **Clamped: superposition.** The clamped plate is the simply supported plate plus edge
# moments $\sum_n M_n \sin(n\pi s)$ chosen so that the edge slope vanishes (§44 of the same
# book). `validation.plate.clamped_coefficient` solves the Lévy modes of that
# construction exactly and the truncated moment system numerically:
# $c_\text{clamped} = 0.00126532$ (Table 35 gives 0.00126).


# %%
def navier_coefficient(terms: int = 400) -> float:
    """``c`` of the simply supported square: Navier's series over ``terms`` odd ``m`` and ``n``."""
    k = np.arange(1, 2 * terms, 2, dtype=float)
    m, n = np.meshgrid(k, k, indexing="ij")
    sign = (-1.0) ** ((m + n) / 2 - 1)
    return float(16 / np.pi**6 * np.sum(sign / (m * n * (m**2 + n**2) ** 2)))


def reference(bc: str) -> float:
    """The series value of ``c`` for ``bc`` = ``"clamped"`` or ``"simple"``."""
    return clamped_coefficient() if bc == "clamped" else navier_coefficient()


if __name__ == "__main__":
    for condition in ("clamped", "simple"):
        print(f"{condition:8s} c = {reference(condition):.8f}")

# %% [markdown]
# ## Convergence
#
# The Morley element is non-conforming of degree 2; for a smooth solution its deflection
# error is $O(h^2)$ (Lascaux & Lesaint, "Some nonconforming finite elements for the plate
# bending problem", *RAIRO Anal. Numér.* 9, 1975), so halving $h$ divides the error by
# about four. The study solves both plates on $n = 4, 8, 16, 32$ and fits the
# observed order $\log_2(e_n / e_{2n})$ of each halving.


# %%
def convergence(meshes: tuple[int, ...] = MESHES) -> dict[str, dict[str, np.ndarray]]:
    """Signed relative error of ``c`` and the observed orders, per boundary condition."""
    out = {}
    for bc in ("clamped", "simple"):
        exact = reference(bc)
        error = np.array([centre_coefficient(*solve_plate(n, bc)) / exact - 1.0
                          for n in meshes])
        out[bc] = {"n": np.array(meshes), "error": error,
                   "rate": np.log2(np.abs(error[:-1] / error[1:]))}
    return out


def convergence_figure(study: dict[str, dict[str, np.ndarray]]):
    """Log-log plot of the relative error of ``c`` against ``h = 1/n``, with a slope-2 line."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4))
    for bc, row in study.items():
        h = 1.0 / row["n"]
        ax.loglog(h, np.abs(row["error"]), "o-", label=bc)
    h = 1.0 / study["clamped"]["n"]
    ax.loglog(h, 0.5 * np.abs(study["clamped"]["error"][0]) * (h / h[0]) ** 2, "k:",
              label=r"$\propto h^2$")
    ax.set_xlabel("element size h")
    ax.set_ylabel("relative error of the centre deflection")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    study = convergence()
    print("bc       n   rel. error   order")
    for bc, row in study.items():
        rates = ["", *(f"{r:.2f}" for r in row["rate"])]
        for n, e, r in zip(row["n"], row["error"], rates, strict=True):
            print(f"{bc:8s} {n:2d}  {e:+.3e}   {r}")
    figure = convergence_figure(study)

# %% [markdown]
# Both errors are positive (the non-conforming element is too soft here) and fall at
# order 2: at $n = 32$ the clamped plate is 2.1 % off and the simply supported one
# 0.46 %; the observed orders are 1.94–2.00 from $n = 8$ on (1.86 for the clamped
# plate's first halving, still pre-asymptotic). `docs/elements.md` has the same table for
# DKT (about ten times smaller errors) and Argyris (exact to the series' accuracy).
#
# ## Exercises
#
# 1. **Quadrature.** The Morley Hessian is constant per triangle and the load is
#    integrated against a quadratic. Solve with `intorder=2` instead of 4: does $c$
#    change beyond round-off?
#
# 2. **The wrong boundary condition.** Fix only the vertex values on a plate you call
#    clamped (i.e. forget the `"u_n"` DOFs). Which reference does the result converge to?
#
# 3. **Poisson's ratio.** Change `nu` in `MATERIAL` to 0 and to 0.45 and rerun the study.
#    Why does $c$ not change, although the form does?
#
# <details><summary>Answers</summary>
#
# 1. No: with `intorder=2` the element integrals of $a_h$ (a constant) and of $\ell$ (a
#    quadratic) are still exact, so the matrices are the same to round-off; run
#    `solve_plate` with a basis built at `intorder=2` and compare.
# 2. The simply supported one: fixing the vertex values only *is* the simply supported
#    plate, `solve_plate(n, "simple")`.
# 3. On a straight edge $w = 0$ makes $\partial_t^2 w = 0$, so the $\nu$ part of the
#    edge moment $M_{nn} = B(\partial_n^2 w + \nu\,\partial_t^2 w)$ vanishes and the strong
#    problem $B\Delta^2 w = q$ has no $\nu$ in it. Discretely, $\nu$ multiplies
#    $\int (\Delta w\,\Delta z - \nabla\nabla w : \nabla\nabla z)$, which is zero for
#    conforming $w, z$ vanishing on the boundary (integrate by parts twice); for Morley it
#    is zero up to the discretization error, so $c$ changes only in the digits that are
#    already wrong.
#
# </details>
#
# ## Read next
#
# - [The FvK energy as scikit-fem forms](../02_fvk_forms/): the membrane joins the bending
#   form, and the tangent is checked by a Taylor test.
# - [Theory, §2 "Discretization"](../../theory/#2-discretization), and
#   [Bending elements](../../elements/) for Morley against DKT and Argyris.
