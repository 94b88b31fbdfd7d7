"""The dynamic protocol: incremental potential, mass, energy balance, runs, resume, hybrid.

Reference values: the incremental potential's gradient and Hessian are checked by Taylor
remainders (O(eps^2), docs/dynamics.md); the mass of a constant field is ``rho t`` times
the mesh area; the average-acceleration scheme conserves ``E + K - W`` exactly for a
quadratic energy and to O(h^2) otherwise (Newmark 1959; Hughes, *The Finite Element
Method*, ch. 9), so over a short run the balance must close to 1 %.
"""

import json

import numpy as np
import pytest
from skfem import MeshTri

from annulus.cli import main
from annulus.engine.fvk import FvKProblem
from annulus.engine.inertia import mass_matrix
from annulus.engine.material import Material
from annulus.engine.space import FvKSpace
from annulus.scenes import InnerLame
from annulus.scenes.scene import load_scene
from annulus.simulation import load_checkpoint, run_scene
from annulus.solve.dynamics import (
    SCHEMES,
    HeldFactorization,
    IncrementalPotential,
    TimeStepOptions,
    initial_state,
    integrate,
    smooth_step,
    smooth_step_inverse,
    solve_step,
)
from annulus.solve.minimizer import NewtonOptions, Tolerance

STEPS = np.array([1e-2, 1e-3, 1e-4])

#: A small, fast dynamic scene: half-width annulus, thick sheet, 3 x 48 mesh.
SMALL = {"w": 0.5, "t": 5e-3, "n_r": 3, "n_theta": 48, "imperfection": "random",
         "amplitude": 0.01, "mode_band": [2, 12], "delta_max": 0.03, "protocol": "dynamic",
         "ramp_time": 0.5, "output_every": 5}


def _rates(remainders):
    return np.log10(remainders[:-1] / remainders[1:])


def _potential(rng, scheme, damping, inplane):
    mesh = MeshTri.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 0.8, 4))
    space = FvKSpace(mesh, 3)
    material = Material(E=2.0e5, nu=0.3, t=0.02)
    problem = FvKProblem(space, material, w0=0.05 * rng.standard_normal(space.n_w))
    potential = IncrementalPotential(problem, mass_matrix(space, material, 1000.0, inplane),
                                     SCHEMES[scheme], damping)
    n = space.size
    potential.start(*(0.1 * rng.standard_normal((3, n))), h=0.05)
    return potential


@pytest.mark.parametrize("inplane", [False, True])
@pytest.mark.parametrize("scheme,damping", [("backward_euler", 5.0),
                                            ("average_acceleration", 0.0),
                                            ("average_acceleration", 3.0)])
def test_incremental_potential_taylor(rng, scheme, damping, inplane):
    """grad Pi and Hess Pi are the derivatives of Pi: remainders fall by 100 per decade."""
    potential = _potential(rng, scheme, damping, inplane)
    x = 0.1 * rng.standard_normal(potential.mass.shape[0])
    d = rng.standard_normal(x.size)
    P, (R, K) = potential.energy(x), potential.linearize(x)
    assert np.allclose(R, potential.residual(x), rtol=1e-12, atol=1e-12 * abs(R).max())
    energy = np.array([abs(potential.energy(x + e * d) - P - e * R @ d) for e in STEPS])
    gradient = np.array([np.linalg.norm(potential.residual(x + e * d) - R - e * (K @ d))
                         for e in STEPS])
    for remainders in (energy, gradient):
        assert np.all((_rates(remainders) > 1.9) & (_rates(remainders) < 2.1)), remainders


def test_stationary_point_is_the_equation_of_motion(rng):
    """grad Pi = grad E + M a(x) + c M v(x), with the scheme's a(x) and v(x)."""
    potential = _potential(rng, "average_acceleration", 2.0, True)
    x = rng.standard_normal(potential.mass.shape[0])
    M, c = potential.mass, potential.damping
    force = (potential.problem.residual(x) + M @ potential.acceleration(x)
             + c * M @ potential.velocity(x))
    assert np.allclose(potential.residual(x), force, rtol=1e-12, atol=1e-12 * abs(force).max())


