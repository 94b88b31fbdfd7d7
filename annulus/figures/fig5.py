"""Fig. 5: simulated outer-region energy against the cone model and the ⟨κ²⟩ estimate.

Sample w = 1, m = 25, t = 6.67e-4 (one-wavelength sector, mode 25 imposed).  Three curves
against Δ: U_sim (bending + stretching of the outer three quarters, r − 1 ≥ w/4),
U_model (Eq. SI_UbendCone summed over the 2m cones, ``model.bending_energy``) and
U_⟨κ²⟩ (Eq. Ubend_cone_kappa with the simulated outer-rim ∫κ_N² ds,
``model.curvature_energy``), each with a least-squares line over Δ ≥ :data:`FIT_FROM`.
The ratios are those of the fitted slopes.  The stress-free imperfection (amplitude a t)
lowers U_sim, so the sample is run at several amplitudes and each ratio is extrapolated
linearly to a = 0.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import (
    FigureError,
    Size,
    coarse_note,
    line_fit,
    pyplot,
    row,
    run_cases,
    sample_scene,
    write_outputs,
)

W, T, M = 1.0, 6.67e-4, 25
#: Lower end of the fitted Δ range: excludes the flat start and the onset of wrinkling.
FIT_FROM = 0.05
PAPER_RATIO_MODEL, PAPER_RATIO_KAPPA = 1.30, 1.15


def cases(size: Size) -> list[dict]:
    """One scene per imperfection amplitude of ``size``."""
    return [sample_scene(W, T, M, size, amplitude=a) for a in size.amplitudes]


def curves(record: dict) -> dict:
    """U_sim, U_model and U_kappa against Δ from a run's steps, with their line fits."""
    steps = [s for s in record["steps"] if s["model"] is not None]
    d = np.array([s["delta"] for s in steps])
    out = {"delta": d.tolist(),
           "U_sim": [s["energy"]["bending_outer"] + s["energy"]["stretching_outer"] for s in steps],
           "U_model": [s["model"]["U_bend"] for s in steps],
           "U_kappa": [s["model"]["U_kappa_measured"] for s in steps],
           "m": [s["m"] for s in steps]}
    fitted = d >= FIT_FROM
    out["fits"] = {k: line_fit(d[fitted], np.array(out[k])[fitted])
                   for k in ("U_sim", "U_model", "U_kappa")}
    return out


def _extrapolate(a: np.ndarray, y: np.ndarray) -> dict:
    """Line through (amplitude, ratio) and its value at zero amplitude."""
    if a.size < 2:
        raise FigureError("the amplitude series needs at least two amplitudes")
    if a.size == 2:
        slope, intercept = np.polyfit(a, y, 1)
        return {"at_zero": float(intercept), "at_zero_err": float("nan"), "slope": float(slope)}
    fit = line_fit(a, y)
    return {"at_zero": fit["intercept"], "at_zero_err": fit["intercept_err"],
            "slope": fit["slope"]}


def resolution(size: Size, series: list[dict]) -> tuple[bool, bool]:
    """Whether U_sim is resolved, and whether its ratios' extrapolation to zero amplitude is.

    U_sim needs the 1 % mesh (:attr:`Size.resolves_energy`).  The extrapolation needs that and
    an amplitude series whose two U_sim ratios are monotonic in the amplitude: a line through
    points that turn back says nothing about its value at zero.
    """
    energy = size.resolves_energy
    order = np.argsort([s["amplitude"] for s in series])
    monotonic = len(series) >= 2 and all(
        np.all(np.diff(d) > 0) or np.all(np.diff(d) < 0)
        for d in (np.array([series[k][key] for k in order])
                  for key in ("ratio_model_over_sim", "ratio_kappa_over_sim")))
    return energy, bool(energy and monotonic)


