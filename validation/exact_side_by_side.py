"""FvK and exact kinematics side by side on one scene: the comparison of docs/exact_comparison.md.

Two runs of the same scene, one per kinematics, e.g. the paper's representative sample::

    annulus run --w 1 --t 6.67e-4 --imperfection "mode 25" --sector 1 \\
        --elements-per-wavelength 16 --out runs/rep16_fvk
    annulus run --w 1 --t 6.67e-4 --imperfection "mode 25" --sector 1 \\
        --elements-per-wavelength 16 --kinematics exact --out runs/rep16_exact
    python -m validation.exact_side_by_side runs/rep16_fvk runs/rep16_exact \\
        --plot docs/img/exact_side_by_side.png

prints a markdown table at a few contractions (each run's steps interpolated linearly in
Delta) and the Fig. 5 slope ratio of each run, and draws the comparison.  The references:

- ``alpha_in``: the paper's ``cos alpha = 1 - Delta`` (inextensible cone, 3-D lengths)
  and FvK's isometry ``tan alpha = sqrt(2 Delta) / (1 - Delta)`` (``model`` keys
  ``alpha_in`` and ``alpha_in_fvk``);
- ``alpha_out``: the cone-triangle model's (``model.predictions``);
- the residual hoop strain: the paper's fit ``0.24 m^2 t^2 / (1 + w)^2`` (Eq.
  bendingStrain, ``model`` key ``residual_strain``);
- Fig. 5's ratio ``U_model / U_sim``: slopes of least-squares lines over
  ``Delta >= 0.05`` of the cone model's bending energy and of the simulated outer-region
  energy (``r - 1 >= w/4``), as ``annulus.figures.fig5`` fits them (one amplitude here,
  no extrapolation to zero amplitude).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

#: Lower end of the Fig. 5 line fits (``annulus.figures.fig5.FIT_FROM``).
FIT_FROM = 0.05
#: Contractions of the table.
TABLE_DELTAS = (0.05, 0.1, 0.15, 0.2, 0.267)


def load(folder: str | Path) -> dict:
    """The ``result.json`` of a run folder."""
    return json.loads((Path(folder) / "result.json").read_text())


def series(record: dict) -> dict[str, np.ndarray]:
    """Per-step quantities of a run against Delta (steps with model predictions only)."""
    steps = [s for s in record["steps"] if s["model"] is not None]

    def column(f):
        return np.array([f(s) for s in steps], dtype=float)

    return {
        "delta": column(lambda s: s["delta"]),
        "alpha_in": column(lambda s: s["alpha_in"]),
        "alpha_out": column(lambda s: s["alpha_out"]),
        "alpha_in_cos": column(lambda s: s["model"]["alpha_in"]),
        "alpha_in_fvk": column(lambda s: s["model"]["alpha_in_fvk"]),
        "alpha_out_model": column(lambda s: s["model"]["alpha_out"]),
        "U": column(lambda s: s["energy"]["bending"] + s["energy"]["stretching"]),
        "U_sim": column(lambda s: s["energy"]["bending_outer"] + s["energy"]["stretching_outer"]),
        "stretching_share": column(lambda s: s["energy"]["stretching_outer"] / (
            s["energy"]["bending_outer"] + s["energy"]["stretching_outer"])),
        "U_model": column(lambda s: s["model"]["U_bend"]),
        "strain_mid": column(lambda s: s["strain_theta_mid"]),
        "bond_mid": column(lambda s: s["bond_strain_theta_mid"]),
        "strain_outer": column(lambda s: s["strain_theta_outer"]),
        "bond_outer": column(lambda s: s["bond_strain_theta_outer"]),
        "residual_strain": column(lambda s: s["model"]["residual_strain"]),
    }


def slope_ratio(data: dict[str, np.ndarray]) -> float:
    """Fig. 5's ``U_model / U_sim``: ratio of the slopes of their lines over Delta >= FIT_FROM."""
    fitted = data["delta"] >= FIT_FROM
    if np.count_nonzero(fitted) < 3:
        return math.nan
    slope = {k: np.polyfit(data["delta"][fitted], data[k][fitted], 1)[0]
             for k in ("U_model", "U_sim")}
    return float(slope["U_model"] / slope["U_sim"])


def at(data: dict[str, np.ndarray], delta: float) -> dict[str, float]:
    """Every quantity interpolated linearly in Delta (NaN beyond the run's last step)."""
    d = data["delta"]
    return {k: float(np.interp(delta, d, v, right=math.nan)) for k, v in data.items()}


