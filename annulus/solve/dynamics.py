"""Implicit dynamics as a sequence of minimizations: the incremental potential.

The sheet's equation of motion with mass-proportional (Rayleigh) damping ``c`` is

    M a + c M v + grad E(x) = f_rim,

where ``f_rim`` is the reaction of the prescribed DOFs (it does no work in the free
directions).  An implicit Newmark step from ``(x_n, v_n, a_n)`` over ``h`` writes the
new acceleration and velocity as affine functions of the new position,

    a(x) = (x - x_tilde) / (beta h^2),   v(x) = v_tilde + gamma h a(x),

with the *predictors* ``x_tilde`` and ``v_tilde`` of the scheme.  The equation of motion
at ``t_n + h`` is then the stationarity condition of the incremental potential

    Pi(x) = E(x) + k/2 |x - x_tilde|_M^2 + c v_tilde^T M (x - x_tilde),
    k = 1 / (beta h^2) + c gamma / (beta h),

whose gradient is ``grad E + M a(x) + c M v(x)`` and whose Hessian ``K(x) + k M`` is
positive definite once ``k M`` outweighs the negative curvature of ``E``.  So each step
is one call of :func:`annulus.solve.minimizer.minimize` on an :class:`IncrementalPotential`
(the same ``energy`` / ``linearize`` / ``relax`` interface as the static problem).

Two schemes (:data:`SCHEMES`):

``backward_euler``
    ``x_tilde = x_n + h v_n``, ``v_tilde = v_n``, ``beta = gamma = 1``: first order,
    unconditionally stable and dissipative (it damps a mode of frequency ``omega`` by
    about ``omega^2 h / 2`` per unit time), so numerical noise from the ramp and the
    onset dies out.
``average_acceleration``
    Newmark ``beta = 1/4``, ``gamma = 1/2`` (the trapezoidal rule):
    ``x_tilde = x_n + h v_n + h^2 a_n / 4``, ``v_tilde = v_n + h a_n / 2``.  Second order
    and non-dissipative: for a quadratic energy it conserves ``E + K`` exactly, which the
    energy-balance test uses.

Energy bookkeeping (trapezoidal in time, exact for the average-acceleration scheme on
quadratic energies): with the total force ``r = grad E + M a + c M v`` (zero in the free
directions, the rim reaction on the prescribed ones),

    W_{n+1} = W_n + (r_n + r_{n+1}) . (x_{n+1} - x_n) / 2                 (rim work)
    D_{n+1} = D_n + c (M v_n + M v_{n+1}) . (x_{n+1} - x_n) / 2           (damping)

and ``E + K + D - W`` stays at its initial value up to the scheme's own (numerical)
dissipation, which is reported as ``W - E - K - D`` (minus its initial value).

Each step is solved by :func:`solve_step`, a Newton iteration that keeps one
factorization of the Hessian ``K + k M`` for up to ``reuse`` iterations (modified
Newton): the mass term ``k M``, which dominates the Hessian when ``h`` is small, does
not change within a step, so the stale factorization still contracts the error fast,
and each further iteration costs a residual, a membrane relaxation and a back-solve
instead of an assembly and a factorization.  The factorization is carried into the
next step when that step has the same length (``TimeStepOptions.carry``), since ``k``
is then the same and ``K(x)`` moves only with the motion of one step; it is renewed
when an iteration contracts the residual too little (:data:`CONTRACTION`).  Every
factorization is a Cholesky-type positive-definiteness test
(``factorize(..., inertia=False)``).  A stale factorization's last step does not
square the error as a fresh one does: the states stay within the solver tolerance,
which is far below the scheme's own error (``tests/test_dynamics.py`` measures the
gap against full Newton).

Without error control, time steps are ``h = max_step / 2**k``: a step whose Hessian is not
positive definite
at a factorization (the mass no longer dominates the flat state's unstable growth rate
``s``, which needs ``h s < 1``), or that does not converge, is rejected and retried with
half the step; after an easy step (at most one factorization, at most ``easy_iterations``
iterations) the next one doubles, except within ``cooldown`` steps of a rejection
(doubling straight back into the step that failed wastes a factorization).  Newton
starts from ``x_tilde + beta h^2 a_n``, the new position if the acceleration did not
change, which is one order better than ``x_tilde``.

With error control (``TimeStepOptions.tolerance > 0``) a converged step is also rejected
when its local error estimate (:func:`step_error`, relative to the step's motion) exceeds
the tolerance, and every step's length follows the safety-factor formula
``h_new = h min(GROWTH, SAFETY (tol / eta)^(1/(p+1)))`` for a scheme of order ``p``
(no growth within ``cooldown`` steps of a rejection or after a hard Newton solve); the
halving on an indefinite Hessian or a failed solve stays.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from ..engine.constraints import AffineConstraint
from ..engine.linalg import Factorization, factorize
from .minimizer import (
    EnergyProblem,
    NewtonOptions,
    SolveResult,
    Tolerance,
    relaxed_state,
    scaled_weights,
)


def smooth_step(x: float | np.ndarray) -> float | np.ndarray:
    """The ramp ``s(x) = 10 x^3 - 15 x^4 + 6 x^5`` on [0, 1] (0 before, 1 after).

    ``s(0) = 0``, ``s(1) = 1`` and ``s'``, ``s''`` vanish at both ends (Abaqus' "smooth
    step" amplitude), so the rim starts and stops with zero velocity and acceleration.
    """
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10.0 + x * (-15.0 + 6.0 * x))


def smooth_step_inverse(value: float) -> float:
    """The ``x`` in [0, 1] with ``smooth_step(x) = value`` (bisection; ``s`` is increasing)."""
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"smooth_step takes values in [0, 1], got {value}")
    lo, hi = 0.0, 1.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if smooth_step(mid) < value else (lo, mid)
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class Scheme:
    """An implicit Newmark-type scheme: ``beta``, ``gamma``, whether ``a_n`` enters, its order."""

    name: str
    beta: float
    gamma: float
    uses_acceleration: bool
    order: int

    def predictors(
        self, x: np.ndarray, v: np.ndarray, a: np.ndarray, h: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """``x_tilde`` and ``v_tilde`` of a step of size ``h`` from ``(x, v, a)``."""
        if not self.uses_acceleration:
            return x + h * v, v
        return (x + h * v + h * h * (0.5 - self.beta) * a, v + h * (1.0 - self.gamma) * a)


#: The available schemes, by name (see the module docstring).
SCHEMES = {
    "backward_euler": Scheme("backward_euler", 1.0, 1.0, False, 1),
    "average_acceleration": Scheme("average_acceleration", 0.25, 0.5, True, 2),
}


class ForceProblem(EnergyProblem, Protocol):
    """An energy problem that also gives its gradient alone (``residual``)."""

    def residual(self, x: np.ndarray) -> np.ndarray: ...


class IncrementalPotential:
    """The incremental potential ``Pi`` of one implicit time step of ``problem``.

    Parameters
    ----------
    problem : ForceProblem
        The elastic energy ``E`` (e.g. :class:`annulus.engine.fvk.FvKProblem`).
    mass : sparse matrix
        Symmetric positive semidefinite mass matrix ``M`` (kg).
    scheme : Scheme
        One of :data:`SCHEMES`.
    damping : float
        Mass-proportional damping rate ``c`` (1/s), >= 0.

    Notes
    -----
    :meth:`start` sets the step (``x_n``, ``v_n``, ``a_n``, ``h``); the object is then an
    energy problem for :func:`annulus.solve.minimizer.minimize`.  Where the mass acts on
    none of the unknowns that ``problem.relax`` relaxes (a massless membrane), ``Pi`` differs
    from ``E`` there by a constant and the problem's relaxation is used as is; otherwise the
    relaxation is recomputed with the block ``T_c^T (K + k M) T_c`` of ``Pi``'s Hessian.
    """

    def __init__(self, problem: ForceProblem, mass: sp.spmatrix, scheme: Scheme,
                 damping: float) -> None:
        if damping < 0.0:
            raise ValueError(f"damping must be >= 0 (1/s), got {damping}")
        self.problem = problem
        self.mass = sp.csr_matrix(mass)
        self.scheme = scheme
        self.damping = float(damping)
        self._massive_rows = np.flatnonzero(np.diff(self.mass.indptr))
        self.x_tilde = self.v_tilde = None
        self.h = self.k = float("nan")

    def start(self, x: np.ndarray, v: np.ndarray, a: np.ndarray, h: float) -> None:
        """Set up a step of ``h`` seconds from the position, velocity and acceleration."""
        if not h > 0.0:
            raise ValueError(f"time step must be > 0, got {h}")
        s = self.scheme
        self.h = float(h)
        self.x_tilde, self.v_tilde = s.predictors(x, v, a, h)
        self.k = self.stiffness(h)

    def stiffness(self, h: float) -> float:
        """``k = 1 / (beta h^2) + c gamma / (beta h)``, the mass factor of the Hessian (1/s^2)."""
        s = self.scheme
        return 1.0 / (s.beta * h * h) + self.damping * s.gamma / (s.beta * h)

    def hessian(self, x: np.ndarray, h: float) -> sp.csr_matrix:
        """``K(x) + k(h) M``: the Hessian of ``Pi`` at ``x`` for a step of ``h`` seconds."""
        return (self.problem.linearize(x)[1] + self.stiffness(h) * self.mass).tocsr()

    def acceleration(self, x: np.ndarray) -> np.ndarray:
        """``a(x) = (x - x_tilde) / (beta h^2)`` (m/s^2)."""
        return (x - self.x_tilde) / (self.scheme.beta * self.h * self.h)

    def velocity(self, x: np.ndarray) -> np.ndarray:
        """``v(x) = v_tilde + gamma h a(x)`` (m/s)."""
        return self.v_tilde + self.scheme.gamma * self.h * self.acceleration(x)

    def _inertia(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        dx = x - self.x_tilde
        Mdx, Mv = self.mass @ dx, self.mass @ self.v_tilde
        value = 0.5 * self.k * (dx @ Mdx) + self.damping * (Mv @ dx)
        return value, self.k * Mdx + self.damping * Mv

    def energy(self, x: np.ndarray) -> float:
        """``Pi(x) = E(x) + k/2 |x - x_tilde|_M^2 + c v_tilde^T M (x - x_tilde)`` (J)."""
        return self.problem.energy(x) + self._inertia(x)[0]

    def residual(self, x: np.ndarray) -> np.ndarray:
        """``grad Pi = grad E + M a(x) + c M v(x)``: the total force, zero in free directions."""
        return self.problem.residual(x) + self._inertia(x)[1]

    def linearize(self, x: np.ndarray) -> tuple[np.ndarray, sp.csr_matrix]:
        """Gradient and Hessian ``K(x) + k M`` of ``Pi`` at ``x``."""
        R, K = self.problem.linearize(x)
        return R + self._inertia(x)[1], (K + self.k * self.mass).tocsr()

    def relax(self, x: np.ndarray, constraint: AffineConstraint) -> tuple[np.ndarray, np.ndarray]:
        """Exact minimization of ``Pi`` over the unknowns ``problem.relax`` acts on."""
        columns, eta = self.problem.relax(x, constraint)
        T_c = constraint.T[:, columns]
        if T_c[self._massive_rows].nnz == 0:
            return columns, eta
        # Pi is quadratic in these unknowns (E is, by the relax contract): one exact solve.
        R, K = self.linearize(x)
        factor = factorize((T_c.T @ K @ T_c).tocsc(), inertia=False)
        if factor is None:
            return columns, np.zeros(columns.size)
        return columns, factor.solve(-(T_c.T @ R))


@dataclass(frozen=True)
class TimeStepOptions:
    """Time-step control of :func:`integrate`.

    Parameters
    ----------
    first_step, max_step, min_step : float
        First, largest and smallest time step (s).  Without error control
        (``tolerance = 0``) steps are ``max_step / 2**k``.
    easy_iterations : int
        Newton iterations at or below which (with a single factorization) the next step
        may grow.
    max_iterations : int
        Newton iterations of one step before it is rejected and halved.
    cooldown : int
        Accepted steps after a rejection before the step may grow again.
    reuse : int
        Newton iterations of one step that share one factorization (:func:`solve_step`);
        1 is full Newton, a factorization per iteration.
    carry : bool
        Carry the factorization into the next step when that step has the same length
        (the Hessian ``K + k M`` then differs only through ``K(x)``); False factorizes
        at the first iteration of every step.
    tolerance : float
        Error control: largest accepted local error estimate ``eta`` of a step
        (:func:`step_error`); 0 (default) turns it off, leaving only the halving on an
        indefinite Hessian or a failed Newton solve and the doubling after easy steps.
    error_floor : float
        Absolute part of ``eta``'s denominator, in the mass norm (sqrt(kg) m): steps whose
        motion is far below it (the sheet at rest, the flat state before the onset) are
        held to ``tolerance * error_floor`` instead of a fraction of their own motion.
    """

    first_step: float = 0.01
    max_step: float = 0.2
    min_step: float = 1e-6
    easy_iterations: int = 6
    max_iterations: int = 25
    cooldown: int = 4
    reuse: int = 8
    carry: bool = True
    tolerance: float = 0.0
    error_floor: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 < self.min_step <= self.first_step <= self.max_step:
            raise ValueError("time steps need 0 < min_step <= first_step <= max_step, got "
                             f"{self.min_step}, {self.first_step}, {self.max_step}")
        if self.reuse < 1:
            raise ValueError(f"reuse must be >= 1 iteration per factorization, got {self.reuse}")
        if not (self.tolerance >= 0.0 and self.error_floor >= 0.0):
            raise ValueError("tolerance and error_floor must be >= 0, got "
                             f"{self.tolerance}, {self.error_floor}")


#: Safety factor of the step-size formula ``h_new = h min(GROWTH, SAFETY (tol/eta)^(1/(p+1)))``.
SAFETY = 0.9
#: Largest growth of the step after an accepted one, and smallest factor after a rejection.
GROWTH, SHRINK = 2.0, 0.2


def step_error(
    mass: sp.spmatrix, previous: DynamicState, x: np.ndarray, a: np.ndarray, h: float,
    floor: float = 0.0,
) -> float:
    """Local error estimate ``eta`` of the step ``h`` from ``previous`` to ``(x, a)``.

    The implicit position is compared with the cubic Taylor predictor whose jerk is the
    difference of the two accelerations,

        e = x - (x_n + h v_n + h^2 a_n / 3 + h^2 a / 6),

    which is exact for motion cubic in time, so ``e`` is the scheme's local truncation
    error to leading order: ``h^2 a_n / 2 + O(h^3)`` for backward Euler, and the
    Zienkiewicz-Xie estimate ``h^2 (a - a_n) / 12 = O(h^3)`` for average acceleration
    (docs/dynamics.md).  It is measured relative to the step's motion,

        eta = |e|_M / (|x - x_n|_M + floor),

    so ``eta = O(h^p)`` for a scheme of order ``p`` while the motion dominates the floor.
    """
    xn, vn, an = previous.x, previous.v, previous.a
    e = x - xn - h * vn - (h * h / 3.0) * an - (h * h / 6.0) * a
    dx = x - xn
    size = np.sqrt(max(float(e @ (mass @ e)), 0.0))
    motion = np.sqrt(max(float(dx @ (mass @ dx)), 0.0)) + floor
    return size / motion if motion > 0.0 else (0.0 if size == 0.0 else np.inf)


@dataclass
class DynamicState:
    """Everything a time integration needs to continue exactly (the checkpoint).

    Attributes
    ----------
    x, v, a : ndarray
        Position, velocity and acceleration (full state vectors, SI).
    force : ndarray
        Total force ``grad E + M a + c M v`` at ``x`` (the rim reaction).
    time : float
        Time (s).
    step : float
        The next step (s) before it is cut to land on the final time.
    work, dissipated : float
        Rim work and energy dissipated by the damping so far (J).
    energy0 : float
        ``E`` at time 0, the reference of the energy balance.
    calm : int
        Accepted steps since the last rejection (the step may double once it exceeds
        :attr:`TimeStepOptions.cooldown`).
    factor_x, factor_h : ndarray or None, float
        The held factorization (:class:`HeldFactorization`) as the state and step length
        it was computed at, so that a resumed run refactorizes the same matrix and repeats
        the uninterrupted run; ``factor_x`` is None when none is held.
    """

    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    force: np.ndarray
    time: float
    step: float
    work: float = 0.0
    dissipated: float = 0.0
    energy0: float = 0.0
    calm: int = 0
    factor_x: np.ndarray | None = None
    factor_h: float = float("nan")

    def arrays(self) -> dict[str, np.ndarray]:
        """The state as named arrays (for ``numpy.savez``)."""
        held = np.zeros(0) if self.factor_x is None else self.factor_x
        return {"x": self.x, "v": self.v, "a": self.a, "force": self.force,
                "time": np.array(self.time), "step": np.array(self.step),
                "work": np.array(self.work), "dissipated": np.array(self.dissipated),
                "energy0": np.array(self.energy0), "calm": np.array(self.calm),
                "factor_x": held, "factor_h": np.array(self.factor_h)}

    @classmethod
    def from_arrays(cls, data) -> DynamicState:
        """Rebuild from :meth:`arrays` (or an open ``.npz`` holding them)."""
        held = np.array(data["factor_x"]) if "factor_x" in data else np.zeros(0)
        return cls(np.array(data["x"]), np.array(data["v"]), np.array(data["a"]),
                   np.array(data["force"]), float(data["time"]), float(data["step"]),
                   float(data["work"]), float(data["dissipated"]), float(data["energy0"]),
                   int(data["calm"]), held if held.size else None,
                   float(data["factor_h"]) if held.size else float("nan"))


@dataclass
class HeldFactorization:
    """A positive definite factorization of ``A = T^T (K(x) + k(h) M) T`` kept for reuse.

    Attributes
    ----------
    factor : Factorization
        The factorization.
    weights : ndarray
        ``|A_ii|``, the weights of the scaled residual.
    x : ndarray
        The state ``K`` was assembled at.
    h : float
        The step length whose ``k`` is in ``A``: the factorization serves steps of that
        length only.
    """

    factor: Factorization
    weights: np.ndarray
    x: np.ndarray
    h: float

    @classmethod
    def of(cls, A: sp.spmatrix, x: np.ndarray, h: float) -> HeldFactorization | None:
        """Factorize ``A``, the reduced Hessian at ``x`` for steps of ``h``; None if ``A`` is
        not positive definite."""
        factor = factorize(A, inertia=False)
        return None if factor is None else cls(factor, scaled_weights(A), x, h)


@dataclass
class DynamicStep:
    """One accepted time step.

    Attributes
    ----------
    time, load, h : float
        Time reached (s), the load (e.g. Delta) there, and the step taken (s).
    solve : SolveResult
        The minimization of ``Pi``; converged, with a positive definite Hessian of ``Pi``.
    state : DynamicState
        The state after the step (its checkpoint).
    rejected : int
        Rejected attempts before this step was accepted (by the solve or the error).
    rejected_iterations, rejected_factorizations : int
        Newton iterations and factorizations spent in those attempts.
    elastic, kinetic : float
        ``E(x)`` and ``v^T M v / 2`` (J).
    error : float
        The step's local error estimate ``eta`` (:func:`step_error`), with or without
        error control.
    rejected_error : int
        Of the ``rejected`` attempts, those that converged but had ``eta > tolerance``.
    """

    time: float
    load: float
    h: float
    solve: SolveResult
    state: DynamicState
    rejected: int
    rejected_iterations: int
    rejected_factorizations: int
    elastic: float
    kinetic: float
    error: float = float("nan")
    rejected_error: int = 0

    @property
    def x(self) -> np.ndarray:
        """The position reached."""
        return self.state.x

    @property
    def balance_error(self) -> float:
        """``W - E - K - D`` less its initial value: the scheme's numerical dissipation (J)."""
        s = self.state
        return s.work - self.elastic - self.kinetic - s.dissipated + s.energy0


