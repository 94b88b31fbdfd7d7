"""Vectorized assembly vs the scikit-fem forms: gold (``asm``) against fast (``TangentKernel``)."""

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import MeshTri, asm

from annulus.engine import forms
from annulus.engine.assembly import TangentKernel
from annulus.engine.fvk import FvKProblem
from annulus.engine.material import Material
from annulus.engine.space import FvKSpace

MATERIAL = Material(E=1.0e6, nu=0.3, t=1.0e-2)


def jittered_mesh(rng) -> MeshTri:
    """A 4 x 3 tensor mesh with interior nodes moved by up to 30% of a cell, so no two
    elements share a Jacobian and a wrong element-to-DOF map cannot hide."""
    mesh = MeshTri.init_tensor(np.linspace(0.0, 1.0, 5), np.linspace(0.0, 0.6, 4))
    interior = mesh.interior_nodes()
    points = mesh.p.copy()
    points[:, interior] += 0.3 * 0.2 * rng.uniform(-1.0, 1.0, (2, interior.size))
    return MeshTri(points, mesh.t)


def random_problem(rng, order: int) -> tuple[FvKSpace, FvKProblem]:
    space = FvKSpace(jittered_mesh(rng), order)
    w0 = 0.05 * rng.standard_normal(space.n_w)
    return space, FvKProblem(space, MATERIAL, w0=w0, assembly="forms")


def random_state(rng, space: FvKSpace) -> np.ndarray:
    """Displacements and slopes of sizes at which membrane, coupling and slope terms all matter."""
    return space.join(1e-2 * rng.standard_normal(space.n_u), 0.1 * rng.standard_normal(space.n_w))


def relative_error(fast, gold) -> float:
    """``max |fast - gold| / max |gold|`` for dense or sparse operands.

    An entry sums the quadrature points of at most 6 triangles (n ~ 100 terms), in another
    order on each side: a few n eps ~ 1e-13 of the largest entry bounds it (1e-12 below),
    and the reductions ``T^T K T`` sum only a few entries (1e-14, ~45 eps)."""
    diff = fast - gold
    if sp.issparse(diff):
        return abs(diff).max() / abs(gold).max()
    return np.max(np.abs(diff)) / np.max(np.abs(gold))


@pytest.mark.parametrize("order", [1, 2, 3])
def test_tangent_matches_the_forms(rng, order):
    space, problem = random_problem(rng, order)
    kernel = TangentKernel(space, MATERIAL, problem.K_membrane, problem.K_bending)
    x = random_state(rng, space)
    f = problem.fields(x)
    K = kernel.tangent(f.grad_w, f.N)
    assert K.shape == (space.size, space.size)
    assert relative_error(K, problem.tangent(x)) < 1e-12


@pytest.mark.parametrize("order", [1, 2, 3])
def test_state_blocks_match_the_forms(rng, order):
    """Block by block, so that a small block cannot hide behind the stiff membrane one."""
    space, problem = random_problem(rng, order)
    n_u, n_w = space.n_u, space.n_w
    zeros = sp.csr_matrix((n_u, n_u)), sp.csr_matrix((n_w, n_w))
    kernel = TangentKernel(space, MATERIAL, *zeros)
    f = problem.fields(random_state(rng, space))
    ub, wb = space.membrane_basis, space.bending_basis
    K_uw = asm(forms.coupling_tangent(MATERIAL), wb, ub, grad_w=f.grad_w)
    slope = asm(forms.slope_tangent(MATERIAL), wb, grad_w=f.grad_w)
    stress = asm(forms.stress_tangent, wb, N=f.N)
    K = kernel.tangent(f.grad_w, f.N)
    assert relative_error(K[:n_u, n_u:], K_uw) < 1e-12
    assert relative_error(K[n_u:, :n_u], K_uw.T) < 1e-12
    assert relative_error(K[n_u:, n_u:], slope + stress) < 1e-12
    assert abs(K[:n_u, :n_u]).max() == 0.0


def test_default_constant_blocks_are_the_problems(rng):
    space, problem = random_problem(rng, 2)
    x = random_state(rng, space)
    f = problem.fields(x)
    K = TangentKernel(space, MATERIAL).tangent(f.grad_w, f.N)
    assert relative_error(K, problem.tangent(x)) < 1e-12


@pytest.mark.parametrize("order", [1, 2, 3])
def test_residual_matches_the_forms(rng, order):
    space, problem = random_problem(rng, order)
    kernel = TangentKernel(space, MATERIAL, problem.K_membrane, problem.K_bending)
    x = random_state(rng, space)
    f = problem.fields(x)
    r_u, r_w = kernel.state_residual(f.grad_w, f.N)
    assert r_u.shape == (space.n_u,) and r_w.shape == (space.n_w,)
    ub, wb = space.membrane_basis, space.bending_basis
    assert relative_error(r_u, asm(forms.membrane_residual, ub, N=f.N)) < 1e-12
    assert relative_error(r_w, asm(forms.slope_residual, wb, N=f.N, grad_w=f.grad_w)) < 1e-12
    _, w = space.split(x)
    R = space.join(r_u, r_w + problem.K_bending @ (w - problem.w0) - problem.load)
    assert relative_error(R, problem.residual(x)) < 1e-12