def make(out: Path, size: Size) -> dict:
    """Run the amplitude series and draw Fig. 5 into ``out``."""
    records = run_cases(cases(size), out)
    series = []
    for amplitude, record in zip(size.amplitudes, records, strict=True):
        c = curves(record)
        f = c["fits"]
        last = len(c["delta"]) - 1
        series.append({
            "amplitude": amplitude, "folder": record["folder"], "m": c["m"][-1], **c,
            "ratio_model_over_sim": f["U_model"]["slope"] / f["U_sim"]["slope"],
            "ratio_kappa_over_sim": f["U_kappa"]["slope"] / f["U_sim"]["slope"],
            "value_ratio_model_over_sim": c["U_model"][last] / c["U_sim"][last],
            "value_ratio_kappa_over_sim": c["U_kappa"][last] / c["U_sim"][last]})
    a = np.array(size.amplitudes)
    model_0 = _extrapolate(a, np.array([s["ratio_model_over_sim"] for s in series]))
    kappa_0 = _extrapolate(a, np.array([s["ratio_kappa_over_sim"] for s in series]))
    sim_0 = _extrapolate(a, np.array([s["U_sim"][-1] for s in series]))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    best = series[int(np.argmin(a))]
    d = np.array(best["delta"])
    for key, colour, label in (("U_model", "C0", r"$U^{\rm model}_{\rm elastic}$"),
                               ("U_kappa", "C1", r"$U^{\rm sim}_{\langle\kappa^2\rangle}$"),
                               ("U_sim", "C3", r"$U^{\rm sim}_{\rm elastic}$ (outer ¾)")):
        fit = best["fits"][key]
        ax.plot(d, best[key], "o", ms=3, color=colour, mfc="none", label=label)
        ax.plot(d, fit["slope"] * d + fit["intercept"], "-", color=colour, lw=1)
    ax.set(xlabel=r"$\Delta$", ylabel="energy (J, inner radius 1 m)",
           title=f"w = {W:g}, m = {M}, t = {T:g}, imperfection {best['amplitude']:g} t")
    ax.legend(fontsize=8, loc="upper left")
    inset = ax.inset_axes([0.66, 0.06, 0.3, 0.3])
    theta = np.linspace(0, 2 * np.pi, 200)
    for r0, r1, colour in ((1.0, 1.0 + W / 4, "0.85"), (1.0 + W / 4, 1.0 + W, "C3")):
        inset.fill(np.r_[r1 * np.cos(theta), r0 * np.cos(theta[::-1])],
                   np.r_[r1 * np.sin(theta), r0 * np.sin(theta[::-1])], color=colour)
    inset.set(aspect="equal", xticks=[], yticks=[])
    fig.tight_layout()
    lo = min(size.amplitudes)
    quotient = model_0["at_zero"] / kappa_0["at_zero"]
    energy, extrapolated = resolution(size, series)
    # An unresolved row says why instead of how far its value lies from the paper's.
    why = None if extrapolated else coarse_note(size) if not energy else (
        "the U_sim ratios are not monotonic in the amplitude (amplitude_series): a line "
        "through them says nothing at zero amplitude")
    paper_quotient = PAPER_RATIO_MODEL / PAPER_RATIO_KAPPA
    comparison = [
        row("U_model / U_sim (slopes, zero amplitude)", PAPER_RATIO_MODEL, model_0["at_zero"],
            why or f"{(model_0['at_zero'] / PAPER_RATIO_MODEL - 1) * 100:+.0f} % against the "
            f"paper; at amplitude {lo:g} t: {best['ratio_model_over_sim']:.3g}; it changes by "
            f"{model_0['slope']:+.3g} per unit amplitude (t)", resolved=extrapolated),
        row("U_kappa / U_sim (slopes, zero amplitude)", PAPER_RATIO_KAPPA, kappa_0["at_zero"],
            why or f"{(kappa_0['at_zero'] / PAPER_RATIO_KAPPA - 1) * 100:+.0f} % against the "
            f"paper; at amplitude {lo:g} t: {best['ratio_kappa_over_sim']:.3g}",
            resolved=extrapolated),
        row("U_model / U_kappa (zero amplitude)", round(paper_quotient, 3), quotient,
            f"{quotient / paper_quotient - 1:+.1%} against the paper's quotient; it does not "
            "involve U_sim"),
        row("U_sim at Δ = 0.267, zero amplitude (J)", "not given", sim_0["at_zero"],
            why or "linear extrapolation of the final outer energies", resolved=extrapolated),
        row("linear in Δ", "yes (Elastica-like)",
            f"slope/intercept of U_sim: {best['fits']['U_sim']['slope']:.3g} J, "
            f"{best['fits']['U_sim']['intercept']:.3g} J",
            f"fit over Δ ≥ {FIT_FROM}" if energy else coarse_note(size), resolved=energy),
    ]
    data = {"w": W, "t": T, "m": M, "fit_from": FIT_FROM,
            "ratio_model_over_sim": model_0["at_zero"],
            "ratio_kappa_over_sim": kappa_0["at_zero"],
            "model_over_kappa": model_0["at_zero"] / kappa_0["at_zero"],
            "extrapolation": {"model": model_0, "kappa": kappa_0, "U_sim_final": sim_0},
            "resolved": {"U_sim": energy, "extrapolation": extrapolated},
            "amplitude_series": series}
    return write_outputs(out, "5", "outer-region energy: simulation, cone model, ⟨κ²⟩", fig,
                         data, comparison, size, records)