def test_mass_of_a_constant_field_is_rho_t_area():
    setup = InnerLame(load_scene(None, {**SMALL}))
    material, space = setup.scene.material, setup.space
    M = mass_matrix(space, material, 1000.0)
    area = setup.space.bending_basis.dx.sum()
    ones_w = space.join(np.zeros(space.n_u), space.project_w(lambda p: 1.0 + 0 * p[0]))
    ones_u = space.join(space.interpolate_u(lambda p: np.array([1.0 + 0 * p[0], 0 * p[0]])),
                        np.zeros(space.n_w))
    for ones in (ones_w, ones_u):
        assert ones @ (M @ ones) == pytest.approx(1000.0 * material.t * area, rel=1e-12)
    assert mass_matrix(space, material, 1000.0, inplane=False)[: space.n_u].nnz == 0


def test_inplane_relaxation_minimizes_the_potential(rng):
    """With a massive membrane, relax solves Pi's own membrane block (not E's)."""
    setup = InnerLame(load_scene(None, {**SMALL}))
    M = mass_matrix(setup.space, setup.scene.material, 1000.0, inplane=True)
    potential = IncrementalPotential(setup.problem, M, SCHEMES["backward_euler"], 5.0)
    n = setup.space.size
    potential.start(np.zeros(n), 0.01 * rng.standard_normal(n), np.zeros(n), h=0.01)
    constraint = setup.constraint(0.01)
    x = constraint.expand(constraint.restrict(setup.reference_state()))
    columns, eta = potential.relax(x, constraint)
    dy = np.zeros(constraint.T.shape[1])
    dy[columns] = eta
    before = constraint.reduce(potential.residual(x))[columns]
    after = constraint.reduce(potential.residual(x + constraint.T @ dy))[columns]
    assert np.linalg.norm(after) < 1e-8 * np.linalg.norm(before)


def test_smooth_step():
    x = np.linspace(0, 1, 101)
    s = smooth_step(x)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
    e, inner = 1e-5, x[1:-1]
    slope = (smooth_step(inner + e) - smooth_step(inner - e)) / (2 * e)
    assert np.allclose(slope, 30 * inner**2 * (1 - inner) ** 2, atol=1e-8)  # s' = 30 x^2 (1-x)^2
    assert smooth_step(e) / e < 1e-8 and (1 - smooth_step(1 - e)) / e < 1e-8
    assert smooth_step_inverse(smooth_step(0.3)) == pytest.approx(0.3, abs=1e-12)


def _short_run(scheme, damping, reuse=TimeStepOptions.reuse, inplane=True, carry=True):
    """0.15 s of the SMALL scene's ramp: wrinkles start, so the energy is far from quadratic."""
    scene = load_scene(None, {**SMALL, "scheme": scheme, "damping": damping})
    setup = InnerLame(scene)
    mass = mass_matrix(setup.space, scene.material, scene.density, inplane=inplane)
    potential = IncrementalPotential(setup.problem, mass, SCHEMES[scheme], damping)
    options = TimeStepOptions(first_step=0.005, max_step=0.005, reuse=reuse, carry=carry)
    start = initial_state(setup.problem, setup.reference_state(), options)
    steps = []
    final = integrate(potential, setup.constraint,
                      lambda t: scene.delta_max * smooth_step(t / scene.ramp_time), 0.15, start,
                      options, NewtonOptions(energy_scale=1e-6 * scene.material.B), steps.append)
    assert final is steps[-1].state and final.time == pytest.approx(0.15)
    return steps


def test_energy_balance_without_damping():
    """Average acceleration, c = 0: E + K - W is constant (issue: to 1 %; measured 4e-7)."""
    steps = _short_run("average_acceleration", 0.0)
    work = max(abs(s.state.work) for s in steps)
    error = max(abs(s.balance_error) for s in steps)
    assert max(s.kinetic for s in steps) > 0.1 * work  # the run is far from quasi-static
    assert error < 1e-4 * work, (error, work)


def test_energy_balance_with_damping():
    """With damping the dissipated energy closes the balance; without it, it would not."""
    steps = _short_run("average_acceleration", 20.0)
    work = max(abs(s.state.work) for s in steps)
    error = max(abs(s.balance_error) for s in steps)
    assert error < 1e-4 * work, (error, work)  # measured 3e-8
    assert steps[-1].state.dissipated > 0.1 * work  # measured 0.31: D matters
    backward = _short_run("backward_euler", 20.0)
    # backward Euler dissipates numerically (measured 7e-3 of the work), which this detects
    assert backward[-1].balance_error > 1e-3 * work


