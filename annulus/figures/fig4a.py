"""Fig. 4a: apparent radial strain against Δ (w = 0.33, m = 25, t = 2.67e-4).

The apparent strain is Eq. (inextensibility) read at the outer rim: the outer radial
displacement inferred from the projected length, e_r = (L_xy/L_0 − 1)(1 + w), less the
imposed −Δ, over w (``annulus.observe.observables.apparent_radial_strain``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..observe.measurements import deformed_points
from .common import Size, final_state, pyplot, row, run_cases, sample_scene, write_outputs

W, T, M = 0.33, 2.67e-4, 25


def cases(size: Size) -> list[dict]:
    """The figure's one run."""
    return [sample_scene(W, T, M, size)]


def radial_slope_strain(record: dict) -> float:
    """``-(1/w) mean over columns of int ½ w_r² dr`` in the final state.

    FvK's radial inextensibility ``u_r,r + ½ w_r² = 0`` shortens the horizontal projection of
    a tilted material radial line by ``½ ∫ w_r² dr``: the apparent radial strain of an exactly
    FvK-inextensible sheet.  Finite differences of the nodal heights along each radial line.
    """
    setup, x = final_state(record)
    z = deformed_points(setup, x)[2]
    rings = np.array([z[setup.ring(j)] for j in range(setup.scene.n_r + 1)])
    dr = np.diff(setup.radii)[:, None]
    return float(-np.mean(np.sum(0.5 * np.diff(rings, axis=0) ** 2 / dr, axis=0)) / setup.scene.w)


def make(out: Path, size: Size) -> dict:
    """Run (or reuse) the sample and draw Fig. 4a into ``out``."""
    (record,) = run_cases(cases(size), out)
    steps = [s for s in record["steps"] if s["delta"] > 0]
    d = np.array([s["delta"] for s in steps])
    strain = np.array([s["radial_strain"] for s in steps])
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.plot(d, strain, "o-", ms=3, color="C3")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xlabel=r"$\Delta$", ylabel="apparent radial strain",
           title=f"w = {W:g}, m = {steps[-1]['m']}, t = {T:g}")
    fig.tight_layout()
    tilde = d / (1 + W)
    slope_term = radial_slope_strain(record)
    exact = record["params"]["kinematics"] == "exact"
    why = ("the leading term of the shortening 1 − √(1 − w_r²) of an inextensible radial line's "
           "projection" if exact else
           "an FvK-inextensible radial line with a slope shortens its projection by this much")
    comparison = [
        row("sign at large Δ", "negative", "negative" if strain[-1] < 0 else "positive",
            "paper: 'negative, contrary to expectations'"),
        row(f"apparent radial strain at Δ/(1+w) = {tilde[-1]:.3g}",
            "same order as the hoop strain; height correction +2e-4..+3e-4 at 0.2",
            float(strain[-1]), "the projection ignores the height change along radial lines "
                               "(paper, Sec. 'Radial strain'); Fig. 4b lists the hoop strain"),
        row(f"{'' if exact else 'FvK '}radial-slope term −(1/w)⟨∫ ½ w_r² dr⟩ at the last Δ",
            "–", slope_term, f"{slope_term / strain[-1]:.0%} of the apparent strain: {why}"),
        row("m", M, steps[-1]["m"], "imposed mode"),
    ]
    data = {"w": W, "t": T, "m": steps[-1]["m"], "delta": d.tolist(),
            "radial_strain": strain.tolist(), "radial_slope_term": slope_term,
            "folder": record["folder"]}
    return write_outputs(out, "4a", "apparent radial strain against Δ", fig, data, comparison,
                         size, [record])
