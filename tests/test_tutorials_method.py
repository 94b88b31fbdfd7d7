"""The method tutorials (docs/tutorials/01-04) run, and what their text states holds.

Each test imports one tutorial (which must print nothing: the work lives in functions)
and calls its functions at the tutorial's own sizes or smaller.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"


def _load(name, capsys):
    spec = importlib.util.spec_from_file_location(f"tutorial_{name}", TUTORIALS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    assert capsys.readouterr().out == ""  # importing has no side effects
    return module


def test_kirchhoff_plate_converges_at_second_order(capsys):
    """Morley centre deflections of the square plate converge at order 2 to the series values.

    References: Navier's series (Timoshenko & Woinowsky-Krieger 1959, §30, Eq. 137,
    Table 8: 0.00406) and the edge-moment superposition of §44 (Table 35: 0.00126;
    0.00126532 to six digits), as computed by ``validation.plate``.  The rate window
    1.8-2.2 is the proven order 2 of the Morley deflection with a margin of three times
    the largest measured pre-asymptotic deviation from n = 8 on (0.06, clamped 8 -> 16);
    the caps at n = 32 are the tutorial's stated 2.5 % and 0.5 % (measured 2.10 % and
    0.46 %, as in docs/elements.md).
    """
    plate = _load("01_kirchhoff_plate", capsys)
    from validation.plate import navier_coefficient

    # The series on the page is the validation's, and matches the book's table.
    assert plate.navier_coefficient() == pytest.approx(navier_coefficient(), rel=1e-14)
    assert plate.reference("simple") == pytest.approx(0.00406, abs=5e-6)
    # 0.00126532: Taylor & Govindjee, Commun. Numer. Meth. Eng. 20 (2004) 757 (six digits).
    assert plate.reference("clamped") == pytest.approx(0.00126532, rel=1e-5)
    # The form on the page is the engine's: a sum of ~20 products per entry, a few eps.
    assert plate.engine_form_difference(4) < 1e-14
    study = plate.convergence((8, 16, 32))
    for bc, cap in (("clamped", 0.025), ("simple", 0.005)):
        rates, errors = study[bc]["rate"], study[bc]["error"]
        assert np.all((rates > 1.8) & (rates < 2.2)), (bc, rates)
        assert np.all(errors > 0.0), (bc, errors)  # too soft, as the text says
        assert errors[-1] < cap, (bc, errors)
    figure = plate.convergence_figure(study)
    assert len(figure.axes[0].lines) == 3


def test_fvk_forms_taylor_rates(capsys):
    """The hand-assembled residual and tangent are the energy's derivatives (Taylor order 2).

    Dropping the geometric stiffness ``stress_tangent`` leaves a first-order tangent
    remainder.  Windows: order 2 +- 0.1 and order 1 +- 0.1 over the decades from e = 1e-2
    to 1e-4 (the remainder is e^2 (C2 + O(e)), resp. e (C1 + O(e)); measured within 0.05
    of 2 and 1 there, round-off reached only below e = 1e-8).  The page's assembly agrees
    with the engine's forms and kernel to round-off: each entry is a sum of a few hundred
    quadrature terms, so 1e-13 of the largest entry is a generous multiple of eps.
    """
    tutorial = _load("02_fvk_forms", capsys)
    for name, value in tutorial.agreement(2).items():
        assert value < 1e-13, (name, value)
    steps = np.array([1e-2, 1e-3, 1e-4])
    results = {}
    for order in (1, 3):
        full = results[order, True] = tutorial.taylor(order, True, steps, n=3)
        assert np.all(np.abs(full["order_E"] - 2.0) < 0.1), full["order_E"]
        assert np.all(np.abs(full["order_R"] - 2.0) < 0.1), full["order_R"]
        dropped = results[order, False] = tutorial.taylor(order, False, steps, n=3)
        assert np.all(np.abs(dropped["order_R"] - 1.0) < 0.1), dropped["order_R"]
        assert np.allclose(dropped["r_E"], full["r_E"])  # the energy check does not see K
    figure = tutorial.taylor_figure(results)
    assert len(figure.axes[0].lines) == 5


def test_cylinder_newton_constraints_locking_and_certificate(capsys):
    """Plain Newton fails, predictor + minimize roll the exact cylinder, P2 locks, P3 does not.

    References: the zero-strain parabolic cylinder (energy B kappa^2 L b / 2, exact in
    P3 + Morley, validation/cylinder.py); Euler's clamped-clamped load 4 pi^2 B / L^2 and
    the inextensible post-buckling shortening pi^2 A^2 / (4 L) of w = A (1 - cos)/2.
    Tolerances: 1e-10 relative is minimize's energy_tol (the convergence test itself);
    the P2 h-ratio window 2^(4 +- 0.2) is the (h^2 kappa / t)^2 law's order 4 with the
    same margin as the plate rates, measured 16.4; the t-ratio (t1/t2)^2 = 100 +- 5 %,
    measured 100.0; the amplitude window 5 % covers the discrete threshold's bracket
    [0.97, 1.03] delta_c (3 % in delta - delta_c at 1.5 delta_c gives 3 % in A^2 and
    1.5 % in A) with margin, measured 1.4 %.
    """
    tutorial = _load("03_cylinder_newton", capsys)
    problem = tutorial.sheet()
    constraint = tutorial.cylinder_constraint(problem.space, 1.0)
    U = 0.5 * tutorial.MATERIAL.B * tutorial.LENGTH
    history = tutorial.plain_newton(problem, constraint, np.zeros(problem.space.size))
    assert all(energy > 1e9 * U for energy, _ in history)  # plain Newton wanders
    assert any(negative > 0 for _, negative in history)
    assert not tutorial.minimize(problem, np.zeros(problem.space.size), constraint).converged
    guess, result = tutorial.roll(problem)
    assert abs(problem.energy(guess) / U - 1.0) < 1e-10
    assert result.converged and result.iterations == 1 and result.negative_eigenvalues == 0
    assert abs(result.energy / U - 1.0) < 1e-10

    delta_c = tutorial.euler_delta()
    assert delta_c == pytest.approx(np.pi**2 * tutorial.MATERIAL.t**2 / (3 * tutorial.LENGTH))
    counts = []
    for ratio in (0.97, 1.03, 2.0, 2.06):
        stationarity, negative = tutorial.inertia(ratio * delta_c)
        assert stationarity < 1e-10  # stationary by minimize's own test
        counts.append(negative)
    assert counts == [0, 1, 1, 2]
    flat_energy, buckled, amplitude = tutorial.buckle(1.5)
    assert buckled.converged and buckled.saddles >= 1 and buckled.negative_eigenvalues == 0
    assert buckled.energy < flat_energy
    assert amplitude == pytest.approx(tutorial.inextensible_amplitude(1.5), rel=0.05)

    rows = tutorial.locking(meshes=((4, 2), (8, 4)))
    error = {(r["order"], r["t"], r["nx"]): r["rel_error"] for r in rows}
    assert all(abs(error[3, t, nx]) < 1e-10 for t in (1e-3, 1e-4) for nx in (4, 8))
    for t in (1e-3, 1e-4):
        assert 2**3.8 < error[2, t, 4] / error[2, t, 8] < 2**4.2
    for nx in (4, 8):
        assert error[2, 1e-4, nx] / error[2, 1e-3, nx] == pytest.approx(100.0, rel=0.05)
    figure = tutorial.locking_figure(rows)
    assert len(figure.axes[0].lines) == 5

    # The text's numbers at nu = 0.475, to the digits it prints.
    measured, estimate = tutorial.anticlastic()
    assert round(100 * measured, 3) == -1.168 and round(100 * estimate, 3) == -1.156
    assert round(100 * (measured / estimate - 1), 1) == 1.1


def test_buckling_thresholds_tilt_inertia_and_disc(capsys):
    """Delta_c(m) rises from m = 2, the tilt is critical at 0, the disc meets the Bessel roots.

    The full-annulus tangent's inertia at the flat state changes at the strip's thresholds.

    References: the Lamé closed form (buckling.lame_closed_form), the tilt's closed form
    (buckling.tilt_curvature), the Bessel-root coefficients j_{1,1}^2 and the root of
    x J0 = (1 - nu) J1 (validation/disc_buckling.py; Timoshenko & Gere §9.2: 4.20), and
    lambda(2) = 2.24 at w = 1, nu = 0.475 (docs/wavenumber.md, which tests/test_buckling.py
    checks against an independent radial Galerkin solution to 0.6 %).  Tolerances: the
    tutorial's one-digit statements (1 %, 5e-4, 1.7e-4, 2.6e-4 read as their rounding
    intervals); ARPACK against dense eigh to 1e-8 and the tilt to 5e-4, as
    tests/test_buckling.py derives them; the disc rate window 2 +- 0.2 is the Morley order
    with ten times the measured deviation (0.02) from refinement 3 on.
    """
    tutorial = _load("04_buckling", capsys)
    p = tutorial.prestress(8, 64)
    scale = np.abs(p["exact_tt"]).max()
    difference = np.abs(p["N_tt"] - p["exact_tt"]) / scale
    inside = (p["r"] > 1.2) & (p["r"] < 1.8)
    assert 0.005 <= difference.max() < 0.015
    assert p["r"][np.argmax(difference)] > 1.9  # at the outer rim
    assert difference[inside].max() < 5.5e-4
    dense, arpack = tutorial.pencil_by_hand(2)
    assert dense[1] == pytest.approx(dense[0], rel=1e-10)  # phi and i phi
    assert arpack == pytest.approx(dense[0], rel=1e-8)

    curve = tutorial.critical_curve(range(2, 9))
    assert np.all(np.diff(curve["lambda"]) > 0.0)
    assert abs(curve["lambda"][0] - 2.24) < 0.005
    high = tutorial.critical_curve(range(30, 31))
    assert 1.0 < high["lambda"][0] / high["asymptote"][0] < 1.015  # "within about 1 %"
    thin = tutorial.Material(t=tutorial.MATERIAL.t / 2)
    thin = tutorial.critical_curve(range(5, 6), material=thin)
    assert thin["delta_c"][0] / curve["delta_c"][3] == pytest.approx(0.25, rel=1e-9)

    tilt = tutorial.tilt()
    assert abs(tilt.bending) < 1e-8 * tutorial.MATERIAL.B
    assert tilt.geometric < 0.0 and tilt.delta_c == 0.0
    assert tilt.geometric == pytest.approx(tilt.closed_form, rel=5e-4)
    d2, d3, d4 = tutorial.thresholds((2, 3, 4))
    counts = tutorial.flat_inertia([0.5 * d2, 0.999 * d2, 1.001 * d2, 0.999 * d3, 1.001 * d3,
                                    1.001 * d4])
    assert counts == [2, 2, 4, 4, 6, 8]
    figure = tutorial.curve_figure(curve)
    assert len(figure.axes) == 3
    assert tutorial.prestress_figure(p).axes[0].get_xlabel() == "r"

    from validation import disc_buckling

    study = tutorial.disc_study((3, 4, 5))
    for bc, sign in (("clamped", -1.0), ("simple", 1.0)):
        rates, errors = study[bc]["rate"], study[bc]["error"]
        assert np.all((rates > 1.8) & (rates < 2.2)), (bc, rates)
        assert np.all(np.sign(errors) == sign), (bc, errors)
    assert 1.65e-4 <= -study["clamped"]["error"][-1] < 1.75e-4
    assert 2.55e-4 <= study["simple"]["error"][-1] < 2.65e-4
    page = tutorial.disc_coefficient("simple", 3)
    assert page == pytest.approx(disc_buckling.run("simple", 0.3, 3).coefficient, rel=1e-10)
