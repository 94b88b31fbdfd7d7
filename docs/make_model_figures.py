"""Regenerate the figures of docs/model.md: ``python docs/make_model_figures.py``.

Writes docs/img/model_flat.png, model_surface.png and model_predictions.png. Importing this
module has no side effects; everything happens in :func:`main`.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parent
IMG = DOCS / "img"
BLUE, RED = "#4a78c2", "#d2553f"


def _model():
    # The repository root may not be installed; make `model` importable when run as a script.
    root = str(DOCS.parent)
    if root not in sys.path:
        sys.path.insert(0, root)
    import model

    return model


def plot_flat(path: Path) -> None:
    """Flat layouts (Fig. 2b, SI Fig. 4): triangles coloured, bridging sectors light."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    model = _model()
    cases = [(1.0, 6), (0.2, 4)]
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.6))
    for ax, (w, m) in zip(axes, cases, strict=True):
        s = model.surface(0.0, w, m, resolution=10)
        polys = s.flat_points[s.triangles]
        tri = s.labels == model.ConeTriangleSurface.TRIANGLE
        colors = np.where(tri, BLUE, "#f3e3cf")
        ax.add_collection(PolyCollection(polys, facecolors=colors, edgecolors="none"))
        t = np.linspace(0, 2 * np.pi, 400)
        ax.plot(np.cos(t), np.sin(t), "k:", lw=0.8, label="r = 1")
        ax.plot((1 + w) * np.cos(t), (1 + w) * np.sin(t), "k--", lw=0.8, label="r = 1 + w")
        g = model.flat_geometry(w, m)
        ax.set_title(
            f"w = {w:g}, m = {m}: $\\phi_f$ = {np.degrees(g.phi_f):.1f}°, "
            f"$\\chi$ = {model.chi(w, m):.3f}",
            fontsize=10,
        )
        ax.set_aspect("equal")
        lim = 1.05 * (1 + w)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_xticks([])
        ax.set_yticks([])
    axes[0].legend(loc="lower left", fontsize=8, frameon=False)
    fig.suptitle("Flat cone-triangle construction (triangles blue, sectors light)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_surface(path: Path, delta: float = 0.2, w: float = 1.0, m: int = 12) -> None:
    """3-D surface (Fig. 1d): triangles blue, cones red."""
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    model = _model()
    s = model.surface(delta, w, m, resolution=10)
    tri = s.labels == model.ConeTriangleSurface.TRIANGLE
    fig = plt.figure(figsize=(8, 6))
    ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(
        Poly3DCollection(
            s.points[s.triangles],
            facecolors=np.where(tri, BLUE, RED),
            edgecolors=np.where(tri, BLUE, RED),
            linewidths=0.2,
            shade=True,
        )
    )
    r = 1 + w
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_zlim(-r / 2, r / 2)
    ax.set_box_aspect((1, 1, 0.5))
    ax.view_init(elev=35, azim=-60)
    ax.set_axis_off()
    ax.set_title(f"Cone-triangle surface, $\\Delta$ = {delta:g}, w = {w:g}, m = {m}")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_predictions(path: Path, w: float = 1.0, m: int = 25) -> None:
    """Slopes, conical strain, cone radius and energy vs contraction (Figs. 4c, 5, SI Fig. 2)."""
    import matplotlib.pyplot as plt

    model = _model()
    d = np.linspace(0.005, 0.3, 120)
    fig, ax = plt.subplots(2, 2, figsize=(9, 7))
    a = ax[0, 0]
    a.plot(d, np.degrees(model.alpha_in(d)), "r", label=r"$\alpha_{\rm in}$ (Eq. alphaIn)")
    a.plot(d, np.degrees(model.alpha_in_fvk(d)), "r--", label=r"$\alpha_{\rm in}$ FvK")
    a.plot(d, np.degrees(model.alpha_out(d, w)), "k", label=r"$\alpha_{\rm out}$ (Eq. alphaOut)")
    a.plot(d, np.degrees(model.cone(d, w, m).alpha_out), "k:", label=r"cone $\phi_c/4$")
    a.set_ylabel("slope angle (deg)")
    a.legend(fontsize=8)
    a = ax[0, 1]
    for ww in (0.33, 1.0, 1.67):
        (line,) = a.plot(d, model.cone_strain(d, ww, m), label=f"w = {ww:g}")
        a.plot(d, model.cone_strain(d, ww, m, approx=True), ":", color=line.get_color())
    a.set_ylabel(r"$\epsilon_{\rm cone}$ (dotted: $-\Delta/(1+w)$)")
    a.legend(fontsize=8)
    a = ax[1, 0]
    a.plot(d, model.cone(d, w, m).rho_c, "k", label=r"$\rho_c$ (SI construction, $\chi$)")
    a.plot(d, model.rho_c_approx(d, w, m), "k--", label=r"Eq. rhoc")
    a.axhline(np.pi * w / (2 * m), color="grey", ls=":", label=r"$\pi w/2m$")
    a.set_ylabel(r"$\rho_c$ (inner radii)")
    a.set_yscale("log")
    a.legend(fontsize=8)
    a = ax[1, 1]
    B = model.predictions(0.2, w, m, t=6.67e-4)["B"]
    a.plot(d, model.bending_energy(d, w, m, B), "k", label="exact (Eq. SI_UbendCone)")
    a.plot(d, model.bending_energy(d, w, m, B, exact=False), "k--", label="small angle")
    a.set_ylabel("U (J, inner radius 1 m)")
    a.legend(fontsize=8)
    for a in ax.flat:
        a.set_xlabel(r"$\Delta$")
    fig.suptitle(f"Model predictions, w = {w:g}, m = {m}, t = 6.67e-4")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Write all model figures into docs/img/."""
    import matplotlib

    matplotlib.use("Agg")
    IMG.mkdir(exist_ok=True)
    plot_flat(IMG / "model_flat.png")
    plot_surface(IMG / "model_surface.png")
    plot_predictions(IMG / "model_predictions.png")


if __name__ == "__main__":
    main()
