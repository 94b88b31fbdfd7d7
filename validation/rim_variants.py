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
import sys
import time
from collections.abc import Callable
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


def slip_run(t: float, delta: float, mesh: tuple[int, int], mode: int = 12,
             states: Path | None = None,
             progress: Callable[[dict], None] = lambda run: None) -> dict:
    """A sliding rim on the full annulus (w = 1, a mode-``mode`` imperfection of 0.5 t).

    Per step: the wavenumbers of the outer and the middle ring (sign changes) and of the
    outer rim's Fourier spectrum, the localization (:func:`localization` in a window of
    width 2 pi / ``mode``), the energies, and at a snap the old branch's energy
    ``energy_before``.  ``states``: a folder for each step's state (``.npy``);
    ``progress`` is called with the run so far after each step.
    """
    scene = Scene(w=1.0, t=t, rim="slip", imperfection=f"mode {mode}", amplitude=0.5,
                  delta_max=delta, n_r=mesh[0], n_theta=mesh[1])
    setup, rows, tic = InnerLame(scene), [], time.perf_counter()

    def run(reason: str) -> dict:
        return {"t": t, "mesh": list(mesh), "steps": rows, "failure": reason,
                "wall_s": time.perf_counter() - tic}

    def record(step):
        measured = measure(setup, step.x, step.load)
        rows.append({"delta": step.load, "m": measured["m"], "m_mid": measured["m_mid"],
                     "m_fourier": measured["m_fourier"], "snap": step.snap,
                     "localization": localization(setup, step.x, mode),
                     "bending": measured["energy"]["bending"],
                     "stretching": measured["energy"]["stretching"],
                     "energy": step.solve.energy, "energy_before": step.energy_before,
                     "iterations": step.solve.iterations, "cutbacks": step.cutbacks})
        if states is not None:
            np.save(states / f"slip_t{t:g}_{mesh[0]}x{mesh[1]}_{len(rows):03d}.npy", step.x)
        print(f"slip t={t:g} {mesh[0]}x{mesh[1]} delta={step.load:.5g} m={measured['m']} "
              f"m_mid={measured['m_mid']} loc={rows[-1]['localization']:.3f} "
              f"snap={step.snap} it={step.solve.iterations} "
              f"{time.perf_counter() - tic:.0f}s", file=sys.stderr, flush=True)
        progress(run("running"))

    try:
        setup.follow(on_step=record)
        reason = ""
    except PathFailure as failure:  # the steps reached so far are the result
        reason = str(failure)
    return run(reason)


def slip_study(runs: tuple[tuple[float, tuple[int, int]], ...], delta: float,
               save: Callable[[dict], None] = lambda data: None,
               states: Path | None = None) -> dict:
    """:func:`slip_run` for each ``(t, (n_r, n_theta))``; ``save`` gets the data after each step."""
    data = {"delta": delta, "runs": {}}
    for t, mesh in runs:
        label = f"t = {t:g}, {mesh[0]} x {mesh[1]}"

        def progress(run, label=label):
            data["runs"][label] = run
            save(data)

        progress(slip_run(t, delta, mesh, states=states, progress=progress))
    return data


def lame_run(t: float, m: int, n_r: int, per_wavelength: int, tau_max: float = 1.9,
             step: float = 0.05) -> dict:
    """One path in tau (w = 1, T_out = 1 N/m, a one-wavelength sector of the imposed ``m``).

    Returns the steps (``tau``, the wrinkled extent ``L``, the energy of the whole annulus
    including the rim loads' potential, J) and the failure reason ("" when complete).
    """
    scene = Scene(w=1.0, t=t, problem="lame", tension_in=tau_max, tension_out=1.0,
                  imperfection=f"mode {m}", amplitude=0.1, sector=1, n_r=n_r,
                  n_theta=per_wavelength * m, first_step=step, max_step=step)
    setup, rows, tic = Lame(scene), [], time.perf_counter()

    def record(step):
        rows.append({"tau": step.load, "extent": wrinkled_extent(setup, step.x),
                     "energy": setup.copies * step.solve.energy, "snap": step.snap})
        print(f"lame t={t:g} m={m} {n_r}x{per_wavelength} tau={step.load:.3f} "
              f"L={rows[-1]['extent']:.4f} {time.perf_counter() - tic:.0f}s",
              file=sys.stderr, flush=True)

    try:
        setup.follow(on_step=record)
        reason = ""
    except PathFailure as failure:  # the steps reached so far are the result
        reason = str(failure)
    return {"t": t, "m": m, "n_r": n_r, "per_wavelength": per_wavelength,
            "bendability": 1.0 / scene.material.B, "steps": rows, "failure": reason,
            "wall_s": time.perf_counter() - tic}