class DynamicsFailure(RuntimeError):
    """The integration could not continue; ``state`` is the last accepted state."""

    def __init__(self, message: str, state: DynamicState) -> None:
        super().__init__(message)
        self.state = state


#: Step lengths tried along one Newton direction before the factorization is renewed.
BACKTRACKING = (1.0, 0.25, 0.0625)
#: A reused factorization is renewed when an iteration reduced the scaled residual
#: ``rho^2`` by less than this factor (a contraction of ``sqrt(0.5) = 0.71`` in norm).
#: A stale iteration costs about an eighth of a factorization on the dynamic runs of the
#: default sheet (42k unknowns), so slow contraction can pay: from a start over all modes,
#: 0.1, 0.3, 0.5, 0.7 take 209, 152, 118, 110 factorizations and 816, 961, 996, 1066
#: iterations, least CPU at 0.5; from the modes 2-60 0.1 takes less (docs/dynamics.md, "Cost").
CONTRACTION = 0.5


def solve_step(
    potential: IncrementalPotential,
    x0: np.ndarray,
    constraint: AffineConstraint,
    newton: NewtonOptions,
    max_iterations: int,
    reuse: int,
    held: HeldFactorization | None = None,
) -> tuple[SolveResult, HeldFactorization | None]:
    """Minimize the incremental potential of one step by Newton with a reused factorization.

    Parameters
    ----------
    potential : IncrementalPotential
        Set up for the step (:meth:`IncrementalPotential.start`).
    x0 : ndarray
        Start (projected onto ``constraint``, then membrane-relaxed).
    constraint : AffineConstraint
        The admissible set at the step's load.
    newton : NewtonOptions
        ``energy_tol``, ``energy_scale`` and ``relax`` (the rest is the static
        minimizer's).
    max_iterations : int
        Iterations (residual evaluations) before giving up.
    reuse : int
        Iterations of this step per factorization of the Hessian ``T^T (K + k M) T``.
    held : HeldFactorization, optional
        A factorization from an earlier step of the same length (``held.h`` equal to the
        potential's ``h``), used first.

    Returns
    -------
    SolveResult
        ``converged`` as in :func:`annulus.solve.minimizer.minimize`: the Newton decrement
        and the scaled residual below ``energy_tol * max(|Pi|, energy_scale)``.  The solve
        fails at once (``converged = False``) when a factorization finds the Hessian not
        positive definite: the step is then too long for the mass to dominate the
        instability, and :func:`integrate` halves it.  ``negative_eigenvalues`` is 0 when
        every factorization was positive definite.
    HeldFactorization or None
        The factorization the solve ended with, for the next step.

    Notes
    -------
    The Newton direction ``d = -A^{-1} r`` of a positive definite (possibly stale) ``A``
    is a descent direction of ``Pi``; it is tried at the lengths :data:`BACKTRACKING`
    (each followed by the membrane relaxation), and when none lowers ``Pi``, or the last
    iteration contracted the residual by less than :data:`CONTRACTION`, or ``reuse``
    iterations have used the factorization, the Hessian is refactorized at the current
    iterate.  A ``held`` factorization from an earlier step is used in the same way, as a
    stale one.  A fresh factorization whose direction lowers
    nothing ends the solve (``Pi`` is stationary to round-off but the tolerance is not met).
    """
    y, x, energy = relaxed_state(potential, constraint, constraint.restrict(np.asarray(x0, float)),
                            newton.relax)
    result = SolveResult(x=x, converged=False, iterations=0, reason="", negative_eigenvalues=0)
    if held is not None and held.h != potential.h:
        raise ValueError(f"held factorization is for steps of {held.h} s, not {potential.h} s")
    previous, age = np.inf, 0
    for _ in range(max_iterations):
        tic, fresh = time.perf_counter(), False
        if held is not None:
            r = constraint.reduce(potential.residual(x))
            if age >= reuse or float(np.sum(r**2 / held.weights)) > CONTRACTION * previous:
                held = None  # stale: K has moved too far from the factorized Hessian
        if held is None:
            R, K = potential.linearize(x)
            r, A = constraint.reduce(R), constraint.reduce_matrix(K)
            result.timing["assembly"] += time.perf_counter() - tic
            tic = time.perf_counter()
            held, fresh, age = HeldFactorization.of(A, x, potential.h), True, 0
            result.factorizations += 1
            if held is None:
                result.timing["solve"] += time.perf_counter() - tic
                result.negative_eigenvalues = -1
                result.reason = "Hessian of the incremental potential not positive definite"
                return result, None
        else:
            result.timing["assembly"] += time.perf_counter() - tic
            tic = time.perf_counter()
        d = held.factor.solve(-r)
        result.timing["solve"] += time.perf_counter() - tic
        age += 1
        result.iterations += 1
        result.energy_history.append(energy)
        if not (np.isfinite(energy) and np.all(np.isfinite(r))):
            result.reason = "non-finite energy or residual"
            return result, None
        rho2, decrement = float(np.sum(r**2 / held.weights)), float(-(r @ d))
        previous = rho2
        result.residual_history.append(rho2)
        result.decrement_history.append(decrement)
        tolerance = Tolerance.at(energy, newton)
        if tolerance.converged(decrement, rho2):
            trial = relaxed_state(potential, constraint, y + d, newton.relax)
            if tolerance.keeps_final_step(trial[2], energy):
                y, x, energy = trial
            result.x, result.converged, result.reason = x, True, "converged"
            result.energy_history.append(energy)
            return result, held
        for length in BACKTRACKING:
            trial = relaxed_state(potential, constraint, y + length * d, newton.relax)
            if np.isfinite(trial[2]) and trial[2] <= energy + tolerance.round_off:
                y, x, energy = trial
                result.x = x
                break
        else:
            if fresh:
                result.reason = "no descent along a fresh Newton direction (round-off)"
                result.energy_history.append(energy)
                return result, held
            held = None
    result.x = x
    result.energy_history.append(energy)
    result.reason = f"no convergence in {max_iterations} iterations"
    return result, held


