"""What every figure shares: run sizes, the runs themselves, fits and the three output files.

A figure module builds its data from model predictions and simulation runs, draws one
matplotlib figure in the paper's layout and hands both, with its ``comparison`` rows, to
:func:`write_outputs`.  Simulation cases are scene dictionaries run by :func:`run_cases`,
each in its own folder ``OUT/cases/<id>/`` whose id is a hash of the full scene
(:mod:`annulus.sweep`), so figures that share a case (Fig. 4b, 4c, 5, S5b use the same
samples) compute it once and a rerun computes nothing.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import model

from .. import io
from ..scenes import ONE_PERCENT_RESOLUTION, InnerLame, discretize, load_scene


class FigureError(RuntimeError):
    """A figure cannot be made (a run failed, a fit has too few points); nothing is written."""


@dataclass(frozen=True)
class Size:
    """How finely a figure is computed.

    Attributes
    ----------
    name : str
        ``full`` or ``quick``.
    elements_per_wavelength : int
        Mesh resolution of every run (``n_theta = N m``, ``n_r = N w``).
    max_step : float
        Largest contraction increment of the path.
    samples : int
        How many of Fig. 4b's samples are run (the first ones of its list).
    amplitudes : tuple of float
        Imperfection amplitudes (units of t) of Fig. 5's amplitude series.
    kinematics : str
        The scene key ``kinematics`` of every run: ``"fvk"`` (default) or ``"exact"``
        (docs/exact.md).
    """

    name: str
    elements_per_wavelength: int
    max_step: float
    samples: int
    amplitudes: tuple[float, ...]
    kinematics: str = "fvk"

    @property
    def resolves_energy(self) -> bool:
        """Whether the mesh resolves the outer-region energy and the rim strains.

        That takes :data:`~annulus.scenes.ONE_PERCENT_RESOLUTION` elements per wavelength
        (1 % on the outer energy, docs/performance.md); a coarser mesh is stiffer, and the
        comparisons that need those values are marked ``resolved: false``
        (docs/figures.md, "Quick figures").
        """
        return self.elements_per_wavelength >= ONE_PERCENT_RESOLUTION


#: The 1 %-accurate mesh (docs/performance.md) and the paper's sample counts.
FULL = Size("full", ONE_PERCENT_RESOLUTION, 0.02, 16, (5.0, 1.0, 0.2, 0.05))
#: ``--quick`` (what the tests run, docs/figures.md "Quick figures"): a coarse mesh (8 per
#: wavelength), six of Fig. 4b's samples (the sixth is Fig. 4a's run, so ``figure all
#: --quick`` runs no extra case for it) and three amplitudes for Fig. 5.
QUICK = Size("quick", 8, 0.03, 6, (5.0, 1.0, 0.2))
SIZES = {s.name: s for s in (FULL, QUICK)}


def sample_scene(w: float, t: float, m: int, size: Size, amplitude: float = 5.0) -> dict:
    """A one-wavelength sector of a ``mode m`` scene at ``size``'s mesh (the paper's Δ = 0.267).

    The quasi-static path keeps the wavenumber of the imposed imperfection, so the paper's
    ``m`` is imposed; one wavelength with cyclic ties is the explicitly periodic state the
    paper promotes with its periodic initial perturbation (Sec. "Comparing simulated ...").
    """
    return {"w": w, "t": t, "imperfection": f"mode {m}", "amplitude": amplitude, "sector": 1,
            "elements_per_wavelength": size.elements_per_wavelength,
            "max_step": size.max_step, "kinematics": size.kinematics}


def run_cases(cases: list[dict], out: Path, workers: int = 2,
              scheduler: str | None = None) -> list[dict]:
    """Run every scene of ``cases`` with :func:`annulus.sweep.run_sweep` and return their records.

    The sweep folder is ``out`` itself: runs land in ``out/cases/<id>/`` (reused when
    complete, resumed when interrupted) and ``out/catalog.csv`` keeps a row for every case
    of the folder, this call's and earlier ones'.

    Returns
    -------
    list of dict
        The final ``result.json`` of each case, in order, with its ``folder`` added.

    Raises
    ------
    FigureError
        If a case does not complete; the runs already done stay in ``out/cases/``.
    """
    from ..sweep import run_sweep

    rows = run_sweep(cases, Path(out), workers=workers, scheduler=scheduler)
    failed = [r for r in rows if r["status"] != "complete"]
    if failed:
        raise FigureError(f"{len(failed)} of {len(rows)} runs failed, first {failed[0]['id']}: "
                          f"{failed[0]['reason']} (folder {failed[0]['folder']})")
    return [{**json.loads((Path(r["folder"]) / "result.json").read_text()), "folder": r["folder"]}
            for r in rows]


def final_state(record: dict) -> tuple[InnerLame, np.ndarray]:
    """The discretized scene and final state vector of a completed run.

    The scene is rebuilt from the run's ``params`` by :func:`annulus.scenes.discretize`, the
    function ``annulus run`` built it with: an
    :class:`~annulus.scenes.exact_sheet.ExactInnerLame` for ``kinematics = "exact"`` (its
    state holds the three displacement components in Argyris), an
    :class:`~annulus.scenes.inner_lame.InnerLame` otherwise.
    """
    setup = discretize(load_scene(None, record["params"]))
    with np.load(Path(record["folder"]) / "final.npz") as data:
        return setup, data["x"]


def line_fit(x: np.ndarray, y: np.ndarray) -> dict:
    """Least-squares line ``y = slope x + intercept`` with the standard errors of both."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3:
        raise FigureError(f"a line fit needs at least 3 points, got {x.size}")
    from scipy.stats import linregress

    fit = linregress(x, y)
    return {"slope": float(fit.slope), "slope_err": float(fit.stderr),
            "intercept": float(fit.intercept), "intercept_err": float(fit.intercept_stderr),
            "n": int(x.size)}


