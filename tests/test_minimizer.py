"""The named steps of the trust-region minimizer (annulus.solve.minimizer), one by one.

Reference values are closed forms: a 2-D quadratic, whose model is exact (reduction
ratio 1 up to round-off), and the indefinite matrix diag(1, -1), whose LDL^T is itself
(P = I, L = I, D = diag(1, -1)), so the modified Newton step is ``-r`` and the
negative-curvature direction is ``+-e_2``.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from annulus.engine.constraints import Constraints
from annulus.engine.linalg import factorize
from annulus.solve.minimizer import (
    GOOD_RATIO,
    POOR_RATIO,
    NewtonOptions,
    QuadraticModel,
    Tolerance,
    choose_step,
    extrapolate,
    first_radius,
    minimize,
    reduction_ratio,
    update_radius,
)

EPS = np.finfo(float).eps


def _model(diagonal, r):
    A = sp.csr_matrix(np.diag(diagonal))
    weights = np.abs(np.asarray(diagonal, dtype=float))
    return QuadraticModel.at(np.asarray(r, dtype=float), A, factorize(A), weights, weights)


def test_tolerance_is_relative_to_the_energy_or_its_scale():
    """``stationary = energy_tol max(|E|, energy_scale)``; both measures must be within it."""
    options = NewtonOptions(energy_tol=1e-10, energy_scale=1e-3)
    tol = Tolerance.at(-2.0, options)
    assert (tol.unit, tol.stationary) == (2.0, 2e-10)
    assert tol.round_off == pytest.approx(2e3 * EPS, rel=1e-15)
    assert Tolerance.at(1e-9, options).unit == 1e-3
    assert tol.converged(2e-10, 2e-10)
    assert not tol.converged(2.1e-10, 0.0) and not tol.converged(0.0, 2.1e-10)
    # The converged step is kept unless it raises the energy by more than the tolerance.
    assert tol.keeps_final_step(-2.0 + 2e-10, -2.0)
    assert not tol.keeps_final_step(-2.0 + 4e-10, -2.0)
    assert not tol.keeps_final_step(np.nan, -2.0)


def test_converged_solves_pass_the_shared_test():
    """A converged minimize ends with a decrement and scaled residual within the test."""
    problem = _Quadratic(np.array([1.0, 4.0]), np.array([1.0, -2.0]))
    options = NewtonOptions(energy_scale=1.0)
    result = minimize(problem, np.array([3.0, 3.0]), Constraints(2).build(), options)
    assert result.converged and result.negative_eigenvalues == 0
    tol = Tolerance.at(result.energy_history[-2], options)
    assert tol.converged(result.decrement_history[-1], result.residual_history[-1])
    # Exact Newton on a quadratic: the first iteration's step is exact, the second confirms.
    assert result.iterations == 2 and result.factorizations == 2


class _Quadratic:
    """E(x) = x.A x / 2 + b.x with A = diag(a)."""

    def __init__(self, a, b):
        self.a, self.b = a, b

    def energy(self, x):
        return float(0.5 * x @ (self.a * x) + self.b @ x)

    def linearize(self, x):
        return self.a * x + self.b, sp.diags(self.a).tocsr()

    def relax(self, x, constraint):
        return np.array([], dtype=int), np.array([])


def test_radius_update_on_a_quadratic():
    """On a 2-D quadratic the model is exact (ratio 1): a step cut to the radius doubles the
    radius, a Newton step inside it leaves the radius; poor ratios shrink it to a quarter."""
    problem = _Quadratic(np.array([1.0, 4.0]), np.array([2.0, -4.0]))
    x0 = np.zeros(2)
    model = _model(problem.a, problem.linearize(x0)[0])
    newton_length = model.length(model.newton)  # ||(-2, 1)||_S = sqrt(4 + 4)
    assert newton_length == pytest.approx(np.sqrt(8.0), rel=1e-15)
    for radius, expected in ((1.0, 2.0), (10.0, 10.0)):
        p = choose_step(model, radius)
        length = model.length(p)
        assert length == pytest.approx(min(radius, newton_length), rel=1e-15)
        ratio = reduction_ratio(problem.energy(x0), problem.energy(x0 + p), model.decrease(p),
                                Tolerance.at(0.0, NewtonOptions(energy_scale=1.0)).round_off)
        assert ratio == pytest.approx(1.0, abs=1e3 * EPS)
        assert update_radius(radius, ratio, length) == expected
    assert update_radius(1.0, POOR_RATIO - 0.01, 0.8) == pytest.approx(0.2)
    assert update_radius(1.0, 0.5, 1.0) == 1.0  # neither poor nor good
    assert update_radius(1.0, GOOD_RATIO + 0.01, 0.5) == 1.0  # good, but inside the radius
    # The full Newton step beyond the radius: kept radius unless good, then its length.
    assert update_radius(1.0, 0.5, 3.0, full_newton=True) == 1.0
    assert update_radius(1.0, 0.9, 3.0, full_newton=True) == 3.0


def test_reduction_ratio_at_round_off_and_for_non_finite_trials():
    """Non-finite trials are rejected; below round-off only a rise beyond it rejects."""
    assert reduction_ratio(1.0, np.inf, 1.0, 1e-12) == -1.0
    assert reduction_ratio(1.0, np.nan, 1.0, 1e-12) == -1.0
    assert reduction_ratio(1.0, 0.5, 1.0, 1e-12) == 0.5
    assert reduction_ratio(1.0, 1.0 + 5e-13, 1e-13, 1e-12) == 1.0
    assert reduction_ratio(1.0, 1.0 + 2e-12, 1e-13, 1e-12) == -1.0


def test_step_on_an_indefinite_two_by_two():
    """A = diag(1, -1), r = (1, 1/2): the modified step is -r, z = -e_2 (descent-signed).

    At radius 1 the model decreases are 0.818 (-r cut to 1), 1 (z) and 1.175 (their sum
    cut to 1): the sum is chosen.
    """
    r = np.array([1.0, 0.5])
    model = _model([1.0, -1.0], r)
    assert model.indefinite and model.newton is None
    np.testing.assert_allclose(model.modified, -r, rtol=1e-15)
    np.testing.assert_allclose(model.curvature, [0.0, -1.0], atol=1e-15)
    d = -r / np.linalg.norm(r)
    s = d + model.curvature
    expected = s / np.linalg.norm(s)
    p = choose_step(model, 1.0)
    np.testing.assert_allclose(p, expected, rtol=1e-14)
    assert model.decrease(p) == pytest.approx(
        -(r @ expected) - 0.5 * (expected[0] ** 2 - expected[1] ** 2), rel=1e-14)
    assert model.decrease(p) > max(model.decrease(d), model.decrease(model.curvature))
    # At a stationary saddle the step is along negative curvature only.
    saddle = _model([1.0, -1.0], [0.0, 0.0])
    assert model.length(choose_step(saddle, 0.5)) == pytest.approx(0.5, rel=1e-15)
    assert abs(choose_step(saddle, 0.5)[1]) == pytest.approx(0.5, rel=1e-15)


def test_first_radius_and_the_positive_definite_step():
    """The first indefinite radius is the modified step's length (or 1e-3 sqrt(unit) at a
    saddle); a positive definite tangent gives the Newton step, cut unless ``full_newton``."""
    assert first_radius(_model([1.0, -1.0], [3.0, 4.0]), 1.0) == pytest.approx(5.0, rel=1e-15)
    assert first_radius(_model([1.0, -1.0], [0.0, 0.0]), 4.0) == pytest.approx(2e-3)
    assert first_radius(_model([1.0, -1.0], [0.0, 0.0]), 0.0) == pytest.approx(1e-3)
    model = _model([1.0, 1.0], [3.0, 4.0])
    np.testing.assert_allclose(choose_step(model, 1.0, full_newton=True), [-3.0, -4.0])
    np.testing.assert_allclose(choose_step(model, 1.0), [-0.6, -0.8], rtol=1e-15)


def test_extrapolation_doubles_while_the_energy_falls():
    """Along E(s) = (s - 5)^2 from s = 1 the trials 2 and 4 fall, 8 rises: s = 4 is kept."""
    def evaluate(q):
        return q, q, float((q[0] - 5.0) ** 2)

    p = np.array([1.0])
    trial, radius = extrapolate(evaluate, p, evaluate(p), 1.0, 1.0, 64.0)
    assert trial[0][0] == 4.0 and trial[2] == 1.0 and radius == 4.0
    # The limit caps the multiple.
    trial, radius = extrapolate(evaluate, p, evaluate(p), 1.0, 1.0, 2.0)
    assert trial[0][0] == 2.0 and radius == 2.0


def test_eta_outside_the_trust_region_range_is_refused():
    """Nocedal & Wright's acceptance threshold must lie in [0, 1/4)."""
    with pytest.raises(ValueError, match="eta"):
        NewtonOptions(eta=0.5)
    with pytest.raises(ValueError, match="eta"):
        NewtonOptions(eta=-1e-3)
