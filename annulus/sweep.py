"""Parameter sweeps: many inner-Lamé scenes on a Dask cluster, with one catalog of results.

A sweep spec is TOML (docs/sweeps.md): a ``[base]`` table of scene keys, a ``[grid]`` table
whose lists are crossed, and optional ``[[case]]`` tables, each one more case over the base.
:func:`run_sweep` runs every case with :func:`annulus.simulation.run_scene` on a Dask
``distributed`` cluster (a ``LocalCluster`` of worker processes, or an existing scheduler), each
in ``OUT/cases/<id>/`` where ``id`` is a hash of the case's scene (:func:`case_id`), and writes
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

import numpy as np

from model.predictions import PREDICTION_UNITS

from . import io
from .scenes.scene import Scene, id_defaults, load_scene

#: Version of the catalog layout (docs/results.md); 2: case ids relative to :data:`ID_DEFAULTS`.
CATALOG_SCHEMA = "annulus.catalog/2"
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
#: The scene values a case id is taken relative to (:func:`case_id`): the scene defaults of
#: catalog schema 2, frozen in each :class:`~annulus.scenes.scene.Scene` field's metadata
#: (:func:`~annulus.scenes.scene.id_defaults`) so that a changed default moves no scene to
#: another id.  A key without one is compared with its own default instead, and left out of
#: the hash there.
ID_DEFAULTS = id_defaults()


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
    """Content hash of a case: 16 hex digits of the SHA-256 of the keys it sets off default.

    ``scene`` is completed with :func:`annulus.scenes.scene.load_scene` first, so equal
    scenes get equal ids however they are written.  Only the keys whose values differ from
    :data:`ID_DEFAULTS` (for a key not listed there, from its current default) are hashed,
    as canonical JSON: a key added to the scene with a default leaves every earlier id as it
    was, and a changed default moves no scene to another folder.
    """
    full = load_scene(None, scene).to_dict()
    defaults = load_scene(None, {}).to_dict()
    return _hash({k: v for k, v in full.items() if v != ID_DEFAULTS.get(k, defaults[k])})


def _hash(table: dict) -> str:
    text = json.dumps(table, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def migrate_case_folders(out: Path) -> dict[str, str]:
    """Rename the case folders of ``out`` that carry an id of catalog schema 1 to their id now.

    Schema 1 hashed every scene key (:func:`case_id` without ``ID_DEFAULTS``).  A folder is
    renamed when its name is that hash of its run's ``params`` completed with today's scene
    keys, and no folder has the new id yet; its catalog row takes the new id and folder.
    :func:`run_sweep` calls this first, so a sweep folder of schema 1 is reused; a folder
    whose catalog already has the current schema is left alone (nothing is read).

    Returns
    -------
    dict
        ``{old id: new id}`` of every folder renamed.
    """
    cases = Path(out) / "cases"
    try:
        schema = json.loads((Path(out) / "catalog.json").read_text())["schema"]
    except (OSError, ValueError, KeyError, TypeError):
        schema = None
    if schema == CATALOG_SCHEMA or not cases.is_dir():
        return {}
    moved = {}
    for folder in sorted(cases.iterdir()):
        try:
            record = json.loads((folder / "result.json").read_text())
        except (OSError, ValueError):
            continue  # not a run folder
        try:
            old = _hash(load_scene(None, record["params"]).to_dict())
            new = case_id(record["params"])
        except (TypeError, KeyError, ValueError):
            continue  # not a scene of this code
        if folder.name == old != new and not (cases / new).exists():
            folder.rename(cases / new)
            moved[old] = new
    if moved:
        rows = list(_previous_rows_of_catalog(Path(out)).values())
        for row in rows:
            if row["id"] in moved:
                row["id"] = moved[row["id"]]
                row["folder"] = str((cases / row["id"]).resolve())
        write_catalog(rows, Path(out))
    return moved


def run_case(scene: dict, folder: str) -> dict:
    """Run one case in ``folder`` (the task a Dask worker executes); never raises an Exception.

    A complete or failed run already in ``folder`` is reused, an interrupted one is resumed
    from its checkpoint (:func:`annulus.simulation.load_checkpoint`), anything else is run
    from the start.  An exception that escapes the run (a ``MemoryError`` while resuming, an
    error while writing the final fields, ...) becomes a ``failed`` row with the reason, and
    the run's ``result.json``, if it has one, is marked ``failed`` with the same reason
    (:func:`record_end`): the two always agree, and every accepted step is kept.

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
        reason = f"{type(err).__name__}: {err}"
        return _row(scene, folder, record_end(folder, "failed", reason), reason)
    return _row(scene, folder, record)


