"""Buckling of a full disc under uniform radial compression: ``N_cr a^2 / D`` against Bessel roots.

A disc of radius ``a`` with the uniform prestress ``N = -N_0 I`` buckles at the smallest
``N_0`` of the pencil ``K_bending phi = N_0 L phi``, ``L = int grad phi . grad z`` (the
:mod:`annulus.engine.forms` bending form and the stress form with ``N = -I``).  The lowest
mode is axisymmetric; ``D w'''' + N_0 (Laplacian w) = 0`` with ``w`` regular at the centre
gives ``w = A J0(k r) + C``, ``k^2 = N_0 / D``, and the rim conditions give the coefficient
``lambda = (k a)^2``:

- clamped, ``w = w' = 0``: ``J1(k a) = 0``, so ``lambda = j_{1,1}^2 = 14.682``;
- simply supported, ``w = 0`` and ``M_rr = D (w'' + nu w' / r) = 0``: with
  ``w' = -A k J1``, ``w'' = -A k^2 (J0 - J1 / (k r))``, the moment condition is
  ``x J0(x) = (1 - nu) J1(x)`` at ``x = k a``; its first root gives ``lambda = x^2``
  (4.198 for ``nu = 0.3``, Timoshenko & Gere, Theory of elastic stability, sec. 9.2).

The simply supported disc is meshed by polygons; Morley's element converges to the curved
plate's value, not to a polygon-limit one (no Babuska paradox), which this case checks.
Run with ``annulus validate disc-buckling --bc clamped --nu 0.3``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla
from scipy.optimize import brentq
from scipy.special import j0, j1, jn_zeros
from skfem import Basis, ElementTriMorley, MeshTri, asm

from annulus.engine import forms
from annulus.engine.material import Material

BOUNDARY_CONDITIONS = ("clamped", "simple")


def exact_coefficient(bc: str, nu: float) -> float:
    """``N_cr a^2 / D`` of the disc from the Bessel-function conditions (module docstring)."""
    if bc == "clamped":
        return float(jn_zeros(1, 1)[0] ** 2)
    if bc == "simple":
        root = brentq(lambda x: x * j0(x) - (1.0 - nu) * j1(x), 1e-6, jn_zeros(0, 1)[0])
        return float(root**2)
    raise ValueError(f"bc must be one of {BOUNDARY_CONDITIONS}, got {bc!r}")


@dataclass
class DiscResult:
    """FE coefficient of one disc case."""

    bc: str
    nu: float
    refinements: int
    elements: int
    coefficient: float
    exact: float
    wall_s: float

    @property
    def rel_error(self) -> float:
        """``coefficient / exact - 1``."""
        return self.coefficient / self.exact - 1.0


def run(bc: str, nu: float, refinements: int = 5) -> DiscResult:
    """Morley FE ``N_cr a^2 / D`` of the unit disc (``refinements`` of skfem's circle mesh).

    Clamped fixes every boundary DOF (vertex values and edge-normal slopes); simply
    supported fixes the vertex values only, the moment condition being natural.
    """
    if bc not in BOUNDARY_CONDITIONS:
        raise ValueError(f"bc must be one of {BOUNDARY_CONDITIONS}, got {bc!r}")
    if not 1 <= refinements <= 7:
        raise ValueError(f"refinements must lie in 1..7 (7: 262144 triangles), got {refinements}")
    material = Material(nu=nu)
    start = time.perf_counter()
    basis = Basis(MeshTri.init_circle(refinements), ElementTriMorley(), intorder=4)
    K = asm(forms.bending_tangent(material), basis)
    L = -asm(forms.stress_tangent, basis, N=-np.broadcast_to(
        np.eye(2)[:, :, None, None], (2, 2, *basis.dx.shape)))
    boundary = basis.get_dofs()
    free = basis.complement_dofs(boundary.all("u") if bc == "simple" else boundary.all())
    values = spla.eigsh(K[free][:, free], k=1, M=L[free][:, free], sigma=0.0, which="LM",
                        v0=np.ones(free.size))[0]
    return DiscResult(bc, nu, refinements, basis.mesh.t.shape[1], float(values[0] / material.B),
                      exact_coefficient(bc, nu), time.perf_counter() - start)
