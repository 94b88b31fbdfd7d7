"""The annular sheet every annulus scene shares: mesh, spaces, imperfection, sector, rings.

:class:`AnnularSheet` discretizes a :class:`~annulus.scenes.scene.Scene`: the (sector
of the) annulus ``1 <= r <= 1 + w``, the FvK spaces and problem, the stress-free
imperfection (:mod:`~annulus.scenes.imperfections`) and the cyclic ties of a sector
(:mod:`~annulus.scenes.symmetry`).  The loading, i.e. what the rims are made to do, is
the subclass's: :class:`~annulus.scenes.inner_lame.InnerLame` (a displaced inner rim)
and :class:`~annulus.scenes.lame.Lame` (rim tractions).
"""

from __future__ import annotations

import numpy as np

from ..engine.fvk import FvKProblem
from ..engine.mesh import annulus
from ..engine.space import FvKSpace
from .imperfections import imperfection_field
from .scene import Scene
from .symmetry import cyclic_ties, project_periodic, rotate_copies


class AnnularSheet:
    """The discretized annulus of a scene: mesh, spaces, FvK problem, rim DOF sets.

    With ``scene.sector = k`` only the sector ``0 <= theta <= Theta = 2 pi k / m`` is
    meshed and its two cuts are identified (cyclic symmetry,
    :func:`annulus.scenes.symmetry.cyclic_ties`).

    Parameters
    ----------
    scene : Scene
        The inputs.

    Attributes
    ----------
    inner_u : dict of int to ndarray
        Membrane DOFs on the inner rim, by component (0: x, 1: y), at the same locations.
    inner_w : ndarray
        State indices of the rim deflections whose mean a zero-mean condition removes.
    inner_bending : ndarray
        State indices of every bending DOF on the inner rim (values and slopes).
    ties : list
        Cyclic ties of a sector (empty for the full annulus).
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
        self.inner_u = {c: ub.get_dofs(inner).all(f"u^{c + 1}") for c in range(2)}
        inner_w = wb.get_dofs(inner).all("u")
        self.inner_bending = self.space.w_dofs(wb.get_dofs(inner).all())
        self.ties = [] if self.copies == 1 else cyclic_ties(self.space, self.angle)
        self.w0 = project_periodic(self.space, self.ties, lambda p: imperfection_field(scene, p))
        self.problem = FvKProblem(self.space, scene.material, w0=self.w0)
        slaves = {slave for slave, _, _ in self.ties}
        masters = {int(m) for _, ms, _ in self.ties for m in ms}
        # zero_mean eliminates the first DOF of the set, which must not be a tie's master.
        rim = [int(d) for d in self.space.w_dofs(inner_w) if d not in slaves]
        self.inner_w = np.array(sorted(rim, key=lambda d: d in masters))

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
