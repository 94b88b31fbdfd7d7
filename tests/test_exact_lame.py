"""The Lamé problem in exact kinematics: the dead load, the flat state, a path."""

import json

import numpy as np
import pytest
from skfem import ElementTriArgyris, FacetBasis

import model
from annulus.cli import main
from annulus.observe.measurements import nodal_fields
from annulus.observe.wrinkled_zone import hoop_stress_profile, wrinkled_extent
from annulus.scenes import ExactLame, Lame, Scene, discretize
from annulus.solve.minimizer import NewtonOptions, minimize

W = 1.0


def lame_scene(**overrides) -> Scene:
    return Scene(**{"w": W, "t": 1e-3, "problem": "lame", "tension_in": 1.0,
                    "tension_out": 1.0, "imperfection": "none", "n_r": 3, "n_theta": 24,
                    "kinematics": "exact", "bending": "argyris", **overrides})


def polygon_rim_work(mesh, facets, u) -> float:
    """``int n . u ds`` over straight ``facets`` by 4-point Gauss-Legendre on each chord."""
    a, b = mesh.p[:, mesh.facets[0, facets]], mesh.p[:, mesh.facets[1, facets]]
    d = b - a
    length = np.linalg.norm(d, axis=0)
    n = np.array([d[1], -d[0]]) / length
    n *= np.sign(np.sum(n * (a + b), axis=0))  # outward from the origin ...
    inner = np.hypot(*a) < 1.0 + 1e-9
    n[:, inner] *= -1.0  # ... and outward of the sheet on the inner rim
    s, weights = np.polynomial.legendre.leggauss(4)
    total = 0.0
    for si, wi in zip(s, weights, strict=True):
        p = a + 0.5 * (1 + si) * d
        total += 0.5 * wi * np.sum(length * np.sum(n * u(p), axis=0))
    return total


@pytest.mark.parametrize("sector", [None, 1])
def test_rim_load_is_the_work_of_the_tensions_on_a_smooth_field(sector):
    """``f . x = T_in int_in n . u ds + T_out int_out n . u ds`` for ``u = a X + b (x^3, y^3)``,
    interpolated exactly by Argyris, against Gauss quadrature on the rim chords: equal to
    the round-off of the Argyris basis along the rims."""
    scene = lame_scene(tension_in=1.3, tension_out=0.7, imperfection="mode 4", n_theta=24,
                       sector=sector)
    setup = ExactLame(scene)
    a, b = 0.3, -0.2

    def u(p):
        return np.array([a * p[0] + b * p[0] ** 3, a * p[1] + b * p[1] ** 3])

    def field(p):
        n = p.shape[1]
        value, grad, hess = np.zeros((3, n)), np.zeros((3, 2, n)), np.zeros((3, 2, 2, n))
        value[:2] = u(p)
        grad[0, 0], grad[1, 1] = a + 3 * b * p[0] ** 2, a + 3 * b * p[1] ** 2
        hess[0, 0, 0], hess[1, 1, 1] = 6 * b * p[0], 6 * b * p[1]
        return value, grad, hess

    x = setup.space.interpolate(field)
    setup.set_tension_ratio(scene.tension_in / scene.tension_out)
    mesh = setup.mesh
    radius = np.hypot(*mesh.p)[mesh.facets]
    boundary = mesh.boundary_facets()
    inner = boundary[np.all(radius[:, boundary] < 1 + 1e-9, axis=0)]
    outer = boundary[np.all(radius[:, boundary] > 1 + W - 1e-9, axis=0)]
    expected = (1.3 * polygon_rim_work(mesh, inner, u) + 0.7 * polygon_rim_work(mesh, outer, u))
    work = setup.problem.energy_parts(x)["work"]
    # |f . x - expected| <= sum T L_rim delta, delta = max |u_h - u| on the rims (the basis
    # reproduces u only to its own round-off, ~1e-10 here), sampled at degree-10 points.
    rims = FacetBasis(mesh, ElementTriArgyris(), facets=np.concatenate([inner, outer]),
                      intorder=10)
    u_h = [rims.interpolate(setup.space.scale * c).value for c in setup.space.split(x)[:2]]
    delta = np.abs(np.array(u_h) - u(rims.global_coordinates().value)).max()
    length = [np.linalg.norm(np.diff(mesh.p[:, mesh.facets[:, f]], axis=1), axis=0).sum()
              for f in (inner, outer)]
    bound = (1.3 * length[0] + 0.7 * length[1]) * delta / abs(expected)
    assert work == pytest.approx(expected, rel=bound, abs=0)
    # the quadrature itself: on a circle of radius R, u = a X does +-a 2 pi R^2 per unit
    # tension (n = -e_r on the inner rim); on the N-gon of the mesh 2 x its area,
    # +-a N R^2 sin(2 pi / N)
    if sector is None:
        n = scene.n_theta
        polygon = a * n * np.sin(2 * np.pi / n) * (0.7 * (1 + W) ** 2 - 1.3)
        assert 1.3 * polygon_rim_work(mesh, inner, lambda p: a * p) + 0.7 * polygon_rim_work(
            mesh, outer, lambda p: a * p) == pytest.approx(polygon, rel=1e-12)