def test_reused_factorization_gives_the_full_newton_result():
    """A factorization reused within a step, and carried across steps of one length (the
    defaults), reaches the states of full Newton (a factorization per iteration, whose last
    step squares the error: 1.8e-12 from a run at energy_tol 1e-16) far below the scheme's
    own error; every run ends every step at the convergence test the static minimizer uses
    (Tolerance).  The requirement: the solver's deviation, accumulated over the 30 steps,
    stays an order of magnitude below the local error of one step (its estimate ``eta``
    times the step's motion, mass norm); measured over these 0.15 s of the onset, 1e-7 of
    it with the reuse within steps, and 1.1e-2 with the carry (two factorizations in 30
    steps), whose last step in a step does not square the error."""
    full = _short_run("backward_euler", 5.0, reuse=1, carry=False, inplane=False)
    stepwise = _short_run("backward_euler", 5.0, carry=False, inplane=False)
    carried = _short_run("backward_euler", 5.0, inplane=False)
    scene = load_scene(None, SMALL)
    newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
    for s in full + stepwise + carried:
        tolerance = Tolerance.at(s.solve.energy_history[-2], newton)
        assert s.solve.converged
        assert tolerance.converged(s.solve.decrement_history[-1], s.solve.residual_history[-1])
    assert all(s.solve.factorizations == s.solve.iterations for s in full)
    assert all(s.solve.factorizations == 1 and s.rejected == 0 for s in stepwise)
    assert sum(s.solve.iterations for s in stepwise) > len(stepwise)  # reused within steps
    assert all(s.solve.factorizations <= 1 and s.rejected == 0 for s in carried)
    assert sum(s.solve.factorizations for s in carried) < len(carried)  # and across steps
    setup = InnerLame(scene)
    M = mass_matrix(setup.space, scene.material, scene.density, inplane=False)
    norm = lambda v: np.sqrt(v @ (M @ v))  # noqa: E731
    before = [setup.reference_state()] + [s.x for s in full[:-1]]
    for a, b, c, x0 in zip(full, stepwise, carried, before, strict=True):
        local_error = a.error * norm(a.x - x0)
        assert norm(a.x - b.x) < 0.1 * local_error
        assert norm(a.x - c.x) < 0.1 * local_error


def test_a_factorization_serves_only_steps_of_its_own_length():
    """The Hessian K + k(h) M depends on h: a factorization made for another step length is
    refused, and one made for this length is used without a new factorization."""
    scene = load_scene(None, SMALL)
    setup = InnerLame(scene)
    mass = mass_matrix(setup.space, scene.material, scene.density, inplane=False)
    potential = IncrementalPotential(setup.problem, mass, SCHEMES["backward_euler"], 5.0)
    x0 = setup.reference_state()
    zero = np.zeros_like(x0)
    constraint = setup.constraint(1e-4)
    newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
    A = constraint.reduce_matrix(potential.hessian(x0, 0.01))
    held = HeldFactorization.of(A, x0, 0.01)
    potential.start(x0, zero, zero, 0.005)
    with pytest.raises(ValueError, match="for steps of 0.01 s, not 0.005 s"):
        solve_step(potential, x0, constraint, newton, 25, 8, held)
    potential.start(x0, zero, zero, 0.01)
    assert (potential.hessian(x0, 0.01) != potential.linearize(x0)[1]).nnz == 0  # bit for bit
    result, kept = solve_step(potential, x0, constraint, newton, 25, 8, held)
    assert result.converged and result.factorizations == 0 and kept is held


