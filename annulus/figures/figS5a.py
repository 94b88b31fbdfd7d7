"""SI Fig. 5a: ring energies against distance from the inner rim (Fig. 5's sample, largest Δ).

Simulated: the energy of each ring of elements, for the full annulus.  Cone model: a cone
with its apex on the inner rim has κ_N ∝ 1/ℓ and arc length ∝ ℓ, so the energy per unit
radius is (B/2) w K/(r − 1), with K = ∫κ_N² ds on the outer rim (the simulated one, as for
Fig. 5's middle curve); a ring [r_j, r_j+1] holds (B/2) w K log((r_j+1 − 1)/(r_j − 1)).
This integrates to ``model.curvature_energy`` over the outer three quarters.  The three
marked rings: the innermost, the first of the outer region (r − 1 = w/4) and the outermost.
The run is Fig. 5's at its smallest imperfection amplitude.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..scenes import Scene
from . import fig5
from .common import Size, coarse_note, pyplot, row, run_cases, write_outputs

PAPER_MIDDLE_RATIO = 0.6


def cases(size: Size) -> list[dict]:
    """Fig. 5's run at its smallest imperfection amplitude."""
    return [fig5.cases(size)[size.amplitudes.index(min(size.amplitudes))]]


def make(out: Path, size: Size) -> dict:
    """Run (or reuse) Fig. 5's smallest-amplitude case and draw SI Fig. 5a into ``out``."""
    amplitude = min(size.amplitudes)
    (record,) = run_cases(cases(size), out)
    scene = Scene(**record["params"] | {"mode_band": tuple(record["params"]["mode_band"])})
    last = record["steps"][-1]
    ring = np.array(last["ring_energy"])
    n_r = scene.n_r
    if scene.grading:
        raise ValueError("SI Fig. 5a assumes uniform rings (grading = 0)")
    edges = np.linspace(0.0, scene.w, n_r + 1)
    k = last["kappa_n_sq_outer"]
    B = scene.material.B
    cone = np.full(n_r, np.nan)
    cone[1:] = 0.5 * B * scene.w * k * np.log(edges[2:] / edges[1:-1])
    outer = edges[:-1] >= scene.w / 4 - 1e-12
    marked = [0, int(np.argmax(outer)), n_r - 1]
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    index = np.arange(n_r) + 0.5
    ax.bar(index[outer], ring[outer], width=1.0, color="none", edgecolor="C3", hatch="//",
           label="outer ¾ (Fig. 5 region)")
    ax.plot(index, ring, "-", color="C3", lw=1, label="simulated ring energy")
    ax.plot(index[marked], ring[marked], "ks", ms=6, label="three marked rings")
    ax.plot(index, cone, "k-", lw=1.5, label=r"cone model, $\propto 1/(r-1)$")
    ax.set(xlabel="distance from the inner rim (element widths)", ylabel="ring energy (J)",
           yscale="log",
           title=f"w = {scene.w:g}, m = {last['m']}, t = {scene.t:g}, Δ = {last['delta']:.3g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    ratios = ring[marked[1:]] / cone[marked[1:]]
    outer_sum = float(ring[outer].sum())
    comparison = [
        row("sim / cone at the first outer ring (r − 1 = w/4)", PAPER_MIDDLE_RATIO,
            float(ratios[0]), "paper: 'ring energy 40 percent smaller than the cone model'"
            if size.resolves_energy else f"{coarse_note(size)}; the inner boundary layer is "
            "not resolved", resolved=size.resolves_energy),
        row("sim / cone at the outermost ring", "≈ 1 (matched there)", float(ratios[1]),
            "K is measured on the rim itself; the last ring is half an element inside it"),
        row("hashed area = U_sim (J)", "Fig. 5's right-most lower point", outer_sum,
            f"equals Fig. 5's U_sim at Δ = {last['delta']:.3g}: "
            f"{last['energy']['bending_outer'] + last['energy']['stretching_outer']:.4g} J"),
        row("imperfection amplitude (t)", "periodic eigenmode, amplitude not given", amplitude,
            "smallest of Fig. 5's series"),
    ]
    data = {"w": scene.w, "t": scene.t, "m": last["m"], "delta": last["delta"],
            "ring_index": index.tolist(), "r_minus_1": (0.5 * (edges[1:] + edges[:-1])).tolist(),
            "ring_energy": ring.tolist(), "cone_ring_energy": cone.tolist(),
            "ratio_middle": float(ratios[0]), "ratio_outer": float(ratios[1]),
            "outer": outer.tolist(), "marked_rings": marked, "kappa_n_sq_outer": k,
            "folder": record["folder"]}
    return write_outputs(out, "S5a", "ring energies against distance from the inner rim", fig,
                         data, comparison, size, [record])
