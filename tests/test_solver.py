"""Minimizer and constraint mechanism: results are honest, constraints are exact."""

import numpy as np
import pytest
import scipy.sparse as sp

from annulus.engine.constraints import Constraints
from annulus.solve.continuation import PathOptions, follow, predict, tangent_predictor
from annulus.solve.minimizer import INDEFINITE_START, NewtonOptions, minimize


class Quartic:
    """E(x) = sum(a x^4 / 4 - b x^2 / 2): a double well whose origin is a saddle."""

    def __init__(self, n, a=1.0, b=1.0):
        self.a, self.b = a, b

    def energy(self, x):
        return float(np.sum(self.a * x**4 / 4 - self.b * x**2 / 2))

    def linearize(self, x):
        return self.a * x**3 - self.b * x, sp.diags(3 * self.a * x**2 - self.b).tocsr()

    def relax(self, x, constraint):
        return np.array([], dtype=int), np.array([])


class Tilted:
    """E(x, y) = x^4 / 4 - eps x^2 / 2 + y^2 / 2: a saddle at the origin, minima at x = +-sqrt(eps).

    With ``eps`` small the negative curvature at the saddle is a soft mode: a step of fixed
    amplitude along it would either overshoot the minima or barely lower the energy, so the
    step must be sized by the reduction ratio.
    """

    def __init__(self, eps):
        self.eps = eps

    def energy(self, x):
        return float(x[0] ** 4 / 4 - self.eps * x[0] ** 2 / 2 + x[1] ** 2 / 2)

    def linearize(self, x):
        r = np.array([x[0] ** 3 - self.eps * x[0], x[1]])
        return r, sp.diags([3 * x[0] ** 2 - self.eps, 1.0]).tocsr()

    def relax(self, x, constraint):
        return np.array([], dtype=int), np.array([])


def test_newton_reaches_a_minimum_through_an_indefinite_tangent():
    """Near x = 0 the tangent is negative definite; every step lowers the energy."""
    problem = Quartic(3)
    constraint = Constraints(3).build()
    # Without the inexact steps of a held factorization, one factorization per iteration
    # shows that no shift ladder was climbed.
    result = minimize(problem, np.array([0.1, -0.2, 0.05]), constraint,
                      NewtonOptions(krylov_iterations=0))
    assert result.converged and result.negative_eigenvalues == 0
    assert np.allclose(np.abs(result.x), 1.0, atol=1e-10)
    assert result.negative_curvature_steps > 0
    assert np.all(np.diff(result.energy_history) <= 1e-15)
    assert result.factorizations == result.iterations


def test_an_exact_saddle_is_left_along_negative_curvature():
    """At the origin the residual vanishes and the tangent is -I: a stationary saddle.

    Only a negative-curvature step can leave it; the solve must reach a minimum
    E = -n / 4 (|x_i| = 1), not report the saddle.
    """
    problem = Quartic(4)
    result = minimize(problem, np.zeros(4), Constraints(4).build())
    assert result.converged and result.negative_eigenvalues == 0
    assert np.allclose(np.abs(result.x), 1.0, atol=1e-10)
    assert result.energy == pytest.approx(-1.0, rel=1e-12)
    # Measured 8: the step along negative curvature is extrapolated while the energy falls.
    assert result.iterations <= 10


@pytest.mark.parametrize("eps", [1.0, 1e-3, 1e-6])
def test_soft_saddle_is_left_to_its_minimum(eps):
    """Saddle with scaled curvature -eps at the origin: the minimum is x = +-sqrt(eps), y = 0."""
    problem = Tilted(eps)
    result = minimize(problem, np.array([0.0, 0.3]), Constraints(2).build(),
                      NewtonOptions(energy_scale=1e-3 * eps**2))
    assert result.converged and result.negative_eigenvalues == 0
    assert abs(result.x[0]) == pytest.approx(np.sqrt(eps), rel=1e-6)
    assert abs(result.x[1]) < 1e-8
    assert result.energy == pytest.approx(-eps**2 / 4, rel=1e-8)
    assert result.iterations <= 40


def test_a_saddle_is_never_reported_as_converged():
    """Stopped early at (or next to) the saddle, the solve says it has not converged."""
    problem = Tilted(1e-2)
    for iterations in (1, 2):
        result = minimize(problem, np.zeros(2), Constraints(2).build(),
                          NewtonOptions(max_iterations=iterations))
        assert not result.converged and "no convergence" in result.reason


def test_unconverged_solve_is_never_reported_as_converged():
    problem = Quartic(2)
    result = minimize(problem, np.array([30.0, -20.0]), Constraints(2).build(),
                      NewtonOptions(max_iterations=2))
    assert not result.converged
    assert "no convergence" in result.reason


def test_non_finite_residual_stops_with_a_reason():
    class Broken(Quartic):
        def linearize(self, x):
            r, K = super().linearize(x)
            return r * np.nan, K

    result = minimize(Broken(2), np.array([0.3, 0.4]), Constraints(2).build())
    assert not result.converged and "non-finite" in result.reason


