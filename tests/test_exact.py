"""Geometrically exact kinematics (annulus.engine.exact): generated derivatives, Taylor tests,
exact interpolation, frame invariance and the validations of docs/exact.md (fast variants)."""

import json

import numpy as np
import pytest

from annulus.cli import main
from annulus.engine import _exact_density as density
from annulus.engine.exact import ExactProblem, ExactSpace
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from validation.exact_roll import RollCase, run_cantilever, run_roll

PARAMS_FLAT = (2.0, 0.3, 0.3, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0)


def _quintic(p):
    """A polynomial displacement of degree 5 (in the Argyris space) with its derivatives."""
    x, y = p
    one = np.ones_like(x)
    value = np.array([x**5 + x * y**4, x**2 * y**3, 0.3 * y**5 - x * y])
    grad = np.array([[5 * x**4 + y**4, 4 * x * y**3], [2 * x * y**3, 3 * x**2 * y**2],
                     [-y, 1.5 * y**4 - x]])
    hess = np.array([[[20 * x**3, 4 * y**3], [4 * y**3, 12 * x * y**2]],
                     [[2 * y**3, 6 * x * y**2], [6 * x * y**2, 6 * x**2 * y]],
                     [[0 * x, -one], [-one, 6 * y**3]]])
    return value, grad, hess


@pytest.fixture(scope="module")
def small():
    space = ExactSpace(rectangle(2.0, 1.0, 4, 2))
    return space, ExactProblem(space, Material(nu=0.3, t=0.05))


def test_generated_gradient_and_hessian_match_central_differences():
    """d/dv of the sympy-generated density against O(eps^2) central differences."""
    rng = np.random.default_rng(1)
    v = rng.normal(size=(15, 7)) * 0.3
    v[0] += 1.0
    v[6] += 1.0
    W = lambda a: density.stretching(a, PARAMS_FLAT) + density.bending(a, PARAMS_FLAT)  # noqa: E731
    g, H = density.gradient(v, PARAMS_FLAT), density.hessian(v, PARAMS_FLAT)
    eps = 1e-6
    for k in range(15):
        e = np.zeros((15, 1))
        e[k] = eps
        assert np.allclose((W(v + e) - W(v - e)) / (2 * eps), g[k], rtol=1e-7, atol=1e-7)
        gp, gm = density.gradient(v + e, PARAMS_FLAT), density.gradient(v - e, PARAMS_FLAT)
        dg = (gp - gm) / (2 * eps)
        assert np.allclose(dg, H[:, k], rtol=1e-6, atol=1e-6)
    assert np.allclose(H, H.transpose(1, 0, 2), rtol=1e-12, atol=1e-12)


def test_nodal_interpolation_reproduces_a_quintic_exactly(small):
    """Values, gradients and Hessians of the interpolant of a quintic equal it to round-off."""
    space, _ = small
    x = space.interpolate(_quintic)
    value, grad, hess = _quintic(space.basis.global_coordinates().value)
    # scikit-fem builds each Argyris basis from the inverse of a power-basis matrix in global
    # coordinates: measured at most 7e-10 (values), 9e-10 (gradients), 3.3e-9 (Hessians)
    # under the conditions of docs/contributing_tests.md; the bounds leave 10x or more.
    for i, u in enumerate(space.split(x) * space.scale):
        f = space.basis.interpolate(u)
        assert np.abs(f.value - value[i]).max() < 1e-8
        assert np.abs(f.grad - grad[i]).max() < 1e-8
        assert np.abs(f.hess - hess[i]).max() < 4e-8


def test_taylor_remainders_of_energy_and_residual(small):
    """E(x + e d) - E - e R.d - e^2/2 d.K d = O(e^3); R(x + e d) - R - e K d = O(e^2)."""
    space, problem = small
    rng = np.random.default_rng(0)
    x = 0.05 * rng.standard_normal(space.size)
    d = rng.standard_normal(space.size)
    E0 = problem.energy(x)
    R, K = problem.linearize(x)
    eps = np.array([1e-3, 5e-4, 2.5e-4])
    dKd = d @ (K @ d)
    second = [abs(problem.energy(x + e * d) - E0 - e * R @ d - 0.5 * e**2 * dKd) for e in eps]
    first = [np.linalg.norm(problem.residual(x + e * d) - R - e * (K @ d)) for e in eps]
    for rem, order in ((second, 3), (first, 2)):
        rates = np.log2(np.array(rem[:-1]) / np.array(rem[1:]))
        assert np.all(np.abs(rates - order) < 0.3), rates


def test_tangent_is_symmetric(small):
    space, problem = small
    x = 0.05 * np.random.default_rng(2).standard_normal(space.size)
    K = problem.tangent(x)
    # K_ij and K_ji sum the same products over the 16 quadrature points of <= 6 triangles (n ~ 100)
    # in other orders: a few n eps of the largest entry.
    assert abs(K - K.T).max() <= 1e-12 * abs(K).max()


