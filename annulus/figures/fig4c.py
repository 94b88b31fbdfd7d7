"""Fig. 4c: slope angles at the inner and outer rims against Δ/r, coloured by the splay η.

Top row: α_in against Δ (r = 1) with the paper's Eq. (alphaIn) cos α = 1 − Δ and the FvK
isometry tan α = √(2Δ)/(1 − Δ) (what an FvK sheet follows, ``model.alpha_in_fvk``); α_out
against Δ/(1 + w) with Eq. (alphaOut).  Error bars: standard deviation over the wrinkles
(one wavelength per sector run, so over its two half-waves).  Bottom row: top views of the
two example samples (η = 0.25: w = 1, m = 25; η = 1.8: w = 0.33, m = 7), coloured by height.
Data: Fig. 4b's samples (the paper's four widths and m from 7 to 35).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import model

from ..observe.measurements import deformed_points
from ..simulation import full_annulus
from . import fig4b
from .common import Size, degrees, final_state, pyplot, row, run_cases, write_outputs

MARKERS = {0.33: "o", 0.67: "s", 1.0: "D", 1.67: "^"}
EXAMPLES = ((1.0, 25), (0.33, 7))


def cases(size: Size) -> list[dict]:
    """Fig. 4b's samples."""
    return fig4b.cases(size)


def make(out: Path, size: Size) -> dict:
    """Run (or reuse) Fig. 4b's samples and draw Fig. 4c into ``out``."""
    records = run_cases(cases(size), out)
    series = []
    for record in records:
        p = record["params"]
        steps = [s for s in record["steps"] if s["delta"] > 0]
        m = steps[-1]["m"]
        series.append({
            "w": p["w"], "t": p["t"], "m": m, "eta": float(model.splay(p["w"], m)),
            "delta": [s["delta"] for s in steps],
            "alpha_in": [s["alpha_in"] for s in steps],
            "alpha_in_std": [s["alpha_in_std"] for s in steps],
            "alpha_out": [s["alpha_out"] for s in steps],
            "alpha_out_std": [s["alpha_out_std"] for s in steps],
            "folder": record["folder"]})
    plt = pyplot()
    fig = plt.figure(figsize=(10, 8), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=(1.2, 1))
    ax_in, ax_out = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    norm = plt.Normalize(0.0, max(2.0, max(s["eta"] for s in series)))
    cmap = plt.get_cmap("viridis")
    for s in series:
        colour = cmap(norm(s["eta"]))
        marker = MARKERS.get(s["w"], "x")
        d = np.array(s["delta"])
        ax_in.errorbar(d, np.degrees(s["alpha_in"]), np.degrees(s["alpha_in_std"]), fmt=marker,
                       ms=3, color=colour, mfc="none", elinewidth=0.5)
        ax_out.errorbar(d / (1 + s["w"]), np.degrees(s["alpha_out"]),
                        np.degrees(s["alpha_out_std"]), fmt=marker, ms=3, color=colour,
                        mfc="none", elinewidth=0.5)
    d = np.linspace(1e-4, 0.27, 200)
    ax_in.plot(d, np.degrees(model.alpha_in(d)), "r-",
               label=r"Eq. alphaIn: $\cos\alpha = 1-\Delta$")
    ax_in.plot(d, np.degrees(model.alpha_in_fvk(d)), "r--", label="FvK isometry")
    dt = np.linspace(1e-4, 0.2, 200)
    # alpha_out depends on Delta/(1 + w) only: w = 1 with Delta = 2 dt draws the curve.
    ax_out.plot(dt, np.degrees(model.alpha_out(2.0 * dt, 1.0)), "k-",
                label=r"Eq. alphaOut: $\sin 2\alpha/2\alpha = 1-\tilde\Delta$")
    ax_in.set(xlabel=r"$\tilde\Delta(1) = \Delta$", ylabel=r"$\alpha_{\rm in}$ (deg)")
    ax_out.set(xlabel=r"$\tilde\Delta(1+w) = \Delta/(1+w)$", ylabel=r"$\alpha_{\rm out}$ (deg)")
    for ax in (ax_in, ax_out):
        ax.legend(fontsize=8, loc="lower right")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=[ax_in, ax_out],
                 label=r"$\eta = \pi(1+w)/(m w)$", shrink=0.9)
    examples = []
    for k, (w, m) in enumerate(EXAMPLES):
        match = [(s, r) for s, r in zip(series, records, strict=True)
                 if s["w"] == w and s["m"] == m]
        ax = fig.add_subplot(grid[1, k])
        ax.set_axis_off()
        if not match:
            continue
        s, record = match[0]
        setup, x = final_state(record)
        points, triangles = full_annulus(setup, deformed_points(setup, x))
        ax.tripcolor(points[0], points[1], triangles.T, points[2], cmap="coolwarm",
                     shading="gouraud")
        ax.set_aspect("equal")
        ax.set_title(f"η = {s['eta']:.2f} (w = {w:g}, m = {m})", fontsize=9)
        examples.append({"w": w, "m": m, "eta": s["eta"], "folder": s["folder"]})
    comparison = _comparison(series)
    data = {"series": series, "examples": examples}
    return write_outputs(out, "4c", "slope angles against Δ/r, coloured by η", fig, data,
                         comparison, size, records)


def _comparison(series: list[dict]) -> list[dict]:
    rows = []
    for s in sorted(series, key=lambda s: s["eta"]):
        d = s["delta"][-1]
        a_in, a_out = s["alpha_in"][-1], s["alpha_out"][-1]
        rows.append(row(
            f"α_in (deg), w = {s['w']:g}, m = {s['m']}, Δ = {d:.3g}",
            f"on Eq. alphaIn: {degrees(model.alpha_in(d)):.1f}", f"{degrees(a_in):.1f}",
            f"FvK isometry {degrees(model.alpha_in_fvk(d)):.1f}: FvK drops the in-plane "
            "squares, so its inextensible rim follows tan α = √(2Δ)/(1 − Δ)"))
        rows.append(row(
            f"α_out (deg), η = {s['eta']:.2f}",
            f"Eq. alphaOut: {degrees(model.alpha_out(d, s['w'])):.1f}",
            f"{degrees(a_out):.1f}",
            "paper: on the curve for small η, below it for large η"))
    return rows
