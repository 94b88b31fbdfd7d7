"""Rim variants and the Lamé problem: the studies of docs/scenes.md.

``python -m validation.rim_variants [--quick] [--only NAME ...] [--out DIR]`` runs three
studies (``clamped``, ``slip``, ``lame``) and writes each one's data to
``DIR/scenes_NAME.json`` (after every run, and for ``slip`` after every step, so that nothing
computed is lost) and its plot ``DIR/scenes_NAME.png``; progress goes to stderr:

1. **clamped vs inner Lamé**: the paper's representative sample (w = 1, t = 6.67e-4,
   m = 25, one-wavelength sector) at the same Delta with both rims; the ring-averaged
   hoop strain against r - 1, the width of the compressed boundary layer next to the
   rim (where the mean hoop strain is below half its rim value) and the energies;
2. **slip**: full annuli with a mode-12 imperfection and a sliding rim for two
   thicknesses (``SLIP_RUNS``); per step the wavenumber, the creases of the angular
   bending profile, the localization (the share of the bending energy in the most loaded
   1/12 of the circumference: 1/12 for twelve equal wrinkles, 1 for a single fold) and
   the energies, with the snaps and the old branch's energy;
3. **Lamé tension**: the wrinkled-zone extent L (``annulus.observe.wrinkled_zone``)
   against tau for thicknesses over a decade, each at two meshes, and the energies of
   other imposed wavenumbers (``LAME_RUNS``), with the Lamé and the tension-field
   predictions (``model.lame``).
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
from annulus.observe.measurements import measure, nodal_fields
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


def equivalent_width(distance: np.ndarray, hoop: np.ndarray, delta: float,
                     reach: float = 0.05) -> float:
    """Width of a layer at the rim's full compression ``delta`` holding the same hoop strain.

    ``int_0^reach |<eps_tt>| dr / delta`` over the element rings whose outer edge lies within
    ``reach`` of the rim (ring edges recovered from the ring centres ``distance``, the first
    edge at the rim).  Unlike :func:`layer_width`, which is tied to the first ring's value,
    it converges when the rows are graded ever more toward the rim.
    """
    edges = [0.0]
    for centre in distance:
        edges.append(2.0 * centre - edges[-1])
    outer = np.array(edges[1:])
    inside = outer <= reach * (1 + 1e-9)
    return float(np.sum((np.abs(hoop) * np.diff(edges))[inside]) / delta)


def clamped_study(delta: float, per_wavelength: int, grading: float,
                  rims: tuple[str, ...] = ("inner-lame", "clamped")) -> dict:
    """The ``rims`` on the representative sample at ``delta``, rows graded toward the rim."""
    out = {}
    for rim in rims:
        scene = Scene(**REPRESENTATIVE, rim=rim, delta_max=delta, grading=grading,
                      elements_per_wavelength=per_wavelength)
        setup, tic = InnerLame(scene), time.perf_counter()
        x = setup.follow()[-1].x
        distance, hoop = hoop_strain_profile(setup, x)
        measured = measure(setup, x, delta)
        out[rim] = {"distance": distance.tolist(), "hoop_strain": hoop.tolist(),
                    "layer_width": layer_width(distance, hoop), "rim_hoop_strain": hoop[0],
                    "equivalent_width": equivalent_width(distance, hoop, delta),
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


def angular_bending(setup, x: np.ndarray) -> np.ndarray:
    """Bending energy of each of the mesh's ``n_theta`` columns of elements (by centroid angle)."""
    bending = setup.problem.element_energies(x)["bending"]
    centroid = setup.mesh.p[:, setup.mesh.t].mean(axis=1)
    n = setup.scene.n_theta
    theta = np.arctan2(centroid[1], centroid[0]) % (2 * np.pi)
    return np.bincount(np.minimum((theta * n / (2 * np.pi)).astype(int), n - 1), bending, n)