@pytest.mark.parametrize("order", [1, 2, 3])
@pytest.mark.parametrize("bending", ["morley", "dkt"])
def test_gradients_match_the_interpolation(rng, order, bending):
    """The kernel's quadrature-point gradients against scikit-fem's ``interpolate``: each
    value sums at most 20 products (P3's vector basis) in another order, so a few n eps
    ~ 1e-14 of the largest value bounds the difference (1e-13 below)."""
    space = FvKSpace(jittered_mesh(rng), order, bending)
    kernel = TangentKernel(space, MATERIAL)
    u, w = space.split(random_state(rng, space))
    grad_u, grad_w = kernel.gradients(u, w)
    assert relative_error(grad_u, space.membrane_basis.interpolate(u).grad) < 1e-13
    assert relative_error(grad_w, space.bending_basis.interpolate(w).grad) < 1e-13
    fast = FvKProblem(space, MATERIAL, w0=0.05 * rng.standard_normal(space.n_w))
    gold = FvKProblem(space, MATERIAL, w0=fast.w0, assembly="forms")
    x = space.join(u, w)
    assert relative_error(fast.fields(x).eps, gold.fields(x).eps) < 1e-13
    # The stretching energy sums nel * nqp <= 300 non-negative point values in another
    # order (bound 300 eps = 6.7e-14 of the sum); the bending part is the same product.
    assert abs(fast.energy(x) - gold.energy(x)) < 1e-13 * abs(gold.energy(x))
    assert fast.fields(x).kappa is None
    assert relative_error(fast.fields(x, with_curvature=True).kappa,
                          gold.fields(x, with_curvature=True).kappa) == 0.0


def test_pattern_is_reused_across_states(rng):
    """Two states fill the same cached CSR structure; only ``data`` differs."""
    space, problem = random_problem(rng, 3)
    kernel = TangentKernel(space, MATERIAL, problem.K_membrane, problem.K_bending)
    indptr, indices = kernel.indptr, kernel.indices
    tangents = []
    for _ in range(2):
        x = random_state(rng, space)
        f = problem.fields(x)
        tangents.append(kernel.tangent(f.grad_w, f.N))
        assert relative_error(tangents[-1], problem.tangent(x)) < 1e-12
    first, second = tangents
    assert kernel.indptr is indptr and kernel.indices is indices
    for K in tangents:
        assert np.shares_memory(K.indptr, indptr) and np.shares_memory(K.indices, indices)
        assert K.has_canonical_format
    assert not np.shares_memory(first.data, second.data)
    assert not np.allclose(first.data, second.data)


def test_cached_pattern_cannot_be_edited_in_place(rng):
    space, problem = random_problem(rng, 1)
    kernel = TangentKernel(space, MATERIAL, problem.K_membrane, problem.K_bending)
    f = problem.fields(random_state(rng, space))
    K = kernel.tangent(f.grad_w, f.N)
    with pytest.raises(ValueError):
        K.indices[0] = 0


def sector_constraint(rng, space: FvKSpace):
    """Fixed DOFs, rotation-like ties with two masters and a zero mean: every kind of row of T."""
    from annulus.engine.constraints import Constraints

    n_u = space.n_u
    c = Constraints(space.size).fix([0, 1, 2], rng.standard_normal(3))
    c.tie(5, [6, 7], [np.cos(0.3), -np.sin(0.3)])
    c.tie(n_u + 4, [n_u + 9], [-1.0])
    c.zero_mean(np.arange(n_u + 10, n_u + 20))
    return c.build()


def test_reduced_tangent_equals_the_triple_product(rng):
    """``reduce_matrix`` (a cached map of K's values) against scipy's ``T^T K T``."""
    space, problem = random_problem(rng, 3)
    kernel = TangentKernel(space, MATERIAL, problem.K_membrane, problem.K_bending)
    constraint = sector_constraint(rng, space)
    T = constraint.T
    for _ in range(2):
        f = problem.fields(random_state(rng, space))
        K = kernel.tangent(f.grad_w, f.N)
        A = constraint.reduce_matrix(K)
        gold = (T.T @ K @ T).toarray()
        assert A.format == "csc" and A.has_canonical_format
        assert relative_error(A.toarray(), gold) < 1e-14
    # A later load step has a new AffineConstraint with the same T: the map is reused.
    again = type(constraint)(T.copy(), constraint.g + 1.0).reduce_matrix(K)
    assert np.shares_memory(again.indices, A.indices) and np.shares_memory(again.indptr, A.indptr)


def test_reduction_of_other_patterns(rng):
    """A K on another pattern (the forms' tangent, a non-canonical COO) gets its own map."""
    space, problem = random_problem(rng, 2)
    constraint = sector_constraint(rng, space)
    T = constraint.T
    K = problem.tangent(random_state(rng, space))
    gold = (T.T @ K @ T).toarray()
    assert relative_error(constraint.reduce_matrix(K).toarray(), gold) < 1e-14
    coo = K.tocoo()
    doubled = sp.coo_matrix((np.concatenate([coo.data, coo.data]) / 2,
                             (np.concatenate([coo.row, coo.row]),
                              np.concatenate([coo.col, coo.col]))), shape=K.shape)
    assert relative_error(constraint.reduce_matrix(doubled).toarray(), gold) < 1e-14
