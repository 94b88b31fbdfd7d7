# %% [markdown]
# # From a run to the paper
#
# The paper's Figs. 4c and 5 compare simulated sheets with the cone-triangle model: the
# slope angles at the two rims (4c) and the energy of the outer three quarters of the
# annulus (5).  This tutorial makes both in their quick form with the project's figure
# modules (`annulus/figures/fig4c.py`, `fig5.py`), reads their comparison rows, and then
# runs one of the samples in geometrically exact kinematics to explain the one systematic
# difference from the paper that FvK itself causes: the inner slope.
#
# A figure is data first.  Each sample is a scene dictionary
# (`annulus.figures.common.sample_scene`): a one-wavelength sector of a sheet of width $w$
# and thickness $t$ with a `mode m` imperfection of $5t$, followed quasi-statically from
# $\Delta = 0$ to the paper's $\Delta = 0.267$.  `run_cases` runs a list of them with
# `annulus.sweep.run_sweep` (each case in `OUT/cases/<id>/`, `<id>` a hash of the scene,
# so figures that share a sample compute it once, and a rerun computes nothing) and returns
# every run's `result.json`.  `make(out, size)` then draws the figure and writes
# `figNAME.png`, `.json` and `.md` into `out`.
#
# The sizes are `annulus.figures.QUICK` (8 elements per wavelength, largest step 0.03, six of
# Fig. 4b's samples, amplitudes 5, 1, 0.2 t for Fig. 5: what `annulus figure NAME --quick`
# and the test suite run) and `FULL` (24 per wavelength, the 1 % mesh of
# [performance](../../performance/)).  The script runs QUICK: about two minutes of CPU,
# shared by two worker processes.

# %%
from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

import numpy as np

import model
from annulus.figures import QUICK, Size, fig4c, fig5
from annulus.figures.common import run_cases, sample_scene
from annulus.observe.measurements import deformed_points, measure
from annulus.scenes import discretize, load_scene

#: Fig. 4c's strongly splayed example (eta = 1.8), one of the quick samples: the exact run.
EXACT_SAMPLE = (0.33, 2.67e-3, 7)


def exact_pair(size: Size) -> list[dict]:
    """The FvK and the exact scene of :data:`EXACT_SAMPLE` at ``size``'s mesh."""
    w, t, m = EXACT_SAMPLE
    return [sample_scene(w, t, m, size),
            sample_scene(w, t, m, dataclasses.replace(size, kinematics="exact"))]


def all_cases(size: Size) -> list[dict]:
    """The figures' runs: Fig. 4c's samples and Fig. 5's amplitudes, each once."""
    cases: list[dict] = []
    for scene in fig4c.cases(size) + fig5.cases(size):
        if scene not in cases:
            cases.append(scene)
    return cases


def run_all(out: Path, size: Size = QUICK, workers: int = 2) -> list[dict]:
    """Run (or reuse) every case into ``out``; return their records in :func:`all_cases` order."""
    return run_cases(all_cases(size), out, workers=workers)


if __name__ == "__main__":
    OUT = Path(tempfile.mkdtemp(prefix="paper-figures-"))
    print(f"{len(all_cases(QUICK))} runs into {OUT}; the first:")
    print(all_cases(QUICK)[0])
    runs = run_all(OUT)
    print([(r["params"]["w"], r["params"]["imperfection"], r["params"]["amplitude"],
            r["status"], len(r["steps"])) for r in runs])

# %% [markdown]
# ## Fig. 4c: the slopes
#
# `fig4c.make` reads the six samples' steps and plots $\alpha_{\rm in}$ against $\Delta$
# and $\alpha_{\rm out}$ against $\Delta/(1+w)$, coloured by the splay
# $\eta = \pi(1+w)/(mw)$, with the model curves
#
# $$ \cos\alpha_{\rm in} = 1-\Delta \ \ \text{(Eq. alphaIn)},\qquad
# \tan\alpha_{\rm in}^{\rm FvK} = \frac{\sqrt{2\Delta}}{1-\Delta},\qquad
# \frac{\sin 2\alpha_{\rm out}}{2\alpha_{\rm out}} = 1-\frac{\Delta}{1+w}
# \ \ \text{(Eq. alphaOut)}. $$
#
# Its `comparison` rows set each sample's last step beside the paper's curve.  What the
# quick figure shows: every sample's $\alpha_{\rm in}$ at $\Delta = 0.267$ lies within 1.5°
# of the FvK isometry (44.9°), 2° above the paper's 42.9° (the last section explains
# why).  $\alpha_{\rm out}$ lies above Eq. alphaOut for every quick sample, by 0.6° to 5°;
# the paper finds it on the curve for small $\eta$ and below it for large $\eta$, and on
# the full mesh (docs/figures.md, Fig. 4c) the three most splayed (η ≥ 0.84) do fall below it:
# where $\alpha_{\rm out}$ lies needs the resolved mesh, $\alpha_{\rm in}$ does not.

