"""Figures of a run (matplotlib, Agg backend): shape, top view, energy and slopes against Delta.

Plotting happens only inside these functions, so importing the module has no side
effects.  Angles are shown in degrees; data stay in radians.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import model


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _height_norm(points: np.ndarray):
    """One symmetric colour range for the heights, shared by the 3-D and the top view."""
    from matplotlib.colors import Normalize

    top = max(float(np.abs(points[2]).max()), 1e-12)
    return Normalize(vmin=-top, vmax=top)


def shape_3d(points: np.ndarray, triangles: np.ndarray, path: Path, title: str) -> None:
    """The wrinkled annulus in 3-D, coloured by height (like the paper's Fig. 1c).

    The vertical axis is scaled to the height range, so heights are exaggerated when
    the wrinkles are shallow; the colour bar gives the true heights, on the same colour
    range as :func:`top_view`.
    """
    plt = _pyplot()
    from matplotlib.ticker import MaxNLocator

    norm = _height_norm(points)
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    surface = ax.plot_trisurf(points[0], points[1], points[2], triangles=triangles.T,
                              cmap="coolwarm", norm=norm, linewidth=0.0, antialiased=False)
    extent = np.abs(points[:2]).max()
    height = 1.2 * norm.vmax
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_zlim(-height, height)
    ax.set_box_aspect((1, 1, 0.35))
    # The flattened z axis has room for three labels only.
    ax.zaxis.set_major_locator(MaxNLocator(nbins=2, symmetric=True))
    ax.zaxis.set_major_formatter(lambda value, _: f"{value:.2g}")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.view_init(elev=35, azim=-60)
    fig.colorbar(surface, ax=ax, shrink=0.6, pad=0.12, label="height w (m)")
    ax.set_title(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def top_view(points: np.ndarray, triangles: np.ndarray, path: Path, title: str) -> None:
    """Top view of the deformed annulus, coloured by height (colour range of :func:`shape_3d`)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 6))
    image = ax.tripcolor(points[0], points[1], triangles.T, points[2], shading="gouraud",
                         cmap="coolwarm", norm=_height_norm(points))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.colorbar(image, ax=ax, shrink=0.8, label="height w (m)")
    ax.set_title(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _series(steps: list[dict], key: str, sub: str | None = None) -> np.ndarray:
    values = []
    for step in steps:
        value = step.get(key) if sub is None else (step.get(key) or {}).get(sub)
        values.append(np.nan if value is None else value)
    return np.array(values, dtype=float)


def energy_curves(steps: list[dict], path: Path) -> None:
    """Outer-region energy against Delta with the model curves (like the paper's Fig. 5).

    Where the scallop-corrected cone does not exist (``scallop = 0``, Delta below
    ``delta_scallop``) the model falls back to the exact isometric cone, whose energy
    does not join the scalloped curve: that part is drawn dotted and the switch marked.
    """
    plt = _pyplot()
    delta = _series(steps, "delta")
    bend = np.array([s["energy"]["bending_outer"] for s in steps])
    stretch = np.array([s["energy"]["stretching_outer"] for s in steps])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(delta, bend + stretch, "o-", ms=3, label="simulated")
    ax.plot(delta, stretch, ".-", ms=2, label="its stretching part")
    model_u = _series(steps, "model", "U_bend")
    scalloped = _series(steps, "model", "scallop") == 1
    ax.plot(delta, np.where(scalloped, model_u, np.nan), "C2x-", ms=4,
            label="cone model (measured m)")
    if np.any(~scalloped & np.isfinite(model_u)):
        ax.plot(delta, np.where(scalloped, np.nan, model_u), "C2x:", ms=4,
                label=r"exact isometric cone ($\chi$-corrected cone absent)")
        switch = np.nanmax(_series(steps, "model", "delta_scallop"))
        if np.isfinite(switch) and switch <= np.nanmax(delta):
            ax.axvline(switch, color="C2", lw=0.8, ls="--")
    ax.plot(delta, _series(steps, "model", "U_kappa_measured"), "C4--",
            label="from simulated rim curvature")
    ax.set_xlabel(r"$\Delta$")
    ax.set_ylabel("energy (J)")
    ax.set_title(r"outer region, $r - 1 \geq w/4$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def slope_curves(steps: list[dict], width: float, path: Path) -> None:
    """Slope angles at the rims against Delta/r with the model (like the paper's Fig. 4c)."""
    plt = _pyplot()
    delta = _series(steps, "delta")
    grid = np.linspace(1e-4, max(delta.max(), 1e-3), 200)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.errorbar(delta, np.degrees(_series(steps, "alpha_in")),
                yerr=np.degrees(_series(steps, "alpha_in_std")), fmt="o", ms=3, color="C3",
                label=r"$\alpha_{\rm in}$ simulated ($r = 1$)")
    r_out = 1.0 + width
    ax.errorbar(delta / r_out, np.degrees(_series(steps, "alpha_out")),
                yerr=np.degrees(_series(steps, "alpha_out_std")), fmt="s", ms=3, color="k",
                label=r"$\alpha_{\rm out}$ simulated ($r = 1 + w$)")
    ax.plot(grid, np.degrees(model.alpha_in(grid)), "C3-",
            label=r"$\alpha_{\rm in}$, $\cos\alpha = 1 - \Delta$")
    ax.plot(grid, np.degrees(model.alpha_in_fvk(grid)), "C3--",
            label=r"$\alpha_{\rm in}$, FvK isometry")
    ax.plot(grid / r_out, np.degrees(model.alpha_out(grid, width)), "k-",
            label=r"$\alpha_{\rm out}$, cone model")
    ax.set_xlabel(r"$\Delta / r$")
    ax.set_ylabel("slope angle (degrees)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
