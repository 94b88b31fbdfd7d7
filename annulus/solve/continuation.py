"""Load stepping: predictors that carry converged states to the next load.

The loads of this project are prescribed boundary values, so a load step
changes the offset ``g`` of the affine constraint ``x = T y + g``.  Moving only
the prescribed DOFs would put the whole jump into the boundary row of elements,
where the membrane stiffness ``Y ~ 12 B / t^2`` makes the energy of that start
enormous.  The *tangent predictor* instead spreads the change over the sheet
with one linear solve: it minimizes the quadratic model of the energy at the
converged state ``x`` over the new admissible set,

    x_pred = x + dg + T eta,   T^T K(x) T eta = -T^T (R(x) + K(x) dg),   dg = g_new - g_old,

which is the Euler predictor of displacement-controlled continuation, followed
by the exact membrane relaxation at the predicted deflection
(:meth:`annulus.engine.fvk.FvKProblem.relax`): the linear model misses the
stretching that is quadratic in the change of ``w``.

The linear model is only consistent to first order in the load increment, while
prescribed values (e.g. ``u_x = -kappa^2 L^3 / 6`` on the rolled cylinder's end)
change nonlinearly.  Once two converged states exist, the *secant predictor*
extrapolates along the path instead,

    x_pred = x_k + s (x_k - x_{k-1}),   s = (lambda_new - lambda_k) / (lambda_k - lambda_{k-1}),

then puts the prescribed DOFs at their new values and relaxes the membrane.
:func:`predict` computes both, and the *zeroth-order predictor* (the last state with
the prescribed values moved, membrane-relaxed), and keeps the one of lowest energy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..engine.constraints import AffineConstraint
from ..engine.linalg import Factorization, factorize
from .minimizer import INDEFINITE_START, EnergyProblem, NewtonOptions, SolveResult, minimize


def _relaxed(problem: EnergyProblem, x: np.ndarray, constraint: AffineConstraint) -> np.ndarray:
    columns, eta = problem.relax(x, constraint)
    dy = np.zeros(constraint.T.shape[1])
    dy[columns] = eta
    return x + constraint.T @ dy


def secant_predictor(
    problem: EnergyProblem,
    states: list[np.ndarray],
    loads: list[float],
    load: float,
    new: AffineConstraint,
) -> np.ndarray:
    """Extrapolate the last two converged ``states`` (at ``loads``) to ``load``.

    Returns
    -------
    ndarray
        The extrapolated state projected onto ``new`` and membrane-relaxed.
    """
    s = (load - loads[-1]) / (loads[-1] - loads[-2])
    guess = states[-1] + s * (states[-1] - states[-2])
    return _relaxed(problem, new.expand(new.restrict(guess)), new)


def predict(
    problem: EnergyProblem,
    states: list[np.ndarray],
    loads: list[float],
    constraints: list[AffineConstraint],
    load: float,
    new: AffineConstraint,
    factor: Factorization | None = None,
) -> np.ndarray:
    """The lowest-energy of the zeroth-order, tangent and (once two states exist) secant
    predictions.

    The tangent predictor is exact to first order in the load increment when the
    prescribed values are linear in the load (the inner-Lamé rim, ``u = -Delta e_r``);
    the secant predictor wins when they are not (the rolled cylinder's ``u_x ~ kappa^2``).
    The tangent step fails next to a fold or a bifurcation, where the reduced tangent
    has an eigenvalue near zero and the linear step along its soft mode is far outside
    the quadratic model's range (after a snap, energies 10^2-10^4 times the state's were
    measured on a Fig. 4a sector), and right after a snap there is no secant (the path
    does not extrapolate across a jump); the zeroth-order prediction, the last state
    with the prescribed values moved and the membrane relaxed, is then the best start.
    Comparing energies picks the right one without knowing which case applies.
    """
    x, old = states[-1], constraints[-1]
    candidates = [zeroth_order_predictor(problem, x, old, new),
                  tangent_predictor(problem, x, old, new, factor)]
    if len(states) >= 2:
        candidates.append(secant_predictor(problem, states, loads, load, new))
    return min(candidates, key=problem.energy)


def zeroth_order_predictor(
    problem: EnergyProblem, x: np.ndarray, old: AffineConstraint, new: AffineConstraint
) -> np.ndarray:
    """The converged state ``x`` at ``old`` with the prescribed values moved to ``new``.

    Returns
    -------
    ndarray
        ``x + (g_new - g_old)``, membrane-relaxed: a state satisfying ``new``.
    """
    return _relaxed(problem, x + (new.g - old.g), new)


def tangent_predictor(
    problem: EnergyProblem,
    x: np.ndarray,
    old: AffineConstraint,
    new: AffineConstraint,
    factor: Factorization | None = None,
) -> np.ndarray:
    """Predict the state at the load of ``new`` from the converged state ``x`` at ``old``.

    Parameters
    ----------
    problem : EnergyProblem
        Supplies ``linearize(x) -> (R, K)``.
    x : ndarray
        Converged state satisfying ``old``.
    old, new : AffineConstraint
        Constraints at the current and the next load; they must share ``T``.
    factor : Factorization, optional
        A positive definite factorization of a reduced tangent near ``x`` to use
        instead of factorizing ``T^T K(x) T`` (the last Newton iteration's, which saves
        one factorization per load step).

    Returns
    -------
    ndarray
        A state satisfying ``new``.  When the reduced tangent is singular or
        indefinite the linear step is skipped: the :func:`zeroth_order_predictor`.
    """
    dg = new.g - old.g
    R, K = problem.linearize(x)
    if factor is None:
        factor = factorize(new.reduce_matrix(K), inertia=False)
    if factor is None:
        return zeroth_order_predictor(problem, x, old, new)
    eta = factor.solve(-new.reduce(R + K @ dg))
    return _relaxed(problem, x + dg + new.T @ eta, new)


@dataclass
class PathState:
    """What the path needs to continue: the last (one or two) states, their loads, the increment.

    ``factor_state`` is the state whose tangent factorization the next predictor reuses; a
    resumed path refactorizes it, so that it repeats the uninterrupted path exactly.
    """

    states: list[np.ndarray]
    loads: list[float]
    increment: float
    factor_state: np.ndarray | None = None


@dataclass
class Step:
    """One accepted load step: a converged state with a positive definite tangent.

    Attributes
    ----------
    load : float
        The load of the step.
    x : ndarray
        The converged state.
    solve : SolveResult
        The solve that produced it; ``solve.negative_eigenvalues == 0`` is the stability
        certificate.
    cutbacks : int
        Failed attempts at larger increments before this step.
    snap : bool
        True when the step left the followed branch: its solve descended through an
        indefinite tangent (a saddle or a fold), or the increment was cut to ``min_step``.
    energy_before : float
        At a snap, the energy of the old branch at this load: the energy of the predicted
        state, from which the solve descended (so ``energy_before > solve.energy``).  NaN
        otherwise.
    factorizations : int
        Factorizations of the reduced tangent spent on this step, cut-back attempts and
        the predictor included.
    krylov_iterations : int
        Conjugate-gradient iterations spent on this step's inexact Newton steps, cut-back
        attempts included.
    path : PathState
        What a resumed path needs to continue after this step.
    """

    load: float
    x: np.ndarray
    solve: SolveResult
    cutbacks: int = 0
    snap: bool = False
    energy_before: float = float("nan")
    factorizations: int = 0
    krylov_iterations: int = 0
    path: PathState | None = None

    @property
    def stable(self) -> bool:
        """True when the reduced tangent has no negative eigenvalue."""
        return self.solve.converged and self.solve.negative_eigenvalues == 0


@dataclass(frozen=True)
class PathOptions:
    """Step control of :func:`follow`.

    Parameters
    ----------
    first_step, max_step, min_step : float
        First, largest and smallest load increment.
    grow, shrink : float
        Step factors after an easy convergence (<= ``easy_iterations``, and no cut-back
        in that step) and after a failure.
    easy_iterations : int
        Newton iterations at or below which the next step grows.
    snap_iterations : int
        Iteration budget of the descent to the next minimum at a fold.
    overshoot_cuts : int
        Times per step the increment is halved because the prediction's tangent is
        indefinite (one factorization each) before the solve descends from it.
    stops : tuple of float
        Loads the path must land on exactly (e.g. where results are compared).
    """

    first_step: float = 1e-4
    max_step: float = 0.02
    min_step: float = 1e-7
    grow: float = 2.0
    shrink: float = 0.25
    easy_iterations: int = 5
    snap_iterations: int = 400
    overshoot_cuts: int = 2
    stops: tuple[float, ...] = ()


class PathFailure(RuntimeError):
    """The path could not be continued; ``steps`` holds every accepted step."""

    def __init__(self, message: str, steps: list[Step]) -> None:
        super().__init__(message)
        self.steps = steps


def _prepend(first: SolveResult, then: SolveResult) -> None:
    """Count ``first`` (a solve continued by ``then``) into ``then``: one solve of the step."""
    for name in ("iterations", "factorizations", "krylov_iterations", "negative_curvature_steps",
                 "saddles"):
        setattr(then, name, getattr(first, name) + getattr(then, name))
    for name in ("energy_history", "residual_history", "decrement_history", "radius_history"):
        setattr(then, name, getattr(first, name) + getattr(then, name))
    for name in then.timing:
        then.timing[name] += first.timing[name]


def follow(
    problem: EnergyProblem,
    constraint_at: Callable[[float], AffineConstraint],
    load_max: float,
    x0: np.ndarray,
    options: PathOptions | None = None,
    newton: NewtonOptions | None = None,
    on_step: Callable[[Step], None] | None = None,
    start: PathState | None = None,
) -> list[Step]:
    """Follow a branch of local minima from load 0 to ``load_max``.

    Every accepted step is converged, and the minimizer's convergence test implies a
    positive definite reduced tangent (its inertia is checked by the factorization).  A
    prediction whose tangent is indefinite (it overshot the followed basin) is not
    descended from at once: the increment is halved (up to ``overshoot_cuts`` times per
    step) and the step is tried again (``NewtonOptions.convex_start``); this keeps the
    path on its branch where a smaller step can, and leaves only real instabilities to
    the descent.  A
    saddle (e.g. the flat state of a perfect sheet) is left inside the solve, along a
    negative-curvature direction of the tangent; such a step is marked ``snap``.  When
    the followed minimum disappears at a fold and the solve fails even at ``min_step``,
    the minimizer is allowed a longer descent to the next minimum, as a slowly loaded
    sheet snaps; that step is marked ``snap`` too.

    ``start`` continues a path from a saved :class:`PathState` (``x0`` is then ignored);
    since the path is deterministic, a resumed run repeats the uninterrupted one exactly.

    Raises
    ------
    PathFailure
        When even the snap descent fails; the exception carries the accepted steps.
    """
    options = options or PathOptions()
    newton = newton or NewtonOptions()
    snap_newton = NewtonOptions(**{**newton.__dict__, "max_iterations": options.snap_iterations})
    probe_newton = NewtonOptions(**{**newton.__dict__, "convex_start": True})
    if start is None:
        start = PathState([np.asarray(x0, float)], [0.0], options.first_step)
    states, loads, increment = list(start.states), list(start.loads), start.increment
    constraints = [constraint_at(loads[-1])]
    factor, resumed = None, 0
    if start.factor_state is not None:
        resumed = 1
        factor = factorize(constraints[-1].reduce_matrix(problem.linearize(start.factor_state)[1]),
                           inertia=False)
    steps: list[Step] = []
    cutbacks, spent, overshoots, krylov = 0, resumed, 0, 0
    stops = sorted(v for v in (*options.stops, load_max) if v > loads[-1])
    while loads[-1] < load_max * (1 - 1e-12):
        load = min(loads[-1] + increment, next(v for v in stops if v > loads[-1] + 1e-15))
        new = constraint_at(load)
        spent += factor is None
        guess = predict(problem, states, loads, constraints, load, new, factor)
        probe = overshoots < options.overshoot_cuts and increment > options.min_step
        result = minimize(problem, guess, new, probe_newton if probe else newton, factor)
        spent, krylov = spent + result.factorizations, krylov + result.krylov_iterations
        if result.reason == INDEFINITE_START:
            # The prediction overshot the followed basin (a large increment on a curved
            # path).  The descent from there would jump to whichever minimum it finds
            # first, perhaps off the branch, and costs more than a shorter step.  Past
            # the last cut the solve descends: a fold may lie ahead.
            increment = max(0.5 * increment, options.min_step)
            cutbacks, overshoots = cutbacks + 1, overshoots + 1
            continue
        snap = result.negative_curvature_steps > 0
        if not result.converged and (result.saddles or result.negative_curvature_steps):
            # The solve has left the followed basin along negative curvature (past the
            # overshoot cuts, or the minimum has become a saddle at this load): descend on
            # from where it stopped, as a slowly loaded sheet snaps.  A smaller increment
            # would only find the fold again, after cut-backs down to ``min_step``.
            first, result = result, minimize(problem, result.x, new, snap_newton, factor)
            spent, krylov = spent + result.factorizations, krylov + result.krylov_iterations
            _prepend(first, result)
        if not result.converged:
            if increment > options.min_step:
                increment = max(increment * options.shrink, options.min_step)
                cutbacks += 1
                continue
            snap = True
            result = minimize(problem, guess, new, snap_newton, factor)
            spent, krylov = spent + result.factorizations, krylov + result.krylov_iterations
            if not result.converged:
                raise PathFailure(
                    f"no minimum found at load {load:.6g} after the fold: {result.reason}", steps
                )
        energy_before = problem.energy(guess) if snap else np.nan
        states, loads, constraints = states[-1:] + [result.x], loads[-1:] + [load], [new]
        if snap:
            # The predictor must not extrapolate across a jump between branches.
            states, loads = states[-1:], loads[-1:]
        if result.iterations <= options.easy_iterations and not cutbacks:
            increment = min(increment * options.grow, options.max_step)
        # The next predictor reuses the factorization; the kept steps must not hold one
        # each (about 1 GB per step on the full annulus at the 1 % mesh).
        factor, result.factor = result.factor, None
        path = PathState(list(states), list(loads), increment, result.factor_x)
        step = Step(load, result.x, result, cutbacks, snap, energy_before, spent, krylov, path)
        steps.append(step)
        cutbacks, spent, overshoots, krylov = 0, 0, 0, 0
        if on_step is not None:
            on_step(step)
    return steps