def creases(profile: np.ndarray) -> tuple[int, float]:
    """Creases of a periodic angular profile and its peak-to-mean ratio.

    A crease is a local maximum above a quarter of the largest one: the count follows
    the wrinkles while they are equal and drops as they collapse onto a few.
    """
    peaks = ((profile > np.roll(profile, 1)) & (profile >= np.roll(profile, -1))
             & (profile > 0.25 * profile.max()))
    return int(peaks.sum()), float(profile.max() / profile.mean())


def slip_run(t: float, delta: float, mesh: tuple[int, int], mode: int = 12,
             states: Path | None = None,
             progress: Callable[[dict], None] = lambda run: None) -> dict:
    """A sliding rim on the full annulus (w = 1, a mode-``mode`` imperfection of 0.5 t).

    Per step: the wavenumbers of the outer and the middle ring (sign changes) and of the
    outer rim's Fourier spectrum, the localization (:func:`localization` in a window of
    width 2 pi / ``mode``), the creases of the angular bending profile (:func:`creases`),
    the energies, and at a snap the old branch's energy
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
                     **dict(zip(("creases", "peak_to_mean"),
                                creases(angular_bending(setup, step.x)), strict=True)),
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
        # At the end of a branch the solve descends through negative curvature but needs more
        # than its 30 iterations; with the default min_step the path spends about seven
        # cut-backs of 30 iterations each before the snap descent (Delta = 0.0185 at 8 x 192).
        setup.follow(on_step=record, min_step=1e-4)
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
    including the rim loads' potential and its bending and stretching parts, J) and the
    failure reason ("" when complete).
    """
    scene = Scene(w=1.0, t=t, problem="lame", tension_in=tau_max, tension_out=1.0,
                  imperfection=f"mode {m}", amplitude=0.1, sector=1, n_r=n_r,
                  n_theta=per_wavelength * m, first_step=step, max_step=step)
    setup, rows, tic = Lame(scene), [], time.perf_counter()

    def record(step):
        energies = setup.problem.element_energies(step.x)
        rows.append({"tau": step.load, "extent": wrinkled_extent(setup, step.x),
                     "energy": setup.copies * step.solve.energy, "snap": step.snap,
                     "bending": setup.copies * float(energies["bending"].sum()),
                     "stretching": setup.copies * float(energies["stretching"].sum())})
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
    fig, ax = plt.subplots(figsize=(6, 4))
    for mesh, rims in data["meshes"].items():
        for rim, run in rims.items():
            width = equivalent_width(run["distance"], run["hoop_strain"], data["delta"])
            ax.plot(run["distance"], run["hoop_strain"], "o-", ms=3,
                    label=f"{rim}, {mesh} (half-width {run['layer_width']:.3f}, "
                          f"equivalent {width:.4f})")
    ax.set(xlabel="distance from the inner rim $r - 1$", xscale="log",
           ylabel=r"mean hoop strain $\epsilon_{\theta\theta}$",
           title=f"representative sample, $\\Delta$ = {data['delta']:g}")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "scenes_clamped.png", dpi=150)