def test_dead_load_enters_energy_and_residual(rng):
    """Taylor test of ``E - f . x`` against its residual; the work is reported."""
    setup = ExactLame(lame_scene(tension_in=1.2, imperfection="mode 4"))
    setup.set_tension_ratio(1.2)
    problem = setup.problem
    x = 1e-3 * rng.standard_normal(setup.space.size)
    d = rng.standard_normal(setup.space.size)
    parts = problem.energy_parts(x)
    assert parts["work"] == pytest.approx(problem.membrane_load @ x[:2 * setup.space.n])
    E = problem.energy(x)
    assert E == pytest.approx(parts["stretching"] + parts["bending"] - parts["work"])
    R = problem.residual(x)
    steps = np.array([1e-4, 1e-5, 1e-6])
    remainders = np.array([abs(problem.energy(x + e * d) - E - e * R @ d) for e in steps])
    rates = np.log10(remainders[:-1] / remainders[1:])
    assert np.all((rates > 1.9) & (rates < 2.1)), remainders
    # without the load the residual differs by exactly f on the in-plane block
    load = problem.membrane_load.copy()
    problem.membrane_load = np.zeros_like(load)
    difference = problem.residual(x) - R
    assert np.allclose(difference[:load.size], load, rtol=1e-12, atol=1e-12 * np.abs(R).max())
    assert np.all(difference[load.size:] == 0.0)


def test_relax_balances_the_in_plane_load():
    """From the unloaded flat state, ``relax`` (Newton on the in-plane block, the load in its
    energy and residual) brings the in-plane residual to 9e-12 of the load's (measured)."""
    setup = ExactLame(lame_scene(tension_in=0.01, tension_out=0.01))
    constraint = setup.constraint(1.2)
    y = constraint.restrict(setup.reference_state())
    before = constraint.reduce(setup.problem.residual(constraint.expand(y)))
    columns, eta = setup.problem.relax(constraint.expand(y), constraint)
    y[columns] += eta
    after = constraint.reduce(setup.problem.residual(constraint.expand(y)))
    assert np.abs(after[columns]).max() < 1e-9 * np.abs(before[columns]).max()


def test_flat_state_under_tensions_is_the_classical_lame_solution():
    """Small tensions (T / Y = 1.1e-5): the flat state is Lamé's ``u_r = r (N_tt - nu N_rr) / Y``
    to the polygonal rim's error (0.57 % measured at 3 x 24; FvK's P3 0.65 %), exact and
    FvK agree on the work to 1.7e-6 (measured), and the gauge leaves it axisymmetric."""
    tau, T = 1.2, 0.01
    works = {}
    for kinematics, bending in (("exact", "argyris"), ("fvk", "morley")):
        scene = lame_scene(tension_in=T, tension_out=T, kinematics=kinematics, bending=bending)
        setup = discretize(scene)
        Y = scene.material.Y
        result = minimize(setup.problem, setup.reference_state(), setup.constraint(tau),
                          NewtonOptions(energy_scale=1e-9 * Y))
        assert result.converged and result.negative_eigenvalues == 0
        works[kinematics] = setup.problem.energy_parts(result.x)["work"]
        if kinematics == "fvk":
            assert isinstance(setup, Lame)
            continue
        assert isinstance(setup, ExactLame)
        u, w = nodal_fields(setup, result.x)
        p = setup.mesh.p
        r, theta = np.hypot(*p), np.arctan2(p[1], p[0])
        u_r = u[0] * np.cos(theta) + u[1] * np.sin(theta)
        u_theta = -u[0] * np.sin(theta) + u[1] * np.cos(theta)
        N_rr, N_tt = model.lame.stress(r, W, tau * T, T)
        u_lame = r * (N_tt - scene.material.nu * N_rr) / Y
        assert np.abs(u_r - u_lame).max() < 0.01 * np.abs(u_lame).max()
        assert np.abs(u_theta).max() < 1e-8 * np.abs(u_lame).max()
        assert np.abs(w).max() < 1e-12
        radii, hoop = hoop_stress_profile(setup, result.x)
        # ring-mean hoop stress: 0.18 % from Lamé's at the ring centres (FvK: 0.18 %), measured
        assert np.allclose(hoop, model.lame.stress(radii, W, tau * T, T)[1], rtol=0.005)
        assert wrinkled_extent(setup, result.x) == 1.0  # tau < tau_c: no hoop compression
    assert works["exact"] == pytest.approx(works["fvk"], rel=1e-5)


def test_exact_lame_path_runs_through_annulus_run_with_fvk_keys(tmp_path):
    """A coarse one-wavelength sector (6 elements per wavelength) to tau = 1.8 > tau_c = 1.6:
    the wrinkles of the imposed mode, a wrinkled zone inside the tension-field bound, and
    the result has the keys of an FvK Lamé run."""
    scene = tmp_path / "lame.toml"
    scene.write_text('problem = "lame"\ntension_in = 1.8\ntension_out = 1.0\nt = 1e-3\n'
                     'imperfection = "mode 20"\namplitude = 0.1\nsector = 1\nn_r = 4\n'
                     'n_theta = 120\nfirst_step = 0.3\nmax_step = 0.6\n')
    argv = ["run", str(scene), "--quiet"]
    assert main([*argv, "--kinematics", "exact", "--out", str(tmp_path / "exact")]) == 0
    record = json.loads((tmp_path / "exact" / "result.json").read_text())
    assert record["status"] == "complete" and record["params"]["kinematics"] == "exact"
    assert record["warnings"] == []
    last = record["steps"][-1]
    assert last["tau"] == pytest.approx(1.8) and last["delta"] is None and last["m"] == 20
    assert 1.0 < last["wrinkled_extent"] < last["extent_tension_field"]
    assert last["energy"]["bending"] > 0 and last["work"] > 0
    # the FvK run's keys (below the threshold: a short run)
    assert main([*argv, "--tension-in", "1.2", "--out", str(tmp_path / "fvk")]) == 0
    fvk = json.loads((tmp_path / "fvk" / "result.json").read_text())
    assert set(record) == set(fvk)
    assert set(last) == set(fvk["steps"][-1])
