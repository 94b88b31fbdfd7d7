"""Fig. 2b: the flat cone-triangle construction for m = 6 (model only).

The paper sketches 2m = 12 coloured triangles on the sides of the inscribed 12-gon, joined by
white sectors of outer arc S.  It gives no width; w = 1 (its representative width) is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import model

from .common import Size, degrees, draw_flat_layout, pyplot, row, write_outputs

W, M = 1.0, 6


def cases(size: Size) -> list[dict]:
    """No runs: the figure is analytic."""
    return []


def make(out: Path, size: Size) -> dict:
    """Draw Fig. 2b into ``out`` (``size`` is unused: the figure is analytic)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 5))
    layout = draw_flat_layout(ax, W, M)
    g = model.flat_geometry(W, M)
    k = 0
    tri = layout["triangles"][k]
    mid = 0.5 * (tri[0] + tri[1])
    ax.plot(*np.stack([mid, tri[2]]).T, "k-", lw=1.2)
    ax.annotate("w", 0.5 * (mid + tri[2]), xytext=(6, -10), textcoords="offset points")
    arc = layout["sectors"][1][1:]
    ax.annotate("S", arc[len(arc) // 2], xytext=(6, 6), textcoords="offset points")
    ax.set_title(f"Flat state, m = {M} ({2 * M} triangles), w = {W:g}")
    fig.tight_layout()
    comparison = [
        row("triangles (2m)", 12, len(layout["triangles"]), "same construction"),
        row("flat sector angle phi_f (deg)", "not given", degrees(g.phi_f),
            "phi_f = pi/m + 2 atan(h/2w), model.flat_geometry"),
        row("outer sector arc S = R_f phi_f", "not given", layout["S"], "w = 1 assumed"),
    ]
    data = {"w": W, "m": M, "phi_f": g.phi_f, "R_f": g.R_f, "h": g.h, "S": layout["S"],
            "triangles": [t.tolist() for t in layout["triangles"]]}
    return write_outputs(out, "2b", "flat cone-triangle construction", fig, data, comparison,
                         size)