def _plot_slip(data: dict, out: Path, plt) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for k, (label, run) in enumerate(data["runs"].items()):
        steps, color = run["steps"], f"C{k}"
        d = np.array([r["delta"] for r in steps])
        snap = np.array([r["snap"] for r in steps], bool)
        axes[0].plot(d, [r["creases"] for r in steps], ".-", color=color, lw=0.8,
                     label=f"{label}: creases")
        axes[0].plot(d, [r["m"] for r in steps], "--", color=color, lw=0.8,
                     label=f"{label}: m (outer rim)")
        loc = np.array([r["localization"] for r in steps])
        axes[1].plot(d, loc, ".-", color=color, lw=0.8, label=label)
        axes[1].plot(d[snap], loc[snap], "x", color=color, ms=6)
        energy = np.array([r["energy"] for r in steps])
        axes[2].plot(d, energy, ".-", color=color, lw=0.8, label=label)
        before = np.array([r["energy_before"] for r in steps])
        axes[2].plot(d[snap], before[snap], "o", mfc="none", color=color, ms=5)
    axes[0].set(xlabel=r"$\Delta$", ylabel="count", xscale="log")
    axes[0].legend(fontsize=6)
    axes[1].axhline(1 / 12, color="0.6", lw=0.8)
    axes[1].set_title("x: snap", fontsize=8)
    axes[2].set_title("o: the old branch at a snap", fontsize=8)
    axes[1].set(xlabel=r"$\Delta$", ylabel="bending share, most loaded 1/12",
                xscale="log", ylim=(0, 0.5))
    axes[2].set(xlabel=r"$\Delta$", ylabel="energy (J)",
                xscale="log", yscale="log")
    axes[2].legend(fontsize=7)
    fig.suptitle("sliding rim, mode-12 imperfection of 0.5 t, w = 1")
    fig.tight_layout()
    fig.savefig(out / "scenes_slip.png", dpi=150)


def plot_slip_shapes(data: dict, states: Path, out: Path, plt) -> None:
    """Deflection and bending-energy density of the first slip run at four steps.

    The steps: the first, the last before and the first after the snap with the largest
    rise of the localization, and the last (states as saved by :func:`slip_run`).
    """
    run = next(iter(data["runs"].values()))
    steps, (n_r, n_theta) = run["steps"], run["mesh"]
    setup = InnerLame(Scene(w=1.0, t=run["t"], rim="slip", imperfection="mode 12",
                            amplitude=0.5, n_r=n_r, n_theta=n_theta, delta_max=0.04))
    jumps = [steps[i]["localization"] - steps[i - 1]["localization"]
             if steps[i]["snap"] and i else -1.0 for i in range(len(steps))]
    snap = int(np.argmax(jumps))
    chosen = [0, snap - 1, snap, len(steps) - 1]
    p, triangles = setup.mesh.p, setup.mesh.t.T
    d1, d2 = (p[:, setup.mesh.t[k]] - p[:, setup.mesh.t[0]] for k in (1, 2))
    area = 0.5 * np.abs(d1[0] * d2[1] - d1[1] * d2[0])
    fig, axes = plt.subplots(2, 4, figsize=(12, 6))
    for k, i in enumerate(chosen):
        x = np.load(states / f"slip_t{run['t']:g}_{n_r}x{n_theta}_{i + 1:03d}.npy")
        _, w = nodal_fields(setup, x)
        top = axes[0, k].tripcolor(p[0], p[1], triangles, w, shading="gouraud", cmap="RdBu_r")
        bending = setup.problem.element_energies(x)["bending"] / area
        bottom = axes[1, k].tripcolor(p[0], p[1], triangles, facecolors=bending, cmap="magma")
        axes[0, k].set_title(f"w, $\\Delta$ = {steps[i]['delta']:.4g}", fontsize=8)
        axes[1, k].set_title(f"bending density, {steps[i]['creases']} creases", fontsize=8)
        for ax, image in ((axes[0, k], top), (axes[1, k], bottom)):
            ax.set_aspect("equal")
            ax.set_axis_off()
            fig.colorbar(image, ax=ax, shrink=0.7)
    fig.suptitle(f"sliding rim, t = {run['t']:g}, {n_r} x {n_theta}")
    fig.tight_layout()
    fig.savefig(out / "scenes_slip_shapes.png", dpi=120)


