"""The inner-Lamé problem: an annulus whose inner rim is drawn onto a smaller cylinder.

Inner rim (r = 1): u_r = -Delta and u_theta = 0 at every membrane DOF, w free; the
rigid vertical translation is removed by requiring the mean of the nodal
deflections on the inner rim to vanish (``Constraints.zero_mean``), which pins no
point and does not bias the shape.  Outer rim (r = 1 + w): free.

:class:`InnerLame` puts together the pieces of :mod:`annulus.scenes`: the mesh and
spaces of a :class:`~annulus.scenes.scene.Scene`, its stress-free imperfection
(:mod:`~annulus.scenes.imperfections`), the cyclic ties of a sector
(:mod:`~annulus.scenes.symmetry`) and the rim conditions at each Delta.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..engine.constraints import AffineConstraint, Constraints
from ..engine.fvk import FvKProblem
from ..engine.mesh import annulus
from ..engine.space import FvKSpace
from ..solve.continuation import PathOptions, PathState, Step, follow
from ..solve.minimizer import NewtonOptions
from .imperfections import imperfection_field
from .scene import Scene
from .symmetry import cyclic_ties, project_periodic, rotate_copies


def draw_onto_cylinder(constraints: Constraints, basis, dofs: dict[int, np.ndarray],
                       delta: float) -> set[int]:
    """Fix ``u = -delta e_r`` at the rim's membrane ``dofs`` (by component); return them."""
    fixed = set()
    for k, trig in ((0, np.cos), (1, np.sin)):
        theta = np.arctan2(basis.doflocs[1, dofs[k]], basis.doflocs[0, dofs[k]])
        constraints.fix(dofs[k], -delta * trig(theta))
        fixed.update(int(d) for d in dofs[k])
    return fixed


class InnerLame:
    """The discretized scene: mesh, spaces, FvK problem and the boundary conditions at Delta.

    With ``scene.sector = k`` only the sector ``0 <= theta <= Theta = 2 pi k / m`` is
    meshed and its two cuts are identified (cyclic symmetry,
    :func:`annulus.scenes.symmetry.cyclic_ties`).

    Parameters
    ----------
    scene : Scene
        The inputs.
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.copies = 1 if scene.sector is None else scene.imposed_mode // scene.sector
        self.angle = 2 * np.pi / self.copies
        self.columns = scene.n_theta // self.copies
        self.mesh = annulus(scene.w, scene.n_r, self.columns, scene.grading,
                            sector=None if self.copies == 1 else self.angle)
        self.space = FvKSpace(self.mesh, scene.membrane_order, scene.bending)
        self.radii = np.unique(np.round(np.hypot(*self.mesh.p), 12))
        ub, wb = self.space.membrane_basis, self.space.bending_basis
        inner = self.mesh.facets_satisfying(lambda p: np.hypot(p[0], p[1]) < 1.0 + 1e-9)
        self._inner_u = {c: ub.get_dofs(inner).all(f"u^{c + 1}") for c in range(2)}
        inner_w = wb.get_dofs(inner).all("u")
        self._ties = [] if self.copies == 1 else cyclic_ties(self.space, self.angle)
        self.w0 = project_periodic(self.space, self._ties, lambda p: imperfection_field(scene, p))
        self.problem = FvKProblem(self.space, scene.material, w0=self.w0)
        slaves = {slave for slave, _, _ in self._ties}
        masters = {int(m) for _, ms, _ in self._ties for m in ms}
        # zero_mean eliminates the first DOF of the set, which must not be a tie's master.
        rim = [int(d) for d in self.space.w_dofs(inner_w) if d not in slaves]
        self._inner_w = np.array(sorted(rim, key=lambda d: d in masters))

    def follow(
        self,
        on_step: Callable[[Step], None] | None = None,
        start: PathState | None = None,
        **path_options,
    ) -> list[Step]:
        """Follow the scene's branch of minima from the reference state to ``delta_max``.

        The scene's ``first_step`` and ``max_step``, a saddle-escape amplitude of one
        thickness and an energy floor of ``1e-6 B`` are used; ``path_options`` override
        fields of :class:`annulus.solve.continuation.PathOptions`.  See
        :func:`annulus.solve.continuation.follow` for ``on_step``, ``start`` and the errors.
        """
        scene = self.scene
        options = PathOptions(**{"first_step": scene.first_step, "max_step": scene.max_step,
                                 "escape_amplitude": scene.t, **path_options})
        newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
        return follow(self.problem, self.constraint, scene.delta_max, self.reference_state(),
                      options, newton, on_step, start)

    def reference_state(self) -> np.ndarray:
        """The stress-free start: ``u = 0`` and ``w = w0``."""
        return self.space.join(np.zeros(self.space.n_u), self.w0)

    def ring(self, j: int) -> np.ndarray:
        """Node indices of ring ``j`` (0: inner rim, n_r: outer rim), by increasing theta.

        For a sector the node on the second cut is left out (it is the image of the first).
        """
        per_ring = self.columns if self.copies == 1 else self.columns + 1
        return j * per_ring + np.arange(self.columns)

    def full_ring(self, nodal: np.ndarray, j: int) -> np.ndarray:
        """Ring ``j`` of a nodal point field ``(2 or 3, n_nodes)`` over the full annulus.

        A sector's ring is rotated ``copies - 1`` times about the axis, which is exact for
        the cyclically symmetric state.
        """
        return rotate_copies(nodal[:, self.ring(j)], self.copies)

    def constraint(self, delta: float) -> AffineConstraint:
        """Inner rim drawn in by ``delta`` onto the cylinder of radius 1 - delta."""
        constraints = Constraints(self.space.size)
        fixed = draw_onto_cylinder(constraints, self.space.membrane_basis,
                                   self._inner_u, delta)
        for slave, masters, coefficients in self._ties:
            if slave not in fixed:
                constraints.tie(slave, masters, coefficients)
        constraints.zero_mean(self._inner_w)
        return constraints.build()


