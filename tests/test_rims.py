"""Rim variants: clamped and sliding inner rims against the paper's inner Lamé."""

import numpy as np
import pytest

from annulus.scenes import InnerLame, Scene, load_scene
from annulus.solve.continuation import tangent_predictor
from annulus.solve.minimizer import NewtonOptions, minimize

SMALL = dict(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="random", amplitude=0.5,
             mode_band=(2, 8))
DELTA = 1e-3


def _solve(rim: str):
    setup = InnerLame(Scene(**SMALL, rim=rim))
    old, new = setup.constraint(0.0), setup.constraint(DELTA)
    guess = tangent_predictor(setup.problem, setup.reference_state(), old, new)
    result = minimize(setup.problem, guess, new,
                      NewtonOptions(energy_scale=1e-6 * setup.scene.material.B,
                                    max_iterations=100))
    assert result.converged and result.negative_eigenvalues == 0
    return setup, result


def _rim_displacement(setup, x):
    u, _ = setup.space.split(x)
    ub = setup.space.membrane_basis
    dofs = setup.inner_u
    theta = np.arctan2(ub.doflocs[1, dofs[0]], ub.doflocs[0, dofs[0]])
    ux, uy = u[dofs[0]], u[dofs[1]]
    return (ux * np.cos(theta) + uy * np.sin(theta),
            -ux * np.sin(theta) + uy * np.cos(theta))


@pytest.mark.parametrize("rim", ["inner-lame", "clamped", "slip"])
def test_rim_conditions_hold_to_round_off(rim):
    setup, result = _solve(rim)
    u_r, u_theta = _rim_displacement(setup, result.x)
    assert np.allclose(u_r, -DELTA, rtol=0, atol=1e-14)
    if rim == "slip":
        # Free to slide: the random imperfection makes the rim move azimuthally.
        assert np.abs(u_theta).max() > 1e-3 * DELTA
        assert np.abs(u_theta).min() < 1e-15  # the one pinned point (rotation gauge)
    else:
        assert np.abs(u_theta).max() < 1e-14
    _, w = setup.space.split(result.x)
    rim_w = setup.inner_bending - setup.space.n_u
    if rim == "clamped":
        assert np.abs(w[rim_w] - setup.w0[rim_w]).max() < 1e-15
    else:
        assert np.abs(w[rim_w] - setup.w0[rim_w]).max() > 1e-6 * SMALL["t"]


def test_energy_orders_with_the_admissible_sets():
    """clamped ⊂ inner-Lamé ⊂ slip as admissible sets: near the stress-free start, where the
    energy is convex, their minima must order the other way round."""
    energies = {rim: _solve(rim)[1].energy for rim in ("clamped", "inner-lame", "slip")}
    assert energies["slip"] < energies["inner-lame"] < energies["clamped"]


@pytest.mark.parametrize(("overrides", "message"), [
    ({"rim": "glued"}, "rim must be one of"),
    ({"rim": "slip", "imperfection": "mode 6", "sector": 1}, "needs the full annulus"),
])
def test_bad_rims_are_refused(overrides, message):
    with pytest.raises(ValueError, match=message):
        load_scene(None, {**{k: v for k, v in SMALL.items() if k != "mode_band"}, **overrides})


@pytest.mark.parametrize(("shape", "low", "high"), [
    # Twelve equal wrinkles: any window of one wavelength holds exactly 1/12 of the energy
    # (the mesh of 96 columns is invariant under rotations by 2 pi / 12).
    (lambda r, theta: (r - 1.0) ** 2 * np.cos(12 * theta), 1 / 12 - 1e-9, 1 / 12 + 1e-9),
    # One fold of angular width ~0.1 rad, narrower than the window 2 pi / 12 = 0.52 rad.
    (lambda r, theta: (r - 1.0) ** 2 * np.exp(-(np.angle(np.exp(1j * theta)) / 0.1) ** 2),
     0.95, 1.0),
])
def test_localization_tells_equal_wrinkles_from_a_fold(shape, low, high):
    from validation.rim_variants import localization

    setup = InnerLame(Scene(w=0.5, t=5e-3, n_r=3, n_theta=96, imperfection="none"))
    w = setup.space.project_w(lambda p: shape(np.hypot(p[0], p[1]), np.arctan2(p[1], p[0])))
    x = setup.space.join(np.zeros(setup.space.n_u), w)
    assert low <= localization(setup, x, 12) <= high


def test_creases_count_equal_wrinkles_and_ignore_small_bumps():
    from validation.rim_variants import creases

    theta = np.linspace(0.0, 2 * np.pi, 192, endpoint=False)
    assert creases(1.0 + np.cos(12 * theta)) == (12, pytest.approx(2.0))
    # One strong crease and eleven at a fifth of its height: only the strong one counts.
    profile = (1.0 + np.cos(12 * theta)) * np.where(np.abs(theta - np.pi) < 0.2, 1.0, 0.2)
    assert creases(profile)[0] == 1


def test_equivalent_width_of_a_uniformly_compressed_layer():
    from validation.rim_variants import equivalent_width

    # Rings of width 0.005 (centres 0.0025, 0.0075, ...): compression 0.1 in the first two.
    centres = 0.0025 + 0.005 * np.arange(40)
    hoop = np.where(centres < 0.01, -0.1, 0.0)
    assert equivalent_width(centres, hoop, 0.1) == pytest.approx(0.01)
    assert equivalent_width(centres, 0.5 * hoop, 0.1) == pytest.approx(0.005)
