"""Parameter sweeps: many inner-Lamé scenes on a Dask cluster, with one catalog of results.

A sweep spec is TOML (docs/sweeps.md): a ``[base]`` table of scene keys, a ``[grid]`` table
whose lists are crossed, and optional ``[[case]]`` tables, each one more case over the base.
:func:`run_sweep` runs every case with :func:`annulus.simulation.run_scene` on a Dask
``distributed`` cluster (a ``LocalCluster`` of worker processes, or an existing scheduler), each
in ``OUT/cases/<id>/`` where ``id`` is a hash of the case's full scene, and writes
``OUT/catalog.csv`` and ``OUT/catalog.json`` (docs/results.md).  A rerun reuses finished cases
and resumes interrupted ones from their checkpoint.
"""

from __future__ import annotations

import contextlib
import csv
import gc
import hashlib
import io as _stdio
import itertools
import json
import math
import os
import tempfile
import time
import tomllib
from dataclasses import fields
from pathlib import Path

from model.predictions import PREDICTION_UNITS

from . import io
from .scenes.scene import Scene, load_scene

#: Version of the catalog layout (docs/results.md).
CATALOG_SCHEMA = "annulus.catalog/1"
#: Tables a sweep spec may hold.
SPEC_TABLES = ("base", "grid", "case")
#: Scene keys, in the order of the :class:`~annulus.scenes.scene.Scene` fields.
SCENE_KEYS = tuple(f.name for f in fields(Scene))
#: Measured columns of the catalog (docs/results.md), after the scene keys.
MEASURED = (
    "delta", "steps", "wall_s", "m", "alpha_in", "alpha_out", "energy_total",
    "energy_bending", "energy_stretching", "energy_outer", "energy_bending_outer",
    "energy_stretching_outer", "residual_strain", "residual_strain_bond", "kappa_n_sq_outer",
    "tau", "wrinkled_extent",
)
#: Inputs of :func:`model.predictions` that the catalog already holds as scene keys.
_MODEL_INPUTS = {"delta", "w", "m", "t", "E", "nu", "length_ratio"}
#: Model columns: ``model_<key>`` for every prediction, plus the curvature energy of the
#: measured rim (``U_kappa_measured``, see docs/results.md).
MODEL_KEYS = tuple(k for k in PREDICTION_UNITS if k not in _MODEL_INPUTS) + (
    "U_kappa_measured",
)
#: Every catalog column, in order.
COLUMNS = ("id", "status", "reason", "folder", *SCENE_KEYS, *MEASURED,
           *(f"model_{k}" for k in MODEL_KEYS))


def expand(spec: dict) -> list[dict]:
    """The cases of a parsed sweep spec, as full scene dicts.

    Parameters
    ----------
    spec : dict
        ``{"base": {...}, "grid": {key: [values]}, "case": [{...}, ...]}``; every table is
        optional.  The grid is crossed (in the order of its keys); each ``case`` table is one
        more case over the base.  With neither a grid nor cases the base alone is one case.

    Returns
    -------
    list of dict
        ``Scene.to_dict()`` of every case (defaults filled in), grid cases first.

    Raises
    ------
    ValueError
        One line naming the problem: an unknown table or scene key, a grid value that is not
        a non-empty list, an invalid scene (with the case's varied keys), or two equal cases.
    """
    if not isinstance(spec, dict):
        raise ValueError("a sweep spec is a table with [base], [grid] and [[case]] entries")
    unknown = sorted(set(spec) - set(SPEC_TABLES))
    if unknown:
        raise ValueError(f"unknown sweep tables {unknown}; a spec has [base], [grid], [[case]]")
    base = _table(spec.get("base", {}), "[base]")
    grid = _table(spec.get("grid", {}), "[grid]")
    extra = spec.get("case", [])
    if not isinstance(extra, list) or not all(isinstance(c, dict) for c in extra):
        raise ValueError("cases are given as [[case]] tables of scene keys")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"[grid] {key} must be a non-empty list of values, got {values!r}")
    variations = [dict(zip(grid, combo, strict=True))
                  for combo in itertools.product(*grid.values())] if grid else []
    variations += [_table(c, f"[[case]] {i + 1}") for i, c in enumerate(extra)]
    cases, seen = [], {}
    for varied in variations or [{}]:
        try:
            scene = load_scene(None, {**base, **varied}).to_dict()
        except ValueError as err:
            raise ValueError(f"case {_label(varied)}: {err}") from None
        ident = case_id(scene)
        if ident in seen:
            raise ValueError(f"cases {_label(seen[ident])} and {_label(varied)} are the same scene")
        seen[ident] = varied
        cases.append(scene)
    return cases


