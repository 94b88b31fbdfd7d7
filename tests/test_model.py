"""Tests of the cone-triangle model (``model/``) against the claims of the paper.

Equation and figure labels refer to the paper (Pal, Pocivavsek & Witten, arXiv:2206.03552).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

import model
from model.energy import bending_modulus
from model.predictions import PREDICTION_UNITS

PAPER_SAMPLE = {"w": 1.0, "m": 25, "t": 6.67e-4, "E": 0.907125e6, "nu": 0.475}  # Fig. 5
WIDTHS = [0.33, 0.67, 1.0, 1.67]  # Methods / Fig. 4c markers


# --- flat construction and its limits ---------------------------------------------------------


def test_m_min_paper_values():
    # SI "Limits of the cone-triangle construction": m_min(0.2) = 4, and 2 for wide annuli.
    assert model.m_min(0.2) == 4
    for w in [1.0, 1.67, 5.0]:
        assert model.m_min(w) == 2


@pytest.mark.parametrize("w", [0.05, 0.2, 0.33, 0.5])
def test_m_min_is_the_phi_f_below_pi_threshold(w):
    # Definition (SI): smallest m >= 2 with phi_f < pi; phi_f = pi + pi/m - 2 gamma.
    lo = model.m_min(w)
    assert model.flat_geometry(w, lo).phi_f < math.pi
    if lo > 2:
        half = math.pi / (2 * (lo - 1))
        phi_prev = math.pi + math.pi / (lo - 1) - 2 * math.atan2(2 * w, 2 * math.sin(half))
        assert phi_prev >= math.pi


@pytest.mark.parametrize(("w", "m"), [(0.2, 4), (0.33, 7), (1.0, 25), (1.67, 2)])
def test_flat_geometry_fields(w, m):
    g = model.flat_geometry(w, m)
    # Inscribed regular 2m-gon side; isosceles triangle of height w (Fig. 2b).
    assert g.h == pytest.approx(2 * math.sin(math.pi / (2 * m)), rel=1e-15)
    assert math.sqrt(g.R_f**2 - g.h**2 / 4) == pytest.approx(w, rel=1e-13)
    assert g.gamma == pytest.approx(math.atan(2 * w / g.h), rel=1e-14)
    # Angles around an inner vertex: polygon interior pi - pi/m, two base angles, the sector.
    assert g.phi_f + 2 * g.gamma + (math.pi - math.pi / m) == pytest.approx(2 * math.pi, rel=1e-14)


def test_phi_f_tends_to_splay():
    # SI "conical strain": phi_f ~ pi(1+w)/(m w) = eta for large m (relative error O(1/m^2)).
    errs = [abs(model.flat_geometry(1.0, m).phi_f / model.splay(1.0, m) - 1) for m in (25, 100)]
    assert errs[1] < errs[0] / 10 and errs[1] < 1e-4


def test_splay_paper_values():
    # Fig. 4c caption: eta = 0.25 for (w=1, m=25) and 1.8 for (w=0.33, m=7).
    assert model.splay(1.0, 25) == pytest.approx(0.25, abs=0.005)
    assert model.splay(0.33, 7) == pytest.approx(1.8, abs=0.01)


# --- scallop correction -----------------------------------------------------------------------


def test_chi_below_one_in_paper_range():
    # SI "scalloped arc sectors": chi <= 1; checked over w in [0.2, 2.5] (paper: 0.33-1.67).
    for w in [0.2, 0.33, 0.67, 1.0, 1.67, 2.5]:
        for m in range(model.m_min(w), 100):
            assert model.chi(w, m) <= 1.0


def test_chi_tends_to_one_for_large_w_and_m():
    # SI: chi ~ 1 for large w and m (narrow splay); |chi - 1| shrinks along both directions.
    by_m = [abs(model.chi(1.0, m) - 1) for m in (7, 25, 100)]
    by_w = [abs(model.chi(w, 7) - 1) for w in (0.33, 1.0, 10.0, 100.0)]
    assert by_m == sorted(by_m, reverse=True) and by_m[-1] < 1e-4
    assert by_w[-1] < 1e-3 and by_w[-1] < by_w[0] / 100


def test_chi_exceeds_one_for_very_wide_annuli():
    # Expanding m R_f phi_f to O(m^-2): m R_f phi_f - pi(1+w) ~ (pi^3/8m^2)(1/w + 1/3w^2 - 1/3),
    # which changes sign at w = (3 + sqrt 13)/2 = 3.30: the SI's "chi <= 1" fails beyond it.
    w_star = (3 + math.sqrt(13)) / 2
    assert model.chi(w_star - 0.1, 200) < 1 < model.chi(w_star + 0.1, 200)
    # At m = 2 (exact, no expansion) it already fails from w ~ 2.75 on.
    assert model.chi(2.7, 2) < 1 < model.chi(2.8, 2)


# --- tilt angles ------------------------------------------------------------------------------


def test_alpha_in_exact_relation_and_ends():
    # Eq. alphaIn: cos(alpha_in) = 1 - delta/r, on [0, pi/2].
    d = np.array([0.0, 0.05, 0.267, 1.0])
    assert np.allclose(np.cos(model.alpha_in(d)), 1 - d, rtol=0, atol=1e-15)
    assert model.alpha_in(0.0) == 0.0
    assert model.alpha_in(1.0) == pytest.approx(math.pi / 2, rel=1e-15)
    assert model.alpha_in(0.2, r=2.0) == pytest.approx(math.acos(0.9), rel=1e-15)


def test_alpha_in_fvk_makes_fvk_hoop_strain_vanish():
    # -delta/r + (1/2)(d_theta w / r)^2 = 0 with d_theta w = (r - delta) tan(alpha).
    for r, d in [(1.0, 0.05), (1.0, 0.267), (2.0, 0.3)]:
        slope = (r - d) * math.tan(model.alpha_in_fvk(d, r=r)) / r
        assert -d / r + 0.5 * slope**2 == pytest.approx(0.0, abs=1e-15)


def test_alpha_in_fvk_vs_exact():
    # tan(fvk)/tan(exact) = sqrt(2D)/sqrt(2D - D^2) = 1/sqrt(1 - D/2): same leading order.
    d = np.array([1e-6, 0.05, 0.267])
    ratio = np.tan(model.alpha_in_fvk(d)) / np.tan(model.alpha_in(d))
    assert np.allclose(ratio, 1 / np.sqrt(1 - d / 2), rtol=1e-9)
    assert model.alpha_in_fvk(0.0) == 0.0


def test_alpha_out_solves_its_equation():
    # Eq. alphaOut: sin(2a)/(2a) = 1 - delta/(1+w).
    for w in WIDTHS:
        d = np.linspace(0.01, 0.267, 7)
        a = model.alpha_out(d, w)
        assert np.allclose(np.sin(2 * a) / (2 * a), 1 - d / (1 + w), rtol=0, atol=1e-14)
        assert np.all(np.diff(a) > 0)


def test_alpha_out_range_ends():
    # Root finder at both ends of (0, pi/2): 1 - sinc(x) = p with x = 2 alpha.
    assert model.alpha_out(0.0, 1.0) == 0.0
    p = 1e-20  # small-x series 1 - sinc x = x^2/6 (1 - x^2/20) -> x = sqrt(6p) to O(p)
    assert model.alpha_out(2 * p, 1.0) == pytest.approx(math.sqrt(6 * p) / 2, rel=1e-12)
    # Near x = pi: sinc(x) ~ (pi - x)/pi, so x = pi (1 - q) with q = 1 - p small.
    q = 1e-10
    a = model.alpha_out(2 * (1 - q), 1.0)
    assert a == pytest.approx(math.pi / 2 * (1 - q), rel=1e-9)
    assert a < math.pi / 2


def test_alpha_out_scales_as_sqrt_delta():
    # Main text: alpha_out ~ sqrt(delta); small-x sinc expansion gives sqrt(3 delta / 2(1+w)).
    d = 1e-6
    assert model.alpha_out(d, 1.0) == pytest.approx(math.sqrt(1.5 * d / 2), rel=1e-6)


def test_alpha_out_vectorized_shape():
    d = np.full((2, 3), 0.1)
    assert np.shape(model.alpha_out(d, 1.0)) == (2, 3)
    assert isinstance(model.alpha_out(0.1, 1.0), float)


# --- tilted sector angle and conical strain ---------------------------------------------------


@pytest.mark.parametrize(("w", "m"), [(0.2, 4), (0.33, 7), (1.0, 25)])
def test_phi_t_at_zero_is_phi_f(w, m):
    # No tilt, no squeeze (SI Fig. 2a).
    g = model.flat_geometry(w, m)
    assert model.phi_t(0.0, w, m) == pytest.approx(g.phi_f, rel=1e-14)
    assert model.phi_t(0.0, w, m, projected=True) == pytest.approx(g.phi_f, rel=1e-14)


def test_phi_t_first_order_expansion():
    # SI: phi_t = phi_f - (h/w) delta + O((h/w)^2), for the exact and the projected construction.
    eps = 1e-7
    for w in WIDTHS:
        errs = []
        for m in (25, 100):
            g = model.flat_geometry(w, m)
            for projected in (False, True):
                slope = (model.phi_t(eps, w, m, projected=projected) - g.phi_f) / eps
                err = abs(slope / (-g.h / w) - 1)
                assert err < (g.h / w) ** 2
                errs.append(err)
        assert max(errs[2:]) < min(errs[:2])


def test_phi_t_projected_overestimates_exact():
    # The SI's projection drops the edge's vertical component, so it squeezes less.
    d = np.array([0.05, 0.2, 0.6])
    diff = model.phi_t(d, 0.33, 7, projected=True) - model.phi_t(d, 0.33, 7)
    assert np.all(diff > 0)
    rel = [
        (model.phi_t(0.2, 1.0, m, projected=True) - model.phi_t(0.2, 1.0, m)) / model.phi_t(0, 1, m)
        for m in (7, 25, 100)
    ]
    assert rel == sorted(rel, reverse=True)


def test_phi_t_matches_apex_distance():
    # Eq. SI_coneConstruct_end2end: 2 R_f sin(phi_t/2) is the distance between tilted apexes,
    # which sit at radius cos(pi/2m)(1 - delta) + w, angular spacing pi/m.
    w, m, d = 0.67, 9, 0.3
    g = model.flat_geometry(w, m)
    apex_r = g.apothem * (1 - d) + w
    chord = 2 * apex_r * math.sin(math.pi / (2 * m))
    assert 2 * g.R_f * math.sin(model.phi_t(d, w, m) / 2) == pytest.approx(chord, rel=1e-14)


@pytest.mark.parametrize("w", WIDTHS)
def test_cone_strain_linear_with_slope_minus_one_over_one_plus_w(w):
    # Inset of SI Fig. 2a / Eq. SI_epsilonCone: eps_cone ~ -delta/(1+w) for large m. The
    # neglected terms are O((h/w)^2) ~ O(eta^2), so the tolerance is 0.1 eta^2.
    d = np.linspace(0.0, 0.267, 12)
    errs = []
    for m in (25, 100, 400):
        eps = model.cone_strain(d, w, m)
        slope, icpt = np.polyfit(d, eps, 1)
        tol = 0.1 * model.splay(w, m) ** 2
        assert abs(slope * (1 + w) + 1) < tol
        assert np.max(np.abs(np.polyval([slope, icpt], d) - eps)) < 1e-3 * np.max(np.abs(eps))
        errs.append(abs(slope * (1 + w) + 1))
    assert errs == sorted(errs, reverse=True)


def test_cone_strain_approx_is_eq_si_epsilon_cone():
    d = np.array([0.0, 0.1, 0.267])
    assert np.array_equal(model.cone_strain(d, 1.0, 25, approx=True), -d / 2.0)


def test_narrow_annuli_squeezed_more():
    # SI: "narrower sheets feel a greater eps_cone for the same delta".
    eps = [model.cone_strain(0.2, w, 25) for w in WIDTHS]
    assert eps == sorted(eps)


# --- cone construction ------------------------------------------------------------------------


@pytest.mark.parametrize("scallop", [True, False])
def test_cone_solves_si_equations(scallop):
    w, m = 0.67, 12
    g = model.flat_geometry(w, m)
    d = np.array([0.1, 0.2, 0.5, 1.0])
    c = model.cone(d, w, m, scallop=scallop)
    S = math.pi * (1 + w) / m if scallop else g.R_f * g.phi_f
    assert c.S == pytest.approx(S, rel=1e-15)
    assert np.allclose(c.rho_c * c.phi_c, S, rtol=1e-14)  # SI_coneConstruct_inextensibility
    phit = model.phi_t(d, w, m)
    # SI_coneConstruct_end2end
    assert np.allclose(2 * c.rho_c * np.sin(c.phi_c / 2), 2 * g.R_f * np.sin(phit / 2), rtol=1e-12)
    assert np.allclose(np.sin(c.beta), c.rho_c / g.R_f, rtol=1e-14)  # SI_coneConstruct_beta
    assert np.allclose(c.L_c, c.rho_c / np.tan(c.beta), rtol=1e-12)  # rho_c / L_c = tan beta
    assert np.allclose(c.alpha_out, c.phi_c / 4, rtol=1e-15)


def test_unscalloped_cone_is_flat_at_zero():
    g = model.flat_geometry(1.0, 25)
    c = model.cone(0.0, 1.0, 25, scallop=False)
    assert c.phi_c == pytest.approx(g.phi_f, rel=1e-6)
    assert c.rho_c == pytest.approx(g.R_f, rel=1e-6)
    assert c.beta == pytest.approx(math.pi / 2, abs=1e-3)


def test_rho_c_decreases_with_delta():
    # SI Fig. 2c inset.
    for w, m in [(1.0, 25), (0.33, 7), (1.67, 25)]:
        rho = model.cone(np.linspace(0.1, 1.0, 19), w, m).rho_c
        assert np.all(np.diff(rho) < 0)


def test_rho_c_limit_at_full_contraction():
    # SI: rho_c -> pi w/(2m) as delta -> 1 (Fig. 2c dotted line). At cos(alpha) = 0 the apex
    # chord is exactly 2 w sin(pi/2m) = 2 rho_c sin(phi_c/2), so rho_c / (pi w/2m) =
    # sinc(pi/2m) / sin(phi_c/2): the SI value holds only when the arc is a half circle.
    for w, m in [(0.33, 25), (1.0, 25), (1.67, 25)]:
        c = model.cone(1.0, w, m)
        ratio = c.rho_c / (math.pi * w / (2 * m))
        half = math.pi / (2 * m)
        assert ratio == pytest.approx(math.sin(half) / half / math.sin(c.phi_c / 2), rel=1e-12)
    assert model.cone(1.0, 1.67, 25).rho_c == pytest.approx(math.pi * 1.67 / 50, rel=2e-3)
    assert model.cone(1.0, 1.0, 25).rho_c == pytest.approx(math.pi / 50, rel=0.06)
    assert model.cone(1.0, 0.33, 25).rho_c > 1.5 * math.pi * 0.33 / 50


def test_scalloped_cone_reproduces_alpha_out_and_rho_c_approx():
    # With chi, chord/arc -> 1 - delta/(1+w) as m -> infinity, so phi_c/4 -> Eq. alphaOut and
    # rho_c -> Eq. rhoc; the differences fall like 1/m^2.
    d = np.array([0.05, 0.1, 0.2])
    for w in WIDTHS:
        errs_a, errs_r = [], []
        for m in (25, 100):
            c = model.cone(d, w, m)
            errs_a.append(np.max(np.abs(c.alpha_out - model.alpha_out(d, w))))
            errs_r.append(np.max(np.abs(c.rho_c / model.rho_c_approx(d, w, m) - 1)))
        assert errs_a[1] < errs_a[0] / 10 and errs_a[1] < 1e-3
        assert errs_r[1] < errs_r[0] / 10 and errs_r[1] < 3e-3


def test_rho_c_approx_formula():
    # Eq. rhoc.
    a = model.alpha_out(0.2, 1.0)
    assert model.rho_c_approx(0.2, 1.0, 25) == pytest.approx(math.pi * 2 / (100 * a), rel=1e-15)


# --- energies ---------------------------------------------------------------------------------


def test_bending_energy_exact_is_the_band_integral():
    # SI "bending energy for a cone": integrate dU = B/2 kappa_N^2 (phi_c rho) dzeta / cos(beta)
    # with kappa_N = cos(beta)/rho, rho = zeta tan(beta), over L_c/4 < zeta < L_c, 2m cones.
    w, m, d, B = 1.0, 25, 0.2, 2.5
    c = model.cone(d, w, m)

    def density(z: float) -> float:
        rho = z * math.tan(c.beta)
        return 0.5 * B * (math.cos(c.beta) / rho) ** 2 * c.phi_c * rho / math.cos(c.beta)

    band, _ = quad(density, c.L_c / 4, c.L_c)
    assert model.bending_energy(d, w, m, B) == pytest.approx(2 * m * band, rel=1e-10)


def test_small_angle_energy_is_eq_ubend_theory():
    w, m, d, B = 1.0, 25, 0.2, 2.5
    rho = model.cone(d, w, m).rho_c
    expect = B * math.log(4) * math.pi * (1 + w) * w / rho**2
    assert model.bending_energy(d, w, m, B, exact=False) == pytest.approx(expect, rel=1e-14)


def test_exact_and_small_angle_energies_agree_for_narrow_cones_only():
    # SI: small-angle forms suffice for m >> max(1, 1/w); the circular-cone estimate is worst
    # at wide splay (Fig. 4c discussion).
    def ratio(w: float, m: int) -> float:
        return model.bending_energy(0.2, w, m, 1.0, exact=False) / model.bending_energy(
            0.2, w, m, 1.0
        )

    narrow = [abs(ratio(1.0, m) - 1) for m in (25, 100, 400)]
    assert narrow == sorted(narrow, reverse=True)
    assert narrow[0] < 0.03 and narrow[-1] < 1e-3
    assert ratio(0.33, 7) > 1.5  # eta = 1.8
    assert ratio(0.2, 4) > 1.5  # eta = 4.7


def test_bending_energy_elastica_like_linear_in_delta():
    # Main text: U ~ 1/rho_c^2 ~ delta (Fig. 5, fits are straight lines).
    d = np.array([0.1, 0.2])
    U = model.bending_energy(d, 1.0, 25, 1.0)
    assert U[1] / U[0] == pytest.approx(2.0, rel=0.05)


def test_bending_energy_scales_with_B_log_and_m_squared():
    # Main text: U ~ m^2 at fixed amplitude (rho_c ~ 1/m); linear in B and log(L_max/L_min).
    U = model.bending_energy(0.2, 1.0, 50, 1.0)
    assert model.bending_energy(0.2, 1.0, 50, 3.0) == pytest.approx(3 * U, rel=1e-14)
    assert model.bending_energy(0.2, 1.0, 50, 1.0, length_ratio=16) == pytest.approx(2 * U)
    assert model.bending_energy(0.2, 1.0, 100, 1.0) / U == pytest.approx(4.0, rel=0.01)


def _rim_kappa_sq(delta: float, w: float, m: int) -> tuple[float, float]:
    """Model value of the rim integral: 2m arcs of length rho_c phi_c, kappa_N = cos(beta)/rho_c."""
    c = model.cone(delta, w, m)
    return 2 * m * c.rho_c * c.phi_c * (math.cos(c.beta) / c.rho_c) ** 2, c.rho_c / math.sin(c.beta)


@pytest.mark.parametrize("w", [0.33, 0.67, 1.0, 1.67, 3.0])
def test_curvature_energy_matches_cone_energy_at_any_w(w):
    # Missing length factor of Eq. Ubend_cone_kappa = slant length to the rim, R_f ~ w.
    m, d, B = 25, 0.2, 1.7
    k2, slant = _rim_kappa_sq(d, w, m)
    exact = model.bending_energy(d, w, m, B)
    assert slant == pytest.approx(model.flat_geometry(w, m).R_f, rel=1e-12)
    assert model.curvature_energy(k2, w, B, slant_length=slant) == pytest.approx(exact, rel=1e-12)
    assert model.curvature_energy(k2, w, B) == pytest.approx(exact * w / slant, rel=1e-12)
    assert model.curvature_energy(k2, w, B) == pytest.approx(exact, rel=0.02)
    printed = 0.5 * B * math.log(4) * k2  # the form without the length factor
    if abs(w - 1) > 0.1:
        assert printed != pytest.approx(exact, rel=0.05)


def test_curvature_energy_is_scale_invariant():
    # Dimension check: stretch all lengths by lam; int kappa^2 ds -> /lam, w -> lam w.
    lam = 3.0
    base = model.curvature_energy(40.0, 0.5, 2.0)
    assert model.curvature_energy(40.0 / lam, 0.5 * lam, 2.0) == pytest.approx(base, rel=1e-15)


def test_sinusoidal_ratio_paper_value():
    # SI "Comparison with separable, sinusoidal wrinkling": eps_c/eps_B ~ 50 for the Fig. 5
    # annulus (r = 1, delta = 0.2, m = 25, t = 6.67e-4, nu = 0.475). The printed formula
    # m^-4 (r delta / t^2) 6 (1 - nu^2) pi^2 gives 52.8.
    val = model.sinusoidal_strain_ratio(0.2, 25, 6.67e-4, 0.475)
    expect = 6 * (1 - 0.475**2) * math.pi**2 * 0.2 / (25**4 * 6.67e-4**2)
    assert val == pytest.approx(expect, rel=1e-14)
    assert val == pytest.approx(52.77, abs=0.01)
    assert 45 < val < 60


def test_sinusoidal_ratio_is_ratio_of_the_two_si_strains():
    # eps_rr^c = delta/(4 m^2 r) over eps_B = 2 t^2/(12(1-nu^2)) (m/2 pi r)^2.
    d, m, t, nu, r = 0.1, 10, 1e-3, 0.3, 1.5
    eps_c = d / (4 * m**2 * r)
    eps_b = 2 * t**2 / (12 * (1 - nu**2)) * (m / (2 * math.pi * r)) ** 2
    got = model.sinusoidal_strain_ratio(d, m, t, nu, r=r)
    assert got == pytest.approx(eps_c / eps_b, rel=1e-14)


def test_residual_strain_fig4b_fit():
    # Fig. 4b: |eps_resid| ~ 0.24 m^2 t^2 / (1+w)^2.
    assert model.residual_strain(25, 6.67e-4, 1.0) == pytest.approx(
        0.24 * 625 * 6.67e-4**2 / 4, rel=1e-14
    )
    assert model.residual_strain(10, 1e-3, 0.33, prefactor=1.0) == pytest.approx(1e-4 / 1.33**2)
    # Main text: 0.24 is "roughly 50 times" the Elastica prefactor 1/(24 pi^2 (1 - nu^2)).
    assert 40 < 0.24 * 24 * math.pi**2 * (1 - 0.475**2) < 60


def test_bending_modulus_cylinder_check():
    # SI "Testing the numerics": B pi ~ 3.07e-4 J for t = 1e-3 (inner radius 1 m).
    assert bending_modulus(0.907125e6, 1e-3, 0.475) * math.pi == pytest.approx(3.07e-4, rel=2e-3)


# --- 3-D surface ------------------------------------------------------------------------------


def _edges(x: np.ndarray, tris: np.ndarray) -> np.ndarray:
    return np.stack(
        [np.linalg.norm(x[tris[:, i]] - x[tris[:, (i + 1) % 3]], axis=1) for i in range(3)]
    )


@pytest.mark.parametrize(("delta", "w", "m"), [(0.2, 1.0, 25), (0.267, 0.33, 7), (0.6, 0.2, 4)])
def test_surface_is_isometric(delta, w, m):
    errs = []
    for res in (4, 8):
        s = model.surface(delta, w, m, resolution=res)
        e3 = _edges(s.points, s.triangles)
        ef = _edges(np.c_[s.flat_points, np.zeros(len(s.flat_points))], s.triangles)
        tri = s.labels == model.ConeTriangleSurface.TRIANGLE
        # Triangles move rigidly: lengths to round-off.
        assert np.max(np.abs(e3 - ef)[:, tri]) < 1e-12
        errs.append(np.max(np.abs(e3 / ef - 1)[:, ~tri]))
    # Cone cells are chords of an isometric cone: O(res^-2).
    assert errs[1] < errs[0] / 3 and errs[1] < 0.02


def test_surface_inner_vertices_on_cylinder():
    d, w, m = 0.267, 1.0, 25
    s = model.surface(d, w, m, resolution=2)
    p = s.points[s.inner]
    assert len(s.inner) == 2 * m
    assert np.allclose(np.hypot(p[:, 0], p[:, 1]), 1 - d, rtol=0, atol=1e-14)
    # Zigzag: alternately up and down by (h/2) sin(alpha_in).
    amp = model.flat_geometry(w, m).h / 2 * math.sin(model.alpha_in(d))
    assert np.allclose(p[:, 2], amp * (-1.0) ** np.arange(2 * m), rtol=0, atol=1e-14)


def test_surface_rim_is_the_cone_arcs():
    # Each outer arc is n chords of a circle of radius rho_c spanning phi_c (unscalloped cone).
    d, w, m, n = 0.2, 0.67, 12, 6
    s = model.surface(d, w, m, resolution=n)
    c = model.cone(d, w, m, scallop=False)
    length = np.sum(np.linalg.norm(np.diff(s.points[s.rim], axis=0), axis=1))
    assert length == pytest.approx(2 * m * n * 2 * c.rho_c * math.sin(c.phi_c / (2 * n)), rel=1e-12)
    # Crests continue the ridges: arc j bulges to the side of its inner vertex.
    crest = s.points[s.rim[n // 2 :: n][: 2 * m], 2]
    assert np.all(np.sign(crest) == (-1.0) ** np.arange(2 * m))


def test_surface_arc_length_converges():
    # Isometry of the rim: the polyline length tends to 2m R_f phi_f at O(res^-2).
    g = model.flat_geometry(1.0, 25)
    errs = []
    for n in (4, 8):
        s = model.surface(0.2, 1.0, 25, resolution=n)
        length = np.sum(np.linalg.norm(np.diff(s.points[s.rim], axis=0), axis=1))
        errs.append(abs(length / (2 * 25 * g.R_f * g.phi_f) - 1))
    assert errs[1] < errs[0] / 3


def test_surface_flat_at_zero_contraction():
    s = model.surface(0.0, 1.0, 6, resolution=3)
    assert np.allclose(s.points[:, 2], 0.0, atol=1e-14)
    assert np.allclose(s.points[:, :2], s.flat_points, atol=1e-13)


def test_surface_export(tmp_path):
    meshio = pytest.importorskip("meshio")
    s = model.surface(0.2, 1.0, 8, resolution=3)
    mesh = s.to_meshio()
    assert set(mesh.cell_data) == {"label", "part"}
    path = tmp_path / "cones.vtu"
    s.write(path)
    back = meshio.read(path)
    assert back.points.shape == s.points.shape
    assert np.array_equal(back.cell_data["label"][0], s.labels)
    assert set(np.unique(s.labels)) == {0, 1}


# --- predictions ------------------------------------------------------------------------------


def test_predictions_dict():
    d = model.predictions(0.2, **PAPER_SAMPLE)
    json.dumps(d, allow_nan=False)
    assert all(type(x) in (int, float) for x in d.values())
    assert set(d) <= set(PREDICTION_UNITS)
    assert d["alpha_out"] == model.alpha_out(0.2, 1.0)
    assert d["U_bend"] == model.bending_energy(0.2, 1.0, 25, d["B"])
    assert d["sinusoidal_strain_ratio"] == pytest.approx(52.77, abs=0.01)
    assert d["scallop"] == 1
    # U_kappa uses the model's own rim curvature, so it differs from U_bend by w/R_f only.
    assert d["U_kappa"] == pytest.approx(d["U_bend"] * 1.0 / d["R_f"], rel=1e-12)
    no_t = model.predictions(0.2, 1.0, 25)
    assert "U_bend" not in no_t and "B" not in no_t and "residual_strain" not in no_t


def test_predictions_fall_back_to_isometric_cone_at_small_delta():
    d = model.predictions(0.05, 0.33, 7, t=1e-3)
    assert d["scallop"] == 0
    assert d["rho_c"] == d["rho_c_unscalloped"]


def test_format_predictions_table():
    d = model.predictions(0.2, **PAPER_SAMPLE)
    text = model.format_predictions(d)
    lines = text.splitlines()
    assert len(lines) == len(d) + 1
    assert lines[0].split()[:3] == ["name", "value", "unit"]
    assert sorted(line.split()[0] for line in lines[1:]) == sorted(d)
    # Values are right-aligned in one column.
    ends = set()
    for line in lines[1:]:
        key, value = line.split()[:2]
        ends.add(line.index(value, len(key)) + len(value))
        assert float(value) == pytest.approx(d[key], rel=1e-5)
    assert len(ends) == 1


# --- domain errors ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: model.flat_geometry(0.2, 3), "m_min"),
        (lambda: model.cone(0.1, 0.2, 2), "m_min"),
        (lambda: model.flat_geometry(1.0, 2.5), "integer"),
        (lambda: model.flat_geometry(1.0, "3"), "integer"),
        (lambda: model.flat_geometry(1.0, True), "integer"),
        (lambda: model.flat_geometry(0.0, 25), "w must be > 0"),
        (lambda: model.m_min(-1.0), "w must be > 0"),
        (lambda: model.phi_t(-0.1, 1.0, 25), ">= 0"),
        (lambda: model.phi_t(1.01, 1.0, 25), "cannot tilt"),
        (lambda: model.alpha_in(1.5), "cannot tilt"),
        (lambda: model.alpha_in(float("nan")), "finite"),
        (lambda: model.alpha_out(np.inf, 1.0), "finite"),
        (lambda: model.alpha_out(0.1, float("nan")), "finite"),
        (lambda: model.alpha_out(2.0, 1.0), r"delta/\(1\+w\)"),
        (lambda: model.alpha_in_fvk(1.0), "delta/r < 1"),
        (lambda: model.rho_c_approx(0.0, 1.0, 25), "diverges"),
        (lambda: model.cone(0.01, 0.33, 7), "sin\\(beta\\) > 1"),
        (lambda: model.bending_energy(0.2, 1.0, 25, 0.0), "B must be > 0"),
        (lambda: model.bending_energy(0.2, 1.0, 25, 1.0, length_ratio=1.0), "length_ratio"),
        (lambda: model.curvature_energy(-1.0, 1.0, 1.0), "square"),
        (lambda: model.sinusoidal_strain_ratio(0.2, 25, 0.0, 0.475), "t must be > 0"),
        (lambda: model.sinusoidal_strain_ratio(0.2, 25, 1e-3, 0.5), r"\(-1, 0.5\)"),
        (lambda: model.sinusoidal_strain_ratio(0.2, 25, 1e-3, -1.0), r"\(-1, 0.5\)"),
        (lambda: model.residual_strain(25, float("inf"), 1.0), "finite"),
        (lambda: model.predictions(0.2, 1.0, 25, t=-1e-3), "t must be > 0"),
        (lambda: model.predictions(0.2, 1.0, 25, t=1e-3, E=0.0), "E must be > 0"),
        (lambda: model.predictions(0.2, 1.0, 25, nu=0.6), r"\(-1, 0.5\)"),
        (lambda: model.predictions(0.0, 1.0, 25), "delta must be > 0"),
        (lambda: model.surface(0.2, 1.0, 25, resolution=0), "resolution"),
        (lambda: model.surface(1.2, 1.0, 25), "cannot tilt"),
    ],
)
def test_domain_errors(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("w, m, expected", [(1.0, 25, 0.00196), (1.0, 12, 0.00824),
                                            (0.33, 7, 0.0881), (0.2, 4, 0.1329)])
def test_scallop_threshold_is_where_the_scalloped_cone_starts_to_exist(w, m, expected):
    """docs/model.md quotes these switching contractions; the cone exists just above, not below,
    and predictions' scallop flag and energies switch there (the jump the energy plot marks)."""
    d = model.scallop_threshold(w, m)
    assert d == pytest.approx(expected, rel=2e-3)
    model.cone(d * (1 + 1e-9), w, m, scallop=True)
    with pytest.raises(ValueError, match="does not exist"):
        model.cone(d * (1 - 1e-6), w, m, scallop=True)
    below = model.predictions(d * 0.97, w, m, t=2.67e-3)
    above = model.predictions(d * 1.03, w, m, t=2.67e-3)
    assert (below["scallop"], above["scallop"]) == (0, 1)
    assert below["delta_scallop"] == above["delta_scallop"] == d
    # The scalloped cone flattens (sin beta -> 1) at the threshold: its energy vanishes there,
    # while the exact cone's does not, so the curve is discontinuous by about U_bend(below).
    assert above["U_bend"] < 0.05 * below["U_bend"]


def test_cli_model_shares_the_run_checks(capsys):
    from annulus.cli import main

    assert main(["model", "--w", "1", "--m", "12", "--delta", "0.1", "--t", "2.67e-3"]) == 0
    assert "delta_scallop" in capsys.readouterr().out
    assert main(["model", "--w", "1", "--m", "12", "--delta", "0.1", "--t", "1"]) == 2
    assert "t (thickness) must be < w" in capsys.readouterr().err
