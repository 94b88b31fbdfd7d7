"""Linear buckling of the flat inner-Lamé state, the disc validation and eigen imperfections.

References: the Lamé closed form (``buckling.lame_closed_form``, derived in its docstring),
an independent 1-D radial Galerkin solution of the annulus eigenproblem (Legendre
polynomials, :func:`radial_delta_c`), the inertia of the full-annulus FvK tangent, dense
``scipy.linalg.eigh``, and the Bessel-function coefficients of the disc
(``validation/disc_buckling.py``).
"""

import json

import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse as sp
from numpy.polynomial.legendre import Legendre, leggauss

from annulus.cli import main
from annulus.engine.fvk import FvKProblem
from annulus.engine.linalg import factorize
from annulus.engine.material import Material
from annulus.scenes import buckling
from annulus.scenes.inner_lame import InnerLame
from annulus.scenes.scene import Scene
from validation import disc_buckling

MATERIAL = Material(t=2.67e-3)


def radial_delta_c(m: int, w: float, material: Material, degree: int = 24) -> float:
    """``Delta_c`` of ``w = F(r) cos(m theta)`` by a Legendre-Galerkin method in ``r``.

    Per ``pi``, the bending energy of ``F cos(m theta)`` is
    ``B/2 int [F''^2 + G^2 + 2 nu F'' G + 2 (1 - nu) m^2 (F'/r - F/r^2)^2] r dr`` with
    ``G = F'/r - m^2 F / r^2`` (Kirchhoff curvatures in polar coordinates), and the
    geometric term ``Delta/2 int [N_rr F'^2 + N_tt m^2 F^2 / r^2] r dr`` with the closed-form
    Lamé stress.  ``F`` is free at both rims, as ``w`` is.
    """
    R, nu = 1.0 + w, material.nu
    x, weights = leggauss(2 * degree + 4)
    r = 1.0 + 0.5 * (x + 1.0) * w
    W = 0.5 * w * weights * r
    polys = [Legendre.basis(k, domain=[1.0, R]) for k in range(degree + 1)]
    F, F1, F2 = (np.array([p.deriv(d)(r) if d else p(r) for p in polys]) for d in range(3))
    G, H = F1 / r - m**2 * F / r**2, m * (F1 / r - F / r**2)

    def gram(a, b, weight=1.0):
        return (a * W * weight) @ b.T

    K_b = material.B * (gram(F2, F2) + gram(G, G) + nu * (gram(F2, G) + gram(G, F2))
                        + 2.0 * (1.0 - nu) * gram(H, H))
    lame = buckling.lame_closed_form(r, w, nu, material.Y / (1.0 - nu**2))
    K_1 = gram(F1, F1, lame["N_rr"]) + gram(F, F, lame["N_tt"] * m**2 / r**2)
    return 1.0 / sl.eigh(-K_1, K_b, eigvals_only=True).max()


# --- the prestress ---------------------------------------------------------------------

def test_lame_closed_form_solves_the_membrane_problem():
    w, nu, Y = 0.67, 0.3, 2.0
    lame = buckling.lame_closed_form(np.array([1.0, 1.0 + w]), w, nu, Y)
    assert lame["u_r"][0] == pytest.approx(-1.0)
    assert lame["N_rr"][1] == pytest.approx(0.0, abs=1e-12)
    # Radial equilibrium d(r N_rr)/dr = N_tt, by central differences.
    r, h = np.linspace(1.1, 1.5, 5), 1e-5
    ahead, back = (buckling.lame_closed_form(r + s, w, nu, Y) for s in (h, -h))
    d_rN = ((r + h) * ahead["N_rr"] - (r - h) * back["N_rr"]) / (2 * h)
    np.testing.assert_allclose(d_rN, buckling.lame_closed_form(r, w, nu, Y)["N_tt"], rtol=1e-7)