# %%
def show(png: Path):
    """Display a written figure (in the notebook; as a script it only builds the image)."""
    import matplotlib.pyplot as plt

    image = plt.imread(png)
    fig, ax = plt.subplots(figsize=(image.shape[1] / 110, image.shape[0] / 110))
    ax.imshow(image)
    ax.set_axis_off()
    fig.tight_layout(pad=0)
    return fig


def slopes_table(record: dict) -> str:
    """Fig. 4c's last steps: alpha_in against both isometries, alpha_out against Eq. alphaOut."""
    lines = ["    w   m   eta   alpha_in  FvK isometry  cos a = 1 - D   alpha_out  Eq. alphaOut"]
    for s in sorted(record["series"], key=lambda s: s["eta"]):
        d = s["delta"][-1]
        lines.append(
            f"{s['w']:5.2f} {s['m']:3d} {s['eta']:5.2f}   {np.degrees(s['alpha_in'][-1]):6.2f}°"
            f"      {np.degrees(model.alpha_in_fvk(d)):6.2f}°        "
            f"{np.degrees(model.alpha_in(d)):6.2f}°     {np.degrees(s['alpha_out'][-1]):6.2f}°"
            f"       {np.degrees(model.alpha_out(d, s['w'])):6.2f}°")
    return "\n".join(lines)


if __name__ == "__main__":
    slopes = fig4c.make(OUT, QUICK)
    print(slopes_table(slopes))
    show(OUT / "fig4c.png")

# %% [markdown]
# ## Fig. 5: the energy
#
# Fig. 5's sample is the paper's representative sheet, $w = 1$, $t = 6.67\times10^{-4}$,
# $m = 25$.  Three energies against $\Delta$:
#
# - $U_{\rm sim}$, the simulated bending plus stretching energy of $r - 1 \ge w/4$;
# - $U_{\rm model}$, the cone model's bending energy (Eq. SI_UbendCone summed over the $2m$
#   cones, `model.bending_energy`);
# - $U_{\langle\kappa^2\rangle}$, Eq. Ubend_cone_kappa fed with the simulated outer rim's
#   $\oint\kappa_N^2\,ds$ (`model.curvature_energy`).
#
# Each is fitted by a line over $\Delta\ge 0.05$; the ratios are those of the slopes, and
# since the stress-free imperfection lowers $U_{\rm sim}$, each ratio is extrapolated
# linearly to zero amplitude over the amplitude series.  The paper finds the model curves
# about 30 % and 15 % above the simulation.
#
# On the quick mesh only one of the three ratios means something: $U_{\rm model}/
# U_{\langle\kappa^2\rangle}$ does not involve $U_{\rm sim}$, and it comes out at 1.21,
# within 15 % of the paper's $1.30/1.15 = 1.13$.  The ratios to $U_{\rm sim}$ come out
# *below* 1 (0.96 for the model): eight elements per wavelength make the sheet too stiff,
# so $U_{\rm sim}$ is too large.  On the 1 % mesh (`annulus figure 5` without `--quick`)
# they are 1.47 and 1.30 (docs/figures.md, Fig. 5, with the mesh series that shows it).

# %%
def energy_rows(record: dict) -> str:
    """Fig. 5's comparison rows: quantity, the paper's value, this run's."""
    rows = []
    for r in record["comparison"]:
        ours = r["this_project"]
        ours = f"{ours:.4g}" if isinstance(ours, float) else str(ours)
        rows.append(f"{r['quantity']:45s} paper {str(r['paper']):20s} here {ours}")
    return "\n".join(rows)


if __name__ == "__main__":
    energies = fig5.make(OUT, QUICK)
    print(energy_rows(energies))
    show(OUT / "fig5.png")

# %% [markdown]
# ## FvK against exact kinematics: why 45° and not 42.9°
#
# The paper's inner rim is inextensible and lies on the cylinder of radius $1-\Delta$.  A
# rim element $d\theta$ keeps its length but its projection shrinks to $(1-\Delta)\,d\theta$,
# so it tilts by
#
# $$ \cos\alpha_{\rm in} = 1 - \Delta, \qquad \sin^2\alpha_{\rm in} = 2\Delta - \Delta^2 . $$
#
# FvK's hoop strain at the rim, with $u_r = -\Delta$ and $u_\theta = 0$, is
# $\varepsilon_{\theta\theta} = -\Delta + \tfrac12 w_{,\theta}^2$: it keeps the slope's
# square and drops the square of the in-plane gradient, $\tfrac12\Delta^2$.  The rim is
# FvK-inextensible at $|w_{,\theta}| = \sqrt{2\Delta}$, which, measured against the
# projected arclength $(1-\Delta)\,d\theta$, is the slope
#
# $$ \tan\alpha_{\rm in}^{\rm FvK} = \frac{\sqrt{2\Delta}}{1-\Delta}. $$
#
# At $\Delta = 0.267$: 42.86° and 44.91° (`model.alpha_in`, `model.alpha_in_fvk`).  An FvK
# sheet follows the second curve; geometrically exact kinematics (Koiter plate on Argyris
# elements, docs/exact.md: true Green strains, curvatures with the true normal) keeps the
# dropped term and should follow the first.  The exact run of the narrow sample
# ($w = 0.33$, $m = 7$) checks it.  The zero-crossing-to-crest measure $\alpha_{\rm in}$
# reads low in exact runs, whose crests are rounded over about one element, so the table
# also gives the *flank slope*: the median of $\arctan|\Delta z|/|\Delta(x, y)|$ over the
# inner rim's segments, the slope of the straight flanks.

