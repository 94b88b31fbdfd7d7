"""Preconditioned conjugate gradients and the minimizer's inexact Newton steps."""

import numpy as np
import pytest
import scipy.sparse as sp

from annulus.engine.constraints import Constraints
from annulus.engine.linalg import factorize
from annulus.solve.krylov import preconditioned_cg
from annulus.solve.minimizer import NewtonOptions, minimize

EPS = np.finfo(float).eps


def spd_matrix(n: int, seed: int) -> sp.csr_matrix:
    """A sparse symmetric positive definite tridiagonal-plus-diagonal matrix."""
    rng = np.random.default_rng(seed)
    off = rng.uniform(-1.0, 1.0, n - 1)
    diag = 2.5 + rng.uniform(0.0, 1.0, n)  # diagonally dominant: positive definite
    return sp.diags([off, diag, off], [-1, 0, 1]).tocsr()


def test_an_exact_preconditioner_solves_in_one_iteration():
    """With M = A the preconditioned residual after one step is round-off."""
    A = spd_matrix(200, 0)
    b = np.random.default_rng(1).standard_normal(200)
    solve = preconditioned_cg(A, b, factorize(A).solve, tol=1e-10, max_iterations=5)
    assert solve.converged and solve.iterations == 1 and not solve.negative_curvature
    # One solve of 200 unknowns, cond(A) <= 5.5 / 0.5 = 11 (Gershgorin: diagonal 2.5-3.5,
    # off-diagonal sums <= 2): a few n eps times the condition number.
    assert np.linalg.norm(A @ solve.x - b) <= 4 * 200 * EPS * np.linalg.norm(b) * 11


def test_cg_terminates_in_as_many_iterations_as_distinct_eigenvalues():
    """Krylov theory: with k distinct eigenvalues CG is exact after k iterations."""
    values = np.repeat([1.0, 2.0, 5.0], 40)
    A = sp.diags(values).tocsr()
    b = np.random.default_rng(2).standard_normal(values.size)
    solve = preconditioned_cg(A, b, lambda r: r, tol=1e-12, max_iterations=50)
    assert solve.converged and solve.iterations == 3
    assert np.allclose(solve.x, b / values, rtol=1e-12, atol=0.0)


def test_negative_curvature_stops_the_iteration():
    """A right-hand side along a negative eigenvector meets d.A d < 0 at once."""
    A = sp.diags([2.0, -1.0, 3.0]).tocsr()
    solve = preconditioned_cg(A, np.array([0.0, 1.0, 0.0]), lambda r: r, 1e-8, 10)
    assert solve.negative_curvature and not solve.converged and solve.iterations == 1


def test_the_iteration_limit_is_reported_as_not_converged():
    """Fewer iterations than distinct eigenvalues cannot reach a tight tolerance."""
    A = sp.diags(np.linspace(1.0, 100.0, 50)).tocsr()
    solve = preconditioned_cg(A, np.ones(50), lambda r: r, 1e-12, 3)
    assert not solve.converged and not solve.negative_curvature and solve.iterations == 3


class Softening:
    """``E = sum_i (a_i x_i^2 / 2 + x_i^4 / 4) - f.x``: a convex energy with a unique
    minimum, whose tangent ``diag(a + 3 x^2)`` changes along the solve."""

    def __init__(self, n: int, load: float):
        self.a = np.linspace(1.0, 3.0, n)
        self.f = load * np.ones(n)

    def energy(self, x):
        return float(np.sum(self.a * x**2 / 2 + x**4 / 4) - self.f @ x)

    def linearize(self, x):
        return self.a * x + x**3 - self.f, sp.diags(self.a + 3 * x**2).tocsr()

    def relax(self, x, constraint):
        return np.array([], dtype=int), np.array([])


def test_a_held_factorization_saves_factorizations_and_keeps_the_certificate():
    """Inexact steps preconditioned by the tangent of a nearby load reach the same certified
    minimum as full Newton, with fewer factorizations."""
    n = 30
    constraint = Constraints(n).build()
    near = Softening(n, 1.0)
    x_near = minimize(near, np.zeros(n), constraint).x
    held = factorize(near.linearize(x_near)[1])
    problem = Softening(n, 1.1)
    full = minimize(problem, x_near, constraint, NewtonOptions(krylov_iterations=0))
    reused = minimize(problem, x_near, constraint, NewtonOptions(krylov_iterations=12),
                      preconditioner=held)
    assert full.converged and reused.converged
    assert reused.negative_eigenvalues == 0  # certified by a factorization at the end
    assert reused.krylov_iterations > 0
    assert reused.factorizations < full.factorizations
    # Both pass the test lambda^2 <= 1e-10 |E|: the states differ by at most about
    # sqrt(2 * 1e-10 |E| / a_min) in each component.
    bound = np.sqrt(2 * 1e-10 * abs(full.energy))
    assert np.max(np.abs(reused.x - full.x)) <= 2 * bound


def test_krylov_iterations_must_not_be_negative():
    """A negative iteration budget is refused with its value."""
    with pytest.raises(ValueError, match="krylov_iterations must be >= 0, got -1"):
        NewtonOptions(krylov_iterations=-1)


def test_the_sector_path_with_inexact_steps_matches_a_factorization_per_iteration():
    """``python -m validation.inexact_newton`` on a short coarse path: the same steps, m and
    alpha_in (to the convergence tolerance), with fewer factorizations."""
    from validation.inexact_newton import path_counts

    full = path_counts("fvk", 8, 0.005, krylov_iterations=0)
    reused = path_counts("fvk", 8, 0.005, krylov_iterations=12)
    assert full["cg"] == 0 and full["factorizations"] >= full["newton"]
    assert reused["cg"] > 0 and reused["factorizations"] < full["factorizations"]
    assert (reused["steps"], reused["m"]) == (full["steps"], full["m"])
    # Both end at states with lambda^2 <= 1e-10 |E|: energies within about that, angles
    # within sqrt of it (a quadratic minimum), with a factor 10 for the two solves' sum.
    assert abs(reused["energy"] - full["energy"]) <= 10 * 1e-10 * abs(full["energy"])
    assert abs(reused["alpha_in"] - full["alpha_in"]) <= 10 * 1e-5 * full["alpha_in"]