def degrees(rad: float) -> float:
    """Radians to degrees (for tables and plots only)."""
    return float(np.degrees(rad))


def fixed(value: float, digits: int = 4) -> str:
    """``value`` with ``digits`` decimals, without the sign of a value that rounds to zero."""
    text = f"{value:.{digits}f}"
    return text.lstrip("-") if float(text) == 0.0 else text


#: What the table shows instead of a value its figure's size cannot resolve.
NOT_RESOLVED = "not resolved at this size"


def coarse_note(size: Size) -> str:
    """Why a value that needs the resolved energy or strain is not resolved at ``size``."""
    return (f"{size.elements_per_wavelength} elements per wavelength, below the "
            f"{ONE_PERCENT_RESOLUTION} that resolve the outer energy to 1 %: the coarse mesh "
            "is stiffer (docs/figures.md, \"Quick figures\")")


def row(quantity: str, paper, ours, note: str, resolved: bool = True) -> dict:
    """One comparison row: the paper's value, this project's, and what explains the difference.

    ``resolved`` False marks a value the figure's size cannot resolve (a coarse mesh, an
    amplitude series that is not monotonic): the JSON keeps the value with
    ``resolved: false``, the table and the image say it is not resolved instead of showing it.
    """
    return {"quantity": quantity, "paper": paper, "this_project": ours, "note": note,
            "resolved": bool(resolved)}


def _cell(value) -> str:
    if isinstance(value, float):
        return "–" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def markdown_table(comparison: list[dict]) -> str:
    """The comparison rows as a markdown table."""
    lines = ["| quantity | paper | this project | note |", "|---|---|---|---|"]
    lines += [f"| {r['quantity']} | {_cell(r['paper'])} | "
              f"{_cell(r['this_project']) if r.get('resolved', True) else NOT_RESOLVED} | "
              f"{r['note']} |" for r in comparison]
    return "\n".join(lines) + "\n"


