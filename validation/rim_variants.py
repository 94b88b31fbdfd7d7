"""Rim variants and the Lamé problem: the studies of docs/scenes.md.

``python -m validation.rim_variants [--quick] [--only NAME ...] [--out DIR]`` runs three
studies (``clamped``, ``slip``, ``lame``) and writes each one's data to
``DIR/scenes_NAME.json`` as soon as it is done, and its plot ``DIR/scenes_NAME.png``:

1. **clamped vs inner Lamé**: the paper's representative sample (w = 1, t = 6.67e-4,
   m = 25, one-wavelength sector) at the same Delta with both rims; the ring-averaged
   hoop strain against r - 1, the width of the compressed boundary layer next to the
   rim (where the mean hoop strain is below half its rim value) and the energies;
2. **slip**: full annuli with a mode-12 imperfection and a sliding rim for two
   thicknesses; the wavenumber and the localization (the share of the bending energy in
   the most loaded 1/12 of the circumference: 1/12 for twelve equal wrinkles, 1 for a
   single fold) against Delta;
3. **Lamé tension**: the wrinkled-zone extent L (``annulus.observe.wrinkled_zone``)
   against tau for several thicknesses, with the Lamé and the tension-field predictions
   (``model.lame``); the imposed wavenumber is the lowest-energy one at the largest tau
   among a few candidates.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import model
from annulus.observe.measurements import measure
from annulus.observe.wrinkled_zone import ring_hoop_means, wrinkled_extent
from annulus.scenes import InnerLame, Scene
from annulus.scenes.lame import Lame
from annulus.solve.continuation import PathFailure

REPRESENTATIVE = dict(w=1.0, t=6.67e-4, imperfection="mode 25", sector=1)


def hoop_strain_profile(setup, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ring-centre ``r - 1`` and the area-weighted mean FvK hoop strain of each element ring."""
    radii, mean = ring_hoop_means(setup, setup.problem.fields(x).eps)
    return radii - 1.0, mean


def layer_width(distance: np.ndarray, hoop: np.ndarray) -> float:
    """Distance from the rim at which the mean hoop compression falls to half its rim value."""
    half = 0.5 * hoop[0]
    beyond = np.flatnonzero(hoop > half)
    if beyond.size == 0:
        return float(distance[-1])
    j = int(beyond[0])
    return float(np.interp(half, [hoop[j - 1], hoop[j]], [distance[j - 1], distance[j]]))


def clamped_study(delta: float, per_wavelength: int, grading: float) -> dict:
    """Both rims on the representative sample at ``delta``, rows graded toward the rim."""
    out = {}
    for rim in ("inner-lame", "clamped"):
        scene = Scene(**REPRESENTATIVE, rim=rim, delta_max=delta, grading=grading,
                      elements_per_wavelength=per_wavelength)
        setup, tic = InnerLame(scene), time.perf_counter()
        x = setup.follow()[-1].x
        distance, hoop = hoop_strain_profile(setup, x)
        measured = measure(setup, x, delta)
        out[rim] = {"distance": distance.tolist(), "hoop_strain": hoop.tolist(),
                    "layer_width": layer_width(distance, hoop), "rim_hoop_strain": hoop[0],
                    "energy": measured["energy"], "m": measured["m"],
                    "alpha_out": measured["alpha_out"], "wall_s": time.perf_counter() - tic}
    return out


def localization(setup, x: np.ndarray, m: int) -> float:
    """Share of the bending energy in the most loaded window of width 2 pi / m."""
    bending = setup.problem.element_energies(x)["bending"]
    centroid = setup.mesh.p[:, setup.mesh.t].mean(axis=1)
    theta = np.arctan2(centroid[1], centroid[0]) % (2 * np.pi)
    window = 2 * np.pi / m
    starts = np.linspace(0.0, 2 * np.pi, 4 * m, endpoint=False)
    shares = [bending[((theta - a) % (2 * np.pi)) < window].sum() for a in starts]
    return float(max(shares) / bending.sum())


def slip_study(thicknesses: tuple[float, ...], delta: float, mesh: tuple[int, int],
               mode: int = 12) -> dict:
    """Sliding rims on full annuli (w = 1, a mode-``mode`` imperfection of 0.5 t)."""
    out = {}
    for t in thicknesses:
        scene = Scene(w=1.0, t=t, rim="slip", imperfection=f"mode {mode}", amplitude=0.5,
                      delta_max=delta, n_r=mesh[0], n_theta=mesh[1])
        setup, rows, tic = InnerLame(scene), [], time.perf_counter()

        def record(step, setup=setup, rows=rows):
            measured = measure(setup, step.x, step.load)
            rows.append({"delta": step.load, "m": measured["m"], "snap": step.snap,
                         "localization": localization(setup, step.x, mode),
                         "bending": measured["energy"]["bending"],
                         "stretching": measured["energy"]["stretching"]})

        try:
            setup.follow(on_step=record)
            reason = ""
        except PathFailure as failure:  # the steps reached so far are the result
            reason = str(failure)
        out[f"{t:g}"] = {"steps": rows, "failure": reason, "wall_s": time.perf_counter() - tic}
    return out


