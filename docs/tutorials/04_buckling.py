# %% [markdown]
# # Buckling of the flat annulus
#
# Draw the inner rim of a flat annulus ($1 \le r \le R = 1 + w$) onto a cylinder of
# radius $1 - \Delta$. Kept flat, the sheet carries the plane-stress Lamé state: radial
# tension, hoop compression. The hoop compression makes the geometric stiffness of
# tutorial 2 negative, and at some contraction each deflection mode turns unstable. This
# tutorial computes that threshold $\Delta_c(m)$ for each azimuthal wavenumber $m$ with
# the engine's `annulus.scenes.buckling`, shows why the flat state is left first through
# the rigid tilt ($m = 1$) and then $m = 2$, and validates the eigenproblem on a disc
# against Bessel-function roots (`validation/disc_buckling.py`).
#
# Run it with `python docs/tutorials/04_buckling.py` (under a minute). Importing the file
# runs nothing; `tests/test_tutorials_method.py` calls its functions.
#
# ## The buckling pencil
#
# At zero deflection the coupling and slope blocks of the FvK tangent vanish (they are
# linear and quadratic in $\nabla w$), so the tangent is block diagonal,
#
# $$
# K = \begin{bmatrix} K_\text{membrane} & 0 \\ 0 & K_\text{bending} + K_N \end{bmatrix},
# \qquad K_N = \int (N \nabla\delta w)\cdot\nabla z \; dA
# \quad (\texttt{forms.stress\_tangent}).
# $$
#
# The flat state's stress is linear in the contraction, $N = \Delta\, \hat N$, with
# $\hat N$ the membrane solution at $\Delta = 1$. The deflection block is
# $K_\text{bending} + \Delta \hat K$, $\hat K = \int (\hat N\nabla\delta w)\cdot\nabla z$,
# so the flat state loses stability at the smallest $\Delta > 0$ of the generalized
# eigenproblem
#
# $$
# K_\text{bending}\, \phi = \Delta\, (-\hat K)\, \phi .
# $$
#
# Since $K_\text{bending} \propto B \propto t^3$ and $\hat K \propto Y \propto t$, the
# threshold is $\Delta_c = \frac{t^2}{12}\, \lambda(m, w, \nu)$ for every thickness.

# %%
from __future__ import annotations

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import Basis, ElementTriMorley, MeshTri, asm

from annulus.engine import forms
from annulus.engine.fvk import FvKProblem
from annulus.engine.linalg import factorize
from annulus.engine.material import Material
from annulus.scenes import buckling
from annulus.scenes.inner_lame import InnerLame
from annulus.scenes.scene import Scene
from validation import disc_buckling

#: The paper's material at the default scene's thickness.
MATERIAL = Material(t=2.67e-3)
WIDTH = 1.0

# %% [markdown]
# ## The prestress
#
# `buckling.lame_closed_form` is the axisymmetric plane-stress solution
# $u_r = a r + b/r$ with $u_r(1) = -1$ and a free outer rim:
#
# $$
# b = -\frac{1}{1 + \frac{1 - \nu}{(1 + \nu) R^2}}, \quad
# a = \frac{(1 - \nu)\, b}{(1 + \nu) R^2}, \qquad
# \hat N_{rr} = (1 - \nu) Y' b \left(\frac{1}{R^2} - \frac{1}{r^2}\right) \ge 0, \quad
# \hat N_{\theta\theta} = Y' \left[(1 + \nu) a + \frac{(1 - \nu) b}{r^2}\right] < 0 ,
# $$
#
# $Y' = Y / (1 - \nu^2)$. The engine does not use the closed form: it computes
# $\hat N$ by the finite-element membrane problem (P3, the rim drawn in by 1) on a
# **Bloch strip** (next section), and the two agree:


# %%
def prestress(n_r: int = 8, n_theta: int = 64) -> dict[str, np.ndarray]:
    """FE and closed-form ``N_rr``, ``N_tt`` (per ``Y'``) at the strip's quadrature points."""
    s = buckling.strip(WIDTH, MATERIAL, n_r, n_theta)
    N = FvKProblem(s.space, MATERIAL).fields(s.membrane).N
    x = np.asarray(s.space.bending_basis.global_coordinates())
    r = np.hypot(x[0], x[1])
    e_r, e_t = x / r, np.stack([-x[1], x[0]]) / r
    modulus = MATERIAL.Y / (1 - MATERIAL.nu**2)
    exact = buckling.lame_closed_form(r, WIDTH, MATERIAL.nu, modulus)
    return {
        "r": r.ravel(),
        "N_rr": np.einsum("i...,ij...,j...->...", e_r, N, e_r).ravel() / modulus,
        "N_tt": np.einsum("i...,ij...,j...->...", e_t, N, e_t).ravel() / modulus,
        "exact_rr": exact["N_rr"].ravel() / modulus,
        "exact_tt": exact["N_tt"].ravel() / modulus,
    }


