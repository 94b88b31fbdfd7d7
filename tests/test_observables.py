"""Tests of annulus.observe.observables on synthetic rings with known answers.

Every reference value is stated with the formula it comes from.
"""

from __future__ import annotations

import numpy as np
import pytest

from annulus.observe import observables as ob

TWO_PI = 2.0 * np.pi


def _ring(n: int, radius: float = 1.0) -> np.ndarray:
    th = TWO_PI * np.arange(n) / n
    return np.vstack([radius * np.cos(th), radius * np.sin(th), np.zeros(n)])


def _nonuniform_theta(n: int, seed: int = 0) -> np.ndarray:
    # Jittered grid: strictly increasing, within [0, 2pi), irregular spacing.
    rng = np.random.default_rng(seed)
    h = TWO_PI / n
    return h * (np.arange(n) + rng.uniform(-0.4, 0.4, n)) + 0.4 * h


# --- wavenumbers -------------------------------------------------------------------------


@pytest.mark.parametrize("m", [3, 7, 25, 35])
def test_sign_change_wavenumber_sinusoid(m):
    # z = A cos(m theta + phi) has 2m zero crossings on the closed ring -> m.
    th = TWO_PI * np.arange(400) / 400
    assert ob.sign_change_wavenumber(0.3 * np.cos(m * th + 0.37) + 5.0) == m


@pytest.mark.parametrize("m", [3, 7, 25, 35])
def test_sign_change_wavenumber_samples_on_zeros(m):
    # n = 4m uniform samples of cos(m theta) put every other sample on a zero crossing.
    th = TWO_PI * np.arange(4 * m) / (4 * m)
    assert ob.sign_change_wavenumber(np.cos(m * th)) == m


def test_sign_change_wavenumber_exact_zeros_and_touches():
    # Exact zeros between opposite signs: 2 crossings per period of (1, 0, -1, 0) -> m = 3.
    assert ob.sign_change_wavenumber([1.0, 0.0, -1.0, 0.0] * 3) == 3
    # Runs of zeros and zeros that only touch (1, 0, 1) add nothing: 2 crossings -> m = 1.
    assert ob.sign_change_wavenumber([2.0, 0.0, 2.0, 0.0, 0.0, -2.0, -2.0, 0.0]) == 1
    # Flat ring: no wrinkle.
    assert ob.sign_change_wavenumber(np.full(10, 4.2)) == 0


