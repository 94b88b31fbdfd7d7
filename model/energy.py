"""Bending energy of the cones and the strain comparisons of the paper.

Energies are ``B`` times a dimensionless number: the bending energy of an isometric shape is
invariant under a uniform rescaling of lengths, so with lengths in units of the inner radius
:math:`R` the result is in the units of ``B`` (joules when :math:`B = E t^3/12(1-\\nu^2)` is
built from :math:`E` in Pa and the physical thickness in m; with ``t`` in units of :math:`R`
this assumes :math:`R = 1` m, as the paper's energy checks do).
"""

from __future__ import annotations

import numpy as np

from model import _validate as v
from model.cone import cone
from model.geometry import flat_geometry

__all__ = [
    "bending_energy",
    "bending_modulus",
    "curvature_energy",
    "residual_strain",
    "sinusoidal_strain_ratio",
]


def bending_modulus(E: float, t: float, nu: float) -> float:
    r"""Plate bending modulus :math:`B = E t^3/(12(1-\nu^2))` (Methods).

    Parameters
    ----------
    E : float
        Young's modulus (Pa), > 0.
    t : float
        Thickness, > 0.
    nu : float
        Poisson ratio in (-1, 0.5).

    Returns
    -------
    float
    """
    EE = float(v.positive("E", E, "Young's modulus"))
    tt = float(v.positive("t", t, "sheet thickness"))
    return EE * tt**3 / (12.0 * (1.0 - v.poisson(nu) ** 2))


def _log_ratio(length_ratio: float) -> float:
    ratio = float(v.finite("length_ratio", length_ratio))
    if ratio <= 1.0:
        raise ValueError(
            f"length_ratio = L_max/L_min must be > 1 (a band of the cone of positive width), "
            f"got {length_ratio!r}"
        )
    return float(np.log(ratio))


def bending_energy(
    delta: float | np.ndarray,
    w: float,
    m: int,
    B: float,
    length_ratio: float = 4.0,
    exact: bool = True,
    scallop: bool = True,
) -> float | np.ndarray:
    r"""Bending energy of the :math:`2m` circular cones between axial limits.

    ``exact=True`` sums Eq. (SI_UbendCone) over the cones,

    .. math:: U = 2m\cdot\frac B2\,\phi_c\,\frac{\cos^2\beta}{\sin\beta}
              \log\frac{L_{\max}}{L_{\min}},

    which is what the paper plots ("the full expression ... without any approximation").
    ``exact=False`` is the small-angle form Eq. (Ubend_theory) = Eq.
    (SI_UbendCone_final_generalLimits),
    :math:`U \approx B\log(L_{\max}/L_{\min})\,\pi(1+w)w/\rho_c^2`, from
    :math:`\cos\beta\approx1`, :math:`\sin\beta\approx\rho_c/L_c`, :math:`L_c\approx w` and
    :math:`\phi_c\rho_c = \pi(1+w)/m`. Both use the same :math:`\rho_c,\phi_c,\beta` from
    :func:`model.cone`, so their difference is the small-angle approximation alone.

    Parameters
    ----------
    delta : float or array_like
        Contraction, :math:`0\le\Delta\le1`.
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.
    B : float
        Bending modulus, > 0.
    length_ratio : float, optional
        :math:`L_{\max}/L_{\min}`; 4 is the paper's outer three quarters of the annulus.
    exact : bool, optional
        Full SI expression (default) or main-text small-angle form.
    scallop : bool, optional
        Use the :math:`\chi`-corrected cone (default, as in the paper).

    Returns
    -------
    float or ndarray
        Energy in the units of ``B``.
    """
    BB = float(v.positive("B", B, "bending modulus"))
    log_r = _log_ratio(length_ratio)
    c = cone(delta, w, m, scallop=scallop)
    g = flat_geometry(w, m)
    if exact:
        U = g.m * BB * np.asarray(c.phi_c) * np.cos(c.beta) ** 2 / np.sin(c.beta) * log_r
    else:
        U = BB * log_r * np.pi * (1.0 + g.w) * g.w / np.asarray(c.rho_c) ** 2
    return v.scalar_or_array(U, delta)


