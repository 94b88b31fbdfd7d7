# %% [markdown]
# # Letting m emerge
#
# In the quasi-static runs of the previous tutorials the wavenumber $m$ is the one the
# imperfection imposes: a path of minima keeps the mode it starts on.  The paper's $m$
# "appeared spontaneously": its Abaqus runs were dynamics with inertia and damping, the rim
# drawn in by a smooth ramp.  This tutorial runs that protocol on a small full annulus
# from a random imperfection of $0.01\,t$ and watches the wavenumber appear and coarsen as
# $\Delta$ grows (docs/dynamics.md, docs/wavenumber.md).
#
# ## The equations
#
# The rim follows the smooth step (Abaqus' "smooth step" amplitude)
#
# $$ \Delta(t) = \Delta_{\max}\, s(t/T),\qquad s(x) = 10x^3 - 15x^4 + 6x^5, $$
#
# whose first and second derivatives vanish at both ends, so the sheet starts from rest
# with zero acceleration.  The semi-discrete equation of motion with mass-proportional
# damping $c$ is
#
# $$ M a + c\,M v + \nabla E(x) = f_{\rm rim}, $$
#
# $M$ the consistent mass of the deflection, $\rho t\int w\,z\,dA$ (the scene default
# `inplane_inertia = false`: the membrane follows quasi-statically, since its waves are
# far faster than the bending ones, docs/dynamics.md).  Backward
# Euler writes the new acceleration and velocity as affine functions of the new position,
# and the step is the minimizer of the *incremental potential*
#
# $$ \Pi(x) = E(x) + \frac{1}{2h^2}\,\lVert x - x_n - h v_n\rVert_M^2
# + \frac{c}{2h}\,\lVert x - x_n\rVert_M^2 , $$
#
# whose Hessian $K + (1/h^2 + c/h)M$ is positive definite once the mass term outweighs the
# flat state's negative curvature: each time step is a minimization, solved by the same
# Newton machinery as the static path (`annulus.solve.dynamics.IncrementalPotential`,
# `integrate`).  A step whose Hessian is indefinite is halved; after an easy one it doubles.
#
# ## The scene
#
# A narrow sheet ($w = 0.5$) on a small full-annulus mesh, $3\times96$.  It is thick,
# $t = 0.03$, eleven times the paper's thickest sheet: the wavenumber falls with the
# thickness, and at this $t$ it stays near 10, so that 96 columns give about ten elements
# per wavelength and the run takes seconds.  The start is a `random` imperfection of
# $0.01\,t$ over the modes 2–16 with equal weights (`random_weights = "equal"`), so that no
# mode of the start is favoured (docs/wavenumber.md, "The start's largest mode leaks into
# the final m").  The ramp is $T = 1$ s to $\Delta_{\max} = 0.1$ with $c = 5$ 1/s (the
# paper: 20–80 s).  The scene keys are those of `annulus run --protocol dynamic`
# (docs/dynamics.md), which runs the same integration with output files and checkpoints;
# here the loop is spelled out: the mass matrix, the incremental potential, the step
# options, the state at rest, and `integrate` with the ramp as the load history.

# %%
from __future__ import annotations

import numpy as np

from annulus.engine.inertia import mass_matrix
from annulus.observe import observables as obs
from annulus.observe.measurements import nodal_fields, reference_heights
from annulus.scenes import discretize, load_scene
from annulus.solve.dynamics import (
    SCHEMES,
    IncrementalPotential,
    TimeStepOptions,
    initial_state,
    integrate,
    smooth_step,
)
from annulus.solve.minimizer import NewtonOptions

SCENE = {"w": 0.5, "t": 3e-2, "n_r": 3, "n_theta": 96, "imperfection": "random",
         "amplitude": 0.01, "mode_band": [2, 16], "random_weights": "equal", "seed": 0,
         "protocol": "dynamic", "ramp_time": 1.0, "damping": 5.0, "delta_max": 0.1}


