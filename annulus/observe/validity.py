"""Where a run's results stop being meaningful: the checks behind ``result.json``'s ``warnings``.

Three measured quantities of the last accepted step are compared with thresholds;
each threshold and its source is a module constant (``docs/results.md`` lists them).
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
MAX_SLOPE = 0.85
#: Fewest elements per measured wavelength 2 pi / m along the rim.  The representative
#: sample's outer-region energy is 1.3 % off at 16 and 10 % off at 12 (docs/performance.md,
#: table (b), against 48 elements per wavelength).
MIN_RESOLVED_ELEMENTS = 16


def warnings(scene: Scene, steps: list[dict]) -> list[str]:
    """One sentence per validity check that the last of ``steps`` fails (none if it passes).

    Parameters
    ----------
    scene : Scene
        The run's inputs (for the mesh).
    steps : list of dict
        The step records of ``result.json``; only the last is checked.

    Returns
    -------
    list of str
    """
    if not steps:
        return []
    last = steps[-1]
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
        out.append(
            f"inner slope alpha_in = {slope:.3f} rad exceeds {MAX_SLOPE} rad: beyond FvK's "
            "moderate-rotation range (and the paper's Delta <= 0.267)"
        )
    m = last["m"]
    if m >= 2 and scene.n_theta / m < MIN_RESOLVED_ELEMENTS:
        out.append(
            f"n_theta = {scene.n_theta} gives {scene.n_theta / m:.1f} elements per wavelength of "
            f"the measured m = {m} (< {MIN_RESOLVED_ELEMENTS}): energies more than about 1 % "
            "off; refine the mesh"
        )
    return out
