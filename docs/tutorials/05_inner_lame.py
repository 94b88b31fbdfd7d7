# %% [markdown]
# # The inner-Lamé annulus
#
# This tutorial makes the paper's basic run from Python, step by step: a thin annulus of
# inner radius 1 and width $w$ whose inner rim is drawn onto a cylinder of radius
# $1 - \Delta$.  It builds the scene, follows the branch of minima in $\Delta$, uses the
# cyclic symmetry of the wrinkles to simulate one wavelength only, and sets the measured
# slopes, wavenumber and energy beside the cone-triangle model of `model/`.
#
# Run it as a script (`python docs/tutorials/05_inner_lame.py`, a few seconds) or read it
# rendered in the documentation.  Importing the file runs nothing: the work is in functions,
# which `tests/test_tutorials.py` calls with assertions on what the text claims.
#
# ## The scene
#
# A `Scene` (`annulus/scenes/scene.py`) holds every input, in SI units with lengths in
# inner radii.  Here: $w = 0.5$, $t = 2.67\times10^{-3}$ (the paper's thickest sheet),
# the paper's rubber $E = 0.907$ MPa, $\nu = 0.475$, and a stress-free imperfection
#
# $$ w_0(r, \theta) = A\,t\,\cos(M\theta)\,\tfrac12\left(1 + \frac{r-1}{w}\right),
# \qquad M = 8,\ A = 5, $$
#
# which promotes an $m = 8$ pattern, as the paper's periodic initial perturbation does.
# The sheet's state is the in-plane displacement $u$ and the deflection $w$; its
# Föppl–von Kármán energy is
#
# $$ E[u, w] = \frac12\int N:\varepsilon\,dA + \frac12\int M:\kappa\,dA,\qquad
# \varepsilon = \operatorname{sym}\nabla u + \tfrac12(\nabla w\otimes\nabla w
# - \nabla w_0\otimes\nabla w_0),\quad \kappa = \nabla\nabla(w - w_0), $$
#
# with $N = \frac{Et}{1-\nu^2}[(1-\nu)\varepsilon + \nu\,\mathrm{tr}\,\varepsilon\, I]$
# and $M = B[(1-\nu)\kappa + \nu\,\mathrm{tr}\,\kappa\, I]$,
# $B = Et^3/12(1-\nu^2)$ (docs/theory.md).  `InnerLame` discretizes it (P3 membrane,
# Morley bending) and imposes, at every contraction $\Delta$, the paper's rim condition
#
# $$ u(1, \theta) = -\Delta\,(\cos\theta, \sin\theta),\qquad w \text{ free},
# \qquad \operatorname{mean}_{\rm rim} w = 0, $$
#
# the last removing the rigid vertical translation without pinning a point.

# %%
from __future__ import annotations

import numpy as np

import model
from annulus.observe.measurements import deformed_points, measure
from annulus.scenes import InnerLame, Scene

W, T, MODE = 0.5, 2.67e-3, 8


def make_scene(delta_max: float = 0.1, sector: int | None = 1, amplitude: float = 5.0) -> Scene:
    """The tutorial's scene: w = 0.5, t = 2.67e-3, a mode-8 imperfection of ``amplitude`` t.

    ``sector`` wavelengths are simulated with cyclic ties (None: the full annulus), at
    12 elements per wavelength.
    """
    return Scene(w=W, t=T, imperfection=f"mode {MODE}", amplitude=amplitude,
                 elements_per_wavelength=12, sector=sector, delta_max=delta_max)


# %% [markdown]
# ## Sectors: one wavelength with cyclic ties
#
# With a `mode M` imperfection the state keeps the symmetry $\theta\to\theta + 2\pi/M$ as
# long as the branch does, so `sector=1` meshes only $0\le\theta\le 2\pi/M$ and ties each
# degree of freedom on the cut $\theta = \Theta$ to its image on $\theta = 0$:
# deflections equal, in-plane displacements rotated, $u(\Theta) = R(\Theta)\,u(0)$
# (`annulus/scenes/symmetry.py`).  `n_theta` still counts the columns of the full circle;
# the mesh holds `n_theta / copies` of them, and every reported energy is multiplied by
# `copies` = $M/K$, so the numbers are those of the full annulus.

# %%
def describe(setup: InnerLame) -> str:
    """Mesh size, unknowns and how many copies of the sector make the annulus."""
    s = setup.scene
    return (f"n_r x n_theta = {s.n_r} x {s.n_theta} (full circle), sector of "
            f"{s.n_theta // setup.copies} columns, copies = {setup.copies}, "
            f"{setup.space.size} unknowns, {setup.mesh.t.shape[1]} triangles")


if __name__ == "__main__":
    print(describe(InnerLame(make_scene())))

