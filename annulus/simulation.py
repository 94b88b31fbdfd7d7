"""Run an inner-Lamé scene end to end: path following, measurements, results, plots.

:func:`run_scene` is what ``annulus run`` calls.  After every accepted step it
measures the state and rewrites ``result.json`` (status ``running``) and the state
file atomically, so an interrupted or failed run keeps everything computed so
far and says that it is not complete.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import io, plots
from .continuation import PathFailure, PathOptions, Step, follow
from .measurements import deformed_points, measure, nodal_fields
from .scene import InnerLame, Scene
from .solver import NewtonOptions


def _step_record(step: Step, measured: dict) -> dict:
    return {
        **measured,
        "converged": step.solve.converged,
        "stable": step.stable,
        "negative_eigenvalues": step.solve.negative_eigenvalues,
        "newton_iterations": step.solve.iterations,
        "cutbacks": step.cutbacks,
        "saddle_escapes": step.saddle_escapes,
        "snap": step.snap,
        "energy_total": step.solve.energy,
    }


def _snaps(records: list[dict]) -> list[dict]:
    """Snaps and saddle escapes with the energy and wavenumber before and after."""
    out = []
    for before, after in zip(records[:-1], records[1:], strict=True):
        if after["snap"]:
            out.append({
                "delta": after["delta"],
                "energy_before": before["energy_total"],
                "energy_after": after["energy_total"],
                "m_before": before["m"],
                "m_after": after["m"],
            })
    return out


def save_fields(setup: InnerLame, x: np.ndarray, folder: Path, name: str) -> None:
    """Write ``name.vtu`` (ParaView) and ``name.npz`` (reload) for state ``x``."""
    u, w = nodal_fields(setup, x)
    energies = setup.problem.element_energies(x)
    area = setup.space.bending_basis.dx.sum(axis=1)
    eps = setup.problem.fields(x).eps.mean(axis=-1)
    points = np.vstack([setup.mesh.p, np.zeros(setup.mesh.p.shape[1])])
    io.write_vtu(
        folder / f"{name}.vtu", points, setup.mesh.t,
        displacement=np.vstack([u, w]).T, w=w,
        cell_strain=np.stack([eps[0, 0], eps[1, 1], eps[0, 1]], axis=1),
        cell_bending_density=energies["bending"] / area,
        cell_stretching_density=energies["stretching"] / area,
    )
    io.write_npz(folder / f"{name}.npz", x=x, w0=setup.w0, points=setup.mesh.p,
                 triangles=setup.mesh.t)


def run_scene(
    scene: Scene,
    folder: Path,
    overwrite: bool = False,
    progress: Callable[[Step, dict], None] | None = None,
) -> dict:
    """Run ``scene`` and write its results into ``folder``.

    Returns
    -------
    dict
        The final ``result.json`` record; its ``status`` is ``complete`` or ``failed``.
    """
    tic = time.perf_counter()
    folder = io.prepare_folder(folder, overwrite)
    setup = InnerLame(scene)
    record = {"schema": io.SCHEMA, "status": "running", "reason": "", "params": scene.to_dict(),
              "steps": [], "snaps": [], "timing": {"wall_s": 0.0}}

    def on_step(step: Step) -> None:
        measured = measure(setup, step.x, step.load)
        record["steps"].append(_step_record(step, measured))
        record["timing"]["wall_s"] = time.perf_counter() - tic
        io.write_npz(folder / "state.npz", x=step.x, delta=step.load)
        io.write_json(folder / "result.json", record)
        if progress is not None:
            progress(step, measured)

    options = PathOptions(first_step=scene.first_step, max_step=scene.max_step,
                          escape_amplitude=scene.t)
    newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
    try:
        steps = follow(setup.problem, setup.constraint, scene.delta_max,
                       setup.reference_state(), options, newton, on_step)
        record["status"] = "complete"
        final = steps[-1].x
    except PathFailure as failure:
        record["status"], record["reason"] = "failed", str(failure)
        final = failure.steps[-1].x if failure.steps else None
    except KeyboardInterrupt:
        record["status"] = "interrupted"
        record["reason"] = "interrupted by the user; the last accepted step is in state.npz"
        record["timing"]["wall_s"] = time.perf_counter() - tic
        io.write_json(folder / "result.json", record)
        raise
    record["snaps"] = _snaps(record["steps"])
    if final is not None:
        save_fields(setup, final, folder, "final")
        _figures(setup, final, record, folder)
    record["timing"]["wall_s"] = time.perf_counter() - tic
    io.write_json(folder / "result.json", record)
    return record


def _figures(setup: InnerLame, x: np.ndarray, record: dict, folder: Path) -> None:
    points = deformed_points(setup, x)
    last = record["steps"][-1]
    scene = setup.scene
    title = f"w = {scene.w:g}, t = {scene.t:g}, Delta = {last['delta']:.3g}, m = {last['m']}"
    plots.shape_3d(points, setup.mesh.t, folder / "shape.png", title)
    plots.top_view(points, setup.mesh.t, folder / "top.png", title)
    plots.energy_curves(record["steps"], folder / "energy.png")
    plots.slope_curves(record["steps"], setup.scene.w, folder / "slopes.png")
