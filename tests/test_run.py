"""`annulus run` end to end on a tiny scene, the measurements on synthetic states, bad input."""

import json

import numpy as np
import pytest

from annulus.cli import main
from annulus.observe.measurements import measure
from annulus.scenes import InnerLame, Scene

TINY = ["--w", "0.5", "--t", "5e-3", "--n-r", "3", "--n-theta", "48", "--delta-max", "0.003",
        "--amplitude", "2", "--quiet"]


def _state(setup, u_fun, w_fun):
    return setup.space.join(setup.space.interpolate_u(u_fun), setup.space.project_w(w_fun))


def test_measure_synthetic_mode_and_energy_density():
    """w = A cos(m theta) r gives m; a parabolic cylinder w = k x^2/2 has density B k^2/2.

    The outer region r - 1 >= w/4 = 0.125 cuts the second of six element rows: its area in
    the mesh is the outer polygon's, (N/2) R^2 sin(2 pi/N), less the disk's, pi (1 + w/4)^2.
    """
    scene = Scene(w=0.5, t=5e-3, n_r=6, n_theta=96, imperfection="none")
    setup = InnerLame(scene)
    zero = lambda p: 0 * p  # noqa: E731
    x = _state(setup, zero, lambda p: 0.01 * np.cos(7 * np.arctan2(p[1], p[0])))
    record = measure(setup, x, 0.01)
    assert record["m"] == 7 and record["m_mid"] == 7 and record["m_fourier"] == 7
    kappa = 0.3
    x = _state(setup, zero, lambda p: kappa * p[0] ** 2 / 2)
    record = measure(setup, x, 0.01)
    area = setup.space.bending_basis.dx.sum(axis=1)
    outer_area = 48 * 1.5**2 * np.sin(2 * np.pi / 96) - np.pi * 1.125**2
    B = scene.material.B
    assert record["energy"]["bending"] == pytest.approx(0.5 * B * kappa**2 * area.sum(), rel=1e-10)
    assert record["energy"]["bending_outer"] == pytest.approx(
        0.5 * B * kappa**2 * outer_area, rel=1e-10
    )
    assert sum(record["ring_energy"]) == pytest.approx(
        record["energy"]["bending"] + record["energy"]["stretching"], rel=1e-12
    )


def test_measure_zigzag_slope_at_the_inner_rim():
    """A piecewise-linear zigzag of slope s in theta along r = 1 gives alpha = atan(s) there."""
    scene = Scene(w=0.5, t=5e-3, n_r=2, n_theta=64, imperfection="none")
    setup = InnerLame(scene)
    period = 2 * np.pi / 8
    slope = 0.2

    def zigzag(p):
        theta = np.mod(np.arctan2(p[1], p[0]), period)
        return slope * np.hypot(p[0], p[1]) * np.minimum(theta, period - theta) * 2 / 2

    x = setup.space.join(np.zeros(setup.space.n_u), np.zeros(setup.space.n_w))
    w_nodal = zigzag(setup.mesh.p)
    x[setup.space.n_u + setup.space.bending_basis.nodal_dofs[0]] = w_nodal
    record = measure(setup, x, 0.0)
    # Nodes sit on the unit circle: height against chord arclength, chord = 2 sin(h/2) per arc h.
    h = 2 * np.pi / 64
    expected = np.arctan(slope * h / (2 * np.sin(h / 2)))
    assert record["alpha_in"] == pytest.approx(expected, rel=1e-12)


def test_run_writes_a_complete_result(tmp_path):
    out = tmp_path / "run"
    assert main(["run", *TINY, "--imperfection", "mode 6", "--out", str(out)]) == 0
    record = json.loads((out / "result.json").read_text())
    assert record["status"] == "complete" and record["schema"] == "annulus.result/1"
    steps = record["steps"]
    assert steps[-1]["delta"] == pytest.approx(0.003)
    for key in ("delta", "converged", "stable", "newton_iterations", "m", "alpha_in", "alpha_out",
                "strain_theta_outer", "radial_strain", "energy", "model"):
        assert key in steps[-1]
    assert set(steps[-1]["energy"]) == {"bending", "stretching", "bending_outer",
                                        "stretching_outer"}
    assert all(s["converged"] and s["stable"] for s in steps)
    assert np.all(np.diff([s["energy_total"] for s in steps]) > 0)
    assert record["params"]["imperfection"] == "mode 6" and record["params"]["n_theta"] == 48
    for name in ("final.vtu", "final.npz", "state.npz", "shape.png", "top.png", "energy.png",
                 "slopes.png"):
        assert (out / name).stat().st_size > 0


def test_same_seed_same_result(tmp_path):
    results = []
    for name in ("a", "b"):
        out = tmp_path / name
        argv = ["run", *TINY, "--imperfection", "random", "--seed", "3", "--out", str(out)]
        assert main(argv) == 0
        results.append(json.loads((out / "result.json").read_text())["steps"])
    assert [s["energy_total"] for s in results[0]] == [s["energy_total"] for s in results[1]]


def test_hoop_strain_of_a_uniform_dilation():
    """u = e x (uniform dilation) has FvK strain e I, so the hoop strain of every ring is e."""
    from annulus.observe.measurements import hoop_strain

    setup = InnerLame(Scene(w=0.5, t=5e-3, n_r=4, n_theta=96, imperfection="none"))
    e = 1e-3
    x = setup.space.join(setup.space.interpolate_u(lambda p: e * p), np.zeros(setup.space.n_w))
    for ring in (0, 3):
        assert hoop_strain(setup, x, ring) == pytest.approx(e, rel=1e-12)
