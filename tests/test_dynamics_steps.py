"""The error-controlled time step of the dynamic protocol (docs/dynamics.md).

Reference values: the linear oscillator ``x'' = -omega^2 x`` has the exact solution
``x0 cos(omega t)``; the local error estimate of a scheme of order ``p`` relative to the
step's motion is ``O(h^p)`` (backward Euler p = 1, average acceleration p = 2: Hughes,
*The Finite Element Method*, ch. 9; Zienkiewicz & Xie 1991 for the Newmark estimate), and
the global error of an error-controlled run is proportional to the tolerance for both
(``h ~ tol^(1/p)``, global error ``~ h^p``).
"""

import json

import numpy as np
import pytest
import scipy.sparse as sp

from annulus.cli import main
from annulus.engine.constraints import AffineConstraint
from annulus.scenes.scene import load_scene
from annulus.simulation import load_checkpoint, run_scene
from annulus.solve.dynamics import (
    SCHEMES,
    DynamicState,
    IncrementalPotential,
    TimeStepOptions,
    integrate,
)
from annulus.solve.minimizer import NewtonOptions

OMEGA = np.array([1.0, 3.0, 7.0])
X0 = np.array([1.0, 0.5, 0.2])


class Oscillator:
    """``E = x^T K x / 2`` with ``K = diag(omega^2)``: three uncoupled linear oscillators."""

    K = sp.diags(OMEGA**2).tocsr()

    def energy(self, x):
        return 0.5 * x @ (self.K @ x)

    def residual(self, x):
        return self.K @ x

    def linearize(self, x):
        return self.K @ x, self.K

    def relax(self, x, constraint):
        return np.zeros(0, dtype=int), np.zeros(0)


def _oscillate(scheme, t_end, options):
    """Integrate from ``X0`` at rest (``a0 = -K x0``, consistent); the accepted steps."""
    problem = Oscillator()
    potential = IncrementalPotential(problem, sp.identity(3, format="csr"), SCHEMES[scheme], 0.0)
    constraint = AffineConstraint(sp.identity(3, format="csr"), np.zeros(3))
    start = DynamicState(X0.copy(), np.zeros(3), -problem.K @ X0, np.zeros(3), 0.0,
                         options.first_step)
    steps = []
    integrate(potential, lambda load: constraint, lambda t: 0.0, t_end, start, options,
              NewtonOptions(energy_tol=1e-14, energy_scale=1e-12, relax=False), steps.append)
    return steps


def _exact(t):
    return X0 * np.cos(OMEGA * t)


@pytest.mark.parametrize("scheme,order", [("backward_euler", 1), ("average_acceleration", 2)])
def test_error_estimate_shrinks_at_the_order_of_the_scheme(scheme, order):
    """Fixed steps h, h/2, h/4: the estimate at t = 0.4 s falls as h^p (measured rates
    0.91 / 0.96 for backward Euler, 2.10 / 2.05 for average acceleration)."""
    estimates = []
    for h in (0.02, 0.01, 0.005):
        options = TimeStepOptions(first_step=h, max_step=h, min_step=h)
        steps = _oscillate(scheme, 0.4, options)
        assert all(s.h == pytest.approx(h) for s in steps)
        estimates.append(steps[-1].error)
    rates = np.log2(np.array(estimates[:-1]) / np.array(estimates[1:]))
    assert np.all(np.abs(rates - order) < 0.15), rates


@pytest.mark.parametrize("scheme", ["backward_euler", "average_acceleration"])
def test_tighter_tolerance_gives_smaller_errors(scheme):
    """Against the exact solution at t = 3 s: every accepted step meets its tolerance, and
    a four times tighter tolerance cuts the error about four times (measured: backward
Euler 0.078 -> 0.025 in 365 -> 1275 steps, average acceleration 0.079 -> 0.021 in
45 -> 81 steps).

    The floor (1e-3 of |x0|) matters for backward Euler: from rest, and at each turning
    point, its step moves by ``h^2 a`` where the exact motion is ``h^2 a / 2``, so the
    estimate relative to the motion alone is 1/2 there whatever ``h``.
    """
    errors, counts = [], []
    for tolerance in (0.02, 0.005):
        options = TimeStepOptions(first_step=0.01, max_step=0.5, min_step=1e-8,
                                  tolerance=tolerance, error_floor=1e-3)
        steps = _oscillate(scheme, 3.0, options)
        assert all(s.error <= tolerance for s in steps)
        assert steps[-1].time == pytest.approx(3.0)
        errors.append(np.linalg.norm(steps[-1].x - _exact(3.0)) / np.linalg.norm(X0))
        counts.append(len(steps))
    assert errors[1] < errors[0] / 2.5, errors
    assert counts[1] > counts[0]


