"""Trust-region Newton minimizer for the FvK energy under affine constraints.

Each solve minimizes ``E(T y + g)`` over the reduced unknowns ``y``.  Every iteration:

1. assembles the reduced residual ``r = T^T R`` and tangent ``A = T^T K T`` and
   factorizes ``A`` once (:func:`annulus.engine.linalg.factorize`, ``P^T A P = L D L^T``);
2. chooses a step ``p`` inside the trust region ``||p||_S <= radius``, with the
   energy norm ``||p||_S^2 = sum_i |A_ii| p_i^2`` over the unknowns that the membrane
   relaxation (step 3) does not re-solve:

   - ``A`` positive definite: the Newton step ``-A^{-1} r``, shortened to the radius
     if it is longer;
   - ``A`` indefinite (negative pivots in ``D``): the better, by the quadratic model
     ``m(p) = r.p + p.A p / 2``, of the modified Newton step ``-B^{-1} r`` with
     ``B = P L |D| L^T P^T`` (Gill & Murray), the step of length ``radius`` along the
     negative-curvature direction ``z = P L^{-T} e_k`` (``z.A z = d_k < 0``; Moré &
     Sorensen 1979), and their sum, each cut to the radius;

3. minimizes exactly over the membrane unknowns at the trial deflection
   (``problem.relax``), then accepts the trial if the reduction ratio
   ``(E - E_trial) / -m(p)`` exceeds ``eta``, and updates the radius from that ratio
   (Nocedal & Wright 2006, Algorithm 4.1; Conn, Gould & Toint 2000, ch. 6); a step
   whose ratio shows the energy falling faster than the model (or any good step along
   negative curvature) is also tried at 2, 4, 8, ... times its length while the energy
   keeps falling (up to ``max_extrapolation``).  At a positive definite tangent the
   untruncated Newton step is tried first even when the radius is smaller, and kept
   when its ratio exceeds 3/4 (the radius then grows to its length): after a snap the
   radius left by the descent is far below the Newton steps of the new basin, and
   doubling it once per factorization would cost one iteration per doubling.

A saddle or a flat soft mode is therefore left along a negative-curvature direction,
by a step the ratio sizes, within the solve.  The radius starts infinite, so the
common case (a positive definite tangent and full Newton steps) is plain Newton
with one factorization per iteration.  Only a singular ``A`` (a zero pivot) costs
more: then ``A + mu diag|A|`` is factorized with ``mu`` raised by decades.

Convergence is judged in energy units, so it does not depend on how the DOFs
are scaled: the Newton decrement ``lambda^2 = -r . d`` and the
diagonally scaled residual ``rho^2 = sum r_i^2 / A_ii`` must both fall below
``energy_tol * max(|E|, energy_scale)``, at an unmodified factorization with zero
negative pivots.  A converged state therefore has a positive definite reduced
tangent: it is a certified strict local minimum.  Every other exit sets
``converged = False`` with a reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from ..engine.constraints import AffineConstraint
from ..engine.linalg import Factorization, factorize, modified_solve, negative_curvature_direction

#: ``SolveResult.reason`` of a solve stopped by ``NewtonOptions.convex_start``.
INDEFINITE_START = "indefinite tangent at a non-stationary start"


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
        Iterations (assemblies and factorizations of the tangent) before giving up.
    max_shifts : int
        Shift increases for a singular tangent before giving up.
    eta : float
        Smallest reduction ratio at which a trial step is accepted.
    min_radius : float
        Trust radius, relative to ``sqrt(max(|E|, energy_scale))``, below which the solve
        gives up.
    extrapolate : float
        Reduction ratio above which an accepted step is tried at 2, 4, 8, ... times its
        length (energy evaluations only) while the energy falls, keeping the lowest.
    max_extrapolation : float
        Largest multiple of a step tried by the extrapolation.
    convex_start : bool
        Stop after the first factorization, with reason :data:`INDEFINITE_START`, when
        the start is not stationary and its tangent is indefinite: the start is then not
        in the basin of a minimum (e.g. a load-step prediction that overshot), and
        :func:`annulus.solve.continuation.follow` prefers a shorter step to the descent.
    relax : bool
        Minimize over the membrane unknowns at every trial (``problem.relax``).
    """

    energy_tol: float = 1e-10
    energy_scale: float = 0.0
    max_iterations: int = 30
    max_shifts: int = 12
    eta: float = 1e-4
    min_radius: float = 1e-10
    extrapolate: float = 1.1
    max_extrapolation: float = 64.0
    relax: bool = True
    convex_start: bool = False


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
        Iterations (assemblies of the tangent) taken.
    factorizations : int
        Factorizations of the reduced tangent (or of its shifted form) computed.
    reason : str
        Why the solve stopped.
    energy_history, residual_history : list of float
        Energy and scaled residual ``rho^2`` at each iterate.
    decrement_history : list of float
        Newton decrement ``lambda^2`` at each iterate with a positive definite tangent.
    radius_history : list of float
        Trust radius of each trial step (``inf`` until a step is rejected or a
        negative-curvature step is needed).
    negative_curvature_steps : int
        Accepted steps taken where the tangent was indefinite.
    saddles : int
        Iterates that were stationary (``rho^2`` within the tolerance) with an indefinite
        tangent, i.e. saddles, each left along negative curvature.
    timing : dict
        Wall seconds spent in ``assembly`` and ``solve``.
    negative_eigenvalues : int
        Negative eigenvalues of the reduced tangent at the last factorized iterate (the
        inertia of its factorization): 0 at a converged state, which is therefore a
        certified local minimum; -1 if that tangent is singular.
    factor, factor_x : Factorization, ndarray
        At convergence, the (positive definite) factorization of the last
        iteration and the state it was computed at, for reuse by a predictor.
    """

    x: np.ndarray
    converged: bool
    iterations: int
    reason: str
    factorizations: int = 0
    energy_history: list[float] = field(default_factory=list)
    residual_history: list[float] = field(default_factory=list)
    decrement_history: list[float] = field(default_factory=list)
    radius_history: list[float] = field(default_factory=list)
    negative_curvature_steps: int = 0
    saddles: int = 0
    timing: dict[str, float] = field(default_factory=lambda: {"assembly": 0.0, "solve": 0.0})
    negative_eigenvalues: int = -1
    factor: Factorization | None = field(default=None, repr=False)
    factor_x: np.ndarray | None = field(default=None, repr=False)

    @property
    def energy(self) -> float:
        """Energy of the final state (J)."""
        return self.energy_history[-1] if self.energy_history else float("nan")


def _factorize(A: sp.csr_matrix, diag: np.ndarray, options: NewtonOptions
               ) -> tuple[Factorization | None, float, int]:
    """Factorize ``A`` with its inertia; a singular ``A`` is shifted by ``mu diag|A|``.

    Returns the factorization (None when every shift failed), the shift used and the
    number of factorizations computed.
    """
    factor = factorize(A)
    if factor is not None:
        return factor, 0.0, 1
    D = sp.diags(diag)
    mu = 1e-10
    for attempt in range(options.max_shifts):
        factor = factorize(A + mu * D)
        if factor is not None:
            return factor, mu, attempt + 2
        mu *= 10.0
    return None, mu, options.max_shifts + 1


def _truncated(p: np.ndarray, weights: np.ndarray, radius: float) -> np.ndarray:
    length = float(np.sqrt(p @ (weights * p)))
    return p * (radius / length) if length > radius else p


def _model(A: sp.csr_matrix, r: np.ndarray, p: np.ndarray) -> float:
    """Decrease ``-m(p) = -(r.p + p.A p / 2)`` predicted by the quadratic model."""
    return float(-(r @ p) - 0.5 * p @ (A @ p))


def _curvature_directions(r, factor, weights, norm):
    """Modified Newton step ``-B^{-1} r`` and unit (``||z||_S = 1``) descent-signed ``z``."""
    d = modified_solve(factor, -r, floor=1e-8 * weights.max())
    z = negative_curvature_direction(factor, weights)
    z /= np.sqrt(z @ (norm * z))
    return d, (-z if r @ z > 0.0 else z)


def _negative_curvature_step(A, r, directions, weights, radius):
    """The best step by the model among the modified Newton step, ``radius z`` and their sum."""
    d, z = directions
    d = _truncated(d, weights, radius)
    candidates = (d, radius * z, _truncated(d + radius * z, weights, radius))
    return max(candidates, key=lambda p: _model(A, r, p))


def relaxed_state(problem: EnergyProblem, constraint: AffineConstraint, y: np.ndarray,
                  relax: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """Reduced unknowns ``y`` after ``problem.relax`` (if ``relax``), the state and its energy.

    ``y`` itself is left unchanged.  Every trial of :func:`minimize` and of the dynamic
    time steps (:mod:`annulus.solve.dynamics`) is evaluated here.
    """
    y = np.array(y, dtype=float)
    if relax:
        columns, eta = problem.relax(constraint.expand(y), constraint)
        y[columns] += eta
    x = constraint.expand(y)
    return y, x, problem.energy(x)


def _trial(problem, constraint, y, p, relax):
    """The trial ``y + p`` (membrane-relaxed), its full state and its energy."""
    return relaxed_state(problem, constraint, y + p, relax)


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
        Supplies ``energy(x)``, ``linearize(x) -> (R, K)`` and ``relax``.
    x0 : ndarray
        Starting state; it is projected onto the constraint first.
    constraint : AffineConstraint
        Boundary conditions and ties.
    options : NewtonOptions, optional
        Tolerances and limits.

    Returns
    -------
    SolveResult
        Final state and histories; ``converged`` is False on any failure.  The energy
        never rises above that of the projected start.
    """
    options = options or NewtonOptions()
    y = constraint.restrict(np.asarray(x0, dtype=float))
    x = constraint.expand(y)
    result = SolveResult(x=x, converged=False, iterations=0, reason="")
    energy = problem.energy(x)
    radius = np.inf
    # The relaxation re-solves the membrane unknowns after every trial, so the trust
    # region bounds only the others: it is a trust region for the reduced energy
    # min_u E(u, w), whose Hessian (the Schur complement of the positive definite
    # membrane block) has the same inertia as A.
    relaxed = problem.relax(x, constraint)[0] if options.relax else np.array([], dtype=int)
    for _ in range(options.max_iterations):
        tic = time.perf_counter()
        R, K = problem.linearize(x)
        r, A = constraint.reduce(R), constraint.reduce_matrix(K)
        result.timing["assembly"] += time.perf_counter() - tic
        result.iterations += 1
        result.energy_history.append(energy)
        if not (np.isfinite(energy) and np.all(np.isfinite(r))):
            result.reason = "non-finite energy or residual"
            return result
        diag = np.abs(A.diagonal())
        weights = np.where(diag > 0.0, diag, 1.0)
        rho2 = float(np.sum(r**2 / weights))
        norm = weights.copy()
        norm[relaxed] = 0.0
        result.residual_history.append(rho2)
        unit = max(abs(energy), options.energy_scale)
        tolerance = options.energy_tol * unit
        round_off = 1e3 * np.finfo(float).eps * unit
        tic = time.perf_counter()
        factor, mu, count = _factorize(A, weights, options)
        result.factorizations += count
        if factor is None:
            result.timing["solve"] += time.perf_counter() - tic
            result.reason = ("singular tangent: a rigid or mechanism mode is not "
                             "constrained (no shift made it factorizable)")
            return result
        if mu and rho2 <= tolerance:
            result.timing["solve"] += time.perf_counter() - tic
            result.reason = ("singular tangent at a stationary point: a rigid or mechanism "
                             "mode is not constrained")
            return result
        indefinite = factor.negative_pivots > 0
        result.saddles += indefinite and rho2 <= tolerance
        result.negative_eigenvalues = -1 if mu else factor.negative_pivots
        if options.convex_start and indefinite and rho2 > tolerance and result.iterations == 1:
            result.timing["solve"] += time.perf_counter() - tic
            result.reason = INDEFINITE_START
            return result
        newton = None if indefinite else factor.solve(-r)
        if indefinite:
            directions = _curvature_directions(r, factor, weights, norm)
            if not np.isfinite(radius):
                # The first radius: the modified Newton step's length, or a small fraction
                # of the energy's own scale at a stationary saddle, where that step vanishes
                # (a unit energy norm when no scale is known).
                length = float(np.sqrt(directions[0] @ (norm * directions[0])))
                radius = max(length, 1e-3 * (np.sqrt(unit) if unit > 0.0 else 1.0))
        result.timing["solve"] += time.perf_counter() - tic
        if newton is not None:
            decrement = float(-(r @ newton))
            result.decrement_history.append(decrement)
            if mu == 0.0 and decrement <= tolerance and rho2 <= tolerance:
                # The converged pure Newton step is taken too: it costs nothing more and
                # squares the remaining error.
                x_new = constraint.expand(y + newton)
                energy_new = problem.energy(x_new)
                result.factor, result.factor_x = factor, x
                if np.isfinite(energy_new) and energy_new <= energy + tolerance:
                    x, energy = x_new, energy_new
                result.x, result.converged, result.reason = x, True, "converged"
                result.energy_history.append(energy)
                return result
        # Trials at this factorization, the radius shrinking until one is accepted.
        untruncated = newton is not None and np.isfinite(radius)
        while True:
            result.radius_history.append(radius)
            if indefinite:
                p = _negative_curvature_step(A, r, directions, norm, radius)
            elif untruncated:
                p = newton
            else:
                p = _truncated(newton, norm, radius)
            decrease = _model(A, r, p)
            y_trial, x_trial, energy_trial = _trial(problem, constraint, y, p, options.relax)
            actual = energy - energy_trial
            if not np.isfinite(energy_trial):
                ratio = -1.0
            elif decrease <= round_off:
                # Below round-off the energy cannot rank the trial: accept it unless it rises.
                ratio = 1.0 if actual >= -round_off else -1.0
            else:
                ratio = actual / decrease
            length = float(np.sqrt(p @ (norm * p)))
            if untruncated:
                untruncated = False
                if not ratio > 0.75:
                    continue
                radius = max(radius, length)
            elif ratio < 0.25:
                radius = 0.25 * length
            elif ratio > 0.75 and length >= 0.99 * radius:
                radius = 2.0 * radius
            if ratio > options.eta:
                if ratio > options.extrapolate or (indefinite and ratio > 0.75):
                    # The energy falls faster than the model says (a softening valley, as
                    # near a fold), or along negative curvature, where the model has no
                    # minimum: try multiples of the step before refactorizing.
                    k = 2.0
                    while k <= options.max_extrapolation:
                        longer = _trial(problem, constraint, y, k * p, options.relax)
                        if not longer[2] < energy_trial:
                            break
                        y_trial, x_trial, energy_trial = longer
                        radius = max(radius, k * length)
                        k *= 2.0
                y, x, energy = y_trial, x_trial, energy_trial
                result.x = x
                result.negative_curvature_steps += indefinite
                break
            if radius < options.min_radius * np.sqrt(unit):
                result.x = x
                result.energy_history.append(energy)
                result.reason = (f"trust region collapsed (radius {radius:.3g}) with "
                                 f"{factor.negative_pivots} negative tangent eigenvalues")
                return result
    result.x = x
    result.energy_history.append(energy)
    result.reason = f"no convergence in {options.max_iterations} iterations"
    return result