def _prestress_errors(n_r: int) -> tuple[float, float]:
    """Relative L2 error of (N_rr, N_tt) and max error of N_tt for 1.2 < r < 1.8."""
    s = buckling.strip(1.0, MATERIAL, n_r, 8 * n_r)
    N = FvKProblem(s.space, MATERIAL).fields(s.membrane).N
    x = np.asarray(s.space.bending_basis.global_coordinates())
    dx = s.space.bending_basis.dx
    r = np.hypot(x[0], x[1])
    e_r, e_t = x / r, np.stack([-x[1], x[0]]) / r
    N_rr = np.einsum("i...,ij...,j...->...", e_r, N, e_r)
    N_tt = np.einsum("i...,ij...,j...->...", e_t, N, e_t)
    exact = buckling.lame_closed_form(r, 1.0, MATERIAL.nu, MATERIAL.Y / (1 - MATERIAL.nu**2))
    l2 = np.sqrt(np.sum(((N_rr - exact["N_rr"]) ** 2 + (N_tt - exact["N_tt"]) ** 2) * dx)
                 / np.sum((exact["N_rr"] ** 2 + exact["N_tt"] ** 2) * dx))
    inside = (r > 1.2) & (r < 1.8)
    interior = np.max(np.abs(N_tt - exact["N_tt"])[inside]) / np.max(np.abs(exact["N_tt"]))
    return l2, interior


def test_fe_prestress_converges_to_the_lame_closed_form():
    # The strip's cuts carry the rotated periodic ties.  The free outer rim is a polygon,
    # traction free on its chords, so the stress near its corners is O(h) off the circle's:
    # the L2 error converges like h^1.5, the interior error like h^2 or faster.
    errors = np.array([_prestress_errors(n) for n in (8, 16, 32)])
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all((1.3 < rates[:, 0]) & (rates[:, 0] < 1.8)), (errors, rates)
    assert np.all((1.8 < rates[:, 1]) & (rates[:, 1] < 3.0)), (errors, rates)
    assert errors[-1, 0] < 1e-3 and errors[-1, 1] < 5e-5


# --- the eigenproblem ------------------------------------------------------------------

def test_eigsh_matches_dense_eigenvalues_with_overtones():
    s = buckling.strip(1.0, MATERIAL, 6, 48)
    mode = buckling.buckling_mode(s, 4)
    T = buckling.bloch_constraint(s, 4)
    A = (T.T @ sp.block_diag([-s.K_stress, -s.K_stress]) @ T).toarray()
    M = (T.T @ sp.block_diag([s.K_bending, s.K_bending]) @ T).toarray()
    mu = sl.eigh(A, M, eigvals_only=True)
    dense = np.sort(1.0 / mu[mu > 0])[::2]  # each Bloch eigenvalue is double
    np.testing.assert_allclose([mode.delta_c, *mode.higher], dense[:3], rtol=1e-8)


@pytest.mark.parametrize("w", [1.0, 0.33])
def test_fe_agrees_with_the_radial_galerkin_solution(w):
    for m in (2, 5, 12):
        fe = buckling.curve(w, MATERIAL, range(m, m + 1), n_r=2)[0].delta_c
        reference = radial_delta_c(m, w, MATERIAL)
        assert radial_delta_c(m, w, MATERIAL, degree=16) == pytest.approx(reference, rel=1e-9)
        assert fe == pytest.approx(reference, rel=6e-3), (w, m)


