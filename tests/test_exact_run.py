"""Exact kinematics in ``annulus run`` (annulus.scenes.exact_sheet): scene key and refusals,
cyclic sector ties of the Argyris DOFs, geometric measurements, and a short exact run."""

import json

import numpy as np
import pytest

from annulus.cli import main
from annulus.observe import observables as obs
from annulus.observe.measurements import deformed_points, hoop_strain
from annulus.scenes import ExactInnerLame, discretize
from annulus.scenes.exact_sheet import VALUE
from annulus.scenes.scene import load_scene
from validation import exact_mesh_series, exact_side_by_side

M = 6
SMALL = {"kinematics": "exact", "imperfection": f"mode {M}", "n_r": 2, "n_theta": 48, "w": 0.5}


def _symmetric(power: int):
    """A displacement with ``v(R p) = R v(p)``, ``u_z(R p) = u_z(p)`` for rotations by 2 pi/M.

    ``v = a z^power + b conj(z^(M-1))`` as a complex number ``v_x + i v_y``, and
    ``u_z = c (Re z^M + |z|^2)``: ``z^k`` is equivariant when ``k = 1 mod M``,
    ``conj(z^k)`` when ``k = -1 mod M``, ``Re z^M`` and ``|z|^2`` are invariant.  With
    ``power = M + 1`` the field is cyclically symmetric; ``M + 2`` is not.
    """
    a, b, c = 1e-2, 2e-2, 1e-2

    def field(p):
        z = p[0] + 1j * p[1]
        g = [a * z**power, a * power * z ** (power - 1), a * power * (power - 1) * z ** (power - 2)]
        k = [b * z ** (M - 1), b * (M - 1) * z ** (M - 2), b * (M - 1) * (M - 2) * z ** (M - 3)]
        # holomorphic f: f_x = f', f_y = i f', f_xx = f'', f_xy = i f'', f_yy = -f''
        V = g[0] + np.conj(k[0])
        Vx, Vy = g[1] + np.conj(k[1]), 1j * g[1] + np.conj(1j * k[1])
        Vxx, Vxy, Vyy = g[2] + np.conj(k[2]), 1j * g[2] + np.conj(1j * k[2]), -g[2] - np.conj(k[2])
        h = [c * z**M, c * M * z ** (M - 1), c * M * (M - 1) * z ** (M - 2)]
        Z = h[0].real + c * (p[0] ** 2 + p[1] ** 2)
        Zx, Zy = h[1].real + 2 * c * p[0], (1j * h[1]).real + 2 * c * p[1]
        Zxx, Zxy, Zyy = h[2].real + 2 * c, (1j * h[2]).real, -h[2].real + 2 * c
        value = np.array([V.real, V.imag, Z])
        grad = np.array([[Vx.real, Vy.real], [Vx.imag, Vy.imag], [Zx, Zy]])
        hess = np.array([[[Vxx.real, Vxy.real], [Vxy.real, Vyy.real]],
                         [[Vxx.imag, Vxy.imag], [Vxy.imag, Vyy.imag]],
                         [[Zxx, Zxy], [Zxy, Zyy]]])
        return value, grad, hess

    return field


@pytest.fixture(scope="module")
def sector():
    return discretize(load_scene(None, {**SMALL, "sector": 1}))


def test_kinematics_key_defaults_to_fvk_and_exact_takes_argyris():
    assert load_scene().kinematics == "fvk"
    scene = load_scene(None, {"kinematics": "exact"})
    assert scene.bending == "argyris"
    assert isinstance(discretize(load_scene(None, SMALL)), ExactInnerLame)


