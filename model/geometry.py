"""Flat construction, triangle tilt and slope angles of the cone-triangle model.

Lengths are in units of the inner radius, angles in radians. Equation labels refer to
the paper (Pal, Pocivavsek & Witten, Soft Matter 2024, arXiv:2206.03552).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from model import _validate as v

__all__ = [
    "FlatGeometry",
    "alpha_in",
    "alpha_in_fvk",
    "alpha_out",
    "chi",
    "cone_strain",
    "flat_geometry",
    "inverse_one_minus_sinc",
    "m_min",
    "phi_t",
    "splay",
]


def _one_minus_sinc(x: float) -> float:
    """1 - sin(x)/x without the cancellation that ruins it for small x."""
    if x < 1e-2:
        x2 = x * x
        # Taylor series; the next term x^8/9! is below 1e-22 relative here.
        return x2 / 6.0 - x2 * x2 / 120.0 + x2 * x2 * x2 / 5040.0
    return 1.0 - np.sin(x) / x


def _inverse_one_minus_sinc_scalar(p: float) -> float:
    if p == 0.0:
        return 0.0
    # xtol is tiny so that the *relative* accuracy (rtol) governs even for x ~ sqrt(6 p) << 1.
    return brentq(
        lambda x: _one_minus_sinc(x) - p, 0.0, np.pi, xtol=1e-300, rtol=4 * np.finfo(float).eps
    )


def inverse_one_minus_sinc(p: float | np.ndarray) -> float | np.ndarray:
    """Solve ``1 - sin(x)/x = p`` for ``x`` in ``[0, pi)``.

    Both the outer slope angle (Eq. alphaOut) and the cone opening (Eq. SI_coneConstruct_end2end
    combined with Eq. SI_coneConstruct_inextensibility) reduce to this chord/arc inversion.
    The argument is ``p = 1 - chord/arc`` rather than ``chord/arc`` so that tiny contractions
    keep full relative precision.

    Parameters
    ----------
    p : float or array_like
        ``1 - chord/arc``, in ``[0, 1)``.

    Returns
    -------
    float or ndarray
        ``x`` (half the arc's opening angle), increasing from 0 at ``p = 0`` to ``pi`` as
        ``p -> 1``.
    """
    arr = v.finite("p", p)
    if np.any(arr < 0) or np.any(arr >= 1):
        raise ValueError(f"1 - chord/arc must lie in [0, 1), got {p!r}")
    out = np.vectorize(_inverse_one_minus_sinc_scalar, otypes=[float])(arr)
    return v.scalar_or_array(out, p)


def alpha_in(delta: float | np.ndarray, r: float = 1.0) -> float | np.ndarray:
    r"""Inner slope angle of the exactly isometric, tilted triangles.

    Implements Eq. (alphaIn): :math:`\cos\alpha_{\rm in} = 1 - \Delta/r`. A triangle base of
    length :math:`L` keeps its length but its horizontal projection shrinks to :math:`L(1-\Delta/r)`
    (Eq. inextensibility with :math:`e_r = -\Delta`), so it tilts by :math:`\alpha_{\rm in}`.

    Parameters
    ----------
    delta : float or array_like
        Radial contraction of the inner boundary, :math:`0 \le \Delta \le r`.
    r : float, optional
        Radius of the contracted boundary (1 for the inner rim).

    Returns
    -------
    float or ndarray
        :math:`\alpha_{\rm in}` in radians, in :math:`[0, \pi/2]`.
    """
    rr = float(v.positive("r", r))
    d = v.contraction(np.asarray(delta, dtype=float) / rr)
    return v.scalar_or_array(np.arccos(1.0 - d), delta)


def alpha_in_fvk(delta: float | np.ndarray, r: float = 1.0) -> float | np.ndarray:
    r"""Inner slope angle predicted by Föppl–von Kármán kinematics.

    The FvK hoop strain at the inner edge is
    :math:`\epsilon_{\theta\theta} = -\Delta/r + \tfrac12(\partial_\theta w/r)^2`
    (Eq. SI_epsilontt with :math:`u_r=-\Delta`, :math:`\partial_\theta u_\theta=0`), so isometry
    gives :math:`|\partial_\theta w|/r = \sqrt{2\Delta/r}`. Measured against the deformed,
    projected arclength :math:`(r-\Delta)\,d\theta` this is

    .. math:: \tan\alpha = \frac{\sqrt{2\Delta/r}}{1-\Delta/r}.

    It agrees with :func:`alpha_in` to leading order, :math:`\alpha\approx\sqrt{2\Delta/r}`, and
    exceeds it at :math:`O(\Delta^{3/2})` because FvK drops the :math:`\Delta^2` term of the exact
    :math:`\sin^2\alpha = 2\Delta - \Delta^2`. Derivation in ``docs/model.md``.

    Parameters
    ----------
    delta : float or array_like
        Radial contraction, :math:`0 \le \Delta < r`.
    r : float, optional
        Radius of the contracted boundary.

    Returns
    -------
    float or ndarray
        Slope angle in radians.
    """
    rr = float(v.positive("r", r))
    d = v.contraction(np.asarray(delta, dtype=float) / rr)
    if np.any(d >= 1):
        raise ValueError(
            f"alpha_in_fvk needs delta/r < 1 (the projected circle r - delta must not vanish), "
            f"got delta/r = {delta!r}/{r!r}"
        )
    return v.scalar_or_array(np.arctan2(np.sqrt(2.0 * d), 1.0 - d), delta)


def alpha_out(delta: float | np.ndarray, w: float | np.ndarray) -> float | np.ndarray:
    r"""Outer slope angle of a circular-arc wrinkle.

    Implements Eq. (alphaOut): the root on :math:`[0, \pi/2)` of
    :math:`\sin 2\alpha/(2\alpha) = 1 - \Delta/(1+w)`. The line from a zero crossing of a
    circular arc to its crest makes the inscribed angle :math:`\alpha=\phi/4` with the chord, and
    chord/arc :math:`= \sin(\phi/2)/(\phi/2)`; the chord/arc ratio is the projected/material
    length ratio of the outer rim, Eq. (inextensibility) at :math:`r = 1+w`.

    Parameters
    ----------
    delta : float or array_like
        Contraction; :math:`\Delta/(1+w)` must lie in :math:`[0, 1)`.
    w : float or array_like
        Annulus width.

    Returns
    -------
    float or ndarray
        :math:`\alpha_{\rm out}` in radians (0 at :math:`\Delta=0`, :math:`\to\pi/2` as
        :math:`\Delta\to 1+w`).
    """
    ww = v.width(w)
    d = v.contraction(delta, upper=None)
    p = d / (1.0 + ww)
    if np.any(p >= 1):
        raise ValueError(
            f"alpha_out needs delta/(1+w) in [0, 1): the projected outer rim 1 - delta/(1+w) "
            f"must stay positive; got delta={delta!r}, w={w!r}"
        )
    out = 0.5 * np.asarray(inverse_one_minus_sinc(p))
    return out if np.ndim(out) else float(out)


def splay(w: float | np.ndarray, m: int) -> float | np.ndarray:
    r"""Cone splay parameter :math:`\eta = \pi(1+w)/(m w)`.

    Defined in the caption of Fig. 4c; it is the flat sector angle :math:`\phi_f` at large
    :math:`m` and the expansion parameter of every small-angle formula of the model.

    Parameters
    ----------
    w : float or array_like
        Annulus width.
    m : int
        Wavenumber (number of wrinkles; the construction has :math:`2m` triangles and cones).

    Returns
    -------
    float or ndarray
        :math:`\eta`.
    """
    ww = v.width(w)
    mm = v.integer("m", m, 1)
    return v.scalar_or_array(np.pi * (1.0 + ww) / (mm * ww), w)


@dataclass(frozen=True)
class FlatGeometry:
    """Flat cone-triangle layout for one ``(w, m)`` (Fig. 2b, SI Fig. 1a).

    Attributes
    ----------
    w, m : float, int
        Width and wavenumber.
    h : float
        Triangle base, the side of the regular :math:`2m`-gon inscribed in the unit circle,
        :math:`h = 2\\sin(\\pi/2m)`.
    R_f : float
        Triangle edge (equal sides) and radius of the flat sector,
        :math:`R_f = \\sqrt{w^2 + h^2/4}`.
    gamma : float
        Base angle of the isosceles triangle, :math:`\\gamma = \\arctan(2w/h)`.
    phi_f : float
        Flat sector angle at the shared vertex, :math:`\\phi_f = \\pi + \\pi/m - 2\\gamma`
        (the full angle :math:`2\\pi` minus the polygon's interior angle
        :math:`\\pi - \\pi/m` minus two base angles).
    apothem : float
        Distance from the centre to a triangle base, :math:`\\cos(\\pi/2m)`.
    """

    w: float
    m: int
    h: float
    R_f: float
    gamma: float
    phi_f: float
    apothem: float


def _flat(w: float, m: int) -> FlatGeometry:
    half = np.pi / (2 * m)
    h = 2.0 * np.sin(half)
    gamma = float(np.arctan2(2.0 * w, h))
    # pi/m + 2*atan(h/2w) equals pi + pi/m - 2*gamma but keeps precision when phi_f is small.
    phi_f = float(np.pi / m + 2.0 * np.arctan2(h, 2.0 * w))
    return FlatGeometry(
        w=float(w),
        m=int(m),
        h=float(h),
        R_f=float(np.hypot(w, h / 2.0)),
        gamma=gamma,
        phi_f=phi_f,
        apothem=float(np.cos(half)),
    )


def m_min(w: float) -> int:
    r"""Smallest wavenumber for which the cone construction exists.

    SI Sec. "Limits of the cone-triangle construction": the construction needs
    :math:`\phi_f < \pi`, i.e. the edges of two adjacent triangles must span a triangle
    (:math:`\triangle AOB`). With :math:`\phi_f = \pi/m + 2\arctan(h/2w)` this is
    :math:`w > \sin(\pi/2m)\tan(\pi/2m)`, whose right side decreases with :math:`m`.
    The paper quotes :math:`m_{\min}(0.2) = 4` and :math:`m_{\min} = 2` for wide annuli
    (here: :math:`w > \sin(\pi/4)\tan(\pi/4) = 1/\sqrt2`).

    Parameters
    ----------
    w : float
        Annulus width.

    Returns
    -------
    int
        :math:`m_{\min}^{\rm cone}(w) \ge 2`.
    """
    ww = float(v.width(w))
    # sin(x)tan(x) >= x^2, so phi_f < pi requires pi/2m < sqrt(w): start the search there.
    m = max(2, int(np.ceil(np.pi / (2.0 * np.sqrt(ww)))) - 1)
    while _flat(ww, m).phi_f >= np.pi:
        m += 1
    return m


def _check_m(m: int, w: float) -> int:
    mm = v.integer("m", m, 2)
    lo = m_min(w)
    if mm < lo:
        raise ValueError(
            f"m = {mm} is below m_min(w={w:g}) = {lo}: the flat sector angle "
            f"phi_f = {_flat(w, mm).phi_f:.4f} >= pi, so adjacent triangle edges do not span a "
            "triangle and no cone fits between them (SI, limits of the construction)"
        )
    return mm


def flat_geometry(w: float, m: int) -> FlatGeometry:
    """Flat construction: the inscribed :math:`2m`-gon with isosceles triangles of height ``w``.

    Geometry of Sec. "A developable cone-triangle model" and SI Fig. 1a; see
    :class:`FlatGeometry` for the formulas of each field.

    Parameters
    ----------
    w : float
        Annulus width (triangle height).
    m : int
        Wavenumber, an integer ``>= m_min(w)``.

    Returns
    -------
    FlatGeometry
    """
    ww = float(v.width(w))
    return _flat(ww, _check_m(m, ww))


def chi(w: float, m: int) -> float:
    r"""Scallop correction :math:`\chi = \pi(1+w)/(m R_f \phi_f)`.

    SI Sec. "Correcting for scalloped arc sectors": the flat sectors' arcs (radius
    :math:`R_f` about the inner vertices) form a scalloped outer rim of length
    :math:`2 m R_f\phi_f`, longer than the annulus rim :math:`2\pi(1+w)`; :math:`\chi` rescales
    the arc length in Eq. (SI_coneConstruct_inextensibility). :math:`\chi \le 1`, and
    :math:`\chi\to 1` for large :math:`w` and :math:`m`.

    Parameters
    ----------
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.

    Returns
    -------
    float
    """
    g = flat_geometry(w, m)
    return float(np.pi * (1.0 + g.w) / (g.m * g.R_f * g.phi_f))


def phi_t(
    delta: float | np.ndarray, w: float, m: int, projected: bool = False
) -> float | np.ndarray:
    r"""Angle between the edges of two adjacent tilted triangles at their shared vertex.

    SI Sec. "Calculating the conical strain": each triangle is rotated rigidly by
    :math:`\alpha = \alpha_{\rm in}(\Delta)` about its mid-line, adjacent triangles in opposite
    senses, and :math:`\phi_t/2` is the angle between the tilted edge :math:`\overrightarrow{O'Q}`
    and the vertical mirror plane through the bisector :math:`\overrightarrow{OZ}`. With
    :math:`s=\sin(\pi/2m)`, :math:`c=\cos(\pi/2m)` the edge has components
    :math:`s(w + c\cos\alpha)` normal to that plane and :math:`(wc - s^2\cos\alpha,\ s\sin\alpha)`
    in it (radial, vertical), so

    .. math:: \phi_t = 2\,\mathrm{atan2}\big(s(w+c\cos\alpha),\,
              \sqrt{(wc-s^2\cos\alpha)^2 + s^2\sin^2\alpha}\big),

    equivalently :math:`2R_f\sin(\phi_t/2) = 2s(w + c\cos\alpha)`, the distance between the two
    triangle apexes (Eq. SI_coneConstruct_end2end). This exact 3-D angle is what the cone must
    span, and is the default.

    The SI's steps 3-4 instead take the angle between the *horizontal projection*
    :math:`(-\tfrac h2\cos\alpha, w)` of the edge and :math:`\overrightarrow{OZ}`; that gives
    :math:`\phi_t = \phi_f - 2[\arctan(h/2w) - \arctan(h\cos\alpha/2w)]`
    (``projected=True``). Both reduce to :math:`\phi_f - (h/w)\Delta + O((h/w)^2)`, the SI's
    expansion; they differ at second order because the projection drops the edge's vertical
    component.

    Parameters
    ----------
    delta : float or array_like
        Contraction, :math:`0\le\Delta\le 1`.
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.
    projected : bool, optional
        Return the SI's projected-angle variant instead of the exact 3-D angle.

    Returns
    -------
    float or ndarray
        :math:`\phi_t` in radians; :math:`\phi_t(0) = \phi_f`.
    """
    g = flat_geometry(w, m)
    cos_a = 1.0 - v.contraction(delta)
    half = np.pi / (2 * g.m)
    s, c = np.sin(half), np.cos(half)
    if projected:
        out = np.pi / g.m + 2.0 * np.arctan2(s * cos_a, g.w)
    else:
        sin_a = np.sqrt(np.clip(1.0 - cos_a**2, 0.0, None))
        normal = s * (g.w + c * cos_a)
        in_plane = np.hypot(g.w * c - s * s * cos_a, s * sin_a)
        out = 2.0 * np.arctan2(normal, in_plane)
    return v.scalar_or_array(out, delta)


def cone_strain(
    delta: float | np.ndarray, w: float, m: int, approx: bool = False
) -> float | np.ndarray:
    r"""Conical squeeze :math:`\epsilon_{\rm cone} = (\phi_t - \phi_f)/\phi_f`.

    SI Sec. "Calculating the conical strain". With ``approx=True`` returns the large-:math:`m`
    limit Eq. (SI_epsilonCone), :math:`\epsilon_{\rm cone} \approx -\Delta/(1+w)`, obtained from
    :math:`\phi_t \approx \phi_f - (h/w)\Delta`, :math:`h/w\approx\pi/(mw)` and
    :math:`\phi_f\approx\pi(1+w)/(mw)`.

    Parameters
    ----------
    delta : float or array_like
        Contraction, :math:`0\le\Delta\le 1`.
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.
    approx : bool, optional
        Return Eq. (SI_epsilonCone) instead of the exact value.

    Returns
    -------
    float or ndarray
        :math:`\epsilon_{\rm cone} \le 0`.
    """
    g = flat_geometry(w, m)
    if approx:
        return v.scalar_or_array(-v.contraction(delta) / (1.0 + g.w), delta)
    return v.scalar_or_array((np.asarray(phi_t(delta, w, m)) - g.phi_f) / g.phi_f, delta)
