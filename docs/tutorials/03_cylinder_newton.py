# %% [markdown]
# # Constraints, Newton and the rolled cylinder
#
# Tutorial 2 assembled the FvK residual $R$ and tangent $K$. This one solves with them:
# boundary conditions become an affine map $x = T y + g$
# (`annulus.engine.constraints`), Newton's method runs on the reduced unknowns $y$
# (`annulus.solve.minimizer.minimize`), and the inertia of the factorized tangent
# certifies that the answer is a minimum. The test case is the cylinder rolling of the
# paper's supplementary information (`validation/cylinder.py`), whose exact solution is
# known; it also shows why the membrane is P3.
#
# Run it with `python docs/tutorials/03_cylinder_newton.py` (under a minute). Importing
# the file runs nothing; `tests/test_tutorials_method.py` calls its functions.
#
# ## The rolled sheet
#
# A strip $0 \le x \le L = 2\pi$, $0 \le y \le b = 1$ has its short edge $x = 0$ clamped
# and its short edge $x = L$ prescribed on the FvK cylinder of curvature $\kappa$:
#
# $$
# w = \tfrac12 \kappa L^2, \quad \partial_x w = \kappa L, \quad
# u_x = -\tfrac16 \kappa^2 L^3, \quad u_y = 0 \qquad (x = L).
# $$
#
# The long edges are free. The parabolic cylinder $w = \kappa x^2/2$,
# $u_x = -\kappa^2 x^3/6$ has $\partial_x u_x + \tfrac12 (\partial_x w)^2 = 0$: zero FvK
# strain. For $\nu = 0$ it is therefore the exact minimizer, with the pure bending energy
#
# $$
# U = \tfrac12 B \kappa^2 L b = \pi B \approx 3.07 \cdot 10^{-4}\ \text{J}
# $$
#
# for the paper's sheet ($E = 0.907$ MPa, $t = 1$ mm). (For $\nu \ne 0$ the free edges curl
# anticlastically; see the end of this page.)

# %%
from __future__ import annotations

import math

import numpy as np

from annulus.engine.constraints import AffineConstraint, Constraints
from annulus.engine.fvk import FvKProblem
from annulus.engine.linalg import factorize
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.engine.space import FvKSpace
from annulus.solve.continuation import predict
from annulus.solve.minimizer import NewtonOptions, SolveResult, minimize
from validation.cylinder import CylinderCase, anticlastic_correction, exact_energy, run

LENGTH = 2.0 * math.pi
#: The paper's material with nu = 0, where the cylinder is exact.
MATERIAL = Material(nu=0.0)


def sheet(order: int = 3, nx: int = 8, ny: int = 4, material: Material = MATERIAL
          ) -> FvKProblem:
    """The FvK problem on the ``L x 1`` strip: P``order`` membrane, Morley bending."""
    return FvKProblem(FvKSpace(rectangle(LENGTH, 1.0, nx, ny), order, "morley"), material)


# %% [markdown]
# ## Boundary conditions as an affine map
#
# Every boundary condition of the engine — Dirichlet values, periodic or rotated ties,
# zero means — is one affine map from reduced unknowns $y$ to full states,
#
# $$
# x = T y + g ,
# $$
#
# built by `Constraints`: `fix(dofs, values)` puts the values into $g$ and removes the
# DOFs from the columns of $T$; `tie(slave, masters, coefficients)` writes a row of $T$.
# The boundary values come from the spaces themselves: `interpolate_u` is the Lagrange
# interpolant (exact for the cubic $u_x$ in P3), `project_w` the $L^2$ projection onto the
# Morley space (exact for the quadratic $w$: its vertex values *and* midpoint normal
# slopes). Clamping the end means fixing *all* DOFs on its facets, slopes included.


# %%
def cylinder_constraint(space: FvKSpace, kappa: float) -> AffineConstraint:
    """Clamp ``x = 0`` and put ``x = L`` on the cylinder of curvature ``kappa``."""
    ends = space.mesh.facets_satisfying(
        lambda p: np.isclose(p[0], 0.0) | np.isclose(p[0], LENGTH))
    u = space.interpolate_u(lambda p: np.array([-(kappa**2) * p[0] ** 3 / 6, 0.0 * p[0]]))
    w = space.project_w(lambda p: kappa * p[0] ** 2 / 2)
    u_dofs = space.membrane_basis.get_dofs(ends).all()
    w_dofs = space.bending_basis.get_dofs(ends).all()
    constraints = Constraints(space.size)
    constraints.fix(u_dofs, u[u_dofs])
    constraints.fix(space.w_dofs(w_dofs), w[w_dofs])
    return constraints.build()