def _table(value, name: str) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be a table of scene keys, got {value!r}")
    unknown = sorted(set(value) - set(SCENE_KEYS))
    if unknown:
        raise ValueError(
            f"{name}: unknown scene keys {unknown}; known keys are {sorted(SCENE_KEYS)}"
        )
    return value


def _label(varied: dict) -> str:
    return "{" + ", ".join(f"{k} = {v!r}" for k, v in varied.items()) + "}"


def load_spec(path: str | Path) -> list[dict]:
    """Read a sweep spec (TOML) and :func:`expand` it.

    Raises
    ------
    ValueError
        One line: a missing or malformed file, or any error of :func:`expand`.
    """
    try:
        spec = tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ValueError(f"sweep spec {path} does not exist") from None
    except IsADirectoryError:
        raise ValueError(f"sweep spec {path} is a folder, not a TOML file") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"sweep spec {path} is not valid TOML: {err}") from None
    try:
        return expand(spec)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None


def case_id(scene: dict) -> str:
    """Content hash of a case: 16 hex digits of the SHA-256 of its full scene as canonical JSON.

    ``scene`` may leave keys at their defaults: it is completed with
    :func:`annulus.scenes.scene.load_scene` first, so equal scenes get equal ids.
    """
    full = load_scene(None, scene).to_dict()
    text = json.dumps(full, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def run_case(scene: dict, folder: str) -> dict:
    """Run one case in ``folder`` (the task a Dask worker executes); never raises.

    A complete or failed run already in ``folder`` is reused, an interrupted one is resumed
    from its checkpoint (:func:`annulus.simulation.load_checkpoint`), anything else is run
    from the start.  Errors become a ``failed`` row with the reason.

    Returns
    -------
    dict
        The case's catalog row (:data:`COLUMNS`).
    """
    from .simulation import load_checkpoint, run_scene

    folder = Path(folder)
    try:
        record = _finished(folder)
        if record is None:
            parsed = load_scene(None, scene)
            try:
                resume = load_checkpoint(folder)
            except ValueError:
                resume = None
            record = run_scene(parsed, folder, overwrite=True, resume=resume)
    except Exception as err:  # a case's failure, whatever it is, must not stop the sweep
        return _row(scene, folder, None, f"{type(err).__name__}: {err}")
    return _row(scene, folder, record)


def _finished(folder: Path) -> dict | None:
    """The record of a run in ``folder`` that is complete or failed, else None."""
    try:
        record = json.loads((folder / "result.json").read_text())
    except (OSError, ValueError):
        return None
    return record if record.get("status") in ("complete", "failed") else None


def _row(scene: dict, folder: Path, record: dict | None, error: str = "") -> dict:
    """One catalog row: the scene, the run's status and final measurements, the model's."""
    row = dict.fromkeys(COLUMNS, math.nan)
    row.update(id=case_id(scene), folder=str(folder), **scene)
    if record is None:
        row.update(status="failed", reason=error, steps=0, wall_s=math.nan)
        return row
    row.update(status=record["status"], reason=record.get("reason", ""),
               steps=len(record["steps"]), wall_s=record["timing"]["wall_s"])
    if record["steps"]:
        last = record["steps"][-1]
        energy = last["energy"]
        row.update(
            m=last["m"], energy_total=last["energy_total"],
            energy_bending=energy["bending"], energy_stretching=energy["stretching"],
            energy_outer=energy["bending_outer"] + energy["stretching_outer"],
            energy_bending_outer=energy["bending_outer"],
            energy_stretching_outer=energy["stretching_outer"],
            residual_strain=last.get("strain_theta_outer"),
            residual_strain_bond=last.get("bond_strain_theta_outer"),
            # A Lamé run (problem = "lame") has tau and the wrinkled extent instead of
            # Delta, the slopes and the rim curvature.
            **{key: last.get(key) for key in ("delta", "alpha_in", "alpha_out",
                                               "kappa_n_sq_outer", "tau", "wrinkled_extent")},
        )
        for key, value in (last.get("model") or {}).items():
            if key in MODEL_KEYS:
                row[f"model_{key}"] = value
    return {k: (math.nan if v is None and k not in scene else v) for k, v in row.items()}


def _pending(scene: dict, folder: Path) -> dict:
    row = dict.fromkeys(COLUMNS, math.nan)
    row.update(id=case_id(scene), folder=str(folder), status="pending", reason="", **scene)
    return row


def write_catalog(rows: list[dict], out: Path) -> None:
    """Write ``out/catalog.json`` and ``out/catalog.csv`` atomically (NaN: null / empty)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    io.write_json(out / "catalog.json", {"schema": CATALOG_SCHEMA, "columns": list(COLUMNS),
                                         "cases": rows})
    buffer = _stdio.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _csv_cell(v) for k, v in row.items()})
    _write_text(out / "catalog.csv", buffer.getvalue())


def _csv_cell(value):
    if isinstance(value, float) and not math.isfinite(value):
        return ""
    if isinstance(value, list):
        return json.dumps(value)
    return "" if value is None else value


def _write_text(path: Path, text: str) -> None:
    # Same rename-into-place as annulus.io: a reader never sees half a catalog.
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def run_sweep(
    cases: list[dict],
    out: Path,
    workers: int = 2,
    scheduler: str | None = None,
    quiet: bool = True,
) -> list[dict]:
    """Run or reuse every case on a Dask cluster and write the catalog.

    Parameters
    ----------
    cases : list of dict
        Scene dicts (:func:`load_spec` or :func:`expand`); all are checked before anything runs.
    out : Path
        Sweep folder: ``out/cases/<id>/`` per case, ``out/catalog.csv`` and ``.json``.
    workers : int, optional
        Worker processes of the ``LocalCluster`` (one thread each); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``) to use instead.
    quiet : bool, optional
        No progress bar.

    Returns
    -------
    list of dict
        The catalog rows, in the order of ``cases``.  ``status`` is ``complete``, ``failed``
        (with ``reason``) or, for a case that the cluster could not run, ``failed`` with the
        cluster's error.  The catalog is rewritten after every finished case.

    Raises
    ------
    ValueError
        A bad case, two equal cases, ``out`` not a folder or ``workers < 1``; nothing has
        been started then.
    OSError
        The scheduler cannot be reached (nothing started either).
    """
    out = Path(out)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if out.exists() and not out.is_dir():
        raise ValueError(f"sweep folder {out} exists and is not a folder")
    if not cases:
        raise ValueError("the sweep has no cases")
    scenes = expand({"case": list(cases)})
    ids = [case_id(s) for s in scenes]
    folders = [(out / "cases" / i).resolve() for i in ids]
    rows = []
    for scene, folder in zip(scenes, folders, strict=True):
        record = _finished(folder)
        rows.append(_pending(scene, folder) if record is None else _row(scene, folder, record))
    todo = [k for k, row in enumerate(rows) if row["status"] == "pending"]
    if not todo:
        write_catalog(rows, out)
        return rows
    with _client(workers, scheduler) as client:
        write_catalog(rows, out)
        bar = None
        if not quiet:
            from tqdm import tqdm

            bar = tqdm(total=len(rows), initial=len(rows) - len(todo), unit="case")
        try:
            _compute(client, scenes, folders, rows, todo, out, bar)
        finally:
            if bar is not None:
                bar.close()
    return rows


@contextlib.contextmanager
def _client(workers: int, scheduler: str | None):
    """A Dask client of a new ``LocalCluster``, or of the scheduler at ``scheduler``."""
    import logging

    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as err:
            failure = f"cannot reach the Dask scheduler at {scheduler}: {err}"
        else:
            failure = None
        if failure is not None:
            # The half-built Client sits in a reference cycle with the traceback; left to the
            # garbage collector, its __del__ may run inside a later LocalCluster's start and
            # deadlock on the shared loop runner's lock.  Collect it now.
            gc.collect()
            raise OSError(failure)
        with client:
            yield client
        return
    # One thread per worker process: each case is one serial FEM run, and the Nanny already
    # pins the BLAS threads of its worker to one (distributed's pre-spawn-environ).  Port 0:
    # the scheduler's HTTP server takes a free port, so several sweeps can run side by side.
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.ERROR) as cluster:
        with Client(cluster) as client:
            try:
                yield client
            except KeyboardInterrupt:
                # Ctrl-C also reaches the workers; their nannies then log the shutdown as errors.
                logging.getLogger("distributed").setLevel(logging.CRITICAL)
                raise


def _compute(client, scenes, folders, rows, todo, out, bar) -> None:
    """Submit the pending cases and fill in their rows as they finish."""
    from dask.distributed import as_completed

    tic = time.perf_counter()
    futures = {client.submit(run_case, scenes[k], str(folders[k]), key=f"case-{rows[k]['id']}",
                             pure=False): k for k in todo}
    for future in as_completed(futures):
        k = futures[future]
        try:
            rows[k] = future.result()
        except Exception as err:  # the cluster lost the task (e.g. a killed worker)
            rows[k] = _row(scenes[k], folders[k], None, f"{type(err).__name__}: {err}")
        write_catalog(rows, out)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(failed=sum(r["status"] == "failed" for r in rows),
                            wall=f"{time.perf_counter() - tic:.0f}s")
