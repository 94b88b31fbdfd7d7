# %% [markdown]
# # Run time against error
#
# How fine must the mesh be?  The project answers with one number,
# `annulus.scenes.ONE_PERCENT_RESOLUTION` = 24 elements per wavelength, "the 1 % mesh".
# This tutorial measures where that number comes from: the outer-region energy of the
# paper's representative sample on three meshes, its error against a fine reference, and
# the CPU time each mesh costs — a work-precision diagram.
#
# ## What is measured
#
# The sample is the paper's Fig. 5 sheet: $w = 1$, $t = 6.67\times10^{-4}$, a `mode 25`
# imperfection of $5t$, as a one-wavelength sector (cyclic ties, tutorial 05), followed from
# $\Delta = 0$ to $0.267$.  A mesh of $N$ elements per wavelength has
# $n_\theta = N m$ columns around the circle and $n_r = N w$ rows
# (`elements_per_wavelength`).  The quantity is the energy of the outer three quarters,
#
# $$ U_{\rm sim} = \int_{r - 1 \ge w/4} (\text{bending} + \text{stretching})\, dA, $$
#
# the energy the paper compares with the cone model.  Its relative error on mesh $N$ is
#
# $$ e_N = \frac{|U_N - U_{\rm ref}|}{U_{\rm ref}}, $$
#
# with $U_{\rm ref} = 8.24278\times10^{-3}$ J, the same run at 48 elements per wavelength
# (docs/exact.md, "Mesh series of the representative sample": FvK, 48 per wavelength,
# $\Delta = 0.267$; it took 235 CPU s, which is why it is quoted, not rerun here).
#
# **The 1 % mesh** is the project's accuracy criterion (docs/performance.md,
# `annulus bench`): the coarsest resolution whose $U_{\rm sim}$ at $\Delta = 0.2$ is within
# 1 % of the 48-element run.  The bench finds 29 %, 10 %, 1.3 %, 0.37 %, 0.15 % at 8, 12,
# 16, 24, 32, so 24 is the 1 % mesh.  Here the errors are read at the last step,
# $\Delta = 0.267$, against the reference above.
#
# The cost is the process CPU time (`time.process_time`) of building the discretized scene
# and following the path.  CPU seconds depend on the machine and on what else runs on it;
# the claims below are about the errors and the ordering of the costs, which do not.

# %%
from __future__ import annotations

import time

import numpy as np

from annulus.observe.measurements import measure
from annulus.scenes import ONE_PERCENT_RESOLUTION, InnerLame, Scene

#: U_sim at Delta = 0.267 on 48 elements per wavelength (docs/exact.md, mesh series, FvK 48).
REFERENCE = 8.24278e-3
MESHES = (8, 12, 16)


def sample(n: int, delta_max: float = 0.267) -> Scene:
    """The representative sector on ``n`` elements per wavelength."""
    return Scene(w=1.0, t=6.67e-4, imperfection="mode 25", amplitude=5.0, sector=1,
                 elements_per_wavelength=n, delta_max=delta_max)


def run(n: int, delta_max: float = 0.267) -> dict:
    """Follow the sample on ``n`` elements per wavelength; its U_sim, error, CPU time and counts."""
    tic = time.process_time()
    setup = InnerLame(sample(n, delta_max))
    steps = setup.follow()
    cpu = time.process_time() - tic
    last = measure(setup, steps[-1].x, steps[-1].load)
    u_sim = last["energy"]["bending_outer"] + last["energy"]["stretching_outer"]
    return {"n": n, "unknowns": setup.space.size, "steps": len(steps),
            "newton": sum(s.solve.iterations for s in steps), "cpu_s": cpu,
            "delta": steps[-1].load, "m": last["m"], "U_sim": u_sim,
            "error": abs(u_sim - REFERENCE) / REFERENCE}


def study(meshes: tuple[int, ...] = MESHES, delta_max: float = 0.267) -> list[dict]:
    """:func:`run` on every mesh, coarsest first."""
    return [run(n, delta_max) for n in meshes]