if __name__ == "__main__":
    problem = sheet()
    constraint = cylinder_constraint(problem.space, 1.0)
    print(f"state: {problem.space.size} DOFs ({problem.space.n_u} membrane, "
          f"{problem.space.n_w} bending); T is {constraint.T.shape[0]} x {constraint.T.shape[1]}")

# %% [markdown]
# The minimizer never sees $x$ directly: it works with the reduced energy
# $y \mapsto E(T y + g)$, whose gradient and Hessian are
#
# $$
# r = T^T R(T y + g), \qquad A = T^T K(T y + g)\, T
# $$
#
# (`AffineConstraint.reduce` and `reduce_matrix`). A Newton step solves $A\,\delta y = -r$.
#
# ## Plain Newton, and why it is not enough
#
# The obvious start is $x_0 = g$: the ends on their prescribed values, the rest flat.
# Here are eight plain Newton steps from it, with the energy and the number of negative
# pivots of $A$ at each iterate:


# %%
def plain_newton(problem: FvKProblem, constraint: AffineConstraint, x0: np.ndarray,
                 iterations: int = 8) -> list[tuple[float, int]]:
    """``(energy, negative pivots of A)`` at each of ``iterations`` full Newton steps."""
    y = constraint.restrict(x0)
    history = []
    for _ in range(iterations):
        x = constraint.expand(y)
        R, K = problem.linearize(x)
        factor = factorize(constraint.reduce_matrix(K))
        history.append((problem.energy(x), factor.negative_pivots))
        y = y + factor.solve(-constraint.reduce(R))
    return history


if __name__ == "__main__":
    U = 0.5 * MATERIAL.B * LENGTH
    for k, (energy, negative) in enumerate(plain_newton(problem, constraint,
                                                        np.zeros(problem.space.size))):
        print(f"iteration {k}: E / U = {energy / U:9.3e}, negative pivots {negative}")

# %% [markdown]
# The start stores an enormous stretching energy ($10^{11}\,U$) in the row of elements
# next to $x = L$, where $w$ jumps from 0 to $\kappa L^2/2$; Newton's quadratic model is
# useless that far from the solution, the tangent turns indefinite, and the iterates
# wander. Two things fix it, and the engine has both.
#
# **A predictor.** `annulus.solve.continuation.predict` minimizes the quadratic model at
# a *converged* state over the new admissible set — one linear solve,
# $T^T K T\, \eta = -T^T (R + K\, \delta g)$ with $\delta g$ the change of prescribed
# values — and then minimizes exactly over the membrane unknowns at the predicted
# deflection (`FvKProblem.relax`: at fixed $w$ the energy is quadratic in $u$). From the
# flat state, the linear model puts $w$ on the parabola (a linear plate problem whose
# solution is in the Morley space) and the relaxation finds the cubic $u_x$.
#
# **A globalized Newton method.** `minimize` is a trust-region Newton method: it accepts
# a step only if the energy falls by a fair share of what the quadratic model promised,
# uses the directions of negative curvature its factorization exposes, and relaxes the
# membrane after every trial (`docs/theory.md` §3). Its energy never rises, but it is no
# substitute for a good start: from $x_0 = g$ it too ends its 30 iterations unconverged
# (`minimize(problem, np.zeros(problem.space.size), constraint).converged` is `False`).
# From the prediction it needs one.


# %%
def roll(problem: FvKProblem, kappa: float = 1.0) -> tuple[np.ndarray, SolveResult]:
    """Tangent prediction from the flat sheet to curvature ``kappa``; ``minimize`` from it."""
    space = problem.space
    flat, target = cylinder_constraint(space, 0.0), cylinder_constraint(space, kappa)
    guess = predict(problem, [np.zeros(space.size)], [0.0], [flat], kappa, target)
    scale = 0.5 * problem.material.B * kappa**2 * LENGTH
    return guess, minimize(problem, guess, target, NewtonOptions(energy_scale=1e-6 * scale))


if __name__ == "__main__":
    guess, result = roll(problem)
    print(f"prediction: E / U - 1 = {problem.energy(guess) / U - 1:.1e}")
    print(f"minimize: converged {result.converged} in {result.iterations} iteration(s), "
          f"E / U - 1 = {result.energy / U - 1:.1e}, "
          f"negative eigenvalues {result.negative_eigenvalues}")

