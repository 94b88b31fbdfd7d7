# %% [markdown]
# # The FvK energy as scikit-fem forms
#
# Tutorial 1 solved the linear plate: one bilinear form. The Föppl–von Kármán (FvK)
# sheet adds an in-plane displacement $u$ and couples it to the deflection $w$ through
# the slopes. This tutorial takes the engine's energy apart into the small decorated
# scikit-fem forms of `annulus/engine/forms.py`, assembles the residual and the tangent
# from them by hand, and checks them the way the engine's tests do: by a **Taylor test**.
# Dropping one term — the geometric stiffness — shows what a wrong tangent looks like and
# what that term is for.
#
# Run it with `python docs/tutorials/02_fvk_forms.py` (a few seconds). Importing the file
# runs nothing; `tests/test_tutorials_method.py` calls its functions with assertions.
#
# ## The energy
#
# On the flat reference sheet $\Omega$, with a stress-free initial deflection $w_0$:
#
# $$
# \varepsilon = \operatorname{sym}\nabla u
#   + \tfrac12\left(\nabla w \otimes \nabla w - \nabla w_0 \otimes \nabla w_0\right), \qquad
# \kappa = \nabla\nabla (w - w_0),
# $$
#
# $$
# N = \frac{Y}{1 - \nu^2}\left[(1 - \nu)\,\varepsilon + \nu \operatorname{tr}\varepsilon\, I\right],
# \qquad
# M = B\left[(1 - \nu)\,\kappa + \nu \operatorname{tr}\kappa\, I\right],
# $$
#
# $$
# E[u, w] = \frac12 \int_\Omega N : \varepsilon\, dA + \frac12 \int_\Omega M : \kappa\, dA
#   - \int_\Omega p\, w\, dA ,
# $$
#
# with $Y = E t$ and $B = E t^3 / (12 (1 - \nu^2))$ (`annulus.engine.kinematics`,
# `annulus.engine.material`). We write $\mathcal C_Y$ for the membrane law
# $\varepsilon \mapsto N$ and $\mathcal C_B$ for the bending law $\kappa \mapsto M$.
#
# ## First and second variation
#
# In a direction $(v, z)$ the strain changes by
# $\delta\varepsilon = \operatorname{sym}\nabla v + \operatorname{sym}(\nabla w \otimes \nabla z)$,
# so the residual (the gradient of $E$) is
#
# $$
# R(v, z) = \int N : \operatorname{sym}\nabla v + \int (N \nabla w)\cdot\nabla z
#   + \int M : \nabla\nabla z - \int p\, z .
# $$
#
# Differentiating once more, in a direction $(\delta u, \delta w)$, gives five terms, each
# one form of `annulus/engine/forms.py`. With the shorthands
# $\hat e(v) = \operatorname{sym}\nabla v$ and
# $s(z) = \operatorname{sym}(\nabla w \otimes \nabla z)$:
#
# | form | integral | depends on the state |
# |---|---|---|
# | `membrane_tangent` | $\int \mathcal C_Y \hat e(\delta u) : \hat e(v)$ | no |
# | `coupling_tangent` | $\int \mathcal C_Y s(\delta w) : \hat e(v)$ (and transpose) | $\nabla w$ |
# | `slope_tangent` | $\int \mathcal C_Y s(\delta w) : s(z)$ | $\nabla w$ |
# | `stress_tangent` | $\int (N \nabla\delta w)\cdot\nabla z$ | $N$ |
# | `bending_tangent` | $\int \mathcal C_B \nabla\nabla\delta w : \nabla\nabla z$ | no |
#
# The fourth one, the **geometric stiffness**, is the only place where the membrane
# *stress* (not the strain's derivative) enters the tangent: a compressive $N$ makes it
# negative, and that is how buckling enters the discrete problem (tutorial 4).
#
# The state-dependent fields are passed to the forms as keyword arrays at the quadrature
# points — `grad_w` of shape `(2, nel, nqp)` and `N` of shape `(2, 2, nel, nqp)` — which
# `FvKProblem.fields` computes from a state vector.

# %%
from __future__ import annotations

import inspect

