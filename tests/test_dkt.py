"""The discrete Kirchhoff triangle: element, FvK consistency and plate benchmarks."""

import json

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from skfem import Basis, MeshTri, asm

from annulus.cli import main
from annulus.engine import forms
from annulus.engine.constraints import Constraints
from annulus.engine.dkt import ElementTriDKT
from annulus.engine.fvk import FvKProblem
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.engine.space import FvKSpace
from annulus.scenes import InnerLame, Scene
from annulus.scenes.symmetry import cyclic_ties
from annulus.solve.minimizer import NewtonOptions, minimize
from validation import plate
from validation.cylinder import CylinderCase, run

STEPS = np.array([1e-2, 1e-3, 1e-4])


def _jittered(nx=4, ny=3, amplitude=0.05):
    mesh = MeshTri.init_tensor(np.linspace(0, 1, nx + 1), np.linspace(0, 0.8, ny + 1))
    points = mesh.p.copy()
    interior = mesh.interior_nodes()
    points[:, interior] += amplitude * np.sin(7.0 * mesh.p[:, interior] + 1.0)
    return MeshTri(points, mesh.t)


def _hermite_dofs(basis, f, grad_f):
    """DKT DOF vector of a function given with its gradient: (w, w_x, w_y) at each vertex."""
    x = basis.mesh.p
    out = np.zeros(basis.N)
    out[basis.nodal_dofs[0]] = f(x)
    gx, gy = grad_f(x)
    out[basis.nodal_dofs[1]], out[basis.nodal_dofs[2]] = gx, gy
    return out


A = np.array([[0.7, -0.3], [-0.3, 1.1]])
G = np.array([0.2, -0.5])


def _quadratic(x):
    return 0.5 * np.einsum("i...,ij,j...->...", x, A, x) + G[0] * x[0] + G[1] * x[1] + 0.3


def _quadratic_grad(x):
    return np.einsum("ij,j...->i...", A, x) + G.reshape((2,) + (1,) * (x.ndim - 1))


def _dkt_roundoff(basis, w):
    """Round-off bound of the k-th derivative of a DKT field: an element combines its 9 DOFs
    with weights ~ h^-k (h its shortest edge), so a few 9 eps of the DOFs' size over h^k."""
    p, f = basis.mesh.p, basis.mesh.facets
    h = np.linalg.norm(p[:, f[0]] - p[:, f[1]], axis=0).min()
    return lambda k: 4 * 9 * np.finfo(float).eps * np.abs(w).max() / h**k


def test_quadratics_are_reproduced_exactly():
    """Patch test: for a quadratic w the value, beta_h = grad w and kappa_h = hess w are exact."""
    basis = Basis(_jittered(), ElementTriDKT(), intorder=4)
    field = basis.interpolate(_hermite_dofs(basis, _quadratic, _quadratic_grad))
    x = basis.global_coordinates().value
    roundoff = _dkt_roundoff(basis, _hermite_dofs(basis, _quadratic, _quadratic_grad))
    assert np.abs(field.value - _quadratic(x)).max() < roundoff(0)
    assert np.abs(field.grad - _quadratic_grad(x)).max() < roundoff(1)
    assert np.abs(field.hess - A[:, :, None, None]).max() < roundoff(2)
    # The bending energy of a constant curvature is the exact 1/2 M : kappa |Omega|.
    material = Material(E=1e6, nu=0.3, t=1e-2)
    w = _hermite_dofs(basis, _quadratic, _quadratic_grad)
    K = asm(forms.bending_tangent(material), basis)
    M = material.B * ((1 - material.nu) * A + material.nu * np.trace(A) * np.eye(2))
    assert 0.5 * w @ K @ w == pytest.approx(0.5 * np.sum(M * A) * 0.8, rel=1e-12)


def test_affine_w_has_no_bending_and_its_rotation_is_its_gradient():
    basis = Basis(_jittered(), ElementTriDKT(), intorder=4)
    w = _hermite_dofs(basis, lambda x: G[0] * x[0] + G[1] * x[1] - 0.4,
                      lambda x: np.broadcast_to(G[:, None], x.shape))
    field = basis.interpolate(w)
    assert np.abs(field.hess).max() < _dkt_roundoff(basis, w)(2)
    assert np.abs(field.grad - G[:, None, None]).max() < _dkt_roundoff(basis, w)(1)
    K = asm(forms.bending_tangent(Material()), basis)
    assert np.abs(K @ w).max() < 1e-12 * abs(K).max()


def test_cubic_is_not_reproduced():
    """The patch test must be able to fail: a cubic w gives beta_h != grad w."""
    basis = Basis(_jittered(), ElementTriDKT(), intorder=4)
    field = basis.interpolate(_hermite_dofs(basis, lambda x: x[0] ** 3,
                                            lambda x: np.array([3 * x[0] ** 2, 0 * x[0]])))
    x = basis.global_coordinates().value
    assert np.abs(field.grad[0] - 3 * x[0] ** 2).max() > 1e-3


