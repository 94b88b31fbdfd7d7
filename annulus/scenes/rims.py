"""Rim conditions on the membrane DOFs of a rim: drawn onto a cylinder, sliding on it, tied.

The constraints every scene builds its rims from (:mod:`~annulus.scenes.inner_lame`,
:mod:`~annulus.scenes.lame`, :mod:`~annulus.scenes.buckling` and the exact scenes).  They
act on an :class:`~annulus.engine.constraints.Constraints` and know nothing of scenes.
"""

from __future__ import annotations

import numpy as np

from ..engine.constraints import Constraints


def draw_onto_cylinder(constraints: Constraints, basis, dofs: dict[int, np.ndarray],
                       delta: float) -> set[int]:
    """Fix ``u = -delta e_r`` at the rim's membrane ``dofs`` (by component); return them."""
    fixed = set()
    for k, trig in ((0, np.cos), (1, np.sin)):
        theta = np.arctan2(basis.doflocs[1, dofs[k]], basis.doflocs[0, dofs[k]])
        constraints.fix(dofs[k], -delta * trig(theta))
        fixed.update(int(d) for d in dofs[k])
    return fixed


def slide_on_cylinder(constraints: Constraints, basis, dofs: dict[int, np.ndarray],
                      delta: float) -> set[int]:
    """Impose ``u . e_r = -delta`` at the rim's membrane ``dofs``; return the constrained DOFs.

    At each rim point the component with the larger direction cosine is tied to the
    other, ``u_x = (-delta - u_y sin theta) / cos theta`` or the converse, so no tie
    divides by a small number.  The rigid rotation is fixed at the point nearest
    ``theta = 0``, where ``u = -delta e_r`` is prescribed.
    """
    theta = np.arctan2(basis.doflocs[1, dofs[0]], basis.doflocs[0, dofs[0]])
    pinned = int(np.argmin(np.abs(theta)))
    fixed = draw_onto_cylinder(constraints, basis,
                               {k: dofs[k][pinned : pinned + 1] for k in range(2)}, delta)
    for i, angle in enumerate(theta):
        if i == pinned:
            continue
        fixed.add(tie_direction(constraints, int(dofs[0][i]), int(dofs[1][i]),
                                np.cos(angle), np.sin(angle), -delta))
    return fixed


def tie_direction(constraints: Constraints, ux: int, uy: int, a: float, b: float,
                  value: float) -> int:
    """Impose ``a u_x + b u_y = value`` by tying the component of larger ``|coefficient|``.

    Returns the tied (eliminated) DOF; no tie divides by the smaller coefficient.
    """
    if abs(a) >= abs(b):
        constraints.tie(ux, np.array([uy]), np.array([-b / a]), value / a)
        return ux
    constraints.tie(uy, np.array([ux]), np.array([-a / b]), value / b)
    return uy
