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
    # 48 / 6 = 8 elements per wavelength: under-resolved, and said so.
    assert any("elements per wavelength" in w for w in record["warnings"])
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


def test_sector_energies_are_whole_annulus(tmp_path, capsys):
    """A sector without a mesh takes 24 elements per wavelength, says so, and reports every
    energy for the full annulus: energy_total = bending + stretching."""
    out = tmp_path / "sector"
    argv = ["run", "--w", "0.25", "--t", "5e-3", "--imperfection", "mode 6", "--sector", "1",
            "--amplitude", "2", "--delta-max", "0.002", "--quiet", "--out", str(out)]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "ONE_PERCENT_RESOLUTION = 24" in captured.err and "n_theta = 144" in captured.err
    record = json.loads((out / "result.json").read_text())
    assert record["params"]["n_theta"] == 144 and record["params"]["n_r"] == 6
    for step in record["steps"]:
        whole = step["energy"]["bending"] + step["energy"]["stretching"]
        assert step["energy_total"] == pytest.approx(whole, rel=1e-9)
    last = record["steps"][-1]
    assert f"energy = {last['energy_total']:.4e} J" in captured.out


def test_outer_energy_is_the_integral_of_the_vtu_densities(tmp_path):
    """energy.*_outer equals the integral of final.vtu's cell densities over r - 1 >= w/4,
    computed independently by a polar midpoint rule on the exact annulus 1 + w/4 <= r <= 1 + w
    (points beyond the mesh's polygonal outer rim count zero).  n_r = 6 and a graded mesh put
    the circle inside element rows, where the old whole-row region was 8.5 % and 46 % low."""
    import meshio
    from matplotlib.tri import Triangulation

    from annulus.simulation import save_fields

    for n_r, grading in ((6, 0.0), (5, 0.5)):
        setup = InnerLame(Scene(w=0.5, t=5e-3, n_r=n_r, n_theta=48, grading=grading,
                                imperfection="none"))
        x = _state(setup, lambda p: 1e-3 * p * np.hypot(*p),
                   lambda p: 0.02 * np.cos(5 * np.arctan2(p[1], p[0])) * (np.hypot(*p) - 1) ** 2)
        record = measure(setup, x, 0.01)
        save_fields(setup, x, tmp_path, "final")
        mesh = meshio.read(tmp_path / "final.vtu")
        finder = Triangulation(*mesh.points[:, :2].T, mesh.cells_dict["triangle"]).get_trifinder()
        n_rad, n_ang = 300, 6000
        r = 1.125 + (np.arange(n_rad) + 0.5) * 0.375 / n_rad
        theta = (np.arange(n_ang) + 0.5) * 2 * np.pi / n_ang
        rr, tt = np.meshgrid(r, theta)
        cell = finder(rr * np.cos(tt), rr * np.sin(tt))
        weight = rr * (0.375 / n_rad) * (2 * np.pi / n_ang)
        for kind in ("bending", "stretching"):
            density = np.append(mesh.cell_data[f"{kind}_density"][0], 0.0)  # index -1: outside
            integral = float(np.sum(density[cell] * weight))
            assert record["energy"][f"{kind}_outer"] == pytest.approx(integral, rel=2e-3), kind


def test_vtu_strain_is_the_area_weighted_element_mean(tmp_path):
    """u = (a x^2, 0) has eps_xx = 2 a x, linear, whose element mean is its centroid value."""
    import meshio

    from annulus.simulation import save_fields

    setup = InnerLame(Scene(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="none"))
    a = 1e-3
    x = _state(setup, lambda p: np.array([a * p[0] ** 2, 0 * p[0]]), lambda p: 0 * p[0])
    save_fields(setup, x, tmp_path, "final")
    strain = meshio.read(tmp_path / "final.vtu").cell_data["strain"][0]
    centroid_x = setup.mesh.p[0, setup.mesh.t].mean(axis=0)
    assert np.allclose(strain[:, 0], 2 * a * centroid_x, rtol=0, atol=1e-12 * a)
    assert np.allclose(strain[:, 1:], 0.0, atol=1e-15)


