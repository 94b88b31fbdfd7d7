"""The classical Lamé problem: an annulus pulled by radial tensions at both rims.

The inner rim (r = 1) carries the tension ``T_in = tau T_out`` and the outer rim
(r = 1 + w) the tension ``T_out`` (N/m), as dead loads: the traction ``T n`` on each rim,
``n`` the outward normal of the sheet, enters the energy as the work
``int_rims T n . u ds``.  The path steps the tension ratio ``tau`` from 0 to
``tension_in / tension_out`` at fixed ``T_out``; beyond ``tau_c = 2 R**2 / (1 + R**2)``
the flat state's hoop stress at the inner rim is compressive and radial wrinkles grow
(Davidovitch et al., PNAS 2011; the closed forms are in :mod:`model.lame`).

No rim is held, so the in-plane rigid motions are removed by a gauge that biases no
state: the azimuthal displacement ``u . e_theta`` vanishes at the rim DOFs nearest
theta = 0, pi/2 and pi (a sector keeps only its rotation, pinned at the DOF nearest its
middle), and the mean rim deflection vanishes as in the inner-Lamé scene.  The flat
axisymmetric solution satisfies the gauge exactly.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from skfem import FacetBasis, LinearForm, asm
from skfem.helpers import dot

from ..engine.constraints import AffineConstraint, Constraints
from ..solve.continuation import PathOptions, PathState, Step, follow
from ..solve.minimizer import NewtonOptions, minimize
from .rims import tie_direction
from .sheet import AnnularSheet


def gauge_points(theta: np.ndarray, angle: float, copies: int) -> list[int]:
    """Indices into ``theta`` (rim points' angles) of the rotation-gauge points.

    The points nearest theta = 0, pi/2 and pi on the full annulus; on a sector of opening
    ``angle`` (``copies > 1``) the one nearest its middle.
    """
    targets = (0.5 * angle,) if copies > 1 else (0.0, 0.5 * np.pi, np.pi)
    return [int(np.argmin(np.abs(np.angle(np.exp(1j * (theta - target))))))
            for target in targets]


@LinearForm
def rim_traction(v, w):
    """Work of a unit tension on a rim, ``int n . v ds`` (``n``: outward normal)."""
    return dot(w.n, v)


class Lame(AnnularSheet):
    """The Lamé scene: an :class:`AnnularSheet` under rim tensions (``scene.problem = "lame"``).

    Parameters
    ----------
    scene : Scene
        The inputs; ``tension_in`` and ``tension_out`` in N/m.
    """

    def __init__(self, scene) -> None:
        super().__init__(scene)
        mesh, element = self.mesh, self.space.membrane_basis.elem
        # Boundary facets by the radius of their midpoints, which lie inside the rims' circles.
        boundary = mesh.boundary_facets()
        middle = np.hypot(*mesh.p[:, mesh.facets[:, boundary]].mean(axis=1))
        rims = {"in": boundary[middle < 1.0 + 1e-9], "out": boundary[middle > 1.0 + scene.w / 2]}
        on_inner, on_outer = rims["in"], rims["out"]
        self.unit_traction_in = asm(rim_traction, FacetBasis(mesh, element, facets=on_inner))
        self.unit_traction_out = asm(rim_traction, FacetBasis(mesh, element, facets=on_outer))
        self.tau_max = scene.tension_in / scene.tension_out

    def _gauge(self, constraints: Constraints) -> set[int]:
        """Tie ``u . e_theta = 0`` at the gauge points; return the tied DOFs."""
        ub = self.space.membrane_basis
        ux, uy = self.inner_u[0], self.inner_u[1]
        theta = np.arctan2(ub.doflocs[1, ux], ub.doflocs[0, ux]) % (2 * np.pi)
        tied = set()
        for i in gauge_points(theta, self.angle, self.copies):
            # u_theta = -sin(theta) u_x + cos(theta) u_y = 0
            tied.add(tie_direction(constraints, int(ux[i]), int(uy[i]), -np.sin(theta[i]),
                                   np.cos(theta[i]), 0.0))
        return tied

    def set_tension_ratio(self, tau: float) -> None:
        """Apply ``T_in = tau T_out`` on the inner rim and ``T_out`` on the outer rim."""
        T_out = self.scene.tension_out
        self.problem.membrane_load = T_out * (tau * self.unit_traction_in + self.unit_traction_out)

    def constraint(self, tau: float) -> AffineConstraint:
        """The scene at tension ratio ``tau``: sets the rim tractions, returns the gauge.

        The constraint itself does not change with ``tau``; the load does, through
        :attr:`annulus.engine.fvk.FvKProblem.membrane_load`.  Path following calls this
        before every solve at a new load, so the problem is always at the load solved for.
        """
        self.set_tension_ratio(tau)
        constraints = Constraints(self.space.size)
        fixed = self._gauge(constraints)
        for slave, masters, coefficients in self.ties:
            if slave not in fixed:
                constraints.tie(slave, masters, coefficients)
        constraints.zero_mean(self.inner_w)
        return constraints.build()

    def initial_state(self, newton: NewtonOptions) -> np.ndarray:
        """The equilibrium at ``tau = 0`` (outer tension only), from the stress-free state."""
        result = minimize(self.problem, self.reference_state(), self.constraint(0.0), newton)
        if not result.converged:
            raise RuntimeError(f"no equilibrium under the outer tension alone: {result.reason}")
        return result.x

    def follow(
        self,
        on_step: Callable[[Step], None] | None = None,
        start: PathState | None = None,
        **path_options,
    ) -> list[Step]:
        """Follow the branch of minima from ``tau = 0`` to ``tension_in / tension_out``.

        Step sizes are those of the scene (``first_step``, ``max_step``, read in units of
        ``tau``); ``path_options`` override fields of
        :class:`annulus.solve.continuation.PathOptions`.
        """
        scene = self.scene
        options = PathOptions(**{"first_step": scene.first_step, "max_step": scene.max_step,
                                 **path_options})
        newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
        x0 = self.initial_state(newton) if start is None else self.reference_state()
        return follow(self.problem, self.constraint, self.tau_max, x0, options, newton,
                      on_step, start)
