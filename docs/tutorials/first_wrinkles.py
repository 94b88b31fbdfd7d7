"""Tutorial: wrinkle a small annulus from Python and compare it with the cone-triangle model.

Run ``python docs/tutorials/first_wrinkles.py`` (about 10 s); it prints a table and
writes ``first_wrinkles.png``.  Importing this file does nothing: the work is in
functions, which ``tests/test_tutorials.py`` runs with assertions.

The steps are the ones ``annulus run`` takes, spelled out:

1. a :class:`annulus.scenes.scene.Scene` holds every input (SI units, lengths in inner radii);
2. :class:`annulus.scenes.scene.InnerLame` builds the mesh, the FvK problem with the stress-free
   imperfection ``w0``, and the inner-rim boundary conditions at any contraction Delta;
3. :meth:`annulus.scenes.scene.InnerLame.follow` follows the branch of minima from Delta = 0
   (:func:`annulus.solve.continuation.follow` with the scene's step and tolerance settings);
4. :func:`annulus.observe.measurements.measure` turns a state into the paper's observables,
   with :func:`model.predictions` beside them.
"""

from __future__ import annotations

import numpy as np

import model
from annulus.observe.measurements import deformed_points, measure
from annulus.scenes import InnerLame, Scene


def wrinkle(delta_max: float = 0.1, mode: int = 8) -> tuple[InnerLame, list[dict], np.ndarray]:
    """Contract a narrow annulus (w = 0.5, t = 2.67e-3) with a mode-``mode`` imperfection.

    A one-wavelength sector (cyclic symmetry) keeps it small: 12 elements per wavelength.
    Returns the discretized scene, one measurement record per accepted step, and the
    final state vector.
    """
    scene = Scene(w=0.5, t=2.67e-3, imperfection=f"mode {mode}", amplitude=5.0,
                  elements_per_wavelength=12, sector=1, delta_max=delta_max)
    setup = InnerLame(scene)
    steps = setup.follow()
    records = [measure(setup, step.x, step.load) for step in steps]
    return setup, records, steps[-1].x


def table(records: list[dict]) -> str:
    """Slopes and energy against the model, one line per step."""
    lines = ["  Delta   m  alpha_in (FvK model)  alpha_out (model)   outer energy J"]
    for r in records:
        fvk = model.alpha_in_fvk(r["delta"])
        cone = model.alpha_out(r["delta"], 0.5)
        outer = r["energy"]["bending_outer"] + r["energy"]["stretching_outer"]
        lines.append(f"{r['delta']:7.4f} {r['m']:3d}  {r['alpha_in']:.4f} ({fvk:.4f})"
                     f"       {r['alpha_out']:.4f} ({cone:.4f})      {outer:.3e}")
    return "\n".join(lines)


def plot(setup: InnerLame, records: list[dict], x: np.ndarray, path: str) -> None:
    """Height map of the final state, and the slopes against Delta."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = deformed_points(setup, x)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    image = left.tripcolor(points[0], points[1], setup.mesh.t.T, points[2], shading="gouraud",
                           cmap="coolwarm")
    left.set_aspect("equal")
    left.set_title("one wavelength, top view")
    fig.colorbar(image, ax=left, label="w (m)")
    delta = np.array([r["delta"] for r in records])
    right.plot(delta, np.degrees([r["alpha_in"] for r in records]), "o", label="alpha_in")
    right.plot(delta, np.degrees(model.alpha_in_fvk(delta)), "-", label="FvK isometry")
    right.plot(delta, np.degrees([r["alpha_out"] for r in records]), "s", label="alpha_out")
    right.plot(delta, np.degrees(model.alpha_out(delta, 0.5)), "--", label="cone model")
    right.set_xlabel("Delta")
    right.set_ylabel("degrees")
    right.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Run the tutorial: print the table and write the figure."""
    setup, records, x = wrinkle()
    print(table(records))
    plot(setup, records, x, "first_wrinkles.png")


if __name__ == "__main__":
    main()
