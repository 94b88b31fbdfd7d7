"""The classical Lamé problem: closed forms, the FE threshold, tensions, gauge."""

import json

import numpy as np
import pytest

import model
from annulus.observe.wrinkled_zone import wrinkled_extent
from annulus.scenes import Scene, load_scene
from annulus.scenes.lame import Lame
from annulus.solve.minimizer import NewtonOptions, minimize
from validation.lame_threshold import run as threshold_run

W = 1.0


def test_lame_stress_solves_equilibrium_and_the_rim_tensions():
    """d(r N_rr)/dr = N_tt (radial equilibrium), N_rr = T at both rims."""
    r = np.linspace(1.0, 1.0 + W, 2001)
    N_rr, N_tt = model.lame.stress(r, W, 2.5, 0.7)
    assert N_rr[0] == pytest.approx(2.5) and N_rr[-1] == pytest.approx(0.7)
    assert np.allclose(np.gradient(r * N_rr, r)[1:-1], N_tt[1:-1], atol=1e-6)


def test_threshold_and_extents_meet_at_the_rim():
    tau_c = model.lame.threshold(W)
    assert model.lame.stress(1.0, W, tau_c, 1.0)[1] == pytest.approx(0.0, abs=1e-14)
    assert model.lame.extent_lame(tau_c, W) == pytest.approx(1.0)
    assert model.lame.extent_tension_field(tau_c, W) == pytest.approx(1.0)
    assert model.lame.threshold(1e6) == pytest.approx(2.0, rel=1e-9)  # Davidovitch's R -> inf


def test_tension_field_extent_matches_the_outer_lame_annulus():
    """At L: N_tt = 0 and N_rr = T_in / L of an unwrinkled annulus L <= r <= R."""
    tau = 1.8
    L = float(model.lame.extent_tension_field(tau, W))
    R2 = (1.0 + W) ** 2
    A = (1.0 * R2 - (tau / L) * L**2) / (R2 - L**2)  # Lamé on [L, R], N_rr(L) = tau / L
    B = (tau / L - 1.0) * L**2 * R2 / (R2 - L**2)
    assert A - B / L**2 == pytest.approx(0.0, abs=1e-12)
    assert model.lame.extent_lame(tau, W) < L < 1.0 + W


def test_fe_threshold_converges_at_second_order():
    coarse, fine = threshold_run(W, 4, 48), threshold_run(W, 8, 96)
    rate = np.log2(abs(coarse.rel_error) / abs(fine.rel_error))
    assert 1.8 < rate < 2.2
    assert abs(fine.rel_error) < 2e-4
    assert fine.stress_error < coarse.stress_error < 0.05


def test_membrane_load_enters_energy_residual_and_relaxation(rng):
    setup = Lame(Scene(w=W, t=1e-3, problem="lame", tension_in=1.2, tension_out=1.0,
                       imperfection="mode 4", n_r=3, n_theta=24))
    setup.set_tension_ratio(1.2)
    x = 1e-3 * rng.standard_normal(setup.space.size)
    d = rng.standard_normal(setup.space.size)
    E, R = setup.problem.energy(x), setup.problem.residual(x)
    steps = np.array([1e-4, 1e-5, 1e-6])
    remainders = np.array([abs(setup.problem.energy(x + e * d) - E - e * R @ d) for e in steps])
    rates = np.log10(remainders[:-1] / remainders[1:])
    assert np.all((rates > 1.9) & (rates < 2.1)), remainders
    constraint = setup.constraint(1.2)
    y = constraint.restrict(x)
    columns, eta = setup.problem.relax(constraint.expand(y), constraint)
    y[columns] += eta
    r_u = constraint.reduce(setup.problem.residual(constraint.expand(y)))[columns]
    assert np.abs(r_u).max() < 1e-9 * np.abs(constraint.reduce(R)[columns]).max()