# %%
def flank_slope(setup, x: np.ndarray) -> float:
    """Median slope angle (rad) of the inner rim's segments between adjacent vertices."""
    ring = setup.full_ring(deformed_points(setup, x), 0)
    step = np.roll(ring, -1, axis=1) - ring
    return float(np.median(np.arctan2(np.abs(step[2]), np.hypot(step[0], step[1]))))


def kinematics_table(size: Size = QUICK) -> dict:
    """Run :func:`exact_pair` here, in this process, and measure both at their last step.

    ``load_scene`` completes a scene dictionary with the packaged defaults and
    ``discretize`` builds the FvK (:class:`~annulus.scenes.InnerLame`) or the exact
    (:class:`~annulus.scenes.ExactInnerLame`) problem; both follow their path the same way.
    """
    out = {}
    for scene in exact_pair(size):
        setup = discretize(load_scene(None, scene))
        steps = setup.follow()
        last = measure(setup, steps[-1].x, steps[-1].load)
        out[scene["kinematics"]] = {"delta": last["delta"], "m": last["m"],
                                    "alpha_in": last["alpha_in"],
                                    "flank": flank_slope(setup, steps[-1].x),
                                    "alpha_out": last["alpha_out"],
                                    "unknowns": setup.space.size, "steps": len(steps)}
    return out


def format_kinematics(table: dict) -> str:
    """The two kinematics beside the two isometries, in degrees."""
    d = table["fvk"]["delta"]
    lines = [f"Delta = {d:.3f}: cos a = 1 - D {np.degrees(model.alpha_in(d)):.2f}°, "
             f"FvK isometry {np.degrees(model.alpha_in_fvk(d)):.2f}°",
             "kinematics  m  alpha_in  flank slope  alpha_out"]
    for name, row in table.items():
        lines.append(f"{name:10s} {row['m']:2d}  {np.degrees(row['alpha_in']):6.2f}°"
                     f"    {np.degrees(row['flank']):6.2f}°"
                     f"    {np.degrees(row['alpha_out']):6.2f}°")
    return "\n".join(lines)


if __name__ == "__main__":
    print(format_kinematics(kinematics_table()))

# %% [markdown]
# On the quick mesh the FvK flanks are at 45.26°, 0.35° above the FvK isometry, and the
# exact flanks at 43.06°, 0.2° above $\cos\alpha = 1-\Delta$: the 2° of Fig. 4c are FvK's,
# not the model's.  On finer meshes (12, 16 and 24 elements
# per wavelength, docs/exact.md, "The narrow, strongly splayed case") the exact flank slope
# is 43.3–43.4° and FvK's 45.4–45.5°, and the exact zero-crossing-to-crest $\alpha_{\rm in}$
# rises toward the curve (41.50°, 41.92°, 42.63°) as the crests sharpen.  On the
# representative sample the exact flanks are at 42.97° (docs/exact.md, "Side by side").
#
# ## Exercises
#
# 1. **The quotient that needs no converged mesh.**  From `fig5.json` (or the record
#    `energies` above), compute $U_{\rm model}/U_{\langle\kappa^2\rangle}$ and compare it
#    with the paper's $1.30/1.15$.  *Check*:
#    `energies["model_over_kappa"] / (1.30 / 1.15) - 1` is within ±15 % (+7 % on the quick
#    mesh, −0.1 % on the 1 % mesh).
# 2. **The exact crest.**  Rerun the pair at 12 elements per wavelength,
#    `format_kinematics(kinematics_table(dataclasses.replace(QUICK,
#    elements_per_wavelength=12)))` (about twice the CPU).  *Answer* (docs/exact.md, "The
#    narrow, strongly splayed case"): the exact flank slope moves by 0.3° (43.06° here at 8,
#    43.33° at 12), the exact $\alpha_{\rm in}$ by 0.9° (40.60° → 41.50°): the flank is
#    the measure of the tilt that the crest's rounding does not lower.
# 3. **Where Fig. 4c's α_out comes from.**  For the most splayed sample (η = 1.8), is
#    $\alpha_{\rm out}$ above or below Eq. alphaOut at $\Delta = 0.267$?
#    *Answer*: on the quick mesh above, 33.0° against 32.5° (`slopes_table(slopes)`); on
#    the full mesh below, 30.4° (docs/figures.md), as in the paper.  The coarse mesh's
#    stiffness moves the outer slope by several degrees, and the sign of this comparison
#    with it.
#
# ## Read next
#
# - [The paper's figures](../../figures/): every figure, its full-size numbers and what
#   explains each difference from the paper.
# - [Geometrically exact kinematics](../../exact/): the Koiter energy, its validation and
#   the side-by-side runs.
# - [The cone-triangle model](../../model/): Eqs. alphaIn, alphaOut and the energies.
# - [Letting m emerge](../07_dynamic_wavenumber/): the wavenumber without a prescribed mode.
