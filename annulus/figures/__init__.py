"""The paper's figures, one command each: ``annulus figure NAME [--quick] [--out DIR]``.

Each module makes one figure and writes ``figNAME.png`` (the paper's layout and labels),
``figNAME.json`` (the plotted data and a ``comparison`` list of {quantity, paper,
this_project, note}) and ``figNAME.md`` (that table).  Simulation runs go into
``DIR/cases/<id>/`` and are shared between figures.  See ``docs/figures.md``.
"""

from __future__ import annotations

import time
from pathlib import Path

from .. import io
from . import fig2b, fig3, fig4a, fig4b, fig4c, fig5, figS4, figS5a, figS5b, lame_extent
from .common import FULL, QUICK, SIZES, FigureError, Size, run_cases

#: Figure name -> module with ``cases(size) -> list[dict]`` (its runs) and
#: ``make(out, size) -> dict``, in the paper's order; then the figures beyond the paper.
FIGURES = {"2b": fig2b, "3": fig3, "4a": fig4a, "4b": fig4b, "4c": fig4c, "5": fig5,
           "S4": figS4, "S5a": figS5a, "S5b": figS5b, "lame-extent": lame_extent}

__all__ = ["FIGURES", "FULL", "QUICK", "SIZES", "FigureError", "Size", "choices", "make_figure"]


def make_figure(name: str, out: Path, size: Size = FULL, workers: int = 2,
                scheduler: str | None = None) -> list[dict]:
    """Make figure ``name`` (or every figure for ``"all"``) into ``out``.

    The runs of all requested figures go first into one :func:`annulus.sweep.run_sweep`
    (``workers`` local processes, or the Dask cluster at ``scheduler``); each figure then
    reads its runs from ``out/cases``.

    Returns
    -------
    list of dict
        The JSON record of each figure made, with its ``wall_s``, the number of simulation
        runs of the call (``runs``: none for model-only figures) and their ``runs_wall_s``.

    Raises
    ------
    ValueError
        Unknown figure name, or ``out`` cannot be a writable folder (nothing is run).
    FigureError
        A run failed or a fit is impossible; earlier runs stay in ``out/cases``.
    """
    names = list(FIGURES) if name == "all" else [name]
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure {name!r}; choose one of {choices()}")
    io.check_writable(Path(out))  # the figures' and their runs' folder, not a run's own
    tic = time.perf_counter()
    scenes = []
    for n in names:
        scenes += [s for s in FIGURES[n].cases(size) if s not in scenes]
    if scenes:
        run_cases(scenes, Path(out), workers=workers, scheduler=scheduler)
    runs_s = time.perf_counter() - tic
    records = []
    for n in names:
        tic = time.perf_counter()
        record = FIGURES[n].make(Path(out), size)
        records.append({**record, "wall_s": time.perf_counter() - tic, "runs_wall_s": runs_s,
                        "runs": len(scenes)})
    return records


def choices() -> str:
    """The names ``annulus figure`` takes: every figure of :data:`FIGURES`, or ``all``."""
    return f"{', '.join(FIGURES)} or all"
