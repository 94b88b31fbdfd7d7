"""The inner-Lamé problem: an annulus whose inner rim is drawn onto a smaller cylinder.

The rim conditions at the inner rim (r = 1), by the scene key ``rim`` (the paper's
Methods contrast the three):

``"inner-lame"`` (default, the paper's)
    u_r = -Delta and u_theta = 0 at every membrane DOF, w free; the rigid vertical
    translation is removed by requiring the mean of the nodal deflections on the rim
    to vanish (``Constraints.zero_mean``), which pins no point and does not bias the shape.
``"clamped"``
    u_r = -Delta, u_theta = 0, and the deflection and its normal slope held at their
    stress-free values (w = w0, dw/dn = dw0/dn: every bending DOF on the rim), as a
    rim glued to a rigid ring (Mora & Boudaoud 2006).
``"slip"``
    u_r = -Delta only: the rim stays on the cylinder of radius 1 - Delta but may slide
    along it and lift off the plane (Pocivavsek et al. 2008).  The rigid rotation about
    the axis, a zero-energy mode, is removed by holding u_theta = 0 at one rim DOF (a
    gauge choice: FvK strains are linear in u, so no state's energy depends on it).

Outer rim (r = 1 + w): free.

:class:`InnerLame` adds the rim conditions at each Delta (built from
:mod:`~annulus.scenes.rims`) to the discretized annulus of
:class:`~annulus.scenes.sheet.AnnularSheet`.
"""

from __future__ import annotations

from collections.abc import Callable

from ..engine.constraints import AffineConstraint, Constraints
from ..solve.continuation import PathOptions, PathState, Step, follow
from ..solve.minimizer import NewtonOptions
from .rims import draw_onto_cylinder, slide_on_cylinder
from .sheet import AnnularSheet

#: Conjugate-gradient iterations of an inexact Newton step on the held factorization
#: (``NewtonOptions.krylov_iterations``) per kinematics: they pay where a factorization
#: costs most.  On the representative sector's whole path (``python -m
#: validation.inexact_newton``, docs/performance.md) 12 take 22 % less CPU than a
#: factorization at every iteration in exact kinematics and 12-18 % more in FvK.
KRYLOV_ITERATIONS = {"fvk": 0, "exact": 12}


class InnerLame(AnnularSheet):
    """The inner-Lamé scene: an :class:`AnnularSheet` whose inner rim is drawn in by Delta.

    Parameters
    ----------
    scene : Scene
        The inputs; ``scene.rim`` selects the rim condition.
    """

    def follow(
        self,
        on_step: Callable[[Step], None] | None = None,
        start: PathState | None = None,
        krylov_iterations: int | None = None,
        **path_options,
    ) -> list[Step]:
        """Follow the scene's branch of minima from the reference state to ``delta_max``.

        The scene's ``first_step`` and ``max_step`` and an energy floor of ``1e-6 B`` are
        used; ``path_options`` override fields of
        :class:`annulus.solve.continuation.PathOptions`, and ``krylov_iterations`` the
        kinematics' :data:`KRYLOV_ITERATIONS`.  See
        :func:`annulus.solve.continuation.follow` for ``on_step``, ``start`` and the errors.
        """
        scene = self.scene
        options = PathOptions(**{"first_step": scene.first_step, "max_step": scene.max_step,
                                 **path_options})
        if krylov_iterations is None:
            krylov_iterations = KRYLOV_ITERATIONS[scene.kinematics]
        newton = NewtonOptions(energy_scale=1e-6 * scene.material.B,
                               krylov_iterations=krylov_iterations)
        return follow(self.problem, self.constraint, scene.delta_max, self.reference_state(),
                      options, newton, on_step, start)

    def constraint(self, delta: float) -> AffineConstraint:
        """Inner rim drawn in by ``delta`` onto the cylinder of radius 1 - delta (scene ``rim``)."""
        constraints = Constraints(self.space.size)
        rim = self.scene.rim
        draw = slide_on_cylinder if rim == "slip" else draw_onto_cylinder
        fixed = draw(constraints, self.space.membrane_basis, self.inner_u, delta)
        if rim == "clamped":
            constraints.fix(self.inner_bending, self.w0[self.inner_bending - self.space.n_u])
            fixed.update(int(d) for d in self.inner_bending)
        for slave, masters, coefficients in self.ties:
            if slave not in fixed:
                constraints.tie(slave, masters, coefficients)
        if rim != "clamped":
            constraints.zero_mean(self.inner_w)
        return constraints.build()