def test_below_threshold_flat_beyond_it_wrinkled_near_the_inner_rim():
    scene = Scene(w=W, t=1e-3, problem="lame", tension_in=1.85, tension_out=1.0,
                  imperfection="mode 20", amplitude=0.1, n_r=8, n_theta=240, sector=1,
                  first_step=0.1, max_step=0.25)
    setup = Lame(scene)
    tau_c = model.lame.threshold(W)
    extents = {}

    def record(step):
        extents[step.load] = wrinkled_extent(setup, step.x)

    steps = setup.follow(on_step=record)
    assert all(s.stable for s in steps)
    below = [L for tau, L in extents.items() if tau < 0.95 * tau_c]
    assert below and all(L == 1.0 for L in below)
    L = extents[steps[-1].load]
    assert model.lame.extent_lame(1.85, W) - 0.1 < L < model.lame.extent_tension_field(1.85, W)


def test_gauge_leaves_the_flat_solution_axisymmetric():
    setup = Lame(Scene(w=W, t=1e-3, problem="lame", tension_in=1.0, tension_out=1.0,
                       imperfection="none", n_r=3, n_theta=24))
    newton = NewtonOptions(energy_scale=1e-9 * setup.scene.material.Y)
    result = minimize(setup.problem, setup.reference_state(), setup.constraint(1.0), newton)
    assert result.converged and result.negative_eigenvalues == 0
    u, _ = setup.space.split(result.x)
    ub = setup.space.membrane_basis
    ux, uy = setup.inner_u[0], setup.inner_u[1]
    theta = np.arctan2(ub.doflocs[1, ux], ub.doflocs[0, ux])
    u_theta = -u[ux] * np.sin(theta) + u[uy] * np.cos(theta)
    # Zero by symmetry up to the solve's round-off: measured 1.1e-13 of |u| with this machine's
    # and another CPU's BLAS kernels (docs/contributing_tests.md); the bound leaves 18x.
    assert np.abs(u_theta).max() < 2e-12 * np.abs(u).max()


@pytest.mark.parametrize(("overrides", "message"), [
    ({"problem": "lame"}, "needs tension_in > 0"),
    ({"problem": "lame", "tension_in": 1.0, "tension_out": 1.0, "delta_max": 0.1},
     "delta_max belongs to the inner-lame problem"),
    ({"problem": "lame", "tension_in": 2.5, "tension_out": 1.0}, "no equilibrium"),
    ({"problem": "lame", "tension_in": 1.0, "tension_out": 1.0, "rim": "clamped"},
     "rim conditions belong"),
    ({"tension_in": 1.0}, "need problem = 'lame'"),
    ({"problem": "tension"}, "problem must be one of"),
])
def test_bad_lame_scenes_are_refused(overrides, message):
    with pytest.raises(ValueError, match=message):
        load_scene(None, {"w": W, **overrides})


def test_validate_lame_threshold_prints_the_documented_keys(capsys):
    from annulus.cli import main

    assert main(["validate", "lame-threshold", "--w", "0.5", "--n-r", "4", "--n-theta", "48",
                 "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert set(record) == {"w", "tau_c", "tau_c_exact", "rel_error", "hoop_stress_error",
                           "wall_s"}
    assert record["tau_c_exact"] == pytest.approx(2 * 1.5**2 / (1 + 1.5**2))
    assert abs(record["rel_error"]) < 1e-3
    assert main(["validate", "lame-threshold", "--w", "-1"]) == 2


def test_annulus_run_lame_writes_the_extent_and_refuses_delta_max(tmp_path, capsys):
    from annulus.cli import main

    scene = tmp_path / "lame.toml"
    scene.write_text('problem = "lame"\ntension_in = 1.8\ntension_out = 1.0\nt = 1e-3\n'
                     'imperfection = "mode 20"\namplitude = 0.1\nsector = 1\nn_r = 6\n'
                     'n_theta = 200\nfirst_step = 0.2\nmax_step = 0.3\n')
    out = tmp_path / "run"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    record = json.loads((out / "result.json").read_text())
    last = record["steps"][-1]
    assert record["status"] == "complete" and last["tau"] == pytest.approx(1.8)
    assert last["delta"] is None and record["warnings"] == []
    assert 1.0 < last["wrinkled_extent"] < last["extent_tension_field"]
    assert (out / "extent.png").exists() and "wrinkled zone to r" in capsys.readouterr().out
    assert main(["run", str(scene), "--delta-max", "0.1", "--out", str(tmp_path / "x")]) == 2
    assert "delta_max belongs to the inner-lame problem" in capsys.readouterr().err