import numpy as np
import scipy.sparse as sp
from skfem import MeshTri, asm

from annulus.engine import forms
from annulus.engine.fvk import FvKProblem
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.engine.space import FvKSpace

#: A soft, thick sheet: stretching and bending terms of comparable size at slopes ~ 0.1.
MATERIAL = Material(E=2.0e5, nu=0.3, t=0.02)
#: Step sizes of the Taylor test, one per decade.
STEPS = np.array([1e-1, 1e-2, 1e-3, 1e-4])

# %% [markdown]
# ## The forms, as the engine writes them
#
# Each form is a few lines: the skfem decorator, the integrand at the quadrature points
# (`sym_grad`, `grad`, `dd` of the basis functions; `prod(a, b)` is $a \otimes b$,
# `mul(N, a)` is $N a$, `ddot` is $:$), and the integral in the docstring. Three of them,
# printed from the source (a form that needs material parameters is built by a factory
# that closes over them; a decorated form keeps its function in `.form`):

# %%
if __name__ == "__main__":
    print(inspect.getsource(forms.coupling_tangent))
    print(inspect.getsource(forms.stress_tangent.form))
    print(inspect.getsource(forms.slope_residual.form))

# %% [markdown]
# ## A small sheet
#
# A $0.8 \times 1$ rectangle, its interior nodes jittered so that no element is special,
# with the vector-Lagrange membrane of order 1, 2 or 3 and the Morley bending element
# (`FvKSpace`). The state vector is $x = [u, w]$, membrane DOFs first. No boundary
# conditions: the Taylor test checks derivatives, which do not care about them.


# %%
def sheet(order: int, n: int = 4, seed: int = 0) -> tuple[FvKProblem, np.ndarray]:
    """An ``FvKProblem`` (forms assembly) on a jittered ``n x n`` mesh, and a random state.

    ``w0`` and the state are random with slopes of order 0.1, so that every term of the
    tangent is active; a pressure of 3 Pa adds the load term.
    """
    rng = np.random.default_rng(seed)
    mesh = rectangle(1.0, 0.8, n, n)
    interior = mesh.interior_nodes()
    points = mesh.p.copy()
    points[:, interior] += 0.05 * np.sin(7.0 * mesh.p[:, interior] + 1.0)
    space = FvKSpace(MeshTri(points, mesh.t), order, "morley")
    w0 = 0.05 * rng.standard_normal(space.n_w)
    problem = FvKProblem(space, MATERIAL, w0=w0, pressure=3.0, assembly="forms")
    return problem, 0.1 * rng.standard_normal(space.size)


# %% [markdown]
# ## Residual and tangent from the table
#
# `linearize` below is the whole state-dependent assembly: the two residual forms and
# the three state-dependent tangent forms, plus the two constant matrices, put together
# as the block matrix
# $\begin{bmatrix} K_{uu} & K_{uw} \\ K_{uw}^T & K_{ww} \end{bmatrix}$.
# It is `FvKProblem.linearize` with `assembly="forms"` spelled out; the flag `geometric`
# leaves out `stress_tangent`.


# %%
def linearize(problem: FvKProblem, x: np.ndarray, geometric: bool = True
              ) -> tuple[np.ndarray, sp.csr_matrix]:
    """Residual and tangent at ``x`` assembled from the forms of ``annulus.engine.forms``."""
    space, material = problem.space, problem.material
    ub, wb = space.membrane_basis, space.bending_basis
    f = problem.fields(x)  # grad w, strain, curvature and N at the quadrature points
    _, w = space.split(x)
    K_uu = asm(forms.membrane_tangent(material), ub)
    K_bb = asm(forms.bending_tangent(material), wb)
    r_u = asm(forms.membrane_residual, ub, N=f.N)
    r_w = (asm(forms.slope_residual, wb, N=f.N, grad_w=f.grad_w)
           + K_bb @ (w - problem.w0) - asm(forms.pressure_load, wb, p=3.0))
    K_uw = asm(forms.coupling_tangent(material), wb, ub, grad_w=f.grad_w)
    K_ww = asm(forms.slope_tangent(material), wb, grad_w=f.grad_w) + K_bb
    if geometric:
        K_ww = K_ww + asm(forms.stress_tangent, wb, N=f.N)
    K = sp.bmat([[K_uu, K_uw], [K_uw.T, K_ww]], format="csr")
    return np.concatenate([r_u, r_w]), K


