"""Fig. 3: the cone-triangle model over the simulated sheet (w = 1.67, t = 1.33e-3).

The model is built from the run's final Δ and measured m and rotated about the axis to
fit the simulated heights best (:meth:`ModelOnSheet.best_rotation`, compared at the same
material points).  Left: the model (cones red, triangles blue).  Right: top view of the
simulated sheet; colour where the model lies above it, grey where below.  Beyond the paper:
the RMS height difference after the best rotation.  The paper's run picked m itself; here
m = 20 is imposed (Fig. 4b's sample list).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..observe.measurements import deformed_points
from ..simulation import full_annulus
from .common import (
    ModelOnSheet,
    Size,
    final_state,
    fixed,
    pyplot,
    row,
    run_cases,
    sample_scene,
    write_outputs,
)

W, T, M = 1.67, 1.33e-3, 20
BLUE, RED = "#4a78c2", "#d2553f"


def cases(size: Size) -> list[dict]:
    """The figure's one run."""
    return [sample_scene(W, T, M, size)]


def make(out: Path, size: Size) -> dict:
    """Run (or reuse) the sample and draw Fig. 3 into ``out``."""
    (record,) = run_cases(cases(size), out)
    last = record["steps"][-1]
    setup, x = final_state(record)
    on_sheet = ModelOnSheet(last["delta"], W, last["m"])
    reference = setup.mesh.p
    heights = deformed_points(setup, x)[2]
    fit = on_sheet.best_rotation(reference, heights)
    full_ref, triangles = full_annulus(setup, reference)
    full_def, _ = full_annulus(setup, deformed_points(setup, x))
    zm, label = on_sheet.heights(full_ref, fit["phi"])
    ok = np.isfinite(zm)
    above = np.zeros(zm.shape, bool)
    above[ok] = (zm[ok] - zm[ok].mean()) > (full_def[2][ok] - full_def[2][ok].mean())
    plt = pyplot()
    fig = plt.figure(figsize=(11, 5.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    s = on_sheet.surface
    c, si = np.cos(fit["phi"]), np.sin(fit["phi"])
    p = s.points.T.copy()
    p[0], p[1] = c * s.points[:, 0] - si * s.points[:, 1], si * s.points[:, 0] + c * s.points[:, 1]
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    tri = s.labels == s.TRIANGLE
    ax3.add_collection3d(Poly3DCollection(p.T[s.triangles], facecolors=np.where(tri, BLUE, RED),
                                          edgecolors=np.where(tri, BLUE, RED), linewidths=0.2,
                                          shade=True))
    lim = 1 + W
    ax3.set(xlim=(-lim, lim), ylim=(-lim, lim), zlim=(-lim / 2, lim / 2))
    ax3.set_box_aspect((1, 1, 0.5))
    ax3.set_axis_off()
    ax3.set_title(f"model: Δ = {last['delta']:.3g}, w = {W:g}, m = {last['m']}")
    ax = fig.add_subplot(1, 2, 2)
    # Per-element colour: the model's part colour where it lies above, grey otherwise.
    above_cell = above[triangles].mean(axis=0) > 0.5
    cone_cell = (label[triangles] == s.CONE).mean(axis=0) > 0.5
    colours = np.where(above_cell, np.where(cone_cell, 1.0, 0.0), 0.5)
    from matplotlib.colors import ListedColormap

    ax.tripcolor(full_def[0], full_def[1], triangles.T, facecolors=colours,
                 cmap=ListedColormap([BLUE, "0.75", RED]), vmin=0, vmax=1, edgecolors="none")
    ax.set(aspect="equal", xticks=[], yticks=[],
           title=f"top view: colour where the model is above (RMS {fit['rms']:.2e})")
    fig.tight_layout()
    comparison = [
        row("rotation only", "azimuthal rotation is the only freedom", f"{fixed(fit['phi'])} rad",
            "plus the two mean heights (the rim slides axially)"),
        row("RMS height difference after the best rotation", "not given", fit["rms"],
            f"RMS height of the sheet {fit['rms_height']:.3g}; model covers "
            f"{fit['covered'] * 100:.0f} % of the material points (its outer rim is scalloped)"),
        row("area where the model is above (%)", "not given",
            float(above_cell.mean() * 100), "share of elements"),
        row("m", "from the run", last["m"], "imposed by the mode-20 imperfection"),
    ]
    data = {"w": W, "t": T, "m": last["m"], "delta": last["delta"], **fit,
            "rms_relative": fit["rms"] / fit["rms_height"],
            "folder": record["folder"]}
    return write_outputs(out, "3", "cone-triangle model over the simulation", fig, data,
                         comparison, size, [record])