@pytest.mark.parametrize("m", [3, 7, 25, 35])
def test_fourier_wavenumber_nonuniform(m):
    # Least-squares fit of A cos(m theta + phi) plus a weaker mode 2 returns m.
    th = _nonuniform_theta(400, seed=m)
    z = 0.3 * np.cos(m * th + 1.1) + 0.1 * np.sin(2 * th) + 2.0
    assert ob.fourier_wavenumber(th, z) == m


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fft_amplitudes_match_the_least_squares_fit_on_a_uniform_ring(seed):
    """Gold check: the FFT shortcut gives the fit's amplitudes on the uniform full circle."""
    rng = np.random.default_rng(seed)
    n = 96 + seed
    theta = 0.3 + 2 * np.pi * np.arange(n) / n
    z = rng.standard_normal(n)
    assert ob._is_uniform(theta) and not ob._is_uniform(theta * 0.99)
    fitted = ob._fitted_amplitudes(theta, z, n // 3)
    np.testing.assert_allclose(ob._uniform_amplitudes(theta, z, n // 3), fitted,
                               rtol=1e-10, atol=1e-12)


def test_fourier_wavenumber_uniform_explicit_kmax():
    th = TWO_PI * np.arange(64) / 64
    assert ob.fourier_wavenumber(th, np.sin(7 * th), kmax=31) == 7


# --- projected arclength -----------------------------------------------------------------


def test_projected_arclength_square():
    # Unit square: s = 0, 1, 2, 3 and closed length L = 4.
    s, length = ob.projected_arclength([0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0])
    np.testing.assert_allclose(s, [0.0, 1.0, 2.0, 3.0], atol=1e-15)
    assert length == pytest.approx(4.0, abs=1e-15)


def test_projected_arclength_ngon():
    # Regular n-gon of radius R: L = 2 n R sin(pi/n).
    p = _ring(50, 1.3)
    _, length = ob.projected_arclength(p[0], p[1])
    assert length == pytest.approx(2 * 50 * 1.3 * np.sin(np.pi / 50), rel=1e-13)


# --- slope angles ------------------------------------------------------------------------


def test_slope_angles_zigzag_exact():
    # Triangle wave between +-A with crest spacing h has slope 2A/h: alpha0 = atan(2A/h).
    # Extra nodes inside the straight segments (non-uniform) must not change the answer.
    h, amp, n_crest = 0.1, 0.03, 20
    s_nodes, z_nodes = [], []
    for k in range(n_crest):
        sign = 1.0 if k % 2 == 0 else -1.0
        for f in (0.0, 0.13, 0.5, 0.71):
            s_nodes.append((k + f) * h)
            z_nodes.append(sign * amp * (1.0 - 2.0 * f))
    res = ob.slope_angles(np.array(s_nodes) + 0.02, z_nodes, period=n_crest * h)
    alpha0 = np.arctan(2 * amp / h)
    assert res.count == 2 * n_crest  # two angles per half-wrinkle: 4 m with m = n_crest / 2
    np.testing.assert_allclose(res.angles, alpha0, rtol=0, atol=1e-12)
    assert res.mean == pytest.approx(alpha0, abs=1e-12)
    assert res.std == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("m", [3, 7, 25])
def test_slope_angles_sinusoid(m):
    # z = A sin(2 pi s / lambda): the zero-to-crest line rises A over lambda/4, so
    # alpha = atan(4A/lambda). n = 8m samples put both zeros and crests on nodes.
    period, amp = 6.0, 0.05
    lam = period / m
    s = period * np.arange(8 * m) / (8 * m)
    res = ob.slope_angles(s, 1.5 + amp * np.sin(TWO_PI * s / lam), period)
    assert res.count == 4 * m
    assert res.mean == pytest.approx(np.arctan(4 * amp / lam), abs=1e-12)
    assert res.std < 1e-12


def test_slope_angles_crossing_on_seam_interval():
    # Shifted sinusoid: crossings fall between nodes and one interval straddles the seam.
    # Linear interpolation of the crossing and node-valued crests bias alpha by O((h/lam)^2),
    # so compare with atan(4A/lambda) at the level of that error (h/lam = 1/40).
    period, amp, m = 1.0, 0.02, 5
    s = period * (np.arange(200) + 0.5) / 200
    res = ob.slope_angles(s, amp * np.cos(TWO_PI * m * s + 0.3), period)
    assert res.count == 4 * m
    assert res.mean == pytest.approx(np.arctan(4 * amp * m / period), rel=5e-3)


def test_slope_angles_zero_runs_and_touches():
    # z = (1, 0, 0, -1, -1, 0, 0, 1) on s = 0..7, period 8 (mean 0): each zero run between
    # opposite signs is one crossing at its middle, s = 1.5 and 5.5. The first largest |z| in
    # each interval is at s = 3 and s = 7, so the angles are atan(1/1.5), atan(1/2.5) twice.
    res = ob.slope_angles(np.arange(8.0), [1, 0, 0, -1, -1, 0, 0, 1], 8.0)
    a, b = np.arctan(1 / 1.5), np.arctan(1 / 2.5)
    np.testing.assert_allclose(res.angles, [a, b, a, b], atol=1e-15)
    # A zero that is only touched (-1, 0, -1 around s = 4) is not a crossing.
    res = ob.slope_angles(np.arange(8.0), [3, 1, -1, -2, 0, -2, -1, 2], 8.0)
    assert res.count == 4


def test_slope_angles_from_deformed_ring():
    # Ring (R cos t, R sin t, A cos(m t)): projected length L = 2 pi R (up to the polygon
    # factor), wavelength lambda = L/m, so alpha = atan(4A/lambda) with crests and zeros on
    # nodes (n = 8m); the polygon makes lambda = L_polygon/m exact for the measured profile.
    radius, amp, m, n = 1.33, 0.02, 25, 8 * 25 * 4
    t = TWO_PI * np.arange(n) / n
    s, length = ob.projected_arclength(radius * np.cos(t), radius * np.sin(t))
    res = ob.slope_angles(s, amp * np.cos(m * t), length)
    assert res.count == 4 * m
    assert res.mean == pytest.approx(np.arctan(4 * amp * m / length), abs=1e-12)


# --- strains -----------------------------------------------------------------------------


def test_apparent_radial_strain_isometric_translation():
    # A ring of radius r_out - Delta: L = 2 pi (r_out - Delta), e_r = -Delta -> strain 0.
    w, delta = 0.33, 0.2
    r_out = 1.0 + w
    assert ob.apparent_radial_strain(TWO_PI * (r_out - delta), r_out, delta, w) == pytest.approx(
        0.0, abs=1e-14
    )


def test_apparent_radial_strain_extra_inward_motion():
    # A ring of radius r_out - Delta - d: e_r = -Delta - d -> strain -d/w; arrays broadcast.
    w, delta, d = 0.67, np.array([0.05, 0.1, 0.3]), 1e-3
    r_out = 1.0 + w
    out = ob.apparent_radial_strain(TWO_PI * (r_out - delta - d), r_out, delta, w)
    np.testing.assert_allclose(out, -d / w, rtol=1e-9)


def test_material_length_strain_uniform_scaling():
    # Every edge scaled by (1 + e): each edge strain is e, so the mean is e.
    th = np.sort(_nonuniform_theta(60))
    ref = np.vstack([1.2 * np.cos(th), 1.2 * np.sin(th)])
    dfm = 1.013 * np.vstack([ref, np.zeros(th.size)])
    assert ob.material_length_strain(ref, dfm) == pytest.approx(0.013, abs=1e-13)


def test_material_length_strain_isometric_zigzag():
    # Regular n-gon (edge l = 2R sin(pi/n)) pulled to radius R' and lifted to z = +-h with
    # (2R' sin(pi/n))^2 + (2h)^2 = l^2: every edge keeps its length -> strain 0.
    n, radius, radius_def = 40, 1.33, 1.2
    ref = _ring(n, radius)
    sn = np.sin(np.pi / n)
    h = 0.5 * np.sqrt((2 * radius * sn) ** 2 - (2 * radius_def * sn) ** 2)
    dfm = _ring(n, radius_def)
    dfm[2] = h * (-1.0) ** np.arange(n)
    assert ob.material_length_strain(ref, dfm) == pytest.approx(0.0, abs=1e-12)


# --- ring sums ---------------------------------------------------------------------------


def test_ring_sums_known_assignment():
    # Ring 0: 1 + 4 = 5, ring 1: 2, ring 2: empty -> 0, ring 3: 3 + 5 = 8.
    vals = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    ring = np.array([0, 1, 3, 0, 3])
    np.testing.assert_array_equal(ob.ring_sums(vals, ring, 4), [5.0, 2.0, 0.0, 8.0])


# --- curvature ---------------------------------------------------------------------------


def _observed_order(errors: list[float]) -> np.ndarray:
    # n doubles between entries: order = log2(e_n / e_2n).
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def test_curvature_integral_circle_second_order():
    # Circle of radius R: kappa = 1/R, length 2 pi R -> int kappa^2 ds = 2 pi / R.
    radius = 0.7
    exact = TWO_PI / radius
    errs = [
        abs(ob.curvature_squared_integral(_ring(n, radius)) / exact - 1.0) for n in (64, 128, 256)
    ]
    order = _observed_order(errs)
    assert np.all((order > 1.8) & (order < 2.2)), order
    # n-gon value is (2 pi / R)(pi/n)/sin(pi/n): relative error ~ (pi/n)^2/6 = 2.5e-5 at n=256.
    assert errs[-1] < 3e-5


def _fine_periodic_integral(f, n: int = 20000) -> float:
    # Periodic trapezoid rule: spectrally accurate for smooth periodic integrands.
    th = TWO_PI * np.arange(n) / n
    return float(np.sum(f(th)) * TWO_PI / n)


def test_curvature_integral_planar_wavy_ring():
    # Polar curve r = R + A cos(m theta) in the plane:
    # kappa = (r^2 + 2 r'^2 - r r'') / (r^2 + r'^2)^(3/2), ds = sqrt(r^2 + r'^2) dtheta.
    radius, amp, m = 1.0, 0.02, 7

    def integrand(th):
        r = radius + amp * np.cos(m * th)
        r1 = -amp * m * np.sin(m * th)
        r2 = -amp * m * m * np.cos(m * th)
        g = r * r + r1 * r1
        return (r * r + 2 * r1 * r1 - r * r2) ** 2 / g**2.5

    exact = _fine_periodic_integral(integrand)
    errs = []
    for n in (200, 400, 800):
        th = TWO_PI * np.arange(n) / n
        r = radius + amp * np.cos(m * th)
        pts = np.vstack([r * np.cos(th), r * np.sin(th)])
        errs.append(abs(ob.curvature_squared_integral(pts) / exact - 1.0))
    order = _observed_order(errs)
    assert np.all((order > 1.8) & (order < 2.2)), order
    assert errs[-1] < 1e-3


def test_curvature_integral_wrinkled_space_ring():
    # Space curve c = (R cos t, R sin t, A cos(m t)): kappa = |c' x c''| / |c'|^3,
    # ds = |c'| dt, so int kappa^2 ds = int |c' x c''|^2 / |c'|^5 dt.
    radius, amp, m = 1.33, 0.03, 25

    def curve(t, d):
        # d-th derivative of c(t) for d = 0, 1, 2.
        cs = [np.cos, lambda x: -np.sin(x), lambda x: -np.cos(x)][d]
        sn = [np.sin, np.cos, lambda x: -np.sin(x)][d]
        return np.vstack([radius * cs(t), radius * sn(t), amp * m**d * cs(m * t)])

    def integrand(t):
        c1, c2 = curve(t, 1), curve(t, 2)
        cr = np.cross(c1.T, c2.T)
        return np.sum(cr**2, axis=1) / np.sum(c1.T**2, axis=1) ** 2.5

    exact = _fine_periodic_integral(integrand)
    errs = []
    for n in (400, 800, 1600):
        errs.append(
            abs(ob.curvature_squared_integral(curve(TWO_PI * np.arange(n) / n, 0)) / exact - 1)
        )
    order = _observed_order(errs)
    assert np.all((order > 1.8) & (order < 2.2)), order


# --- error paths -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: ob.sign_change_wavenumber(np.ones((3, 3))), "1-D"),
        (lambda: ob.sign_change_wavenumber([1.0, -1.0]), "at least 3"),
        (lambda: ob.sign_change_wavenumber([1.0, np.nan, -1.0]), "non-finite"),
        (lambda: ob.sign_change_wavenumber([1.0, 0.0, -1.0], rtol=-1.0), "rtol"),
        (lambda: ob.fourier_wavenumber([0.0, 1.0, 2.0, 3.0], [1.0, 2.0, 3.0]), "same shape"),
        (lambda: ob.fourier_wavenumber([0.0, 2.0, 1.0], [1.0, 2.0, 3.0]), "strictly increasing"),
        (lambda: ob.fourier_wavenumber([0.0, 1.0, TWO_PI], [1.0, 2.0, 3.0]), "2\\*pi"),
        (lambda: ob.fourier_wavenumber(np.arange(8.0) * 0.7, np.arange(8.0), kmax=4), "kmax"),
        (lambda: ob.fourier_wavenumber(np.arange(8.0) * 0.7, np.arange(8.0), kmax=0), "kmax"),
        (lambda: ob.fourier_wavenumber(np.arange(8.0) * 0.7, np.arange(8.0), kmax=1.5), "kmax"),
        (lambda: ob.fourier_wavenumber(np.arange(8.0) * 0.7, np.ones(8)), "constant"),
        (
            # All samples at almost the same angle cannot resolve 3 modes.
            lambda: ob.fourier_wavenumber(1e-9 * np.arange(8.0), np.arange(8.0), kmax=3),
            "irregular",
        ),
        (lambda: ob.projected_arclength([0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0]), "same shape"),
        (lambda: ob.projected_arclength([0.0, 1.0, 0.0], [0.0, 0.0, 0.0]), "seam"),
        (
            lambda: ob.slope_angles([0.0, 1.0, 2.0], [1.0, 1.0, 1.0], 3.0),
            "at least 2 zero crossings",
        ),
        (lambda: ob.slope_angles([0.0, 1.0, 2.0], [1.0, 2.0, 1.0], 2.0), "period"),
        (lambda: ob.slope_angles([0.0, 2.0, 1.0], [1.0, -2.0, 1.0], 3.0), "strictly"),
        (lambda: ob.slope_angles([0.0, 1.0, 2.0, 3.0], [1.0, -2.0, 1.0], 4.0), "same shape"),
        (lambda: ob.apparent_radial_strain(-1.0, 1.3, 0.1, 0.3), "L_xy_outer"),
        (lambda: ob.apparent_radial_strain(7.0, 1.3, -0.1, 0.3), "delta"),
        (lambda: ob.apparent_radial_strain(7.0, 0.0, 0.1, 0.3), "r_outer"),
        (lambda: ob.apparent_radial_strain(7.0, 1.3, 0.1, np.inf), "width"),
        (lambda: ob.material_length_strain(np.zeros((4, 5)), np.zeros((3, 5))), "shape"),
        (lambda: ob.material_length_strain(_ring(5), _ring(6)), "number of nodes"),
        (lambda: ob.material_length_strain(_ring(5)[:2], _ring(5)[:2]), "shape"),
        (lambda: ob.material_length_strain(_ring(2), _ring(2)), "at least 3"),
        (
            lambda: ob.material_length_strain(np.hstack([_ring(4), _ring(4)[:, :1]]), _ring(5)),
            "seam",
        ),
        (lambda: ob.ring_sums([1.0, 2.0], [0, 1, 1], 2), "shape"),
        (lambda: ob.ring_sums([1.0, 2.0], [0, 2], 2), "lie in"),
        (lambda: ob.ring_sums([1.0, 2.0], [0, -1], 2), "lie in"),
        (lambda: ob.ring_sums([1.0, 2.0], [0.0, 1.0], 2), "integers"),
        (lambda: ob.ring_sums([1.0, 2.0], [0, 1], 0), "n_rings"),
        (lambda: ob.curvature_squared_integral(np.zeros((1, 5))), "shape"),
        (lambda: ob.curvature_squared_integral(np.zeros((3, 5))), "coincident"),
    ],
)
def test_value_errors(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# --- validity warnings (annulus.observe.validity) ------------------------------------------


def _step(delta=0.2, m=12, alpha_in=0.6, bending_outer=1.0, stretching_outer=0.01):
    return {"delta": delta, "m": m, "alpha_in": alpha_in,
            "energy": {"bending_outer": bending_outer, "stretching_outer": stretching_outer}}


def test_validity_warnings_fire_exactly_beyond_their_thresholds():
    from annulus.observe import validity
    from annulus.scenes.scene import Scene

    scene = Scene()  # n_theta = 192: 16 elements per wavelength of m = 12
    assert validity.warnings(scene, []) == []
    assert validity.warnings(scene, [_step()]) == []
    share = validity.MAX_STRETCHING_SHARE
    below = _step(stretching_outer=0.99 * share / (1 - share))
    above = _step(stretching_outer=1.01 * share / (1 - share))
    assert validity.warnings(scene, [below]) == []
    assert ["stretching" in w for w in validity.warnings(scene, [above])] == [True]
    steep = [_step(alpha_in=validity.MAX_SLOPE + 0.01), _step(alpha_in=float("nan"))]
    assert ["FvK" in w for w in validity.warnings(scene, steep)] == [True]
    assert validity.warnings(scene, [_step(alpha_in=validity.MAX_SLOPE)]) == []
    coarse = validity.warnings(scene, [_step(m=13)])  # 192 / 13 = 14.8 < 16
    assert ["elements per wavelength" in w for w in coarse] == [True]
    assert validity.warnings(scene, [_step(m=1)]) == []  # no wavelength measured