def _problem(rng, order, assembly):
    space = FvKSpace(_jittered(), order, "dkt")
    w0 = 0.05 * rng.standard_normal(space.n_w)
    return FvKProblem(space, Material(E=2.0e5, nu=0.3, t=0.02), w0=w0, pressure=3.0,
                      assembly=assembly)


def _rates(remainders):
    return np.log10(remainders[:-1] / remainders[1:])


@pytest.mark.parametrize("assembly", ["kernel", "forms"])
@pytest.mark.parametrize("order", [2, 3])
def test_taylor_energy_residual_tangent(rng, order, assembly):
    """E -> R -> K remainders fall as e^2 with the DKT slope in every membrane term."""
    problem = _problem(rng, order, assembly)
    x = 0.1 * rng.standard_normal(problem.space.size)
    d = rng.standard_normal(problem.space.size)
    E, (R, K) = problem.energy(x), problem.linearize(x)
    energy_rem = np.array([abs(problem.energy(x + e * d) - E - e * R @ d) for e in STEPS])
    residual_rem = np.array(
        [np.linalg.norm(problem.residual(x + e * d) - R - e * (K @ d)) for e in STEPS])
    for remainders in (energy_rem, residual_rem):
        rates = _rates(remainders)
        assert np.all((rates > 1.9) & (rates < 2.1)), remainders
    assert abs(K - K.T).max() <= 1e-10 * abs(K).max()


def test_kernel_matches_forms(rng):
    """The vectorized kernel sees the DKT beta_h through ``grad`` exactly as the forms do."""
    space = FvKSpace(_jittered(), 3, "dkt")
    w0 = 0.05 * rng.standard_normal(space.n_w)
    material = Material(E=2.0e5, nu=0.3, t=0.02)
    kernel, reference = (FvKProblem(space, material, w0=w0, assembly=assembly)
                         for assembly in ("kernel", "forms"))
    x = 0.1 * rng.standard_normal(space.size)
    (R1, K1), (R2, K2) = kernel.linearize(x), reference.linearize(x)
    assert np.abs(R1 - R2).max() <= 1e-12 * np.abs(R2).max()
    assert abs(K1 - K2).max() <= 1e-12 * abs(K2).max()


@pytest.mark.parametrize("bc", ["clamped", "simple"])
def test_square_plate_converges_at_second_order(bc):
    """Centre deflection against the Timoshenko series computed in validation.plate.

    DKT displacements converge as O(h^2) (Batoz, Bathe & Ho 1980, Fig. 11).
    """
    errors = np.array([abs(plate.run("dkt", bc, n).rel_error) for n in (8, 16, 32)])
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all((rates > 1.7) & (rates < 2.3)), (rates, errors)
    assert errors[-1] < 3e-3, errors


def test_series_references_match_the_tables_and_argyris():
    """The series agree with the book's tables (three digits, truncated) and with Argyris."""
    assert 0.00406 <= plate.series_coefficient("simple") < 0.00407
    assert 0.00126 <= plate.series_coefficient("clamped") < 0.00127
    assert plate.clamped_coefficient(30) == pytest.approx(plate.clamped_coefficient(60),
                                                          rel=1e-8)
    for bc in ("clamped", "simple"):
        assert abs(plate.run("argyris", bc, 8).rel_error) < 1e-5


def test_cylinder_at_nu_zero_is_exact():
    """beta_h holds grad(x^2/2) exactly and P3 holds u_x = -x^3/6: round-off only."""
    out = run(CylinderCase(material=Material(nu=0.0), bending="dkt"))
    assert abs(out.rel_error) <= 1e-4
    assert abs(out.rel_error) < 1e-8
    assert all(s.converged for s in out.solves)


def _clamped(space):
    facets = space.mesh.boundary_facets()
    constraints = Constraints(space.size)
    constraints.fix(space.membrane_basis.get_dofs(facets).all())
    constraints.fix(space.w_dofs(space.bending_basis.get_dofs(facets).all()))
    return constraints.build()


def test_small_load_matches_linear_kirchhoff():
    """Under a tiny pressure FvK with DKT equals the linear DKT plate (w / t ~ 1e-4)."""
    material = Material(E=1e6, nu=0.3, t=1e-2)
    space = FvKSpace(rectangle(1.0, 1.0, 12, 12), 2, "dkt")
    q = 1e-4 * material.t * material.B / 0.00126
    problem = FvKProblem(space, material, pressure=q)
    constraint = _clamped(space)
    result = minimize(problem, np.zeros(space.size), constraint)
    assert result.converged
    w_fvk = space.split(result.x)[1]
    free = constraint.columns_of(slice(space.n_u, space.size))
    T_w = constraint.T[space.n_u :][:, free]
    load = T_w.T @ asm(forms.pressure_load, space.bending_basis, p=q)
    w_linear = T_w @ spla.spsolve((T_w.T @ problem.K_bending @ T_w).tocsc(), load)
    assert np.abs(w_fvk - w_linear).max() < 1e-6 * np.abs(w_linear).max()


