"""Figures and sweeps read exact-kinematics runs (``kinematics = "exact"``, docs/exact.md).

One tiny exact sector run (a few steps of a coarse mesh) goes through the figures' sweep
(:func:`annulus.figures.common.run_cases`); its catalog row, the state the figures rebuild
(:func:`annulus.figures.common.final_state`) and the figure measurements of that state are
checked against what the run itself measured.
"""

import json
import math

import numpy as np
import pytest

from annulus.figures import fig4a, fig4b, figS5b
from annulus.figures.common import ModelOnSheet, final_state, run_cases
from annulus.observe.measurements import deformed_points, element_rings, measure
from annulus.scenes import ExactInnerLame
from annulus.simulation import full_annulus

#: A coarse exact sector (3 x 6 elements): 4 accepted steps to Delta = 0.01, about 6 CPU s.
TINY = {"kinematics": "exact", "w": 0.5, "t": 5e-3, "imperfection": "mode 6", "amplitude": 2.0,
        "sector": 1, "elements_per_wavelength": 6, "delta_max": 0.01, "first_step": 2.5e-3,
        "max_step": 5e-3}


@pytest.fixture(scope="module")
def exact_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("exact")
    (record,) = run_cases([TINY], out, workers=1)
    return out, record


def test_catalog_row_of_an_exact_run(exact_run):
    out, record = exact_run
    (row,) = json.loads((out / "catalog.json").read_text())["cases"]
    assert row["status"] == "complete" and row["kinematics"] == "exact"
    assert row["bending"] == "argyris"  # exact mode's one element for all three components
    last = record["steps"][-1]
    assert row["delta"] == pytest.approx(0.01) and row["m"] == 6
    # Exact mode's hoop strain is the Green strain; the bond measure is the 3-D length change.
    assert row["residual_strain"] == last["strain_theta_outer"] != 0.0
    assert row["residual_strain_bond"] == last["bond_strain_theta_outer"] != 0.0
    assert row["energy_outer"] == pytest.approx(
        last["energy"]["bending_outer"] + last["energy"]["stretching_outer"], rel=1e-12)
    assert math.isfinite(row["model_U_bend"]) and math.isfinite(row["alpha_in"])


def test_final_state_rebuilds_the_exact_setup(exact_run):
    _, record = exact_run
    setup, x = final_state(record)
    assert isinstance(setup, ExactInnerLame) and x.shape == setup.reference_state().shape
    # The rebuilt setup measures the final state exactly as the run did.
    last = record["steps"][-1]
    again = measure(setup, x, last["delta"])
    for key in ("m", "alpha_in", "alpha_out", "strain_theta_outer", "bond_strain_theta_outer"):
        assert again[key] == pytest.approx(last[key], rel=1e-10, abs=1e-15), key
    for key, value in last["energy"].items():
        assert again["energy"][key] == pytest.approx(value, rel=1e-10), key


def test_figure_measurements_of_an_exact_state(exact_run):
    _, record = exact_run
    setup, x = final_state(record)
    last = record["steps"][-1]
    # S5b's element strain is the Green strain in exact mode: its area-weighted mean over the
    # outermost element ring is the run's strain_theta_outer.
    hoop = figS5b.element_hoop_strain(setup, x)
    outer = element_rings(setup) == setup.scene.n_r - 1
    area = setup.space.basis.dx.sum(axis=1)
    assert np.sum(hoop[outer] * area[outer]) / np.sum(area[outer]) == pytest.approx(
        last["strain_theta_outer"], rel=1e-10)
    # Fig. 4a's slope term: the rim is drawn in, radial lines tilt, the projection shortens.
    assert fig4a.radial_slope_strain(record) < 0.0
    # Fig. 4b's ring: curved beyond its circle, so its chords fall short of its arcs.
    ring = fig4b.ring_measures(record)
    assert ring["kappa_sq"] > 0 and ring["chord"] < 0 and ring["chord_at_paper"] < 0
    # Fig. 3's overlay and Fig. 4c's top views read heights and the full annulus.
    points = deformed_points(setup, x)
    full, triangles = full_annulus(setup, points)
    assert full.shape[1] == setup.copies * points.shape[1] and triangles.max() < full.shape[1]
    fit = ModelOnSheet(last["delta"], setup.scene.w, last["m"], resolution=6).best_rotation(
        setup.mesh.p, points[2])
    period = 2 * np.pi / last["m"]
    assert -period / 2 <= fit["phi"] < period / 2 and fit["rms"] < fit["rms_height"]


def test_figure_size_sets_the_kinematics_and_mesh_of_every_run(tmp_path, capsys):
    from dataclasses import replace

    from annulus.cli import main
    from annulus.figures import FIGURES, QUICK
    from annulus.scenes import load_scene

    size = replace(QUICK, kinematics="exact", elements_per_wavelength=12)
    problems = set()
    for name, module in FIGURES.items():
        for case in module.cases(size):
            scene = load_scene(None, case)
            assert scene.kinematics == "exact", name
            problems.add(scene.problem)
            if case.get("imperfection", "").startswith("mode"):
                assert scene.n_theta == 12 * scene.imposed_mode, name
    assert problems == {"inner-lame", "lame"}  # the Lamé extent figure runs in exact mode too
    # The model-only figure records the size it was made at.
    assert main(["figure", "2b", "--kinematics", "exact", "--elements-per-wavelength", "12",
                 "--out", str(tmp_path)]) == 0
    record = json.loads((tmp_path / "fig2b.json").read_text())
    assert record["kinematics"] == "exact" and record["elements_per_wavelength"] == 12
    assert "exact kinematics" in (tmp_path / "fig2b.md").read_text()
    capsys.readouterr()
    for bad in (["--elements-per-wavelength", "4"], ["--kinematics", "koiter"]):
        assert main(["figure", "5", "--out", str(tmp_path), *bad]) == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_s5b_names_the_discretization_of_its_kinematics(exact_run):
    from annulus.scenes import load_scene

    _, record = exact_run
    setup, _ = final_state(record)
    assert figS5b.element_name(setup.scene) == "Argyris, all three displacement components"
    fvk = load_scene(None, {"bending": "dkt", "membrane_order": 2})
    assert figS5b.element_name(fvk) == "DKT + P2 membrane"
    assert figS5b.element_name(load_scene(None, {"bending": "argyris"})) == "Argyris + P3 membrane"
