"""Cylinder rolling: a flat strip bent into a cylinder by its short edges (paper SI).

A sheet of axial width ``b = 1`` and length ``L = 2 pi`` has its short edge
``x = 0`` clamped and its short edge ``x = L`` prescribed on the FvK cylinder of
curvature ``kappa``: ``w = kappa L^2/2``, ``dw/dx = kappa L``,
``u_x = -kappa^2 L^3/6``, ``u_y = 0``.  The long edges are free.

The parabolic cylinder ``w = kappa x^2/2``, ``u_x = -kappa^2 x^3/6`` has zero FvK
strain, so for ``nu = 0`` it is the exact solution with energy
``U = B kappa^2 L b / 2`` (``= B pi`` for the paper's values).  For ``nu != 0``
the free long edges carry anticlastic boundary layers (see
:func:`anticlastic_correction`).

Run with ``annulus validate cylinder`` or ``python -m validation.cylinder``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from annulus.engine.constraints import AffineConstraint, Constraints
from annulus.engine.fvk import FvKProblem
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.engine.space import FvKSpace
from annulus.solve.continuation import PathOptions, predict
from annulus.solve.minimizer import NewtonOptions, SolveResult, minimize


@dataclass(frozen=True)
class CylinderCase:
    """Parameters of the cylinder-rolling test.

    Defaults are the paper's (E = 0.907125 MPa, nu = 0.475, t = 1e-3 m, kappa = 1/m)
    and a mesh chosen by the work-precision study in ``docs/validation.md``.
    """

    material: Material = Material()
    kappa: float = 1.0
    length: float = 2.0 * math.pi
    width: float = 1.0
    nx: int = 16
    ny: int = 16
    grading: float = 0.6
    membrane_order: int = 3
    bending: str = "morley"
    load_steps: int = 4


#: Iteration budget of every load step's solve: that of a snap descent in
#: :func:`annulus.solve.continuation.follow` (see :func:`run`).
ITERATIONS = PathOptions().snap_iterations


@dataclass
class CylinderResult:
    """Energy of the rolled sheet against the exact value."""

    case: CylinderCase
    energy: float
    exact: float
    wall_s: float
    solves: list[SolveResult]
    space: FvKSpace
    x: np.ndarray

    @property
    def rel_error(self) -> float:
        """``(energy - exact) / exact``; signed."""
        return (self.energy - self.exact) / self.exact


def exact_energy(case: CylinderCase) -> float:
    """Bending energy of the strain-free cylinder, ``B kappa^2 L b / 2``."""
    return 0.5 * case.material.B * case.kappa**2 * case.length * case.width


def anticlastic_correction(case: CylinderCase) -> float:
    """Classical relative energy change from the two free-edge anticlastic layers.

    Linearizing FvK about the cylinder of curvature ``kappa`` gives, for a transverse
    deflection ``zeta(y)``, the beam-on-elastic-foundation energy per unit length
    ``int B/2 (zeta''^2 + 2 nu kappa zeta'') + Y kappa^2 zeta^2 / 2 dy``
    (Donnell; Timoshenko & Woinowsky-Krieger, *Theory of Plates and Shells*, §4 on
    anticlastic bending).  With free-edge conditions ``zeta'' = -nu kappa`` and
    ``zeta''' = 0`` its decaying solution lowers the energy by
    ``B nu^2 kappa^2 / (2 beta)`` per edge and unit length, with
    ``beta^4 = Y kappa^2 / (4 B) = 3 (1 - nu^2) kappa^2 / t^2``.  Relative to
    ``B kappa^2 b / 2`` per unit length, for ``b beta >> 1``:

        Delta U / U = -2 nu^2 / (beta b).
    """
    m = case.material
    beta = (3.0 * (1.0 - m.nu**2)) ** 0.25 * math.sqrt(case.kappa / m.t)
    return -2.0 * m.nu**2 / (beta * case.width)


def _constraint(case: CylinderCase, space: FvKSpace, load: float) -> AffineConstraint:
    """Clamp ``x = 0`` and prescribe the cylinder of curvature ``load * kappa`` at ``x = L``."""
    kappa, L = load * case.kappa, case.length
    mesh = space.mesh
    ub, wb = space.membrane_basis, space.bending_basis
    ends = mesh.facets_satisfying(lambda p: np.isclose(p[0], 0.0) | np.isclose(p[0], L))
    u_exact = space.interpolate_u(lambda p: np.array([-(kappa**2) * p[0] ** 3 / 6, 0 * p[0]]))
    w_exact = space.project_w(lambda p: kappa * p[0] ** 2 / 2)
    u_dofs = ub.get_dofs(ends).all()
    w_dofs = wb.get_dofs(ends).all()
    constraints = Constraints(space.size)
    constraints.fix(u_dofs, u_exact[u_dofs])
    constraints.fix(space.w_dofs(w_dofs), w_exact[w_dofs])
    return constraints.build()


def run(case: CylinderCase | None = None) -> CylinderResult:
    """Roll the sheet up in ``case.load_steps`` equal curvature increments and return its energy.

    Each increment starts from :func:`annulus.solve.continuation.predict`.  The first one,
    from the flat sheet, descends through indefinite tangents at nu != 0 (the free edges
    curl anticlastically): 32 iterations, 16 of them along negative curvature, on the
    default 16 x 16 mesh at nu = 0.475, 95 at t = 1e-4 and nu = 0.49.  So every solve gets
    :data:`ITERATIONS`, the descent budget of a snap, rather than the 30 of an ordinary step.

    Raises
    ------
    RuntimeError
        If a load step does not converge.
    """
    case = case or CylinderCase()
    tic = time.perf_counter()
    mesh = rectangle(case.length, case.width, case.nx, case.ny, case.grading)
    space = FvKSpace(mesh, case.membrane_order, case.bending)
    problem = FvKProblem(space, case.material)
    options = NewtonOptions(energy_scale=1e-6 * exact_energy(case), max_iterations=ITERATIONS)
    states, loads = [np.zeros(space.size)], [0.0]
    constraints = [_constraint(case, space, 0.0)]
    solves = []
    for load in np.linspace(0.0, 1.0, case.load_steps + 1)[1:]:
        new = _constraint(case, space, load)
        guess = predict(problem, states, loads, constraints, load, new)
        result = minimize(problem, guess, new, options)
        solves.append(result)
        if not result.converged:
            raise RuntimeError(f"cylinder load step {load:.3f} failed: {result.reason}")
        states.append(result.x)
        loads.append(load)
        constraints.append(new)
    x = states[-1]
    energy = problem.energy(x)
    return CylinderResult(
        case, energy, exact_energy(case), time.perf_counter() - tic, solves, space, x
    )


if __name__ == "__main__":
    out = run()
    print(f"energy {out.energy:.9e} J  exact {out.exact:.9e} J  rel_error {out.rel_error:+.3e}")
