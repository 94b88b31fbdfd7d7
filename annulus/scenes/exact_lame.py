"""The classical Lamé problem in geometrically exact kinematics (``kinematics = "exact"``).

FvK's :class:`~annulus.scenes.lame.Lame` on the Argyris space of
:class:`~annulus.scenes.exact_sheet.ExactInnerLame`: the rim tensions ``T_in = tau T_out``
(inner rim ``r = 1``) and ``T_out`` (outer rim ``r = 1 + w``) are dead loads, the work
``int_rims T n . u ds`` of the in-plane displacement, assembled on the same scaled
Argyris basis the energy uses (:meth:`annulus.engine.exact.ExactSpace.rim_load`) and set
as :attr:`annulus.engine.exact.ExactProblem.membrane_load`.  The gauge is FvK's:
``u . e_theta = 0`` at the inner-rim vertices nearest theta = 0, pi/2 and pi (a sector
keeps only the one nearest its middle), on the vertices' value DOFs, and the mean inner-rim
``u_z`` vanishes; a sector is identified across its cuts by
:func:`~annulus.scenes.exact_sheet.cyclic_ties`.
"""

from __future__ import annotations

import numpy as np

from ..engine.constraints import AffineConstraint, Constraints
from .exact_sheet import VALUE, ExactInnerLame, substitute
from .lame import Lame, gauge_points
from .rims import tie_direction
from .scene import Scene


class ExactLame(ExactInnerLame):
    """The Lamé scene on :class:`~annulus.engine.exact.ExactProblem` (``problem = "lame"``).

    Same interface as :class:`~annulus.scenes.lame.Lame` (:meth:`constraint` of the tension
    ratio ``tau``, :meth:`initial_state`, :meth:`follow`); the space, the reference state
    and the cyclic ties are :class:`~annulus.scenes.exact_sheet.ExactInnerLame`'s.

    Parameters
    ----------
    scene : Scene
        The inputs, with ``kinematics = "exact"``; ``tension_in`` and ``tension_out`` in N/m.
    """

    # The path from tau = 0, its start and the rim tractions are FvK's: they only call
    # constraint, reference_state and the problem's membrane_load.
    initial_state = Lame.initial_state
    follow = Lame.follow
    set_tension_ratio = Lame.set_tension_ratio

    def __init__(self, scene: Scene) -> None:
        super().__init__(scene)
        mesh = self.mesh
        # Rim facets have both vertices on the rim's circle (a sector's cut facets do not).
        radius = np.hypot(*mesh.p)[mesh.facets]
        boundary = mesh.boundary_facets()
        inner = boundary[np.all(radius[:, boundary] < 1.0 + 1e-9, axis=0)]
        outer = boundary[np.all(radius[:, boundary] > 1.0 + scene.w - 1e-9, axis=0)]
        self.unit_traction_in = self.space.rim_load(inner)
        self.unit_traction_out = self.space.rim_load(outer)
        self.tau_max = scene.tension_in / scene.tension_out

    def _gauge(self, constraints: Constraints) -> dict[int, tuple[np.ndarray, np.ndarray, float]]:
        """Tie ``u . e_theta = 0`` at the gauge vertices; return the tied DOFs' definitions."""
        nodes = self.rim_nodes
        theta = np.arctan2(self.mesh.p[1, nodes], self.mesh.p[0, nodes]) % (2 * np.pi)
        defined = {}
        for i in gauge_points(theta, self.angle, self.copies):
            ux, uy = (int(self.space.dofs(k, [self.space.basis.nodal_dofs[VALUE, nodes[i]]])[0])
                      for k in "xy")
            a, b = -np.sin(theta[i]), np.cos(theta[i])  # u_theta = a u_x + b u_y = 0
            slave = tie_direction(constraints, ux, uy, a, b, 0.0)
            master, own, other = (uy, a, b) if slave == ux else (ux, b, a)
            defined[slave] = (np.array([master]), np.array([-other / own]), 0.0)
        return defined

    def constraint(self, tau: float) -> AffineConstraint:
        """The scene at tension ratio ``tau``: sets the rim tractions, returns the gauge.

        As :meth:`annulus.scenes.lame.Lame.constraint`: the constraint does not change with
        ``tau``, the load does, through :attr:`ExactProblem.membrane_load`.
        """
        self.set_tension_ratio(tau)
        constraints = Constraints(self.space.size)
        substitute(constraints, self.ties, self._gauge(constraints))
        constraints.zero_mean(self.rim_z)
        return constraints.build()