def lame_study(runs: tuple[tuple[float, int, int, int], ...], tau_max: float,
               save: Callable[[dict], None] = lambda data: None) -> dict:
    """The wrinkled-zone extent against tau for each ``(t, m, n_r, per_wavelength)`` of ``runs``.

    ``save`` is called with the data so far after each run (nothing computed is lost).
    """
    data = {"tau_max": tau_max, "runs": {}}
    for t, m, n_r, per_wavelength in runs:
        label = f"t = {t:g}, m = {m}, {n_r} rows x {per_wavelength}/wavelength"
        data["runs"][label] = lame_run(t, m, n_r, per_wavelength, tau_max)
        save(data)
    return data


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
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    for k, (label, run) in enumerate(data["runs"].items()):
        d = np.array([r["delta"] for r in run["steps"]])
        snap = np.array([r["snap"] for r in run["steps"]], bool)
        for ax, key in zip(axes, ("m", "localization"), strict=True):
            y = np.array([r[key] for r in run["steps"]], float)
            ax.plot(d, y, ".-", color=f"C{k}", lw=0.8, label=label)
            ax.plot(d[snap], y[snap], "x", color=f"C{k}", ms=6)
    axes[0].set(xlabel=r"$\Delta$", ylabel="wavenumber m (outer rim sign changes)",
                xscale="log")
    axes[1].axhline(1 / 12, color="0.6", lw=0.8)
    axes[1].set(xlabel=r"$\Delta$", ylabel="bending share of the most loaded 1/12",
                xscale="log", ylim=(0, 1))
    axes[1].legend(fontsize=7, title="x: snap", title_fontsize=7)
    fig.suptitle("sliding rim, mode-12 imperfection of 0.5 t, w = 1")
    fig.tight_layout()
    fig.savefig(out / "scenes_slip.png", dpi=150)


def _plot_lame(data: dict, out: Path, plt) -> None:
    fig, ax = plt.subplots(figsize=(6, 4.2))
    tau = np.linspace(model.lame.threshold(1.0), data["tau_max"], 100)
    ax.plot(tau, model.lame.extent_lame(tau, 1.0), "k--", label="Lamé (near threshold)")
    ax.plot(tau, model.lame.extent_tension_field(tau, 1.0), "k-", label="tension field")
    thicknesses = sorted({run["t"] for run in data["runs"].values()}, reverse=True)
    meshes = sorted({(run["n_r"], run["per_wavelength"]) for run in data["runs"].values()})
    markers = "os^dv"
    for label, run in data["runs"].items():
        steps = [r for r in run["steps"] if r["tau"] >= 1.4]
        color = f"C{thicknesses.index(run['t'])}"
        marker = markers[meshes.index((run["n_r"], run["per_wavelength"])) % len(markers)]
        ax.plot([r["tau"] for r in steps], [r["extent"] for r in steps], marker + "-",
                color=color, ms=3, lw=0.7, mfc="none" if marker != "o" else color,
                label=label)
    ax.set(xlabel=r"$\tau = T_{in}/T_{out}$", ylabel="wrinkled-zone outer radius L",
           title="Lamé problem, w = 1: colour = thickness, marker = mesh")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "scenes_lame.png", dpi=150)


#: Slip: both thicknesses on the 8 x 192 mesh (16 elements per wavelength of mode 12), and
#: the thicker one again on 12 x 288 to check that the fold is resolved.
SLIP_RUNS = ((2.67e-3, (8, 192)), (1.33e-3, (8, 192)), (2.67e-3, (12, 288)))
#: Lamé: t over a decade, m scaled as Davidovitch et al.'s t**(-3/4) from m = 16 at t = 1e-3,
#: each at two meshes (rows, elements per wavelength); then two more wavenumbers at t = 1e-3.
LAME_RUNS = ((1e-3, 16, 8, 8), (1e-3, 16, 24, 16), (3.16e-4, 38, 8, 8), (3.16e-4, 38, 24, 16),
             (1e-4, 90, 8, 8), (1e-4, 90, 24, 16), (1e-3, 10, 8, 8), (1e-3, 26, 8, 8))
STUDIES = {
    "clamped": lambda quick, save: {
        "delta": 0.05 if quick else 0.1,
        "meshes": {f"{n}/wavelength, grading 0.6": clamped_study(0.05 if quick else 0.1, n, 0.6)
                   for n in ((8,) if quick else (12, 24))}},
    "slip": lambda quick, save: slip_study(((2.67e-3, (4, 96)),) if quick else SLIP_RUNS,
                                           0.03 if quick else 0.1, save),
    "lame": lambda quick, save: lame_study(((1e-3, 16, 8, 8),) if quick else LAME_RUNS, 1.9,
                                           save),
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
        path = out / f"scenes_{name}.json"

        def save(data, path=path):
            path.write_text(json.dumps(data, indent=1, default=float))

        data = STUDIES[name](args.quick, save)
        save(data)
        PLOTS[name](data, out, plt)


if __name__ == "__main__":
    main()
