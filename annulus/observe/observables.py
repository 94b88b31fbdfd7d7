r"""Ring observables of the wrinkled annulus: wavenumber, slope angles, strains, curvature.

Pure numpy on plain arrays, so the same measurements can be fed from any solver. A *ring* is a
closed material circle of the annulus (inner rim :math:`r=1`, outer rim :math:`r=1+w`, a mid
ring). Every ring function expects the nodes **ordered by increasing reference angle**
:math:`\theta_i` and **without a duplicated seam node**: the last node connects back to the
first, and that closing edge is always included.

Equation, section and figure labels refer to the paper
(Pal, Pocivavsek & Witten, "Faceted wrinkling by contracting a curved boundary"). Definitions
and conventions are collected in ``docs/observables.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "SlopeAngles",
    "apparent_radial_strain",
    "curvature_squared_integral",
    "fourier_wavenumber",
    "material_length_strain",
    "projected_arclength",
    "ring_sums",
    "sign_change_wavenumber",
    "slope_angles",
]

#: Samples with ``|z - mean| <= ZERO_RTOL * max|z - mean|`` count as exactly zero. Subtracting
#: the mean leaves round-off of order 1e-16 on samples that sit on a zero crossing; without a
#: tolerance their random sign could invent crossings at points where the profile only touches 0.
ZERO_RTOL = 1e-12


def _vector(name: str, a: object, min_size: int = 3) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array around the ring, got shape {arr.shape}")
    if arr.size < min_size:
        raise ValueError(
            f"{name} needs at least {min_size} samples around the ring, got {arr.size}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains non-finite values")
    return arr


def _same_size(name_a: str, a: np.ndarray, name_b: str, b: np.ndarray) -> None:
    if a.shape != b.shape:
        raise ValueError(
            f"{name_a} and {name_b} must have the same shape, got {a.shape} and {b.shape}"
        )


def _points(name: str, p: object, rows: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(p, dtype=float)
    if arr.ndim != 2 or arr.shape[0] not in rows:
        raise ValueError(
            f"{name} must have shape ({' or '.join(map(str, rows))}, n), got shape {arr.shape}"
        )
    if arr.shape[1] < 3:
        raise ValueError(f"{name} needs at least 3 nodes around the ring, got {arr.shape[1]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains non-finite values")
    if arr.shape[0] == 2:
        # A planar reference ring lives at z = 0; padding lets the same 3-D formulas apply.
        arr = np.vstack([arr, np.zeros((1, arr.shape[1]))])
    return arr


def _closed_edges(p: np.ndarray, name: str) -> np.ndarray:
    """Edge vectors p[i+1] - p[i] of the closed ring (last one wraps to the first node)."""
    e = np.roll(p, -1, axis=-1) - p
    length = np.sqrt(np.sum(e * e, axis=0))
    if np.any(length == 0.0):
        i = int(np.flatnonzero(length == 0.0)[0])
        raise ValueError(
            f"{name} has coincident consecutive nodes {i} and {(i + 1) % p.shape[-1]}: "
            "is the seam node listed twice? Rings must not repeat the first node at the end"
        )
    return e


def _signs(zc: np.ndarray, rtol: float) -> np.ndarray:
    """Signs -1/0/+1 of a mean-free profile, with near-zero round-off mapped to 0."""
    if not rtol >= 0.0:
        raise ValueError(f"rtol must be >= 0, got {rtol!r}")
    sg = np.sign(zc)
    sg[np.abs(zc) <= rtol * np.max(np.abs(zc))] = 0.0
    return sg


def sign_change_wavenumber(z: np.ndarray, rtol: float = ZERO_RTOL) -> int:
    r"""Wavenumber from the sign changes of the height around a closed ring.

    .. math:: m = \tfrac12 \#\{\text{sign changes of } z_i - \bar z,\ i = 0..n-1,
              \text{ cyclically}\},\qquad \bar z = \tfrac1n\sum_i z_i .

    A wrinkle of wavenumber :math:`m` has :math:`2m` zero crossings (the paper's :math:`m` counts
    crests, Sec. "A developable cone-triangle model": :math:`2m` triangles / cones).

    Samples with :math:`|z_i-\bar z| \le` ``rtol`` :math:`\max|z-\bar z|` count as zero and are
    skipped: the sign is compared between consecutive *non-zero* samples, so a sample lying
    exactly on a crossing counts once and a zero where the profile only touches 0 counts never.

    Parameters
    ----------
    z : array_like, shape (n,)
        Heights at the ring nodes, ordered around the ring (any start, no repeated seam node).
    rtol : float, optional
        Relative zero tolerance, see above.

    Returns
    -------
    int
        :math:`m`; 0 for a flat (constant) ring. The cyclic count is always even.
    """
    zz = _vector("z", z)
    sg = _signs(zz - zz.mean(), rtol)
    nonzero = sg[sg != 0.0]
    if nonzero.size < 2:
        return 0
    return int(np.count_nonzero(nonzero != np.roll(nonzero, -1))) // 2


def fourier_wavenumber(theta: np.ndarray, z: np.ndarray, kmax: int | None = None) -> int:
    r"""Dominant azimuthal mode :math:`k \ge 1` of :math:`z(\theta)` on a possibly non-uniform ring.

    Least-squares fit (not a quadrature projection, so non-uniform :math:`\theta` needs no
    weights) of

    .. math:: z(\theta) \approx a_0 + \sum_{k=1}^{K} a_k\cos k\theta + b_k \sin k\theta ,

    returning the :math:`k` of largest amplitude :math:`\sqrt{a_k^2+b_k^2}` (smallest :math:`k` on
    a tie). On the uniform full-circle grid the fit's columns are orthogonal and the
    coefficients are computed by the FFT instead (the same numbers, at a small fraction of
    the cost of the dense fit). :math:`\theta` is the *reference* (material) angle, the
    natural coordinate in which the paper counts :math:`m` wrinkles.

    Parameters
    ----------
    theta : array_like, shape (n,)
        Reference angles, strictly increasing, spanning less than :math:`2\pi`.
    z : array_like, shape (n,)
        Heights at those angles.
    kmax : int, optional
        Highest mode :math:`K` fitted, :math:`1 \le K` and :math:`2K < n` (so the
        :math:`2K+1` unknowns are not more than the samples). Default ``max(1, n // 4)``: far
        enough below the Nyquist limit that the fit stays well conditioned for irregular
        sampling. A true mode above :math:`K` is aliased, so choose :math:`K` above the expected
        :math:`m` (the paper observes :math:`7 \lesssim m \lesssim 35`).

    Returns
    -------
    int
        The dominant mode :math:`k`.

    Raises
    ------
    ValueError
        Bad shapes or ordering, ``kmax`` out of range, constant ``z``, or sampling too irregular
        to resolve ``kmax`` modes (rank-deficient fit).
    """
    th = _vector("theta", theta)
    zz = _vector("z", z)
    _same_size("theta", th, "z", zz)
    if np.any(np.diff(th) <= 0.0):
        raise ValueError("theta must be strictly increasing (nodes ordered around the ring)")
    if th[-1] - th[0] >= 2.0 * np.pi:
        raise ValueError("theta must span less than 2*pi: do not repeat the seam node at 2*pi")
    n = th.size
    k_hi = max(1, n // 4) if kmax is None else kmax
    if int(k_hi) != k_hi or not 1 <= k_hi or 2 * k_hi >= n:
        raise ValueError(f"kmax must be an integer with 1 <= kmax < n/2 = {n / 2}, got {kmax!r}")
    k_hi = int(k_hi)
    if np.ptp(zz) == 0.0:
        raise ValueError("z is constant around the ring: there is no azimuthal mode to pick")
    amp = (_uniform_amplitudes if _is_uniform(th) else _fitted_amplitudes)(th, zz, k_hi)
    return int(np.argmax(amp)) + 1


def _is_uniform(theta: np.ndarray) -> bool:
    """True when ``theta`` samples the whole circle at equal steps ``2 pi / n``."""
    return bool(np.allclose(np.diff(theta), 2.0 * np.pi / theta.size, rtol=1e-9, atol=0.0))


def _fitted_amplitudes(theta: np.ndarray, z: np.ndarray, k_hi: int) -> np.ndarray:
    """Amplitudes ``sqrt(a_k^2 + b_k^2)``, ``k = 1..k_hi``, of the least-squares fit."""
    phase = np.outer(theta, np.arange(1, k_hi + 1))
    design = np.hstack([np.ones((theta.size, 1)), np.cos(phase), np.sin(phase)])
    coef, _, rank, _ = np.linalg.lstsq(design, z, rcond=None)
    if rank < design.shape[1]:
        raise ValueError(
            f"theta sampling too irregular to resolve {k_hi} modes (fit rank {rank} < "
            f"{design.shape[1]}); pass a smaller kmax"
        )
    return np.hypot(coef[1 : k_hi + 1], coef[k_hi + 1 :])


def _uniform_amplitudes(theta: np.ndarray, z: np.ndarray, k_hi: int) -> np.ndarray:
    """The same amplitudes on the uniform full-circle grid, by the FFT.

    There the columns of the fit are orthogonal (discrete orthogonality of ``cos k theta``,
    ``sin k theta`` for ``k < n / 2``), so the least-squares coefficients are the discrete
    Fourier coefficients ``(2 / n) Z_k``; the phase ``theta_0`` only rotates them.
    """
    return 2.0 / z.size * np.abs(np.fft.rfft(z)[1 : k_hi + 1])


def projected_arclength(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    r"""Cumulative horizontal arclength along a closed ring and its total length :math:`L_{xy}`.

    .. math:: s_0 = 0,\quad s_i = \sum_{j<i} |(x,y)_{j+1}-(x,y)_j|,\qquad
              L_{xy} = s_{n-1} + |(x,y)_0-(x,y)_{n-1}| .

    :math:`L_{xy}` is the projected length of Eq. (inextensibility) and Fig. 4a inset (polygonal,
    so it underestimates a smooth curve by :math:`O(h^2)`).

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Deformed horizontal coordinates of the ring nodes, in ring order, no repeated seam node.

    Returns
    -------
    s : ndarray, shape (n,)
        Arclength at each node, starting at 0 at the first node.
    length : float
        Closed total length :math:`L_{xy}` (includes the last-to-first segment); use it as the
        ``period`` of :func:`slope_angles`.
    """
    xx = _vector("x", x)
    yy = _vector("y", y)
    _same_size("x", xx, "y", yy)
    seg = np.sqrt(np.sum(_closed_edges(np.vstack([xx, yy]), "(x, y)") ** 2, axis=0))
    s = np.concatenate(([0.0], np.cumsum(seg[:-1])))
    return s, float(s[-1] + seg[-1])


@dataclass(frozen=True, eq=False)
class SlopeAngles:
    """Statistics of wrinkle slope angles (radians), see :func:`slope_angles`.

    Attributes
    ----------
    mean : float
        Mean over all angles.
    std : float
        Population standard deviation (``ddof=0``) over all angles: the paper's Fig. 4c error bar.
    count : int
        Number of angles, two per half-wrinkle, i.e. ``4 m`` for wavenumber ``m``.
    angles : ndarray, shape (count,)
        The individual angles, ordered along the ring starting after the first zero crossing
        at or after ``s[0]``; per interval the left angle comes first.
    """

    mean: float
    std: float
    count: int
    angles: np.ndarray


def _zero_crossings(s: np.ndarray, zc: np.ndarray, sg: np.ndarray, period: float) -> np.ndarray:
    """Sorted zero crossings in [s0, s0 + period) of the periodic piecewise-linear profile."""
    n = s.size
    s0 = s[0]

    def unwrapped(idx: np.ndarray) -> np.ndarray:
        # idx in [0, 2n): indices past n belong to the next period of the ring.
        return s[idx % n] + period * (idx // n)

    nz = np.flatnonzero(sg)
    i = nz
    j = i + (np.roll(nz, -1) - i) % n  # next non-zero sample, unwrapped past the seam
    flip = sg[i] != sg[j % n]
    i, j = i[flip], j[flip]
    adjacent = j - i == 1
    c = np.empty(i.size)
    ia, ja = i[adjacent], j[adjacent]
    si, sj = unwrapped(ia), unwrapped(ja)
    c[adjacent] = si + (sj - si) * zc[ia] / (zc[ia] - zc[ja % n])
    # A run of exact zeros between opposite signs is one crossing, put at the run's middle.
    ib, jb = i[~adjacent], j[~adjacent]
    c[~adjacent] = 0.5 * (unwrapped(ib + 1) + unwrapped(jb - 1))
    return np.sort(s0 + np.mod(c - s0, period))


def slope_angles(
    s: np.ndarray, z: np.ndarray, period: float, rtol: float = ZERO_RTOL
) -> SlopeAngles:
    r"""Wrinkle slope angles :math:`\alpha`: zero crossing to adjacent extremum (Fig. 4a inset).

    Sec. "Evolution of wrinkle amplitude" defines :math:`\alpha` as "the slope angle of the line
    joining the zero-crossing of the wrinkle with the adjacent maximum". Here, on the closed
    profile :math:`(s_i, z_i)` in deformed coordinates (height against projected arclength):

    1. :math:`z_c = z - \bar z` with the arclength-weighted (periodic trapezoid) mean
       :math:`\bar z = \frac1P \sum_i \tfrac12(z_i+z_{i+1})(s_{i+1}-s_i)`, :math:`P` = period;
    2. zero crossings :math:`c_j` of :math:`z_c` by linear interpolation between consecutive
       samples of opposite sign, periodically (the seam edge :math:`s_{n-1}\to s_0+P` included);
       samples within ``rtol`` :math:`\max|z_c|` of zero count as zero, a zero sample between
       opposite signs is itself the crossing, a zero touched without a sign change is not one;
    3. in each interval :math:`(c_j, c_{j+1})` the extremum :math:`(s_e, z_e)` is the sample of
       largest :math:`|z_c|` (a node: no sub-node interpolation of the crest);
    4. two angles per interval, troughs included,

       .. math:: \alpha_{\rm L} = \arctan\frac{|z_e|}{s_e - c_j},\qquad
                 \alpha_{\rm R} = \arctan\frac{|z_e|}{c_{j+1} - s_e}.

    For :math:`z = A\sin(2\pi s/\lambda)` this gives :math:`\alpha=\arctan(4A/\lambda)`; for a
    zigzag of slope :math:`\tan\alpha_0` it gives :math:`\alpha_0` exactly.

    Parameters
    ----------
    s : array_like, shape (n,)
        Projected arclength of the nodes, strictly increasing, e.g. from
        :func:`projected_arclength`.
    z : array_like, shape (n,)
        Deformed heights of the nodes.
    period : float
        Closed length :math:`P` of the profile, :math:`P > s_{n-1}-s_0` (:math:`L_{xy}`).
    rtol : float, optional
        Relative zero tolerance.

    Returns
    -------
    SlopeAngles
        ``mean``, ``std`` (``ddof=0``) and ``count`` of the angles, plus the angles themselves.

    Raises
    ------
    ValueError
        Bad shapes, non-increasing ``s``, ``period`` too short, or fewer than 2 zero crossings
        (no wrinkle).
    """
    ss = _vector("s", s)
    zz = _vector("z", z)
    _same_size("s", ss, "z", zz)
    if np.any(np.diff(ss) <= 0.0):
        raise ValueError("s must be strictly increasing (nodes ordered along the ring)")
    per = float(period)
    if not np.isfinite(per) or per <= ss[-1] - ss[0]:
        raise ValueError(
            f"period must exceed s[-1] - s[0] = {ss[-1] - ss[0]!r} (it closes the ring), "
            f"got {period!r}"
        )
    ds = np.diff(np.append(ss, ss[0] + per))
    zbar = float(np.sum(0.5 * (zz + np.roll(zz, -1)) * ds) / per)
    zc = zz - zbar
    sg = _signs(zc, rtol)
    crossings = _zero_crossings(ss, zc, sg, per) if np.count_nonzero(sg) >= 2 else np.empty(0)
    if crossings.size < 2:
        raise ValueError(
            f"slope_angles needs at least 2 zero crossings of z - mean(z) (one wrinkle), found "
            f"{crossings.size}: the ring is flat or does not wrinkle"
        )
    left = crossings
    right = np.append(crossings[1:], crossings[0] + per)
    # Two copies of the ring cover every interval, including the one across the seam.
    s_ext = np.concatenate([ss, ss + per])
    z_ext = np.abs(np.concatenate([zc, zc]))
    lo = np.searchsorted(s_ext, left, side="right")
    hi = np.searchsorted(s_ext, right, side="left")
    angles = np.empty(2 * left.size)
    for q, (a, b, i0, i1) in enumerate(zip(left, right, lo, hi, strict=True)):
        e = i0 + int(np.argmax(z_ext[i0:i1]))
        angles[2 * q] = np.arctan2(z_ext[e], s_ext[e] - a)
        angles[2 * q + 1] = np.arctan2(z_ext[e], b - s_ext[e])
    return SlopeAngles(
        mean=float(angles.mean()), std=float(angles.std()), count=angles.size, angles=angles
    )


def apparent_radial_strain(
    L_xy_outer: float | np.ndarray,
    r_outer: float,
    delta: float | np.ndarray,
    width: float,
) -> float | np.ndarray:
    r"""Apparent radial strain from the projected length of the outer ring (Fig. 4a).

    Eq. (inextensibility), :math:`L_{xy}/L_0 = 1 + e_r/r` with :math:`L_0 = 2\pi r`, gives the
    radial displacement of the outer ring :math:`e_r = r\,(L_{xy}/(2\pi r) - 1)`. The inner rim
    has :math:`e_r = -\Delta` (imposed), so the change of the horizontal radial length divided by
    the width is

    .. math:: \epsilon_r^{\rm app} = \frac{e_r(r_{\rm out}) - (-\Delta)}{w}
              = \frac{L_{xy}/(2\pi) - r_{\rm out} + \Delta}{w}.

    Sign convention: :math:`\Delta \ge 0` is the inward contraction of the inner rim and
    :math:`e_r` is positive outward. :math:`\epsilon_r^{\rm app} = 0` when the outer ring moves
    in rigidly by :math:`\Delta`; it is negative (radial shortening, as reported in Fig. 4a) when
    the outer ring moves in by more than :math:`\Delta`.

    Parameters
    ----------
    L_xy_outer : float or array_like
        Projected length :math:`L_{xy}` of the outer ring (:func:`projected_arclength`).
    r_outer : float
        Reference radius of that ring (:math:`1+w`, or slightly less for an interior ring).
    delta : float or array_like
        Inner contraction :math:`\Delta \ge 0`.
    width : float
        Radial distance :math:`w` between inner rim and the measured ring.

    Returns
    -------
    float or ndarray
        :math:`\epsilon_r^{\rm app}` (float for scalar input).
    """
    L = np.asarray(L_xy_outer, dtype=float)
    d = np.asarray(delta, dtype=float)
    if not (np.all(np.isfinite(L)) and np.all(L > 0.0)):
        raise ValueError(f"L_xy_outer must be finite and > 0, got {L_xy_outer!r}")
    if not (np.all(np.isfinite(d)) and np.all(d >= 0.0)):
        raise ValueError(f"delta must be finite and >= 0 (inward contraction), got {delta!r}")
    for name, val in (("r_outer", r_outer), ("width", width)):
        if not (np.isfinite(val) and val > 0.0):
            raise ValueError(f"{name} must be finite and > 0, got {val!r}")
    e_r = L / (2.0 * np.pi) - r_outer
    out = (e_r + d) / width
    return float(out) if out.ndim == 0 else out


def material_length_strain(ref_points: np.ndarray, def_points: np.ndarray) -> float:
    r"""Mean azimuthal bond strain along a closed material ring (Fig. 4b).

    .. math:: \epsilon_{\theta\theta}^{\rm resid} = \frac1n\sum_{i=0}^{n-1}
              \frac{|\mathbf X_{i+1}-\mathbf X_i| - |\mathbf x_{i+1}-\mathbf x_i|}
                   {|\mathbf x_{i+1}-\mathbf x_i|},\qquad i+1 \equiv 0 \text{ for } i=n-1,

    with reference positions :math:`\mathbf x` and deformed positions :math:`\mathbf X`: the
    paper's "change in azimuthal bond lengths along a material circle slightly inside
    :math:`r=1+w`, and then averaging" (Sec. "Inextensibility and bending strains"). The
    average is unweighted over edges (chord lengths, full 3-D, not projected); for uniform
    edges it equals the strain of the total length.

    Parameters
    ----------
    ref_points : array_like, shape (2, n) or (3, n)
        Reference node positions (a planar ring may omit z).
    def_points : array_like, shape (3, n)
        Deformed node positions, same node order.

    Returns
    -------
    float
        Mean edge strain; negative means compression.
    """
    ref = _points("ref_points", ref_points, (2, 3))
    dfm = _points("def_points", def_points, (3,))
    if ref.shape != dfm.shape:
        raise ValueError(
            f"ref_points and def_points must have the same number of nodes, got "
            f"{ref.shape[1]} and {dfm.shape[1]}"
        )
    l_ref = np.sqrt(np.sum(_closed_edges(ref, "ref_points") ** 2, axis=0))
    l_def = np.sqrt(np.sum((np.roll(dfm, -1, axis=1) - dfm) ** 2, axis=0))
    return float(np.mean((l_def - l_ref) / l_ref))


def ring_sums(element_values: np.ndarray, element_ring: np.ndarray, n_rings: int) -> np.ndarray:
    r"""Sum per-element values (e.g. energies) over radial rings of elements (SI Fig. 5a).

    .. math:: U_k = \sum_{e:\ \mathrm{ring}(e) = k} u_e,\qquad k = 0..n_{\rm rings}-1 .

    SI "Departures from conical shape" plots such "ring energies", the energies summed over each
    azimuthal ring of finite elements.

    Parameters
    ----------
    element_values : array_like, shape (n_elements,)
        One value per element.
    element_ring : array_like of int, shape (n_elements,)
        Ring index of each element, in ``[0, n_rings)``.
    n_rings : int
        Number of rings; empty rings get 0.

    Returns
    -------
    ndarray, shape (n_rings,)
        Per-ring sums.
    """
    vals = _vector("element_values", element_values, min_size=0)
    ring = np.asarray(element_ring)
    if ring.shape != vals.shape:
        raise ValueError(
            f"element_ring must have the shape of element_values {vals.shape}, got {ring.shape}"
        )
    if int(n_rings) != n_rings or n_rings < 1:
        raise ValueError(f"n_rings must be a positive integer, got {n_rings!r}")
    if ring.size and not np.issubdtype(ring.dtype, np.integer):
        raise ValueError(f"element_ring must hold integers, got dtype {ring.dtype}")
    if ring.size and (ring.min() < 0 or ring.max() >= n_rings):
        raise ValueError(
            f"element_ring must lie in [0, {n_rings}), got range [{ring.min()}, {ring.max()}]"
        )
    return np.bincount(ring.astype(np.intp), weights=vals, minlength=int(n_rings))


def curvature_squared_integral(points: np.ndarray) -> float:
    r""":math:`\int\kappa^2\,ds` along a closed polyline from its discrete curvature.

    At vertex :math:`i` with incoming and outgoing edges :math:`\mathbf e_{i-1}, \mathbf e_i`,
    the turning angle :math:`\varphi_i = \angle(\mathbf e_{i-1}, \mathbf e_i)` and the dual length
    :math:`\ell_i = \tfrac12(|\mathbf e_{i-1}| + |\mathbf e_i|)` give :math:`\kappa_i =
    \varphi_i/\ell_i`, so

    .. math:: \int \kappa^2\, ds \approx \sum_i \kappa_i^2 \ell_i = \sum_i \varphi_i^2/\ell_i .

    :math:`\kappa` is the arc (Frenet) curvature of the space curve, without reference to the
    surface; the paper uses it for :math:`\langle\kappa^2\rangle_{\rm out} = \int\kappa^2 ds /
    (2\pi(1+w))` with :math:`\kappa\approx\kappa_N` for fine wrinkles (Sec. "Comparing
    energies", footnote; SI Fig. 2b inset: :math:`\kappa_N = \kappa\cos\beta`). The estimate
    converges as :math:`O(h^2)` for a smooth curve sampled by a smooth parametrisation (for the
    regular :math:`n`-gon of radius :math:`R` it is exactly
    :math:`\frac{2\pi}{R}\frac{\pi/n}{\sin(\pi/n)}`); abruptly varying edge lengths degrade it
    to first order.

    Parameters
    ----------
    points : array_like, shape (3, n) or (2, n)
        Deformed node positions in ring order, no repeated seam node.

    Returns
    -------
    float
        :math:`\int\kappa^2 ds`, in units of 1/length.
    """
    p = _points("points", points, (2, 3))
    e_next = _closed_edges(p, "points")
    e_prev = np.roll(e_next, 1, axis=1)
    l_next = np.sqrt(np.sum(e_next**2, axis=0))
    l_prev = np.roll(l_next, 1)
    cross = np.linalg.norm(np.cross(e_prev.T, e_next.T), axis=1)
    dot = np.sum(e_prev * e_next, axis=0)
    # atan2 of |cross| and dot keeps small turning angles accurate, unlike arccos of the dot.
    phi = np.arctan2(cross, dot)
    return float(np.sum(phi**2 / (0.5 * (l_prev + l_next))))
