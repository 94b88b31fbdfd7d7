"""SI Fig. 4: two flat layouts at w = 0.2, m = 4 (phi_f < pi) and m = 2 (phi_f > pi)."""

from __future__ import annotations

import math
from pathlib import Path

import model

from .common import Size, degrees, draw_flat_layout, pyplot, row, write_outputs

W = 0.2
CASES = (4, 2)


def cases(size: Size) -> list[dict]:
    """No runs: the figure is analytic."""
    return []


def make(out: Path, size: Size) -> dict:
    """Draw SI Fig. 4 into ``out`` (``size`` is unused: the figure is analytic)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.6))
    layouts = {}
    for ax, m in zip(axes, CASES, strict=True):
        layouts[m] = draw_flat_layout(ax, W, m)
        sign = "<" if layouts[m]["phi_f"] < math.pi else ">"
        ax.set_title(f"m = {m}: $\\phi_f$ = {degrees(layouts[m]['phi_f']):.1f}° {sign} 180°")
    fig.suptitle(f"Flat layouts at w = {W:g}")
    fig.tight_layout()
    comparison = [
        row("phi_f at m = 4 (deg)", "< 180", degrees(layouts[4]["phi_f"]), "construction valid"),
        row("phi_f at m = 2 (deg)", "> 180", degrees(layouts[2]["phi_f"]),
            "adjacent triangle edges span no triangle: no cone fits"),
        row("m_min(w = 0.2)", 4, model.m_min(W), "smallest m with phi_f < pi, model.m_min"),
    ]
    data = {"w": W, "cases": [{"m": m, "phi_f": layouts[m]["phi_f"], "R_f": layouts[m]["R_f"],
                               "valid": layouts[m]["phi_f"] < math.pi}
                              for m in CASES]}
    return write_outputs(out, "S4", "flat layouts at w = 0.2, m = 4 and m = 2", fig, data,
                         comparison, size)
