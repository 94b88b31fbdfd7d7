"""Where a run's results stop being meaningful: the checks behind ``result.json``'s ``warnings``.

Three measured quantities of the last accepted step are compared with thresholds;
each threshold and its source is a module constant (``docs/results.md`` lists them).
Dynamic runs (``protocol = "dynamic"``, docs/dynamics.md) get the same three checks on
their last fully measured step, the wavelength check at the finer of their two
wavenumber measures, and the paper's kinetic criterion (:func:`kinetic_summary`).
A warning does not stop a run: it says that the numbers of that run should not be
compared with the paper or the cone-triangle model without a finer mesh or a
different theory.
"""

from __future__ import annotations

import math

from ..scenes.scene import Scene

#: Largest stretching share of the outer-region energy (r - 1 >= w/4) that still counts as
#: the nearly isometric state the cone-triangle model describes.  Resolved faceted runs
#: measure 0.1-3 % (docs/robustness.md, thin-limit table at 24 elements per wavelength;
#: docs/inner_lame.md, 3.0 % for the default scene); under-resolved ones reach 22-45 %.
MAX_STRETCHING_SHARE = 0.10
#: Largest inner slope angle (rad) inside FvK's range of validity.  FvK keeps rotations only
#: to second order: a rigid tilt by alpha gets the spurious membrane strain
#: (1 - cos alpha)^2 / 2, 4.4 % at the paper's largest tilt (alpha_in = 0.79 rad, FvK, at
#: Delta = 0.267) and 5.8 % at 0.85 rad, beyond every contraction the paper studies.
#: Exact kinematics (``kinematics = "exact"``) has no such error; there the same threshold
#: only marks slopes beyond the paper's range.
MAX_SLOPE = 0.85
#: Fewest elements per measured wavelength 2 pi / m along the rim.  The representative
#: sample's outer-region energy is 1.3 % off at 16 and 10 % off at 12 (docs/performance.md,
#: table (b), against 48 elements per wavelength).
MIN_RESOLVED_ELEMENTS = 16
#: The paper's criterion for a quasi-static dynamic run (SI, FEM simulation details): the
#: kinetic energy stays below about 5 % of the elastic energy.
KINETIC_CRITERION = 0.05


def kinetic_summary(steps: list[dict], t: float) -> dict:
    """The paper's kinetic criterion over the dynamic steps of a run.

    The onset of wrinkling is the first step where ``max |w - w0|`` exceeds the thickness
    ``t``.  Returns the onset time and Delta, the largest ``K / E`` after it, whether that
    meets :data:`KINETIC_CRITERION`, and the Delta after which ``K / E`` stays below it.
    """
    dynamic = [s for s in steps if s.get("stage") == "dynamic"]
    onset = next((i for i, s in enumerate(dynamic) if s["max_dw"] > t), None)
    if onset is None:
        return {"onset_time": None, "onset_delta": None, "kinetic_ratio_max_after_onset": None,
                "criterion": KINETIC_CRITERION, "criterion_met": None,
                "delta_below_criterion": None}
    after = dynamic[onset:]
    peak = float(max(s["kinetic_ratio"] for s in after))
    above = [i for i, s in enumerate(after) if s["kinetic_ratio"] > KINETIC_CRITERION]
    below = after[above[-1] + 1]["delta"] if above and above[-1] + 1 < len(after) else (
        None if above else after[0]["delta"])
    return {"onset_time": float(after[0]["time"]), "onset_delta": float(after[0]["delta"]),
            "kinetic_ratio_max_after_onset": peak, "criterion": KINETIC_CRITERION,
            "criterion_met": peak <= KINETIC_CRITERION,
            "delta_below_criterion": None if below is None else float(below)}


def warnings(scene: Scene, steps: list[dict]) -> list[str]:
    """One sentence per validity check that the last of ``steps`` fails (none if it passes).

    Parameters
    ----------
    scene : Scene
        The run's inputs (for the mesh).
    steps : list of dict
        The step records of ``result.json``; the last one with the full measurements
        (``energy``) is checked, and the slope over all steps.  For a dynamic run's
        steps (``stage = "dynamic"``) the wavelength check takes the larger of ``m`` and
        ``m_fourier_dw`` (the sign count follows the imperfection early on, the Fourier
        mode of ``w - w0`` the new deflection), and the kinetic criterion is checked over
        the dynamic steps (:func:`kinetic_summary`).

    Returns
    -------
    list of str

    The checks are those of the inner-Lamé problem's near-isometric faceted states; a
    Lamé state is stretched by its rim tensions by design, and gets none.  The slope
    check's sentence depends on ``scene.kinematics``: FvK's small-slope error in FvK
    runs, only the paper's range in exact ones.
    """
    if not steps or scene.problem == "lame":
        return []
    measured = [s for s in steps if "energy" in s]
    if not measured:
        return []
    last = measured[-1]
    out = []
    energy = last["energy"]
    outer = energy["bending_outer"] + energy["stretching_outer"]
    share = energy["stretching_outer"] / outer if outer > 0 else 0.0
    if share > MAX_STRETCHING_SHARE:
        out.append(
            f"stretching holds {share:.0%} of the outer-region energy at Delta = "
            f"{last['delta']:.4g} (> {MAX_STRETCHING_SHARE:.0%}): not the near-isometric state "
            "of the cone model; refine the mesh or check the regime"
        )
    slopes = [s["alpha_in"] for s in steps
              if s.get("alpha_in") is not None and not math.isnan(s["alpha_in"])]
    slope = max(slopes, default=0.0)
    if slope > MAX_SLOPE:
        if scene.kinematics == "exact":
            reason = ("steeper than the paper's sheets get (Delta <= 0.267); exact kinematics "
                      "has no small-slope error, only the comparison with the paper is in question")
        else:
            reason = "beyond FvK's moderate-rotation range (and the paper's Delta <= 0.267)"
        out.append(f"inner slope alpha_in = {slope:.3f} rad exceeds {MAX_SLOPE} rad: {reason}")
    m = max(last["m"], last.get("m_fourier_dw", 0))
    if m >= 2 and scene.n_theta / m < MIN_RESOLVED_ELEMENTS:
        out.append(
            f"n_theta = {scene.n_theta} gives {scene.n_theta / m:.1f} elements per wavelength of "
            f"the measured m = {m} (< {MIN_RESOLVED_ELEMENTS}): energies more than about 1 % "
            "off; refine the mesh"
        )
    summary = kinetic_summary(steps, scene.t)
    if summary["criterion_met"] is False:
        below = summary["delta_below_criterion"]
        after = ("it never falls back below it" if below is None
                 else f"it stays below it only after Delta = {below:.4g}")
        out.append(
            f"kinetic energy reaches {summary['kinetic_ratio_max_after_onset']:.3g} of the "
            f"elastic after the onset of wrinkling (Delta = {summary['onset_delta']:.4g}); the "
            f"paper keeps it below {KINETIC_CRITERION:.0%}, and {after}: not quasi-static, use "
            "a slower ramp (ramp_time)"
        )
    return out