def test_dynamic_run_records_and_resumes(tmp_path, interrupt_after):
    """A short run writes every per-step field; an interrupted run resumes to the same result."""
    scene = load_scene(None, SMALL)
    reference = run_scene(scene, tmp_path / "reference")
    assert reference["status"] == "complete"
    steps = reference["steps"]
    assert steps[-1]["time"] == pytest.approx(SMALL["ramp_time"])
    assert steps[-1]["delta"] == pytest.approx(SMALL["delta_max"])
    for key in ("time", "delta", "m", "m_fourier_dw", "kinetic_ratio", "energy_elastic",
                "energy_kinetic", "rim_work", "dissipated", "newton_iterations"):
        assert all(key in s for s in steps), key
    assert "alpha_in" in steps[-1] and "frame" in steps[-1]
    summary = reference["dynamics"]
    assert summary["onset_delta"] is not None and summary["kinetic_ratio_max_after_onset"] > 0
    # T = 0.5 s is far too fast for the paper's criterion: the run says so
    assert summary["kinetic_ratio_max_after_onset"] > 0.05 and not summary["criterion_met"]
    kinetic = [w for w in reference["warnings"] if "kinetic energy" in w]
    assert len(kinetic) == 1 and f"{summary['kinetic_ratio_max_after_onset']:.3g}" in kinetic[0]
    folder = tmp_path / "reference"
    series = (folder / "series.pvd").read_text()
    frames = [s["frame"] for s in steps if "frame" in s]
    assert all(f'file="{f}"' in series and (folder / f).exists() for f in frames)
    assert (folder / "wavenumber.png").exists() and (folder / "energies_time.png").exists()

    interrupt_after(scene, tmp_path / "killed", 7)
    record, _ = load_checkpoint(tmp_path / "killed")
    assert record["status"] == "running" and len(record["steps"]) == 7
    assert main(["run", "--resume", str(tmp_path / "killed")]) == 0  # with the progress bar
    resumed = json.loads((tmp_path / "killed" / "result.json").read_text())
    assert resumed["status"] == "complete"
    assert len(resumed["steps"]) == len(steps)
    a = np.load(folder / "final.npz")["x"]
    b = np.load(tmp_path / "killed" / "final.npz")["x"]
    assert np.array_equal(a, b)


def test_end_delta_ends_the_run_on_the_same_ramp(tmp_path):
    """A run to ``end_delta`` is the first part of the run to ``delta_max``, bit for bit."""
    full = run_scene(load_scene(None, SMALL), tmp_path / "full")
    early = run_scene(load_scene(None, {**SMALL, "end_delta": 0.015}), tmp_path / "early")
    assert early["status"] == "complete"
    t_end = SMALL["ramp_time"] * smooth_step_inverse(0.015 / SMALL["delta_max"])
    *before, last = early["steps"]
    assert last["time"] == pytest.approx(t_end) and last["delta"] == pytest.approx(0.015)
    assert 3 <= len(before) < len(full["steps"])
    for a, b in zip(before, full["steps"], strict=False):
        assert (a["time"], a["delta"], a["energy_elastic"]) == (
            b["time"], b["delta"], b["energy_elastic"])


def test_a_run_to_end_delta_extends_to_the_ramps_end(tmp_path, capsys):
    """``--resume DIR --end-delta`` continues a complete run that ended at its end_delta:
    its steps are kept verbatim and it ends where the run straight to delta_max does."""
    full = run_scene(load_scene(None, SMALL), tmp_path / "full")
    join = len(full["steps"]) // 2
    end = full["steps"][join - 1]["delta"]  # a step boundary of the straight run
    early = run_scene(load_scene(None, {**SMALL, "end_delta": end}), tmp_path / "early")
    assert len(early["steps"]) == join
    assert main(["run", "--resume", str(tmp_path / "early"), "--end-delta", "1",
                 "--quiet"]) == 0
    capsys.readouterr()
    done = json.loads((tmp_path / "early" / "result.json").read_text())
    assert done["status"] == "complete" and done["params"]["end_delta"] == 1.0
    assert done["steps"][:join] == early["steps"]
    assert done["steps"][-1]["delta"] == pytest.approx(SMALL["delta_max"])
    # The join lands on the straight run's step time up to the round-off of inverting the
    # ramp (3e-17 s here), which is enough to refuse the carried factorization there; from
    # then on the two are integrations of one ramp on different step sequences, apart by
    # the time-step error: 7e-4 in the final elastic energy when measured, 1e-2 a margin
    # of 14.
    assert done["steps"][-1]["energy_elastic"] == pytest.approx(
        full["steps"][-1]["energy_elastic"], rel=1e-2)


@pytest.mark.parametrize("end, message", [(0.01, "does not extend"),
                                          (None, "only a complete dynamic run")])
