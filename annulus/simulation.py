"""Run an inner-Lamé scene end to end: path following, measurements, results, plots.

:func:`run_scene` is what ``annulus run`` calls.  After every accepted step it
measures the state and rewrites the checkpoint ``state.npz`` and ``result.json``
(status ``running``) atomically, so an interrupted or failed run keeps everything
computed so far, says that it is not complete, and can be resumed.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import io, plots
from .observe.measurements import deformed_points, measure, nodal_fields
from .scenes import InnerLame, Scene
from .solve.continuation import PathFailure, PathState, Step


def _step_record(step: Step, measured: dict) -> dict:
    return {
        **measured,
        "converged": step.solve.converged,
        "stable": step.stable,
        "negative_eigenvalues": step.solve.negative_eigenvalues,
        "newton_iterations": step.solve.iterations,
        "cutbacks": step.cutbacks,
        "negative_curvature_steps": step.solve.negative_curvature_steps,
        "factorizations": step.factorizations,
        "snap": step.snap,
        "energy_total": step.solve.energy,
        "energy_before": step.energy_before if step.snap else None,
    }


def _snaps(records: list[dict]) -> list[dict]:
    """Snaps with the energy (old branch and new, both at the snap load) and wavenumber."""
    out = []
    for i, after in enumerate(records):
        if after["snap"]:
            out.append({
                "delta": after["delta"],
                "energy_before": after["energy_before"],
                "energy_after": after["energy_total"],
                "m_before": records[i - 1]["m"] if i else None,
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


def _save_checkpoint(folder: Path, record: dict, path: PathState) -> None:
    """Write the path state together with the record, then the record alone.

    ``state.npz`` is the authoritative checkpoint: it holds the record of every
    accepted step with the state needed to continue, in one atomic file.  If the
    process dies between the two writes, ``result.json`` lags one step behind but is
    itself complete and marked ``running``.
    """
    extra = {} if path.factor_state is None else {"factor_state": path.factor_state}
    io.write_npz(folder / "state.npz", states=np.array(path.states), loads=np.array(path.loads),
                 increment=np.array(path.increment), record=np.array(json.dumps(record)),
                 **extra)
    io.write_json(folder / "result.json", record)


def load_checkpoint(folder: Path) -> tuple[dict, PathState]:
    """The record and path state of an interrupted run.

    Raises
    ------
    ValueError
        If ``folder`` holds no readable checkpoint, or the run is already complete.
    """
    try:
        with np.load(Path(folder) / "state.npz") as data:
            record = json.loads(str(data["record"]))
            path = PathState(list(data["states"]), [float(v) for v in data["loads"]],
                             float(data["increment"]),
                             data["factor_state"] if "factor_state" in data else None)
    except (OSError, KeyError, ValueError) as err:
        raise ValueError(f"{folder} holds no readable checkpoint (state.npz): {err}") from None
    try:
        status = json.loads((Path(folder) / "result.json").read_text()).get("status")
    except (OSError, ValueError):
        status = record.get("status")
    if status == "complete":
        raise ValueError(f"the run in {folder} is already complete")
    return record, path


def run_scene(
    scene: Scene,
    folder: Path,
    overwrite: bool = False,
    progress: Callable[[Step, dict], None] | None = None,
    resume: tuple[dict, PathState] | None = None,
) -> dict:
    """Run ``scene`` and write its results into ``folder``.

    Parameters
    ----------
    scene : Scene
        The inputs.
    folder : Path
        Result folder; refused if it holds another run, unless ``overwrite`` or ``resume``.
    progress : callable, optional
        Called with each accepted step and its measurements.
    resume : tuple, optional
        ``load_checkpoint(folder)``: continue that run from its last accepted step.

    Returns
    -------
    dict
        The final ``result.json`` record; its ``status`` is ``complete`` or ``failed``.
        On Ctrl-C the record is saved as ``interrupted`` and KeyboardInterrupt re-raised.
    """
    tic = time.perf_counter()
    folder = io.prepare_folder(folder, overwrite or resume is not None)
    setup = InnerLame(scene)
    if resume is None:
        record = {"schema": io.SCHEMA, "status": "running", "reason": "",
                  "params": scene.to_dict(), "steps": [], "snaps": [], "timing": {"wall_s": 0.0}}
        start = None
    else:
        record, start = resume
        record["status"], record["reason"] = "running", ""
    previous_wall = record["timing"]["wall_s"]

    def on_step(step: Step) -> None:
        measured = measure(setup, step.x, step.load)
        record["steps"].append(_step_record(step, measured))
        record["timing"]["wall_s"] = previous_wall + time.perf_counter() - tic
        _save_checkpoint(folder, record, step.path)
        if progress is not None:
            progress(step, measured)

    try:
        steps = setup.follow(on_step, start)
        record["status"] = "complete"
        final = steps[-1].x if steps else start.states[-1]
    except PathFailure as failure:
        record["status"], record["reason"] = "failed", str(failure)
        final = failure.steps[-1].x if failure.steps else None
    except KeyboardInterrupt:
        record["status"] = "interrupted"
        record["reason"] = f"interrupted; continue with: annulus run --resume {folder}"
        record["timing"]["wall_s"] = previous_wall + time.perf_counter() - tic
        io.write_json(folder / "result.json", record)
        raise
    record["snaps"] = _snaps(record["steps"])
    if final is not None:
        save_fields(setup, final, folder, "final")
        _figures(setup, final, record, folder)
    record["timing"]["wall_s"] = previous_wall + time.perf_counter() - tic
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
