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

Time steps are ``h = max_step / 2**k``: a step whose Newton iterations meet a Hessian
that is not positive definite (the mass no longer dominates the flat state's unstable
growth rate ``s``, which needs ``h s < 1``), or that does not converge, is rejected and
retried with half the step; after an easy step the next one doubles, except within
``cooldown`` steps of a rejection (doubling straight back into the step that failed
wastes a factorization).  Newton starts from ``x_tilde + beta h^2 a_n``, the new position
if the acceleration did not change, which is one order better than ``x_tilde``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from ..engine.constraints import AffineConstraint
from ..engine.linalg import factorize
from .minimizer import EnergyProblem, NewtonOptions, SolveResult, minimize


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
    """An implicit Newmark-type scheme: its ``beta``, ``gamma`` and whether ``a_n`` enters."""

    name: str
    beta: float
    gamma: float
    uses_acceleration: bool

    def predictors(
        self, x: np.ndarray, v: np.ndarray, a: np.ndarray, h: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """``x_tilde`` and ``v_tilde`` of a step of size ``h`` from ``(x, v, a)``."""
        if not self.uses_acceleration:
            return x + h * v, v
        return (x + h * v + h * h * (0.5 - self.beta) * a, v + h * (1.0 - self.gamma) * a)


#: The available schemes, by name (see the module docstring).
SCHEMES = {
    "backward_euler": Scheme("backward_euler", 1.0, 1.0, False),
    "average_acceleration": Scheme("average_acceleration", 0.25, 0.5, True),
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
        self.k = 1.0 / (s.beta * h * h) + self.damping * s.gamma / (s.beta * h)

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
        First, largest and smallest time step (s).  Steps are ``max_step / 2**k``.
    easy_iterations : int
        Newton iterations at or below which the next step doubles.
    max_iterations : int
        Newton iterations of one step before it is rejected and halved.
    cooldown : int
        Accepted steps after a rejection before the step may double again.
    """

    first_step: float = 0.01
    max_step: float = 0.2
    min_step: float = 1e-6
    easy_iterations: int = 4
    max_iterations: int = 25
    cooldown: int = 4

    def __post_init__(self) -> None:
        if not 0.0 < self.min_step <= self.first_step <= self.max_step:
            raise ValueError("time steps need 0 < min_step <= first_step <= max_step, got "
                             f"{self.min_step}, {self.first_step}, {self.max_step}")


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
    level : int
        The next step is ``max_step / 2**level``.
    work, dissipated : float
        Rim work and energy dissipated by the damping so far (J).
    energy0 : float
        ``E`` at time 0, the reference of the energy balance.
    calm : int
        Accepted steps since the last rejection (the step may double once it exceeds
        :attr:`TimeStepOptions.cooldown`).
    """

    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    force: np.ndarray
    time: float
    level: int
    work: float = 0.0
    dissipated: float = 0.0
    energy0: float = 0.0
    calm: int = 0

    def arrays(self) -> dict[str, np.ndarray]:
        """The state as named arrays (for ``numpy.savez``)."""
        return {"x": self.x, "v": self.v, "a": self.a, "force": self.force,
                "time": np.array(self.time), "level": np.array(self.level),
                "work": np.array(self.work), "dissipated": np.array(self.dissipated),
                "energy0": np.array(self.energy0), "calm": np.array(self.calm)}

    @classmethod
    def from_arrays(cls, data) -> DynamicState:
        """Rebuild from :meth:`arrays` (or an open ``.npz`` holding them)."""
        return cls(np.array(data["x"]), np.array(data["v"]), np.array(data["a"]),
                   np.array(data["force"]), float(data["time"]), int(data["level"]),
                   float(data["work"]), float(data["dissipated"]), float(data["energy0"]),
                   int(data["calm"]))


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
        Rejected attempts (halvings) before this step was accepted.
    rejected_iterations : int
        Newton iterations (factorizations) spent in those attempts.
    elastic, kinetic : float
        ``E(x)`` and ``v^T M v / 2`` (J).
    """

    time: float
    load: float
    h: float
    solve: SolveResult
    state: DynamicState
    rejected: int
    rejected_iterations: int
    elastic: float
    kinetic: float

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


def initial_state(problem: ForceProblem, x0: np.ndarray, options: TimeStepOptions) -> DynamicState:
    """The sheet at rest at ``x0`` at time 0, first step ``options.first_step``.

    The acceleration is 0 (a ramp with zero initial acceleration starts from rest at a
    stationary state); the force is ``grad E(x0)``.
    """
    x0 = np.asarray(x0, dtype=float)
    level = int(np.ceil(np.log2(options.max_step / options.first_step) - 1e-12))
    zero = np.zeros_like(x0)
    return DynamicState(x0, zero, zero.copy(), problem.residual(x0), 0.0, max(level, 0),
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
        Tolerances of each step's minimization (``max_iterations`` and ``max_shifts`` are
        overridden: a step that needs a shift is rejected, not shifted).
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
    newton = replace(newton or NewtonOptions(), max_iterations=options.max_iterations,
                     max_shifts=0)
    problem, M, c = potential.problem, potential.mass, potential.damping
    level, rejected, reason, calm = state.level, 0, "no step tried", state.calm
    wasted = 0
    while state.time < t_end * (1 - 1e-12):
        h_level = options.max_step / 2.0**level
        if h_level < options.min_step * (1 - 1e-12):
            raise DynamicsFailure(
                f"time step below {options.min_step:g} s at t = {state.time:.6g} s: "
                f"{reason}", state)
        h = min(h_level, t_end - state.time)
        time = state.time + h if h < t_end - state.time else t_end
        load = load_at(time)
        constraint = constraint_at(load)
        potential.start(state.x, state.v, state.a, h)
        guess = potential.x_tilde + potential.scheme.beta * h * h * state.a
        result = minimize(potential, guess, constraint, newton)
        if not result.converged:
            level, rejected, reason, calm = level + 1, rejected + 1, result.reason, 0
            wasted += result.iterations
            continue
        result.factor = result.factor_x = None  # not reused: free it now
        x = result.x
        a, v = potential.acceleration(x), potential.velocity(x)
        force = potential.residual(x)
        dx = x - state.x
        work = state.work + 0.5 * (state.force + force) @ dx
        dissipated = state.dissipated + 0.5 * c * ((M @ state.v) + (M @ v)) @ dx
        calm += 1
        if result.iterations <= options.easy_iterations and level > 0 and calm > options.cooldown:
            level -= 1
        state = DynamicState(x, v, a, force, time, level, work, dissipated, state.energy0, calm)
        step = DynamicStep(time, load, h, result, state, rejected, wasted, problem.energy(x),
                           0.5 * v @ (M @ v))
        rejected = wasted = 0
        if on_step is not None:
            on_step(step)
    return state

