"""Cone-triangle model of faceted wrinkling (Pal, Pocivavsek & Witten).

Analytic predictions of the isometric construction of flat triangles alternating with
circular-cone sectors, and the 3-D surface itself. Lengths are in units of the inner radius,
angles in radians. Depends on numpy and scipy only (meshio is imported lazily for export).
See ``docs/model.md``.
"""

from model import lame
from model.cone import ConeSolution, cone, rho_c_approx, scallop_threshold
from model.energy import (
    bending_energy,
    curvature_energy,
    residual_strain,
    sinusoidal_strain_ratio,
)
from model.geometry import (
    FlatGeometry,
    alpha_in,
    alpha_in_fvk,
    alpha_out,
    chi,
    cone_strain,
    flat_geometry,
    m_min,
    phi_t,
    splay,
)
from model.predictions import format_predictions, predictions
from model.surface import ConeTriangleSurface, surface

__all__ = [
    "ConeSolution",
    "ConeTriangleSurface",
    "FlatGeometry",
    "alpha_in",
    "alpha_in_fvk",
    "alpha_out",
    "bending_energy",
    "chi",
    "cone",
    "cone_strain",
    "curvature_energy",
    "flat_geometry",
    "format_predictions",
    "lame",
    "m_min",
    "phi_t",
    "predictions",
    "residual_strain",
    "rho_c_approx",
    "scallop_threshold",
    "sinusoidal_strain_ratio",
    "splay",
    "surface",
]