def pyplot():
    """matplotlib's pyplot on the Agg backend (imported here: no side effect at import)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def run_warnings(records: Sequence[dict]) -> list[dict]:
    """The validity warnings of the runs behind a figure, one entry per warning.

    Each run checks where its results leave their range of validity
    (:mod:`annulus.observe.validity`, ``warnings`` of its ``result.json``); a figure that
    uses the run passes them on, so a comparison row is never read without them.
    """
    return [{"case": Path(r["folder"]).name, "w": r["params"]["w"], "t": r["params"]["t"],
             "imperfection": r["params"]["imperfection"], "warning": text}
            for r in records for text in r.get("warnings", [])]


def write_outputs(out: Path, name: str, title: str, fig, data: dict,
                  comparison: list[dict], size: Size, records: Sequence[dict] = ()) -> dict:
    """Write ``fig<name>.png``, ``.json`` (data and comparison) and ``.md`` into ``out``.

    ``records`` are the runs the figure used: their validity warnings (:func:`run_warnings`)
    go into the JSON (``run_warnings``) and under the table of the ``.md``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if size.kinematics != "fvk":  # FvK is the paper-comparison default; say when it is not
        fig.text(0.99, 0.005, f"{size.kinematics} kinematics", ha="right", va="bottom",
                 fontsize=7)
    unresolved = [r["quantity"] for r in comparison if not r.get("resolved", True)]
    if unresolved:  # below the axes' labels, in a strip made for it
        fig.subplots_adjust(bottom=min(fig.subplotpars.bottom + 0.06, 0.5))
        fig.text(0.01, 0.005, f"{size.name} size: not resolved: {'; '.join(unresolved)}",
                 ha="left", va="bottom", fontsize=6, color="C3", wrap=True)
    fig.savefig(out / f"fig{name}.png", dpi=120)
    pyplot().close(fig)
    record = {"figure": name, "title": title, "size": size.name,
              "elements_per_wavelength": size.elements_per_wavelength,
              "kinematics": size.kinematics, **data, "comparison": comparison,
              "run_warnings": (warnings := run_warnings(records))}
    io.write_json(out / f"fig{name}.json", record)
    text = (f"# Fig. {name}: {title}\n\nSize `{size.name}` "
            f"({size.elements_per_wavelength} elements per wavelength, {size.kinematics} "
            f"kinematics). Data: `fig{name}.json`.\n\n"
            + (f"Rows marked *{NOT_RESOLVED}* need a value this size cannot resolve "
               "(docs/figures.md, \"Quick figures\"); the JSON keeps it with "
               "`resolved: false`.\n\n" if unresolved else "")
            + markdown_table(comparison))
    if warnings:
        text += ("\nValidity warnings of the runs (`run_warnings` in the JSON):\n\n"
                 + "".join(f"- `cases/{v['case']}` (w = {v['w']:g}, t = {v['t']:g}, "
                           f"{v['imperfection']}): {v['warning']}\n" for v in warnings))
    (out / f"fig{name}.md").write_text(text)
    return record


def flat_layout(w: float, m: int) -> dict:
    """The flat cone-triangle layout (Fig. 2b, SI Fig. 4) as polygons, for any ``m >= 2``.

    The :math:`2m` triangles stand on the sides of the regular :math:`2m`-gon inscribed in the
    unit circle, height ``w``; the sector between two neighbours has its vertex at the shared
    polygon vertex, radius :math:`R_f` and angle
    :math:`\\phi_f = \\pi/m + 2\\arctan(h/2w)` (:class:`model.FlatGeometry`).  Unlike
    :func:`model.flat_geometry` it also draws ``m < m_min(w)``, where :math:`\\phi_f > \\pi`
    and the construction fails (SI Fig. 4, right).
    """
    half = np.pi / (2 * m)
    h = 2 * np.sin(half)
    phi_f = np.pi / m + 2 * np.arctan2(h, 2 * w)
    r_f = np.hypot(w, h / 2)
    corners = np.pi / m * np.arange(2 * m)
    vertex = np.stack([np.cos(corners), np.sin(corners)], axis=1)
    triangles, sectors = [], []
    for k in range(2 * m):
        a, b = vertex[k], vertex[(k + 1) % (2 * m)]
        mid = 0.5 * (a + b)
        apex = mid + w * mid / np.linalg.norm(mid)
        triangles.append(np.array([a, b, apex]))
    for k in range(2 * m):
        v = vertex[k]
        start = np.arctan2(*(triangles[k - 1][2] - v)[::-1])
        arc = start + np.linspace(0.0, phi_f, 40)
        sectors.append(np.vstack([v, v + r_f * np.stack([np.cos(arc), np.sin(arc)], axis=1)]))
    return {"triangles": triangles, "sectors": sectors, "phi_f": float(phi_f),
            "R_f": float(r_f), "S": float(r_f * phi_f), "m_min": model.m_min(w)}