def test_rigid_rotation_costs_no_energy(small):
    """Frame invariance, which FvK lacks: phi = Q X + c has E = 0 and K = 0 exactly."""
    space, problem = small
    a = 0.7
    Q = np.array([[np.cos(a), 0.0], [0.0, 1.0], [np.sin(a), 0.0]])

    def rotated(p):
        n = p.shape[1]
        value = Q @ p - np.vstack([p, np.zeros(n)]) + np.array([[0.1], [0.2], [0.3]])
        grad = np.repeat((Q - np.eye(3, 2))[:, :, None], n, axis=2)
        return value, grad, np.zeros((3, 2, 2, n))

    x = space.interpolate(rotated)
    # The computed strain is the basis's gradient round-off delta_g (~4e-11 here), the
    # curvature its Hessian round-off delta_h: E / (Y A) ~ delta_g^2 + (B / Y) delta_h^2, and
    # R_i / K_ii ~ delta_g h + (B / Y) delta_h (a scaled basis function's gradient ~ 1 / h).
    fields = [space.basis.interpolate(space.scale * c) for c in space.split(x)]
    delta_g = max(np.abs(f.grad - g[:, None, None]).max()
                  for f, g in zip(fields, Q - np.eye(3, 2), strict=True))
    delta_h = max(np.abs(f.hess).max() for f in fields)
    ratio = problem.material.B / problem.material.Y
    assert problem.energy(x) / (problem.material.Y * 2.0) < 4 * (delta_g**2 + ratio * delta_h**2)
    assert np.abs(problem.residual(x)).max() < 4 * (delta_g * space.h + ratio * delta_h) * np.abs(
        problem.tangent(x)).max()
    assert problem.energy(np.zeros(space.size)) == 0.0


def test_full_roll_closes_into_a_circle_with_the_bending_energy():
    """nu = 0, 16 x 4: E = B kappa^2 L b / 2 (1 - t^2/12) within 1e-6, circularity <= 1e-6."""
    case = RollCase()
    out = run_roll(case, kappa=1.0)
    assert all(s.converged for s in out.solves)
    assert abs(out.rel_error) < 1e-6
    plain = 0.5 * case.material.B * case.length * case.width
    assert abs(out.energy / plain - 1.0) < 1e-6
    assert out.circularity <= 1e-6


def test_cantilever_rolled_by_its_end_follows_the_elastica():
    """-U/L = 1 - sin(theta)/theta, W/L = (1 - cos(theta))/theta and M = EI theta / L."""
    out = run_cantilever(RollCase(), levels=3, steps_per_level=1)
    thetas = [v.theta for v in out.levels]
    assert thetas == pytest.approx([2 * np.pi / 3, 4 * np.pi / 3, 2 * np.pi], rel=1e-12)
    assert out.max_error < 1e-3
    for v in out.levels:
        assert v.moment == pytest.approx(v.moment_exact, rel=1e-3)


