"""Cyclic symmetry: a sector of the annulus whose two cuts are identified.

A sector ``0 <= theta <= Theta`` carries a cyclically symmetric state when every DOF
on the cut ``theta = Theta`` equals its image on ``theta = 0``: deflections and Morley
normal slopes are equal (up to the sign of the global edge orientation), and the
in-plane displacements and the DKT vertex gradients ``(w_x, w_y)`` are rotated,
``u(Theta) = R(Theta) u(0)``.
"""

from __future__ import annotations

import numpy as np
from skfem import BilinearForm, LinearForm, asm

from ..engine.constraints import Constraints
from ..engine.linalg import factorize
from ..engine.space import FvKSpace

#: A tie ``x[slave] = coefficients . x[masters]``.
Tie = tuple[int, np.ndarray, np.ndarray]


def cyclic_ties(space: FvKSpace, angle: float) -> list[Tie]:
    """``(slave, masters, coefficients)`` identifying the cut ``theta = angle`` with ``0``.

    Parameters
    ----------
    space : FvKSpace
        Spaces on a sector mesh whose cuts lie on ``theta = 0`` and ``theta = angle``.
    angle : float
        Opening angle of the sector (rad).
    """
    mesh = space.mesh
    ub, wb = space.membrane_basis, space.bending_basis
    on_first = mesh.facets_satisfying(lambda p: np.abs(p[1]) < 1e-10)
    on_second = mesh.facets_satisfying(
        lambda p: np.abs(-np.sin(angle) * p[0] + np.cos(angle) * p[1]) < 1e-10
    )

    def by_radius(dofs, locations):
        return {float(np.hypot(*locations[:, d])): d for d in dofs}

    def at(table, radius):
        # Nearest, not rounded, radii: a rounded key splits images that straddle a rounding
        # boundary (e.g. 1.0235546875 on a w = 0.67 sector with 128 rows).
        nearest = min(table, key=lambda r: abs(r - radius))
        if abs(nearest - radius) > 1e-9:
            raise ValueError(f"no DOF on the first cut at radius {radius}")
        return table[nearest]

    ties = []
    c, s = np.cos(angle), np.sin(angle)
    masters = [by_radius(ub.get_dofs(on_first).all(f"u^{k + 1}"), ub.doflocs) for k in range(2)]
    rotation = np.array([[c, -s], [s, c]])
    for k in range(2):
        for radius, slave in by_radius(ub.get_dofs(on_second).all(f"u^{k + 1}"),
                                       ub.doflocs).items():
            ties.append((slave, np.array([at(masters[0], radius), at(masters[1], radius)]),
                         rotation[k]))
    names = set(wb.elem.dofnames)
    if names == {"u", "u_x", "u_y"}:
        # DKT: the vertex gradient is a vector and turns with the sector, like u.
        w_masters = [by_radius(wb.get_dofs(on_first).all(name), wb.doflocs)
                     for name in ("u", "u_x", "u_y")]
        for k, name in enumerate(("u", "u_x", "u_y")):
            for radius, slave in by_radius(wb.get_dofs(on_second).all(name),
                                           wb.doflocs).items():
                if k == 0:
                    masters, coefficients = [at(w_masters[0], radius)], np.array([1.0])
                else:
                    masters = [at(w_masters[1], radius), at(w_masters[2], radius)]
                    coefficients = rotation[k - 1]
                ties.append((space.n_u + slave, space.n_u + np.array(masters), coefficients))
        return ties
    if names != {"u", "u_n"}:
        raise ValueError(f"cyclic ties know Morley and DKT DOFs, not {sorted(names)}")
    # Edge-normal DOF signs: a linear function whose normal derivative on the cut is +1.
    sign_first = space.project_w(lambda p: p[1])
    sign_second = space.project_w(lambda p: -s * p[0] + c * p[1])
    for name, sign in (("u", False), ("u_n", True)):
        first = by_radius(wb.get_dofs(on_first).all(name), wb.doflocs)
        second = by_radius(wb.get_dofs(on_second).all(name), wb.doflocs)
        for radius, slave in second.items():
            master = at(first, radius)
            factor = np.sign(sign_second[slave] * sign_first[master]) if sign else 1.0
            ties.append((space.n_u + slave, np.array([space.n_u + master]),
                         np.array([factor])))
    return ties


def project_periodic(space: FvKSpace, ties: list[Tie], fun) -> np.ndarray:
    """L2 projection of ``fun`` onto the bending space restricted by the cyclic ``ties``.

    Projecting a sector without the ties would treat the cuts as boundaries and give
    a different field near them than the full annulus does; within the tied space the
    projection of an ``m``-periodic function equals the full annulus' projection.
    """
    if not ties:
        return space.project_w(fun)
    wb = space.bending_basis
    constraints = Constraints(space.size)
    for slave, masters, coefficients in ties:
        constraints.tie(slave, masters, coefficients)
    tied = constraints.build()
    columns = tied.columns_of(slice(space.n_u, space.size))
    T_w = tied.T[space.n_u :][:, columns]
    mass = asm(BilinearForm(lambda u, v, _: u * v), wb)
    load = asm(LinearForm(lambda v, w: fun(w.x) * v), wb)
    return T_w @ factorize(T_w.T @ mass @ T_w).solve(T_w.T @ load)


def rotate_copies(part: np.ndarray, copies: int) -> np.ndarray:
    """A sector's nodal point field ``(2 or 3, n)`` rotated ``copies - 1`` times about the axis.

    Exact for a cyclically symmetric state; the copies are concatenated by increasing angle.
    """
    angle = 2 * np.pi / copies
    out = []
    for k in range(copies):
        c, s = np.cos(k * angle), np.sin(k * angle)
        rotated = part.copy()
        rotated[0], rotated[1] = c * part[0] - s * part[1], s * part[0] + c * part[1]
        out.append(rotated)
    return np.hstack(out)
