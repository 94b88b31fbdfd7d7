"""Work-precision study of the cylinder-rolling test: energy error against h and wall time.

Runs membrane orders P1, P2, P3 (Morley bending) at t = 1e-3 and 1e-4 with
nu = 0, where the exact energy is known, plus the nu = 0.475 mesh convergence of
the anticlastic deviation.  Writes ``docs/img/cylinder_work_precision.png``,
``docs/img/cylinder_shape.png`` and prints Markdown tables.

Run: ``python -m validation.cylinder_study`` (a few minutes on 2 cores).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from annulus.engine.material import Material
from validation.cylinder import CylinderCase, anticlastic_correction, run

MESHES = [(4, 2), (8, 4), (16, 8), (32, 16)]


def study_nu_zero() -> list[dict]:
    """Error of every (t, order, mesh) at nu = 0, where the exact energy is ``B kappa^2 L b/2``."""
    rows = []
    for t in (1e-3, 1e-4):
        for order in (1, 2, 3):
            for nx, ny in MESHES:
                case = CylinderCase(
                    material=Material(nu=0.0, t=t), nx=nx, ny=ny, grading=0.0, membrane_order=order
                )
                try:
                    out = run(case)
                    rows.append(dict(t=t, order=order, nx=nx, ny=ny, h=case.length / nx,
                                     rel_error=abs(out.rel_error), wall_s=out.wall_s,
                                     newton=sum(s.iterations for s in out.solves)))
                except RuntimeError as err:
                    rows.append(dict(t=t, order=order, nx=nx, ny=ny, h=case.length / nx,
                                     rel_error=math.nan, wall_s=math.nan, newton=-1,
                                     failure=str(err)))
    return rows


def study_poisson() -> list[dict]:
    """nu = 0.475 with P3: the anticlastic deviation against the mesh across the width."""
    rows = []
    for ny in (4, 8, 16, 32):
        case = CylinderCase(nx=16, ny=ny)
        out = run(case)
        rows.append(dict(ny=ny, rel_error=out.rel_error, wall_s=out.wall_s,
                         estimate=anticlastic_correction(case)))
    return rows


def plot(rows: list[dict], path: Path) -> None:
    """Error against h and against wall time, one curve per (t, order)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_h, ax_t) = plt.subplots(1, 2, figsize=(10, 4))
    for t in (1e-3, 1e-4):
        for order in (1, 2, 3):
            sel = [r for r in rows if r["t"] == t and r["order"] == order and r["newton"] > 0]
            if not sel:
                continue
            err = np.maximum([r["rel_error"] for r in sel], 1e-16)
            style = dict(marker="o", ls="-" if t == 1e-3 else "--", label=f"P{order}, t={t:g}")
            ax_h.loglog([r["h"] for r in sel], err, **style)
            ax_t.loglog([r["wall_s"] for r in sel], err, **style)
    for ax, xlabel in ((ax_h, "element length h (m)"), (ax_t, "wall time (s)")):
        ax.axhline(1e-4, color="k", lw=0.8, ls=":")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("relative energy error")
        ax.grid(True, which="both", alpha=0.3)
    ax_h.legend(fontsize=8)
    fig.suptitle("Cylinder rolling, nu = 0 (dotted: the paper's Abaqus 1e-4)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_shape(path: Path) -> None:
    """The rolled sheet at nu = 0.475, coloured by deflection."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = run(CylinderCase(nx=16, ny=8))
    space = out.space
    u, w = space.split(out.x)
    mesh = space.mesh
    ub = space.membrane_basis
    nodal_u = np.array([u[ub.nodal_dofs[c]] for c in range(2)])
    nodal_w = w[space.bending_basis.nodal_dofs[0]]
    X = mesh.p + nodal_u
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_trisurf(X[0], X[1], nodal_w, triangles=mesh.t.T, cmap="viridis", linewidth=0.1)
    ax.set_xlabel("x + u_x")
    ax.set_ylabel("y + u_y")
    ax.set_zlabel("w")
    ax.set_title("FvK parabolic cylinder, nu = 0.475")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    """Run both studies, write the figures and print the tables."""
    img = Path(__file__).resolve().parents[1] / "docs" / "img"
    img.mkdir(parents=True, exist_ok=True)
    rows = study_nu_zero()
    plot(rows, img / "cylinder_work_precision.png")
    print("| t | order | nx x ny | h | rel. error | Newton its | wall s |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['t']:g} | P{r['order']} | {r['nx']}x{r['ny']} | {r['h']:.3f} | "
              f"{r['rel_error']:.2e} | {r['newton']} | {r['wall_s']:.2f} |")
    print()
    print("| ny | rel. deviation | estimate -2nu^2/(beta b) | wall s |")
    print("|---|---|---|---|")
    for r in study_poisson():
        print(f"| {r['ny']} | {r['rel_error']:+.4e} | {r['estimate']:+.4e} | {r['wall_s']:.2f} |")
    plot_shape(img / "cylinder_shape.png")


if __name__ == "__main__":
    main()