def outer_modes(setup, x: np.ndarray) -> tuple[int, int, float]:
    """Sign-change m of w, dominant Fourier mode of w - w0 on the outer rim, max |w - w0|."""
    _, w = nodal_fields(setup, x)
    dw = w - reference_heights(setup)
    n_r = setup.scene.n_r
    ring = setup.full_ring(np.vstack([setup.mesh.p, w]), n_r)[2]
    moved = setup.full_ring(np.vstack([setup.mesh.p, dw]), n_r)[2]
    theta = 2 * np.pi * np.arange(ring.size) / ring.size
    return (obs.sign_change_wavenumber(ring),
            obs.fourier_wavenumber(theta, moved, kmax=ring.size // 3), float(np.abs(dw).max()))


def run(overrides: dict | None = None) -> list[dict]:
    """Integrate the ramp of ``SCENE`` (updated by ``overrides``); one record per time step."""
    scene = load_scene(None, {**SCENE, **(overrides or {})})
    setup = discretize(scene)
    mass = mass_matrix(setup.space, scene.material, scene.density, scene.inplane_inertia)
    potential = IncrementalPotential(setup.problem, mass, SCHEMES[scene.scheme], scene.damping)
    options = TimeStepOptions(scene.time_step, scene.max_time_step, scene.min_time_step)
    start = initial_state(setup.problem, setup.reference_state(), options)
    records: list[dict] = []

    def on_step(step) -> None:
        m, m_fourier, max_dw = outer_modes(setup, step.x)
        records.append({"time": step.time, "delta": step.load, "h": step.h, "m": m,
                        "m_fourier": m_fourier, "max_dw": max_dw,
                        "elastic": setup.copies * step.elastic,
                        "kinetic": setup.copies * step.kinetic,
                        "iterations": step.solve.iterations, "rejected": step.rejected})

    integrate(potential, setup.constraint,
              lambda t: scene.delta_max * smooth_step(t / scene.ramp_time), scene.ramp_time,
              start, options, NewtonOptions(energy_scale=1e-6 * scene.material.B), on_step)
    return records


if __name__ == "__main__":
    import time

    tic = time.process_time()
    records = run()
    print(f"{len(records)} time steps, {time.process_time() - tic:.1f} CPU s")
    shown = sorted({*range(0, len(records), max(1, len(records) // 25)), len(records) - 1})
    for r in (records[i] for i in shown):
        print(f"t = {r['time']:.3f} s  Delta = {r['delta']:.4f}  m = {r['m']:3d}  "
              f"Fourier m = {r['m_fourier']:3d}  max|w - w0|/t = {r['max_dw'] / SCENE['t']:8.3g}"
              f"  K/E = {r['kinetic'] / max(r['elastic'], 1e-300):.2g}")

# %% [markdown]
# ## The wavenumber against Δ
#
# Two measures on the outer rim (docs/observables.md): the sign changes of $w$, halved
# (what the quasi-static runs report), and the dominant Fourier mode of $w - w_0$, the
# motion away from the start.  While the deflection is still of the imperfection's size,
# the sign count shows the imperfection and the Fourier mode the fastest-growing
# perturbation; the *onset* is the first step with $\max|w - w_0| > t$.
#
# What this run shows (seed 0; `summary` below computes each number):
#
# - before the onset the motion is tiny, $\max|w-w_0|$ below $t$ until $\Delta \approx 0.035$;
# - at the onset a wavenumber of 10 has emerged from the flat spectrum of the start;
# - the kinetic energy peaks after the onset at 43 % of the elastic energy: this ramp is
#   far faster than the paper's, whose criterion is 5 % (exercise 3);
# - the wrinkles then coarsen, and from $\Delta \approx 0.07$ on both measures stay at
#   the final $m = 8$.

# %%
def summary(records: list[dict], t: float = SCENE["t"]) -> dict:
    """Onset, the wavenumber there, the kinetic peak after it, the final m and since when."""
    onset = next(i for i, r in enumerate(records) if r["max_dw"] > t)
    final = records[-1]
    settled = len(records) - 1
    while settled > 0 and (records[settled - 1]["m"], records[settled - 1]["m_fourier"]) == (
            final["m"], final["m_fourier"]):
        settled -= 1
    return {"onset_delta": records[onset]["delta"], "onset_m": records[onset]["m_fourier"],
            "kinetic_peak": max(r["kinetic"] / r["elastic"] for r in records[onset:]),
            "final_m": final["m"], "final_m_fourier": final["m_fourier"],
            "settled_delta": records[settled]["delta"], "steps": len(records),
            "rejected": sum(r["rejected"] for r in records)}


def plot(records: list[dict]):
    """m (both measures) and max |w - w0| / t against Delta; returns the figure."""
    import matplotlib.pyplot as plt

    delta = [r["delta"] for r in records]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 5.5), sharex=True)
    top.plot(delta, [r["m"] for r in records], "x-", label="sign changes of w")
    top.plot(delta, [r["m_fourier"] for r in records], "o", mfc="none",
             label="Fourier mode of w - w0")
    top.set(ylabel="m")
    top.legend(fontsize=8)
    bottom.semilogy(delta, [r["max_dw"] / SCENE["t"] for r in records], "-")
    bottom.axhline(1.0, color="k", ls=":", lw=1)
    bottom.set(xlabel=r"$\Delta$", ylabel=r"max $|w - w_0|$ / t")
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    for key, value in summary(records).items():
        print(f"{key:16s} {value:.4g}")
    figure = plot(records)
    figure.savefig("07_dynamic_wavenumber.png", dpi=110)

# %% [markdown]
# The dynamic $m$ is a property of the protocol as much as of the sheet: it depends on the
# seed, the ramp time, the damping, the time step and the mesh, and docs/wavenumber.md
# measures each of these on larger scenes; none of the tutorial's numbers is converged.
#
# ## Exercises
#
# 1. **Another seed.**  `summary(run({"seed": 1}))`.  *Answer*: the same onset
#    ($\Delta = 0.035$, $m = 10$) and the same final $m = 8$ by both measures, reached later
#    ($\Delta = 0.089$): here the seed moves the course of the coarsening, not its end.  On
#    the finer medium scene of docs/wavenumber.md three seeds spread the final $m$ by 2.
# 2. **The static protocol from the same noise.**  Follow the quasi-static path from the
#    same start: `setup = discretize(load_scene(None, {**SCENE, "protocol": "static"}))`,
#    `steps = setup.follow()`, then `outer_modes(setup, steps[-1].x)`.  *Answer*: $m = 1$
#    by both measures from the first step to $\Delta = 0.1$: the path of minima leaves the
#    flat state into the global tilt and never wrinkles (docs/wavenumber.md: the flat full
#    annulus is never a minimum for $\Delta > 0$).  Without inertia nothing selects a
#    finite wavenumber.
# 3. **A slower ramp.**  `summary(run({"ramp_time": 3.0}))`.  *Answer*: the kinetic peak
#    falls to 29 % (still above the paper's 5 %: its ramps are 20–80 s), the onset comes
#    earlier ($\Delta = 0.018$, $m = 7$), and the run ends at $m = 6$ from
#    $\Delta = 0.040$: more time per unit of $\Delta$ lets the sheet coarsen further.
#
# ## Read next
#
# - [Dynamics](../../dynamics/): the protocol, the schemes, the step control and the energy
#   bookkeeping.
# - [Wavenumber selection](../../wavenumber/): buckling thresholds, and what the dynamic
#   $m$ depends on.
# - [Run time against error](../08_work_precision/): how fine a mesh must be.