@pytest.mark.parametrize(
    "flags, needle",
    [
        (["--kinematics", "exakt"], "kinematics must be one of"),
        (["--kinematics", "exact", "--bending", "dkt"], "bending = 'dkt'"),
        (["--kinematics", "exact", "--bending", "morley"], "bending = 'morley'"),
    ],
)
def test_unsupported_exact_combinations_are_refused_before_running(tmp_path, capsys, flags,
                                                                   needle):
    out = tmp_path / "run"
    assert main(["run", *flags, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cyclic_ties_hold_a_symmetric_field_to_round_off(sector):
    """Values, gradients, Hessians and edge normal derivatives of an equivariant field."""
    def worst(field):
        x = sector.space.interpolate(field)
        return max(abs(x[s] - c @ x[m]) for s, m, c in sector.ties) / np.abs(x).max()

    assert len(sector.ties) > 0
    assert worst(_symmetric(M + 1)) < 1e-13
    assert worst(_symmetric(M + 2)) > 1e-3  # the check can fail: a non-symmetric field


def test_sector_energy_is_one_mth_of_the_full_annulus(sector):
    full = discretize(load_scene(None, SMALL))
    field = _symmetric(M + 1)
    e_sector = sector.problem.energy(sector.space.interpolate(field))
    e_full = full.problem.energy(full.space.interpolate(field))
    assert e_full > 0
    # Two meshes, so two sets of Argyris round-off (docs/contributing_tests.md): measured
    # 5e-12 and, with another CPU's BLAS kernels, 1.3e-11; the bound leaves 15x.
    assert sector.copies * e_sector == pytest.approx(e_full, rel=2e-10)


def test_green_hoop_strain_and_bond_strain_of_a_uniform_dilation():
    """phi = lambda X of a flat reference: Green strain (lambda^2 - 1)/2, bond strain lambda - 1."""
    sector = discretize(load_scene(None, {**SMALL, "sector": 1, "amplitude": 0.0}))
    lam = 0.9
    x = sector.space.interpolate(lambda p: (
        np.vstack([(lam - 1) * p, 0 * p[0]]),
        np.broadcast_to(np.array([[lam - 1, 0], [0, lam - 1], [0, 0]])[..., None],
                        (3, 2, p.shape[1])),
        np.zeros((3, 2, 2, p.shape[1]))))
    # The basis's gradient round-off delta_g (4e-11 here) moves the Green strain by at most
    # about 2 lambda delta_g, the mean over the n quadrature points adds n eps; the linear
    # strain lambda - 1 is 5e-3 away.
    space = sector.space
    grad = np.array([space.basis.interpolate(space.scale * c).grad for c in space.split(x)])
    delta_g = np.abs(grad - np.array([[lam - 1, 0], [0, lam - 1], [0, 0]])[..., None, None]).max()
    bound = 2 * lam * delta_g + 4 * grad[0, 0].size * np.finfo(float).eps
    assert hoop_strain(sector, x, (0, 1)) == pytest.approx((lam**2 - 1) / 2, abs=bound)
    ring = (sector.full_ring(sector.mesh.p, 1), sector.full_ring(deformed_points(sector, x), 1))
    assert obs.material_length_strain(*ring) == pytest.approx(lam - 1, abs=1e-12)


def test_short_exact_sector_run(tmp_path):
    """A coarse sector, a few steps: the rim stays on the cylinder to round-off, m = M."""
    scene = {"w": 1.0, "t": 6.67e-4, "imperfection": "mode 25", "sector": 1,
             "elements_per_wavelength": 6, "delta_max": 0.01}
    argv = ["run", "--quiet"] + [a for k, v in scene.items()
                                 for a in (f"--{k.replace('_', '-')}", str(v))]
    assert main([*argv, "--kinematics", "exact", "--out", str(tmp_path / "exact")]) == 0
    record = json.loads((tmp_path / "exact" / "result.json").read_text())
    assert record["status"] == "complete" and record["params"]["kinematics"] == "exact"
    last = record["steps"][-1]
    assert last["delta"] == pytest.approx(0.01) and last["m"] == 25
    setup = discretize(load_scene(None, record["params"]))
    x = np.load(tmp_path / "exact" / "final.npz")["x"]
    nodes = setup.rim_nodes
    u = setup.space.split(x)[:, setup.space.basis.nodal_dofs[VALUE, nodes]]
    theta = np.arctan2(setup.mesh.p[1, nodes], setup.mesh.p[0, nodes])
    assert np.abs(u[0] + 0.01 * np.cos(theta)).max() < 1e-15
    assert np.abs(u[1] + 0.01 * np.sin(theta)).max() < 1e-15
    grad = setup.space.split(x)[:2][:, setup.space.basis.nodal_dofs[1:3][:, nodes]]
    grad = grad * setup.space.scale[setup.space.basis.nodal_dofs[1, 0]]  # stored -> d/dx
    along = -np.sin(theta) * grad[:, 0] + np.cos(theta) * grad[:, 1]
    assert np.abs(along[0] - 0.01 * np.sin(theta)).max() < 1e-14
    assert np.abs(along[1] + 0.01 * np.cos(theta)).max() < 1e-14
    assert last["energy"]["bending"] > 0 and last["alpha_in"] > 0
    # the same scene in FvK, and the side-by-side table and plot of docs/exact.md
    assert main([*argv, "--out", str(tmp_path / "fvk")]) == 0
    fvk = exact_side_by_side.load(tmp_path / "fvk")
    text = exact_side_by_side.table(fvk, record, deltas=(0.005, 0.01))
    assert text.count("\n| 0.0") == 2 and "nan" not in text.split("Fig. 5")[0]
    # rim flanks of an inextensible rim: cos alpha = 1 - Delta in exact kinematics (measured
    # 8.24 deg against 8.11 at this mesh), FvK's isometry tan alpha = sqrt(2 Delta)/(1 - Delta)
    flank = exact_side_by_side.rim_flank_slope(tmp_path / "exact")
    assert flank == pytest.approx(np.arccos(0.99), rel=0.03)
    assert exact_side_by_side.rim_flank_slope(tmp_path / "fvk") == pytest.approx(
        np.arctan(np.sqrt(0.02) / 0.99), rel=0.03)
    exact_side_by_side.plot(fvk, record, tmp_path / "side.png")
    assert (tmp_path / "side.png").stat().st_size > 0
    # the mesh-series table of docs/exact.md, here with one "mesh"
    series = exact_mesh_series.table([("6", tmp_path / "fvk", tmp_path / "exact")],
                                     deltas=(0.005, 0.01))
    assert series.count("\n| 0.0") == 2 and "nan" not in series
    assert f"| 0.01 | {np.degrees(fvk['steps'][-1]['alpha_in']):.2f} |" in series


def test_clamped_rim_holds_the_deflection_at_the_reference():
    """rim = 'clamped': u_z, grad u_z at the rim vertices and du_z/dn at the rim edges stay
    w0's, the in-plane rim is drawn in, and the rest of the sheet moves."""
    scene = load_scene(None, {"kinematics": "exact", "w": 1.0, "t": 6.67e-4,
                              "imperfection": "mode 25", "sector": 1,
                              "elements_per_wavelength": 6, "rim": "clamped",
                              "delta_max": 0.002})
    setup = discretize(scene)
    x = setup.follow()[-1].x
    reference = setup.reference_state()
    basis = setup.space.basis
    rim = setup.space.dofs("z", np.concatenate([basis.nodal_dofs[:3, setup.rim_nodes].ravel(),
                                                basis.facet_dofs[0, setup.rim_facets]]))
    assert np.abs(x[rim] - reference[rim]).max() < 1e-15
    assert np.abs(x - reference).max() > 1e-3
    theta = np.arctan2(*setup.mesh.p[::-1, setup.rim_nodes])
    u_x = setup.space.split(x)[0, basis.nodal_dofs[VALUE, setup.rim_nodes]]
    assert np.abs(u_x + 0.002 * np.cos(theta)).max() < 1e-15


def test_slope_warning_names_the_limit_of_each_kinematics():
    """FvK runs are told of FvK's small-slope range; exact runs, which have none, only of the
    paper's range."""
    from annulus.observe import validity

    steep = [{"delta": 0.3, "m": 12, "alpha_in": validity.MAX_SLOPE + 0.01,
              "energy": {"bending_outer": 1.0, "stretching_outer": 0.0}}]
    fvk = validity.warnings(load_scene(None, {}), steep)
    exact = validity.warnings(load_scene(None, {"kinematics": "exact"}), steep)
    assert len(fvk) == len(exact) == 1
    assert "FvK's moderate-rotation range" in fvk[0]
    assert "FvK" not in exact[0] and "exact kinematics has no small-slope error" in exact[0]
    assert f"{validity.MAX_SLOPE + 0.01:.3f} rad" in exact[0]
    shallow = [{**steep[0], "alpha_in": validity.MAX_SLOPE}]
    assert validity.warnings(load_scene(None, {"kinematics": "exact"}), shallow) == []


def test_interrupted_exact_run_resumes_to_the_uninterrupted_result(tmp_path, interrupt_after):
    """Ctrl-C after the second accepted step, then ``annulus run --resume``: the same steps,
    energies and final state as one uninterrupted run (to round-off)."""
    from annulus.simulation import run_scene

    scene = load_scene(None, {**SMALL, "sector": 1, "delta_max": 0.01, "first_step": 0.002,
                              "max_step": 0.005})
    reference = run_scene(scene, tmp_path / "reference")
    assert reference["status"] == "complete" and len(reference["steps"]) >= 4

    folder = tmp_path / "interrupted"
    interrupt_after(scene, folder, 2)
    partial = json.loads((folder / "result.json").read_text())
    assert partial["status"] == "interrupted" and len(partial["steps"]) == 2
    assert main(["run", "--resume", str(folder), "--quiet"]) == 0
    done = json.loads((folder / "result.json").read_text())
    assert done["status"] == "complete" and done["params"]["kinematics"] == "exact"
    assert [s["delta"] for s in done["steps"]] == [s["delta"] for s in reference["steps"]]
    for a, b in zip(done["steps"], reference["steps"], strict=True):
        assert a["newton_iterations"] == b["newton_iterations"]
        assert a["energy_total"] == pytest.approx(b["energy_total"], rel=1e-12)
        assert a["alpha_in"] == pytest.approx(b["alpha_in"], rel=1e-12)
    with (np.load(folder / "final.npz") as resumed,
          np.load(tmp_path / "reference" / "final.npz") as uninterrupted):
        assert np.allclose(resumed["x"], uninterrupted["x"], rtol=1e-12, atol=1e-15)