# %% [markdown]
# The prediction already is the exact cylinder (to round-off), and `minimize` confirms it
# in one iteration. In general the load is applied in steps, each started from
# `predict` (which compares a tangent and a secant extrapolation and keeps the one of
# lower energy); `validation.cylinder.run` does exactly that in four curvature steps.
#
# ## Convergence test and certificate
#
# `minimize` stops when the Newton decrement $\lambda^2 = -r\cdot\delta y$ and the scaled
# residual $\rho^2 = \sum_i r_i^2 / |A_{ii}|$ both fall below `energy_tol` times
# $\max(|E|, \text{energy\_scale})$ — energy units, independent of how DOFs are scaled —
# **and** the last factorization $P^T A P = L D L^T$ has no negative pivot. By Sylvester's
# law of inertia the number of negative pivots of $D$ is the number of negative
# eigenvalues of $A$, so `negative_eigenvalues == 0` at convergence certifies a strict
# local minimum of the reduced energy (`annulus.engine.linalg.factorize`). A stationary
# point with negative eigenvalues is a saddle, and the minimizer leaves it along a
# direction of negative curvature instead of stopping there.
#
# The certificate matters on a loaded sheet. Push the clamped ends of the strip together
# by $\delta$ (with $u_x(L) = -\delta$ and $w = \partial_n w = 0$ on both ends). The flat
# compressed state is stationary for every $\delta$, with $N_{xx} = -Y\delta/L$ at
# $\nu = 0$. It is a minimum only below Euler's load of the clamped–clamped strip,
# $|N_{xx}| < 4\pi^2 B / L^2$, that is for
#
# $$
# \delta < \delta_c = \frac{4 \pi^2 B}{Y L} = \frac{\pi^2 t^2}{3 L}
# \qquad (\nu = 0).
# $$


# %%
def compressed_strip(delta: float, nx: int = 16, ny: int = 4
                     ) -> tuple[FvKProblem, AffineConstraint, np.ndarray]:
    """The strip with clamped ends pushed together by ``delta``, and its flat state."""
    problem = sheet(3, nx, ny)
    space = problem.space
    ends = space.mesh.facets_satisfying(
        lambda p: np.isclose(p[0], 0.0) | np.isclose(p[0], LENGTH))
    u = space.interpolate_u(lambda p: np.array([-delta * p[0] / LENGTH, 0.0 * p[0]]))
    u_dofs = space.membrane_basis.get_dofs(ends).all()
    constraints = Constraints(space.size).fix(u_dofs, u[u_dofs])
    constraints.fix(space.w_dofs(space.bending_basis.get_dofs(ends).all()))
    constraint = constraints.build()
    columns, eta = problem.relax(constraint.g, constraint)  # the flat membrane solution
    y = constraint.restrict(constraint.g)
    y[columns] += eta
    return problem, constraint, constraint.expand(y)


def euler_delta(material: Material = MATERIAL) -> float:
    """``delta_c = 4 pi^2 B / (Y L)``, Euler's clamped-clamped load as an end shortening."""
    return 4.0 * math.pi**2 * material.B / (material.Y * LENGTH)


def inertia(delta: float, **mesh) -> tuple[float, int]:
    """Flat state: ``rho^2 / E`` (``minimize``'s stationarity measure) and negative eigenvalues."""
    problem, constraint, x = compressed_strip(delta, **mesh)
    r = constraint.reduce(problem.residual(x))
    A = constraint.reduce_matrix(problem.tangent(x))
    rho2 = float(np.sum(r**2 / np.abs(A.diagonal())))
    return rho2 / problem.energy(x), factorize(A).negative_pivots


if __name__ == "__main__":
    print(f"delta_c = {euler_delta():.4e} m")
    for ratio in (0.9, 0.97, 1.03, 1.1, 2.0, 2.06):
        stationarity, negative = inertia(ratio * euler_delta())
        print(f"delta = {ratio:4.2f} delta_c: rho^2 / E = {stationarity:.1e}, "
              f"negative eigenvalues {negative}")

