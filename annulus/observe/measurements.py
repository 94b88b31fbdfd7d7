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

from ..engine.exact import ExactProblem
from ..scenes import InnerLame
from . import observables as obs


def is_exact(setup: InnerLame) -> bool:
    """Whether ``setup`` runs geometrically exact kinematics (:mod:`annulus.scenes.exact_sheet`)."""
    return isinstance(setup.problem, ExactProblem)


def nodal_fields(setup: InnerLame, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Displacement ``(2, n_nodes)`` and deflection ``(n_nodes,)`` at the mesh vertices.

    In exact mode the "deflection" is ``u_z``, the height of the deformed 3-D position.
    """
    if is_exact(setup):
        nodal = setup.space.split(x)[:, setup.space.basis.nodal_dofs[0]]
        return nodal[:2], nodal[2]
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


def disk_overlap_area(vertices: np.ndarray, radius: float) -> np.ndarray:
    """Area of each triangle inside the disk ``|x| <= radius`` centred on the origin (exact).

    The disk and the triangle ``(A, B, C)`` overlap in the signed sum, over the edges
    ``P -> Q``, of the overlap of the disk with the triangle ``(0, P, Q)``.  Each edge is
    split where it crosses the circle; a piece inside the disk contributes the triangle
    area ``(P x Q) / 2``, a piece outside the circular sector ``radius^2 angle(P, Q) / 2``.

    Parameters
    ----------
    vertices : ndarray, shape (2, 3, n)
        Vertex coordinates of ``n`` triangles.
    radius : float
        Disk radius.

    Returns
    -------
    ndarray, shape (n,)
    """
    total = np.zeros(vertices.shape[-1])
    for k in range(3):
        P, Q = vertices[:, k], vertices[:, (k + 1) % 3]
        d = Q - P
        a, b = np.sum(d * d, axis=0), 2 * np.sum(P * d, axis=0)
        c = np.sum(P * P, axis=0) - radius**2
        disc = b * b - 4 * a * c
        root = np.sqrt(np.maximum(disc, 0.0))
        cuts = [np.zeros_like(a), np.clip((-b - root) / (2 * a), 0, 1),
                np.clip((-b + root) / (2 * a), 0, 1), np.ones_like(a)]
        cuts[1] = np.where(disc > 0, cuts[1], 0.0)
        cuts[2] = np.where(disc > 0, cuts[2], 0.0)
        for s0, s1 in zip(cuts[:-1], cuts[1:], strict=True):
            U, V = P + s0 * d, P + s1 * d
            cross = U[0] * V[1] - U[1] * V[0]
            inside = np.sum((0.5 * (U + V)) ** 2, axis=0) < radius**2
            sector = 0.5 * radius**2 * np.arctan2(cross, np.sum(U * V, axis=0))
            total += np.where(inside, 0.5 * cross, sector)
    A, B, C = (vertices[:, k] for k in range(3))
    orientation = np.sign((B[0] - A[0]) * (C[1] - A[1]) - (B[1] - A[1]) * (C[0] - A[0]))
    return orientation * total


def outer_fraction(setup: InnerLame) -> np.ndarray:
    """Fraction of each element's area in the outer region ``r - 1 >= w/4`` (Fig. 5's region).

    Whole elements beyond the circle count 1, elements inside it 0, and the row the circle
    cuts its exact share (:func:`disk_overlap_area`), so the region does not depend on the
    mesh rows: the outer energy is the integral of the element energy densities over it.
    """
    vertices = setup.mesh.p[:, setup.mesh.t]
    A, B, C = (vertices[:, k] for k in range(3))
    area = 0.5 * np.abs((B[0] - A[0]) * (C[1] - A[1]) - (B[1] - A[1]) * (C[0] - A[0]))
    inside = disk_overlap_area(vertices, 1.0 + setup.scene.w / 4)
    return np.clip(1.0 - inside / area, 0.0, 1.0)


def reference_heights(setup: InnerLame) -> np.ndarray:
    """The stress-free deflection ``w0`` at the mesh vertices."""
    if is_exact(setup):
        return setup.reference_heights()
    return setup.w0[setup.space.bending_basis.nodal_dofs[0]]


def strain_field(setup: InnerLame, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """In-plane strain ``(2, 2, nelems, nqp)`` the energy sees, with the quadrature weights.

    FvK's strain, or in exact mode the Green strain ``(grad phi^T grad phi - G0) / 2``.
    """
    if is_exact(setup):
        return setup.problem.fields(x).strain, setup.space.basis.dx
    return setup.problem.fields(x).eps, setup.space.bending_basis.dx


def hoop_strain(setup: InnerLame, x: np.ndarray, ring: int | tuple[int, ...]) -> float:
    """Area-weighted mean hoop strain ``e_theta . eps . e_theta`` over element ring(s) ``ring``.

    This is the strain the energy sees (:func:`strain_field`).  In FvK the 3-D length
    change of a material bond is not: FvK drops the squares of the in-plane displacement
    gradients, which are of order ``alpha^4`` and dominate the bond-length change of steep
    wrinkles.  In exact mode it is the Green strain, the bond-length strain ``lambda - 1``
    of the hoop direction to second order, ``(lambda^2 - 1)/2``.
    """
    eps, dx = strain_field(setup, x)
    centroid = setup.mesh.p[:, setup.mesh.t].mean(axis=1)
    theta = np.arctan2(centroid[1], centroid[0])
    e = np.array([-np.sin(theta), np.cos(theta)])[:, :, None]
    hoop = np.einsum("ie,ije...,je->e...", e[:, :, 0], eps, e[:, :, 0])
    chosen = np.isin(element_rings(setup), ring)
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
        ``radial_strain``, ``strain_theta_outer`` (hoop strain of the outermost element
        ring: FvK's, or the Green strain in exact mode), ``bond_strain_theta_outer`` (3-D
        bond-length change of the ring just inside the rim, the paper's Abaqus measure),
        ``strain_theta_mid`` and ``bond_strain_theta_mid`` (the same at the mid circle
        ``r = 1 + w/2``: the two element rings beside it, and its node ring),
        ``kappa_sq_outer`` (``int kappa^2 ds`` on the outer rim) and ``kappa_n_sq_outer``
        (the same for the rim with heights ``w - w0``, less the projected circle's
        ``4 pi^2 / L_xy``: an estimate of ``int kappa_N^2 ds`` relative to the reference
        shape), ``energy`` (``bending``, ``stretching`` and their
        ``_outer`` parts over ``r - 1 >= w/4``, :func:`outer_fraction`), ``ring_energy``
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
    outer_region = outer_fraction(setup)
    # Curvature relative to the reference shape: the rim with heights w - w0, since the
    # stress-free imperfection w0 carries no bending energy (kappa = grad grad (w - w0)).
    relative = points.copy()
    relative[2] -= reference_heights(setup)
    # The rim's own in-plane (geodesic) curvature is not bending of the sheet: remove the
    # contribution 4 pi^2 / L_xy of a circle of the projected perimeter, leaving ~int kappa_N^2.
    kappa_sq_raw = obs.curvature_squared_integral(outer)
    kappa_sq = (obs.curvature_squared_integral(setup.full_ring(relative, n_r))
                - 4 * np.pi**2 / length_outer)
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
        "strain_theta_mid": hoop_strain(setup, x, (n_r // 2 - 1, n_r // 2)),
        "bond_strain_theta_mid": obs.material_length_strain(
            setup.full_ring(setup.mesh.p, n_r // 2), mid
        ),
        "kappa_sq_outer": kappa_sq_raw,
        "kappa_n_sq_outer": kappa_sq,
        "energy": {
            "bending": float(energies["bending"].sum()),
            "stretching": float(energies["stretching"].sum()),
            "bending_outer": float(energies["bending"] @ outer_region),
            "stretching_outer": float(energies["stretching"] @ outer_region),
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
            model.curvature_energy(max(kappa_sq, 0.0), scene.w, scene.material.B)
        )
    except ValueError:
        return None
    return predicted