def test_extending_needs_an_earlier_end_delta(tmp_path, capsys, end, message):
    folder = tmp_path / "run"
    run_scene(load_scene(None, {**SMALL, **({"end_delta": 0.015} if end else {})}), folder)
    code = main(["run", "--resume", str(folder), "--end-delta", str(end or 0.02), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("extra", [{"protocol": "static"}, {"dynamic_until": 0.01}])
def test_end_delta_only_ends_a_fully_dynamic_run(extra):
    with pytest.raises(ValueError, match="end_delta"):
        load_scene(None, {**SMALL, "end_delta": 0.015, **extra})


def _dynamic_step(time, ratio, max_dw, m=6, m_fourier_dw=6, full=False):
    step = {"stage": "dynamic", "time": time, "delta": 0.1 * time, "kinetic_ratio": ratio,
            "max_dw": max_dw, "m": m, "m_fourier_dw": m_fourier_dw}
    if full:
        step.update(alpha_in=0.3, energy={"bending_outer": 1.0, "stretching_outer": 0.01})
    return step


def test_dynamic_validity_warnings():
    """The kinetic criterion counts only after the onset (max |w - w0| > t) and fires just
    above 5 %; the wavelength check takes the finer of the two wavenumber measures."""
    from annulus.observe import validity

    scene = load_scene(None, {**SMALL, "n_theta": 192})
    t, limit = scene.t, validity.KINETIC_CRITERION
    calm = [_dynamic_step(0.1, 0.9, 0.1 * t), _dynamic_step(0.2, 0.99 * limit, 2 * t),
            _dynamic_step(0.3, 0.01, 3 * t, full=True)]
    assert validity.warnings(scene, calm) == []  # 0.9 is before the onset
    hot = [*calm[:1], _dynamic_step(0.2, 1.01 * limit, 2 * t), *calm[2:]]
    (warning,) = validity.warnings(scene, hot)
    assert "kinetic energy reaches 0.0505" in warning and "after Delta = 0.03" in warning
    assert validity.kinetic_summary(hot, t)["delta_below_criterion"] == pytest.approx(0.03)
    fine = [*calm[:2], _dynamic_step(0.3, 0.01, 3 * t, m=6, m_fourier_dw=13, full=True)]
    (warning,) = validity.warnings(scene, fine)  # 192 / 13 = 14.8 < 16
    assert "m = 13" in warning
    assert validity.warnings(scene, calm[:2]) == []  # nothing fully measured yet


def test_hybrid_hands_off_to_the_static_path(tmp_path):
    record = run_scene(load_scene(None, {**SMALL, "dynamic_until": 0.015}), tmp_path / "hybrid")
    assert record["status"] == "complete"
    handoff = record["handoff"]
    assert handoff["delta"] == pytest.approx(0.015) and handoff["converged"]
    stages = [s["stage"] for s in record["steps"]]
    assert stages[0] == "dynamic" and stages[-1] == "static"
    assert stages == sorted(stages)  # dynamic steps, then static ones
    assert record["steps"][-1]["delta"] == pytest.approx(SMALL["delta_max"])
    assert all(s["stable"] for s in record["steps"] if s["stage"] == "static")
    saved = json.loads((tmp_path / "hybrid" / "result.json").read_text())
    assert saved["status"] == "complete" and saved["handoff"] == handoff


@pytest.mark.parametrize("flag,value,needle", [
    ("--protocol", "dyn", "protocol"), ("--density", "-1", "density"),
    ("--damping", "-2", "damping"), ("--scheme", "rk4", "scheme"),
    ("--ramp-time", "0", "ramp_time"),
])
def test_bad_dynamic_flags(tmp_path, capsys, flag, value, needle):
    out = tmp_path / "out"
    assert main(["run", "--protocol", "dynamic", flag, value, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_too_large_step_fails_keeping_the_accepted_steps(tmp_path):
    """h = 0.05 s, fixed: the step to t = 0.1 s (Delta = 1.7e-3, flat-state growth rate
    s ~ 16 1/s, h s ~ 0.8) meets an indefinite Hessian of Pi and no smaller step is allowed."""
    fixed = {"time_step": 0.05, "max_time_step": 0.05, "min_time_step": 0.05}
    record = run_scene(load_scene(None, {**SMALL, **fixed}), tmp_path / "run")
    assert record["status"] == "failed" and "time step below" in record["reason"]
    saved = json.loads((tmp_path / "run" / "result.json").read_text())
    assert saved["status"] == "failed" and len(saved["steps"]) == len(record["steps"]) >= 1
    assert (tmp_path / "run" / "final.npz").exists()