def table(rows: list[dict]) -> str:
    """One line per mesh."""
    lines = ["  N  unknowns  steps  Newton   U_sim (J)     error   CPU s"]
    lines += [f"{r['n']:3d}  {r['unknowns']:8d}  {r['steps']:5d}  {r['newton']:6d}  "
              f"{r['U_sim']:.5e}  {r['error']:8.2%}  {r['cpu_s']:6.1f}" for r in rows]
    return "\n".join(lines)


if __name__ == "__main__":
    rows = study()
    print(table(rows))

# %% [markdown]
# ## The work-precision diagram
#
# The table (deterministic but for the CPU column): the errors are 32.7 %, 11.8 % and
# 1.64 % at 8, 12 and 16 elements per wavelength, falling with every refinement, while
# the unknowns grow about as $N^2$ (1539, 3363, 5891) and so does the CPU time.  None of
# the three meets 1 %; the next mesh of the bench's list, 24, does (exercise 1).
#
# The rate between 12 and 16, $p = \log(e_{12}/e_{16})/\log(16/12) \approx 7$, is far above
# what the elements promise: the errors are not yet asymptotic (the bench's rate between 16
# and 32 is about 3).  Coarse meshes are too stiff: they cannot bend the sheet into sharp
# enough crests, so $U_{\rm sim}$ comes out too large, and the error falls steeply once the
# crest is resolved.  A rate measured on two coarse meshes therefore says little about where
# 1 % is reached, which is why the 1 % mesh is read from a measured series, not
# extrapolated.

# %%
def observed_order(rows: list[dict]) -> float:
    """The rate p of e_N ~ N^-p between the two finest meshes of ``rows``."""
    (a, b) = rows[-2:]
    return float(np.log(a["error"] / b["error"]) / np.log(b["n"] / a["n"]))


def plot(rows: list[dict]):
    """Error against CPU time, one point per mesh, with the 1 % line; returns the figure."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.loglog([r["cpu_s"] for r in rows], [r["error"] for r in rows], "o-")
    for r in rows:
        ax.annotate(f"  {r['n']} per wavelength", (r["cpu_s"], r["error"]), fontsize=8)
    ax.axhline(0.01, color="k", ls=":", lw=1, label="1 %")
    ax.margins(x=0.3)  # room for the labels
    ax.set(xlabel="CPU time (s)", ylabel=r"relative error of $U_{\rm sim}$, $\Delta = 0.267$",
           title="representative sector, w = 1, m = 25")
    ax.legend()
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    p = observed_order(rows)
    print(f"observed order between {rows[-2]['n']} and {rows[-1]['n']}: {p:.2f}")
    print(f"ONE_PERCENT_RESOLUTION = {ONE_PERCENT_RESOLUTION}")
    figure = plot(rows)
    figure.savefig("08_work_precision.png", dpi=110)

# %% [markdown]
# ## Exercises
#
# 1. **The 1 % mesh.**  Run `run(24)` (several times the CPU of the 16-element run).
#    *Answer*: $U_{\rm sim} = 8.2749\times10^{-3}$ J, an error of 0.39 % (docs/exact.md, the
#    FvK row at 24): the first mesh of the series within 1 %, as the bench finds at
#    $\Delta = 0.2$ (0.37 %).
# 2. **The error's sign.**  Is $U_N$ above or below the reference on every mesh, and what
#    does that say?  *Check*: `all(r["U_sim"] > REFERENCE for r in rows)` is true: the
#    coarse meshes are too stiff for these crests, and each refinement lowers $U_{\rm sim}$
#    toward the reference from above.  (Morley elements are nonconforming, so no bound
#    guarantees this: it is measured.)
# 3. **Exact kinematics has its own 1 % mesh.**  With `kinematics="exact"` in `sample`
#    the same study on Argyris elements is within 1 % already at 8 elements per
#    wavelength.  *Answer* (docs/exact.md, "exact mode's own 1 % mesh"): $U_{\rm sim}$ =
#    8.68034e-3 J at 8 against 8.64732e-3 J at 32, 0.38 %, for about ten times the CPU of
#    the FvK run at 8.
#
# ## Read next
#
# - [Performance: run time against error](../../performance/): the bench, where the time
#   goes, and the targets.
# - [Validation](../../validation/): the cases with known answers behind the elements.
# - [Geometrically exact kinematics](../../exact/): its mesh series and cost.
# - [The tutorials](../): the whole track.