# %% [markdown]
# ## Path following
#
# `InnerLame.follow` runs `annulus.solve.continuation.follow` from the stress-free state
# $u = 0,\ w = w_0$ at $\Delta = 0$ to `delta_max`.  The first increment is tiny
# (`first_step` = $10^{-4}$: a thin sheet buckles almost at once); an increment doubles
# after an easy step and is cut by 4 after a failed one.  Every accepted step is a Newton
# minimum whose reduced tangent factorizes with no negative pivot, so by Sylvester's law of
# inertia it is a certified local minimum (`step.stable`).  `measure` turns each state into
# the paper's observables (docs/observables.md):
#
# - $m$: sign changes of $w$ around the outer rim, halved;
# - $\alpha_{\rm in}$, $\alpha_{\rm out}$: the slope from a zero crossing to the next crest
#   of the inner and outer rim profiles, averaged over the wrinkles;
# - the energies: `bending`, `stretching`, and their parts over the outer region
#   $r - 1 \ge w/4$ (the paper's Fig. 5 region);
# - `model`: `model.predictions` for the measured $m$.

# %%
def wrinkle(delta_max: float = 0.1, sector: int | None = 1, amplitude: float = 5.0
            ) -> tuple[InnerLame, list[dict], np.ndarray]:
    """Follow the scene of :func:`make_scene` to ``delta_max``; measure every accepted step.

    Returns the discretized scene, one measurement record per step, and the final state.
    """
    setup = InnerLame(make_scene(delta_max, sector, amplitude))
    steps = setup.follow()
    if not all(step.stable for step in steps):
        raise RuntimeError("an accepted step is not a certified minimum")
    records = [measure(setup, step.x, step.load) for step in steps]
    return setup, records, steps[-1].x


def table(records: list[dict]) -> str:
    """Slopes and energy against the model, one line per step."""
    lines = ["  Delta   m  alpha_in (FvK model)  alpha_out (model)   outer energy J"]
    for r in records:
        fvk = model.alpha_in_fvk(r["delta"])
        cone = model.alpha_out(r["delta"], W)
        outer = r["energy"]["bending_outer"] + r["energy"]["stretching_outer"]
        lines.append(f"{r['delta']:7.4f} {r['m']:3d}  {r['alpha_in']:.4f} ({fvk:.4f})"
                     f"       {r['alpha_out']:.4f} ({cone:.4f})      {outer:.3e}")
    return "\n".join(lines)


if __name__ == "__main__":
    setup, records, x = wrinkle()
    print(table(records))

# %% [markdown]
# ## Beside the cone model
#
# The paper's construction tilts $2m$ flat triangles standing on the inner rim and joins
# them by cone sectors.  An inextensible inner rim of length $2\pi$ on the circle of
# circumference $2\pi(1-\Delta)$ must tilt by
#
# $$ \cos\alpha_{\rm in} = 1 - \Delta \quad\text{(Eq. alphaIn, `model.alpha_in`)}. $$
#
# FvK keeps the slope squares but drops the squares of the in-plane gradients; its
# inextensible rim has $\varepsilon_{\theta\theta} = -\Delta + \tfrac12 w_{,\theta}^2 = 0$,
# $|w_{,\theta}| = \sqrt{2\Delta}$ against the projected arclength $(1-\Delta)\,d\theta$:
#
# $$ \tan\alpha_{\rm in}^{\rm FvK} = \frac{\sqrt{2\Delta}}{1-\Delta}
# \quad\text{(`model.alpha_in_fvk`)}, $$
#
# equal to Eq. alphaIn to leading order, $\alpha\approx\sqrt{2\Delta}$, and above it at
# $O(\Delta^{3/2})$.  That is the curve an FvK sheet follows.  The outer rim, a circular
# arc between two zero crossings, gives
#
# $$ \frac{\sin 2\alpha_{\rm out}}{2\alpha_{\rm out}} = 1 - \frac{\Delta}{1+w}
# \quad\text{(Eq. alphaOut, `model.alpha_out`)}. $$
#
# What the table shows, for this sheet:
#
# - $m = 8$ at every step: the path keeps the imposed mode;
# - $\alpha_{\rm in}$ lies within 0.5° of the FvK isometry from $\Delta = 10^{-3}$ on (it
#   reads 0.4678 against 0.4612 rad at $\Delta = 0.1$).  Relative to the slope, the excess
#   is large at the first steps (0.036 against 0.014 rad at $\Delta = 10^{-4}$), where the
#   $5t$ imperfection, not the contraction, sets the slope, and it shrinks at every step;
# - $\alpha_{\rm out}$ lies within 1° of Eq. alphaOut from $\Delta = 0.01$ on;
# - the total energy rises at every step.
#
# The energy is another matter.  `model.predictions` (below) gives the cone bending energy
# $U_{\rm bend}$ (Eq. SI_UbendCone summed over the $2m$ cones) for the measured $m$; the
# cone model is isometric, but this thick, narrow sheet (splay
# $\eta = \pi(1+w)/(mw) = 1.18$) stores more than a fifth of its outer-region energy in
# stretching, so the two are not expected to agree here.  The paper's thin representative
# sample (w = 1, t = 6.67e-4, m = 25; docs/inner_lame.md) has 0.14 % stretching, and its
# energy is compared with the model in the next tutorial.

