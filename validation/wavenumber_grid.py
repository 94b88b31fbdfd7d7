"""The dynamic protocol's wavenumber over a (t, w) grid, and its ramp and damping dependence.

The final m of ``--protocol dynamic`` from a random start, 3 seeds, over
the paper's (t, w) range, fitted against Pal 2022's arrest wavelength
lambda* ~ w^(2/3) t^(1/3) Delta^(-1/6) (arXiv:2211.12736), and its dependence on the ramp
time T and the damping c.  Every case is one ``annulus run`` with the settings at which the
medium scene's m is converged in the time step and spread 14-15 over three seeds
(docs/wavenumber_study.md, "Convergence in the time step"): average acceleration,
``step_tolerance`` 0.04, c = 5 1/s, the rim ramped to Delta_max = 0.1 over T = 2 s, full
annulus, ``random`` imperfection at 0.01 t.  Three changes, all for the grid:

- the band of the random start is 2-60 (the medium study's 2-30 ends just above its onset
  mode, 23-29, and would cap a thinner or narrower sheet's finer onset);
- its weights are equal (``random_weights = "equal"``, random phases): with the default
  normal weights one k dominates a seed's start (seed 0: k = 14, twice the next in 2-30),
  and the final m of seed 0 is that k at every point run (the ``normal_*`` cases);
- every run ends at Delta = 0.05 (``end_delta``: the first half of the same ramp, step for
  step).  On the medium scene the Fourier m of w - w0 at Delta = 0.05 equals the one at
  Delta = 0.1 in all three seeds (14, 14, 15), and half the ramp is half the cost.

The grid is a cross through the medium scene (t = 5e-3, w = 0.5): t = 2.5e-3 and 1.25e-3 at
w = 0.5 (the paper's thickest two, 2.67e-3 and 1.33e-3, rounded to halvings), w = 0.25 and 1
at t = 5e-3; n_r = 16 w (the medium scene's radial spacing) and n_theta = 192, 288 or 384
so that the finer onset wrinkles keep about as many elements as the medium scene's.  At the
centre, seed 0 is also run at T = 1 and 4 s and at c = 0 and 20 1/s, and seed 0 of the first
four points with the default normal weights (``normal_*``, outside the fit).

For each case the table has the m at Delta = 0.05 (sign changes of w on the outer rim; the
dominant Fourier mode of w - w0 there), the m at Delta = 0.025, the energy, the kinetic
criterion, the cost.  The fit is ordinary least squares of log m on log t and log w over
the grid's complete runs (every seed a point), with standard errors from the residuals;
for the wavelength on the outer rim, lambda_out = 2 pi (1 + w) / m, the same fit gives its
exponents.  Pal 2022's prediction for m: t^(-1/3), and w^(-2/3) if lambda* is the
wavelength at the inner rim (lambda_out's w exponent is then 2/3 + the slope of log(1 + w)).

Run: ``python -m validation.wavenumber_grid [--out DIR] [--only CASE ...] [--no-run]
[--quick]``. Writes ``DIR/grid.json``, ``DIR/grid.csv`` and ``DIR/grid.png``.  The cases run
one after the other in this process, each in ``DIR/CASE``; a complete run there with the same
scene is read instead of rerun (an interrupted one enters the table as a partial row, outside
the fit), so several processes with ``--only`` share the work.  ``--quick``
runs a small version (2 x 32 / 2 x 48 meshes, T = 0.3 s, Delta to 0.01) in seconds; its
numbers mean nothing about the sheet.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from validation.wavenumber_convergence import run_case, run_study, study_parser

#: The grid protocol: the medium study's converged settings, the 2-60 band with equal
#: weights, ended at 0.05.
BASE = {"imperfection": "random", "amplitude": 0.01, "mode_band": [2, 60],
        "random_weights": "equal", "delta_max": 0.1, "end_delta": 0.05, "protocol": "dynamic",
        "ramp_time": 2.0, "damping": 5.0, "scheme": "average_acceleration",
        "step_tolerance": 0.04}
#: (t, w, n_r, n_theta) of the cross; the first is the centre.
POINTS = ((5e-3, 0.5, 8, 192), (2.5e-3, 0.5, 8, 288), (1.25e-3, 0.5, 8, 384),
          (5e-3, 0.25, 4, 288), (5e-3, 1.0, 16, 192))
FULL = {"points": POINTS, "seeds": (0, 1, 2), "ramp_times": (1.0, 4.0),
        "dampings": (0.0, 20.0), "normal": POINTS[:4], "base": BASE, "early": 0.025}
QUICK = {"points": ((5e-3, 0.5, 2, 32), (2.5e-3, 0.5, 2, 48), (5e-3, 1.0, 2, 32)),
         "seeds": (0, 1), "ramp_times": (0.6,), "dampings": (0.0,), "early": 0.005,
         "normal": ((5e-3, 0.5, 2, 32),),
         "base": {**BASE, "ramp_time": 0.3, "delta_max": 0.02, "end_delta": 0.01,
                  "mode_band": [2, 12], "output_every": 1000}}
COLUMNS = ["case", "t", "w", "mesh", "seed", "ramp_time", "damping", "random_weights", "status",
           "delta_reached", "m_sign", "m_fourier_dw", "m_sign_early", "m_fourier_dw_early",
           "energy_elastic", "kinetic_max_after_onset", "onset_delta", "steps",
           "factorizations", "cpu_s"]


def cases(study: dict) -> dict[str, dict]:
    """The scene overrides of every case, by name: seed 0 everywhere first, then the rest."""
    def point(t, w, n_r, n_theta, seed, **extra):
        return {**study["base"], "t": t, "w": w, "n_r": n_r, "n_theta": n_theta,
                "seed": seed, **extra}

    out = {}
    for seed in study["seeds"]:
        for t, w, n_r, n_theta in study["points"]:
            out[f"t{t:g}_w{w:g}_seed{seed}"] = point(t, w, n_r, n_theta, seed)
        if seed == study["seeds"][0]:  # the centre's ramp and damping, right after seed 0
            centre = study["points"][0]
            for ramp in study["ramp_times"]:
                out[f"ramp{ramp:g}_seed{seed}"] = point(*centre, seed, ramp_time=ramp)
            for damping in study["dampings"]:
                out[f"damping{damping:g}_seed{seed}"] = point(*centre, seed, damping=damping)
    for t, w, n_r, n_theta in study["normal"]:  # the default weights: the leak of seed 0's peak
        out[f"normal_t{t:g}_w{w:g}_seed0"] = point(t, w, n_r, n_theta, 0,
                                                   random_weights="normal")
    return out


def row(name: str, overrides: dict, out: Path, early: float, run: bool) -> dict | None:
    """The table row of one case (run or read back in ``out/name``), with its point and
    protocol."""
    summary = run_case(name, overrides, out, early, run=run)
    if summary is None:
        return None
    return {**summary, "t": overrides["t"], "w": overrides["w"],
            "ramp_time": overrides["ramp_time"], "damping": overrides["damping"],
            "random_weights": overrides["random_weights"],
            "m_sign_early": summary["m_sign_compare"],
            "m_fourier_dw_early": summary["m_fourier_dw_compare"]}


def on_grid(rows: list[dict], base: dict) -> list[dict]:
    """The complete runs of the grid protocol (the ramp, damping and weight variants excluded)."""
    return [r for r in rows if r["status"] == "complete" and r["ramp_time"] == base["ramp_time"]
            and r["damping"] == base["damping"] and r["random_weights"] == base["random_weights"]]


def fit(rows: list[dict], key: str = "m_fourier_dw", outer: bool = False) -> dict | None:
    """Least squares log y = a + b log t + c log w (y = m, or lambda_out with ``outer``).

    Returns the exponents of t and w with their standard errors (from the residual variance,
    n - 3 degrees of freedom), the residual RMS in log y, and the number of points; None
    with fewer than 4 points or fewer than two distinct t or w.
    """
    t, w, m = (np.array([r[k] for r in rows], float) for k in ("t", "w", key))
    if len(m) < 4 or len(set(t)) < 2 or len(set(w)) < 2:
        return None
    y = np.log(2 * np.pi * (1 + w) / m) if outer else np.log(m)
    a = np.column_stack([np.ones_like(t), np.log(t), np.log(w)])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    residual = y - a @ coef
    dof = len(y) - 3
    variance = float(residual @ residual) / dof if dof else math.nan
    errors = np.sqrt(np.diag(variance * np.linalg.inv(a.T @ a)))
    return {"quantity": "lambda_out" if outer else key, "points": len(y),
            "exponent_t": float(coef[1]), "error_t": float(errors[1]),
            "exponent_w": float(coef[2]), "error_w": float(errors[2]),
            "prefactor": float(np.exp(coef[0])), "rms_log": float(np.sqrt(np.mean(residual**2)))}


def delta_exponent(rows: list[dict], early: float, late: float) -> dict | None:
    """log(m(late) / m(early)) / log(late / early) of the Fourier m, mean and spread."""
    values = [math.log(r["m_fourier_dw"] / r["m_fourier_dw_early"]) / math.log(late / early)
              for r in rows if r["m_fourier_dw_early"]]
    if not values:
        return None
    return {"early": early, "late": late, "runs": len(values), "mean": float(np.mean(values)),
            "stdev": float(np.std(values, ddof=1)) if len(values) > 1 else None}


def write(rows: list[dict], study: dict, out: Path) -> dict:
    """``grid.json`` (rows with their m histories, the fits) and ``grid.csv``; the fits."""
    grid = on_grid(rows, study["base"])
    fits = {"m_fourier_dw": fit(grid), "m_sign": fit(grid, "m_sign"),
            "lambda_out": fit(grid, outer=True),
            "delta": delta_exponent(grid, study["early"], study["base"]["end_delta"])}
    (out / "grid.json").write_text(
        json.dumps({"base": study["base"], "rows": rows, "fits": fits}, indent=1))
    with open(out / "grid.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    return fits


def plot(rows: list[dict], study: dict, fits: dict, out: Path) -> None:
    """m against t (centre w) and against w (centre t) with the fit and Pal 2022's slopes;
    the Fourier m against Delta of every run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    t0, w0 = study["points"][0][:2]
    grid = on_grid(rows, study["base"])
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for ax, key, fixed, slope in ((axes[0], "t", ("w", w0), -1 / 3),
                                  (axes[1], "w", ("t", t0), -2 / 3)):
        arm = [r for r in grid if r[fixed[0]] == fixed[1]]
        for r in arm:
            ax.loglog([r[key]], [r["m_fourier_dw"]], "o", color=f"C{r['seed']}", mfc="none")
            ax.loglog([r[key]], [r["m_sign"]], "x", color=f"C{r['seed']}")
        if arm:
            x = np.array(sorted({r[key] for r in arm}))
            mid = np.exp(np.mean(np.log([r["m_fourier_dw"] for r in arm])))
            xm = np.exp(np.mean(np.log(x)))
            ax.loglog(x, mid * (x / xm) ** slope, "k:", label=f"Pal 2022: slope {slope:.2f}")
            for measure, style in (("m_fourier_dw", "-"), ("m_sign", "--")):
                f = fits[measure]
                if f:
                    b = f[f"exponent_{key}"]
                    ax.loglog(x, mid * (x / xm) ** b, "k" + style, lw=1,
                              label=f"fit ({measure}): {b:.2f} +- {f[f'error_{key}']:.2f}")
            ax.set_xticks(x, [f"{v:g}" for v in x])
        ax.set_yticks([8, 10, 12, 15, 20, 25, 30, 40], ["8", "10", "12", "15", "20", "25",
                                                         "30", "40"])
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel(f"{key} ({fixed[0]} = {fixed[1]:g})")
        ax.set_ylabel("m at the end (o: Fourier of w - w0, x: sign changes)")
        if arm:
            ax.legend(fontsize=7)
    for i, r in enumerate(rows):
        delta, m_dw, _ = zip(*r["history"], strict=True)
        axes[2].semilogx(delta, m_dw, color=f"C{i % 10}", lw=0.8, drawstyle="steps-post",
                         label=r["case"])
    axes[2].set_xlim(1e-3, study["base"]["end_delta"] * 1.05)
    axes[2].xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes[2].set_xlabel("Delta")
    axes[2].set_ylabel("Fourier m of w - w0 on the outer rim")
    axes[2].legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "grid.png", dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Run (or read back) the cases, write the table, the fits and the plot."""
    args = study_parser(__doc__, "runs/wavenumber_grid").parse_args(argv)
    study = QUICK if args.quick else FULL
    return run_study("wavenumber_grid", args, cases(study),
                     lambda name, overrides, out, run: row(
                         name, overrides, out, study["early"], run),
                     lambda rows, out: write(rows, study, out),
                     lambda rows, fits, out: plot(rows, study, fits, out), COLUMNS)


if __name__ == "__main__":
    sys.exit(main())