def test_rim_curvature_energy_vanishes_at_the_reference_shape():
    """The stress-free imperfection carries no bending energy, so U_kappa_measured of the
    reference state (u = 0, w = w0 = 5 t cos 12 theta ...) is zero; it used to be 1.7e-3 J."""
    setup = InnerLame(Scene(w=1.0, t=2.67e-3, n_r=3, n_theta=96, imperfection="mode 12"))
    record = measure(setup, setup.reference_state(), 1e-4)
    assert record["model"] is not None and record["m"] == 12
    assert abs(record["kappa_n_sq_outer"]) < 1e-12
    assert record["model"]["U_kappa_measured"] == 0.0
    # The raw rim is wavy: less the circle's 4 pi^2 / L = pi it leaves > 1 /m, i.e. ~1.6e-3 J.
    assert record["kappa_sq_outer"] - np.pi > 1.0


def test_figures_of_a_sector_show_the_full_annulus():
    from annulus.observe.measurements import deformed_points
    from annulus.simulation import full_annulus

    setup = InnerLame(Scene(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="mode 6", sector=2))
    points, triangles = full_annulus(setup, deformed_points(setup, setup.reference_state()))
    assert setup.copies == 3
    assert points.shape[1] == 3 * setup.mesh.p.shape[1]
    assert triangles.shape[1] == 3 * setup.mesh.t.shape[1] and triangles.max() < points.shape[1]
    angles = np.sort(np.mod(np.arctan2(points[1], points[0]), 2 * np.pi))
    assert np.max(np.diff(angles)) < 2 * np.pi / 48 + 1e-9  # no gap around the circle


def test_run_help_gives_units_and_defaults(capsys):
    with pytest.raises(SystemExit) as done:
        main(["run", "--help"])
    assert done.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for needle in ("thickness (m) (default: 0.00267)", "(default: 0.267)", "(Pa)",
                   "(units of t)", "(default: runs/default)", "24 elements per wavelength"):
        assert needle in text, needle


def test_overwrite_clears_the_previous_run_and_an_interrupted_run_keeps_its_fields(tmp_path):
    """--overwrite removes exactly the run's files; a run stopped after its first step writes
    result.json (interrupted), final.vtu/npz and the plots of that step."""
    from annulus.io import RUN_FILES
    from annulus.simulation import run_scene

    out = tmp_path / "run"
    out.mkdir()
    for name in RUN_FILES:
        (out / name).write_bytes(b"old")
    (out / "notes.txt").write_text("mine")

    def stop(step, measured):
        raise KeyboardInterrupt

    scene = Scene(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="mode 6", amplitude=2.0,
                  delta_max=0.003)
    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, out, overwrite=True, progress=stop)
    record = json.loads((out / "result.json").read_text())
    assert record["status"] == "interrupted" and len(record["steps"]) == 1
    for name in RUN_FILES:  # rewritten, or gone where this kind of run writes no such file
        assert not (out / name).exists() or (out / name).read_bytes() != b"old", name
    assert (out / "final.vtu").exists() and (out / "shape.png").exists()
    assert (out / "notes.txt").read_text() == "mine"


