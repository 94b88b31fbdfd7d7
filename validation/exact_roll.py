"""Exact-kinematics validations: the full 2 pi roll and the cantilever rolled by its end.

*Full roll.*  The strip of :mod:`validation.cylinder` (``L = 2 pi``, ``b = 1``) has its
edge ``X = 0`` clamped and its edge ``X = L`` prescribed on the exact circle of
curvature ``kappa``,

    phi(X, Y) = (sin(kappa X) / kappa, Y, (1 - cos(kappa X)) / kappa),

(value, first derivatives, tangential and mixed second derivatives and the edge normal
derivative of each component; the normal-normal second derivative stays free), stepped
in ``kappa`` up to ``kappa = 1``, where the strip closes into a full cylinder.  At
``nu = 0`` the exact energy is ``B kappa^2 L b / 2 (1 - t^2/12)`` (see
``docs/exact.md``) and the sheet is a circle of radius ``1 / kappa``.

*Cantilever.*  The same strip clamped at ``X = 0`` and rolled by rotating its free end:
its tangent at ``X = L`` is prescribed at the angle ``theta`` while the end position is
free.  The minimizer is the elastica of a pure end moment ``M = E I theta / L`` (a
circle of radius ``L / theta``), with tip displacements ``-U/L = 1 - sin(theta)/theta``,
``W/L = (1 - cos(theta))/theta``.  ``theta = 2 pi`` closes the circle.

Run with ``annulus validate cylinder --kinematics exact --roll 1.0`` and
``annulus validate cantilever --kinematics exact``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from annulus.engine.constraints import AffineConstraint, Constraints
from annulus.engine.exact import ExactProblem, ExactSpace, SmoothField
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.solve.minimizer import NewtonOptions, SolveResult, minimize


@dataclass(frozen=True)
class RollCase:
    """The strip and its discretization (the cylinder test's sheet, a 16 x 4 mesh)."""

    material: Material = Material(nu=0.0)
    length: float = 2.0 * math.pi
    width: float = 1.0
    nx: int = 16
    ny: int = 4
    grading: float = 0.0
    load_steps: int = 4
    free_normal_normal: bool = True
    fvk_ends: bool = False


def circle_map(kappa: float) -> SmoothField:
    """Displacement ``u = phi - X`` of the strip rolled on the circle of curvature ``kappa``.

    ``kappa = 0`` is the flat strip.
    """

    def field(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        X = p[0]
        zero = np.zeros_like(X)
        a = kappa * X
        s, c = np.sin(a), np.cos(a)
        # sin(a)/kappa and (1 - cos a)/kappa with their kappa -> 0 limits
        sk = X * np.sinc(a / np.pi)
        ck = X * np.sinc(a / (2 * np.pi)) * np.sin(a / 2)
        value = np.array([sk - X, zero, ck])
        grad = np.array([[c - 1, zero], [zero, zero], [s, zero]])
        hess = np.array([[[-kappa * s, zero], [zero, zero]], [[zero, zero], [zero, zero]],
                         [[kappa * c, zero], [zero, zero]]])
        return value, grad, hess

    return field


def _ends(space: ExactSpace, case: RollCase) -> tuple[np.ndarray, np.ndarray]:
    mesh = space.mesh
    start = mesh.facets_satisfying(lambda p: np.isclose(p[0], 0.0))
    end = mesh.facets_satisfying(lambda p: np.isclose(p[0], case.length))
    free = case.free_normal_normal
    return space.edge_dofs(start, free), space.edge_dofs(end, free)


def _state_dofs(space: ExactSpace, dofs: np.ndarray) -> np.ndarray:
    return np.concatenate([space.dofs(c, dofs) for c in "xyz"])


def _end_state_dofs(space: ExactSpace, case: RollCase, dofs: np.ndarray,
                    facets: np.ndarray) -> np.ndarray:
    """All components on ``dofs``; with ``case.fvk_ends`` the in-plane ones only as FvK's.

    FvK's P3 membrane fixes ``u`` along the end, hence its tangential derivatives, and
    leaves ``d_X u`` free: the matching Argyris DOFs are ``u``, ``u_y``, ``u_yy``.
    """
    if not case.fvk_ends:
        return _state_dofs(space, dofs)
    along = space.basis.get_dofs(facets)
    inplane = np.concatenate([along.all(n) for n in ("u", "u_y", "u_yy")])
    return np.concatenate([space.dofs("x", inplane), space.dofs("y", inplane),
                           space.dofs("z", dofs)])


def roll_constraint(space: ExactSpace, case: RollCase, kappa: float) -> AffineConstraint:
    """Clamp ``X = 0``; put the edge ``X = L`` on the exact circle of curvature ``kappa``."""
    start, end = _ends(space, case)
    mesh = space.mesh
    start_facets = mesh.facets_satisfying(lambda p: np.isclose(p[0], 0.0))
    end_facets = mesh.facets_satisfying(lambda p: np.isclose(p[0], case.length))
    target = space.interpolate(circle_map(kappa))
    constraints = Constraints(space.size)
    constraints.fix(_end_state_dofs(space, case, start, start_facets), 0.0)
    dofs = _end_state_dofs(space, case, end, end_facets)
    constraints.fix(dofs, target[dofs])
    return constraints.build()


@dataclass
class RollResult:
    """Energy and shape of the closed roll."""

    case: RollCase
    kappa: float
    energy: float
    exact: float
    circularity: float
    wall_s: float
    solves: list[SolveResult]
    x: np.ndarray

    @property
    def rel_error(self) -> float:
        """``(energy - exact) / exact``; signed."""
        return (self.energy - self.exact) / self.exact


def roll_exact_energy(case: RollCase, kappa: float) -> float:
    """``B kappa^2 L b / 2 (1 - B / Y')``: the bending energy less the shortening gain.

    The derivation (a uniform midline strain ``e`` lowers ``K_11 = (1 + e) kappa``
    and costs ``Y' e^2 / 2``, optimal ``e = -B / Y'`` = ``-t^2 / 12`` at ``nu = 0``) is in
    ``docs/exact.md``; valid for ``nu = 0``, where the free edges carry no layer.
    """
    m = case.material
    Yp = m.Y / (1.0 - m.nu**2)
    return 0.5 * m.B * kappa**2 * case.length * case.width * (1.0 - m.B / Yp)


def circularity(space: ExactSpace, x: np.ndarray, kappa: float) -> float:
    """``max | |phi - c| - R | / R`` at quadrature points; ``R = 1/kappa``, ``c = (0, Y, R)``."""
    R = 1.0 / kappa
    X = space.basis.global_coordinates().value
    u = [space.basis.interpolate(c * space.scale).value for c in space.split(x)]
    px, pz = X[0] + u[0], u[2]
    return float(np.max(np.abs(np.hypot(px, pz - R) - R)) / R)


def _follow(
    problem: ExactProblem,
    space: ExactSpace,
    constraint_of: Callable[[float], AffineConstraint],
    loads: np.ndarray,
    options: NewtonOptions,
) -> tuple[list[np.ndarray], list[SolveResult]]:
    """Load steps; each starts from the last state plus the change of the circle family.

    The project's tangent and secant predictors (:func:`annulus.solve.continuation.predict`)
    extrapolate displacements linearly, which for a rotating end puts ~1e7 times the
    bending energy into the membrane; Newton then needs ~70 iterations per step (measured,
    ``docs/exact.md``).  Adding the change ``I(circle(k_new)) - I(circle(k_old))`` of the
    interpolated rolled strip keeps the converged deviation from the circle and moves
    the driven geometry exactly; the minimizer then converges in a few iterations.
    """
    states, done, solves = [np.zeros(space.size)], [0.0], []
    for load in loads:
        new = constraint_of(load)
        lift = space.interpolate(circle_map(load)) - space.interpolate(circle_map(done[-1]))
        guess = new.expand(new.restrict(states[-1] + lift))
        result = minimize(problem, guess, new, options)
        solves.append(result)
        if not result.converged:
            raise RuntimeError(f"exact load step {load:.4f} failed: {result.reason}")
        states.append(result.x)
        done.append(load)
    return states, solves


def run_roll(case: RollCase | None = None, kappa: float = 1.0) -> RollResult:
    """Roll the strip to curvature ``kappa`` (1 closes it) in ``case.load_steps`` steps.

    Raises
    ------
    RuntimeError
        If a load step does not converge.
    """
    case = case or RollCase()
    tic = time.perf_counter()
    space = ExactSpace(rectangle(case.length, case.width, case.nx, case.ny, case.grading))
    problem = ExactProblem(space, case.material)
    exact = roll_exact_energy(case, kappa)
    options = NewtonOptions(energy_scale=1e-6 * exact, max_iterations=100)
    loads = np.linspace(0.0, kappa, case.load_steps + 1)[1:]
    states, solves = _follow(problem, space, lambda k: roll_constraint(space, case, k),
                             loads, options)
    x = states[-1]
    return RollResult(case, kappa, problem.energy(x), exact, circularity(space, x, kappa),
                      time.perf_counter() - tic, solves, x)


def cantilever_constraint(space: ExactSpace, case: RollCase, theta: float) -> AffineConstraint:
    """Clamp ``X = 0``; prescribe the tangent ``d_X phi`` of the end ``X = L`` at angle ``theta``.

    Only ``d_X phi`` (and its derivative along the edge, ``d_X d_Y phi = 0``) is fixed on the
    end: its position is free, as under a pure end moment.
    """
    start, _ = _ends(space, case)
    end = space.mesh.facets_satisfying(lambda p: np.isclose(p[0], case.length))
    dofs = space.basis.get_dofs(end)
    tangent = np.concatenate([dofs.all("u_x"), dofs.all("u_xy"), dofs.all("u_n")])
    target = space.interpolate(circle_map(theta / case.length))
    constraints = Constraints(space.size)
    constraints.fix(_state_dofs(space, start), 0.0)
    fixed = _state_dofs(space, tangent)
    constraints.fix(fixed, target[fixed])
    return constraints.build()


@dataclass
class CantileverLevel:
    """One load level: end rotation, reaction moment and tip displacements against the elastica."""

    theta: float
    moment: float
    moment_exact: float
    u_tip: float
    w_tip: float
    u_exact: float
    w_exact: float


@dataclass
class CantileverResult:
    """The rolled cantilever at each load level."""

    case: RollCase
    EI: float
    levels: list[CantileverLevel]
    wall_s: float
    solves: list[SolveResult]

    @property
    def max_error(self) -> float:
        """Largest ``|U - U_exact| / L`` or ``|W - W_exact| / L`` over the levels."""
        L = self.case.length
        return max(max(abs(v.u_tip - v.u_exact), abs(v.w_tip - v.w_exact)) / L
                   for v in self.levels)


def run_cantilever(case: RollCase | None = None, levels: int = 4,
                   steps_per_level: int = 2) -> CantileverResult:
    """Roll the clamped strip by its end rotation ``theta`` up to ``2 pi`` (a closed circle).

    The reaction moment is ``M = dE/dtheta = R(x) . dg/dtheta`` (the residual on the
    prescribed DOFs), compared with the elastica's ``E I theta / L``, ``E I = B b`` at
    ``nu = 0``; the tip displacements are the means over the end edge's vertices.

    Raises
    ------
    RuntimeError
        If a load step does not converge.
    """
    case = case or RollCase()
    tic = time.perf_counter()
    L = case.length
    space = ExactSpace(rectangle(L, case.width, case.nx, case.ny, case.grading))
    problem = ExactProblem(space, case.material)
    EI = case.material.B * case.width
    options = NewtonOptions(energy_scale=1e-6 * EI * (2 * math.pi) ** 2 / L, max_iterations=100)
    thetas = np.linspace(0.0, 2.0 * math.pi, levels * steps_per_level + 1)[1:]
    constraint_of = lambda k: cantilever_constraint(space, case, k * L)  # noqa: E731
    states, solves = _follow(problem, space, constraint_of, thetas / L, options)
    tip = np.flatnonzero(np.isclose(space.mesh.p[0], L))
    values = space.basis.nodal_dofs[0, tip]
    out = []
    for theta, x in zip(thetas[steps_per_level - 1 :: steps_per_level],
                        states[steps_per_level::steps_per_level], strict=True):
        u = space.split(x) * space.scale
        delta = 1e-6
        plus, minus = constraint_of((theta + delta) / L), constraint_of((theta - delta) / L)
        dg = (plus.g - minus.g) / (2 * delta)
        out.append(CantileverLevel(
            theta=float(theta), moment=float(problem.residual(x) @ dg),
            moment_exact=EI * theta / L,
            u_tip=float(np.mean(u[0, values])), w_tip=float(np.mean(u[2, values])),
            u_exact=-L * (1.0 - math.sin(theta) / theta),
            w_exact=L * (1.0 - math.cos(theta)) / theta,
        ))
    return CantileverResult(case, EI, out, time.perf_counter() - tic, solves)