def record_end(folder: Path, status: str, reason: str) -> dict | None:
    """Make the run in ``folder`` say how it ended when the run itself could not.

    The run's last record is the longer of ``result.json`` and the checkpoint's
    (``state.npz`` is written first, so it may hold one more step).  A record that says
    ``running`` (the run was stopped from outside: a lost worker, an exception that escaped
    it, a stopped sweep) gets ``status`` and ``reason``; a ``complete`` one whose run then
    raised (``status`` ``failed``: its final fields or plots are missing) becomes ``failed``;
    a ``failed`` one keeps its own reason with ``reason`` appended.  The record is written
    back to ``result.json`` atomically; ``state.npz`` is left as it is, so
    ``annulus run --resume`` continues from the last accepted step.

    Parameters
    ----------
    folder : Path
        The case's run folder.
    status : {"failed", "interrupted"}
        How the case ended.
    reason : str
        Why, in one line.

    Returns
    -------
    dict or None
        The record as written, or None if the folder holds no readable run (nothing was
        computed, nothing is written).
    """
    folder = Path(folder)
    record = _latest_record(folder)
    if record is None:
        return None
    if status == "interrupted" and record.get("status") != "running":
        return record  # the run ended by itself before the sweep stopped
    if record.get("status") == "failed" and record.get("reason"):
        if reason not in record["reason"]:
            record["reason"] = f"{record['reason']}; then {reason}"
    elif record.get("status") == "complete":
        record["status"] = "failed"
        record["reason"] = f"{reason} (after the last step: final fields or plots missing)"
    else:
        record["status"], record["reason"] = status, reason
    try:
        io.write_json(folder / "result.json", record)
    except OSError:
        return None  # the folder cannot be written: the catalog alone records the end
    return record