def prestress_figure(p: dict[str, np.ndarray]):
    """FE stresses (dots) against the closed form (lines)."""
    import matplotlib.pyplot as plt

    order = np.argsort(p["r"])
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(p["r"], p["N_rr"], ".", ms=2, label=r"FE $\hat N_{rr}$")
    ax.plot(p["r"], p["N_tt"], ".", ms=2, label=r"FE $\hat N_{\theta\theta}$")
    ax.plot(p["r"][order], p["exact_rr"][order], "k-", lw=0.8, label="closed form")
    ax.plot(p["r"][order], p["exact_tt"][order], "k-", lw=0.8)
    ax.axhline(0.0, color="grey", lw=0.5)
    ax.set_xlabel("r")
    ax.set_ylabel(r"stress at $\Delta = 1$, units of $Y'$")
    ax.legend()
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    stresses = prestress()
    scale = np.abs(stresses["exact_tt"]).max()
    print(f"max |N_tt - closed form| / max |N_tt| = "
          f"{np.abs(stresses['N_tt'] - stresses['exact_tt']).max() / scale:.1e}")
    figure = prestress_figure(stresses)

# %% [markdown]
# Radial tension and hoop compression, both largest at the inner rim, with a uniform
# trace $\hat N_{rr} + \hat N_{\theta\theta} = 2(1 + \nu) Y' a < 0$. On 8 rows the
# largest difference, 1 % of $\max|\hat N_{\theta\theta}|$, sits at the outer rim, a
# polygon whose corners the circle's stress does not see; it halves with $h$. Inside
# ($1.2 < r < 1.8$) the difference is $5 \cdot 10^{-4}$ and falls faster
# (`tests/test_buckling.py` measures the rates).
#
# ## One wavenumber at a time: the Bloch strip
#
# The pencil commutes with rotations about the axis, so its modes separate by $m$. The
# annulus mesh (`annulus.engine.mesh.annulus`) repeats every two element columns (one
# period of its checkerboard, angle $\Theta = 4\pi / n_\theta$). On such a *strip*, the
# Bloch condition
#
# $$
# \phi(\theta + \Theta) = e^{i m \Theta}\, \phi(\theta)
# $$
#
# picks out exactly the wavenumber-$m$ part of the full mesh's spectrum. It is written in
# real arithmetic on two copies, $\phi = \phi_c + i \phi_s$, as the ties
# `buckling.bloch_constraint` builds with `Constraints.tie`: $[\phi_c, \phi_s] = T y$.
# The reduced pencil is
#
# $$
# T^T \begin{bmatrix} K_\text{bending} & \\ & K_\text{bending} \end{bmatrix} T\; y
# = \Delta\; T^T \begin{bmatrix} -\hat K & \\ & -\hat K \end{bmatrix} T\; y ,
# $$
#
# a few hundred unknowns. Every eigenvalue is double ($\phi$ and $i\phi$). For a small
# strip, dense `scipy.linalg.eigh` solves it directly; `buckling.buckling_mode` uses
# ARPACK in shift-invert mode with $K_\text{bending}$ factorized (`engine.linalg.factorize`),
# which scales to fine strips:


# %%
def pencil_by_hand(m: int, n_r: int = 4, n_theta: int = 32) -> tuple[np.ndarray, float]:
    """Lowest critical contractions of the dense reduced pencil, and ``buckling_mode``'s."""
    s = buckling.strip(WIDTH, MATERIAL, n_r, n_theta)
    T = buckling.bloch_constraint(s, m)
    A = (T.T @ sp.block_diag([s.K_bending, s.K_bending]) @ T).toarray()
    B = (T.T @ sp.block_diag([-s.K_stress, -s.K_stress]) @ T).toarray()
    mu = sl.eigh(B, A, eigvals_only=True)  # mu = 1 / Delta; A is positive definite for m >= 2
    deltas = np.sort(1.0 / mu[mu > 0.0])
    return deltas[:4], buckling.buckling_mode(s, m).delta_c


if __name__ == "__main__":
    dense, arpack = pencil_by_hand(2)
    print(f"dense: {dense}  (pairs)\nbuckling_mode: {arpack:.10e}")

