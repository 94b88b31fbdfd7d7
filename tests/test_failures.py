"""Solver failure modes: each leads to cutbacks, then a clear failure that keeps the good steps."""

import json

import numpy as np
import pytest

import annulus.simulation as simulation
from annulus.engine.constraints import Constraints
from annulus.scenes import InnerLame, Scene
from annulus.solve.continuation import PathFailure, PathOptions, follow
from annulus.solve.minimizer import NewtonOptions

SMALL = dict(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="mode 6", amplitude=2.0)


class NaNBeyond:
    """Wraps a problem: the residual is NaN once the inner rim has moved in by more than a limit."""

    def __init__(self, problem, limit):
        self.problem, self.limit = problem, limit

    def _broken(self, x):
        return np.abs(self.problem.space.split(x)[0]).max() > self.limit

    def energy(self, x):
        return self.problem.energy(x)

    def linearize(self, x):
        R, K = self.problem.linearize(x)
        return (R * np.nan if self._broken(x) else R), K

    def relax(self, x, constraint):
        return self.problem.relax(x, constraint)


def _newton(scene):
    return NewtonOptions(energy_scale=1e-6 * scene.material.B)


def test_nan_residual_cuts_back_then_fails_keeping_the_good_steps():
    scene = Scene(**SMALL)
    setup = InnerLame(scene)
    problem = NaNBeyond(setup.problem, limit=0.0025)
    with pytest.raises(PathFailure) as info:
        follow(problem, setup.constraint, 0.004, setup.reference_state(),
               PathOptions(first_step=5e-4, max_step=5e-4, min_step=1e-5), _newton(scene))
    steps = info.value.steps
    assert len(steps) >= 4 and all(s.stable for s in steps)
    assert steps[-1].load <= 0.0025 + 1e-12
    assert "non-finite" in str(info.value)


def test_absurd_step_is_cut_back_and_recovers():
    scene = Scene(**SMALL)
    setup = InnerLame(scene)
    steps = follow(setup.problem, setup.constraint, 0.2, setup.reference_state(),
                   PathOptions(first_step=0.2, max_step=0.2), _newton(scene))
    assert sum(s.cutbacks for s in steps) >= 1
    assert steps[-1].load == pytest.approx(0.2) and all(s.stable for s in steps)


def test_singular_constraint_set_fails_clearly():
    """Without the zero-mean condition the vertical translation is a zero mode of the tangent."""
    setup = InnerLame(Scene(**SMALL))
    ub = setup.space.membrane_basis

    def unpinned(delta):
        constraints = Constraints(setup.space.size)
        for k, trig in ((0, np.cos), (1, np.sin)):
            dofs = setup.inner_u[k]
            theta = np.arctan2(ub.doflocs[1, dofs], ub.doflocs[0, dofs])
            constraints.fix(dofs, -delta * trig(theta))
        return constraints.build()

    with pytest.raises(PathFailure) as info:
        follow(setup.problem, unpinned, 0.002, setup.reference_state(),
               PathOptions(first_step=1e-3, max_step=1e-3, min_step=2.5e-4), _newton(setup.scene))
    assert "singular" in str(info.value) or "saddle" in str(info.value)
    assert not info.value.steps


def test_failed_run_marks_the_result_incomplete(tmp_path, monkeypatch):
    class Failing(InnerLame):
        def __init__(self, scene):
            super().__init__(scene)
            self.problem = NaNBeyond(self.problem, limit=0.0015)
            self.problem.space = self.problem.problem.space
            self.problem.element_energies = self.problem.problem.element_energies
            self.problem.fields = self.problem.problem.fields

    monkeypatch.setattr(simulation, "InnerLame", Failing)
    scene = Scene(**SMALL, delta_max=0.004, max_step=5e-4)
    record = simulation.run_scene(scene, tmp_path / "run")
    assert record["status"] == "failed" and "non-finite" in record["reason"]
    saved = json.loads((tmp_path / "run" / "result.json").read_text())
    assert saved["status"] == "failed" and len(saved["steps"]) >= 2
    assert saved["steps"][-1]["delta"] <= 0.0015 + 1e-12
    assert (tmp_path / "run" / "final.npz").exists()  # the last good state
