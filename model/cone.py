"""The circular cone that bridges two adjacent tilted triangles (SI, cone construction)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from model import _validate as v
from model.geometry import alpha_out, flat_geometry, inverse_one_minus_sinc

__all__ = ["ConeSolution", "cone", "rho_c_approx", "scallop_threshold"]


@dataclass(frozen=True)
class ConeSolution:
    r"""One circular cone of the construction (SI Fig. 2b); arrays when ``delta`` is an array.

    Attributes
    ----------
    rho_c : float or ndarray
        Radius of the cone's outer circle (radius of curvature of the outer rim arc).
    phi_c : float or ndarray
        Angular extent of the outer arc about the cone axis.
    beta : float or ndarray
        Cone half-opening angle between axis and generators, :math:`\sin\beta=\rho_c/R_f`.
    L_c : float or ndarray
        Axial length from the apex to the plane of the outer circle,
        :math:`L_c = \rho_c/\tan\beta = R_f\cos\beta`.
    S : float
        Arc length of the outer arc: :math:`\pi(1+w)/m` with the scallop correction,
        :math:`R_f\phi_f` without.
    chord : float or ndarray
        Distance :math:`S_1` between the two triangle apexes the arc joins.
    alpha_out : float or ndarray
        Outer slope angle of this arc, the inscribed angle :math:`\phi_c/4`.
    """

    rho_c: float | np.ndarray
    phi_c: float | np.ndarray
    beta: float | np.ndarray
    L_c: float | np.ndarray
    S: float
    chord: float | np.ndarray
    alpha_out: float | np.ndarray


def cone(delta: float | np.ndarray, w: float, m: int, scallop: bool = True) -> ConeSolution:
    r"""Solve the SI's simultaneous equations for the circular cone.

    Eqs. (SI_coneConstruct_inextensibility), (SI_coneConstruct_end2end) and
    (SI_coneConstruct_beta):

    .. math:: \rho_c\phi_c = S,\qquad 2\rho_c\sin(\phi_c/2) = 2R_f\sin(\phi_t/2),
              \qquad \sin\beta = \rho_c/R_f,

    with :math:`S = \chi R_f\phi_f = \pi(1+w)/m` when ``scallop`` (SI, scalloped arc sectors) and
    :math:`S = R_f\phi_f` otherwise. Dividing the first two gives
    :math:`\sin(\phi_c/2)/(\phi_c/2) = S_1/S`, a monotone equation solved on
    :math:`\phi_c\in(0, 2\pi)`. The chord :math:`S_1 = 2\sin(\pi/2m)(w + \cos(\pi/2m)\cos\alpha)`
    uses the exact tilted angle of :func:`model.phi_t`.

    Without the scallop correction the cone is an exact isometric image of the flat sector
    (it is what :func:`model.surface` builds). With it, the arc length matches the true rim
    :math:`2\pi(1+w)/(2m)` and, as :math:`m\to\infty`, :math:`S_1/S \to 1-\Delta/(1+w)`, so
    :math:`\phi_c/4 \to` :func:`model.alpha_out` and :math:`\rho_c\to` :func:`rho_c_approx`.
    Because the flat apexes sit at radius :math:`\cos(\pi/2m)+w < 1+w`, the shortened arc cannot
    lie flat: at small :math:`\Delta` it would need :math:`\rho_c > R_f` (no cone of slant
    :math:`R_f`), and ``scallop=True`` raises ValueError there.

    Parameters
    ----------
    delta : float or array_like
        Contraction, :math:`0\le\Delta\le 1`.
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.
    scallop : bool, optional
        Apply the :math:`\chi` correction (default, as in the paper's energies).

    Returns
    -------
    ConeSolution
    """
    g = flat_geometry(w, m)
    cos_a = 1.0 - v.contraction(delta)
    half = np.pi / (2 * g.m)
    chord = 2.0 * np.sin(half) * (g.w + np.cos(half) * cos_a)
    S = np.pi * (1.0 + g.w) / g.m if scallop else g.R_f * g.phi_f
    x = np.asarray(inverse_one_minus_sinc(1.0 - chord / S))
    phi_c = 2.0 * x
    rho_c = S / phi_c
    if scallop and np.any(rho_c > g.R_f * (1.0 + 1e-12)):
        raise ValueError(
            f"scallop-corrected cone does not exist at delta = {delta!r} (w={g.w:g}, m={g.m}): "
            f"the arc of length pi(1+w)/m spanning the apex chord needs rho_c = "
            f"{np.max(rho_c):.4g} > R_f = {g.R_f:.4g}, i.e. sin(beta) > 1. This happens for "
            "small delta, where the shortened arc is too flat; use scallop=False there"
        )
    # Without scallop rho_c <= R_f analytically (phi_c >= phi_f); clip the last-ulp excess.
    sin_b = np.minimum(rho_c / g.R_f, 1.0)
    beta = np.arcsin(sin_b)
    L_c = g.R_f * np.sqrt(1.0 - sin_b**2)

    def out(a: np.ndarray) -> float | np.ndarray:
        return v.scalar_or_array(a, delta)

    return ConeSolution(
        rho_c=out(rho_c),
        phi_c=out(phi_c),
        beta=out(beta),
        L_c=out(L_c),
        S=float(S),
        chord=out(chord),
        alpha_out=out(phi_c / 4.0),
    )


def rho_c_approx(delta: float | np.ndarray, w: float, m: int) -> float | np.ndarray:
    r"""Small-splay cone radius, Eq. (rhoc).

    :math:`\rho_c \approx \pi(1+w)/(4 m\,\alpha_{\rm out})` follows from
    :math:`\rho_c\phi_c = \pi(1+w)/m` and :math:`\phi_c = 4\alpha_{\rm out}` with
    :math:`\alpha_{\rm out}` from Eq. (alphaOut).

    Parameters
    ----------
    delta : float or array_like
        Contraction, :math:`0 < \Delta \le 1` (diverges at :math:`\Delta = 0`, where the arc is
        flat).
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.

    Returns
    -------
    float or ndarray
    """
    g = flat_geometry(w, m)
    d = v.contraction(delta)
    if np.any(d == 0):
        raise ValueError("rho_c_approx diverges at delta = 0 (alpha_out = 0: the arc is flat)")
    return v.scalar_or_array(np.pi * (1.0 + g.w) / (4 * g.m * np.asarray(alpha_out(d, g.w))), delta)


def scallop_threshold(w: float, m: int) -> float:
    r"""Smallest :math:`\Delta` at which the scallop-corrected cone exists.

    Below it the arc :math:`\pi(1+w)/m` spanning the apex chord would need
    :math:`\rho_c > R_f` (see :func:`cone`); as :math:`\Delta` falls to it,
    :math:`\sin\beta \to 1` and the scalloped cone's bending energy falls to zero, while
    the exact isometric cone that :func:`model.predictions` uses below it has a finite
    energy, so the model's energy curve is discontinuous there.  Found by bisection on
    the existence of the cone (the chord, hence :math:`\rho_c`, decreases monotonically
    with :math:`\Delta`), to 1e-12.

    Parameters
    ----------
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.

    Returns
    -------
    float
        The threshold; 0 if the cone exists for every :math:`\Delta > 0`.
    """
    g = flat_geometry(w, m)

    def exists(delta: float) -> bool:
        try:
            cone(delta, g.w, g.m, scallop=True)
        except ValueError:
            return False
        return True

    lo, hi = 0.0, 1.0
    if exists(1e-15):
        return 0.0
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if exists(mid) else (mid, hi)
    return hi