def test_delta_c_converges_at_rate_two():
    reference = radial_delta_c(5, 1.0, MATERIAL)
    errors = [abs(buckling.curve(1.0, MATERIAL, range(5, 6), n_r=2,
                                 elements_per_wavelength=n)[0].delta_c / reference - 1)
              for n in (6, 12, 24)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((1.7 < rates) & (rates < 2.4)), (errors, rates)
    assert errors[-1] < 4e-3


def test_delta_c_scales_as_t_squared():
    # K_bending ~ B ~ t^3 and K_1 ~ Y ~ t: Delta_c = (B / Y) lambda(m, w, nu).
    thin = Material(t=MATERIAL.t / 4)
    ratio = (buckling.curve(1.0, MATERIAL, range(7, 8), n_r=2)[0].delta_c
             / buckling.curve(1.0, thin, range(7, 8), n_r=2)[0].delta_c)
    assert ratio == pytest.approx(16.0, rel=1e-9)


def _flat_inertia(scene: Scene, deltas) -> list[int]:
    setup = InnerLame(scene)
    counts = []
    for delta in deltas:
        constraint = setup.constraint(delta)
        x = constraint.g.copy()
        columns, eta = setup.problem.relax(x, constraint)
        dy = np.zeros(constraint.T.shape[1])
        dy[columns] = eta
        x = x + constraint.T @ dy
        counts.append(factorize(constraint.reduce_matrix(setup.problem.tangent(x)))
                      .negative_pivots)
    return counts


def test_strip_thresholds_are_those_of_the_full_annulus_tangent():
    # The FvK tangent of the full 4 x 32 annulus at the flat state: two negative directions
    # (the tilt, m = 1) for every Delta > 0, two more past each Bloch strip's Delta_c(m).
    scene = Scene(imperfection="none", n_r=4, n_theta=32)
    s = buckling.strip(1.0, MATERIAL, 4, 32)
    d2, d3 = (buckling.buckling_mode(s, m).delta_c for m in (2, 3))
    counts = _flat_inertia(scene, [0.5 * d2, 0.999 * d2, 1.001 * d2, 0.999 * d3, 1.001 * d3])
    assert counts == [2, 2, 4, 4, 6]


def test_tilt_costs_no_bending_and_lowers_the_energy():
    s = buckling.strip(1.0, MATERIAL, 4, 192)
    tilt = buckling.tilt(s, MATERIAL)
    assert abs(tilt.bending) < 1e-8 * MATERIAL.B  # round-off of x^T K x
    assert tilt.geometric < 0.0
    assert tilt.geometric == pytest.approx(tilt.closed_form, rel=5e-4)
    assert tilt.delta_c == 0.0
    assert buckling.tilt_curvature(0.2, MATERIAL) < 0.0


def test_cyclic_ties_pair_radii_on_a_rounding_boundary():
    # w = 0.67 with 128 rows puts a cut DOF at r = 1.0235546875, where rounding the two cuts'
    # radii to 9 digits disagreed (KeyError in cyclic_ties before it matched nearest radii).
    s = buckling.strip(0.67, MATERIAL, 128, 1200)
    wb = s.space.bending_basis
    second = s.space.mesh.facets_satisfying(
        lambda p: np.abs(-np.sin(s.angle) * p[0] + np.cos(s.angle) * p[1]) < 1e-10)
    assert len(s.ties) == wb.get_dofs(second).all().size


def test_bad_wavenumbers_are_refused():
    s = buckling.strip(1.0, MATERIAL, 2, 32)
    for m in (1, 8):
        with pytest.raises(ValueError, match="wavenumber"):
            buckling.buckling_mode(s, m)
    with pytest.raises(ValueError, match="even"):
        buckling.strip(1.0, MATERIAL, 2, 31)


# --- eigen imperfections ---------------------------------------------------------------

def _ring_values(setup: InnerLame, j: int) -> np.ndarray:
    nodal = setup.space.bending_basis.nodal_dofs[0]
    return setup.w0[nodal[setup.ring(j)]]


def test_eigen_imperfection_on_full_annulus_and_sector():
    kw = {"imperfection": "eigen 6", "amplitude": 0.5, "n_r": 4, "n_theta": 48}
    full, sector = InnerLame(Scene(**kw)), InnerLame(Scene(**kw, sector=2))
    nodal = full.space.bending_basis.nodal_dofs[0]
    assert np.max(np.abs(full.w0[nodal])) == pytest.approx(0.5 * MATERIAL.t, rel=1e-9)
    outer = _ring_values(full, 4)
    spectrum = np.abs(np.fft.rfft(outer))
    # Bloch wavenumber 6 on a mesh of 24-fold symmetry (the checkerboard's two columns):
    # only 6 and its alias 24 - 6 = 18, the latter from the mesh, small.
    assert spectrum[18] < 1e-2 * spectrum[6]
    assert np.delete(spectrum, [6, 18]).max() < 1e-10 * spectrum[6]
    assert outer[0] == pytest.approx(np.max(np.abs(outer)))  # a crest on theta = 0
    for j in (0, 2, 4):
        np.testing.assert_allclose(_ring_values(sector, j), _ring_values(full, j)[:16],
                                   atol=1e-12)
    # Stress free: the reference state has no energy.
    assert full.problem.energy(full.reference_state()) == pytest.approx(0.0, abs=1e-20)


def test_eigen_without_m_is_the_critical_mode():
    setup = InnerLame(Scene(imperfection="eigen", amplitude=1.0, n_r=3, n_theta=36))
    spectrum = np.abs(np.fft.rfft(_ring_values(setup, 3)))
    assert np.argmax(spectrum) == 2  # Delta_c(m) grows with m: m = 2 is critical


@pytest.mark.parametrize(("kw", "match"), [
    ({"imperfection": "eigen", "sector": 1}, "sector needs"),
    ({"imperfection": "eigen 12", "n_theta": 193}, "even n_theta"),
    ({"imperfection": "eigen 1"}, "integer M >= 2"),
    ({"imperfection": "eigen x"}, "integer M >= 2"),
    ({"imperfection": "eigen 12", "sector": 5}, "must divide"),
])
def test_bad_eigen_scenes_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        Scene(**kw)


# --- the disc validation ---------------------------------------------------------------

@pytest.mark.parametrize("bc", disc_buckling.BOUNDARY_CONDITIONS)
def test_disc_coefficient_converges_to_the_bessel_root(bc):
    results = [disc_buckling.run(bc, 0.3, n) for n in (2, 3, 4)]
    errors = np.abs([r.rel_error for r in results])
    rates = np.log2(errors[:-1] / errors[1:]) / 1.0  # each refinement halves h
    assert np.all((1.7 < rates) & (rates < 2.3)), (errors, rates)
    assert errors[-1] < 5e-3


def test_disc_exact_coefficients():
    assert disc_buckling.exact_coefficient("clamped", 0.3) == pytest.approx(14.682, abs=1e-3)
    # Timoshenko & Gere, sec. 9.2: 4.20 for nu = 0.3; nu -> 1 gives j_{0,1}^2 = 5.783.
    assert disc_buckling.exact_coefficient("simple", 0.3) == pytest.approx(4.198, abs=1e-3)
    assert disc_buckling.exact_coefficient("simple", 0.999) == pytest.approx(5.78, abs=1e-2)


# --- command line ----------------------------------------------------------------------

def test_buckle_command(tmp_path, capsys):
    out = tmp_path / "b"
    assert main(["buckle", "--modes", "2..4", "--t", "1e-3", "--json", "--out", str(out)]) == 0
    record = json.loads(capsys.readouterr().out)
    assert [mode["m"] for mode in record["modes"]] == [2, 3, 4]
    deltas = [mode["delta_c"] for mode in record["modes"]]
    assert record["critical"] == {"m": 2, "delta_c": min(deltas)}
    assert record["tilt"]["delta_c"] == 0.0 and record["tilt"]["geometric"] < 0
    assert sorted(p.name for p in out.iterdir()) == [
        "buckling.json", "mode_002.vtu", "mode_003.vtu", "mode_004.vtu"]
    import meshio

    written = meshio.read(out / "mode_003.vtu")
    assert np.max(np.abs(written.point_data["w"])) == pytest.approx(1.0)
    assert json.loads((out / "buckling.json").read_text()) == record
    assert main(["buckle", "--modes", "2..2", "--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["buckle", "--modes", "1..5"],
    ["buckle", "--modes", "5..2"],
    ["buckle", "--modes", "x"],
    ["buckle", "--nu", "0.7"],
    ["validate", "disc-buckling", "--bc", "free"],
    ["validate", "disc-buckling", "--refinements", "9"],
])
def test_bad_buckle_input(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("annulus: error:") and len(err.strip().splitlines()) == 1


def test_validate_disc_buckling_json(capsys):
    assert main(["validate", "disc-buckling", "--bc", "simple", "--nu", "0.3",
                 "--refinements", "4", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert abs(record["rel_error"]) < 5e-3
    assert record["exact"] == pytest.approx(4.198, abs=1e-3)
