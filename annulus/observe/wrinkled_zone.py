"""The radial extent of the wrinkled zone, from the hoop stress.

In the tension-field limit the wrinkled zone carries no hoop stress and the unwrinkled
annulus around it is in hoop tension (Davidovitch et al., PNAS 2011); at finite
bendability the wrinkled zone stays slightly compressed.  Its outer radius ``L`` is
therefore where the ring-averaged hoop stress ``<N_tt>(r)`` first turns tensile,
scanning outward from the inner rim; between ring centres it is interpolated linearly.
"""

from __future__ import annotations

import numpy as np

import model

from ..engine.material import membrane_stress
from . import observables as obs
from .measurements import deformed_points, element_rings, is_exact, outer_fraction


def ring_hoop_means(setup, tensor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ring-centre radii and the area-weighted ring means of ``e_theta . tensor . e_theta``.

    ``tensor`` is a quadrature-point field ``(2, 2, elements, points)`` of the bending basis,
    e.g. the membrane stress ``N`` or the strain ``eps`` of ``problem.fields(x)`` (in exact
    mode a field of the Argyris basis).
    """
    basis = setup.space.basis if is_exact(setup) else setup.space.bending_basis
    points = basis.mapping.F(basis.X)
    theta = np.arctan2(points[1], points[0])
    c, s = np.cos(theta), np.sin(theta)
    hoop = s * s * tensor[0, 0] - 2 * s * c * tensor[0, 1] + c * c * tensor[1, 1]
    rings, dx = element_rings(setup), basis.dx
    n = setup.scene.n_r
    mean = np.array([np.sum((hoop * dx)[rings == j]) / np.sum(dx[rings == j]) for j in range(n)])
    return 0.5 * (setup.radii[:-1] + setup.radii[1:]), mean


def hoop_stress_profile(setup, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ring-centre radii and the area-weighted mean hoop stress ``<N_tt>`` (N/m) of each ring.

    In exact mode the stress is the plane-stress law on the Green strain (the second
    Piola-Kirchhoff resultant, on the reference directions).
    """
    if is_exact(setup):
        return ring_hoop_means(setup, membrane_stress(setup.problem.fields(x).strain,
                                                      setup.scene.material))
    return ring_hoop_means(setup, setup.problem.fields(x).N)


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


def measure_lame(setup, x: np.ndarray, tau: float) -> dict:
    """The observables of a Lamé state at tension ratio ``tau`` (SI units).

    Returns
    -------
    dict
        ``tau``; ``delta`` (None: no contraction is prescribed); ``m`` (sign changes of the
        inner rim's height, where the wrinkles are) and ``m_fourier``; ``wrinkled_extent``
        (:func:`wrinkled_extent`) with the predictions ``extent_lame`` and
        ``extent_tension_field`` (:mod:`model.lame`; None below the threshold ``tau_c``);
        ``hoop_stress`` (ring means, N/m); ``energy`` (``bending``, ``stretching`` and their
        ``_outer`` parts, whole annulus) and ``work`` (of the rim tensions, J).
    """
    scene = setup.scene
    inner = setup.full_ring(deformed_points(setup, x), 0)
    theta = np.linspace(0.0, 2 * np.pi, inner.shape[1], endpoint=False)
    energies = {k: setup.copies * v for k, v in setup.problem.element_energies(x).items()}
    share = outer_fraction(setup)
    if is_exact(setup):
        work = setup.problem.energy_parts(x)["work"]
    else:
        work = setup.problem.membrane_load @ setup.space.split(x)[0]
    predictions = {"extent_lame": None, "extent_tension_field": None}
    if model.lame.threshold(scene.w) <= tau <= model.lame.collapse_ratio(scene.w):
        predictions["extent_tension_field"] = float(model.lame.extent_tension_field(tau, scene.w))
        if tau <= (1.0 + (1.0 + scene.w) ** 2) / 2.0:
            predictions["extent_lame"] = float(model.lame.extent_lame(tau, scene.w))
    return {
        "tau": float(tau),
        "delta": None,
        "m": int(obs.sign_change_wavenumber(inner[2])),
        "m_fourier": int(obs.fourier_wavenumber(theta, inner[2], kmax=inner.shape[1] // 3)),
        "wrinkled_extent": wrinkled_extent(setup, x),
        **predictions,
        "hoop_stress": hoop_stress_profile(setup, x)[1].tolist(),
        "energy": {
            "bending": float(energies["bending"].sum()),
            "stretching": float(energies["stretching"].sum()),
            "bending_outer": float((energies["bending"] * share).sum()),
            "stretching_outer": float((energies["stretching"] * share).sum()),
        },
        "work": float(setup.copies * work),
    }
