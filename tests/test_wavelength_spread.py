"""The wavelength-spread comparison (validation/wavelength_spread.py): its ring measures on
fields with known crossings, its fit, and one small full-annulus run against its sector."""

import csv
import json

import numpy as np
import pytest
from scipy.optimize import brentq

from annulus.scenes.scene import load_scene
from annulus.simulation import run_scene
from validation import wavelength_spread as spread


def _phase(theta, m, eps):
    return m * theta + eps * np.sin(theta)


@pytest.mark.parametrize("eps", [0.0, 1.5])
def test_crossings_of_a_known_phase(eps):
    """z = sin(m theta + eps sin theta) crosses zero where the phase is k pi; sampled on
    4000 nodes in any order, the linear interpolation finds each within its error bound."""
    m, n = 7, 4000
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rng = np.random.default_rng(1)
    order = rng.permutation(n)  # any node order
    got = spread.crossings(theta[order], np.sin(_phase(theta, m, eps))[order])
    exact = np.sort([brentq(lambda x, k=k: _phase(x, m, eps) - k * np.pi, 0, 2 * np.pi)
                     for k in range(1, 2 * m)] + [0.0])
    assert got.size == 2 * m
    h = 2 * np.pi / n
    # linear interpolation of a smooth zero: error <= h^2 max|z''| / (8 min|z'|) per node gap
    bound = h**2 * (eps + (m + eps) ** 2) / (8 * (m - eps))
    gap = np.abs((got - exact + np.pi) % (2 * np.pi) - np.pi)
    assert gap.max() <= bound


def test_periodic_ring_has_no_spread_and_a_modulated_one_has():
    m = 7
    theta = np.linspace(0, 2 * np.pi, 2800, endpoint=False)
    lam = spread.wavelengths(spread.crossings(theta, np.sin(_phase(theta, m, 0.0))))
    cv, factor = spread.spread(lam)
    assert lam.size == 2 * m and np.allclose(lam, 2 * np.pi / m, rtol=1e-9)
    assert cv < 1e-9 and factor == pytest.approx(1.0, abs=1e-12)
    lam = spread.wavelengths(spread.crossings(theta, np.sin(_phase(theta, m, 1.5))))
    cv, factor = spread.spread(lam)
    # F - 1 = <delta^2> - <delta^3> + ... with delta = lambda/mean - 1: the remainder past
    # CV^2 = <delta^2> is at most CV^2 d/(1 - d), d = max|delta| (a geometric series)
    d = np.abs(lam / lam.mean() - 1).max()
    assert 0.05 < cv < 0.5 and abs(factor - 1 - cv**2) <= cv**2 * d / (1 - d)
    assert lam.sum() == pytest.approx(2 * 2 * np.pi)  # each point of the ring in two wrinkles


def test_an_odd_crossing_count_is_refused():
    with pytest.raises(ValueError, match="even number"):
        spread.wavelengths(np.array([0.1, 1.0, 2.0, 3.0, 4.0]))


def test_the_fit_recovers_a_line():
    rows = [{"factor_outer": 1 + x, "excess": 0.01 + 2 * x, "cv_outer": 0.1}
            for x in (0.01, 0.02, 0.04, 0.05)]
    fitted = spread.fit(rows)
    assert fitted["slope"] == pytest.approx(2.0) and fitted["intercept"] == pytest.approx(0.01)
    assert fitted["slope_se"] < 1e-10 and spread.fit(rows[:2]) is None


def test_bad_run_folder_is_one_error_line(tmp_path, capsys):
    assert spread.main([str(tmp_path / "nothing"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wavelength_spread: error:")


def test_a_small_full_annulus_against_its_sector(tmp_path, capsys):
    """A 3 x 96 dynamic run to the ramp's end against the quasi-static sectors of its m on
    the two meshes that bracket its columns per wavelength (m = 11 when measured: 8 and 9);
    the numbers mean nothing about the sheet, the bookkeeping is checked."""
    scene = {"w": 0.5, "t": 1e-2, "n_r": 3, "n_theta": 96, "imperfection": "random",
             "amplitude": 0.01, "mode_band": [2, 12], "delta_max": 0.03,
             "protocol": "dynamic", "ramp_time": 0.5, "output_every": 5}
    record = run_scene(load_scene(None, scene), tmp_path / "full")
    assert spread.main([str(tmp_path / "full"), "--out", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    (row,) = json.loads((tmp_path / "out" / "spread.json").read_text())["rows"]
    last = record["steps"][-1]
    assert row["m"] == last["m"] and row["u_sim"] == spread.outer_energy(last)
    columns = 96 / last["m"]
    assert row["periodic_columns"] == sorted({int(np.floor(columns)), int(np.ceil(columns))})
    sector = json.loads((tmp_path / "out" / f"periodic_full_{row['periodic_columns'][0]}"
                         / "result.json").read_text())
    assert sector["status"] == "complete" and sector["steps"][-1]["m"] == row["m"]
    assert sector["params"]["sector"] == 1 and sector["params"]["delta_max"] == last["delta"]
    assert row["excess"] == pytest.approx(row["u_sim"] / row["u_sim_periodic"] - 1, abs=1e-15)
    assert row["u_kappa"] == last["model"]["U_kappa_measured"]
    assert row["kappa_excess"] == pytest.approx(
        row["u_kappa"] / row["u_kappa_periodic"] - 1, abs=1e-15)
    assert 0 <= row["cv_outer"] < 1 and row["factor_outer"] >= 1
    with open(tmp_path / "out" / "spread.csv") as f:
        assert list(next(csv.DictReader(f))) == spread.COLUMNS