def _plot_lame(data: dict, out: Path, plt) -> None:
    fig, ax = plt.subplots(figsize=(6, 4.2))
    tau = np.linspace(model.lame.threshold(1.0), data["tau_max"], 100)
    ax.plot(tau, model.lame.extent_lame(tau, 1.0), "k--", label="Lamé (near threshold)")
    ax.plot(tau, model.lame.extent_tension_field(tau, 1.0), "k-", label="tension field")
    thicknesses = sorted({run["t"] for run in data["runs"].values()}, reverse=True)
    meshes = sorted({(run["n_r"], run["per_wavelength"]) for run in data["runs"].values()})
    markers = "os^dv"
    # The crossover at the scaled wavenumber: the first m run at each thickness; the other
    # wavenumbers are compared by their energies (docs/scenes.md).
    scaled = {}
    for run in data["runs"].values():
        scaled.setdefault(run["t"], run["m"])
    for label, run in data["runs"].items():
        if run["m"] != scaled[run["t"]]:
            continue
        steps = [r for r in run["steps"] if r["tau"] >= 1.55]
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


BOTH = ("inner-lame", "clamped")
#: Clamped: both rims at rows graded 0.6 (s**2 law, graded()), then the clamped rim alone on
#: rows graded ever more toward the rim until the boundary layer's width converges.
CLAMPED_MESHES = ((12, 0.6, BOTH), (24, 0.6, BOTH), (24, 0.9, ("clamped",)),
                  (24, 0.97, ("clamped",)))
#: Slip: both thicknesses on the 8 x 192 mesh (16 elements per wavelength of mode 12): about
#: 15 minutes each to Delta = 0.04 on one core of a loaded machine.
SLIP_RUNS = ((2.67e-3, (8, 192)), (1.33e-3, (8, 192)))
#: Lamé: t over a decade, m scaled as Davidovitch et al.'s B**(-1/4) ~ t**(-3/4) from m = 16
#: at t = 1e-3, each at two meshes (rows, elements per wavelength), the thinnest at a third;
#: then two more wavenumbers at t = 1e-3 and at t = 1e-4 on the finer mesh.
LAME_RUNS = ((1e-3, 16, 8, 8), (1e-3, 16, 24, 16), (3.16e-4, 38, 8, 8), (3.16e-4, 38, 24, 16),
             (1e-4, 90, 8, 8), (1e-4, 90, 24, 16), (1e-4, 90, 48, 24),
             (1e-3, 10, 24, 16), (1e-3, 26, 24, 16), (1e-4, 50, 24, 16), (1e-4, 160, 24, 16))
STUDIES = {
    "clamped": lambda quick, save, states: {
        "delta": 0.05 if quick else 0.1,
        "meshes": {f"{n}/wavelength, grading {g}": clamped_study(0.05 if quick else 0.1, n, g,
                                                                  rims)
                   for n, g, rims in (((8, 0.6, BOTH),) if quick else CLAMPED_MESHES)}},
    "slip": lambda quick, save, states: slip_study(
        ((2.67e-3, (4, 96)),) if quick else SLIP_RUNS, 0.03 if quick else 0.04, save, states),
    "lame": lambda quick, save, states: lame_study(
        ((1e-3, 16, 8, 8),) if quick else LAME_RUNS, 1.9, save),
}
PLOTS = {"clamped": _plot_clamped, "slip": _plot_slip, "lame": _plot_lame}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse meshes, short paths")
    parser.add_argument("--only", nargs="+", choices=sorted(STUDIES), default=sorted(STUDIES))
    parser.add_argument("--out", default="docs/img", help="folder for the data and the plots")
    parser.add_argument("--states", help="folder for the slip runs' states; draws their shapes")
    args = parser.parse_args(argv)
    states = Path(args.states) if args.states else None
    if states is not None:
        states.mkdir(parents=True, exist_ok=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for name in args.only:
        path = out / f"scenes_{name}.json"

        def save(data, path=path):
            path.write_text(json.dumps(data, indent=1, default=float))

        data = STUDIES[name](args.quick, save, states)
        save(data)
        PLOTS[name](data, out, plt)
        if name == "slip" and states is not None:
            plot_slip_shapes(data, states, out, plt)


if __name__ == "__main__":
    main()
