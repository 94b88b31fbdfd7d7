"""Does the dynamic wavenumber arrest?  Slow ramps over the (t, w) cross.

Pal 2022 (arXiv:2211.12736) find that a sheet contracted slowly enough, with the kinetic
energy at most 5 % of the elastic after the onset, coarsens to an arrest wavelength
lambda* ~ w^(2/3) t^(1/3) Delta^(-1/6).  The grid (``validation.wavenumber_grid``) reads m
at Delta = 0.05 after a ramp of 0.05 per second on average, during a coarsening that has not
stopped.  This study ramps the rim ten times slower, Delta_max = 0.2 over T = 40 s (the
smooth step, 0.005 per second on average), with the grid's settings otherwise
(equal-weight random start in the band 2-60 at 0.01 t, average acceleration,
``step_tolerance`` 0.04, c = 5 1/s, full annulus), and ends every run at Delta = 0.1 on
that ramp (``end_delta``) but four, which run to the ramp's end:

- ``t{t}_w{w}_seed{s}``: the grid's cross (t = 5e-3, 2.5e-3, 1.25e-3 at w = 0.5; w = 0.25,
  1 at t = 5e-3) on its meshes, seeds 0 and 1; seed 0 of the centre (t = 5e-3, w = 0.5)
  and of the thinnest sheet (t = 1.25e-3, whose m moved by one at Delta = 0.038) run to
  Delta = 0.2;
- ``ramp{T}_seed0``: the centre at T = 16 and 100 s, to Delta = 0.2: an arrested m does not
  depend on the ramp;
- ``mesh288_seed0``: the centre at 12 x 288, 1.5 times finer both ways.

For each case the table has the sign count m of w on the outer rim and the dominant Fourier
mode of w - w0 at Delta = 0.025, 0.05, 0.1 and 0.2 (``marks``, None where the run did not
get there), the Delta from which the sign count holds its final value (``held_from``) and
the factor ``delta_reached / held_from``: a complete run is **arrested** when that factor is
at least 3 (m constant over a factor 3 in Delta); ``held_within_one_from`` is the Delta from
which it stays within one of the final value.  The kinetic criterion: the largest K/E
after the onset (the first step with max |w - w0| > t) and the Delta after which K/E stays at
or below 5 %.  The fits take m at Delta = 0.1 (``fit_delta``) of every run of the cross
that got there (a run to the ramp's end passes 0.1 step for step as one ended there):
ordinary least squares of log m on log t and log w (``wavenumber_grid.fit``; every seed a
point), and the Delta exponent log(m(0.1) / m(0.1 / 3)) / log 3, against Pal 2022's -1/3,
-2/3 and +1/6 for m.

Run: ``python -m validation.wavenumber_arrest [--out DIR] [--only CASE ...] [--no-run]
[--quick]``.  Writes ``DIR/arrest.json``, ``DIR/arrest.csv`` and ``DIR/arrest.png``; the
cases run one after the other in this process, each in ``DIR/CASE``, and a complete run
there with the same scene is read instead of rerun (an interrupted one, continued with
``annulus run --resume DIR/CASE``, enters the table as a partial row; a complete one that
ended at Delta = 0.1 is extended to the ramp's end when its case runs on), so several
processes with ``--only`` share the work.  ``--quick`` runs a small version (2 x 32 and 2 x 48
meshes, Delta to 0.01 and 0.02) in seconds; its numbers mean nothing about the sheet.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from validation.wavenumber_convergence import run_case, run_study, study_parser
from validation.wavenumber_grid import BASE as GRID_BASE
from validation.wavenumber_grid import POINTS, fit

#: The grid's settings with the slow ramp to 0.2, ended at 0.1 (the centre's seed 0 runs on
#: to the ramp's end).
BASE = {**GRID_BASE, "delta_max": 0.2, "ramp_time": 40.0, "end_delta": 0.1}
#: ``end_delta`` of a run to the ramp's end (the scene's default).
RAMP_END = 1.0
#: Arrest: m constant over at least this factor in Delta.
ARREST_FACTOR = 3.0
FULL = {"points": POINTS, "seeds": (0, 1), "mesh": (12, 288), "ramps": (16.0, 100.0),
        "marks": (0.025, 0.05, 0.1, 0.2), "fit_delta": 0.1, "base": BASE}
QUICK = {"points": ((5e-3, 0.5, 2, 32), (2.5e-3, 0.5, 2, 48), (5e-3, 1.0, 2, 32),
                    (5e-3, 0.25, 2, 32)),
         "seeds": (0,), "mesh": (3, 48), "ramps": (0.5,), "marks": (0.0025, 0.005, 0.01, 0.02),
         "fit_delta": 0.01, "base": {**BASE, "ramp_time": 1.0, "delta_max": 0.02,
                                     "end_delta": 0.01, "mode_band": [2, 12],
                                     "output_every": 1000}}
#: The m axis' labels (log scale).
TICKS = (6, 8, 10, 12, 15, 20, 25, 30, 40)
COLUMNS = ["case", "t", "w", "mesh", "seed", "ramp_time", "status", "delta_reached",
           "m_sign", "m_fourier_dw", "marks", "m_sign_fit", "m_fourier_dw_fit", "held_from",
           "held_factor", "held_within_one_from", "arrested",
           "onset_delta", "kinetic_max_after_onset", "delta_below_criterion", "steps",
           "factorizations", "cpu_s"]


def cases(study: dict) -> dict[str, dict]:
    """The scene overrides of every case, by name: seed 0 of the cross first."""
    def point(t, w, n_r, n_theta, seed, **extra):
        return {**study["base"], "t": t, "w": w, "n_r": n_r, "n_theta": n_theta,
                "seed": seed, **extra}

    out = {}
    for seed in study["seeds"]:
        for t, w, n_r, n_theta in study["points"]:
            out[f"t{t:g}_w{w:g}_seed{seed}"] = point(t, w, n_r, n_theta, seed)
    centre, thinnest = study["points"][0], min(study["points"], key=lambda point: point[0])
    for t, w, *_ in (centre, thinnest):
        out[f"t{t:g}_w{w:g}_seed0"]["end_delta"] = RAMP_END
    for ramp in study["ramps"]:
        out[f"ramp{ramp:g}_seed0"] = point(*centre, 0, ramp_time=ramp, end_delta=RAMP_END)
    out[f"mesh{study['mesh'][1]}_seed0"] = point(*centre[:2], *study["mesh"], 0)
    return out


def m_at(history: list[list], delta: float, column: int = 2) -> int | None:
    """The m of ``history`` rows ``[delta, m_fourier_dw, m_sign]`` at ``delta`` (the last
    step at or before it), None if the run did not reach it; column 2 is the sign count."""
    if history[-1][0] < delta * (1 - 1e-9):
        return None
    return [h for h in history if h[0] <= delta * (1 + 1e-9)][-1][column]


def held_from(history: list[list], column: int = 2, within: int = 0) -> float:
    """The smallest Delta from which the m of ``column`` stays within ``within`` of its
    final value (0: at it)."""
    final, start = history[-1][column], history[-1][0]
    for h in reversed(history):
        if abs(h[column] - final) > within:
            break
        start = h[0]
    return start


def row(name: str, overrides: dict, out: Path, study: dict, run: bool) -> dict | None:
    """The table row of one case (run or read back in ``out/name``)."""
    summary = run_case(name, overrides, out, study["marks"][0], run=run)
    if summary is None:
        return None
    history, at = summary["history"], study["fit_delta"]
    start = float(held_from(history))
    factor = float(summary["delta_reached"]) / start if start > 0 else math.inf
    return {**summary, "t": overrides["t"], "w": overrides["w"],
            "ramp_time": overrides["ramp_time"],
            "marks": {f"{d:g}": [m_at(history, d), m_at(history, d, 1)]
                      for d in study["marks"]},
            "m_sign_fit": m_at(history, at), "m_fourier_dw_fit": m_at(history, at, 1),
            "m_sign_fit_early": m_at(history, at / ARREST_FACTOR),
            "held_from": start, "held_factor": factor,
            "held_within_one_from": float(held_from(history, within=1)),
            "arrested": bool(summary["status"] == "complete" and factor >= ARREST_FACTOR)}


def on_cross(rows: list[dict], study: dict) -> list[dict]:
    """The runs of the cross that reached the fit's Delta (the mesh and ramp variants
    excluded); a run to the ramp's end passes it step for step as a run ended there."""
    names = {f"t{t:g}_w{w:g}_seed{s}" for t, w, *_ in study["points"] for s in study["seeds"]}
    return [r for r in rows if r["case"] in names and r["m_sign_fit"] is not None]


