"""Trust-region Newton minimizer for the FvK energy under affine constraints.

:func:`minimize` minimizes ``E(T y + g)`` over the reduced unknowns ``y`` by the
trust-region method of Nocedal & Wright (2006, Algorithm 4.1; Conn, Gould & Toint 2000,
ch. 6), with the step measured in the energy norm ``||p||_S^2 = sum_i |A_ii| p_i^2`` and
an exact minimization over the membrane unknowns after every trial.  In the code's names:

    Given the start y_0 and the radius Delta = inf:
    for k = 0, 1, ..., max_iterations - 1:
      1. Linearize.  Assemble the reduced residual r = T^T R and tangent A = T^T K T at
         y_k.  If a positive definite factorization F of a nearby tangent is held (the
         ``preconditioner`` passed in, or this solve's last one), solve A p = -r by
         conjugate gradients preconditioned by F (:func:`inexact_model`,
         :mod:`annulus.solve.krylov`) -- unless rho^2 (step 2) is within the tolerance,
         where the test may pass: if they reach the relative residual sqrt(energy_tol)
         within krylov_iterations without meeting negative curvature, p is the Newton
         step; go to 3.
         Otherwise factorize A once with its inertia, P^T A P = L D L^T
         (:func:`annulus.engine.linalg.factorize`), and hold it if positive definite; a
         singular A is shifted to A + mu diag|A|, mu = 1e-10, 1e-9, ... (``_factorize``).
         Stop, not converged, if no shift helps, if A is singular at a stationary point,
         or (``convex_start``) if the first A is indefinite at a non-stationary start.
      2. Test (:class:`Tolerance`).  If A is factorized, positive definite and unshifted
         and both the Newton decrement lambda^2 = -r.A^{-1} r and the scaled residual
         rho^2 = sum_i r_i^2 / |A_ii| are at most energy_tol max(|E|, energy_scale):
         take the Newton step (unless it raises E by more than that), stop: converged.
      3. Step (:func:`choose_step`).  A positive definite: the Newton step -A^{-1} r, cut
         to the radius -- except that the first trial at a finite radius is the full
         Newton step.  A indefinite: the best by the model m(p) = r.p + p.A p / 2 of the
         modified Newton step -B^{-1} r, B = P L |D| L^T P^T (Gill & Murray), cut to the
         radius; Delta z along the unit negative-curvature direction z = P L^{-T} e_k
         (z.A z = d_k < 0, Moré & Sorensen 1979); and their sum, cut to the radius.
         The first radius at an indefinite A is the modified Newton step's length (at
         least 1e-3 sqrt(unit), to leave a stationary saddle).
      4. Trial.  y+ = relax(y_k + p) (``problem.relax``), and the reduction ratio
         ratio = (E(y_k) - E(y+)) / -m(p) (:func:`reduction_ratio`).
      5. Radius (:func:`update_radius`).  ratio < 1/4: Delta = ||p||_S / 4;
         ratio > 3/4 with ||p||_S at the radius: Delta = 2 Delta.  The full Newton step
         of step 3 leaves Delta unchanged, or raises it to ||p||_S when ratio > 3/4.
      6. Accept if ratio > eta (ratio > 3/4 for the full Newton step).  An accepted step
         with ratio > ``extrapolate``, or with ratio > 3/4 at an indefinite A, is tried at
         2, 4, 8, ... times its length while the energy falls (:func:`extrapolate`);
         y_{k+1} is the lowest trial and Delta grows to its length.  Go to 1.
         Rejected: after the full Newton step, go to 3 for the step cut to the radius;
         otherwise stop if Delta < min_radius sqrt(unit) (the trust region collapsed),
         else go to 3 with the same factorization.
    Stop: no convergence in max_iterations.

Why these choices.  The radius starts infinite, so the common case (a positive definite
tangent and full Newton steps) is plain Newton.  Along a path of load steps the held
factorization is the last step's certificate, so many iterations cost a few solves with
its factors instead of a factorization (inexact Newton, Nocedal & Wright 2006, sec. 7.1);
the factorization that certifies a converged state is never skipped.
A saddle or a flat soft mode is left along a negative-curvature direction, by a step the
ratio sizes, within the solve.  The full Newton step of step 3 is tried because after a
snap the radius left by the descent is far below the Newton steps of the new basin, and
doubling it once per factorization would cost an iteration per doubling.  The
extrapolation follows a softening valley (the energy falling faster than the model, as
near a fold) and negative curvature, where the model has no minimum, with energy
evaluations only.  The relaxation re-solves the membrane unknowns after every trial, so
the norm ``||.||_S`` leaves them out: it is a trust region for the reduced energy
``min_u E(u, w)``, whose Hessian (the Schur complement of the positive definite membrane
block) has the inertia of ``A``.

Convergence is judged in energy units, so it does not depend on how the DOFs are
scaled, and only at an unshifted factorization with no negative pivot: a converged
state has a positive definite reduced tangent, so it is a certified strict local
minimum.  Every other exit sets ``converged = False`` with a reason.  The same test
(:class:`Tolerance`) ends the time steps of :func:`annulus.solve.dynamics.solve_step`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import partial
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from ..engine.constraints import AffineConstraint
from ..engine.linalg import Factorization, factorize, modified_solve, negative_curvature_direction
from .krylov import preconditioned_cg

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
    krylov_iterations : int
        Conjugate-gradient iterations allowed on a held positive definite factorization
        before the tangent is factorized anew (step 1 of the algorithm); 0 factorizes at
        every iteration (the default).  Each costs a product with the tangent and a solve
        with the held factors: 1/30 to 1/40 of a SuperLU factorization on the FvK sector at
        the 1 % mesh (13k unknowns), 1/65 on the full annulus (318k).  Whether they pay
        depends on how many a step needs (docs/performance.md).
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
    krylov_iterations: int = 0

    def __post_init__(self) -> None:
        if not 0.0 <= self.eta < 0.25:
            # Below 1/4 every rejected step shrinks the radius (step 5 of the algorithm).
            raise ValueError(f"eta must be in [0, 1/4), got {self.eta}")
        if self.krylov_iterations < 0:
            raise ValueError(f"krylov_iterations must be >= 0, got {self.krylov_iterations}")

    @property
    def krylov_tol(self) -> float:
        """Relative residual of an inexact Newton step: ``sqrt(energy_tol)``.

        A step that solves ``A p = -r`` to relative residual ``tau`` leaves a Newton
        decrement of about ``tau^2 lambda^2`` (plus the quadratic term of Newton's
        method), so from ``lambda^2 <= |E|`` one such step meets the convergence test
        when ``tau^2 <= energy_tol``.
        """
        return float(np.sqrt(self.energy_tol))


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
    krylov_iterations : int
        Conjugate-gradient iterations on held factorizations (step 1 of the algorithm).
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
    krylov_iterations: int = 0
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




#: Reduction ratio above which a step counts as good (Nocedal & Wright's 3/4): the radius
#: may grow, the full Newton step is kept, a negative-curvature step is extrapolated.
GOOD_RATIO = 0.75
#: Reduction ratio below which the radius shrinks to a quarter of the step.
POOR_RATIO = 0.25
#: Energies of one state closer than this fraction of the energy's unit cannot be ranked:
#: the energy is a sum over 1e4-1e6 elements, whose round-off grows like ``sqrt(n) eps``.
ROUND_OFF = 1e3 * np.finfo(float).eps


@dataclass(frozen=True)
class Tolerance:
    """The convergence test and the round-off of one iterate, in energy units.

    Attributes
    ----------
    unit : float
        ``max(|E|, energy_scale)``, the energy the tolerances are relative to.
    stationary : float
        ``energy_tol * unit``: the bound on the Newton decrement and the scaled residual.
    round_off : float
        ``ROUND_OFF * unit``: energy changes below it are round-off.
    """

    unit: float
    stationary: float
    round_off: float

    @classmethod
    def at(cls, energy: float, options: NewtonOptions) -> Tolerance:
        """The tolerances at an iterate of energy ``energy``."""
        unit = max(abs(energy), options.energy_scale)
        return cls(unit, options.energy_tol * unit, ROUND_OFF * unit)

    def converged(self, decrement: float, rho2: float) -> bool:
        """True when the Newton decrement ``lambda^2`` and the scaled residual ``rho^2`` of a
        positive definite tangent are both within ``stationary``."""
        return decrement <= self.stationary and rho2 <= self.stationary

    def keeps_final_step(self, energy_new: float, energy: float) -> bool:
        """True when the converged Newton step (to ``energy_new``) raises the energy by at
        most the tolerance, so it is taken: it squares the remaining error."""
        return bool(np.isfinite(energy_new) and energy_new <= energy + self.stationary)


def scaled_weights(A: sp.spmatrix) -> np.ndarray:
    """``|A_ii|`` (1 where it is 0): the weights of the scaled residual and the energy norm."""
    diag = np.abs(A.diagonal())
    return np.where(diag > 0.0, diag, 1.0)


@contextmanager
def _timed(timing: dict[str, float], part: str) -> Iterator[None]:
    """Add the wall time of the block to ``timing[part]`` (also when it returns early)."""
    tic = time.perf_counter()
    try:
        yield
    finally:
        timing[part] += time.perf_counter() - tic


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


@dataclass
class QuadraticModel:
    """The model ``m(p) = r.p + p.A p / 2`` at an iterate and the steps of its factorization.

    Attributes
    ----------
    r, A : ndarray, sparse matrix
        Reduced residual and tangent.
    norm : ndarray
        Weights of the energy norm ``||p||_S^2 = sum norm_i p_i^2`` (0 on the unknowns
        the membrane relaxation re-solves).
    newton : ndarray or None
        The Newton step ``-A^{-1} r`` of a positive definite ``A``; None if indefinite.
    modified, curvature : ndarray or None
        Of an indefinite ``A``: the modified Newton step ``-B^{-1} r`` and the unit
        (``||z||_S = 1``) negative-curvature direction ``z``, signed so that ``r.z <= 0``.
    factor : Factorization or None
        The factorization of ``A`` (or of its shifted form) the steps come from; None for
        an inexact Newton step from a held factorization (:func:`inexact_model`).
    shift : float
        The shift ``mu`` of a singular ``A``'s factorization (0 when unshifted).
    """

    r: np.ndarray
    A: sp.spmatrix
    norm: np.ndarray
    newton: np.ndarray | None = None
    modified: np.ndarray | None = None
    curvature: np.ndarray | None = None
    factor: Factorization | None = None
    shift: float = 0.0

    @classmethod
    def at(cls, r: np.ndarray, A: sp.spmatrix, factor: Factorization, weights: np.ndarray,
           norm: np.ndarray, shift: float = 0.0) -> QuadraticModel:
        """The model with the Newton step, or the two indefinite directions, of ``factor``."""
        if not factor.negative_pivots:
            return cls(r, A, norm, newton=factor.solve(-r), factor=factor, shift=shift)
        modified = modified_solve(factor, -r, floor=1e-8 * weights.max())
        z = negative_curvature_direction(factor, weights)
        z /= np.sqrt(z @ (norm * z))
        return cls(r, A, norm, modified=modified, curvature=-z if r @ z > 0.0 else z,
                   factor=factor, shift=shift)

    @property
    def certified(self) -> bool:
        """True when the steps come from a factorization of ``A`` itself (inertia known)."""
        return self.factor is not None

    @property
    def indefinite(self) -> bool:
        """True when the tangent has a negative eigenvalue."""
        return self.newton is None

    def decrease(self, p: np.ndarray) -> float:
        """The decrease ``-m(p)`` the model predicts for the step ``p``."""
        return float(-(self.r @ p) - 0.5 * p @ (self.A @ p))

    def length(self, p: np.ndarray) -> float:
        """The energy norm ``||p||_S``."""
        return float(np.sqrt(p @ (self.norm * p)))

    def truncated(self, p: np.ndarray, radius: float) -> np.ndarray:
        """``p`` shortened to ``||p||_S = radius`` if it is longer."""
        length = self.length(p)
        return p * (radius / length) if length > radius else p


def inexact_model(r: np.ndarray, A: sp.spmatrix, held: Factorization | None, norm: np.ndarray,
                  tolerance: Tolerance, rho2: float, options: NewtonOptions,
                  result: SolveResult) -> QuadraticModel | None:
    """The model with an inexact Newton step ``A p = -r`` by CG preconditioned with ``held``.

    None -- factorize ``A`` instead -- when no factorization is held, when the scaled
    residual ``rho2`` is within the tolerance (the iterate may pass the convergence test,
    which only a factorization of ``A`` itself can certify), and when CG meets negative
    curvature or does not reach ``options.krylov_tol`` in ``options.krylov_iterations``.
    """
    if held is None or rho2 <= tolerance.stationary:
        return None
    solve = preconditioned_cg(A, -r, held.solve, options.krylov_tol, options.krylov_iterations)
    result.krylov_iterations += solve.iterations
    return QuadraticModel(r, A, norm, newton=solve.x) if solve.converged else None


def factorized_model(r: np.ndarray, A: sp.spmatrix, weights: np.ndarray, norm: np.ndarray,
                     rho2: float, tolerance: Tolerance, options: NewtonOptions,
                     result: SolveResult) -> tuple[QuadraticModel | None, str]:
    """The model of ``A``'s own factorization (shifted if singular), or why the solve stops.

    Counts the factorizations, saddles and the inertia into ``result``.
    """
    factor, mu, count = _factorize(A, weights, options)
    result.factorizations += count
    if reason := _refusal(factor, mu, rho2, tolerance, options, result.iterations == 1):
        return None, reason
    result.saddles += factor.negative_pivots > 0 and rho2 <= tolerance.stationary
    result.negative_eigenvalues = -1 if mu else factor.negative_pivots
    return QuadraticModel.at(r, A, factor, weights, norm, mu), ""


def first_radius(model: QuadraticModel, unit: float) -> float:
    """The radius of the first indefinite iteration: the modified Newton step's length, or
    ``1e-3 sqrt(unit)`` at a stationary saddle, where that step vanishes (a unit energy
    norm when no energy scale is known)."""
    return max(model.length(model.modified), 1e-3 * (np.sqrt(unit) if unit > 0.0 else 1.0))


def choose_step(model: QuadraticModel, radius: float, full_newton: bool = False) -> np.ndarray:
    """The trial step of step 3 within ``radius`` (the full Newton step if ``full_newton``).

    At an indefinite tangent: the best by the model of the modified Newton step cut to the
    radius, ``radius z`` and their sum cut to the radius.
    """
    if not model.indefinite:
        return model.newton if full_newton else model.truncated(model.newton, radius)
    d = model.truncated(model.modified, radius)
    candidates = (d, radius * model.curvature, model.truncated(d + radius * model.curvature,
                                                               radius))
    return max(candidates, key=model.decrease)


def reduction_ratio(energy: float, energy_trial: float, predicted: float,
                    round_off: float) -> float:
    """The actual decrease ``energy - energy_trial`` over the ``predicted`` one; -1 for a
    non-finite trial.

    Below round-off the energy cannot rank a trial: then the ratio is 1 unless the energy
    rose by more than the round-off.
    """
    actual = energy - energy_trial
    if not np.isfinite(energy_trial):
        return -1.0
    if predicted <= round_off:
        return 1.0 if actual >= -round_off else -1.0
    return actual / predicted


def update_radius(radius: float, ratio: float, length: float, full_newton: bool = False) -> float:
    """The radius after a trial of energy-norm ``length`` with reduction ratio ``ratio``.

    ``ratio < 1/4``: a quarter of the step; ``ratio > 3/4`` with the step at the radius:
    twice the radius; otherwise unchanged.  After the full Newton step: its length when
    ``ratio > 3/4`` (if larger), otherwise unchanged.
    """
    if full_newton:
        return max(radius, length) if ratio > GOOD_RATIO else radius
    if ratio < POOR_RATIO:
        return POOR_RATIO * length
    if ratio > GOOD_RATIO and length >= 0.99 * radius:
        return 2.0 * radius
    return radius


Trial = tuple[np.ndarray, np.ndarray, float]


def extrapolate(evaluate: Callable[[np.ndarray], Trial], p: np.ndarray, trial: Trial,
                radius: float, length: float, limit: float) -> tuple[Trial, float]:
    """Try ``2 p, 4 p, ...`` up to ``limit p`` while the energy keeps falling.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(q) -> (y, x, energy)`` of the trial ``y_k + q``.
    p, trial : ndarray, tuple
        The accepted step and its trial.
    radius, length : float
        The radius and ``||p||_S``.
    limit : float
        Largest multiple of ``p`` tried.

    Returns
    -------
    tuple
        The lowest trial and the radius, raised to the length of the step that reached it.
    """
    k = 2.0
    while k <= limit:
        longer = evaluate(k * p)
        if not longer[2] < trial[2]:
            break
        trial, radius = longer, max(radius, k * length)
        k *= 2.0
    return trial, radius


def relaxed_state(problem: EnergyProblem, constraint: AffineConstraint, y: np.ndarray,
                  relax: bool) -> Trial:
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


def _trial(problem: EnergyProblem, constraint: AffineConstraint, y: np.ndarray, relax: bool,
           p: np.ndarray) -> Trial:
    """The trial ``y + p`` of an iterate ``y``: :func:`relaxed_state`."""
    return relaxed_state(problem, constraint, y + p, relax)


def _refusal(factor: Factorization | None, mu: float, rho2: float, tolerance: Tolerance,
             options: NewtonOptions, first: bool) -> str:
    """Why the solve cannot go on from this factorization ("" when it can)."""
    if factor is None:
        return ("singular tangent: a rigid or mechanism mode is not constrained (no shift "
                "made it factorizable)")
    if mu and rho2 <= tolerance.stationary:
        return ("singular tangent at a stationary point: a rigid or mechanism mode is not "
                "constrained")
    if options.convex_start and first and factor.negative_pivots and rho2 > tolerance.stationary:
        return INDEFINITE_START
    return ""


def _stop(result: SolveResult, x: np.ndarray, energy: float, reason: str) -> SolveResult:
    """End an unconverged solve at ``x`` (the energy is recorded once more, as final)."""
    result.x, result.reason = x, reason
    result.energy_history.append(energy)
    return result


def minimize(
    problem: EnergyProblem,
    x0: np.ndarray,
    constraint: AffineConstraint,
    options: NewtonOptions | None = None,
    preconditioner: Factorization | None = None,
) -> SolveResult:
    """Minimize ``problem.energy`` over ``x = T y + g`` starting from ``x0``.

    The steps are those of the module's algorithm, numbered as there.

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
    preconditioner : Factorization, optional
        A positive definite factorization of a nearby reduced tangent (e.g. the previous
        load step's ``SolveResult.factor``) to precondition the inexact Newton steps of
        step 1 until the first fresh one replaces it.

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
    energy, radius = problem.energy(x), np.inf
    membrane = np.zeros(y.size, dtype=bool)
    if options.relax:
        membrane[problem.relax(x, constraint)[0]] = True
    held = preconditioner if options.krylov_iterations else None
    for _ in range(options.max_iterations):
        # 1. Linearize; an inexact Newton step from the held factorization, or factorize.
        with _timed(result.timing, "assembly"):
            R, K = problem.linearize(x)
            r, A = constraint.reduce(R), constraint.reduce_matrix(K)
        result.iterations += 1
        result.energy_history.append(energy)
        if not (np.isfinite(energy) and np.all(np.isfinite(r))):
            result.reason = "non-finite energy or residual"
            return result
        weights = scaled_weights(A)
        rho2, tolerance = float(np.sum(r**2 / weights)), Tolerance.at(energy, options)
        result.residual_history.append(rho2)
        norm = np.where(membrane, 0.0, weights)
        with _timed(result.timing, "solve"):
            model = inexact_model(r, A, held, norm, tolerance, rho2, options, result)
            if model is None:
                model, reason = factorized_model(r, A, weights, norm, rho2, tolerance, options,
                                                 result)
                if reason:
                    result.reason = reason
                    return result
                held = held if model.indefinite else model.factor
        # 2. Convergence test, at a factorized positive definite unshifted tangent.
        if not model.indefinite:
            result.decrement_history.append(decrement := float(-(r @ model.newton)))
            if model.certified and not model.shift and tolerance.converged(decrement, rho2):
                result.factor, result.factor_x = model.factor, x
                final = _trial(problem, constraint, y, False, model.newton)
                if tolerance.keeps_final_step(final[2], energy):
                    _, x, energy = final
                result.x, result.converged, result.reason = x, True, "converged"
                result.energy_history.append(energy)
                return result
        elif not np.isfinite(radius):
            radius = first_radius(model, tolerance.unit)
        # 3.-6. Trials at this factorization until one is accepted.
        evaluate = partial(_trial, problem, constraint, y, options.relax)
        full_newton = not model.indefinite and np.isfinite(radius)
        while True:
            result.radius_history.append(radius)
            p = choose_step(model, radius, full_newton)
            trial = evaluate(p)
            ratio = reduction_ratio(energy, trial[2], model.decrease(p), tolerance.round_off)
            radius = update_radius(radius, ratio, length := model.length(p), full_newton)
            if ratio > (GOOD_RATIO if full_newton else options.eta):
                break
            if not full_newton and radius < options.min_radius * np.sqrt(tolerance.unit):
                inertia = (f"{model.factor.negative_pivots} negative tangent eigenvalues"
                           if model.certified else "an inexact Newton step")
                return _stop(result, x, energy,
                             f"trust region collapsed (radius {radius:.3g}) with {inertia}")
            full_newton = False
        if ratio > options.extrapolate or (model.indefinite and ratio > GOOD_RATIO):
            trial, radius = extrapolate(evaluate, p, trial, radius, length,
                                        options.max_extrapolation)
        y, x, energy = trial
        result.x = x
        result.negative_curvature_steps += model.indefinite
    return _stop(result, x, energy, f"no convergence in {options.max_iterations} iterations")