def test_large_deflection_cubic_stiffening():
    """Clamped circular plate, Timoshenko & Woinowsky-Krieger §97 Eq. 232 (as for Morley)."""
    material = Material(E=1.0, nu=0.3, t=0.01)
    space = FvKSpace(MeshTri.init_circle(3), 3, "dkt")
    constraint = _clamped(space)
    centre = space.bending_basis.nodal_dofs[0][np.argmin(np.linalg.norm(space.mesh.p, axis=0))]
    x = np.zeros(space.size)
    deflections, loads = [], [0.25, 2.0, 8.0]
    for load in loads:
        problem = FvKProblem(space, material, pressure=load * material.E * material.t**4)
        result = minimize(problem, x, constraint, NewtonOptions(energy_scale=1e-20))
        assert result.converged
        x = result.x
        deflections.append(space.split(x)[1][centre] / material.t)
    linear_stiffness = loads[0] / deflections[0]
    for load, z in zip(loads[1:], deflections[1:], strict=True):
        expected = 1.0 + 2.6 / 5.33 * z**2
        assert load / (linear_stiffness * z) == pytest.approx(expected, rel=0.05), z
    assert deflections[-1] > 0.8


def test_cyclic_ties_rotate_the_vertex_gradient():
    """A sector's ties hold every m-periodic DKT interpolant, and break a non-periodic one."""
    setup = InnerLame(Scene(w=0.5, imperfection="mode 6", n_r=3, n_theta=36, sector=1,
                            bending="dkt"))
    space, wb = setup.space, setup.space.bending_basis
    ties = cyclic_ties(space, setup.angle)

    def violation(m):
        # w = r^2 cos(m theta): grad w = 2 r cos(m theta) e_r - m r sin(m theta) e_theta
        r, theta = np.hypot(*wb.mesh.p), np.arctan2(wb.mesh.p[1], wb.mesh.p[0])
        d_r, d_theta = 2 * r * np.cos(m * theta), -m * r * np.sin(m * theta)
        x = np.zeros(space.size)
        x[space.w_dofs(wb.nodal_dofs[0])] = r**2 * np.cos(m * theta)
        x[space.w_dofs(wb.nodal_dofs[1])] = np.cos(theta) * d_r - np.sin(theta) * d_theta
        x[space.w_dofs(wb.nodal_dofs[2])] = np.sin(theta) * d_r + np.cos(theta) * d_theta
        return max(abs(x[s] - c @ x[ms]) for s, ms, c in ties if s >= space.n_u)

    assert violation(6) < 1e-12
    assert violation(4) > 1e-2


def test_cli_validate_plate_json(capsys):
    assert main(["validate", "plate", "--bending", "dkt", "--bc", "simple", "--n", "8",
                 "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert {"w_center_coefficient", "reference", "reference_source", "rel_error"} <= set(record)
    assert record["reference"] == pytest.approx(plate.navier_coefficient(), rel=1e-14)
    assert 0 < record["rel_error"] < 0.02


@pytest.mark.parametrize("argv, needle", [
    (["validate", "plate", "--n", "1"], "--n"),
    (["validate", "plate", "--bc", "free"], "--bc"),
    (["validate", "plate", "--bending", "hct"], "--bending"),
    (["validate", "cylinder", "--bending", "hct"], "--bending"),
    (["run", "--bending", "hct", "--quiet"], "bending"),
    (["run", "--bending", "argyris", "--sector", "1", "--quiet"], "sector needs bending"),
])
def test_cli_bad_bending_input(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1


def test_dkt_sector_run_equals_the_full_annulus():
    """Cyclic symmetry with rotated vertex gradients: a one-wavelength sector is the full annulus.

    Same fixed load steps as the Morley test in test_scene.py, so the same Newton path.
    """
    from annulus.observe.measurements import measure
    from annulus.solve.continuation import PathOptions, follow

    base = dict(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="mode 6", amplitude=2.0,
                bending="dkt")
    options = PathOptions(first_step=1e-3, max_step=1e-3)
    records = []
    for k in (None, 1):
        setup = InnerLame(Scene(**base, sector=k))
        newton = NewtonOptions(energy_scale=1e-6 * setup.scene.material.B)
        steps = follow(setup.problem, setup.constraint, 0.003, setup.reference_state(),
                       options, newton)
        records.append((measure(setup, steps[-1].x, 0.003), setup.copies * steps[-1].solve.energy))
    (full, energy_full), (part, energy_part) = records
    assert energy_part == pytest.approx(energy_full, rel=1e-6)
    assert part["alpha_out"] == pytest.approx(full["alpha_out"], rel=1e-6)
    assert part["m"] == full["m"] == 6


def test_run_with_dkt_records_the_element(tmp_path):
    """`annulus run --bending dkt`: the scene key reaches the space, the record and the vtu."""
    out = tmp_path / "dkt"
    argv = ["run", "--w", "0.5", "--t", "5e-3", "--n-r", "3", "--n-theta", "48",
            "--imperfection", "mode 6", "--amplitude", "2", "--delta-max", "0.004",
            "--bending", "dkt", "--quiet", "--out", str(out)]
    assert main(argv) == 0
    record = json.loads((out / "result.json").read_text())
    assert record["params"]["bending"] == "dkt" and record["status"] == "complete"
    assert any(p.suffix == ".vtu" for p in out.iterdir())
