"""The vectorized exact-kinematics kernel (annulus.engine.exact): equal to its plain einsum
reference to round-off, a consistent in-plane linearization, and relax's skipped
factorizations."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg  # noqa: F401  (sp.linalg)

from annulus.engine import _exact_density as density
from annulus.engine import exact
from annulus.engine.constraints import Constraints
from annulus.engine.exact import ExactProblem, ExactSpace
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle

EPS = np.finfo(float).eps


def _w0(p):
    """A smooth stress-free deflection with its gradient and Hessian (a non-flat reference)."""
    x, y = p
    value = 0.1 * np.sin(x) * np.cos(y)
    grad = 0.1 * np.array([np.cos(x) * np.cos(y), -np.sin(x) * np.sin(y)])
    hess = 0.1 * np.array([[-np.sin(x) * np.cos(y), -np.cos(x) * np.sin(y)],
                           [-np.cos(x) * np.sin(y), -np.sin(x) * np.cos(y)]])
    return value, grad, hess


@pytest.fixture(scope="module")
def case():
    space = ExactSpace(rectangle(2.0, 1.0, 4, 2))
    problem = ExactProblem(space, Material(nu=0.3, t=0.05), w0=_w0)
    rng = np.random.default_rng(7)
    x = 0.05 * rng.standard_normal(space.size)
    return space, problem, x


def _entry_bounds(problem, v, c):
    """Per CSR entry: the number of products summed into it and the sum of their magnitudes.

    Each element contributes ``nqp * 25`` products ``dx D_js H_st D_lt`` to an entry of its
    matrix; the magnitudes are the reference kernel's sum with ``|D|``, ``|H|``.
    """
    hessian = density.hessian if c == 3 else density.hessian_inplane
    H = np.abs(hessian(v, problem._params)).reshape(c, 5, c, 5, *problem._dx.shape)
    D = np.abs(problem._D)
    local = np.einsum("eqjs,iskteq,eq,eqlt->eijkl", D, H, problem._dx, D, optimize=True)
    dofs = problem._patterns[c].local
    nl = dofs.shape[1]
    rows, cols = np.repeat(dofs, nl, axis=1).ravel(), np.tile(dofs, (1, nl)).ravel()
    n = c * problem.space.n
    magnitude = sp.csr_matrix((local.ravel(), (rows, cols)), shape=(n, n))
    elements = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
    return problem._dx.shape[1] * 25 * elements.max(), magnitude


@pytest.mark.parametrize("c", [2, 3])
def test_kernel_tangent_equals_the_einsum_reference_to_round_off(case, c):
    """_tangent (batched products, mirrored blocks, cached pattern) equals the plain einsum
    over all c^2 blocks with COO assembly: entrywise within n eps of the sum of the
    magnitudes of the n products summed into the entry."""
    _, problem, x = case
    v = problem.fields(x).v
    K, K_ref = problem._tangent(v, c), problem._tangent_reference(v, c)
    K_ref.sort_indices()
    assert np.array_equal(K.indptr, K_ref.indptr) and np.array_equal(K.indices, K_ref.indices)
    n_terms, magnitude = _entry_bounds(problem, v, c)
    difference = abs(K - K_ref)
    bound = n_terms * EPS * magnitude
    assert np.all(difference[difference.nonzero()] <= bound[difference.nonzero()])


@pytest.mark.parametrize("c", [2, 3])
def test_kernel_residual_equals_the_einsum_reference_to_round_off(case, c):
    """_residual (one batched product) equals the einsum reference within n eps of the sum of
    the magnitudes of its n = nqp * 5 * (elements at a DOF) products."""
    space, problem, x = case
    v = problem.fields(x).v
    r, r_ref = problem._residual(v, c), problem._residual_reference(v, c)
    g = np.abs(density.gradient(v, problem._params)[:5 * c]).reshape(c, 5, *problem._dx.shape)
    local = np.einsum("iseq,eq,eqjs->eij", g, problem._dx, np.abs(problem._D))
    dofs = problem._patterns[c].local.ravel()
    magnitude = np.bincount(dofs, local.ravel(), minlength=c * space.n)
    n_terms = problem._dx.shape[1] * 5 * np.bincount(dofs).max()
    assert np.all(np.abs(r - r_ref) <= n_terms * EPS * magnitude)


def test_in_plane_kernel_is_the_linearization_of_the_in_plane_residual(case):
    """Taylor test of the in-plane kernel: R_b(x + e d) - R_b(x) - e K_b d = O(e^2) for an
    in-plane direction d (measured rate 2 within 0.3); with K_b replaced by zero the
    remainder is only O(e)."""
    space, problem, x = case
    rng = np.random.default_rng(8)
    d = np.zeros(space.size)
    d[:2 * space.n] = rng.standard_normal(2 * space.n)
    R = problem._residual(problem.fields(x).v, 2)
    K = problem._tangent(problem.fields(x).v, 2)
    eps = np.array([1e-3, 5e-4, 2.5e-4])
    rem = [np.linalg.norm(problem._residual(problem.fields(x + e * d).v, 2) - R
                          - e * (K @ d[:2 * space.n])) for e in eps]
    rates = np.log2(np.array(rem[:-1]) / np.array(rem[1:]))
    assert np.all(np.abs(rates - 2.0) < 0.3)


def _clamped(space):
    edge = space.edge_dofs(space.mesh.facets_satisfying(lambda p: np.isclose(p[0], 0.0)))
    return Constraints(space.size).fix(np.concatenate([space.dofs(c, edge) for c in "xyz"]),
                                       0.0).build()


def test_relax_of_a_relaxed_block_costs_no_factorization(case, monkeypatch):
    """A second relax at the state a converged first one reached returns no increment and,
    its decrement estimated with the kept factorization being negligible, factorizes
    nothing; the first call's result is that of relax without the estimate (margin 0) to
    round-off of the energy."""
    space, _, x = case
    problem = ExactProblem(space, Material(nu=0.3, t=0.05), w0=_w0, relax_steps=20)
    constraint = _clamped(space)
    x = constraint.expand(constraint.restrict(0.2 * x))
    calls = []
    real = exact.factorize
    monkeypatch.setattr(exact, "factorize", lambda *a, **k: calls.append(1) or real(*a, **k))

    def relaxed(p, state):
        columns, eta = p.relax(state, constraint)
        y = constraint.restrict(state)
        y[columns] += eta
        return constraint.expand(y)

    x1 = relaxed(problem, x)
    first = len(calls)
    x2 = relaxed(problem, x1)
    assert first >= 1 and len(calls) == first
    assert np.array_equal(x2, x1)

    monkeypatch.setattr(exact, "RELAX_ESTIMATE_MARGIN", 0.0)
    reference = ExactProblem(space, Material(nu=0.3, t=0.05), w0=_w0, relax_steps=20)
    calls.clear()
    x1_ref = relaxed(reference, x)
    assert len(calls) >= first
    E, E_ref = problem.energy(x1), reference.energy(x1_ref)
    # what can differ is one skipped step, whose decrement is below 1e-16 |E|, and round-off
    assert abs(E - E_ref) <= (exact.RELAX_TOLERANCE * 1e-2 + 1e3 * EPS) * abs(E_ref)


def test_iteration_ratio_times_both_kinematics_at_equal_unknowns():
    """validation.exact_cost.iteration_ratio: the FvK sector is the one with the closest number
    of reduced unknowns (its neighbours are farther), every piece of the iteration is timed
    for both, and the ratios are exact over FvK of the reported medians."""
    from validation.exact_cost import ITERATION, _setup, iteration_ratio, ratio_markdown

    report = iteration_ratio(6, repeats=1)
    exact, fvk = report["exact"], report["fvk"]
    n = fvk["elements_per_wavelength"]
    gap = abs(fvk["unknowns"] - exact["unknowns"])
    for neighbour in (n - 1, n + 1):
        assert abs(_setup("fvk", neighbour).constraint(0.1).T.shape[1] - exact["unknowns"]) >= gap
    for piece in (*ITERATION, "iteration"):
        assert exact[piece] >= 0.0 and fvk[piece] > 0.0
        assert report["ratio"][piece] == exact[piece] / fvk[piece]
    assert exact["iteration"] >= max(exact[p] for p in ITERATION)
    assert "| iteration |" in ratio_markdown(report)


def test_relax_near_a_relaxed_block_factorizes_once(case, monkeypatch):
    """Near a relaxed block (a small in-plane perturbation of one), relax factorizes once and
    its later steps reuse that factorization (the decrement contracts as Newton's would);
    it still stops only where the block's Newton decrement r.K^-1 r, computed afresh, is
    within its tolerance (RELAX_TOLERANCE |E|; 10 % allowed for the reused factorization's
    estimate, which the contraction test keeps within about 1 %)."""
    space, _, x = case
    problem = ExactProblem(space, Material(nu=0.3, t=0.05), w0=_w0, relax_steps=20)
    constraint = _clamped(space)
    x = constraint.expand(constraint.restrict(0.2 * x))
    columns, eta = problem.relax(x, constraint)
    y = constraint.restrict(x)
    y[columns] += eta
    rng = np.random.default_rng(9)
    y[columns] += 1e-5 * np.abs(eta).max() * rng.standard_normal(columns.size)
    x = constraint.expand(y)
    decrement0 = _block_decrement(problem, constraint, x, columns)
    calls = []
    real = exact.factorize
    monkeypatch.setattr(exact, "factorize", lambda *a, **k: calls.append(1) or real(*a, **k))
    columns, eta = problem.relax(x, constraint)
    y[columns] += eta
    x = constraint.expand(y)
    assert len(calls) == 1
    tolerance = exact.RELAX_TOLERANCE * abs(problem.energy(x))
    assert decrement0 > 1e6 * tolerance  # the perturbation needs several steps
    assert _block_decrement(problem, constraint, x, columns) <= 1.1 * tolerance


def _block_decrement(problem, constraint, x, columns):
    """Newton decrement ``r . A^-1 r`` of the reduced in-plane block at ``x``."""
    R, K = problem.linearize(x)
    r = constraint.reduce(R)[columns]
    A = sp.csc_matrix(constraint.reduce_matrix(K))[columns][:, columns]
    return float(r @ sp.linalg.spsolve(A, r))


def test_path_ratio_counts_the_iterations_of_both_paths():
    """validation.exact_cost.path_ratio: both sectors follow the path, every Newton iteration
    linearizes once (predictors add more calls, never fewer), per iteration is the path's
    CPU over its iterations, and the problems' linearize is left as it was."""
    from validation.exact_cost import path_ratio

    report = path_ratio(6, delta_max=0.0005)
    for name in ("exact", "fvk"):
        r = report[name]
        assert r["steps"] >= 1 and r["iterations"] >= r["steps"]
        assert r["linearize_calls"] >= r["iterations"]
        assert r["per_iteration"] == r["cpu"] / r["iterations"] > 0.0
    assert abs(report["exact"]["unknowns"] - report["fvk"]["unknowns"]) < 0.1 * (
        report["exact"]["unknowns"])
    assert report["ratio"] == report["exact"]["per_iteration"] / report["fvk"]["per_iteration"]
