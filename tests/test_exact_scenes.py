"""Exact kinematics on the scenes FvK runs: ``eigen`` imperfections (the FvK buckling mode's
radial profile as a smooth reference) and a short run from one; the ``slip`` rim;
``noise``.

Reference values: the FvK eigen field at the mesh vertices (:class:`InnerLame`'s ``w0``); the
smooth reference equals it on the cut ``theta = 0`` by construction and elsewhere to the
separability of the two-column Bloch mode (its alias ``n_theta / 2 - m``, measured below).
"""

import numpy as np
import pytest

from annulus.observe.measurements import reference_heights
from annulus.scenes import discretize
from annulus.scenes.exact_sheet import VALUE, eigen_profile
from annulus.scenes.imperfections import imperfection_field
from annulus.scenes.scene import load_scene

EIGEN = {"w": 0.5, "n_r": 4, "n_theta": 48, "imperfection": "eigen 6", "amplitude": 0.5}


@pytest.mark.parametrize("scene, tolerance", [
    (EIGEN, 3e-3),  # measured 2.0e-3 of A t
    ({**EIGEN, "imperfection": "eigen", "n_r": 3, "n_theta": 36}, 3e-4),  # m = 2: 1.6e-4
    ({"w": 1.0, "t": 6.67e-4, "imperfection": "eigen 25", "amplitude": 1.0, "sector": 1,
      "n_r": 6, "n_theta": 150}, 1.5e-2),  # 6 per wavelength: 1.2e-2
])
def test_exact_eigen_reference_matches_the_fvk_field_at_the_vertices(scene, tolerance):
    exact = discretize(load_scene(None, {**scene, "kinematics": "exact"}))
    fvk = discretize(load_scene(None, scene))
    assert np.array_equal(exact.mesh.p, fvk.mesh.p)
    amplitude = fvk.scene.amplitude * fvk.scene.t
    heights, target = exact.reference_heights(), reference_heights(fvk)
    assert np.abs(heights - target).max() < tolerance * amplitude
    cut = np.abs(exact.mesh.p[1]) < 1e-12
    assert np.abs(heights[cut] - target[cut]).max() < 1e-12 * amplitude
    # stress free: the start's energy is the interpolation error only
    assert exact.problem.energy(exact.reference_state()) < 1e-10


def test_eigen_profile_is_a_smooth_spline_through_the_cut_values():
    m, profile = eigen_profile(load_scene(None, {**EIGEN, "kinematics": "exact"}))
    assert m == 6
    r = np.linspace(1.0, 1.5, 11)
    f, f_r, f_rr = profile(r)
    e = 1e-6
    assert np.allclose(f_r, (profile(r + e)[0] - profile(r - e)[0]) / (2 * e), atol=1e-6)
    assert np.allclose(f_rr, (profile(r + e)[1] - profile(r - e)[1]) / (2 * e), atol=1e-5)
    assert np.abs(f).max() == pytest.approx(1.0, abs=1e-3)  # a crest of unit height


def test_short_exact_run_from_an_eigen_imperfection():
    """``eigen 6`` on a coarse exact sector: the path starts and steps to Delta = 0.01
    (measured: 3 stable steps, one cutback, 2.2 s CPU)."""
    scene = load_scene(None, {**EIGEN, "kinematics": "exact", "n_r": 2, "sector": 1,
                              "amplitude": 5.0, "delta_max": 0.01, "first_step": 0.005,
                              "max_step": 0.005})
    steps = discretize(scene).follow()
    assert len(steps) >= 2 and steps[-1].load == pytest.approx(0.01)
    assert all(s.solve.converged and s.stable for s in steps)


# --- rim = "slip" (as tests/test_rims.py tests FvK's) -----------------------------------

RIMS = {"kinematics": "exact", "w": 0.5, "t": 2e-2, "n_r": 2, "n_theta": 16,
        "imperfection": "random", "amplitude": 0.5, "mode_band": [2, 3]}
DELTA = 1e-3


@pytest.fixture(scope="module")
def solved():
    """The three rims followed to ``DELTA`` (each about 1-4 s CPU, 1200 unknowns)."""
    out = {}
    for rim in ("inner-lame", "clamped", "slip"):
        setup = discretize(load_scene(None, {**RIMS, "rim": rim, "delta_max": DELTA,
                                             "first_step": DELTA, "max_step": DELTA}))
        step = setup.follow()[-1]
        assert step.solve.converged and step.stable and step.load == DELTA, rim
        out[rim] = setup, step.solve
    return out


def _rim_motion(setup, x):
    """``u_r``, ``u_theta`` and ``d(u . e_r)/d theta`` at the rim vertices."""
    space, nodes = setup.space, setup.rim_nodes
    basis = space.basis
    theta = np.arctan2(setup.mesh.p[1, nodes], setup.mesh.p[0, nodes])
    c, s = np.cos(theta), np.sin(theta)
    u = space.split(x)[:2, basis.nodal_dofs[VALUE][nodes]]
    grad = space.split(x)[:2][:, basis.nodal_dofs[1:3][:, nodes]] / space.h  # stored -> d/dx
    along = -s * grad[:, 0] + c * grad[:, 1]  # (grad u) e_theta, per component
    u_r, u_theta = c * u[0] + s * u[1], -s * u[0] + c * u[1]
    return u_r, u_theta, c * along[0] + s * along[1] + u_theta


@pytest.mark.parametrize("rim", ["inner-lame", "clamped", "slip"])
def test_exact_rim_conditions_hold_to_round_off(solved, rim):
    setup, result = solved[rim]
    u_r, u_theta, slope = _rim_motion(setup, result.x)
    assert np.abs(u_r + DELTA).max() < 1e-14
    assert np.abs(slope).max() < 1e-13  # u . e_r stays -DELTA along the rim
    if rim == "slip":
        # free to slide: the random imperfection makes the rim move azimuthally
        assert np.abs(u_theta).max() > 1e-3 * DELTA
        assert np.abs(u_theta).min() < 1e-15  # the pinned vertex (rotation gauge)
    else:
        assert np.abs(u_theta).max() < 1e-14


def test_exact_energy_orders_with_the_admissible_sets(solved):
    """clamped ⊂ inner-Lamé ⊂ slip: near the stress-free start the minima order the other way."""
    energies = {rim: result.energy for rim, (_, result) in solved.items()}
    assert energies["slip"] < energies["inner-lame"] < energies["clamped"]


# --- noise ------------------------------------------------------------------------------

@pytest.mark.parametrize("imperfection", ["mode 6", "none"])
def test_exact_noise_adds_the_fvk_random_field(imperfection):
    """``noise`` on a full exact annulus: the smooth reference at the vertices is FvK's
    ``imperfection_field`` (mode plus random series) to round-off."""
    scene = {"w": 0.5, "n_r": 2, "n_theta": 48, "imperfection": imperfection,
             "amplitude": 0.5, "noise": 0.2, "mode_band": [2, 8], "seed": 3}
    exact = discretize(load_scene(None, {**scene, "kinematics": "exact"}))
    fvk = load_scene(None, scene)
    target = imperfection_field(fvk, exact.mesh.p)
    assert np.abs(exact.reference_heights() - target).max() < 1e-15
    quiet = discretize(load_scene(None, {**scene, "kinematics": "exact", "noise": 0.0}))
    assert np.abs(exact.reference_heights() - quiet.reference_heights()).max() > 0.05 * fvk.t
    with pytest.raises(ValueError, match="full annulus"):
        load_scene(None, {**scene, "kinematics": "exact", "imperfection": "mode 6",
                          "sector": 1})
