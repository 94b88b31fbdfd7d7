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
from .observe import validity
from .observe.measurements import deformed_points, measure, nodal_fields
from .scenes import InnerLame, Scene
from .scenes.symmetry import rotate_copies
from .solve.continuation import PathFailure, PathState, Step


def _step_record(step: Step, measured: dict, copies: int) -> dict:
    """One step's record; ``copies`` scales a sector's energy to the full annulus."""
    return {
        **measured,
        "converged": step.solve.converged,
        "stable": step.stable,
        "negative_eigenvalues": step.solve.negative_eigenvalues,
        "newton_iterations": step.solve.iterations,
        "cutbacks": step.cutbacks,
        "saddle_escapes": step.saddle_escapes,
        "snap": step.snap,
        "marginal": step.marginal,
        "energy_total": copies * step.solve.energy,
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
    dx = setup.space.bending_basis.dx
    area = dx.sum(axis=1)
    eps = (setup.problem.fields(x).eps * dx).sum(axis=-1) / area  # quadrature-weighted mean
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
        If ``folder`` holds no checkpoint, a damaged one (truncated, not written by
        ``annulus run``, inconsistent), or the run is already complete.
    """
    path_npz = Path(folder) / "state.npz"
    if not path_npz.is_file():
        raise ValueError(f"{folder} holds no readable checkpoint (no state.npz): nothing to resume")
    try:
        with np.load(path_npz) as data:
            record = json.loads(str(data["record"]))
            states = [np.asarray(s, dtype=float) for s in data["states"]]
            path = PathState(states, [float(v) for v in data["loads"]],
                             float(data["increment"]),
                             data["factor_state"] if "factor_state" in data else None)
        if not isinstance(record, dict) or not {"params", "steps", "timing"} <= set(record):
            raise ValueError("its record lacks params, steps or timing")
        if not states or len(states) != len(path.loads) or len({s.shape for s in states}) != 1:
            raise ValueError("its states and loads do not match")
    except Exception as err:  # zipfile, pickle, json and numpy each raise their own kinds
        raise ValueError(
            f"{path_npz} is not a readable checkpoint (truncated, or not written by annulus run): "
            f"{type(err).__name__}: {err}".rstrip(": ")
        ) from None
    try:
        status = json.loads((Path(folder) / "result.json").read_text()).get("status")
    except (OSError, ValueError, AttributeError):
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

    The folder is created (and, with ``overwrite``, cleared of a previous run's files,
    :data:`annulus.io.RUN_FILES`) only when the first step is accepted or the run fails,
    so a run stopped before its first step leaves nothing behind and loses nothing.

    Parameters
    ----------
    scene : Scene
        The inputs.
    folder : Path
        Result folder; refused if it holds another run, unless ``overwrite`` or ``resume``.
    overwrite : bool
        Replace a previous run in ``folder``.
    progress : callable, optional
        Called with each accepted step and its measurements.
    resume : tuple, optional
        ``load_checkpoint(folder)``: continue that run from its last accepted step.

    Returns
    -------
    dict
        The final ``result.json`` record; its ``status`` is ``complete`` or ``failed``, and
        ``warnings`` lists where the results leave their range of validity
        (:mod:`annulus.observe.validity`).  On KeyboardInterrupt the record is saved as
        ``interrupted`` with the fields and plots of the last accepted step, and the
        exception re-raised.
    """
    tic = time.perf_counter()
    folder = io.check_folder(folder, overwrite or resume is not None)
    setup = InnerLame(scene)
    if resume is None:
        record = {"schema": io.SCHEMA, "status": "running", "reason": "",
                  "params": scene.to_dict(), "steps": [], "snaps": [], "warnings": [],
                  "timing": {"wall_s": 0.0}}
        start = None
    else:
        record, start = resume
        record["status"], record["reason"] = "running", ""
    previous_wall = record["timing"]["wall_s"]
    last = {"x": None if start is None else start.states[-1]}

    def open_folder() -> None:
        if resume is None and not last.get("opened"):
            io.prepare_folder(folder, overwrite)
            last["opened"] = True

    def on_step(step: Step) -> None:
        measured = measure(setup, step.x, step.load)
        record["steps"].append(_step_record(step, measured, setup.copies))
        last.update(x=step.x, path=step.path)
        record["timing"]["wall_s"] = previous_wall + time.perf_counter() - tic
        open_folder()
        _save_checkpoint(folder, record, step.path)
        if progress is not None:
            progress(step, measured)

    try:
        setup.follow(on_step, start)
        record["status"] = "complete"
    except PathFailure as failure:
        record["status"], record["reason"] = "failed", str(failure)
        open_folder()
    except MemoryError:
        # The factorization's fill is the usual culprit; the accepted steps stay resumable.
        record["status"] = "failed"
        record["reason"] = (f"out of memory after {len(record['steps'])} accepted steps; "
                            f"a coarser mesh or a sector needs less; continue with: "
                            f"annulus run --resume {folder}")
        open_folder()
    except KeyboardInterrupt:
        if last["x"] is None:
            raise  # nothing accepted, nothing written
        record["status"] = "interrupted"
        record["reason"] = f"interrupted; continue with: annulus run --resume {folder}"
        if "path" in last:  # the checkpoint may lag the record if the stop came mid-write
            open_folder()
            _save_checkpoint(folder, record, last["path"])
        record["timing"]["wall_s"] = previous_wall
        _finish(setup, record, folder, last["x"], tic)
        raise
    record["timing"]["wall_s"] = previous_wall
    return _finish(setup, record, folder, last["x"], tic)


def _finish(setup: InnerLame, record: dict, folder: Path, x: np.ndarray | None,
            tic: float) -> dict:
    """Snaps, validity warnings, ``result.json``, then the fields and plots of state ``x``.

    ``result.json`` is written before the plots, so a second interruption while plotting
    loses no record; it is rewritten with the final wall time afterwards.
    """
    record["snaps"] = _snaps(record["steps"])
    record["warnings"] = validity.warnings(setup.scene, record["steps"])
    wall = record["timing"]["wall_s"]
    record["timing"]["wall_s"] = wall + time.perf_counter() - tic
    io.write_json(folder / "result.json", record)
    if x is not None:
        save_fields(setup, x, folder, "final")
        _figures(setup, x, record, folder)
        record["timing"]["wall_s"] = wall + time.perf_counter() - tic
        io.write_json(folder / "result.json", record)
    return record


def full_annulus(setup: InnerLame, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(3, n)`` and triangles of the whole annulus; a sector is rotated into place."""
    n = points.shape[1]
    triangles = np.hstack([setup.mesh.t + k * n for k in range(setup.copies)])
    return rotate_copies(points, setup.copies), triangles


def _figures(setup: InnerLame, x: np.ndarray, record: dict, folder: Path) -> None:
    points, triangles = full_annulus(setup, deformed_points(setup, x))
    last = record["steps"][-1]
    scene = setup.scene
    title = f"w = {scene.w:g}, t = {scene.t:g}, $\\Delta$ = {last['delta']:.3g}, m = {last['m']}"
    plots.shape_3d(points, triangles, folder / "shape.png", title)
    plots.top_view(points, triangles, folder / "top.png", title)
    plots.energy_curves(record["steps"], folder / "energy.png")
    plots.slope_curves(record["steps"], setup.scene.w, folder / "slopes.png")