def initial_state(problem: ForceProblem, x0: np.ndarray, options: TimeStepOptions) -> DynamicState:
    """The sheet at rest at ``x0`` at time 0, first step ``options.first_step``.

    The acceleration is 0 (a ramp with zero initial acceleration starts from rest at a
    stationary state); the force is ``grad E(x0)``.  Without error control the first step
    is rounded up to the nearest ``max_step / 2**k``.
    """
    x0 = np.asarray(x0, dtype=float)
    step = options.first_step
    if not options.tolerance:
        level = int(np.ceil(np.log2(options.max_step / options.first_step) - 1e-12))
        step = options.max_step / 2.0 ** max(level, 0)
    zero = np.zeros_like(x0)
    return DynamicState(x0, zero, zero.copy(), problem.residual(x0), 0.0, step,
                        energy0=problem.energy(x0), calm=options.cooldown + 1)


def integrate(
    potential: IncrementalPotential,
    constraint_at: Callable[[float], AffineConstraint],
    load_at: Callable[[float], float],
    t_end: float,
    state: DynamicState,
    options: TimeStepOptions | None = None,
    newton: NewtonOptions | None = None,
    on_step: Callable[[DynamicStep], None] | None = None,
) -> DynamicState:
    """Integrate from ``state`` to ``t_end`` with adaptive implicit steps.

    Parameters
    ----------
    potential : IncrementalPotential
        The scheme, mass, damping and elastic energy.
    constraint_at : callable
        ``constraint_at(load)``: the admissible set ``x = T y + g`` at a load (``T`` fixed).
    load_at : callable
        ``load_at(time)``: the prescribed load history (e.g. the rim contraction Delta).
    t_end : float
        Final time (s); the last step lands on it exactly.
    state : DynamicState
        Start (:func:`initial_state`, or a checkpoint of an earlier call).
    options : TimeStepOptions, optional
        Step control.
    newton : NewtonOptions, optional
        Tolerances of each step's minimization (:func:`solve_step`; its iteration limit
        and reuse come from ``options``).
    on_step : callable, optional
        Called with each accepted :class:`DynamicStep`.

    Returns
    -------
    DynamicState
        The state at ``t_end``.  The steps are handed to ``on_step`` one by one and not
        kept (each holds four state vectors).

    Raises
    ------
    DynamicsFailure
        When a step fails even at ``options.min_step``; it carries the last accepted state.
    """
    options = options or TimeStepOptions()
    newton = newton or NewtonOptions()
    problem, M, c = potential.problem, potential.mass, potential.damping
    exponent = 1.0 / (potential.scheme.order + 1)
    step, rejected, reason, calm = state.step, 0, "no step tried", state.calm
    wasted = wasted_factorizations = rejected_error = 0
    held = None
    if options.carry and state.factor_x is not None:  # a checkpoint's: the same matrix again
        constraint = constraint_at(load_at(state.time))
        A = constraint.reduce_matrix(potential.hessian(state.factor_x, state.factor_h))
        held = HeldFactorization.of(A, state.factor_x, state.factor_h)
    while state.time < t_end * (1 - 1e-12):
        if step < options.min_step * (1 - 1e-12):
            raise DynamicsFailure(
                f"time step below {options.min_step:g} s at t = {state.time:.6g} s: "
                f"{reason}", state)
        h = min(step, t_end - state.time)
        time = state.time + h if h < t_end - state.time else t_end
        load = load_at(time)
        constraint = constraint_at(load)
        potential.start(state.x, state.v, state.a, h)
        guess = potential.x_tilde + potential.scheme.beta * h * h * state.a
        result, held = solve_step(potential, guess, constraint, newton, options.max_iterations,
                                  options.reuse, held if held is not None and held.h == h else None)
        if not options.carry:
            held = None
        if result.converged:
            x = result.x
            a, v = potential.acceleration(x), potential.velocity(x)
            error = step_error(M, state, x, a, h, options.error_floor)
        if not result.converged or (options.tolerance and error > options.tolerance):
            rejected, calm = rejected + 1, 0
            wasted += result.iterations
            wasted_factorizations += result.factorizations
            if not result.converged:
                step, reason = step / 2.0, result.reason
            elif step <= options.min_step * (1 + 1e-12):
                step, reason = 0.0, f"local error {error:.3g} above the tolerance"
            else:
                rejected_error += 1
                factor = max(SHRINK, SAFETY * (options.tolerance / error) ** exponent)
                step, reason = max(h * factor, options.min_step), "local error"
            continue
        force = potential.residual(x)
        dx = x - state.x
        work = state.work + 0.5 * (state.force + force) @ dx
        dissipated = state.dissipated + 0.5 * c * ((M @ state.v) + (M @ v)) @ dx
        calm += 1
        easy = result.factorizations <= 1 and result.iterations <= options.easy_iterations
        grow = easy and calm > options.cooldown
        if not options.tolerance:
            if grow and step < options.max_step:
                step *= 2.0
        elif h >= step * (1 - 1e-12):  # not the last, shortened step
            factor = SAFETY * (options.tolerance / error) ** exponent if error > 0 else GROWTH
            step = min(step * min(factor, GROWTH if grow else 1.0), options.max_step)
        state = DynamicState(x, v, a, force, time, step, work, dissipated, state.energy0, calm,
                             *((None, float("nan")) if held is None else (held.x, held.h)))
        record = DynamicStep(time, load, h, result, state, rejected, wasted,
                             wasted_factorizations, problem.energy(x), 0.5 * v @ (M @ v),
                             error, rejected_error)
        rejected = wasted = wasted_factorizations = rejected_error = 0
        if on_step is not None:
            on_step(record)
    return state