def test_cli_exact_roll_json_adds_circularity(capsys):
    assert main(["validate", "cylinder", "--kinematics", "exact", "--roll", "1.0", "--nu", "0",
                 "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert set(record) == {"energy", "exact", "rel_error", "wall_s", "E", "nu", "t", "circularity"}
    assert abs(record["rel_error"]) < 1e-6 and record["circularity"] <= 1e-6


def test_cli_cantilever_json(capsys):
    assert main(["validate", "cantilever", "--kinematics", "exact", "--levels", "3", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert set(record) == {"length", "EI", "levels"} and len(record["levels"]) == 3
    for level in record["levels"]:
        assert set(level) == {"moment", "u_tip", "w_tip", "u_exact", "w_exact"}
        assert abs(level["u_tip"] - level["u_exact"]) < 1e-3 * record["length"]
        assert abs(level["w_tip"] - level["w_exact"]) < 1e-3 * record["length"]


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["cylinder", "--kinematics", "exact", "--roll", "0"], "--roll"),
        (["cylinder", "--kinematics", "exact", "--roll", "1.5"], "--roll"),
        (["cylinder", "--kinematics", "exact", "--t", "0"], "t (thickness)"),
        (["cylinder", "--kinematics", "exakt"], "--kinematics"),
        (["cantilever", "--kinematics", "fvk"], "--kinematics exact"),
        (["cantilever", "--levels", "2"], "--levels"),
    ],
)
def test_cli_exact_bad_input_gives_one_line_and_exit_2(capsys, argv, needle):
    assert main(["validate", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1


def test_fvk_limit_small_slopes():
    """Anticlastic cylinder (nu = 0.475) at kappa = 0.01 (slopes <= 0.063): exact and FvK agree.

    Both on the same graded 8 x 4 mesh, Argyris bending, the same end conditions; the
    remaining 0.56 % is discretization of the in-plane fields (P3 against Argyris): it
    halves on the 16 x 8 mesh (docs/exact.md).
    """
    from validation.cylinder import CylinderCase, run

    material = Material(nu=0.475)
    fvk = run(CylinderCase(material=material, kappa=0.01, nx=8, ny=4, grading=0.6,
                           bending="argyris"))
    exact = run_roll(RollCase(material=material, nx=8, ny=4, grading=0.6, load_steps=1,
                              free_normal_normal=False, fvk_ends=True), kappa=0.01)
    assert fvk.rel_error < -0.1  # the layers are there: -10.6 % against B kappa^2 L b / 2
    assert exact.energy == pytest.approx(fvk.energy, rel=1e-2)


def test_relax_lowers_the_energy_over_the_in_plane_block(small):
    """The cheap replacement of FvK's exact membrane relaxation only ever lowers E."""
    from annulus.engine.constraints import Constraints

    space, problem = small
    rng = np.random.default_rng(3)
    x = 0.01 * rng.standard_normal(space.size)
    edge = space.edge_dofs(space.mesh.facets_satisfying(lambda p: np.isclose(p[0], 0.0)))
    clamp = np.concatenate([space.dofs(c, edge) for c in "xyz"])
    constraint = Constraints(space.size).fix(clamp, 0.0).build()
    x = constraint.expand(constraint.restrict(x))
    columns, eta = problem.relax(x, constraint)
    assert columns.size == 2 * (space.n - edge.size) and np.any(eta != 0.0)
    dy = np.zeros(constraint.T.shape[1])
    dy[columns] = eta
    assert problem.energy(x + constraint.T @ dy) < 0.5 * problem.energy(x)


def test_relax_assembles_the_in_plane_block_of_the_full_tangent(small):
    """relax assembles only the (u_x, u_y) block (hessian_inplane, its own pattern): it is
    the full residual's and tangent's in-plane part, and the relaxed state is stationary
    over that block whatever order relax lists its unknowns in."""
    from annulus.engine.constraints import Constraints

    space, problem = small
    rng = np.random.default_rng(4)
    x = 0.01 * rng.standard_normal(space.size)
    v = problem.fields(x).v
    H = density.hessian(v, problem._params)
    # a separate common-subexpression elimination: equal to round-off, not bitwise
    assert np.abs(density.hessian_inplane(v, problem._params) - H[:10, :10]).max() <= (
        1e-13 * np.abs(H[:10, :10]).max())
    n = 2 * space.n
    R, K = problem.linearize(x)
    K_b = problem._tangent(v, components=2)
    assert abs(K_b - K[:n, :n]).max() <= 1e-14 * abs(K).max()
    assert np.abs(problem._residual(v, components=2) - R[:n]).max() <= 1e-14 * np.abs(R).max()
    edge = space.edge_dofs(space.mesh.facets_satisfying(lambda p: np.isclose(p[0], 0.0)))
    constraint = Constraints(space.size).fix(np.concatenate([space.dofs(c, edge) for c in "xyz"]),
                                             0.0).build()
    x = constraint.expand(constraint.restrict(x))
    problem.relax_steps = 20
    try:
        columns, eta = problem.relax(x, constraint)
    finally:
        problem.relax_steps = 3
    y = constraint.restrict(x)
    y[columns] += eta
    relaxed, K_r = problem.linearize(constraint.expand(y))
    r = constraint.reduce(relaxed)
    # relax stops once r K^-1 r <= 1e-14 |E|, or once a step no longer lowers E, whose sum of
    # n quadrature points resolves ~4 n eps |E|: so |r|^2 <= lambda_max max(2e-14, 8 n eps) |E|,
    # lambda_max <= the block's row-sum norm; the bound stays far below the unrelaxed |R|.
    block = constraint.reduce_matrix(K_r)[columns][:, columns]
    floor = max(2e-14, 8 * space.basis.dx.size * np.finfo(float).eps)
    bound = np.sqrt(floor * problem.energy(constraint.expand(y)) * abs(block).sum(axis=1).max())
    assert np.abs(r[columns]).max() < bound < 1e-5 * np.abs(constraint.reduce(R)).max()


def test_cost_pieces_of_a_small_sector():
    """validation.exact_cost's measurement (docs/exact.md, Cost) on a 6-per-wavelength sector:
    relax's reverse Cuthill-McKee order fills less than the component-major one (measured
    111 308 against 117 940 nonzeros of L + U here; 3 598 464 against 4 862 872 at 24)."""
    from validation.exact_cost import pieces

    out = pieces(6)
    assert out["unknowns"] == 1073 and out["nnz"] > out["unknowns"]
    assert all(out[k] > 0 for k in ("energy", "linearize", "factorize", "relax"))
    assert out["lu_nnz_inplane"] < out["lu_nnz_inplane_component_major"]
