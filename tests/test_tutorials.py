"""Every tutorial runs, with assertions on what its text claims.

Each test imports its tutorial (which must print nothing: the work is in functions) and
calls those functions at sizes small enough for the test suite.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import model

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"
ONE_DEGREE = np.radians(1.0)


def _load(name):
    spec = importlib.util.spec_from_file_location(f"tutorial_{name}", TUTORIALS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def inner_lame():
    """05_inner_lame at Delta_max = 0.05 (the tutorial itself goes to 0.1)."""
    tutorial = _load("05_inner_lame")
    return tutorial, tutorial.wrinkle(delta_max=0.05)


def test_inner_lame_imports_silently(capsys):
    """Importing 05_inner_lame prints nothing and runs no simulation."""
    _load("05_inner_lame")
    assert capsys.readouterr().out == ""


def test_inner_lame_follows_the_fvk_isometry(inner_lame, tmp_path):
    """m = 8 throughout, alpha_in on the FvK isometry, the energy rising, as the text says."""
    tutorial, (setup, records, x) = inner_lame
    last = records[-1]
    assert setup.copies == 8 and all(r["m"] == 8 for r in records)
    # alpha_in follows the FvK isometry tan a = sqrt(2 D)/(1 - D) (model.alpha_in_fvk)
    assert last["alpha_in"] == pytest.approx(model.alpha_in_fvk(last["delta"]), rel=0.05)
    # The text's claims: within 0.5 degrees from Delta = 1e-3 on; the relative excess over
    # the isometry (the imperfection's share of the slope) positive and shrinking.
    late = [r for r in records if r["delta"] >= 1e-3]
    assert all(abs(r["alpha_in"] - model.alpha_in_fvk(r["delta"])) < 0.5 * ONE_DEGREE
               for r in late)
    excess = [r["alpha_in"] / model.alpha_in_fvk(r["delta"]) - 1 for r in records]
    assert all(e > 0 for e in excess)
    assert all(b < a for a, b in zip(excess, excess[1:], strict=False))
    # alpha_out within 1 degree of Eq. alphaOut from Delta = 0.01 on.
    assert all(abs(r["alpha_out"] - model.alpha_out(r["delta"], tutorial.W)) < ONE_DEGREE
               for r in records if r["delta"] >= 0.01)
    energies = [r["energy"]["bending"] + r["energy"]["stretching"] for r in records]
    assert all(b > a for a, b in zip(energies, energies[1:], strict=False))
    text = tutorial.table(records)
    assert text.count("\n") == len(records)
    figure = tutorial.plot(setup, records, x)
    figure.savefig(tmp_path / "fig.png")
    assert (tmp_path / "fig.png").stat().st_size > 0


def test_inner_lame_energy_is_not_isometric(inner_lame):
    """The thick narrow sheet stores more than a fifth of its outer energy in stretching."""
    tutorial, (_, records, _) = inner_lame
    summary = tutorial.energy_summary(records[-1])
    assert summary["stretching_share"] > 0.2
    assert summary["eta"] == pytest.approx(np.pi * 1.5 / (8 * 0.5), rel=1e-12)
    assert summary["U_bend_model"] > 0


def test_inner_lame_sector_is_the_annulus(inner_lame):
    """Exercise 1: one and two wavelengths give the same full-annulus energies.

    tests/test_scene.py asks for 1e-6 on the ties; the energies are sums of a few hundred
    element energies of one sign, so their round-off is far below it.
    """
    tutorial, _ = inner_lame
    one = tutorial.wrinkle(0.003, sector=1)[1][-1]["energy"]
    two = tutorial.wrinkle(0.003, sector=2)[1][-1]["energy"]
    for key in ("bending", "stretching"):
        assert one[key] == pytest.approx(two[key], rel=1e-6)


def test_inner_lame_exercise_answers(inner_lame):
    """Exercises 2 and 3: where the two isometries part by 1 degree; a smaller imperfection."""
    tutorial, (_, records, _) = inner_lame
    d = np.linspace(0.01, 0.3, 2901)
    gap = np.degrees(model.alpha_in_fvk(d) - model.alpha_in(d))
    assert d[np.argmax(gap >= 1)] == pytest.approx(0.149, abs=5e-4)  # quoted to 3 decimals
    # The series sqrt(2)/4 Delta^(3/2) reaches 1 degree at (4 pi/(180 sqrt 2))^(2/3) = 0.1346.
    assert (4 * ONE_DEGREE / np.sqrt(2)) ** (2 / 3) == pytest.approx(0.13, abs=0.005)
    small = 1e-4
    assert (model.alpha_in_fvk(small) - model.alpha_in(small)) / small**1.5 == pytest.approx(
        np.sqrt(2) / 4, rel=1e-3)  # the next term is O(Delta) relative: 1e-4
    assert np.degrees(model.alpha_in_fvk(0.267)) == pytest.approx(44.9, abs=0.05)
    assert np.degrees(model.alpha_in(0.267)) == pytest.approx(42.9, abs=0.05)
    _, gentle, _ = tutorial.wrinkle(0.03, amplitude=0.5)
    assert gentle[0]["alpha_in"] < model.alpha_in_fvk(gentle[0]["delta"])
    strong = {round(r["delta"], 6): r["alpha_in"] for r in records}
    shared = [r for r in gentle if r["delta"] >= 0.025 and round(r["delta"], 6) in strong]
    assert shared
    assert all(abs(r["alpha_in"] - strong[round(r["delta"], 6)]) < np.radians(0.2)
               for r in shared)
