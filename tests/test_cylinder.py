"""Cylinder rolling (paper SI, "Testing the numerics for known cases") as a regression test."""

import json
import math

import pytest

from annulus.cli import main
from annulus.engine.material import Material
from validation.cylinder import CylinderCase, anticlastic_correction, exact_energy, run


def test_exact_energy_is_b_pi_for_the_paper_sheet():
    """U = B kappa^2 L b / 2 = B pi for kappa = 1, L = 2 pi, b = 1 (paper SI: ~3.07e-4 J)."""
    case = CylinderCase()
    assert exact_energy(case) == pytest.approx(case.material.B * math.pi, rel=1e-14)
    assert exact_energy(case) == pytest.approx(3.07e-4, rel=2e-3)


def test_p3_membrane_reproduces_the_exact_cylinder_at_nu_zero():
    """Morley holds w = x^2/2 and P3 holds u_x = -x^3/6 exactly, so only round-off remains."""
    out = run(CylinderCase(material=Material(nu=0.0), nx=8, ny=4, grading=0.0))
    assert abs(out.rel_error) < 1e-8
    assert all(s.converged for s in out.solves)


def test_anticlastic_layers_lower_the_energy_as_the_classical_estimate():
    """nu = 0.475: the free-edge layers lower U by -2 nu^2 / (beta b) ~ -1.16% (Donnell theory)."""
    case = CylinderCase(nx=8, ny=16)
    out = run(case)
    estimate = anticlastic_correction(case)
    assert estimate == pytest.approx(-0.01156, abs=1e-4)
    assert out.rel_error == pytest.approx(estimate, rel=0.1)


def test_p2_membrane_locks_on_a_coarse_mesh():
    """sym grad u in P1 cannot match -grad w (x) grad w / 2 (quadratic): spurious stretching."""
    out = run(CylinderCase(material=Material(nu=0.0), nx=8, ny=4, grading=0.0, membrane_order=2))
    assert out.rel_error > 1.0


def test_cli_json_has_exactly_the_documented_keys(capsys):
    assert main(["validate", "cylinder", "--nu", "0", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert set(record) == {"energy", "exact", "rel_error", "wall_s", "E", "nu", "t"}
    assert abs(record["rel_error"]) <= 1e-4
    assert record["nu"] == 0.0 and record["t"] == 1e-3


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--nu", "0.5"], "nu"),
        (["--nu", "-1"], "nu"),
        (["--t", "0"], "t (thickness)"),
        (["--t", "2"], "t (thickness)"),
        (["--E", "-3"], "E (Young"),
        (["--t", "inf"], "--t"),
        (["--nu", "abc"], "--nu"),
    ],
)
def test_cli_bad_input_gives_one_line_and_exit_2(capsys, argv, needle):
    assert main(["validate", "cylinder", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err