def agreement(order: int = 2) -> dict[str, float]:
    """Relative differences of the hand assembly, the engine's forms and the engine's kernel."""
    problem, x = sheet(order)
    R, K = linearize(problem, x)
    R_forms, K_forms = problem.linearize(x)
    kernel = FvKProblem(problem.space, MATERIAL, w0=problem.w0, pressure=3.0)
    R_kernel, K_kernel = kernel.linearize(x)
    scale_R, scale_K = np.abs(R).max(), abs(K).max()
    return {
        "residual, page vs forms": float(np.abs(R - R_forms).max() / scale_R),
        "tangent, page vs forms": float(abs(K - K_forms).max() / scale_K),
        "residual, page vs kernel": float(np.abs(R - R_kernel).max() / scale_R),
        "tangent, page vs kernel": float(abs(K - K_kernel).max() / scale_K),
        "tangent asymmetry": float(abs(K - K.T).max() / scale_K),
    }


if __name__ == "__main__":
    for name, value in agreement().items():
        print(f"{name:26s} {value:.1e}")

# %% [markdown]
# The page, the engine's `assembly="forms"` and its vectorized kernel
# (`annulus.engine.assembly.TangentKernel`, the default in every run) agree to
# round-off, and the tangent is symmetric, as a Hessian must be.
#
# ## The Taylor test
#
# If $R = \nabla E$ and $K = \nabla R$, then for a direction $d$ and a step $e$
#
# $$
# r_E(e) = \left|E(x + e d) - E(x) - e\, R(x)\cdot d\right| = O(e^2), \qquad
# r_R(e) = \left\|R(x + e d) - R(x) - e\, K(x)\, d\right\| = O(e^2),
# $$
#
# so each remainder falls by a factor 100 per decade of $e$: an observed order
# $\log_{10}(r(10e)/r(e))$ of 2. A missing or wrong term $\Delta K$ leaves
# $e\,\Delta K d$ in $r_R$, which dominates for small $e$: the order drops to 1.
# The energy remainder checks the residual against the energy (the pressure sign, the
# factor ½ of each energy), the residual remainder checks the tangent against the residual.


# %%
def taylor(order: int, geometric: bool = True, steps: np.ndarray = STEPS, n: int = 4
           ) -> dict[str, np.ndarray]:
    """Remainders ``r_E`` and ``r_R`` at ``steps`` and their observed orders."""
    problem, x = sheet(order, n)
    d = np.random.default_rng(1).standard_normal(x.size)
    E = problem.energy(x)
    R, K = linearize(problem, x, geometric)
    r_E = np.array([abs(problem.energy(x + e * d) - E - e * (R @ d)) for e in steps])
    r_R = np.array([np.linalg.norm(linearize(problem, x + e * d)[0] - R - e * (K @ d))
                    for e in steps])
    return {"steps": steps, "r_E": r_E, "r_R": r_R,
            "order_E": np.log10(r_E[:-1] / r_E[1:]), "order_R": np.log10(r_R[:-1] / r_R[1:])}


if __name__ == "__main__":
    results = {}
    for order in (1, 2, 3):
        for geometric in (True, False):
            out = results[order, geometric] = taylor(order, geometric)
            label = "full tangent" if geometric else "no stress_tangent"
            print(f"P{order} {label:18s} orders of r_E {np.round(out['order_E'], 3)}  "
                  f"of r_R {np.round(out['order_R'], 3)}")

# %% [markdown]
# With the full tangent every remainder falls at order 2, for all three membrane orders:
# from $e = 10^{-2}$ on the observed orders are within 0.01 of 2 (the first decade,
# $10^{-1} \to 10^{-2}$, is not yet asymptotic: 1.95–2.07). Without `stress_tangent` the
# energy check is unchanged (it does not involve $K$), but the tangent remainder falls at
# order 1, $r_R(e) \approx e\,\|K_N d\|$: 1.00–1.05 from $10^{-2}$ on.


