"""The stress matrix: the paper's (t, w) grid as sectors, edge cases, and the thin limit.

Each run is checked (completes, converged and stable, finite, energy monotone except at
snaps); ``stress.md`` lists every run and every failed check (docs/robustness.md).
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import numpy as np

from ..scenes.scene import ONE_PERCENT_RESOLUTION
from .common import THICKNESSES, WIDTHS, isolated, machine


def stress_mode(t: float) -> int:
    """Wavenumber of a stress run: the paper's range 7..35, log-interpolated in ``t``.

    ``m = 7 (2.67e-3 / t)^(ln 5 / ln 20)`` maps the thickest sheet to 7 and the thinnest
    (20 times thinner) to 35.  A short full-annulus run per (t, w) would pick m for each
    sheet, but its m depends on the imperfection (docs/observables.md), so a fixed rule
    makes the matrix reproducible.
    """
    return int(round(7 * (2.67e-3 / t) ** (np.log(5) / np.log(20))))


def stress_case(label: str, **kwargs) -> dict:
    """One stress run with its checks: completes, converged and stable, finite, monotone."""
    from annulus.observe.measurements import measure
    from annulus.scenes import InnerLame, Scene
    from annulus.solve.continuation import PathFailure

    tic = time.perf_counter()
    scene = Scene(**kwargs)
    setup = InnerLame(scene)
    try:
        steps = setup.follow()
        failure = ""
    except PathFailure as err:
        steps, failure = err.steps, str(err)
    wall = time.perf_counter() - tic
    row = {"label": label, "params": kwargs, "wall_s": wall, "steps": len(steps),
           "failure": failure}
    if not steps:
        row["checks"] = {"completes": False}
        return row
    last = measure(setup, steps[-1].x, steps[-1].load)
    energies = np.array([s.solve.energy for s in steps])
    snaps = np.array([s.snap for s in steps])
    drops = np.flatnonzero(np.diff(energies) < -1e-9 * np.abs(energies[1:]))
    outer = last["energy"]["bending_outer"] + last["energy"]["stretching_outer"]
    row.update({
        "cutbacks": sum(s.cutbacks for s in steps), "snaps": int(snaps.sum()),
        "negative_curvature_steps": sum(s.solve.negative_curvature_steps for s in steps),
        "newton_total": sum(s.solve.iterations for s in steps),
        "newton_median": statistics.median(s.solve.iterations for s in steps),
        "newton_max": max(s.solve.iterations for s in steps),
        "factorizations": sum(s.factorizations for s in steps),
        "m": last["m"], "energy": float(energies[-1]),
        "stretching_share_outer": last["energy"]["stretching_outer"] / outer,
        "alpha_in": last["alpha_in"], "alpha_out": last["alpha_out"],
        "model": {k: (last["model"] or {}).get(k) for k in ("alpha_in_fvk", "alpha_out")},
        "checks": {
            "completes": not failure and abs(steps[-1].load - scene.delta_max) < 1e-12,
            "converged_and_stable": all(s.stable for s in steps),
            "snaps_lower_the_energy": all(s.energy_before > s.solve.energy
                                          for s in steps if s.snap),
            "finite": bool(np.all([np.all(np.isfinite(s.x)) for s in steps])),
            "monotone_except_snaps": bool(np.all(snaps[drops + 1])),
        },
    })
    return row


def stress_runs(quick: bool) -> list[tuple[str, dict]]:
    """The stress matrix: the paper's (t, w) grid as sectors, plus edge cases."""
    runs = []
    grid_t = THICKNESSES[::2] if quick else THICKNESSES
    grid_w = WIDTHS[::2] if quick else WIDTHS
    for t in grid_t:
        m = stress_mode(t)
        for w in grid_w:
            n_r = max(6, int(round(12 * w / (2 * np.pi / m))) // 2)
            runs.append((f"grid t={t:g} w={w:g} m={m}", dict(
                w=w, t=t, imperfection=f"mode {m}", amplitude=5.0, n_r=min(n_r, 24),
                n_theta=12 * m, sector=1, delta_max=0.267)))
    base = dict(w=1.0, t=6.67e-4, imperfection="mode 25", sector=1, n_theta=25 * 12, n_r=12)
    runs.append(("coarse mesh (6 per wavelength)", {**base, "n_theta": 150, "n_r": 6,
                                                    "delta_max": 0.267}))
    runs.append(("delta_max = 0.4", {**base, "delta_max": 0.4}))
    for amplitude in (1e-3, 1e-1, 1.0):
        runs.append((f"amplitude {amplitude:g} t", {**base, "amplitude": amplitude,
                                                     "delta_max": 0.1}))
    for seed in (0, 1, 2):
        runs.append((f"random seed {seed}", dict(w=0.5, t=2.67e-3, imperfection="random",
                                                 mode_band=(6, 14), amplitude=5.0, seed=seed,
                                                 n_r=6, n_theta=120, delta_max=0.1)))
    return runs[:4] + runs[-6:-3] if quick else runs


def failed_runs(rows: list[dict]) -> list[dict]:
    """The runs of ``rows`` that did not pass every check (a run that raised has none)."""
    return [r for r in rows if not (r.get("checks") and all(r["checks"].values()))]


def run_stress(out: Path, quick: bool) -> list[dict]:
    """Run the stress matrix; write ``stress.md``, ``stress.json`` and the thin-limit plot.

    Returns
    -------
    list of dict
        Every run's row: the matrix, then the thin-limit runs.
    """
    out.mkdir(parents=True, exist_ok=True)
    rows = [isolated(stress_case, label=label, **kwargs) for label, kwargs in stress_runs(quick)]
    # At 12 elements per wavelength the thinnest sheets lock (docs/robustness.md); the trend
    # is measured at the 1 % resolution.
    thin = [isolated(stress_case, label=f"thin limit t={t:g}", w=1.0, t=t,
                     imperfection="mode 25", amplitude=5.0, sector=1,
                     elements_per_wavelength=ONE_PERCENT_RESOLUTION, delta_max=0.2)
            for t in (THICKNESSES[1:4] if quick else THICKNESSES)]
    (out / "stress.json").write_text(json.dumps({"runs": rows, "thin_limit": thin}, indent=1,
                                                default=float))
    (out / "stress.md").write_text(stress_markdown(rows, thin))
    _thin_plot(thin, out / "thin_limit.png")
    return rows + thin


def stress_markdown(rows: list[dict], thin: list[dict]) -> str:
    """The stress report: one row per run, its checks, and the failures."""
    lines = ["# annulus bench --stress", "", f"Machine: {machine()['platform']}.", "",
             "| run | steps | cutbacks | snaps | Newton (median, max) | factorizations | wall s | "
             "m | energy J | stretching share (outer) | alpha_in (FvK model) | "
             "alpha_out (model) | checks |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    failures = failed_runs(rows + thin)
    for r in rows + thin:
        checks = r.get("checks", {})
        ok = r not in failures
        if "error" in r or "m" not in r:
            lines.append(f"| {r.get('label')} | {r.get('steps', 0)} | | | | | "
                         f"{r.get('wall_s', 0):.0f} | | | | | | FAIL: "
                         f"{r.get('error') or r.get('failure')} |")
            continue
        model = r["model"]
        fmt = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
        lines.append(
            f"| {r['label']} | {r['steps']} | {r['cutbacks']} | {r['snaps']} | "
            f"{r['newton_total']} ({r['newton_median']:g}, {r['newton_max']}) | "
            f"{r['factorizations']} | {r['wall_s']:.0f} | {r['m']} | "
            f"{r['energy']:.3e} | {r['stretching_share_outer']:.2e} | {r['alpha_in']:.3f} "
            f"({fmt(model['alpha_in_fvk'])}) | {r['alpha_out']:.3f} ({fmt(model['alpha_out'])}) "
            f"| {'pass' if ok else 'FAIL ' + str(checks)} |")
    ok = [r for r in rows + thin if "factorizations" in r]
    lines += ["", f"Failures: {len(failures)}. Factorizations in total: "
              f"{sum(r['factorizations'] for r in ok)} over {sum(r['steps'] for r in ok)} steps."]
    for r in failures:
        lines.append(f"- {r.get('label')}: {r.get('error') or r.get('failure') or r.get('checks')}")
    return "\n".join(lines) + "\n"


def _thin_plot(thin: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in thin if "stretching_share_outer" in r]
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.loglog([r["params"]["t"] for r in ok], [r["stretching_share_outer"] for r in ok], "o-")
    ax.set_xlabel("thickness t (m)")
    ax.set_ylabel("stretching share of outer-region energy")
    ax.set_title(f"w = 1, m = 25, Delta = 0.2, {ONE_PERCENT_RESOLUTION} per wavelength")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

