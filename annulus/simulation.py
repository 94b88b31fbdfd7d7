"""Run a scene end to end: path following or dynamics, measurements, results, plots.

:func:`run_scene` is what ``annulus run`` calls; :func:`run_dynamic` runs the dynamic
protocol.  Both keep their record in a :class:`RunRecord`: after every accepted step it
measures the state and rewrites the checkpoint ``state.npz`` and ``result.json``
(status ``running``) atomically, so an interrupted or failed run keeps everything
computed so far, says that it is not complete, and can be resumed.
"""

from __future__ import annotations

import json
import resource
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from . import io, plots
from .engine.inertia import mass_matrix
from .observe import observables as obs
from .observe import validity
from .observe.measurements import (
    deformed_points,
    is_exact,
    measure,
    nodal_fields,
    reference_heights,
    strain_field,
)
from .observe.wrinkled_zone import measure_lame
from .scenes import InnerLame, Scene, discretize
from .scenes.symmetry import rotate_copies
from .solve.continuation import PathFailure, PathOptions, PathState, Step
from .solve.dynamics import (
    SCHEMES,
    DynamicsFailure,
    DynamicState,
    DynamicStep,
    IncrementalPotential,
    TimeStepOptions,
    initial_state,
    integrate,
    smooth_step,
    smooth_step_inverse,
)
from .solve.minimizer import NewtonOptions, minimize