def test_fixed_ties_and_zero_mean():
    constraints = Constraints(6).fix([0], [2.0]).tie(5, [1, 2], [0.5, -1.0], offset=3.0)
    constraints.zero_mean(np.array([3, 4, 1]))
    c = constraints.build()
    y = np.arange(1.0, c.T.shape[1] + 1)
    x = c.expand(y)
    assert x[0] == 2.0
    assert x[5] == pytest.approx(0.5 * x[1] - x[2] + 3.0)
    assert x[3] + x[4] + x[1] == pytest.approx(0.0)
    assert np.allclose(c.restrict(x), y)


def test_constraint_errors():
    with pytest.raises(ValueError, match="both fixed and tied"):
        Constraints(3).fix([1]).tie(1, [0], [1.0]).build()
    with pytest.raises(ValueError, match="not free"):
        Constraints(3).fix([0]).tie(1, [0], [1.0]).build()
    with pytest.raises(ValueError, match="finite"):
        Constraints(3).fix([0], [np.nan])


def test_convex_start_stops_only_at_an_indefinite_non_stationary_start():
    """``convex_start`` spends one factorization and says why; other starts solve as usual."""
    problem, constraint = Quartic(3), Constraints(3).build()
    options = NewtonOptions(convex_start=True)
    start = np.array([0.1, -0.2, 0.05])
    stopped = minimize(problem, start, constraint, options)
    assert not stopped.converged and stopped.reason == INDEFINITE_START
    assert stopped.factorizations == 1 and np.array_equal(stopped.x, start)
    # A stationary saddle and a start in a basin are solved, not refused.
    assert minimize(problem, np.zeros(3), constraint, options).converged
    assert minimize(problem, np.array([0.9, -1.2, 1.1]), constraint, options).converged


class CurvedValley:
    """E = F(x1 - x0^2) with x0 = lambda prescribed: the followed minimum is x1 = lambda^2.

    ``F'(d) = d (d^2 - a^2)(d^2 - b^2) / (a^2 b^2)``, a = 1/2, b = 1: a well at d = 0
    (F'' = 1), barriers at |d| = a and far wells at |d| = b; F is concave for
    0.272 < |d| < 0.822.  A linear predictor misses the parabola by ``d = -h^2`` for a
    step ``h``, so a step of 0.8 from lambda = 0 lands beyond the barrier.
    """

    a2, b2 = 0.25, 1.0

    def _F(self, d):
        a2, b2 = self.a2, self.b2
        F = (d**6 / 6 - (a2 + b2) * d**4 / 4 + a2 * b2 * d**2 / 2) / (a2 * b2)
        dF = d * (d * d - a2) * (d * d - b2) / (a2 * b2)
        ddF = (5 * d**4 - 3 * (a2 + b2) * d**2 + a2 * b2) / (a2 * b2)
        return F, dF, ddF

    def energy(self, x):
        return float(self._F(x[1] - x[0] ** 2)[0])

    def linearize(self, x):
        _, dF, ddF = self._F(x[1] - x[0] ** 2)
        g = np.array([-2 * x[0], 1.0])
        K = ddF * np.outer(g, g) + dF * np.array([[-2.0, 0.0], [0.0, 0.0]])
        return dF * g, sp.csr_matrix(K)

    def relax(self, x, constraint):
        return np.array([], dtype=int), np.array([])


@pytest.mark.parametrize("cuts", [0, 2])
def test_path_halves_a_step_whose_prediction_overshoots_the_branch(cuts):
    """The first step (0 -> 0.8) is predicted at d = -0.64, past the barrier.

    Descending from there (``overshoot_cuts = 0``) ends in the far well d = -1 although
    the followed minimum exists at every load; halving the step once (d = -0.16) keeps
    the path on its branch.
    """
    problem = CurvedValley()
    steps = follow(problem, lambda load: Constraints(2).fix(np.array([0]), load).build(), 1.2,
                   np.zeros(2), PathOptions(first_step=0.8, max_step=0.8, overshoot_cuts=cuts),
                   NewtonOptions(energy_scale=1e-6))
    offsets = np.array([s.x[1] - s.load**2 for s in steps])
    assert all(s.stable for s in steps)
    if cuts:
        assert np.all(np.abs(offsets) < 1e-6)
        assert steps[0].cutbacks == 1 and steps[0].load == pytest.approx(0.4)
        assert not any(s.snap for s in steps)
    else:
        assert offsets[0] == pytest.approx(-1.0, abs=1e-6) and steps[0].snap


def test_a_descent_through_negative_curvature_continues_as_a_snap():
    """A solve that left the basin along negative curvature is continued, not cut back.

    With no overshoot cuts and a 2-iteration budget, the descent from d = -0.64 to the
    far well of :class:`CurvedValley` stops unconverged after negative-curvature steps;
    the path must finish that descent at the same load (a snap) instead of shrinking
    the increment toward ``min_step``.
    """
    steps = follow(CurvedValley(), lambda load: Constraints(2).fix(np.array([0]), load).build(),
                   0.8, np.zeros(2), PathOptions(first_step=0.8, overshoot_cuts=0),
                   NewtonOptions(energy_scale=1e-6, max_iterations=2))
    assert [s.load for s in steps] == [0.8] and steps[0].cutbacks == 0
    assert steps[0].snap and steps[0].stable
    assert steps[0].x[1] - 0.64 == pytest.approx(-1.0, abs=1e-6)