def table(fvk: dict, exact: dict, deltas: tuple[float, ...] = TABLE_DELTAS) -> str:
    """Markdown table of the two runs at ``deltas`` (angles in degrees); rows beyond both
    runs' last steps are left out."""
    a, b = series(fvk), series(exact)
    deg = 180 / math.pi
    head = ("| Δ | α_in FvK | α_in exact | cos α = 1−Δ | FvK isometry | α_out FvK | α_out exact "
            "| α_out model | U FvK (J) | U exact (J) | U_sim FvK (J) | U_sim exact (J) "
            "| stretch share FvK | stretch share exact "
            "| ε_θθ mid FvK | E_θθ mid exact (Green) | bond mid FvK | bond mid exact "
            "| ε_θθ outer FvK | E_θθ outer exact | bond outer FvK | bond outer exact "
            "| 0.24 m²t²/(1+w)² |")
    rows = [head, "|" + "---|" * (head.count("|") - 1)]
    for delta in deltas:
        f, e = at(a, delta), at(b, delta)
        if math.isnan(f["U"]) and math.isnan(e["U"]):
            continue
        cells = [f"{delta:g}", *(f"{v * deg:.2f}" for v in (
            f["alpha_in"], e["alpha_in"], f["alpha_in_cos"], f["alpha_in_fvk"], f["alpha_out"],
            e["alpha_out"], f["alpha_out_model"])),
            *(f"{v:.4e}" for v in (f["U"], e["U"], f["U_sim"], e["U_sim"])),
            *(f"{v:.1%}" for v in (f["stretching_share"], e["stretching_share"])),
            *(f"{v:.2e}" for v in (f["strain_mid"], e["strain_mid"], f["bond_mid"], e["bond_mid"],
                                   f["strain_outer"], e["strain_outer"], f["bond_outer"],
                                   e["bond_outer"], f["residual_strain"]))]
        rows.append("| " + " | ".join(cells) + " |")
    rows.append("")
    rows.append(f"Fig. 5 slope ratio U_model / U_sim (Δ ≥ {FIT_FROM}): FvK {slope_ratio(a):.3f}, "
                f"exact {slope_ratio(b):.3f} (paper 1.30)")
    return "\n".join(rows)


def rim_flank_slope(folder: str | Path) -> float:
    """Median slope angle (rad) of the inner rim's segments in a run's final state.

    ``arctan |dz| / |d(x, y)|`` of each segment between adjacent rim vertices: the slope of
    the straight flanks, which the zero-crossing-to-crest measure ``alpha_in`` of
    :func:`annulus.observe.observables.slope_angles` underestimates where the crest is
    rounded.
    """
    from annulus.observe.measurements import deformed_points
    from annulus.scenes import discretize
    from annulus.scenes.scene import load_scene

    setup = discretize(load_scene(None, load(folder)["params"]))
    with np.load(Path(folder) / "final.npz") as data:
        ring = setup.full_ring(deformed_points(setup, data["x"]), 0)
    step = np.roll(ring, -1, axis=1) - ring
    return float(np.median(np.arctan2(np.abs(step[2]), np.hypot(step[0], step[1]))))


def plot(fvk: dict, exact: dict, path: str | Path) -> None:
    """Four panels against Delta: alpha_in, alpha_out, outer energy, mid-circle hoop strain."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a, b = series(fvk), series(exact)
    deg = 180 / math.pi
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
    d = a["delta"]
    ax[0, 0].plot(d, a["alpha_in_cos"] * deg, "k-", label=r"$\cos\alpha = 1-\Delta$ (paper)")
    ax[0, 0].plot(d, a["alpha_in_fvk"] * deg, "k--",
                  label=r"$\tan\alpha = \sqrt{2\Delta}/(1-\Delta)$ (FvK)")
    ax[0, 1].plot(d, a["alpha_out_model"] * deg, "k-", label="cone-triangle model")
    ax[1, 0].plot(d, a["U_model"], "k-", label=r"$U_{\rm model}$ (cone model)")
    ax[1, 1].plot(d, a["residual_strain"], "k-", label=r"$0.24\,m^2t^2/(1+w)^2$ (paper)")
    for data, name, marker in ((a, "FvK", "o"), (b, "exact", "s")):
        x = data["delta"]
        ax[0, 0].plot(x, data["alpha_in"] * deg, marker, ms=3, label=name)
        ax[0, 1].plot(x, data["alpha_out"] * deg, marker, ms=3, label=name)
        ax[1, 0].plot(x, data["U_sim"], marker, ms=3, label=rf"$U_{{\rm sim}}$ {name}")
        ax[1, 1].plot(x, -data["strain_mid"], marker, ms=3,
                      label=f"−hoop strain, mid circle, {name}"
                      + (" (Green)" if name == "exact" else " (FvK)"))
        ax[1, 1].plot(x, np.abs(data["bond_mid"]), marker, ms=3, mfc="none",
                      label=f"|bond strain|, mid circle, {name}")
    ax[1, 1].set_yscale("log")
    labels = (r"$\alpha_{\rm in}$ (deg)", r"$\alpha_{\rm out}$ (deg)",
              "outer-region energy (J)", "residual hoop strain")
    for axis, label in zip(ax.ravel(), labels, strict=True):
        axis.set(xlabel=r"$\Delta$", ylabel=label)
        axis.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """``python -m validation.exact_side_by_side FVK_RUN EXACT_RUN [--plot PNG]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fvk", help="run folder of the FvK run")
    parser.add_argument("exact", help="run folder of the exact run")
    parser.add_argument("--plot", default=None, help="write the comparison figure here")
    args = parser.parse_args(argv)
    fvk, exact = load(args.fvk), load(args.exact)
    print(table(fvk, exact))
    print(f"Rim flank slope at the last step: FvK {math.degrees(rim_flank_slope(args.fvk)):.2f}°, "
          f"exact {math.degrees(rim_flank_slope(args.exact)):.2f}°")
    if args.plot:
        plot(fvk, exact, args.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