def curvature_energy(
    kappa_n_sq_integral: float | np.ndarray,
    w: float,
    B: float,
    length_ratio: float = 4.0,
    slant_length: float | None = None,
) -> float | np.ndarray:
    r"""Bending-energy estimate :math:`U_{\langle\kappa^2\rangle}` from the outer rim's curvature.

    Eq. (Ubend_cone_kappa) as printed,
    :math:`U = \frac B2\log(L_{\max}/L_{\min})\int ds\,\kappa_N^2`,
    has units of :math:`B/\text{length}`. The SI's band integral fixes the missing length: a band
    at distance :math:`\ell` from the apex along a generator has normal curvature
    :math:`\kappa_N\propto 1/\ell`, so :math:`\int_{\rm band}\kappa_N^2\,ds\propto1/\ell` and
    integrating over the slant from :math:`\ell_{\min}` to :math:`\ell_{\max}` gives

    .. math:: U = \frac B2 \log\frac{L_{\max}}{L_{\min}}\;
              \ell_{\rm rim}\int_{\rm rim} ds\,\kappa_N^2,

    with :math:`\ell_{\rm rim}` the slant distance from the cone apex to the outer rim. For the
    model's cones :math:`\ell_{\rm rim} = R_f = \rho_c/\sin\beta` and this equals
    :func:`bending_energy` (``exact=True``) identically; the default
    :math:`\ell_{\rm rim}=w` is the SI's :math:`L_c\approx w`, good to :math:`R_f/w - 1 =
    O((\pi/2mw)^2)`. The printed form corresponds to :math:`\ell_{\rm rim}=1` and is right only at
    :math:`w=1`.

    Parameters
    ----------
    kappa_n_sq_integral : float or array_like
        :math:`\int ds\,\kappa_N^2` around the whole outer rim (all :math:`2m` arcs), in units of
        inverse inner radius; :math:`2\pi(1+w)\langle\kappa^2\rangle_{\rm out}` in the paper's
        notation.
    w : float
        Annulus width.
    B : float
        Bending modulus, > 0.
    length_ratio : float, optional
        :math:`L_{\max}/L_{\min}` (4 in the paper).
    slant_length : float, optional
        :math:`\ell_{\rm rim}`; defaults to ``w``.

    Returns
    -------
    float or ndarray
        Energy in the units of ``B``.
    """
    ww = float(v.width(w))
    BB = float(v.positive("B", B, "bending modulus"))
    log_r = _log_ratio(length_ratio)
    k2 = v.finite("kappa_n_sq_integral", kappa_n_sq_integral)
    if np.any(k2 < 0):
        raise ValueError(f"kappa_n_sq_integral is an integral of a square, got {k2!r} < 0")
    ell = ww if slant_length is None else float(v.positive("slant_length", slant_length))
    return v.scalar_or_array(0.5 * BB * log_r * ell * k2, kappa_n_sq_integral)


def sinusoidal_strain_ratio(
    delta: float | np.ndarray, m: int, t: float, nu: float, r: float = 1.0
) -> float | np.ndarray:
    r"""Strain of separable sinusoidal wrinkles over the cone-triangle bending strain.

    SI Sec. "Comparison with separable, sinusoidal wrinkling": the radial strain of
    :math:`h = f(r)\cos m\theta` with :math:`f = \sqrt{2r\Delta}/m`,
    :math:`\epsilon^c_{rr}\simeq\Delta/(4m^2 r)`, over the bending strain of Eq. (SI_sigmaB),
    :math:`\epsilon^B_{\theta\theta}\simeq 2\,\frac{t^2}{12(1-\nu^2)}(m/2\pi r)^2`:

    .. math:: \frac{\epsilon^c}{\epsilon^B} \simeq \frac{6(1-\nu^2)\pi^2\,r\Delta}{m^4 t^2}.

    The printed formula gives 52.8 for :math:`m=25`, :math:`t=6.67\times10^{-4}`,
    :math:`\Delta=0.2`, :math:`\nu=0.475`, :math:`r=1`, consistent with the paper's "≈ 50".

    Parameters
    ----------
    delta : float or array_like
        Contraction, >= 0.
    m : int
        Wavenumber, >= 1.
    t : float
        Thickness (units of the inner radius), > 0.
    nu : float
        Poisson ratio in (-1, 0.5).
    r : float, optional
        Radius at which the strains are compared.

    Returns
    -------
    float or ndarray
    """
    d = v.contraction(delta, upper=None)
    mm = v.integer("m", m, 1)
    tt = float(v.positive("t", t, "sheet thickness"))
    rr = float(v.positive("r", r))
    return v.scalar_or_array(
        6.0 * (1.0 - v.poisson(nu) ** 2) * np.pi**2 * rr * d / (mm**4 * tt**2), delta
    )


def residual_strain(m: int, t: float, w: float, prefactor: float = 0.24) -> float:
    r"""Residual azimuthal strain at the outer rim, :math:`|\epsilon_{\theta\theta}^{\rm resid}|`.

    Eq. (bendingStrain), :math:`|\epsilon| \sim m^2t^2/(1+w)^2`, with the prefactor 0.24 of the
    linear fit of Fig. 4b. (The rectangular *Elastica* value :math:`\sigma=-2B/\lambda^2` would
    give :math:`1/(24\pi^2(1-\nu^2))\approx 0.0054` at :math:`\nu=0.475`, about 44 times smaller,
    the "roughly 50" of the main text.)

    Parameters
    ----------
    m : int
        Wavenumber, >= 1.
    t : float
        Thickness (units of the inner radius), > 0.
    w : float
        Annulus width.
    prefactor : float, optional
        Fit coefficient, > 0.

    Returns
    -------
    float
        Magnitude of the (compressive) strain.
    """
    mm = v.integer("m", m, 1)
    tt = float(v.positive("t", t, "sheet thickness"))
    ww = float(v.width(w))
    pf = float(v.positive("prefactor", prefactor))
    return pf * mm**2 * tt**2 / (1.0 + ww) ** 2
