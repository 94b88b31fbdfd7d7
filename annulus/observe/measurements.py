"""Measure a state of the inner-Lamé scene: every observable of one load step.

This module turns a state vector into the ring profiles and element energies that
the pure-array functions of :mod:`annulus.observe.observables` work on, and collects the
cone-triangle predictions of :mod:`model` for the measured wavenumber.
Definitions are in ``docs/observables.md``.
"""

from __future__ import annotations

import math

import numpy as np

import model

from ..scenes import InnerLame
from . import observables as obs


def nodal_fields(setup: InnerLame, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Displacement ``(2, n_nodes)`` and deflection ``(n_nodes,)`` at the mesh vertices."""
    u, w = setup.space.split(x)
    ub = setup.space.membrane_basis
    nodal_w = w[setup.space.bending_basis.nodal_dofs[0]]
    return np.array([u[ub.nodal_dofs[c]] for c in range(2)]), nodal_w


def deformed_points(setup: InnerLame, x: np.ndarray) -> np.ndarray:
    """Deformed vertex positions ``(3, n_nodes)``: ``(X + u, w)``."""
    u, w = nodal_fields(setup, x)
    return np.vstack([setup.mesh.p + u, w])


def element_rings(setup: InnerLame) -> np.ndarray:
    """Radial ring index (0 at the inner rim) of every element, from its centroid radius."""
    centroid = setup.mesh.p[:, setup.mesh.t].mean(axis=1)
    return np.searchsorted(setup.radii, np.hypot(*centroid)) - 1


def hoop_strain(setup: InnerLame, x: np.ndarray, ring: int) -> float:
    """Area-weighted mean FvK hoop strain ``e_theta . eps . e_theta`` over element ring ``ring``.

    This is the strain the FvK energy sees.  The 3-D length change of a material bond is
    not: FvK drops the squares of the in-plane displacement gradients, which are of order
    ``alpha^4`` and dominate the bond-length change of steep wrinkles.
    """
    eps = setup.problem.fields(x).eps
    dx = setup.space.bending_basis.dx
    centroid = setup.mesh.p[:, setup.mesh.t].mean(axis=1)
    theta = np.arctan2(centroid[1], centroid[0])
    e = np.array([-np.sin(theta), np.cos(theta)])[:, :, None]
    hoop = np.einsum("ie,ije...,je->e...", e[:, :, 0], eps, e[:, :, 0])
    chosen = element_rings(setup) == ring
    return float(np.sum(hoop[chosen] * dx[chosen]) / np.sum(dx[chosen]))


def _slope(points: np.ndarray) -> obs.SlopeAngles | None:
    s, length = obs.projected_arclength(points[0], points[1])
    try:
        return obs.slope_angles(s, points[2], length)
    except ValueError:
        return None


def measure(setup: InnerLame, x: np.ndarray, delta: float) -> dict:
    """All observables of state ``x`` at contraction ``delta`` (SI units, angles in radians).

    Returns
    -------
    dict
        ``m``, ``m_mid``, ``m_fourier``, ``alpha_in``/``alpha_out`` (mean) with ``_std``,
        ``radial_strain``, ``strain_theta_outer`` (FvK hoop strain of the outermost element
        ring), ``bond_strain_theta_outer`` (3-D bond-length change of the ring just inside
        the rim, the paper's Abaqus measure), ``kappa_sq_outer`` (``int kappa^2 ds`` on the
        outer rim) and ``kappa_n_sq_outer`` (the same less the projected circle's
        ``4 pi^2 / L_xy``, an estimate of ``int kappa_N^2 ds``), ``energy`` (``bending``,
        ``stretching`` and their ``_outer`` parts for ``r - 1 >= w/4``), ``ring_energy``
        (per element ring), ``height_mid`` and ``model``
        (predictions for the measured ``m``, or None where the model does not apply).
        Rings of a sector are completed by rotation and energies scaled to the full annulus.
    """
    scene = setup.scene
    points = deformed_points(setup, x)
    n_r = scene.n_r
    inner, mid, outer = (setup.full_ring(points, j) for j in (0, n_r // 2, n_r))
    theta = np.linspace(0.0, 2 * np.pi, scene.n_theta, endpoint=False)
    m = obs.sign_change_wavenumber(outer[2])
    slope_in, slope_out = _slope(inner), _slope(outer)
    _, length_outer = obs.projected_arclength(outer[0], outer[1])
    ring_of = element_rings(setup)
    # A sector holds 1/copies of the annulus: report energies for the full annulus.
    energies = {k: setup.copies * v for k, v in setup.problem.element_energies(x).items()}
    outer_region = setup.radii[ring_of] - 1.0 >= scene.w / 4 - 1e-12
    # The rim's own in-plane (geodesic) curvature is not bending of the sheet: remove the
    # contribution 4 pi^2 / L_xy of a circle of the projected perimeter, leaving ~int kappa_N^2.
    kappa_sq_raw = obs.curvature_squared_integral(outer)
    kappa_sq = kappa_sq_raw - 4 * np.pi**2 / length_outer
    record = {
        "delta": float(delta),
        "m": int(m),
        "m_mid": int(obs.sign_change_wavenumber(mid[2])),
        "m_fourier": int(obs.fourier_wavenumber(theta, outer[2], kmax=scene.n_theta // 3)),
        "alpha_in": slope_in.mean if slope_in else math.nan,
        "alpha_in_std": slope_in.std if slope_in else math.nan,
        "alpha_out": slope_out.mean if slope_out else math.nan,
        "alpha_out_std": slope_out.std if slope_out else math.nan,
        "radial_strain": float(
            obs.apparent_radial_strain(length_outer, 1 + scene.w, delta, scene.w)
        ),
        "strain_theta_outer": hoop_strain(setup, x, n_r - 1),
        "bond_strain_theta_outer": obs.material_length_strain(
            setup.full_ring(setup.mesh.p, n_r - 1), setup.full_ring(points, n_r - 1)
        ),
        "kappa_sq_outer": kappa_sq_raw,
        "kappa_n_sq_outer": kappa_sq,
        "energy": {
            "bending": float(energies["bending"].sum()),
            "stretching": float(energies["stretching"].sum()),
            "bending_outer": float(energies["bending"][outer_region].sum()),
            "stretching_outer": float(energies["stretching"][outer_region].sum()),
        },
        "ring_energy": (
            obs.ring_sums(energies["bending"] + energies["stretching"], ring_of, n_r).tolist()
        ),
        "height_mid": mid[2].tolist(),
        "model": _model(scene, delta, m, kappa_sq),
    }
    return record


def _model(scene, delta: float, m: int, kappa_sq: float) -> dict | None:
    """Cone-triangle predictions for the measured ``m``; None outside the construction's domain."""
    if delta <= 0.0 or m < 2:
        return None
    try:
        predicted = model.predictions(delta, scene.w, m, t=scene.t, E=scene.E, nu=scene.nu)
        predicted["U_kappa_measured"] = float(
            model.curvature_energy(kappa_sq, scene.w, scene.material.B)
        )
    except ValueError:
        return None
    return predicted