# %% [markdown]
# The flat state is stationary at every $\delta$ ($\rho^2 / E$ is round-off, far below
# `minimize`'s tolerance $10^{-10}$), but
# between $0.97\,\delta_c$ and $1.03\,\delta_c$ its tangent acquires a negative
# eigenvalue: the discrete Euler load is within 3 % of the exact one on 16 elements along
# the strip. A second one appears near the second clamped–clamped mode
# ($8.18\pi^2 B/L^2 \approx 2.05\,\delta_c$; between $2.00$ and $2.06\,\delta_c$ here, the
# mesh being slightly soft again). Started on the flat saddle at
# $1.5\,\delta_c$, `minimize` detects the saddle, leaves it along negative curvature, and
# stops at a buckled state with no negative eigenvalue:


# %%
def buckle(ratio: float = 1.5, **mesh) -> tuple[float, SolveResult, float]:
    """``minimize`` from the flat state at ``ratio * delta_c``; flat energy, result, amplitude."""
    problem, constraint, flat = compressed_strip(ratio * euler_delta(), **mesh)
    energy = problem.energy(flat)
    result = minimize(problem, flat, constraint, NewtonOptions(energy_scale=1e-6 * energy))
    amplitude = float(np.abs(problem.space.split(result.x)[1]).max())
    return energy, result, amplitude


def inextensible_amplitude(ratio: float = 1.5) -> float:
    """Peak of ``w = A (1 - cos(2 pi x / L)) / 2`` whose arc length takes up ``delta - delta_c``.

    Past the threshold the axial force stays at the Euler value to first order, so the extra
    shortening is the shortening of the buckled shape, ``int (w')^2 / 2 = pi^2 A^2 / (4 L)``.
    """
    return 2.0 * math.sqrt(LENGTH * (ratio - 1.0) * euler_delta()) / math.pi


if __name__ == "__main__":
    flat_energy, result, amplitude = buckle()
    print(f"converged {result.converged}, iterations {result.iterations}, saddles "
          f"{result.saddles}, negative-curvature steps {result.negative_curvature_steps}, "
          f"negative eigenvalues at the end {result.negative_eigenvalues}")
    print(f"energy: flat {flat_energy:.4e} J, buckled {result.energy:.4e} J")
    print(f"amplitude {amplitude:.3e} m, inextensible estimate {inextensible_amplitude():.3e} m")

# %% [markdown]
# The buckled amplitude agrees with the inextensible estimate to about 1 %
# (the rest is the 3 % mesh error of $\delta_c$ entering $\delta - \delta_c$).
#
# ## Membrane locking: P2 against P3
#
# The rolled cylinder has zero strain only if the discrete $\operatorname{sym}\nabla u$
# can cancel $\tfrac12 \nabla w \otimes \nabla w$. With Morley, $\nabla w$ is linear on
# each triangle, so $\nabla w \otimes \nabla w$ is quadratic: only the P3 membrane (whose
# $\operatorname{sym}\nabla u$ is quadratic) contains the exact solution. With P2 the
# mismatch is a spurious stretching energy $\sim Y (h^2\kappa^2)^2$ per unit area against the
# bending energy $B\kappa^2$, a relative error $\sim (h^2 \kappa / t)^2$: it falls like $h^4$
# and grows like $t^{-2}$ — membrane locking. `validation.cylinder.run` rolls the sheet
# (four curvature steps) for each membrane order, thickness and mesh:


# %%
def locking(meshes=((4, 2), (8, 4), (16, 8)), thicknesses=(1e-3, 1e-4), orders=(2, 3)
            ) -> list[dict]:
    """Relative energy error of the rolled cylinder at ``nu = 0``, per order, t and mesh."""
    rows = []
    for order in orders:
        for t in thicknesses:
            for nx, ny in meshes:
                case = CylinderCase(material=Material(nu=0.0, t=t), nx=nx, ny=ny,
                                    grading=0.0, membrane_order=order)
                out = run(case)
                rows.append({"order": order, "t": t, "nx": nx, "ny": ny,
                             "rel_error": out.rel_error,
                             "iterations": sum(s.iterations for s in out.solves)})
    return rows


