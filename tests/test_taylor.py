"""Taylor tests: residual = dE/dx and tangent = dR/dx, with O(eps^2) remainders.

For a smooth ``E`` the remainders
``|E(x + e d) - E(x) - e R.d|`` and ``|R(x + e d) - R(x) - e K d|`` fall by a
factor 100 per decade of ``e``; a wrong term leaves an O(e) remainder (slope 1).
"""

import numpy as np
import pytest
from skfem import MeshTri

from annulus.engine.fvk import FvKProblem
from annulus.engine.material import Material
from annulus.engine.space import FvKSpace

STEPS = np.array([1e-2, 1e-3, 1e-4])


def _irregular_mesh():
    mesh = MeshTri.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 0.8, 4))
    interior = mesh.interior_nodes()
    jitter = 0.05 * np.sin(7.0 * mesh.p[:, interior] + 1.0)
    points = mesh.p.copy()
    points[:, interior] += jitter
    return MeshTri(points, mesh.t)


def _rates(remainders):
    return np.log10(remainders[:-1] / remainders[1:])


def _tangent_rates(problem, rng, drop=None):
    """Observed orders of the tangent remainder; ``drop(x, K)`` may corrupt the tangent."""
    x = 0.1 * rng.standard_normal(problem.space.size)
    d = rng.standard_normal(problem.space.size)
    R, K = problem.linearize(x)
    if drop is not None:
        K = drop(x, K)
    remainders = np.array(
        [np.linalg.norm(problem.residual(x + e * d) - R - e * (K @ d)) for e in STEPS]
    )
    return _rates(remainders), K


def _problem(rng, order, bending="morley", assembly="kernel"):
    space = FvKSpace(_irregular_mesh(), order, bending)
    w0 = 0.05 * rng.standard_normal(space.n_w)
    return FvKProblem(space, Material(E=2.0e5, nu=0.3, t=0.02), w0=w0, pressure=3.0,
                      assembly=assembly)


@pytest.mark.parametrize("assembly", ["kernel", "forms"])
@pytest.mark.parametrize("order", [1, 2, 3])
def test_residual_is_energy_gradient(rng, order, assembly):
    problem = _problem(rng, order, assembly=assembly)
    x = 0.1 * rng.standard_normal(problem.space.size)
    d = rng.standard_normal(problem.space.size)
    E, R = problem.energy(x), problem.residual(x)
    remainders = np.array([abs(problem.energy(x + e * d) - E - e * R @ d) for e in STEPS])
    assert np.all((_rates(remainders) > 1.9) & (_rates(remainders) < 2.1)), remainders


@pytest.mark.parametrize("assembly", ["kernel", "forms"])
@pytest.mark.parametrize("order", [1, 2, 3])
def test_tangent_is_residual_jacobian(rng, order, assembly):
    rates, K = _tangent_rates(_problem(rng, order, assembly=assembly), rng)
    assert np.all((rates > 1.9) & (rates < 2.1)), rates
    assert abs(K - K.T).max() <= 1e-10 * abs(K).max()


def test_taylor_with_argyris_bending(rng):
    rates, _ = _tangent_rates(_problem(rng, 2, bending="argyris", assembly="forms"), rng)
    assert np.all((rates > 1.9) & (rates < 2.1)), rates


def test_taylor_detects_a_missing_tangent_term(rng):
    """Dropping the geometric stiffness leaves a first-order remainder."""
    from skfem import asm

    from annulus.engine import forms

    problem = _problem(rng, 2)

    def drop_stress_tangent(x, K):
        K_stress = asm(forms.stress_tangent, problem.space.bending_basis, N=problem.fields(x).N)
        n_u = problem.space.n_u
        K = K.tolil()
        K[n_u:, n_u:] = K[n_u:, n_u:] - K_stress
        return K

    rates, _ = _tangent_rates(problem, rng, drop_stress_tangent)
    assert np.all(rates < 1.2), rates