def lame_study(thicknesses: tuple[float, ...], tau_max: float, modes: tuple[int, ...],
               n_r: int, per_wavelength: int) -> dict:
    """Wrinkled-zone extent against tau (w = 1, T_out = 1 N/m, one-wavelength sectors)."""
    out = {}
    for t in thicknesses:
        runs = {}
        for m in modes:
            scene = Scene(w=1.0, t=t, problem="lame", tension_in=tau_max, tension_out=1.0,
                          imperfection=f"mode {m}", amplitude=0.1, sector=1, n_r=n_r,
                          n_theta=per_wavelength * m, first_step=0.05, max_step=0.05)
            setup, rows, tic = Lame(scene), [], time.perf_counter()
            try:
                steps = setup.follow(on_step=lambda step, s=setup, rows=rows: rows.append(
                    {"tau": step.load, "extent": wrinkled_extent(s, step.x)}))
                energy, reason = setup.copies * steps[-1].solve.energy, ""
            except PathFailure as failure:
                energy, reason = float("nan"), str(failure)
            runs[m] = {"steps": rows, "energy": energy, "failure": reason,
                       "wall_s": time.perf_counter() - tic}
        complete = [m for m in runs if not runs[m]["failure"]]
        best = min(complete, key=lambda m: runs[m]["energy"]) if complete else None
        out[f"{t:g}"] = {"m": best, "bendability": 1.0 / Scene(t=t).material.B,
                         "runs": runs, "steps": runs[best]["steps"] if best else []}
    return out


def _plot_clamped(data: dict, out: Path, plt) -> None:
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for mesh, rims in data["meshes"].items():
        for rim, run in rims.items():
            ax.plot(run["distance"], run["hoop_strain"], "o-", ms=3,
                    label=f"{rim}, {mesh} (layer {run['layer_width']:.3f})")
    ax.set(xlabel="distance from the inner rim $r - 1$",
           ylabel=r"mean hoop strain $\epsilon_{\theta\theta}$",
           title=f"representative sample, $\\Delta$ = {data['delta']:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "scenes_clamped.png", dpi=150)


def _plot_slip(data: dict, out: Path, plt) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.2))
    for t, run in data["runs"].items():
        d = [r["delta"] for r in run["steps"]]
        axes[0].plot(d, [r["m"] for r in run["steps"]], ".-", label=f"t = {t}")
        axes[1].plot(d, [r["localization"] for r in run["steps"]], ".-", label=f"t = {t}")
    axes[0].set(xlabel=r"$\Delta$", ylabel="wavenumber m (sign changes)")
    axes[1].set(xlabel=r"$\Delta$", ylabel="bending share of the most loaded 1/12")
    axes[1].legend(fontsize=8)
    fig.suptitle("sliding rim")
    fig.tight_layout()
    fig.savefig(out / "scenes_slip.png", dpi=150)


def _plot_lame(data: dict, out: Path, plt) -> None:
    fig, ax = plt.subplots(figsize=(5, 3.5))
    tau = np.linspace(model.lame.threshold(1.0), data["tau_max"], 100)
    ax.plot(tau, model.lame.extent_lame(tau, 1.0), "k--", label="Lamé (near threshold)")
    ax.plot(tau, model.lame.extent_tension_field(tau, 1.0), "k-", label="tension field")
    for t, run in data["runs"].items():
        ax.plot([r["tau"] for r in run["steps"]], [r["extent"] for r in run["steps"]], "o",
                ms=3, label=f"t = {t} (m = {run['m']})")
    ax.set(xlabel=r"$\tau = T_{in}/T_{out}$", ylabel="wrinkled-zone outer radius L",
           title="Lamé problem, w = 1")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "scenes_lame.png", dpi=150)


STUDIES = {
    "clamped": lambda quick: {
        "delta": 0.05 if quick else 0.1,
        "meshes": {f"{n}/wavelength, grading 0.6": clamped_study(0.05 if quick else 0.1, n, 0.6)
                   for n in ((8,) if quick else (12, 24))}},
    "slip": lambda quick: {"runs": slip_study((2.67e-3,) if quick else (2.67e-3, 1.33e-3),
                                              0.03 if quick else 0.1,
                                              (4, 96) if quick else (8, 192))},
    "lame": lambda quick: {"tau_max": 1.9,
                           "runs": lame_study((1e-3,) if quick else (2e-3, 1e-3, 5e-4), 1.9,
                                              (16,) if quick else (12, 16, 20, 24, 32),
                                              8 if quick else 16, 8 if quick else 12)},
}
PLOTS = {"clamped": _plot_clamped, "slip": _plot_slip, "lame": _plot_lame}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse meshes, short paths")
    parser.add_argument("--only", nargs="+", choices=sorted(STUDIES), default=sorted(STUDIES))
    parser.add_argument("--out", default="docs/img", help="folder for the data and the plots")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for name in args.only:
        data = STUDIES[name](args.quick)
        (out / f"scenes_{name}.json").write_text(json.dumps(data, indent=1, default=float))
        PLOTS[name](data, out, plt)


if __name__ == "__main__":
    main()