class SoftQuartic:
    """E = eps y^2 / 2 + y^4 / 4 - lambda y with x = (lambda, y), lambda prescribed.

    The minimum solves eps y + y^3 = lambda.  At y = 0 the tangent is ``eps``, so the
    tangent predictor's step ``h / eps`` misses the true ``y ~ h^(1/3)`` by a factor
    that grows as ``eps -> 0``: the soft mode next to a fold or a bifurcation.
    """

    def __init__(self, eps):
        self.eps = eps

    def energy(self, x):
        return float(self.eps * x[1] ** 2 / 2 + x[1] ** 4 / 4 - x[0] * x[1])

    def linearize(self, x):
        r = np.array([-x[1], self.eps * x[1] + x[1] ** 3 - x[0]])
        K = np.array([[0.0, -1.0], [-1.0, self.eps + 3 * x[1] ** 2]])
        return r, sp.csr_matrix(K)

    def relax(self, x, constraint):
        return np.array([], dtype=int), np.array([])


def _fixed(load):
    return Constraints(2).fix(np.array([0]), load).build()


@pytest.mark.parametrize("eps", [1e-4, 1e-2])
def test_predict_keeps_the_zeroth_order_start_at_a_soft_tangent(eps):
    """From the state y = 0 at lambda = 0 a step h = 0.1 is predicted by the tangent at
    y = h / eps (E ~ (h / eps)^4 / 4); the zeroth-order start y = 0 (E = 0) is lower
    and is the one kept."""
    problem, x = SoftQuartic(eps), np.zeros(2)
    old, new = _fixed(0.0), _fixed(0.1)
    tangent = tangent_predictor(problem, x, old, new)
    assert tangent[1] == pytest.approx(0.1 / eps, rel=1e-12)
    kept = predict(problem, [x], [0.0], [old], 0.1, new)
    np.testing.assert_array_equal(kept, [0.1, 0.0])
    assert problem.energy(kept) < problem.energy(tangent)


def test_predict_keeps_the_tangent_start_where_the_tangent_is_stiff():
    """On the stiff part of the branch (y = 1, lambda = eps + 1) the tangent step is
    accurate to second order and beats the zeroth-order start."""
    problem = SoftQuartic(1e-4)
    load = problem.eps + 1.0
    x, old, new = np.array([load, 1.0]), _fixed(load), _fixed(load + 0.1)
    tangent = tangent_predictor(problem, x, old, new)
    kept = predict(problem, [x], [load], [old], load + 0.1, new)
    np.testing.assert_array_equal(kept, tangent)
    assert problem.energy(tangent) < problem.energy(np.array([load + 0.1, 1.0]))


class SoftQuarticWithFarWell(SoftQuartic):
    """:class:`SoftQuartic` plus a Gaussian well ``-D exp(-(y - Y)^2 / 2)`` at ``Y = 50``.

    With ``D = 1e6`` the well holds a local minimum near ``y = Y`` at every load of the
    test (the quartic's slope there, ``Y^3 = 1.25e5``, is below the well's largest,
    ``D e^(-1/2) = 6.1e5``), far above the branch through ``y = 0`` in energy.
    """

    Y, D = 50.0, 1e6

    def energy(self, x):
        return super().energy(x) - self.D * np.exp(-((x[1] - self.Y) ** 2) / 2)

    def linearize(self, x):
        r, K = super().linearize(x)
        g = self.D * np.exp(-((x[1] - self.Y) ** 2) / 2)
        r[1] += g * (x[1] - self.Y)
        K = K.toarray()
        K[1, 1] += g * (1.0 - (x[1] - self.Y) ** 2)
        return r, sp.csr_matrix(K)


def test_path_stays_on_its_branch_past_a_soft_tangent():
    """From y = 0, where the tangent is eps = 1e-3, the tangent prediction of the first
    step (lambda 0 -> 0.05) is y = 50, inside the far well; the path must still follow
    the branch eps y + y^3 = lambda through the origin."""
    problem = SoftQuarticWithFarWell(1e-3)
    steps = follow(problem, _fixed, 0.2, np.zeros(2),
                   PathOptions(first_step=0.05, max_step=0.05), NewtonOptions(energy_scale=1e-9))
    assert tangent_predictor(problem, np.zeros(2), _fixed(0.0), _fixed(0.05))[1] == \
        pytest.approx(problem.Y, rel=1e-12)
    for s in steps:
        branch = min(np.roots([1.0, 0.0, problem.eps, -s.load]), key=lambda r: abs(r.imag)).real
        assert s.stable and s.x[1] == pytest.approx(branch, rel=1e-6)