def draw_flat_layout(ax, w: float, m: int) -> dict:
    """Draw :func:`flat_layout` on ``ax`` (triangles coloured, sectors white) and return it."""
    from matplotlib.collections import PolyCollection

    layout = flat_layout(w, m)
    ax.add_collection(PolyCollection(layout["sectors"], facecolors="white",
                                     edgecolors="0.4", linewidths=0.6, alpha=0.6))
    colours = pyplot().get_cmap("tab20")(np.arange(2 * m) % 20)
    ax.add_collection(PolyCollection(layout["triangles"], facecolors=colours,
                                     edgecolors="k", linewidths=0.6))
    theta = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(theta), np.sin(theta), "k:", lw=0.7)
    ax.plot((1 + w) * np.cos(theta), (1 + w) * np.sin(theta), "k--", lw=0.7)
    lim = 1.05 * (1 + max(w, layout["R_f"]))
    ax.set(xlim=(-lim, lim), ylim=(-lim, lim), aspect="equal", xticks=[], yticks=[])
    return layout


class ModelOnSheet:
    """The cone-triangle surface read at material points of the flat sheet.

    The model maps its flat layout isometrically onto the 3-D surface, so every material
    point ``X`` of the annulus inside the layout has a model height and a label (triangle or
    cone).  :meth:`heights` reads them with the model rotated by ``phi`` about the axis.
    """

    def __init__(self, delta: float, w: float, m: int, resolution: int = 12) -> None:
        from matplotlib.tri import LinearTriInterpolator, Triangulation

        self.surface = model.surface(delta, w, m, resolution=resolution)
        flat = self.surface.flat_points
        self._tri = Triangulation(flat[:, 0], flat[:, 1], self.surface.triangles)
        self._z = LinearTriInterpolator(self._tri, self.surface.points[:, 2])
        self._finder = self._tri.get_trifinder()
        self.m = m

    def heights(self, X: np.ndarray, phi: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Model height (NaN outside the layout) and label (-1 outside) at points ``X`` (2, n)."""
        c, s = np.cos(-phi), np.sin(-phi)
        x, y = c * X[0] - s * X[1], s * X[0] + c * X[1]
        z = np.ma.filled(self._z(x, y), np.nan)
        cell = self._finder(x, y)
        label = np.where(cell >= 0, self.surface.labels[np.maximum(cell, 0)], -1)
        return np.asarray(z, float), label

    def best_rotation(self, X: np.ndarray, z: np.ndarray) -> dict:
        """Rotation ``phi`` (one wavelength 2π/m searched) minimizing the RMS height difference.

        Both height fields are taken relative to their mean over the compared points (the
        sheet's rim may slide along the cylinder axis; the model's height origin is its own).
        ``phi`` is returned as the rotation nearest zero, in ``[-π/m, π/m)``: a ``mode m``
        imperfection puts a crest at θ = 0 where the unrotated model has one, so the best
        rotation lies close to zero and, reported in ``[0, 2π/m)``, would land at either
        end of the wavelength (0 or 2π/m, the same rotation) from one mesh or run to another.
        """
        from scipy.optimize import minimize_scalar

        def rms(phi: float) -> float:
            zm, _ = self.heights(X, phi)
            ok = np.isfinite(zm)
            diff = (zm[ok] - zm[ok].mean()) - (z[ok] - z[ok].mean())
            return float(np.sqrt(np.mean(diff**2)))

        period = 2 * np.pi / self.m
        grid = np.linspace(0.0, period, 97)[:-1]
        values = [rms(p) for p in grid]
        k = int(np.argmin(values))
        step = grid[1] - grid[0]
        best = minimize_scalar(rms, bounds=(grid[k] - step, grid[k] + step), method="bounded")
        zm, _ = self.heights(X, best.x)
        ok = np.isfinite(zm)
        phi = (best.x + period / 2) % period - period / 2
        return {"phi": float(phi), "rms": float(best.fun),
                "covered": float(ok.mean()), "rms_height": float(np.std(z[ok]))}