def test_error_rejection_shortens_the_step():
    """A first step far too long for the tolerance is rejected on its error, not its solve."""
    options = TimeStepOptions(first_step=0.5, max_step=0.5, min_step=1e-8, tolerance=0.01)
    first = _oscillate("average_acceleration", 0.5, options)[0]
    assert first.rejected >= 1 and first.rejected_error == first.rejected
    assert first.h < 0.5 and first.error <= 0.01


def test_error_at_the_smallest_step_fails_cleanly():
    options = TimeStepOptions(first_step=0.2, max_step=0.2, min_step=0.2, tolerance=1e-6)
    from annulus.solve.dynamics import DynamicsFailure

    with pytest.raises(DynamicsFailure, match="local error"):
        _oscillate("backward_euler", 1.0, options)


#: A tiny dynamic scene (2 x 32, T = 0.3 s, through the onset), error-controlled.
SMALL = {"w": 0.5, "t": 5e-3, "n_r": 2, "n_theta": 32, "imperfection": "random",
         "amplitude": 0.01, "mode_band": [2, 8], "delta_max": 0.02, "protocol": "dynamic",
         "ramp_time": 0.3, "output_every": 1000, "scheme": "average_acceleration",
         "step_tolerance": 0.1}


def test_error_controlled_run_resumes_to_the_uninterrupted_result(tmp_path, interrupt_after):
    scene = load_scene(None, SMALL)
    reference = run_scene(scene, tmp_path / "reference")
    steps = reference["steps"]
    assert reference["status"] == "complete"
    assert all(s["step_error"] <= SMALL["step_tolerance"] for s in steps)
    assert len({s["h"] for s in steps}) > 5  # the step varies continuously
    interrupt_after(scene, tmp_path / "killed", 12)
    record, state = load_checkpoint(tmp_path / "killed")
    assert len(record["steps"]) == 12 and state.step > 0
    assert main(["run", "--resume", str(tmp_path / "killed"), "--quiet"]) == 0
    resumed = json.loads((tmp_path / "killed" / "result.json").read_text())
    assert [s["h"] for s in resumed["steps"]] == [s["h"] for s in steps]
    a = np.load(tmp_path / "reference" / "final.npz")["x"]
    b = np.load(tmp_path / "killed" / "final.npz")["x"]
    assert np.array_equal(a, b)


def test_noise_and_step_tolerance_flags_reach_the_run(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "--w", "0.5", "--t", "5e-3", "--n-r", "2", "--n-theta", "32",
                 "--imperfection", "mode 5", "--noise", "0.01", "--delta-max", "0.005",
                 "--protocol", "dynamic", "--ramp-time", "0.1", "--scheme",
                 "average_acceleration", "--step-tolerance", "0.05", "--out", str(out),
                 "--quiet"]) == 0
    record = json.loads((out / "result.json").read_text())
    assert record["params"]["noise"] == 0.01 and record["params"]["step_tolerance"] == 0.05
    assert all(s["step_error"] <= 0.05 for s in record["steps"])


@pytest.mark.parametrize("flag,value,needle", [
    ("--step-tolerance", "-0.1", "step_tolerance"), ("--step-tolerance", "1", "step_tolerance"),
    ("--step-tolerance", "nan", "step-tolerance"), ("--noise", "-1", "noise"),
])
def test_bad_step_and_noise_flags(tmp_path, capsys, flag, value, needle):
    out = tmp_path / "out"
    assert main(["run", "--protocol", "dynamic", flag, value, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert not out.exists()
