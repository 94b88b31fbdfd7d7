"""Run folders: atomic writes of ``result.json``, states (``.npz``) and fields (``.vtu``).

Every file is written to a temporary name in the same folder and renamed into
place (``os.replace`` is atomic on POSIX), so a reader never sees a half-written
file: after a crash the folder holds the last complete record.  ``result.json``
carries a ``status`` (``running``, ``complete``, ``failed``, ``interrupted``), so
an unfinished run never looks complete.  The schema is in ``docs/results.md``.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path

import numpy as np

#: Version of the ``result.json`` layout (``docs/results.md``).
SCHEMA = "annulus.result/1"


def _atomic_write(path: Path, write) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: Path, record: dict | str) -> None:
    """Write ``record`` as JSON atomically (NaN is written as null); a str is written as is."""
    text = record if isinstance(record, str) else json.dumps(_jsonable(record), indent=1,
                                                              allow_nan=False)
    _atomic_write(Path(path), lambda handle: handle.write(text.encode()))


class RecordText:
    """The JSON text of a run record whose ``steps`` only grow, each step encoded once.

    A run rewrites its record after every accepted step; encoding every step each time
    would make those writes quadratic in the number of steps (7 of the 42 s of the
    representative sector run, docs/performance.md).  The text has the record's other keys
    indented and one step per line, last; NaN is written as null.  A step must not change
    once it is in ``record["steps"]`` (a replaced step object is re-encoded).
    """

    def __init__(self) -> None:
        self._steps: list[tuple[dict, str]] = []

    def __call__(self, record: dict) -> str:
        """The JSON text of ``record``."""
        steps = record["steps"]
        kept = 0
        while kept < min(len(steps), len(self._steps)) and self._steps[kept][0] is steps[kept]:
            kept += 1
        self._steps[kept:] = [(step, json.dumps(_jsonable(step), separators=(",", ":"),
                                                allow_nan=False)) for step in steps[kept:]]
        head = json.dumps(_jsonable({k: v for k, v in record.items() if k != "steps"}),
                          indent=1, allow_nan=False)
        body = ",\n  ".join(text for _, text in self._steps)
        listed = f"[\n  {body}\n ]" if body else "[]"
        # ``head`` ends with "\n}" (the record always holds its schema and status).
        return f'{head[:-2]},\n "steps": {listed}\n}}'


def write_npz(path: Path, **arrays: np.ndarray) -> None:
    """Write arrays to an ``.npz`` file atomically."""
    _atomic_write(Path(path), lambda handle: np.savez(handle, **arrays))


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


#: The files a run of any kind (static, dynamic, Lamé) writes at the top of its folder.
RUN_FILES = ("result.json", "state.npz", "final.vtu", "final.npz", "shape.png", "top.png",
             "energy.png", "slopes.png", "extent.png", "wavenumber.png", "energies_time.png",
             "series.pvd")
#: The folder of a dynamic run's ParaView frames, ``frame_NNNNN.vtu`` (``series.pvd``).
FRAMES = "frames"
_FRAME = re.compile(r"frame_\d{5}\.(vtu|npz)")
#: A temporary file of an atomic write (:func:`_atomic_write`, :func:`write_vtu`) of ``name``.
_TEMPORARY = re.compile(r"\.(?P<name>.+?)(\.[^.]*\.tmp|\.tmp\.vtu)")


def is_run_file(folder: Path, path: Path) -> bool:
    """Whether ``path`` is a file a run writes into ``folder`` (:func:`prepare_folder`'s rule).

    These are the :data:`RUN_FILES` at the top of the folder, the frames
    ``frames/frame_NNNNN.vtu`` (and ``.npz``) of a dynamic run, and the temporary files an
    interrupted atomic write of any of them leaves (``.<name>.*.tmp``).
    """
    relative = Path(path).relative_to(folder)
    if len(relative.parts) == 2 and relative.parts[0] == FRAMES:
        name = relative.name
        match = _TEMPORARY.fullmatch(name)
        return bool(_FRAME.fullmatch(match["name"] if match else name))
    if len(relative.parts) != 1:
        return False
    match = _TEMPORARY.fullmatch(relative.name)
    return (match["name"] if match else relative.name) in RUN_FILES


def check_writable(path: Path) -> Path:
    """Refuse an output path that is a file or whose folder cannot be made or written.

    Nothing is created: the folder is made once there is something to write.

    Raises
    ------
    ValueError
        If ``path`` is a file, or the folder or its nearest existing parent is not a
        writable folder.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"output path {path} exists and is not a folder")
    existing = path
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"output path {path} cannot be created: {existing} is not a folder")
    try:  # the one reliable test of writability (permissions, read-only mounts, root)
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".annulus-probe-")
    except OSError as err:
        raise ValueError(f"output folder {path} cannot be written in {existing}: "
                         f"{err.strerror}") from None
    os.close(fd)
    os.unlink(probe)
    return path


def check_folder(path: Path, overwrite: bool) -> Path:
    """Refuse a run folder that is a file, cannot be written, or holds another run.

    Nothing is created: the folder is made by :func:`prepare_folder` once there is
    something to write.

    Raises
    ------
    ValueError
        As :func:`check_writable`, or if the folder holds a ``result.json`` and
        ``overwrite`` is False.
    """
    path = check_writable(path)
    if (path / "result.json").exists() and not overwrite:
        raise ValueError(f"output folder {path} holds another run; pass --overwrite to replace it")
    return path


def prepare_folder(path: Path, overwrite: bool) -> Path:
    """:func:`check_folder`, then create the folder and clear what a previous run left.

    It removes exactly the files a run of any kind writes (:func:`is_run_file`:
    the :data:`RUN_FILES`, the frames of a dynamic run and the temporary files of an
    interrupted write), so no file of the old run sits beside the new ``result.json``;
    the ``frames`` folder goes too once it is empty.  Every other file (a user's notes,
    plots, subfolders) is left alone.  A resumed run does not come here: its folder
    holds the checkpoint it continues.
    """
    path = check_folder(path, overwrite)
    path.mkdir(parents=True, exist_ok=True)
    frames = path / FRAMES
    candidates = [*path.iterdir(), *(frames.iterdir() if frames.is_dir() else [])]
    for file in candidates:
        if file.is_file() and not file.is_symlink() and is_run_file(path, file):
            file.unlink()
    if frames.is_dir() and not frames.is_symlink() and not any(frames.iterdir()):
        frames.rmdir()
    return path


def write_vtu(path: Path, points: np.ndarray, triangles: np.ndarray, **data) -> None:
    """Write a triangle mesh with point and cell data through meshio, atomically.

    ``data`` entries named ``cell_*`` are cell data (the prefix is dropped), others point data.
    """
    import meshio

    cells = {k[5:]: [np.asarray(v)] for k, v in data.items() if k.startswith("cell_")}
    point_data = {k: np.asarray(v) for k, v in data.items() if not k.startswith("cell_")}
    mesh = meshio.Mesh(points.T, [("triangle", triangles.T)], point_data=point_data,
                       cell_data=cells)
    tmp = Path(path).with_name(f".{Path(path).name}.tmp.vtu")
    mesh.write(tmp)
    os.replace(tmp, path)


def write_text(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) atomically, e.g. a ParaView ``.pvd`` index."""
    _atomic_write(Path(path), lambda handle: handle.write(text.encode()))
