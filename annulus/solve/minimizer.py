"""Safeguarded Newton minimizer for the FvK energy under affine constraints.

Each solve minimizes ``E(T y + g)`` over the reduced unknowns ``y``:

1. assemble the reduced residual ``r = T^T R`` and tangent ``A = T^T K T``;
2. factorize ``A`` (:func:`annulus.engine.linalg.factorize`) and solve ``A d = -r``; if
   ``A`` is singular or not positive definite (which the factorization reports),
   use the Levenberg–Marquardt shift ``A + mu D``, ``D = diag|A|``, raising ``mu``
   by decades until the shifted matrix is positive definite, so that ``d`` is a
   descent direction;
3. backtrack along ``d`` until the Armijo condition holds;
4. minimize exactly over the membrane unknowns at the new deflection
   (``problem.relax``), which can only lower the energy further.

Convergence is judged in energy units, so it does not depend on how the DOFs
are scaled: the Newton decrement ``lambda^2 = -r . d`` and the
diagonally scaled residual ``rho^2 = sum r_i^2 / A_ii`` must both fall below
``energy_tol * max(|E|, energy_scale)``.  The minimizer never reports an
unconverged state as converged: every exit other than that test sets
``converged = False`` with a reason.  Convergence requires an unshifted step, so
a converged state has a positive definite reduced tangent: it is a certified
strict local minimum.  A stationary point with an indefinite tangent is
returned with ``saddle = True``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from ..engine.constraints import AffineConstraint
from ..engine.linalg import Factorization, factorize


class EnergyProblem(Protocol):
    """What the minimizer needs from a problem (e.g. :class:`annulus.engine.fvk.FvKProblem`).

    ``relax(x, constraint) -> (columns, eta)`` is an exact minimization over a
    block of reduced unknowns, applied after every accepted step.
    """

    def energy(self, x: np.ndarray) -> float: ...

    def linearize(self, x: np.ndarray) -> tuple[np.ndarray, sp.spmatrix]: ...

    def relax(
        self, x: np.ndarray, constraint: AffineConstraint
    ) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class NewtonOptions:
    """Tolerances and limits of :func:`minimize`.

    Parameters
    ----------
    energy_tol : float
        Relative tolerance on the Newton decrement and scaled residual (energy units).
    energy_scale : float
        Energy (J) below which ``|E|`` is not trusted as a reference; the test uses
        ``max(|E|, energy_scale)``.  Choose it a few decades below the expected energy.
    max_iterations : int
        Newton iterations (linear solves) before giving up.
    max_shifts : int
        Levenberg–Marquardt shift increases per iteration before giving up.
    armijo : float
        Sufficient-decrease constant of the line search.
    min_step : float
        Smallest line-search step before giving up.
    """

    energy_tol: float = 1e-10
    energy_scale: float = 0.0
    max_iterations: int = 60
    max_shifts: int = 12
    armijo: float = 1e-4
    min_step: float = 1e-8


@dataclass
class SolveResult:
    """Outcome of one minimization.

    Attributes
    ----------
    x : ndarray
        Final full state (the best state reached when not converged).
    converged : bool
        True only when the convergence test passed.
    iterations : int
        Newton iterations (linear solves) taken.
    reason : str
        Why the solve stopped.
    energy_history, residual_history, decrement_history : list of float
        Energy, scaled residual ``rho^2`` and decrement ``lambda^2`` at each iterate.
    shifts : list of float
        Levenberg–Marquardt shift ``mu`` used at each iteration (0 for a pure Newton step).
    timing : dict
        Wall seconds spent in ``assembly`` and ``solve``.
    negative_eigenvalues : int
        Negative eigenvalues of the reduced tangent at the last iterate: 0 at a converged
        state, which is therefore a certified local minimum; the exact count (inertia of
        the factorization) at a stationary saddle; -1 there if the tangent is singular;
        1 ("at least one") at other exits.
    saddle : bool
        True when the solve stopped at a stationary point whose tangent is indefinite.
    factor, factor_x : Factorization, ndarray
        At convergence, the (positive definite) factorization of the last Newton
        iteration and the state it was computed at, for reuse by a predictor.
    """

    x: np.ndarray
    converged: bool
    iterations: int
    reason: str
    energy_history: list[float] = field(default_factory=list)
    residual_history: list[float] = field(default_factory=list)
    decrement_history: list[float] = field(default_factory=list)
    shifts: list[float] = field(default_factory=list)
    timing: dict[str, float] = field(default_factory=lambda: {"assembly": 0.0, "solve": 0.0})
    negative_eigenvalues: int = -1
    saddle: bool = False
    factor: Factorization | None = field(default=None, repr=False)
    factor_x: np.ndarray | None = field(default=None, repr=False)

    @property
    def energy(self) -> float:
        """Energy of the final state (J)."""
        return self.energy_history[-1] if self.energy_history else float("nan")


def _descent_direction(
    A: sp.csr_matrix, r: np.ndarray, options: NewtonOptions, last_shift: float
) -> tuple[np.ndarray | None, float, int, Factorization | None]:
    """Newton direction, or a Levenberg–Marquardt direction where ``A`` is not positive definite.

    The first shift tried is a tenth of the last one that worked (``last_shift``), so a
    run of indefinite tangents does not repeat the whole ladder of factorizations.
    Returns the direction (None on failure), the shift used, and 0 if the unshifted ``A``
    is positive definite, else 1 (its exact inertia is computed only where reported).
    """
    diag = np.abs(A.diagonal())
    diag[diag == 0.0] = 1.0
    D = sp.diags(diag)
    mu, inertia = 0.0, -1
    for attempt in range(options.max_shifts + 1):
        shifted = A + mu * D if mu else A
        factor = factorize(shifted, inertia=False)
        if attempt == 0:
            # 0 when positive definite; the count of an indefinite A is taken only
            # where it is reported (a stationary point), see minimize.
            inertia = 0 if factor is not None else 1
        if factor is not None:
            d = factor.solve(-r)
            if np.all(np.isfinite(d)) and r @ d < 0.0:
                return d, mu, inertia, factor
        mu = max(1e-8, 0.1 * last_shift) if attempt == 0 else 10.0 * mu
    return None, mu, inertia, None


def minimize(
    problem: EnergyProblem,
    x0: np.ndarray,
    constraint: AffineConstraint,
    options: NewtonOptions | None = None,
) -> SolveResult:
    """Minimize ``problem.energy`` over ``x = T y + g`` starting from ``x0``.

    Parameters
    ----------
    problem : EnergyProblem
        Supplies ``energy(x)`` and ``linearize(x) -> (R, K)``.
    x0 : ndarray
        Starting state; it is projected onto the constraint first.
    constraint : AffineConstraint
        Boundary conditions and ties.
    options : NewtonOptions, optional
        Tolerances and limits.

    Returns
    -------
    SolveResult
        Final state and histories; ``converged`` is False on any failure.
    """
    options = options or NewtonOptions()
    y = constraint.restrict(np.asarray(x0, dtype=float))
    x = constraint.expand(y)
    result = SolveResult(x=x, converged=False, iterations=0, reason="")
    energy = problem.energy(x)
    last_shift = 0.0
    for _ in range(options.max_iterations):
        tic = time.perf_counter()
        R, K = problem.linearize(x)
        r, A = constraint.reduce(R), constraint.reduce_matrix(K)
        result.timing["assembly"] += time.perf_counter() - tic
        if not (np.isfinite(energy) and np.all(np.isfinite(r))):
            result.reason = "non-finite energy or residual"
            return result
        diag = np.abs(A.diagonal())
        rho2 = float(np.sum(r**2 / np.where(diag > 0.0, diag, 1.0)))
        tic = time.perf_counter()
        d, mu, inertia, factor = _descent_direction(A, r, options, last_shift)
        last_shift = mu
        result.negative_eigenvalues = inertia
        result.timing["solve"] += time.perf_counter() - tic
        result.iterations += 1
        result.energy_history.append(energy)
        result.residual_history.append(rho2)
        if d is None:
            result.reason = "no descent direction: factorization failed at every shift"
            return result
        decrement = float(-(r @ d))
        result.decrement_history.append(decrement)
        result.shifts.append(mu)
        tolerance = options.energy_tol * max(abs(energy), options.energy_scale)
        if mu > 0.0 and rho2 <= tolerance:
            result.x = x
            result.energy_history.append(energy)
            full = factorize(A)
            inertia = full.negative_pivots if full is not None else -1
            result.negative_eigenvalues = inertia
            if inertia < 0:
                result.reason = ("singular tangent at a stationary point: a rigid or "
                                 "mechanism mode is not constrained")
                return result
            # Stationary but not a minimum: only a negative-curvature step can leave it.
            result.saddle = True
            result.reason = f"saddle: stationary with {inertia} negative tangent eigenvalues"
            return result
        x_factored = x
        if mu == 0.0 and decrement <= tolerance and rho2 <= tolerance:
            # A converged pure Newton step is taken too: it costs nothing more and
            # squares the remaining error.
            y_new = y + d
            x_new = constraint.expand(y_new)
            energy_new = problem.energy(x_new)
            if np.isfinite(energy_new) and energy_new <= energy + tolerance:
                y, x, energy = y_new, x_new, energy_new
            result.x, result.converged, result.reason = x, True, "converged"
            result.factor, result.factor_x = factor, x_factored
            result.energy_history.append(energy)
            return result
        step, accepted = 1.0, False
        round_off = 1e3 * np.finfo(float).eps * max(abs(energy), options.energy_scale)
        while step >= options.min_step:
            x_trial = constraint.expand(y + step * d)
            energy_trial = problem.energy(x_trial)
            if np.isfinite(energy_trial) and (
                energy_trial <= energy - options.armijo * step * decrement
                # Below round-off the energy cannot rank the trial: accept the full step.
                or (step == 1.0 and decrement <= round_off and energy_trial <= energy + round_off)
            ):
                accepted = True
                break
            step *= 0.5
        if not accepted:
            result.x = x
            result.reason = f"line search failed (step < {options.min_step:g})"
            return result
        y = y + step * d
        columns, eta = problem.relax(x_trial, constraint)
        y[columns] += eta
        x = constraint.expand(y)
        energy = problem.energy(x)
        result.x = x
    result.x = x
    result.energy_history.append(energy)
    result.reason = f"no convergence in {options.max_iterations} iterations"
    return result