# %%
def energy_summary(record: dict) -> dict:
    """Outer-region energy, its stretching share and the model's cone energy at one step."""
    e = record["energy"]
    outer = e["bending_outer"] + e["stretching_outer"]
    predicted = model.predictions(record["delta"], W, record["m"], t=T)
    return {"delta": record["delta"], "m": record["m"], "U_outer": outer,
            "stretching_share": e["stretching_outer"] / outer,
            "U_bend_model": predicted["U_bend"], "eta": predicted["eta"],
            "alpha_in_exact_isometry": predicted["alpha_in"],
            "alpha_in_fvk_isometry": predicted["alpha_in_fvk"]}


if __name__ == "__main__":
    for key, value in energy_summary(records[-1]).items():
        print(f"{key:24s} {value:.4g}")

# %% [markdown]
# ## The shape
#
# `deformed_points` gives the deformed vertices $(X + u, w)$; the left panel is the
# simulated wavelength seen from above, the right one the slopes against $\Delta$ with the
# model curves.

# %%
def plot(setup: InnerLame, records: list[dict], x: np.ndarray):
    """Height map of the final state, and the slopes against Delta; returns the figure."""
    import matplotlib.pyplot as plt

    points = deformed_points(setup, x)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    image = left.tripcolor(points[0], points[1], setup.mesh.t.T, points[2], shading="gouraud",
                           cmap="coolwarm")
    left.set_aspect("equal")
    left.set_title("one wavelength, top view")
    fig.colorbar(image, ax=left, label="w (m)")
    delta = np.array([r["delta"] for r in records])
    right.plot(delta, np.degrees([r["alpha_in"] for r in records]), "o", label=r"$\alpha_{in}$")
    right.plot(delta, np.degrees(model.alpha_in_fvk(delta)), "-", label="FvK isometry")
    right.plot(delta, np.degrees(model.alpha_in(delta)), ":", label=r"$\cos\alpha = 1-\Delta$")
    right.plot(delta, np.degrees([r["alpha_out"] for r in records]), "s",
               label=r"$\alpha_{out}$")
    right.plot(delta, np.degrees(model.alpha_out(delta, W)), "--", label="Eq. alphaOut")
    right.set_xlabel(r"$\Delta$")
    right.set_ylabel("degrees")
    right.legend()
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    figure = plot(setup, records, x)
    figure.savefig("05_inner_lame.png", dpi=110)

# %% [markdown]
# ## Exercises
#
# 1. **The sector is the annulus.**  Follow two wavelengths (`sector=2`) and one to a small
#    contraction and compare the energies, which are reported for the full annulus in both.
#    They agree to round-off (the project's test of the ties, `tests/test_scene.py`,
#    asks for $10^{-6}$):
#
#    ```python
#    one = wrinkle(0.01, sector=1)[1][-1]["energy"]
#    two = wrinkle(0.01, sector=2)[1][-1]["energy"]
#    print(one["bending"] / two["bending"] - 1, one["stretching"] / two["stretching"] - 1)
#    ```
#
# 2. **Exact against FvK isometry.**  At which $\Delta$ do Eq. alphaIn and the FvK
#    isometry differ by 1°?  *Answer*: expanding both, $\alpha^{\rm FvK} - \alpha =
#    \tfrac{\sqrt2}{4}\Delta^{3/2} + O(\Delta^{5/2})$, which reaches 1° at
#    $\Delta \approx 0.13$; solving numerically,
#    `d = np.linspace(0.01, 0.3, 2901); d[np.argmax(np.degrees(model.alpha_in_fvk(d) -
#    model.alpha_in(d)) >= 1)]` gives $\Delta = 0.149$.  At the paper's $\Delta = 0.267$
#    the two are 44.9° and 42.9°.
# 3. **The imperfection sets the start.**  Rerun with `wrinkle(amplitude=0.5)`.
#    *Answer*: the first slope, 0.011 rad at $\Delta = 10^{-4}$, now lies *below* the
#    isometry's 0.014 (the sheet has only just buckled and is still compressed), and from
#    $\Delta = 0.025$ on the two amplitudes give the same $\alpha_{\rm in}$ within 0.2°:
#    the contraction, not the imperfection, sets the slope there.
#
# ## Read next
#
# - [The inner-Lamé contraction: `annulus run`](../../inner_lame/): the same run from the
#   command line, its step control, snaps and folds.
# - [Observables](../../observables/): how $m$, the slopes and the energies are measured.
# - [The cone-triangle model](../../model/): the derivations behind `model.predictions`.
# - [From a run to the paper](../06_paper_figures/): Figs. 4c and 5, and FvK against exact
#   kinematics.
