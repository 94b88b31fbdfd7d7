"""Regenerate the linear-buckling figures of docs/wavenumber.md.

``python docs/make_wavenumber_figures.py`` writes docs/img/buckling_curve.png (``Delta_c(m)``
for the paper's widths) and docs/img/buckling_modes.png (top views of three modes), and
prints the table of the page.  Importing this module has no side effects; everything
happens in :func:`main` (about a minute on 2 cores).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parent
IMG = DOCS / "img"
#: The paper's widths (SI, FEM simulation details).
WIDTHS = (0.2, 0.33, 0.67, 1.0, 1.67)
MODES = range(2, 61)


def curves():
    """``{w: [BucklingMode, ...]}`` over :data:`MODES` at the paper's material, t = 2.67e-3."""
    from annulus.engine.material import Material
    from annulus.scenes import buckling

    material = Material(t=2.67e-3)
    return material, {w: buckling.curve(w, material, MODES, n_r=10) for w in WIDTHS}


def plot_curves(material, data, path: Path) -> None:
    """``lambda = Y' Delta_c / B = 12 Delta_c / t^2`` against m, log-log, and its asymptote."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    from annulus.scenes.buckling import lame_closed_form

    scale = 12.0 / material.t**2
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for w, modes in data.items():
        m = np.array([b.m for b in modes])
        lines = ax.loglog(m, scale * np.array([b.delta_c for b in modes]), "o-", ms=2.5,
                          label=f"w = {w:g}")
        R = 1.0 + w
        edge = abs(lame_closed_form(R, w, material.nu, 1.0)["N_tt"])
        ax.loglog(m, (m / R) ** 2 / edge, ":", color=lines[0].get_color(), lw=1)
    ax.set_xlabel("wavenumber m")
    ax.set_ylabel(r"$\lambda = 12\,\Delta_c / t^2$")
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xticks([2, 5, 10, 20, 50])
    ax.set_title(r"flat inner-Lamé state: critical contraction ($\nu$ = 0.475)"
                 "\n" r"dotted: $(m/R)^2 / |\hat N_{\theta\theta}(R)|$ (outer-rim hoop stress)",
                 fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_modes(material, path: Path) -> None:
    """Top views of the modes m = 2, 12, 40 at w = 1."""
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    from annulus.scenes import buckling

    modes = buckling.curve(1.0, material, (2, 12, 40), n_r=10)
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.6))
    for ax, mode in zip(axes, modes, strict=True):
        points, triangles, w = buckling.display_mesh(mode, per_wavelength=8)
        ax.tripcolor(Triangulation(points[0], points[1], triangles.T), w, cmap="RdBu_r",
                     shading="gouraud", vmin=-1, vmax=1, rasterized=True)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(f"m = {mode.m}, $\\Delta_c$ = {mode.delta_c:.3g}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    from annulus.scenes.buckling import tilt_curvature

    material, data = curves()
    plot_curves(material, data, IMG / "buckling_curve.png")
    plot_modes(material, IMG / "buckling_modes.png")
    scale = 12.0 / material.t**2
    print("| w | critical m | λ(2) | λ(5) | λ(12) | λ(25) | λ(60) | tilt ∫N̂_xx dA / Y' |")
    print("|---|---|---|---|---|---|---|---|")
    modulus = material.Y / (1 - material.nu**2)
    for w, modes in data.items():
        by_m = {b.m: scale * b.delta_c for b in modes}
        critical = min(modes, key=lambda b: b.delta_c).m
        row = " | ".join(f"{by_m[m]:.4g}" for m in (2, 5, 12, 25, 60))
        print(f"| {w:g} | {critical} | {row} | {tilt_curvature(w, material) / modulus:.4f} |")


if __name__ == "__main__":
    main()