# %%
def taylor_figure(results: dict) -> object:
    """Log-log remainders against the step, full tangent and without the geometric stiffness."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for (order, geometric), out in results.items():
        if order != 3:
            continue
        label = "full tangent" if geometric else "without stress_tangent"
        ax.loglog(out["steps"], out["r_R"], "o-", label=f"$r_R$, {label}")
    ax.loglog(results[3, True]["steps"], results[3, True]["r_E"], "s--", label="$r_E$")
    e = results[3, True]["steps"]
    ax.loglog(e, results[3, False]["r_R"][-1] * e / e[-1], "k:", label="slope 1")
    ax.loglog(e, results[3, True]["r_R"][0] * (e / e[0]) ** 2, "k-.", label="slope 2")
    ax.set_xlabel("step e")
    ax.set_ylabel("Taylor remainder")
    ax.set_title("P3 + Morley")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    figure = taylor_figure(results)

# %% [markdown]
# ## What the geometric stiffness is for
#
# The order-1 curve is what a Newton solver with this tangent runs into: off by $K_N$,
# Newton's error contracts only linearly, by a factor of
# about $\|K^{-1} K_N\|$ per iteration, instead of squaring. Worse, $K_N$ is the term
# that carries the sign of the stress. Without it the tangent of a compressed flat sheet
# is positive definite at every load — the stiffness $K_\text{bending}$ alone — so the
# inertia check that certifies a minimum (tutorial 3) could never see buckling, and the
# buckling pencil of tutorial 4, $K_\text{bending}\,\phi = -\Delta\, K_N\, \phi$, would
# not exist.
#
# ## Exercises
#
# 1. **Another missing term.** Drop `slope_tangent` instead of `stress_tangent`. What
#    order does the tangent remainder show, and why does dropping it make the tangent
#    *less* positive?
#
# 2. **How small a step?** Rerun `taylor(2, steps=10.0 ** -np.arange(1, 10))`. Down to
#    which step does the energy remainder keep order 2, and what stops it?
#
# 3. **Where a Taylor test is blind.** Run `taylor` at the state $x = 0$ with $w_0 = 0$
#    (edit `sheet`). Why does the remainder without `stress_tangent` then fall at order 2?
#
# <details><summary>Answers</summary>
#
# 1. Order 1 again: $r_R(e) \approx e\,\|K_\text{slope} d\|$. The slope term is
#    $\int \mathcal C_Y\, \delta\varepsilon_w : \delta\varepsilon_w \geq 0$ with
#    $\delta\varepsilon_w = \operatorname{sym}(\nabla w\otimes\nabla\delta w)$, a positive
#    semidefinite contribution, so removing it lowers the tangent's eigenvalues.
# 2. Order 2 holds down to $e = 10^{-8}$ ($r_E \approx 10^{-10}$ J); from $10^{-8}$ to
#    $10^{-9}$ the order is about 1.5. The energy itself is $|E| \approx 10^4$ J here, so
#    its round-off is a few $\epsilon |E| \approx 10^{-12}$ J, and $r_E$ at $e = 10^{-9}$
#    ($3 \cdot 10^{-12}$ J) is made of it. Steps must keep $C e^2$ well above
#    $\epsilon |E|$ — hence the steps $10^{-1} \ldots 10^{-4}$ of this page.
# 3. At $x = 0$ with $w_0 = 0$ the stress vanishes, $N = 0$, so $K_N(x) = 0$ and dropping
#    it changes nothing *at that state*; the error of the missing term,
#    $\nabla K_N$ applied to $d$ twice, is then $O(e^2)$. A Taylor test must be run at a
#    generic state, where every term is active — here a random one.
#
# </details>
#
# ## Read next
#
# - [Constraints, Newton and the rolled cylinder](../03_cylinder_newton/): boundary
#   conditions as affine constraints, the trust-region Newton solver, and the inertia
#   certificate of a minimum.
# - [Theory](../../theory/), §1 (first and second variation) and §2 (discretization,
#   membrane locking).