def _step_record(step: Step, measured: dict, copies: int) -> dict:
    """One step's record; ``copies`` scales a sector's energy to the full annulus."""
    return {
        **measured,
        "converged": step.solve.converged,
        "stable": step.stable,
        "negative_eigenvalues": step.solve.negative_eigenvalues,
        "newton_iterations": step.solve.iterations,
        "cutbacks": step.cutbacks,
        "negative_curvature_steps": step.solve.negative_curvature_steps,
        "factorizations": step.factorizations,
        "krylov_iterations": step.krylov_iterations,
        "snap": step.snap,
        "energy_total": copies * step.solve.energy,
        "energy_before": copies * step.energy_before if step.snap else None,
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
    eps, dx = strain_field(setup, x)  # FvK's strain, or the Green strain in exact mode
    area = dx.sum(axis=1)
    eps = (eps * dx).sum(axis=-1) / area  # quadrature-weighted mean
    points = np.vstack([setup.mesh.p, np.zeros(setup.mesh.p.shape[1])])
    io.write_vtu(
        folder / f"{name}.vtu", points, setup.mesh.t,
        displacement=np.vstack([u, w]).T, w=w,
        cell_strain=np.stack([eps[0, 0], eps[1, 1], eps[0, 1]], axis=1),
        cell_bending_density=energies["bending"] / area,
        cell_stretching_density=energies["stretching"] / area,
    )
    # exact mode: w0 is the reference state u = w0 e_z, a vector like x
    w0 = setup.reference_state() if is_exact(setup) else setup.w0
    io.write_npz(folder / f"{name}.npz", x=x, w0=w0, points=setup.mesh.p,
                 triangles=setup.mesh.t)


class RunRecord:
    """A run's ``result.json`` record in its folder: created or resumed, grown one step at a
    time, checkpointed with the state that continues it, and written.

    After every accepted step the record is checkpointed: ``state.npz`` (the authoritative
    checkpoint, one atomic file) holds the record of every accepted step with the state
    needed to continue, then ``result.json`` the record alone.  If the process dies between
    the two writes, ``result.json`` lags one step behind but is itself complete and marked
    ``running``.

    Parameters
    ----------
    scene : Scene
        The inputs (``params`` of a new record).
    folder : Path
        The run folder.
    unknowns : int
        The free unknowns of the solved system (the columns of the constraint map).
    resumed : dict, optional
        The record of an interrupted run (:func:`load_checkpoint`), continued in place.
    extra : dict, optional
        Keys of a new record after ``snaps`` (the dynamic protocol's ``handoff``).

    Notes
    -----
    ``timing`` holds ``wall_s`` (of every process of the run), ``unknowns``,
    ``factorizations``, ``newton_iterations`` and ``krylov_iterations`` (totals over the
    steps' records, the rejected time steps' ``rejected_factorizations`` and
    ``rejected_iterations`` and the hand-off's counts included) and ``peak_rss_mb`` (the
    largest resident memory of any process of the run, ``ru_maxrss``).
    """

    def __init__(self, scene: Scene, folder: Path, unknowns: int, resumed: dict | None = None,
                 extra: dict | None = None) -> None:
        self.tic = time.perf_counter()
        self.folder = folder
        if resumed is None:
            self.data = {"schema": io.SCHEMA, "status": "running", "reason": "",
                         "params": scene.to_dict(), "steps": [], "snaps": [], **(extra or {}),
                         "warnings": [], "timing": {"wall_s": 0.0}}
        else:
            self.data = resumed
            self.data["status"], self.data["reason"] = "running", ""
        timing = self.data["timing"]
        self.previous_wall = timing["wall_s"]
        self.previous_rss = timing.get("peak_rss_mb", 0.0)
        self.unknowns = int(unknowns)
        self.work = {"factorizations": 0, "newton_iterations": 0, "krylov_iterations": 0}
        for step in [*self.data["steps"], self.data.get("handoff") or {}]:
            self._count(step)
        self.text = io.RecordText()

    def _count(self, step: dict) -> None:
        self.work["factorizations"] += (step.get("factorizations", 0)
                                        + step.get("rejected_factorizations", 0))
        self.work["newton_iterations"] += (step.get("newton_iterations", 0)
                                           + step.get("rejected_iterations", 0))
        self.work["krylov_iterations"] += step.get("krylov_iterations", 0)

    @property
    def steps(self) -> list[dict]:
        """The records of the accepted steps, first to last."""
        return self.data["steps"]

    def append(self, step: dict) -> None:
        """Add an accepted step's record and bring the timing up to date."""
        self.data["steps"].append(step)
        self._count(step)
        self.stamp()

    def add_handoff(self, handoff: dict) -> None:
        """Record the dynamic protocol's hand-off (its solve counts into the totals)."""
        self.data["handoff"] = handoff
        self._count(handoff)

    def stamp(self) -> None:
        """Set ``timing``: wall time, unknowns, solver work and peak memory so far."""
        # ru_maxrss is in KiB on Linux (bytes on macOS, where this over-reports by 1024)
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        self.data["timing"] = {
            "wall_s": self.previous_wall + time.perf_counter() - self.tic,
            "unknowns": self.unknowns, **self.work,
            "peak_rss_mb": max(self.previous_rss, rss),
        }

    def end(self, status: str, reason: str = "") -> None:
        """Mark the run ``complete``, ``failed`` or ``interrupted``, with its reason."""
        self.data["status"], self.data["reason"] = status, reason

    def checkpoint(self, **arrays: np.ndarray) -> None:
        """Write ``state.npz`` (the record with ``arrays``), then ``result.json``."""
        encoded = self.text(self.data)
        io.write_npz(self.folder / "state.npz", record=np.array(encoded), **arrays)
        io.write_json(self.folder / "result.json", encoded)

    def write(self) -> None:
        """Write ``result.json`` alone."""
        io.write_json(self.folder / "result.json", self.text(self.data))


def free_unknowns(setup) -> int:
    """The free unknowns of ``setup``'s solved system: the columns of its constraint map."""
    return int(setup.constraint(setup.scene.first_step).T.shape[1])


def _path_arrays(path: PathState) -> dict[str, np.ndarray]:
    """The arrays of a path checkpoint: states, loads, increment and the factor state."""
    extra = {} if path.factor_state is None else {"factor_state": path.factor_state}
    return {"states": np.array(path.states), "loads": np.array(path.loads),
            "increment": np.array(path.increment), **extra}


#: Peak resident memory per unknown at the reference size, measured on runs of this
#: project (docs/performance.md, "Where the memory goes"): the FvK full annulus at the 1 %
#: mesh (321 600 unknowns, SuperLU) peaked at 6.3 GB; the exact sector at 24 elements per
#: wavelength (16 578 unknowns) at 1.43 GB.
PEAK_BYTES_PER_UNKNOWN = {"fvk": 19.0e3, "exact": 96.7e3}
_REFERENCE_UNKNOWNS = 321_600
_BASE_BYTES = 0.2e9


def memory_estimate(unknowns: int, kinematics: str = "fvk") -> float:
    """Estimated peak resident memory (bytes) of a run with ``unknowns`` DOFs.

    ``0.2 GB + c n ln n / ln n_ref``: the factors of a sparse direct solver on a 2-D mesh
    fill in as ``n log n``, and ``c`` (:data:`PEAK_BYTES_PER_UNKNOWN`) is scaled to a
    measured peak at ``n_ref = 321 600``.  It reproduces the FvK one-wavelength sector at
    the 1 % mesh (13 059 unknowns) to 0.39 GB against the 0.33 GB measured.
    """
    n = max(int(unknowns), 2)
    scale = np.log(n) / np.log(_REFERENCE_UNKNOWNS)
    return _BASE_BYTES + PEAK_BYTES_PER_UNKNOWN[kinematics] * n * scale


def available_memory() -> float | None:
    """``MemAvailable`` of ``/proc/meminfo`` in bytes, or None where it cannot be read."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except (OSError, ValueError, IndexError):
        return None
    return None


def memory_warning(unknowns: int, kinematics: str, available: float | None) -> str | None:
    """A sentence when the run's estimated peak exceeds 80 % of the available memory."""
    need = memory_estimate(unknowns, kinematics)
    if available is None or need <= 0.8 * available:
        return None
    return (f"this mesh has {unknowns} unknowns and needs about {need / 1e9:.1f} GB at its "
            f"peak (estimate), against {available / 1e9:.1f} GB available: the run may be "
            f"killed by the operating system (its accepted steps stay resumable); a sector "
            f"(--sector) or a coarser mesh needs less")


def load_checkpoint(folder: Path, end_delta: float | None = None
                    ) -> tuple[dict, PathState | DynamicState]:
    """The record and path state of an interrupted run, or of a dynamic run to extend.

    Parameters
    ----------
    folder : Path
        The run folder.
    end_delta : float, optional
        Extend a complete fully dynamic run that ended at its ``end_delta`` to this later
        Delta on the same ramp: the record comes back with this ``end_delta`` in its
        ``params``, and resuming from the returned state integrates on from the last step.
        The first run's last step was shortened to land on its end, so from there the step
        sequence differs from that of one run straight to ``end_delta``: the two agree to
        the time-step error.

    Raises
    ------
    ValueError
        If ``folder`` holds no checkpoint, a damaged one (truncated, not written by
        ``annulus run``, inconsistent), or the run is already complete (without
        ``end_delta``); with ``end_delta``, if the run is not a dynamic run that ended at
        an earlier ``end_delta`` of its ramp, or ``end_delta`` is not later.
    """
    path_npz = Path(folder) / "state.npz"
    if not path_npz.is_file():
        raise ValueError(f"{folder} holds no readable checkpoint (no state.npz): nothing to resume")
    try:
        with np.load(path_npz) as data:
            record = json.loads(str(data["record"]))
            if "time" in data:  # a dynamic run, before any hybrid hand-off (run_dynamic)
                path = DynamicState.from_arrays(data)
                states = [np.asarray(path.x, dtype=float)]
                loads = [0.0]
            else:
                states = [np.asarray(s, dtype=float) for s in data["states"]]
                path = PathState(states, [float(v) for v in data["loads"]],
                                 float(data["increment"]),
                                 data["factor_state"] if "factor_state" in data else None)
                loads = path.loads
        if not isinstance(record, dict) or not {"params", "steps", "timing"} <= set(record):
            raise ValueError("its record lacks params, steps or timing")
        if not states or len(states) != len(loads) or len({s.shape for s in states}) != 1:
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
    if end_delta is not None:
        return _extended(folder, record, path, status, end_delta), path
    if status == "complete":
        raise ValueError(f"the run in {folder} is already complete")
    return record, path


def _extended(folder: Path, record: dict, state: PathState | DynamicState, status: str,
              end_delta: float) -> dict:
    """``record`` of the complete dynamic run in ``folder`` with its ``end_delta`` moved on."""
    params = record["params"]
    ended = float(params.get("end_delta", 1.0))
    if (not isinstance(state, DynamicState) or status != "complete"
            or ended >= float(params["delta_max"])):
        raise ValueError(f"only a complete dynamic run that ended at its end_delta before the "
                         f"ramp's end can be extended; the run in {folder} is {status}, "
                         f"protocol {params.get('protocol')}, end_delta {ended:g} of "
                         f"delta_max {float(params['delta_max']):g}")
    if end_delta <= ended:
        raise ValueError(f"end_delta {end_delta:g} does not extend the run in {folder}, "
                         f"which ended at end_delta {ended:g}")
    return {**record, "params": {**params, "end_delta": float(end_delta)}}


def run_scene(
    scene: Scene,
    folder: Path,
    overwrite: bool = False,
    progress: Callable[[Step, dict], None] | None = None,
    resume: tuple[dict, PathState] | None = None,
    notify: Callable[[str], None] | None = None,
) -> dict:
    """Run ``scene`` and write its results into ``folder``.

    The folder is created (and cleared of a previous run's files, of any kind of run,
    :func:`annulus.io.prepare_folder`) only when the first step is accepted or the run fails,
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
    notify : callable, optional
        Called, before the first step, with each warning found then (the memory estimate,
        :func:`memory_warning`); the warnings are also kept in ``result.json``.

    Returns
    -------
    dict
        The final ``result.json`` record; its ``status`` is ``complete`` or ``failed``, and
        ``warnings`` lists where the results leave their range of validity
        (:mod:`annulus.observe.validity`).  On KeyboardInterrupt the record is saved as
        ``interrupted`` with the fields and plots of the last accepted step, and the
        exception re-raised.
    """
    if scene.protocol == "dynamic":
        return run_dynamic(scene, folder, overwrite, progress, resume)
    folder = io.check_folder(folder, overwrite or resume is not None)
    setup = discretize(scene)
    record = RunRecord(scene, folder, free_unknowns(setup),
                       None if resume is None else resume[0])
    warning = memory_warning(setup.space.size, scene.kinematics, available_memory())
    early = [warning] if warning else []
    if warning and notify is not None:
        notify(warning)
    measure_state = measure_lame if scene.problem == "lame" else measure
    start = None if resume is None else resume[1]
    last = {"x": None if start is None else start.states[-1]}

    def open_folder() -> None:
        if resume is None and not last.get("opened"):
            io.prepare_folder(folder, overwrite)
            last["opened"] = True

    def on_step(step: Step) -> None:
        measured = measure_state(setup, step.x, step.load)
        record.append(_step_record(step, measured, setup.copies))
        last.update(x=step.x, path=step.path)
        open_folder()
        record.checkpoint(**_path_arrays(step.path))
        if progress is not None:
            progress(step, measured)

    try:
        setup.follow(on_step, start)
        record.end("complete")
    except PathFailure as failure:
        record.end("failed", str(failure))
        open_folder()
    except MemoryError:
        # The factorization's fill is the usual culprit; the accepted steps stay resumable.
        record.end("failed", f"out of memory after {len(record.steps)} accepted steps; "
                   f"a coarser mesh or a sector needs less; continue with: "
                   f"annulus run --resume {folder}")
        open_folder()
    except KeyboardInterrupt:
        if last["x"] is None:
            raise  # nothing accepted, nothing written
        record.end("interrupted", f"interrupted; continue with: annulus run --resume {folder}")
        if "path" in last:  # the checkpoint may lag the record if the stop came mid-write
            open_folder()
            record.checkpoint(**_path_arrays(last["path"]))
        _finish(setup, record, last["x"], early)
        raise
    return _finish(setup, record, last["x"], early)


def _finish(setup: InnerLame, record: RunRecord, x: np.ndarray | None,
            early: list[str]) -> dict:
    """Snaps, validity warnings, ``result.json``, then the fields and plots of state ``x``.

    ``result.json`` is written before the plots, so a second interruption while plotting
    loses no record; it is rewritten with the final wall time afterwards.
    """
    data, folder = record.data, record.folder
    data["snaps"] = _snaps(data["steps"])
    data["warnings"] = early + validity.warnings(setup.scene, data["steps"])
    record.stamp()
    record.write()
    if x is not None:
        save_fields(setup, x, folder, "final")
        _figures(setup, x, data, folder)
        record.stamp()
        record.write()
    return data


def wrinkles(steps: list[dict]) -> str:
    """What a Lamé run's last step shows of wrinkles, as its summary and plots state it.

    ``m`` counts the sign changes of the inner rim's height, which a flat sheet inherits
    from its imperfection; it is a wrinkle count only where a wrinkled zone exists
    (``wrinkled_extent > 1``, :func:`annulus.observe.wrinkled_zone.wrinkled_extent`).
    """
    last = steps[-1]
    if last["wrinkled_extent"] > 1.0:
        return f"m = {last['m']}, wrinkled zone to r = {last['wrinkled_extent']:.4f}"
    if all(step["wrinkled_extent"] <= 1.0 for step in steps):
        return "no wrinkles formed (hoop tension up to the inner rim on every step)"
    return "no wrinkled zone at the last step (hoop tension up to the inner rim)"


def summary(record: dict, folder: Path) -> str:
    """The line ``annulus run`` prints for a complete run in ``folder``."""
    steps, last = record["steps"], record["steps"][-1]
    tail = (f"energy = {last['energy_total']:.4e} J (full annulus), "
            f"wall {record['timing']['wall_s']:.1f} s")
    if record["params"]["problem"] == "lame":
        return f"{folder}: {len(steps)} steps, tau = {last['tau']:.4g}, {wrinkles(steps)}, {tail}"
    return (f"{folder}: {len(steps)} steps, Delta = {last['delta']:.4g}, m = {last['m']}, "
            f"alpha_in = {last['alpha_in']:.4f}, alpha_out = {last['alpha_out']:.4f} rad, {tail}")


def full_annulus(setup: InnerLame, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(3, n)`` and triangles of the whole annulus; a sector is rotated into place."""
    n = points.shape[1]
    triangles = np.hstack([setup.mesh.t + k * n for k in range(setup.copies)])
    return rotate_copies(points, setup.copies), triangles


def _figures(setup: InnerLame, x: np.ndarray, record: dict, folder: Path) -> None:
    points, triangles = full_annulus(setup, deformed_points(setup, x))
    last = record["steps"][-1]
    scene = setup.scene
    if scene.problem == "lame":
        count = f"m = {last['m']}" if last["wrinkled_extent"] > 1.0 else "no wrinkles"
        shown = f"$\\tau$ = {last['tau']:.3g}, {count}"
    else:
        shown = f"$\\Delta$ = {last['delta']:.3g}, m = {last['m']}"
    title = f"w = {scene.w:g}, t = {scene.t:g}, {shown}"
    plots.shape_3d(points, triangles, folder / "shape.png", title)
    plots.top_view(points, triangles, folder / "top.png", title)
    if scene.problem == "lame":
        plots.extent_curve(record["steps"], scene.w, folder / "extent.png")
        return
    plots.energy_curves(record["steps"], folder / "energy.png")
    plots.slope_curves(record["steps"], setup.scene.w, folder / "slopes.png")


def _outer_dw_modes(setup: InnerLame, x: np.ndarray) -> tuple[int, float]:
    """Fourier mode of ``w - w0`` on the outer rim, and ``max |w - w0|`` over the sheet."""
    _, w = nodal_fields(setup, x)
    dw = w - reference_heights(setup)
    ring = setup.full_ring(np.vstack([setup.mesh.p, dw]), setup.scene.n_r)[2]
    if np.ptp(ring) == 0.0:
        return 0, 0.0
    theta = 2 * np.pi * np.arange(ring.size) / ring.size
    return obs.fourier_wavenumber(theta, ring, kmax=ring.size // 3), float(np.abs(dw).max())


def _dynamic_record(setup: InnerLame, step: DynamicStep, full: bool) -> dict:
    parts = setup.problem.energy_parts(step.x)
    m_dw, max_dw = _outer_dw_modes(setup, step.x)
    points = deformed_points(setup, step.x)
    n = setup.copies  # a sector's energies are reported for the full annulus
    record = {
        "stage": "dynamic",
        "time": step.time,
        "delta": step.load,
        "h": step.h,
        "m": obs.sign_change_wavenumber(setup.full_ring(points, setup.scene.n_r)[2]),
        "m_fourier_dw": m_dw,
        "max_dw": max_dw,
        "energy_elastic": n * step.elastic,
        "energy_kinetic": n * step.kinetic,
        "energy_stretching": n * parts["stretching"],
        "energy_bending": n * parts["bending"],
        "rim_work": n * step.state.work,
        "dissipated": n * step.state.dissipated,
        "numerical_dissipation": n * step.balance_error,
        "kinetic_ratio": step.kinetic / step.elastic if step.elastic > 0 else 0.0,
        "newton_iterations": step.solve.iterations,
        "rejected_steps": step.rejected,
        "step_error": step.error,
        "rejected_iterations": step.rejected_iterations,
        "factorizations": step.solve.factorizations,
        "rejected_factorizations": step.rejected_factorizations,
        "timing": dict(step.solve.timing),
        "energy_total": n * step.elastic,
    }
    if full:
        record = {**measure(setup, step.x, step.load), **record}
    return record


def _write_series(folder: Path, steps: list[dict]) -> None:
    """The ParaView time series ``series.pvd`` of the frames written so far."""
    rows = "".join(f'  <DataSet timestep="{s["time"]!r}" file="{s["frame"]}"/>\n'
                   for s in steps if s.get("frame"))
    io.write_text(folder / "series.pvd", '<?xml version="1.0"?>\n<VTKFile type="Collection" '
                  f'version="0.1">\n<Collection>\n{rows}</Collection>\n</VTKFile>\n')


def run_dynamic(
    scene: Scene,
    folder: Path,
    overwrite: bool = False,
    progress: Callable[[Step, dict], None] | None = None,
    resume: tuple[dict, DynamicState | PathState] | None = None,
) -> dict:
    """Run ``scene`` with the dynamic protocol (``protocol = "dynamic"``, docs/dynamics.md).

    The rim is ramped to ``delta_max`` by ``Delta(t) = delta_max s(t / ramp_time)`` and the
    motion integrated implicitly (:func:`annulus.solve.dynamics.integrate`).  With
    ``dynamic_until < delta_max`` (the hybrid) dynamics stops when Delta reaches it, the
    state is minimized statically at that Delta (the hand-off, recorded in ``handoff``) and
    the quasi-static path (:meth:`InnerLame.follow`) continues to ``delta_max``; with
    ``end_delta < delta_max`` the run ends when Delta reaches ``end_delta``.  Arguments
    and the returned record are those of :func:`run_scene`; checkpoints are written after
    every step and ``resume`` continues either stage exactly.
    """
    # A resumed run keeps its folder as it is: the checkpoint and the frames written so far.
    folder = (io.prepare_folder(folder, overwrite) if resume is None
              else io.check_folder(folder, True))
    (folder / io.FRAMES).mkdir(exist_ok=True)
    setup = discretize(scene)  # FvK or exact; mass_matrix takes either space
    record = RunRecord(scene, folder, free_unknowns(setup),
                       None if resume is None else resume[0], extra={"handoff": None})
    mass = mass_matrix(setup.space, scene.material, scene.density, scene.inplane_inertia)
    potential = IncrementalPotential(setup.problem, mass, SCHEMES[scene.scheme], scene.damping)
    # The error floor: a step moving the sheet (RMS) by 1e-3 t is held to tolerance x that.
    (x0, y0), (x1, y1), (x2, y2) = (setup.space.mesh.p[:, k] for k in setup.space.mesh.t)
    area = 0.5 * float(np.abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)).sum())
    floor = 1e-3 * scene.t * np.sqrt(scene.density * scene.t * area)
    options = TimeStepOptions(scene.time_step, scene.max_time_step, scene.min_time_step,
                              carry=scene.carry_factorization,
                              tolerance=scene.step_tolerance, error_floor=floor)
    newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
    hybrid = scene.dynamic_until < scene.delta_max
    end = min(scene.dynamic_until, scene.end_delta, scene.delta_max)
    t_stop = scene.ramp_time * (
        smooth_step_inverse(end / scene.delta_max) if end < scene.delta_max else 1.0)
    if resume is None:
        start = initial_state(setup.problem, setup.reference_state(), options)
    else:
        start = resume[1]
    data = record.data

    def on_dynamic(step: DynamicStep) -> None:
        index = len(record.steps)
        last = step.time >= t_stop * (1 - 1e-12)
        full = index % scene.output_every == 0 or last
        measured = _dynamic_record(setup, step, full)
        if full:
            measured["frame"] = f"frames/frame_{index:05d}.vtu"
            save_fields(setup, step.x, folder, measured["frame"][:-4])
            (folder / f"{measured['frame'][:-4]}.npz").unlink()
        record.append(measured)
        record.checkpoint(**step.state.arrays())
        if full:
            _write_series(folder, record.steps)
        if progress is not None:
            progress(Step(step.load, step.x, step.solve), measured)

    def on_static(step: Step) -> None:
        measured = {**measure(setup, step.x, step.load), "stage": "static"}
        record.append(_step_record(step, measured, setup.copies))
        record.checkpoint(**_path_arrays(step.path))
        if progress is not None:
            progress(step, measured)

    final = None
    try:
        path = start if isinstance(start, PathState) else None
        if path is None:
            final = integrate(potential, setup.constraint,
                              lambda t: scene.delta_max * smooth_step(t / scene.ramp_time),
                              t_stop, start, options, newton, on_dynamic).x
            if hybrid:
                path = _hand_off(setup, final, scene.dynamic_until, newton, record)
        if path is not None:
            final = path.states[-1]
            steps = setup.follow(on_static, path)
            final = steps[-1].x if steps else final
        record.end("complete")
    except DynamicsFailure as failure:
        record.end("failed", str(failure))
        final = failure.state.x if record.steps else None
    except PathFailure as failure:
        record.end("failed", str(failure))
        final = failure.steps[-1].x if failure.steps else final
    except KeyboardInterrupt:
        record.end("interrupted", f"interrupted; continue with: annulus run --resume {folder}")
        record.stamp()
        record.write()
        raise
    data["dynamics"] = validity.kinetic_summary(data["steps"], scene.t)
    data["warnings"] = validity.warnings(scene, data["steps"])
    data["snaps"] = _snaps([s for s in data["steps"] if s.get("stage") == "static"])
    if final is not None:
        save_fields(setup, final, folder, "final")
        full_steps = [s for s in data["steps"] if "alpha_in" in s]
        if full_steps:
            _figures(setup, final, {**data, "steps": full_steps}, folder)
        dynamic = [s for s in data["steps"] if s.get("stage") == "dynamic"]
        if dynamic:
            plots.wavenumber_history(dynamic, folder / "wavenumber.png")
            plots.dynamic_energies(dynamic, folder / "energies_time.png")
    record.stamp()
    record.write()
    return data


def _hand_off(setup: InnerLame, x: np.ndarray, delta: float, newton: NewtonOptions,
              record: RunRecord) -> PathState:
    """Minimize the dynamic state statically at ``delta``; record the hand-off; start the path.

    The moving state can be far from the static minimum, so the descent gets the iteration
    budget of a snap (:class:`annulus.solve.continuation.PathOptions`).
    """
    budget = replace(newton, max_iterations=PathOptions().snap_iterations)
    result = minimize(setup.problem, x, setup.constraint(delta), budget)
    before = record.steps[-1]
    m_after = obs.sign_change_wavenumber(
        setup.full_ring(deformed_points(setup, result.x), setup.scene.n_r)[2])
    record.add_handoff({
        "time": before["time"], "delta": delta, "m_dynamic": before["m"], "m_static": m_after,
        "m_fourier_dw_dynamic": before["m_fourier_dw"],
        "m_fourier_dw_static": _outer_dw_modes(setup, result.x)[0],
        "energy_dynamic": before["energy_elastic"],
        "kinetic_dynamic": float(before["energy_kinetic"]),
        "energy_static": result.energy, "converged": result.converged,
        "negative_eigenvalues": result.negative_eigenvalues, "newton_iterations":
        result.iterations, "factorizations": result.factorizations,
    })
    if not result.converged:
        raise PathFailure(f"hand-off at Delta = {delta:.6g}: {result.reason}", [])
    return PathState([result.x], [delta], setup.scene.first_step)
