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
(:meth:`annulus.problem.FvKProblem.relax`): the linear model misses the
stretching that is quadratic in the change of ``w``.

The linear model is only consistent to first order in the load increment, while
prescribed values (e.g. ``u_x = -kappa^2 L^3 / 6`` on the rolled cylinder's end)
change nonlinearly.  Once two converged states exist, the *secant predictor*
extrapolates along the path instead,

    x_pred = x_k + s (x_k - x_{k-1}),   s = (lambda_new - lambda_k) / (lambda_k - lambda_{k-1}),

then puts the prescribed DOFs at their new values and relaxes the membrane.
:func:`predict` picks the secant predictor when it can.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from .constraints import AffineConstraint
from .solver import EnergyProblem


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
) -> np.ndarray:
    """Secant predictor when two converged states exist, tangent predictor otherwise."""
    if len(states) >= 2:
        return secant_predictor(problem, states, loads, load, new)
    return tangent_predictor(problem, states[-1], constraints[-1], new)


def tangent_predictor(
    problem: EnergyProblem,
    x: np.ndarray,
    old: AffineConstraint,
    new: AffineConstraint,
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

    Returns
    -------
    ndarray
        A state satisfying ``new``.  When the reduced tangent is singular or
        indefinite the linear step is skipped and only the membrane is relaxed.
    """
    dg = new.g - old.g
    R, K = problem.linearize(x)
    A = new.reduce_matrix(K)
    b = -new.reduce(R + K @ dg)
    try:
        eta = spla.splu(A.tocsc()).solve(b)
    except RuntimeError:
        eta = None
    if eta is None or not np.all(np.isfinite(eta)) or eta @ (A @ eta) <= 0.0:
        eta = np.zeros(new.T.shape[1])
    return _relaxed(problem, x + dg + new.T @ eta, new)
