"""All model predictions for one ``(delta, w, m)`` as a flat, JSON-serializable dict."""

from __future__ import annotations

import numpy as np

from model import _validate as v
from model.cone import cone, rho_c_approx, scallop_threshold
from model.energy import (
    bending_energy,
    bending_modulus,
    curvature_energy,
    residual_strain,
    sinusoidal_strain_ratio,
)
from model.geometry import (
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

__all__ = ["PREDICTION_UNITS", "format_predictions", "predictions"]

#: Unit and meaning of every key :func:`predictions` can return, in output order.
PREDICTION_UNITS: dict[str, tuple[str, str]] = {
    "delta": ("R", "inner-boundary contraction"),
    "w": ("R", "annulus width"),
    "m": ("-", "wavenumber (2m triangles, 2m cones)"),
    "m_min": ("-", "smallest m with phi_f < pi (SI construction limits)"),
    "eta": ("-", "splay pi(1+w)/(m w)"),
    "h": ("R", "triangle base 2 sin(pi/2m)"),
    "R_f": ("R", "triangle edge = flat sector radius"),
    "gamma": ("rad", "triangle base angle"),
    "phi_f": ("rad", "flat sector angle"),
    "chi": ("-", "scallop correction pi(1+w)/(m R_f phi_f)"),
    "alpha_in": ("rad", "inner slope, cos a = 1 - delta (Eq. alphaIn)"),
    "alpha_in_fvk": ("rad", "inner slope, FvK isometry"),
    "alpha_out": ("rad", "outer slope, Eq. alphaOut"),
    "alpha_out_cone": ("rad", "outer slope of the model cone, phi_c/4"),
    "phi_t": ("rad", "tilted sector angle (exact)"),
    "phi_t_projected": ("rad", "tilted sector angle, SI projected construction"),
    "cone_strain": ("-", "(phi_t - phi_f)/phi_f"),
    "cone_strain_approx": ("-", "-delta/(1+w), Eq. SI_epsilonCone"),
    "scallop": ("-", "1 if the cone keys use the chi correction, 0 if it has no solution"),
    "delta_scallop": ("R", "smallest delta with a chi-corrected cone; energies jump there"),
    "rho_c": ("R", "cone rim radius"),
    "phi_c": ("rad", "cone rim angular extent"),
    "beta": ("rad", "cone half-opening angle"),
    "L_c": ("R", "cone axial length"),
    "rho_c_unscalloped": ("R", "cone rim radius, exact isometric cone"),
    "rho_c_approx": ("R", "pi(1+w)/(4 m alpha_out), Eq. rhoc"),
    "kappa_n_sq_rim_integral": ("1/R", "model's integral of kappa_N^2 around the outer rim"),
    "length_ratio": ("-", "L_max/L_min of the energy band"),
    "t": ("R", "thickness"),
    "E": ("Pa", "Young's modulus"),
    "nu": ("-", "Poisson ratio"),
    "B": ("J", "bending modulus E t^3/(12(1-nu^2)), R = 1 m"),
    "U_bend": ("J", "cone bending energy, Eq. SI_UbendCone summed"),
    "U_bend_small_angle": ("J", "small-angle energy, Eq. Ubend_theory"),
    "U_kappa": ("J", "energy from rim curvature, Eq. Ubend_cone_kappa x w"),
    "residual_strain": ("-", "|eps_tt resid| = 0.24 m^2 t^2/(1+w)^2 (Fig. 4b)"),
    "sinusoidal_strain_ratio": ("-", "eps_c/eps_B of separable wrinkles (SI)"),
}


def predictions(
    delta: float,
    w: float,
    m: int,
    t: float | None = None,
    E: float = 0.907125e6,
    nu: float = 0.475,
    length_ratio: float = 4.0,
) -> dict[str, float | int]:
    """Every prediction of the cone-triangle model for one configuration.

    Collects :func:`model.alpha_in`, :func:`model.alpha_in_fvk`, :func:`model.alpha_out`,
    :func:`model.splay`, :func:`model.flat_geometry`, :func:`model.m_min`, :func:`model.chi`,
    :func:`model.phi_t`, :func:`model.cone_strain`, :func:`model.cone`,
    :func:`model.rho_c_approx` and, when ``t`` is given, :func:`model.bending_energy`,
    :func:`model.curvature_energy` (fed with the model's own rim curvature),
    :func:`model.residual_strain` and :func:`model.sinusoidal_strain_ratio`. Keys and units are
    listed in :data:`PREDICTION_UNITS`. The cone keys (and energies) use the scallop-corrected
    cone, as the paper does, unless it does not exist at this small ``delta``; then the exact
    isometric cone is used and ``scallop`` is 0.

    Parameters
    ----------
    delta : float
        Contraction, :math:`0 < \\Delta \\le 1`.
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.
    t : float, optional
        Thickness in units of the inner radius; adds the energy and strain keys.
    E : float, optional
        Young's modulus in Pa (paper: 0.907125 MPa).
    nu : float, optional
        Poisson ratio (paper: 0.475).
    length_ratio : float, optional
        :math:`L_{\\max}/L_{\\min}` for the energies (paper: 4).

    Returns
    -------
    dict
        Flat mapping of names to Python floats/ints; angles in radians, lengths in units of the
        inner radius, energies in J for an inner radius of 1 m.
    """
    if np.ndim(delta) != 0:
        raise ValueError("predictions takes a scalar delta")
    v.positive("E", E, "Young's modulus")
    v.poisson(nu)
    g = flat_geometry(w, m)
    d = float(v.contraction(delta))
    if d == 0:
        raise ValueError("delta must be > 0 for predictions (alpha_out = 0, rho_c_approx diverges)")
    try:
        c = cone(d, g.w, g.m, scallop=True)
        scallop = True
    except ValueError:
        # Small delta: the scallop-corrected arc admits no cone; the exact isometric one does.
        c = cone(d, g.w, g.m, scallop=False)
        scallop = False
    out: dict[str, float | int] = {
        "delta": d,
        "w": g.w,
        "m": g.m,
        "m_min": m_min(g.w),
        "eta": splay(g.w, g.m),
        "h": g.h,
        "R_f": g.R_f,
        "gamma": g.gamma,
        "phi_f": g.phi_f,
        "chi": chi(g.w, g.m),
        "alpha_in": alpha_in(d),
        "alpha_out": alpha_out(d, g.w),
        "alpha_out_cone": c.alpha_out,
        "phi_t": phi_t(d, g.w, g.m),
        "phi_t_projected": phi_t(d, g.w, g.m, projected=True),
        "cone_strain": cone_strain(d, g.w, g.m),
        "cone_strain_approx": cone_strain(d, g.w, g.m, approx=True),
        "scallop": int(scallop),
        "delta_scallop": scallop_threshold(g.w, g.m),
        "rho_c": c.rho_c,
        "phi_c": c.phi_c,
        "beta": c.beta,
        "L_c": c.L_c,
        "rho_c_unscalloped": cone(d, g.w, g.m, scallop=False).rho_c,
        "rho_c_approx": rho_c_approx(d, g.w, g.m),
        "kappa_n_sq_rim_integral": 2 * g.m * c.phi_c * np.cos(c.beta) ** 2 / c.rho_c,
    }
    if d < 1:
        # FvK's projected circle r - delta vanishes at delta = 1; the key is left out there.
        out["alpha_in_fvk"] = alpha_in_fvk(d)
    if t is not None:
        B = bending_modulus(E, t, nu)
        out.update(
            {
                "length_ratio": float(length_ratio),
                "t": float(t),
                "E": float(E),
                "nu": float(nu),
                "B": B,
                "U_bend": bending_energy(d, g.w, g.m, B, length_ratio, scallop=scallop),
                "U_bend_small_angle": bending_energy(
                    d, g.w, g.m, B, length_ratio, exact=False, scallop=scallop
                ),
                "U_kappa": curvature_energy(out["kappa_n_sq_rim_integral"], g.w, B, length_ratio),
                "residual_strain": residual_strain(g.m, t, g.w),
                "sinusoidal_strain_ratio": sinusoidal_strain_ratio(d, g.m, t, nu),
            }
        )
    return {k: (int(x) if k in ("m", "m_min", "scallop") else float(x)) for k, x in out.items()}


def format_predictions(d: dict[str, float | int]) -> str:
    """Render a :func:`predictions` dict as an aligned text table.

    Parameters
    ----------
    d : dict
        Output of :func:`predictions` (unknown keys are shown with an empty unit).

    Returns
    -------
    str
        One line per key: name, value, unit, meaning. ``R`` is the inner radius.
    """
    order = [k for k in PREDICTION_UNITS if k in d] + [k for k in d if k not in PREDICTION_UNITS]
    rows = []
    for key in order:
        value = d[key]
        text = str(value) if isinstance(value, int) else f"{value:.6g}"
        unit, meaning = PREDICTION_UNITS.get(key, ("", ""))
        rows.append((key, text, unit, meaning))
    widths = [max(len(r[i]) for r in rows + [("name", "value", "unit", "")]) for i in range(3)]
    lines = [f"{'name':<{widths[0]}}  {'value':>{widths[1]}}  {'unit':<{widths[2]}}  meaning"]
    lines += [
        f"{k:<{widths[0]}}  {x:>{widths[1]}}  {u:<{widths[2]}}  {s}".rstrip() for k, x, u, s in rows
    ]
    return "\n".join(lines)
