"""Plate benchmarks with known answers: membrane patch, linear Kirchhoff limit, large deflection."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from skfem import MeshTri, asm

from annulus.engine import forms
from annulus.engine.constraints import Constraints
from annulus.engine.fvk import FvKProblem
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.engine.space import FvKSpace
from annulus.solve.minimizer import NewtonOptions, minimize


def _jittered(mesh, amplitude):
    points = mesh.p.copy()
    interior = mesh.interior_nodes()
    points[:, interior] += amplitude * np.cos(5.0 * mesh.p[::-1, interior] + 0.3)
    return MeshTri(points, mesh.t)


def _clamped(space):
    """Immovable clamped edges: u = 0, w = 0 and dw/dn = 0 on the whole boundary."""
    facets = space.mesh.boundary_facets()
    constraints = Constraints(space.size)
    constraints.fix(space.membrane_basis.get_dofs(facets).all())
    constraints.fix(space.w_dofs(space.bending_basis.get_dofs(facets).all()))
    return constraints.build()


@pytest.mark.parametrize("order", [1, 2, 3])
def test_membrane_patch_uniform_strain(order):
    """Affine boundary displacement with a tilted plane w: the FvK strain is uniform and exact.

    For u = A x and w = g . x the strain is sym(A) + g (x) g / 2 everywhere, which
    every Lagrange order must reproduce to round-off on a distorted mesh.
    """
    space = FvKSpace(_jittered(rectangle(1.0, 1.0, 4, 4), 0.04), order)
    problem = FvKProblem(space, Material(E=1e6, nu=0.3, t=1e-2))
    A = np.array([[1e-3, 4e-4], [-2e-4, -6e-4]])
    g = np.array([0.02, -0.01])
    u_exact = space.interpolate_u(lambda p: np.einsum("ij,j...->i...", A, p))
    w_exact = space.project_w(lambda p: g[0] * p[0] + g[1] * p[1])
    facets = space.mesh.boundary_facets()
    u_dofs = space.membrane_basis.get_dofs(facets).all()
    constraints = Constraints(space.size).fix(u_dofs, u_exact[u_dofs])
    constraints.fix(space.w_dofs(np.arange(space.n_w)), w_exact)
    result = minimize(problem, np.zeros(space.size), constraints.build())
    assert result.converged
    eps = problem.fields(result.x).eps
    expected = 0.5 * (A + A.T) + 0.5 * np.outer(g, g)
    assert np.abs(eps - expected[:, :, None, None]).max() < 1e-12


def test_small_load_matches_linear_kirchhoff():
    """Under a tiny pressure the FvK deflection equals the linear Kirchhoff solution on the mesh.

    The nonlinear correction is O((w/t)^2); here w/t ~ 1e-4.
    """
    material = Material(E=1e6, nu=0.3, t=1e-2)
    space = FvKSpace(rectangle(1.0, 1.0, 16, 16), 2)
    q = 1e-4 * material.t * material.B / 0.00126  # centre deflection ~ 1e-4 t
    problem = FvKProblem(space, material, pressure=q)
    constraint = _clamped(space)
    result = minimize(problem, np.zeros(space.size), constraint)
    assert result.converged
    w_fvk = space.split(result.x)[1]
    wb = space.bending_basis
    free = constraint.columns_of(slice(space.n_u, space.size))
    T_w = constraint.T[space.n_u :][:, free]
    K = T_w.T @ problem.K_bending @ T_w
    load = T_w.T @ asm(forms.pressure_load, wb, p=q)
    w_linear = T_w @ spla.spsolve(K.tocsc(), load)
    assert np.abs(w_fvk - w_linear).max() < 1e-6 * np.abs(w_linear).max()


def test_morley_clamped_square_converges_at_second_order():
    """Centre deflection of a clamped unit square under uniform load, against the series value.

    w = 0.00126532 q a^4 / D (Timoshenko & Woinowsky-Krieger 1959, Table 35, give 0.00126;
    the extra digits are from Taylor & Govindjee, Commun. Numer. Meth. Eng. 20 (2004) 757).
    Morley's displacement error is O(h^2).
    """
    material = Material(E=1e6, nu=0.3, t=1e-2)
    errors = []
    for n in (8, 16, 32):
        space = FvKSpace(rectangle(1.0, 1.0, n, n), 1)
        wb = space.bending_basis
        K = asm(forms.bending_tangent(material), wb)
        load = asm(forms.pressure_load, wb, p=1.0)
        free = wb.complement_dofs(wb.get_dofs(space.mesh.boundary_facets()).all())
        w = np.zeros(wb.N)
        w[free] = spla.spsolve(K[free][:, free].tocsc(), load[free])
        centre = np.argmin(np.linalg.norm(space.mesh.p - 0.5, axis=0))
        exact = 0.00126532 / material.B
        errors.append(abs(w[centre] - exact) / exact)
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((rates > 1.7) & (rates < 2.3)), rates
    assert errors[-1] < 0.03, errors


def test_large_deflection_cubic_stiffening():
    """Clamped immovable circular plate: load grows like w0 + (2.6/5.33) w0^3 / t^2.

    Timoshenko & Woinowsky-Krieger (1959), §97, Eq. (232), energy method for nu = 0.3:
    q a^4 / (E t^4) = 5.33/(1 - nu^2) (w0/t) + 2.6/(1 - nu^2) (w0/t)^3.
    Dividing by the FE linear stiffness removes the mesh error of the linear part; the
    stiffening factor q / q_linear = 1 + (2.6/5.33)(w0/t)^2 is compared near w0/t = 1,
    where the approximation is stated to be accurate to a few percent.
    """
    material = Material(E=1.0, nu=0.3, t=0.01)
    space = FvKSpace(MeshTri.init_circle(3), 3)
    constraint = _clamped(space)
    centre = np.argmin(np.linalg.norm(space.mesh.p, axis=0))
    x = np.zeros(space.size)
    deflections = []
    loads = [0.25, 2.0, 8.0]
    for load in loads:
        problem = FvKProblem(space, material, pressure=load * material.E * material.t**4)
        result = minimize(problem, x, constraint, NewtonOptions(energy_scale=1e-20))
        assert result.converged
        x = result.x
        deflections.append(space.split(x)[1][centre] / material.t)
    linear_stiffness = loads[0] / deflections[0]
    for load, z in zip(loads[1:], deflections[1:], strict=True):
        stiffening = load / (linear_stiffness * z)
        expected = 1.0 + 2.6 / 5.33 * z**2
        assert abs(stiffening - expected) < 0.05 * expected, (z, stiffening, expected)
    assert deflections[-1] > 0.8, "the test must reach the nonlinear regime w0 ~ t"