def _latest_record(folder: Path) -> dict | None:
    """The record of ``result.json`` or of the checkpoint, whichever has more steps."""
    found = []
    try:
        found.append(json.loads((folder / "result.json").read_text()))
    except (OSError, ValueError):
        pass
    try:
        with np.load(folder / "state.npz") as data:
            found.append(json.loads(str(data["record"])))
    except Exception:  # zipfile, pickle, json and numpy each raise their own kinds
        pass
    found = [r for r in found if isinstance(r, dict) and isinstance(r.get("steps"), list)
             and "timing" in r]
    if not found:
        return None
    return max(found, key=lambda r: len(r["steps"]))  # result.json first on a tie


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
        The catalog rows of ``cases``, in their order.  ``status`` is ``complete`` or
        ``failed`` (with ``reason``: the run's own, the exception in its worker, or the
        cluster's error for a lost worker); the case's ``result.json`` says the same.

    Raises
    ------
    ValueError
        A bad case, two equal cases, ``out`` not a writable folder or ``workers < 1``;
        nothing has been started then.
    OSError
        The scheduler cannot be reached (nothing started either).
    KeyboardInterrupt
        After the catalog is written: every case stopped part-way is ``interrupted`` there and
        in its ``result.json`` (a rerun resumes it), every case not started ``pending``.

    Notes
    -----
    Case folders named by the ids of catalog schema 1 are renamed first
    (:func:`migrate_case_folders`).  The catalog keeps every case the folder holds: rows of
    cases not in ``cases`` (an earlier call with other cases, a case folder the catalog lost)
    are kept as they were, so a sweep of a sub-list never drops rows.  The catalog is
    rewritten after every finished case.
    """
    out = Path(out)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    # A sweep folder holds no run of its own, so only whether it can be a writable folder is
    # checked (a file, a path under a file, a folder that cannot be written).
    io.check_writable(out)
    if not cases:
        raise ValueError("the sweep has no cases")
    scenes = expand({"case": list(cases)})
    migrate_case_folders(out)
    ids = [case_id(s) for s in scenes]
    folders = [(out / "cases" / i).resolve() for i in ids]
    rows = []
    for scene, folder in zip(scenes, folders, strict=True):
        record = _finished(folder)
        rows.append(_pending(scene, folder) if record is None else _row(scene, folder, record))
    catalog = _Catalog(out, rows)
    todo = [k for k, row in enumerate(rows) if row["status"] == "pending"]
    if not todo:
        catalog.write()
        return rows
    local = scheduler is None
    try:
        with _client(workers, scheduler) as client:
            catalog.write()
            bar = None
            if not quiet:
                from tqdm import tqdm

                bar = tqdm(total=len(rows), initial=len(rows) - len(todo), unit="case")
            try:
                _compute(client, scenes, folders, rows, todo, catalog, bar)
            finally:
                if bar is not None:
                    bar.close()
    except KeyboardInterrupt:
        # The local cluster is closed by now, so no worker writes into a case folder any more;
        # a remote cluster's workers may still run their tasks (Dask cannot stop a running
        # task), so their folders are only read.
        for k in todo:
            if rows[k]["status"] == "pending":
                rows[k] = _interrupted(scenes[k], folders[k], write=local)
        catalog.write()
        raise
    return rows


def _interrupted(scene: dict, folder: Path, write: bool) -> dict:
    """The row of a case the sweep stopped: ``interrupted`` if it has accepted steps."""
    reason = "the sweep was interrupted; rerun it to continue this case"
    record = record_end(folder, "interrupted", reason) if write else _latest_record(folder)
    if record is None or not record["steps"] or record["status"] == "running":
        return _pending(scene, folder)  # not started, or (remote) possibly still running
    return _row(scene, folder, record)


class _Catalog:
    """The folder's catalog: the rows of this call merged into every row it held before.

    Rows keep their earlier order; new cases are appended in the order of the call.  The
    rows it held come from ``catalog.json`` and, for case folders missing there (a deleted
    or damaged catalog), from their ``result.json``.
    """

    def __init__(self, out: Path, rows: list[dict]) -> None:
        self.out, self.rows = Path(out), rows
        self.kept = _previous_rows(self.out)
        self.order = list(self.kept) + [r["id"] for r in rows if r["id"] not in self.kept]

    def write(self) -> None:
        merged = {**self.kept, **{r["id"]: r for r in self.rows}}
        write_catalog([merged[i] for i in self.order], self.out)


def _previous_rows_of_catalog(out: Path) -> dict[str, dict]:
    """The rows of ``out/catalog.json`` by id (none if it is missing or unreadable)."""
    rows = {}
    try:
        previous = json.loads((out / "catalog.json").read_text())["cases"]
    except (OSError, ValueError, KeyError, TypeError):
        previous = []
    for row in previous if isinstance(previous, list) else []:
        if isinstance(row, dict) and isinstance(row.get("id"), str):
            rows[row["id"]] = {c: row.get(c) for c in COLUMNS}
    return rows


def _previous_rows(out: Path) -> dict[str, dict]:
    """Rows already in ``out``'s catalog, then rows for case folders it does not list."""
    rows = _previous_rows_of_catalog(out)
    for folder in sorted((out / "cases").glob("*/")) if (out / "cases").is_dir() else []:
        if folder.name in rows:
            continue
        record = _latest_record(folder)
        try:
            if record is None or case_id(record["params"]) != folder.name:
                continue  # not a case of this code's scenes: no row can be made for it
        except (KeyError, TypeError, ValueError):
            continue
        scene = load_scene(None, record["params"]).to_dict()
        folder = folder.resolve()
        unfinished = record["status"] == "running"  # stopped from outside: not finished
        rows[folder.name] = _pending(scene, folder) if unfinished else _row(scene, folder, record)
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
    # The cluster logs only what is critical: a case's failure reaches its catalog row
    # through its future, and the errors distributed logs on its own are shutdown races
    # (a worker's heartbeat to a scheduler that an interrupt is closing), which would print
    # a traceback after the one-line message.
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster:
        with Client(cluster) as client:
            try:
                yield client
            except KeyboardInterrupt:
                # Ctrl-C also reaches the workers; their nannies then log the shutdown as errors.
                logging.getLogger("distributed").setLevel(logging.CRITICAL)
                raise


def _compute(client, scenes, folders, rows, todo, catalog, bar) -> None:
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
            reason = f"{type(err).__name__}: {err}"
            rows[k] = _row(scenes[k], folders[k], record_end(folders[k], "failed", reason),
                           reason)
        catalog.write()
        if bar is not None:
            bar.update(1)
            bar.set_postfix(failed=sum(r["status"] == "failed" for r in rows),
                            wall=f"{time.perf_counter() - tic:.0f}s")
