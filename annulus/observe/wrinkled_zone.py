"""The radial extent of the wrinkled zone, from the hoop stress.

In the tension-field limit the wrinkled zone carries no hoop stress and the unwrinkled
annulus around it is in hoop tension (Davidovitch et al., PNAS 2011); at finite
bendability the wrinkled zone stays slightly compressed.  Its outer radius ``L`` is
therefore where the ring-averaged hoop stress ``<N_tt>(r)`` first turns tensile,
scanning outward from the inner rim; between ring centres it is interpolated linearly.
"""

from __future__ import annotations

import numpy as np

from .measurements import element_rings


def hoop_stress_profile(setup, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ring-centre radii and the area-weighted mean hoop stress ``<N_tt>`` (N/m) of each ring."""
    basis = setup.space.bending_basis
    points = basis.mapping.F(basis.X)
    theta = np.arctan2(points[1], points[0])
    c, s = np.cos(theta), np.sin(theta)
    N = setup.problem.fields(x).N
    hoop = s * s * N[0, 0] - 2 * s * c * N[0, 1] + c * c * N[1, 1]
    rings, dx = element_rings(setup), basis.dx
    n = setup.scene.n_r
    mean = np.array([np.sum((hoop * dx)[rings == j]) / np.sum(dx[rings == j]) for j in range(n)])
    return 0.5 * (setup.radii[:-1] + setup.radii[1:]), mean


def wrinkled_extent(setup, x: np.ndarray) -> float:
    """Outer radius ``L`` of the zone of hoop compression next to the inner rim.

    Returns 1.0 when the innermost ring is already in hoop tension (no wrinkled zone) and
    ``1 + w`` when no ring is.
    """
    radii, hoop = hoop_stress_profile(setup, x)
    tensile = np.flatnonzero(hoop >= 0.0)
    if tensile.size == 0:
        return 1.0 + setup.scene.w
    j = int(tensile[0])
    if j == 0:
        return 1.0
    r0, r1, h0, h1 = radii[j - 1], radii[j], hoop[j - 1], hoop[j]
    return float(r0 + (r1 - r0) * (-h0) / (h1 - h0))