# %% [markdown]
# ## $\Delta_c(m)$
#
# `buckling.curve` computes each $m$ on a mesh sized by its wavelength
# (`elements_per_wavelength` columns per wavelength, rows about square at the inner rim),
# so that every $m$ has the same relative discretization error (about 0.3 % at 24,
# `docs/wavenumber.md`). We plot $\lambda = 12\Delta_c / t^2$. For large $m$ the modes
# become wrinkles of the outer rim, whose hoop compression $\hat N_{\theta\theta}(R)$ meets
# Euler's threshold $B (m/R)^2$ at its own wavelength:
#
# $$
# \lambda \to \frac{(m/R)^2}{|\hat N_{\theta\theta}(R)| / Y'} .
# $$


# %%
def critical_curve(modes=range(2, 31), elements_per_wavelength: int = 24,
                   material: Material = MATERIAL) -> dict[str, np.ndarray]:
    """``lambda(m) = 12 Delta_c / t^2`` and the outer-rim Euler asymptote."""
    out = buckling.curve(WIDTH, material, modes, n_r=2,
                         elements_per_wavelength=elements_per_wavelength)
    m = np.array([mode.m for mode in out])
    R = 1.0 + WIDTH
    modulus = material.Y / (1 - material.nu**2)
    hoop = abs(buckling.lame_closed_form(R, WIDTH, material.nu, modulus)["N_tt"]) / modulus
    return {"m": m, "delta_c": np.array([mode.delta_c for mode in out]),
            "lambda": np.array([12 * mode.delta_c / material.t**2 for mode in out]),
            "asymptote": (m / R) ** 2 / hoop, "modes": out}