def test_a_run_stopped_before_its_first_step_leaves_nothing(tmp_path, capsys, monkeypatch):
    def interrupted(self, on_step=None, start=None, **options):
        raise KeyboardInterrupt

    monkeypatch.setattr(InnerLame, "follow", interrupted)
    out = tmp_path / "never"
    assert main(["run", *TINY, "--imperfection", "none", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert "nothing was saved" in err and "--resume" not in err
    assert not out.exists()
    taken = tmp_path / "taken"  # a previous run in the folder is not touched
    taken.mkdir()
    (taken / "result.json").write_text('{"status": "complete"}')
    assert main(["run", *TINY, "--imperfection", "none", "--overwrite", "--out", str(taken)]) == 130
    assert (taken / "result.json").read_text() == '{"status": "complete"}'


def test_out_of_memory_fails_in_one_line_and_keeps_the_steps(tmp_path, capsys, monkeypatch):
    """A MemoryError (SuperLU's fill on a large mesh) ends the run as failed, resumable."""
    follow = InnerLame.follow

    def runs_out(self, on_step=None, start=None, **options):
        def counted(step):
            on_step(step)
            if step.load > 1e-3:
                raise MemoryError

        return follow(self, counted, start, **options)

    monkeypatch.setattr(InnerLame, "follow", runs_out)
    out = tmp_path / "oom"
    assert main(["run", *TINY, "--imperfection", "mode 6", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert [line for line in err if "warning" not in line] == [
        line for line in err if "run failed: out of memory" in line]
    record = json.loads((out / "result.json").read_text())
    assert record["status"] == "failed" and "--resume" in record["reason"]
    assert record["steps"] and (out / "final.vtu").exists()


def test_shape_and_top_views_share_the_colour_range_and_z_ticks_stay_few(tmp_path, monkeypatch):
    import matplotlib.figure

    from annulus import plots

    figures = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda fig, path, **kw: figures.append(fig))
    theta = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    r = np.repeat([1.0, 1.5], 64)
    points = np.vstack([r * np.tile(np.cos(theta), 2), r * np.tile(np.sin(theta), 2),
                        0.03 * np.tile(np.cos(6 * theta), 2) * (r - 0.9)])
    i = np.arange(64)
    triangles = np.hstack([np.vstack([i, (i + 1) % 64, i + 64]),
                           np.vstack([(i + 1) % 64, (i + 1) % 64 + 64, i + 64])])
    plots.shape_3d(points, triangles, tmp_path / "shape.png", "t")
    plots.top_view(points, triangles, tmp_path / "top.png", "t")
    shape, top = figures
    norms = [fig.axes[0].collections[0].norm for fig in (shape, top)]
    assert norms[0].vmin == norms[1].vmin == -norms[0].vmax
    assert norms[0].vmax == pytest.approx(np.abs(points[2]).max())
    ax3d = shape.axes[0]
    low, high = ax3d.get_zlim()
    shown = [z for z in ax3d.get_zticks() if low <= z <= high]
    assert 2 <= len(shown) <= 3


def test_record_text_encodes_each_step_once_and_matches_the_whole_record():
    import json

    from annulus import io

    text = io.RecordText()
    record = {"schema": io.SCHEMA, "status": "running", "steps": [], "timing": {"wall_s": 0.0}}
    whole = lambda r: json.loads(json.dumps(io._jsonable(r), allow_nan=False))  # noqa: E731
    assert json.loads(text(record)) == whole(record)
    for k in range(4):
        record["steps"].append({"delta": np.float64(0.1 * k), "m": np.int64(k),
                                "profile": [1.0, float("nan")], "ok": True})
        record["timing"]["wall_s"] = float(k)
        assert json.loads(text(record)) == whole(record)
    record["steps"][1] = {"delta": 5.0}  # a replaced step object is re-encoded
    assert json.loads(text(record))["steps"][1] == {"delta": 5.0}
    del record["steps"][2:]  # a shorter history (e.g. another record) is not padded
    assert json.loads(text(record)) == whole(record)
    assert text(record).count("\n  {") == 2  # one step per line


def test_memory_estimate_reproduces_the_measured_peaks():
    """Peaks measured on this machine (docs/performance.md): the FvK full annulus at the 1 %
    mesh, 321 600 unknowns, 6.3 GB; its one-wavelength sector, 13 059 unknowns, 0.33 GB;
    the exact sector, 16 578 unknowns, 1.43 GB."""
    from annulus.simulation import memory_estimate, memory_warning

    for n, kinematics, measured in ((321_600, "fvk", 6.3e9), (13_059, "fvk", 0.33e9),
                                    (16_578, "exact", 1.43e9)):
        assert 0.95 * measured < memory_estimate(n, kinematics) < 1.2 * measured
    assert memory_warning(321_600, "fvk", None) is None  # nothing known: no warning
    assert memory_warning(321_600, "fvk", 24e9) is None
    warning = memory_warning(321_600, "fvk", 4e9)
    assert "6.3 GB" in warning and "4.0 GB available" in warning


def test_a_run_too_large_for_the_memory_warns_before_its_first_step(tmp_path, capsys,
                                                                   monkeypatch):
    import annulus.simulation as simulation

    monkeypatch.setattr(simulation, "available_memory", lambda: 1e6)
    assert main(["run", *TINY, "--imperfection", "mode 6", "--out", str(tmp_path / "run")]) == 0
    err = capsys.readouterr().err
    assert "needs about" in err and "GB available" in err
    record = json.loads((tmp_path / "run" / "result.json").read_text())
    assert any("needs about" in w for w in record["warnings"])