def delta_exponent(rows: list[dict]) -> dict | None:
    """log(m(D) / m(D / 3)) / log 3 of the sign count at the fit's Delta D: mean and spread."""
    values = [math.log(r["m_sign_fit"] / r["m_sign_fit_early"]) / math.log(ARREST_FACTOR)
              for r in rows if r["m_sign_fit_early"]]
    if not values:
        return None
    return {"runs": len(values), "mean": float(np.mean(values)),
            "stdev": float(np.std(values, ddof=1)) if len(values) > 1 else None}


def write(rows: list[dict], study: dict, out: Path) -> dict:
    """``arrest.json`` (rows with their m histories, the fits) and ``arrest.csv``."""
    cross = on_cross(rows, study)
    fits = {"delta": study["fit_delta"], "m_sign": fit(cross, "m_sign_fit"),
            "m_fourier_dw": fit(cross, "m_fourier_dw_fit"),
            "lambda_out": fit(cross, "m_sign_fit", outer=True),
            "delta_exponent": delta_exponent(cross), "runs": len(cross)}
    (out / "arrest.json").write_text(
        json.dumps({"base": study["base"], "rows": rows, "fits": fits}, indent=1))
    with open(out / "arrest.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    return fits


def plot(rows: list[dict], study: dict, fits: dict, out: Path) -> None:
    """The sign count against Delta of every run (log-log, with Pal 2022's +1/6), and the
    final m against t (w = 0.5) and against w (t = 5e-3) with the fitted exponents."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for i, r in enumerate(rows):
        delta, _, m_sign = zip(*r["history"], strict=True)
        axes[0].loglog(delta, m_sign, color=f"C{i % 10}", lw=0.8, drawstyle="steps-post",
                       label=r["case"])
    finals = [r["m_sign"] for r in rows]
    if finals:  # Pal's slope through the runs' median final m at the fit's Delta
        d = np.array([study["marks"][0], study["base"]["delta_max"]])
        axes[0].loglog(d, np.median(finals) * (d / study["fit_delta"]) ** (1 / 6), "k:",
                       label="Pal 2022: m ~ Delta^(1/6)")
    axes[0].set_xlim(study["marks"][0] / 10, study["base"]["delta_max"] * 1.1)
    axes[0].set(xlabel="Delta", ylabel="m (sign changes of w on the outer rim)")
    axes[0].legend(fontsize=5, ncol=2)
    t0, w0 = study["points"][0][:2]
    cross = on_cross(rows, study)
    for ax, key, fixed, slope in ((axes[1], "t", ("w", w0), -1 / 3),
                                  (axes[2], "w", ("t", t0), -2 / 3)):
        arm = [r for r in cross if r[fixed[0]] == fixed[1]]
        for r in arm:
            ax.loglog([r[key]], [r["m_sign_fit"]], "o", color=f"C{r['seed']}", mfc="none")
        if arm:
            x = np.array(sorted({r[key] for r in arm}))
            mid = np.exp(np.mean(np.log([r["m_sign_fit"] for r in arm])))
            xm = np.exp(np.mean(np.log(x)))
            ax.loglog(x, mid * (x / xm) ** slope, "k:", label=f"Pal 2022: slope {slope:.2f}")
            if fits["m_sign"]:
                b, e = fits["m_sign"][f"exponent_{key}"], fits["m_sign"][f"error_{key}"]
                ax.loglog(x, mid * (x / xm) ** b, "k-", lw=1, label=f"fit: {b:.2f} +- {e:.2f}")
            ax.legend(fontsize=7)
        ax.set(xlabel=f"{key} ({fixed[0]} = {fixed[1]:g})",
               ylabel=f"m at Delta = {study['fit_delta']:g} (sign count; colour: seed)")
    for ax in axes:  # after the log axes exist: plain labels, no minor ones
        ax.set_yticks(TICKS, [f"{m}" for m in TICKS])
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    fig.tight_layout()
    fig.savefig(out / "arrest.png", dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Run (or read back) the cases, write the table, the fits and the plot."""
    args = study_parser(__doc__, "runs/wavenumber_arrest").parse_args(argv)
    study = QUICK if args.quick else FULL
    return run_study("wavenumber_arrest", args, cases(study),
                     lambda name, overrides, out, run: row(name, overrides, out, study, run),
                     lambda rows, out: write(rows, study, out),
                     lambda rows, fits, out: plot(rows, study, fits, out), COLUMNS)


if __name__ == "__main__":
    sys.exit(main())