def curve_figure(curve: dict[str, np.ndarray]):
    """``lambda(m)`` on log-log axes with the asymptote; the first and eleventh mode from above."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(11, 3.8))
    ax = fig.add_subplot(1, 3, 1)
    ax.loglog(curve["m"], curve["lambda"], "o", ms=3, label=r"$\lambda(m)$, FE")
    ax.loglog(curve["m"], curve["asymptote"], "k:", label="outer-rim Euler")
    ax.set_xticks([2, 5, 10, 20, 30], ["2", "5", "10", "20", "30"])
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel("m")
    ax.set_ylabel(r"$\lambda = 12\,\Delta_c / t^2$")
    ax.legend()
    shown = (curve["modes"][0], curve["modes"][min(10, len(curve["modes"]) - 1)])
    for k, mode in enumerate(shown):
        points, triangles, w = buckling.display_mesh(mode)
        view = fig.add_subplot(1, 3, 2 + k)
        view.tripcolor(points[0], points[1], triangles.T, w, cmap="coolwarm",
                       shading="gouraud")
        view.set_aspect("equal")
        view.set_axis_off()
        view.set_title(f"mode m = {mode.m}")
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    curve = critical_curve()
    for m, lam, asym in zip(curve["m"], curve["lambda"], curve["asymptote"], strict=True):
        if m in (2, 3, 5, 12, 20, 30):
            print(f"m = {m:2d}: lambda = {lam:8.3f}, Delta_c = {lam * MATERIAL.t**2 / 12:.3e},"
                  f" lambda / asymptote = {lam / asym:.3f}")
    print("increasing in m:", bool(np.all(np.diff(curve["lambda"]) > 0)))
    figure = curve_figure(curve)

# %% [markdown]
# $\Delta_c(m)$ grows monotonically with $m$: among the wavenumbers $m \ge 2$ the critical
# one is $m = 2$ ($\lambda(2) = 2.24$, i.e. $\Delta_c(2) = 1.3 \cdot 10^{-6}$ at
# $t = 2.67$ mm). The flat state has no tension across the wrinkles to set a wavelength,
# so nothing in this linear analysis selects the paper's $7 \lesssim m \lesssim 35$; the
# thresholds are also tiny against the paper's $\Delta_\text{max} = 0.267$, so many modes
# are unstable long before the end, and the path decides which one wins
# (`docs/wavenumber.md`). The modes peak at the free outer rim; at $m = 30$, $\lambda$ is
# within about 1 % of the outer-rim asymptote.
#
# ## $m = 1$: the tilt
#
# $m = 1$ is not in the curve. The rim conditions leave $w$ free on the inner rim, so the
# rigid tilt $w = \epsilon x$ is admissible; it has no curvature, so it costs no bending,
# while its geometric term is negative for every width:
#
# $$
# \epsilon^2 \Delta \int \hat N_{xx}\, dA
# = \frac{\epsilon^2 \Delta}{2} \int (\hat N_{rr} + \hat N_{\theta\theta})\, dA
# = \epsilon^2 \Delta\, (1 + \nu) Y' a\, \pi (R^2 - 1) < 0
# $$
#
# (`buckling.tilt_curvature`). So $\Delta_c(1) = 0$: the flat annulus is never a local
# minimum once $\Delta > 0$. `buckling.tilt` measures both terms on a strip with
# $\phi = x + i y$, which the Morley space holds exactly:


# %%
def tilt(n_theta: int = 192) -> buckling.Tilt:
    """Bending and geometric terms of the tilt on the ``4 x n_theta`` strip."""
    return buckling.tilt(buckling.strip(WIDTH, MATERIAL, 4, n_theta), MATERIAL)


if __name__ == "__main__":
    tilted = tilt()
    print(f"bending {tilted.bending:.1e} J (B = {MATERIAL.B:.1e} J), geometric "
          f"{tilted.geometric:.2f} J, closed form {tilted.closed_form:.2f} J per unit Delta")

# %% [markdown]
# ## Why the quasi-static path leaves through the tilt and $m = 2$
#
# The strip's thresholds are those of the full annulus. Count the negative eigenvalues
# of the full-annulus FvK tangent (all modes at once, no symmetry assumed) at the flat
# state of `InnerLame`, on a $4 \times 32$ mesh, just below and above the strip's
# $\Delta_c(2)$ and $\Delta_c(3)$ — the same inertia certificate as in tutorial 3:


# %%
def flat_inertia(deltas: list[float], n_r: int = 4, n_theta: int = 32) -> list[int]:
    """Negative eigenvalues of the reduced tangent at the flat full-annulus state."""
    setup = InnerLame(Scene(imperfection="none", n_r=n_r, n_theta=n_theta,
                            t=MATERIAL.t, w=WIDTH))
    counts = []
    for delta in deltas:
        constraint = setup.constraint(delta)
        columns, eta = setup.problem.relax(constraint.g, constraint)
        y = constraint.restrict(constraint.g)
        y[columns] += eta
        K = setup.problem.tangent(constraint.expand(y))
        counts.append(factorize(constraint.reduce_matrix(K)).negative_pivots)
    return counts


def thresholds(modes=(2, 3), n_r: int = 4, n_theta: int = 32) -> list[float]:
    """``Delta_c(m)`` on the Bloch strip of the same ``n_r x n_theta`` mesh."""
    s = buckling.strip(WIDTH, MATERIAL, n_r, n_theta)
    return [buckling.buckling_mode(s, m).delta_c for m in modes]


if __name__ == "__main__":
    d2, d3 = thresholds()
    deltas = [0.5 * d2, 0.999 * d2, 1.001 * d2, 0.999 * d3, 1.001 * d3]
    labels = ["0.5 D2", "0.999 D2", "1.001 D2", "0.999 D3", "1.001 D3"]
    for label, count in zip(labels, flat_inertia(deltas), strict=True):
        print(f"Delta = {label:9s}: {count} negative eigenvalues")

# %% [markdown]
# Two negative eigenvalues for every $0 < \Delta < \Delta_c(2)$ — the $x$ and $y$ tilts —
# then two more (the $\cos 2\theta$ and $\sin 2\theta$ modes) at the strip's
# $\Delta_c(2)$ to 0.1 %, and two more at $\Delta_c(3)$. A perfect sheet contracted
# quasi-statically therefore leaves the flat state first along the tilt (a pitchfork at
# $\Delta = 0$), and the first wrinkling mode to go unstable is $m = 2$. Past a few
# thresholds many modes are unstable at once, and which one the sheet takes is decided by
# the path — the imperfection's content or the dynamics — not by the flat state
# ([the m = 1 tilt](../../wavenumber/#the-m-1-tilt-a-zero-threshold-direction);
# quasi-static runs with generic imperfections end in the lowest modes, $m = 1, 2, 3$,
# [Robustness](../../robustness/)).
#
# ## Validation: the disc under uniform compression
#
# The same two forms, on a disc of radius $a = 1$ with the uniform prestress
# $N = -N_0 I$: the pencil is $K_\text{bending}\,\phi = N_0\, L\, \phi$ with
# $L = \int \nabla\phi\cdot\nabla z$ (the stress form with $N = -I$, negated). The lowest
# mode is axisymmetric, $w = A J_0(kr) + C$ with $k^2 = N_0 / B$, and the rim gives
# $N_\text{cr} a^2 / B = (ka)^2$:
#
# - clamped ($w = w' = 0$): $J_1(ka) = 0$, so $(ka)^2 = j_{1,1}^2 = 14.682$;
# - simply supported ($w = 0$, $M_{rr} = 0$): $x J_0(x) = (1 - \nu) J_1(x)$ at $x = ka$,
#   $(ka)^2 = 4.198$ for $\nu = 0.3$ (Timoshenko & Gere, *Theory of Elastic Stability*,
#   §9.2: 4.20).
#
# Here is the whole computation (the code of `validation.disc_buckling.run`):


# %%
def disc_coefficient(bc: str, refinements: int, nu: float = 0.3) -> float:
    """Morley ``N_cr a^2 / B`` of the unit disc (``refinements`` of skfem's circle mesh)."""
    material = Material(nu=nu)
    basis = Basis(MeshTri.init_circle(refinements), ElementTriMorley(), intorder=4)
    K = asm(forms.bending_tangent(material), basis)
    identity = np.broadcast_to(np.eye(2)[:, :, None, None], (2, 2, *basis.dx.shape))
    L = asm(forms.stress_tangent, basis, N=identity)
    boundary = basis.get_dofs()
    free = basis.complement_dofs(boundary.all() if bc == "clamped" else boundary.all("u"))
    values = spla.eigsh(K[free][:, free], k=1, M=L[free][:, free], sigma=0.0, which="LM",
                        v0=np.ones(free.size))[0]
    return float(values[0] / material.B)


def disc_study(refinements=(2, 3, 4, 5)) -> dict[str, dict[str, np.ndarray]]:
    """Relative errors against the Bessel roots and the observed orders (h halves each time)."""
    out = {}
    for bc in disc_buckling.BOUNDARY_CONDITIONS:
        exact = disc_buckling.exact_coefficient(bc, 0.3)
        error = np.array([disc_coefficient(bc, k) / exact - 1.0 for k in refinements])
        out[bc] = {"exact": exact, "error": error,
                   "rate": np.log2(np.abs(error[:-1] / error[1:]))}
    return out


if __name__ == "__main__":
    for bc, row in disc_study().items():
        errors = "  ".join(f"{e:+.2e}" for e in row["error"])
        print(f"{bc:8s} exact {row['exact']:.4f}  errors {errors}  "
              f"orders {np.round(row['rate'], 2)}")

# %% [markdown]
# Both rims converge at order 2 in $h$ to the Bessel value: on 4096 elements
# (`refinements = 5`) the clamped disc is $1.7 \cdot 10^{-4}$ below it, the simply
# supported one $2.6 \cdot 10^{-4}$ above.
# The simply supported disc is meshed by polygons, and Morley converges to the curved
# plate's value — a polygon limit would be the $\nu$-independent $j_{0,1}^2 = 5.783$,
# which the measured $4.199$ rules out.
#
# ## Exercises
#
# 1. **Thickness.** Compute `critical_curve(range(5, 6), material=Material(t=MATERIAL.t / 2))`.
#    By what factor does $\Delta_c(5)$ change, and to how many digits?
# 2. **Predict a count.** How many negative eigenvalues has the flat full-annulus
#    tangent at $\Delta = 1.001\,\Delta_c(4)$ on the $4 \times 32$ mesh? Check with
#    `flat_inertia([1.001 * thresholds((4,))[0]])`.
# 3. **Sectors.** A run on a one-wavelength sector of angle $2\pi/M$ identifies the cuts
#    by a rotation. Which wavenumbers does it admit, and can it see the tilt?
#
# <details><summary>Answers</summary>
#
# 1. By 1/4, to the eigensolver's accuracy (the ratio is $0.25$ to $10^{-14}$ here):
#    $\Delta_c = (t^2/12)\,\lambda$ with $\lambda$ independent of $t$, as the pencil's
#    scaling says.
# 2. Eight: the tilt pair and the pairs of $m = 2, 3, 4$ (the first radial overtone of
#    $m = 2$, $6.8 \cdot 10^{-5}$, is far above $\Delta_c(4) = 8.5 \cdot 10^{-6}$).
# 3. The multiples of $M$ (and $m = 0$). For $M \ge 2$ the tilt ($m = 1$) is not among
#    them, so a sector run cannot see it; the periodic sector also admits $m = 0$ and
#    $2M, 3M, \ldots$, which is why the buckling analysis uses Bloch strips instead.
#
# </details>
#
# ## Read next
#
# - [Wavenumber selection](../../wavenumber/): the whole $\Delta_c(m)$ study, the tilt, the
#   eigenmode imperfections and what the dynamic protocol selects.
# - [Theory](../../theory/#1-the-fopplvon-karman-energy) for the tangent's terms;
#   [The inner-Lamé contraction](../../inner_lame/) for the runs past the threshold.
# - Back to the start: [A Kirchhoff plate with Morley elements](../01_kirchhoff_plate/).
