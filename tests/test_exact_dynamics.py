"""The dynamic protocol in exact kinematics: the Argyris mass matrix, energy balance, a run
and its resume.

Reference values: ``x^T M x = rho t int |u|^2 dA`` of an exactly interpolated polynomial
field, from the integral (a rigid translation: ``rho t`` times the mesh area; ``u_z = x y``
on the rectangle ``[0, 2] x [0, 1]``: ``rho t 8/9``).  The average-acceleration scheme
conserves ``E + K - W`` to O(h^2) (Newmark 1959; Hughes, *The Finite Element Method*,
ch. 9), so over a short run the balance must close as it does for FvK
(tests/test_dynamics.py: to 1e-4 of the rim work).
"""

import json

import numpy as np
import pytest
from skfem import Basis, ElementTriArgyris

from annulus.cli import main
from annulus.engine.exact import ExactSpace
from annulus.engine.inertia import ARGYRIS_DEGREE, mass_matrix
from annulus.engine.material import Material
from annulus.engine.mesh import rectangle
from annulus.scenes import discretize
from annulus.scenes.scene import load_scene
from annulus.simulation import load_checkpoint, run_scene
from annulus.solve.dynamics import (
    SCHEMES,
    IncrementalPotential,
    TimeStepOptions,
    initial_state,
    integrate,
    smooth_step,
)
from annulus.solve.minimizer import NewtonOptions

#: A small exact dynamic scene: half-width annulus, thick sheet, 2 x 24 mesh (1800 unknowns).
SMALL = {"kinematics": "exact", "w": 0.5, "t": 5e-3, "n_r": 2, "n_theta": 24,
         "imperfection": "random", "amplitude": 0.01, "mode_band": [2, 6],
         "delta_max": 0.01, "protocol": "dynamic", "ramp_time": 0.1, "output_every": 5,
         "time_step": 0.01, "max_time_step": 0.02}
RHO = 1000.0


def _field(component, value, grad, hess):
    """A smooth displacement along one component, for :meth:`ExactSpace.interpolate`."""
    def fun(p):
        n = p.shape[1]
        out = np.zeros((3, n)), np.zeros((3, 2, n)), np.zeros((3, 2, 2, n))
        for full, part in zip(out, (value, grad, hess), strict=True):
            full[component] = part(p)
        return out
    return fun


def test_mass_of_a_rigid_translation_is_rho_t_area():
    setup = discretize(load_scene(None, SMALL))
    space, material = setup.space, setup.scene.material
    M = mass_matrix(space, material, RHO)
    p = space.mesh.p[:, space.mesh.t]  # (2, 3, nelems): the polygonal annulus's triangles
    area = 0.5 * np.abs((p[0, 1] - p[0, 0]) * (p[1, 2] - p[1, 0])
                        - (p[0, 2] - p[0, 0]) * (p[1, 1] - p[1, 0])).sum()
    for component in range(3):
        ones = space.interpolate(_field(component, lambda p: np.ones(p.shape[1]),
                                        lambda p: np.zeros((2, p.shape[1])),
                                        lambda p: np.zeros((2, 2, p.shape[1]))))
        # x^T M x = rho t sum_q w_q u(q)^2: the basis reproduces u = 1 only to its own
        # round-off delta (the local Argyris inverse, 1.6e-10 pointwise here), so the bound is
        # 2 delta + delta^2 plus the round-off of the ~n = nnz(M) + quadrature-point sums.
        u = Basis(space.mesh, ElementTriArgyris(), intorder=2 * ARGYRIS_DEGREE).interpolate(
            space.scale * space.split(ones)[component]).value
        delta = np.abs(u - 1.0).max()
        n = M.nnz + u.size
        bound = 2 * delta + delta**2 + 4 * n * np.finfo(float).eps
        assert ones @ (M @ ones) == pytest.approx(RHO * material.t * area, rel=bound)
    massless = mass_matrix(space, material, RHO, inplane=False)
    assert massless[: 2 * space.n].nnz == 0  # no structural entries: relax stays E's
    assert abs(massless[2 * space.n:, 2 * space.n:] - M[2 * space.n:, 2 * space.n:]).max() == 0


