"""The assembled FvK problem: energy, residual and tangent of a state vector.

State-independent matrices (linear membrane stiffness, bending stiffness) and
the load vector are assembled once in the constructor; each call to
:meth:`FvKProblem.linearize` assembles only the three state-dependent blocks,
by default with the vectorized kernel of :mod:`annulus.engine.assembly` (checked against
the scikit-fem forms, which remain available as ``assembly="forms"``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import asm

from . import forms
from .assembly import TangentKernel
from .constraints import AffineConstraint
from .kinematics import curvature, membrane_strain
from .linalg import factorize
from .material import Material, membrane_stress
from .space import FvKSpace


@dataclass
class Fields:
    """Quadrature-point fields of one state (arrays shaped like ``skfem.helpers`` fields).

    ``kappa`` is None unless asked for: the energy, residual and tangent take the
    bending part from the constant matrix ``K_bending``, so only the observables need it.
    """

    grad_w: np.ndarray
    eps: np.ndarray
    N: np.ndarray
    kappa: np.ndarray | None = None


class FvKProblem:
    """FvK sheet energy ``E(x)`` with its gradient and Hessian.

    Parameters
    ----------
    space : FvKSpace
        The membrane and bending spaces.
    material : Material
        Elastic moduli and thickness.
    w0 : ndarray, optional
        Stress-free initial deflection (bending DOFs); zero by default.
    pressure : float, optional
        Uniform transverse pressure ``p`` in Pa; its work ``int p w`` is subtracted.
    assembly : {"kernel", "forms"}
        How the state-dependent residual and tangent are assembled: the vectorized
        :class:`annulus.engine.assembly.TangentKernel` (fast, default) or the scikit-fem forms of
        :mod:`annulus.engine.forms` (the readable reference the kernel is tested against).
    """

    def __init__(
        self,
        space: FvKSpace,
        material: Material,
        w0: np.ndarray | None = None,
        pressure: float = 0.0,
        assembly: str = "kernel",
    ) -> None:
        if assembly not in ("kernel", "forms"):
            raise ValueError(f"assembly must be 'kernel' or 'forms', got {assembly!r}")
        self.space = space
        self.material = material
        self.w0 = np.zeros(space.n_w) if w0 is None else np.asarray(w0, dtype=float)
        if self.w0.shape != (space.n_w,):
            raise ValueError(f"w0 must have {space.n_w} bending DOFs, got shape {self.w0.shape}")
        ub, wb = space.membrane_basis, space.bending_basis
        self.K_membrane = asm(forms.membrane_tangent(material), ub).tocsr()
        self.K_bending = asm(forms.bending_tangent(material), wb).tocsr()
        self.load = asm(forms.pressure_load, wb, p=float(pressure)) if pressure else np.zeros(wb.N)
        #: Dead in-plane load on the membrane DOFs (N), e.g. rim tractions; a scene that
        #: steps a traction sets it before each solve (:class:`annulus.scenes.lame.Lame`).
        self.membrane_load = np.zeros(ub.N)
        self._membrane_factor: tuple[int, np.ndarray, object] | None = None
        self._kernel = (
            TangentKernel(space, material, self.K_membrane, self.K_bending)
            if assembly == "kernel" else None
        )
        w0_field = wb.interpolate(self.w0)
        self._grad_w0 = w0_field.grad
        self._hess_w0 = w0_field.hess

    def fields(self, x: np.ndarray, with_curvature: bool = False) -> Fields:
        """Strain, membrane stress (and curvature) of state ``x`` at the quadrature points."""
        u, w = self.space.split(x)
        if self._kernel is not None:
            grad_u, grad_w = self._kernel.gradients(u, w)
        else:
            grad_u = self.space.membrane_basis.interpolate(u).grad
            grad_w = self.space.bending_basis.interpolate(w).grad
        eps = membrane_strain(grad_u, grad_w, self._grad_w0)
        kappa = None
        if with_curvature:
            kappa = curvature(self.space.bending_basis.interpolate(w).hess, self._hess_w0)
        return Fields(grad_w, eps, membrane_stress(eps, self.material), kappa)

    def energy_parts(self, x: np.ndarray) -> dict[str, float]:
        """Stretching, bending and external-work parts of the energy (J)."""
        f = self.fields(x, with_curvature=True)
        _, w = self.space.split(x)
        basis = self.space.bending_basis
        return {
            "stretching": float(asm(forms.stretching_energy(self.material), basis, eps=f.eps)),
            "bending": float(asm(forms.bending_energy(self.material), basis, kappa=f.kappa)),
            "work": float(self.load @ w + self.membrane_load @ x[: self.space.n_u]),
        }

    def element_energies(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Stretching and bending energy of each element (J), for energy maps and ring sums."""
        f = self.fields(x, with_curvature=True)
        basis = self.space.bending_basis
        return {
            "stretching": forms.stretching_energy(self.material).elemental(basis, eps=f.eps),
            "bending": forms.bending_energy(self.material).elemental(basis, kappa=f.kappa),
        }

    def energy(self, x: np.ndarray) -> float:
        """Total energy ``E = stretching + bending - work`` (J)."""
        u, w = self.space.split(x)
        f = self.fields(x)
        if self._kernel is not None:
            stretching = self._kernel.stretching_energy(f.eps, f.N)
        else:
            stretching = asm(forms.stretching_energy(self.material), self.space.bending_basis,
                             eps=f.eps)
        dw = w - self.w0
        work = self.load @ w + self.membrane_load @ u
        return float(stretching + 0.5 * dw @ (self.K_bending @ dw) - work)

    def residual(self, x: np.ndarray) -> np.ndarray:
        """Gradient ``dE/dx`` (N for displacement DOFs, N m for slope DOFs)."""
        return self._residual(x, self.fields(x))

    def tangent(self, x: np.ndarray) -> sp.csr_matrix:
        """Hessian ``d^2E/dx^2``, symmetric; indefinite on unstable states."""
        return self._tangent(self.fields(x))

    def linearize(self, x: np.ndarray) -> tuple[np.ndarray, sp.csr_matrix]:
        """Residual and tangent at ``x``, sharing one evaluation of the fields."""
        f = self.fields(x)
        return self._residual(x, f), self._tangent(f)

    def relax(self, x: np.ndarray, constraint: AffineConstraint) -> tuple[np.ndarray, np.ndarray]:
        """Exact minimization over the membrane unknowns at fixed deflection.

        At fixed ``w`` the strain is affine in ``u``, so ``E`` is quadratic in ``u``
        and its minimizer is one solve with the constant membrane stiffness:
        ``T_u^T K_membrane T_u eta = -T_u^T R_u(x)``.  Newton steps are followed
        by this relaxation because the stiff membrane (``Y / B ~ 12 / t^2``)
        otherwise turns the small second-order errors of a step in ``w`` into
        huge stretching energies.

        Returns
        -------
        columns, eta : ndarray
            Reduced unknowns of the membrane block and their increment.
        """
        T = constraint.T
        key = hash((T.shape, T.indices.tobytes(), T.indptr.tobytes(), T.data.tobytes()))
        if self._membrane_factor is None or self._membrane_factor[0] != key:
            columns = constraint.columns_of(slice(0, self.space.n_u))
            T_u = constraint.T[: self.space.n_u][:, columns]
            factor = factorize(T_u.T @ self.K_membrane @ T_u)
            self._membrane_factor = (key, columns, (T_u, factor))
        _, columns, (T_u, factor) = self._membrane_factor
        r_u = self._state_residual(self.fields(x))[0] - self.membrane_load
        return columns, factor.solve(-(T_u.T @ r_u))

    def _residual(self, x: np.ndarray, f: Fields) -> np.ndarray:
        _, w = self.space.split(x)
        r_u, r_w = self._state_residual(f)
        r_w = r_w + self.K_bending @ (w - self.w0) - self.load
        return np.concatenate([r_u - self.membrane_load, r_w])

    def _state_residual(self, f: Fields) -> tuple[np.ndarray, np.ndarray]:
        if self._kernel is not None:
            return self._kernel.state_residual(f.grad_w, f.N)
        ub, wb = self.space.membrane_basis, self.space.bending_basis
        return (asm(forms.membrane_residual, ub, N=f.N),
                asm(forms.slope_residual, wb, N=f.N, grad_w=f.grad_w))

    def _tangent(self, f: Fields) -> sp.csr_matrix:
        if self._kernel is not None:
            return self._kernel.tangent(f.grad_w, f.N)
        ub, wb = self.space.membrane_basis, self.space.bending_basis
        K_uw = asm(forms.coupling_tangent(self.material), wb, ub, grad_w=f.grad_w)
        K_ww = (
            asm(forms.slope_tangent(self.material), wb, grad_w=f.grad_w)
            + asm(forms.stress_tangent, wb, N=f.N)
            + self.K_bending
        )
        return sp.bmat([[self.K_membrane, K_uw], [K_uw.T, K_ww]], format="csr")
