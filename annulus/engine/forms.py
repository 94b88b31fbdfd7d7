"""The FvK energy, residual and tangent as small scikit-fem forms, one per term.

Notation (all integrals over the flat reference sheet ``Omega``):

    eps   = sym grad u + (grad w (x) grad w - grad w0 (x) grad w0) / 2
    kappa = grad grad (w - w0)
    N = C_Y eps,   M = C_B kappa            (plane-stress laws, :mod:`annulus.engine.material`)
    E[u, w] = 1/2 int N : eps + 1/2 int M : kappa - int p w

The first variation in a direction ``(v, z)`` is

    R = int N : sym grad v + int (N grad w) . grad z + int M : grad grad z - int p z,

and the second variation in directions ``(du, dw)`` and ``(v, z)`` is the sum of

    membrane_tangent   int C_Y sym grad du : sym grad v                (state independent)
    coupling_tangent   int C_Y sym(grad w (x) grad dw) : sym grad v    (and its transpose)
    slope_tangent      int C_Y sym(grad w (x) grad dw) : sym(grad w (x) grad z)
    stress_tangent     int (N grad dw) . grad z                         (geometric stiffness)
    bending_tangent    int C_B grad grad dw : grad grad z               (state independent)

State-dependent fields enter the forms as keyword arrays evaluated at the
quadrature points: ``grad_w`` (2, nel, nqp) and ``N`` (2, 2, nel, nqp).
Material parameters come in through the factories' ``material`` argument.
"""

from __future__ import annotations

from skfem import BilinearForm, Functional, LinearForm
from skfem.helpers import dd, ddot, dot, grad, mul, prod, sym_grad

from .kinematics import sym
from .material import Material, bending_moment, membrane_stress


def membrane_tangent(material: Material) -> BilinearForm:
    """Linear membrane stiffness ``int C_Y sym grad du : sym grad v dA``."""

    @BilinearForm
    def form(du, v, _):
        return ddot(membrane_stress(sym_grad(du), material), sym_grad(v))

    return form


def bending_tangent(material: Material) -> BilinearForm:
    """Bending stiffness ``int C_B grad grad dw : grad grad z dA`` (broken Hessians for Morley)."""

    @BilinearForm
    def form(dw, z, _):
        return ddot(bending_moment(dd(dw), material), dd(z))

    return form


def coupling_tangent(material: Material) -> BilinearForm:
    """Membrane-bending coupling ``int C_Y sym(grad w (x) grad dw) : sym grad v dA``.

    Trial functions are deflections ``dw``, test functions displacements ``v``.
    """

    @BilinearForm
    def form(dw, v, w):
        return ddot(membrane_stress(sym(prod(w.grad_w, grad(dw))), material), sym_grad(v))

    return form


def slope_tangent(material: Material) -> BilinearForm:
    """Stretching by slopes ``int C_Y sym(grad w (x) grad dw) : sym(grad w (x) grad z) dA``."""

    @BilinearForm
    def form(dw, z, w):
        d_eps = sym(prod(w.grad_w, grad(dw)))
        return ddot(membrane_stress(d_eps, material), sym(prod(w.grad_w, grad(z))))

    return form


@BilinearForm
def stress_tangent(dw, z, w):
    """Geometric (stress) stiffness ``int (N grad dw) . grad z dA``."""
    return dot(mul(w.N, grad(dw)), grad(z))


@LinearForm
def membrane_residual(v, w):
    """In-plane force balance ``int N : sym grad v dA``."""
    return ddot(w.N, sym_grad(v))


@LinearForm
def slope_residual(z, w):
    """Out-of-plane force of the membrane stress ``int (N grad w) . grad z dA``."""
    return dot(mul(w.N, w.grad_w), grad(z))


@LinearForm
def pressure_load(z, w):
    """Work of a transverse pressure ``int p z dA`` (``p`` in Pa)."""
    return w.p * z


def stretching_energy(material: Material) -> Functional:
    """Stretching energy ``1/2 int N : eps dA`` of a strain field ``eps``."""

    @Functional
    def form(w):
        return 0.5 * ddot(membrane_stress(w.eps, material), w.eps)

    return form


def bending_energy(material: Material) -> Functional:
    """Bending energy ``1/2 int M : kappa dA`` of a curvature field ``kappa``."""

    @Functional
    def form(w):
        return 0.5 * ddot(bending_moment(w.kappa, material), w.kappa)

    return form
