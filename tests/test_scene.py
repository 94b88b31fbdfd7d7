"""Inner-Lamé scene: boundary conditions, stress-free imperfection, scene input, a short path."""

import numpy as np
import pytest

from annulus.observe.measurements import measure
from annulus.scenes import InnerLame, Scene, load_scene
from annulus.solve.continuation import PathOptions, follow, tangent_predictor
from annulus.solve.minimizer import NewtonOptions, minimize

SMALL = dict(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="mode 6", amplitude=0.5)


def _nodal(setup, x):
    u, w = setup.space.split(x)
    ub = setup.space.membrane_basis
    nodal_w = w[setup.space.bending_basis.nodal_dofs[0]]
    return np.array([u[ub.nodal_dofs[c]] for c in range(2)]), nodal_w


def test_imperfection_is_stress_free():
    setup = InnerLame(Scene(**SMALL))
    x = setup.reference_state()
    assert np.abs(setup.w0).max() > 0
    assert abs(setup.problem.energy(x)) < 1e-20


def test_inner_rim_is_drawn_onto_the_cylinder_without_azimuthal_motion():
    setup = InnerLame(Scene(**SMALL))
    delta = 1e-3
    old, new = setup.constraint(0.0), setup.constraint(delta)
    x0 = setup.reference_state()
    result = minimize(setup.problem, tangent_predictor(setup.problem, x0, old, new), new,
                      NewtonOptions(energy_scale=1e-6 * setup.scene.material.B, max_iterations=100))
    assert result.converged
    u, w = _nodal(setup, result.x)
    rim = setup.ring(0)
    p = setup.mesh.p[:, rim] + u[:, rim]
    assert np.allclose(np.hypot(*p), 1.0 - delta, atol=1e-12)
    theta0 = np.arctan2(*setup.mesh.p[::-1, rim])
    assert np.allclose(np.arctan2(p[1], p[0]), theta0, atol=1e-12)
    assert abs(w[rim].mean()) < 1e-12  # the zero-mean condition that removes vertical translation


def test_short_path_is_stable_increasing_and_below_the_flat_state():
    scene = Scene(**SMALL)
    setup = InnerLame(scene)
    newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
    steps = follow(setup.problem, setup.constraint, 0.004, setup.reference_state(),
                   PathOptions(first_step=5e-4, max_step=1e-3), newton)
    energies = [s.solve.energy for s in steps]
    assert all(s.stable for s in steps)
    assert np.all(np.diff(energies) > 0)
    # The flat (Lame) branch: w = 0 with the membrane at its exact minimum, a saddle here.
    flat = InnerLame(Scene(**{**SMALL, "imperfection": "none"}))
    constraint = flat.constraint(0.004)
    columns, eta = flat.problem.relax(constraint.g, constraint)
    y = np.zeros(constraint.T.shape[1])
    y[columns] = eta
    flat_energy = flat.problem.energy(constraint.expand(y))
    assert energies[-1] < flat_energy
    _, w = _nodal(setup, steps[-1].x)
    w0 = setup.w0[setup.space.bending_basis.nodal_dofs[0]]
    assert np.abs(w).max() > 10 * np.abs(w0).max()  # wrinkles grew from the imperfection


def test_scene_file_and_overrides_layer_on_the_defaults(tmp_path):
    good = tmp_path / "good.toml"
    good.write_text("w = 0.5\nn_theta = 96\n")
    scene = load_scene(good, {"t": 1e-3})
    assert (scene.w, scene.n_theta, scene.t) == (0.5, 96, 1e-3)


@pytest.mark.parametrize("sector", [1, 2])
def test_sector_run_equals_the_full_annulus(sector):
    """Cyclic symmetry: a k-wavelength sector reproduces the full annulus.

    Same fixed load steps, so the same Newton path: energy and slopes agree to 1e-6 (measured
    to ~1e-15).
    """
    base = dict(SMALL, amplitude=2.0)
    options = PathOptions(first_step=1e-3, max_step=1e-3)
    records = []
    for k in (None, sector):
        setup = InnerLame(Scene(**base, sector=k))
        newton = NewtonOptions(energy_scale=1e-6 * setup.scene.material.B)
        steps = follow(setup.problem, setup.constraint, 0.003, setup.reference_state(),
                       options, newton)
        records.append((measure(setup, steps[-1].x, 0.003), setup.copies * steps[-1].solve.energy,
                        setup.space.size))
    (full, energy_full, size_full), (part, energy_part, size_part) = records
    assert size_part < size_full / 2
    assert energy_part == pytest.approx(energy_full, rel=1e-6)
    assert part["energy"]["bending_outer"] == pytest.approx(full["energy"]["bending_outer"],
                                                            rel=1e-6)
    assert part["alpha_in"] == pytest.approx(full["alpha_in"], rel=1e-6)
    assert part["alpha_out"] == pytest.approx(full["alpha_out"], rel=1e-6)
    assert part["m"] == full["m"] == 6


@pytest.mark.parametrize(
    "overrides, needle",
    [
        ({"sector": 1, "imperfection": "random"}, "needs a 'mode M'"),
        ({"sector": 4, "imperfection": "mode 6"}, "must divide the mode"),
        ({"sector": 1, "imperfection": "mode 7", "n_theta": 48}, "must divide n_theta"),
    ],
)
def test_bad_sector(overrides, needle):
    with pytest.raises(ValueError) as info:
        Scene(**{**SMALL, **overrides})
    assert needle in str(info.value)


def test_mesh_from_the_wavelength():
    scene = Scene(w=1.0, imperfection="mode 25", elements_per_wavelength=24, sector=1)
    assert (scene.n_theta, scene.n_r) == (600, 24)
    with pytest.raises(ValueError, match="elements_per_wavelength"):
        Scene(imperfection="random", elements_per_wavelength=24)