def test_mass_acts_on_the_scaled_derivative_dofs():
    """``u_z = x y`` has gradient and Hessian DOFs; ``int (x y)^2`` over [0,2]x[0,1] is 8/9."""
    space = ExactSpace(rectangle(2.0, 1.0, 4, 2))
    material = Material(nu=0.3, t=0.05)
    M = mass_matrix(space, material, RHO)
    x = space.interpolate(_field(2, lambda p: p[0] * p[1], lambda p: np.array([p[1], p[0]]),
                                 lambda p: np.array([[0 * p[0], 1 + 0 * p[0]],
                                                     [1 + 0 * p[0], 0 * p[0]]])))
    # |int u_h^2 - int u^2| <= (2 max|u| delta + delta^2) area, delta = max |u_h - x y| at the
    # quadrature points (the basis's round-off, 2.4e-11 here); max|u| = 2, area = 2.
    basis = Basis(space.mesh, ElementTriArgyris(), intorder=2 * ARGYRIS_DEGREE)
    q = basis.global_coordinates().value
    delta = np.abs(basis.interpolate(space.scale * space.split(x)[2]).value - q[0] * q[1]).max()
    bound = (4 * delta + delta**2) * 2 / (8 / 9) + 4 * M.nnz * np.finfo(float).eps
    assert x @ (M @ x) == pytest.approx(RHO * material.t * 8 / 9, rel=bound)
    dense = M.toarray()
    # G_ij and G_ji sum the same products over the quadrature points of up to 6 triangles,
    # in different orders: a few n eps of the largest entry.
    n = 6 * basis.dx.shape[1]
    assert np.abs(dense - dense.T).max() <= 4 * n * np.finfo(float).eps * np.abs(dense).max()
    eigenvalues = np.linalg.eigvalsh(dense)
    assert eigenvalues.min() > 0  # positive definite with every component massive
    with pytest.raises(ValueError, match="density"):
        mass_matrix(space, material, 0.0)


def _short_run(damping: float) -> list:
    """0.1 s of SMALL's ramp with a massive membrane, average acceleration, h = 0.01 s."""
    scene = load_scene(None, {**SMALL, "scheme": "average_acceleration", "damping": damping,
                              "ramp_time": 0.5, "delta_max": 0.03})
    setup = discretize(scene)
    mass = mass_matrix(setup.space, scene.material, scene.density, inplane=True)
    potential = IncrementalPotential(setup.problem, mass, SCHEMES[scene.scheme], damping)
    options = TimeStepOptions(first_step=0.01, max_step=0.01)
    start = initial_state(setup.problem, setup.reference_state(), options)
    steps = []
    integrate(potential, setup.constraint,
              lambda t: scene.delta_max * smooth_step(t / scene.ramp_time), 0.1, start, options,
              NewtonOptions(energy_scale=1e-6 * scene.material.B), steps.append)
    return steps


def test_energy_balance_closes_in_exact_kinematics():
    """Undamped: E + K - W is constant to 1e-4 of the rim work (measured 7.8e-6), and
    the run is far from quasi-static (K reaches 0.50 W)."""
    steps = _short_run(0.0)
    work = max(abs(s.state.work) for s in steps)
    error = max(abs(s.balance_error) for s in steps)
    assert max(s.kinetic for s in steps) > 0.1 * work
    assert error < 1e-4 * work, (error, work)


def test_exact_dynamic_run_records_and_resumes(tmp_path, interrupt_after):
    """``annulus run --protocol dynamic --kinematics exact`` completes with the dynamic keys;
    interrupted after three steps and resumed, it reaches the same final state."""
    scene = load_scene(None, SMALL)
    reference = run_scene(scene, tmp_path / "reference")
    assert reference["status"] == "complete" and reference["params"]["kinematics"] == "exact"
    steps = reference["steps"]
    assert steps[-1]["delta"] == pytest.approx(SMALL["delta_max"])
    for key in ("time", "m", "m_fourier_dw", "kinetic_ratio", "energy_kinetic", "rim_work",
                "numerical_dissipation"):
        assert all(key in s for s in steps), key
    assert all(s["kinetic_ratio"] > 0 for s in steps)
    assert "alpha_in" in steps[-1] and (tmp_path / "reference" / "series.pvd").exists()
    interrupt_after(scene, tmp_path / "killed", 3)
    record, _ = load_checkpoint(tmp_path / "killed")
    assert len(record["steps"]) == 3
    assert main(["run", "--resume", str(tmp_path / "killed"), "--quiet"]) == 0
    resumed = json.loads((tmp_path / "killed" / "result.json").read_text())
    assert resumed["status"] == "complete" and len(resumed["steps"]) == len(steps)
    with (np.load(tmp_path / "reference" / "final.npz") as a,
          np.load(tmp_path / "killed" / "final.npz") as b):
        assert np.array_equal(a["x"], b["x"])