def locking_figure(rows: list[dict]):
    """Log-log relative energy error against the element length ``h = L / nx``."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4))
    for order in sorted({r["order"] for r in rows}):
        for t in sorted({r["t"] for r in rows}, reverse=True):
            sel = [r for r in rows if r["order"] == order and r["t"] == t]
            h = [LENGTH / r["nx"] for r in sel]
            error = np.maximum([abs(r["rel_error"]) for r in sel], 1e-16)
            ax.loglog(h, error, "o-" if t == 1e-3 else "s--", label=f"P{order}, t = {t:g}")
    h = np.array([LENGTH / r["nx"] for r in rows if r["order"] == 2 and r["t"] == 1e-3])
    first = next(abs(r["rel_error"]) for r in rows if r["order"] == 2 and r["t"] == 1e-3)
    ax.loglog(h, first * (h / h[0]) ** 4, "k:", label=r"$\propto h^4$")
    ax.set_xlabel("element length h (m)")
    ax.set_ylabel("relative energy error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    rows = locking()
    print("order  t       mesh   rel. error  Newton iterations")
    for row in rows:
        print(f"P{row['order']}     {row['t']:.0e}  {row['nx']:2d}x{row['ny']:<2d}  "
              f"{row['rel_error']:10.3e}  {row['iterations']}")
    figure = locking_figure(rows)

# %% [markdown]
# P3 is exact to round-off on every mesh, in one Newton iteration per step. P2 is off by
# factors of $10^2$ to $10^4$, its error falls by 16 per halving of $h$ and grows by
# 100 when $t$ falls by 10: exactly $(h^2\kappa/t)^2$. The annulus wrinkles are nearly
# isometric too, so the default membrane order is P3 (`docs/validation.md`).
#
# ## $\nu \ne 0$: the anticlastic layers
#
# With $\nu = 0.475$ the cylinder's transverse moment $M_{yy} = B\nu\kappa$ has nothing to
# balance it on the free long edges, which curl anticlastically over a width $1/\beta$,
# $\beta^4 = 3(1 - \nu^2)\kappa^2/t^2$. Linearizing FvK about the cylinder (a beam on an
# elastic foundation) gives the energy change $\Delta U / U = -2\nu^2/(\beta b)$
# (`validation.cylinder.anticlastic_correction`; Timoshenko & Woinowsky-Krieger, *Theory
# of Plates and Shells*, on anticlastic bending):


# %%
def anticlastic(ny: int = 16) -> tuple[float, float]:
    """``U / (B pi) - 1`` at the paper's nu on ``16 x ny`` graded rows, and the estimate."""
    case = CylinderCase(ny=ny)
    return run(case).rel_error, anticlastic_correction(case)


if __name__ == "__main__":
    measured, estimate = anticlastic()
    print(f"U / (B pi) - 1 = {measured:+.4e}, estimate {estimate:+.4e} "
          f"(B pi = {exact_energy(CylinderCase()):.4e} J at nu = 0.475)")

# %% [markdown]
# The measured −1.168 % lies 1.1 % beyond the linear estimate −1.156 %
# (`docs/validation.md` has the mesh series and why they differ). The first load step,
# from the flat sheet, descends through indefinite tangents while the free edges curl:
# `run` gives each solve the descent budget of a snap.
#
# ## Exercises
#
# 1. **P1.** Add `orders=(1, 2, 3)` to `locking`. How does P1 compare with P2, and why
#    does its error not fall like $h^4$?
# 2. **Below the threshold.** Run `buckle(0.9)`. What does `minimize` do, and what are
#    the final amplitude and negative-eigenvalue count?
# 3. **A missing clamp.** In `compressed_strip`, fix only the vertex values of $w$ on the
#    ends (`get_dofs(ends).all("u")`: simply supported ends). Where does the flat state's
#    tangent acquire its first negative eigenvalue now?
#
# <details><summary>Answers</summary>
#
# 1. Several decades worse (`docs/validation.md`: relative error $2.6\cdot 10^7$ on the
#    4×2 mesh at $t = 10^{-3}$) and falling only like $h^2$: $\operatorname{sym}\nabla u$ is
#    piecewise constant in P1, so the mismatch with the quadratic
#    $\tfrac12\nabla w\otimes\nabla w$ is $O(h\kappa^2)$ instead of $O(h^2\kappa^2)$.
# 2. The flat state is a certified minimum there: `minimize` converges at once
#    (`iterations == 1`, `negative_eigenvalues == 0`) and $w$ stays zero.
# 3. Near $\delta_c / 4$: the pinned–pinned Euler load is $\pi^2 B / L^2$, a quarter of the
#    clamped one. Check with `inertia(0.24 * euler_delta())` and
#    `inertia(0.26 * euler_delta())` after the edit.
#
# </details>
#
# ## Read next
#
# - [Buckling of the flat annulus](../04_buckling/): the same negative eigenvalues, on the
#   contracted annulus, one wavenumber at a time.
# - [Theory](../../theory/), §3 (the minimizer) and §4–5 (constraints, load stepping);
#   [Validation](../../validation/) for the cylinder's work-precision study.
