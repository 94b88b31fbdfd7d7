"""The paper's figures (annulus.figures) at the tests' size: data, tables and files.

One output folder is shared by the whole module, so figures that use the same runs (4b and
4c, 5 and S5a) compute them once, as they do for a user.
"""

import json

import numpy as np
import pytest

import model
from annulus.cli import main
from annulus.figures import FIGURES, TEST, make_figure
from annulus.figures.common import ModelOnSheet, flat_layout
from annulus.figures.fig4b import _fit


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("figures")


def _make(out, name):
    (record,) = make_figure(name, out, TEST)
    for ext in ("png", "json", "md"):
        assert (out / f"fig{name}.{ext}").stat().st_size > 0
    assert json.loads((out / f"fig{name}.json").read_text())["comparison"] == record["comparison"]
    table = (out / f"fig{name}.md").read_text().splitlines()
    assert sum(line.startswith("| ") for line in table) == len(record["comparison"]) + 1
    return record


def test_flat_layout_matches_the_model_and_draws_invalid_m():
    for w, m in ((1.0, 6), (0.2, 4)):
        layout = flat_layout(w, m)
        g = model.flat_geometry(w, m)
        assert layout["phi_f"] == pytest.approx(g.phi_f, rel=1e-12)
        a, b, apex = layout["triangles"][0]
        assert np.linalg.norm(b - a) == pytest.approx(g.h, rel=1e-12)
        assert np.linalg.norm(apex - 0.5 * (a + b)) == pytest.approx(w, rel=1e-12)
        assert np.linalg.norm(apex - a) == pytest.approx(g.R_f, rel=1e-12)
    assert flat_layout(0.2, 2)["phi_f"] > np.pi  # below m_min: the model itself refuses it


def test_model_only_figures(out):
    fig2b = _make(out, "2b")
    assert len(fig2b["triangles"]) == 12
    s4 = _make(out, "S4")
    valid = {c["m"]: c["valid"] for c in s4["cases"]}
    assert valid == {4: True, 2: False}


def test_best_rotation_recovers_a_known_rotation():
    on_sheet = ModelOnSheet(0.2, 1.0, 12, resolution=6)
    r, th = np.meshgrid(np.linspace(1.1, 1.8, 8), np.linspace(0, 2 * np.pi / 12, 40))
    X = np.stack([(r * np.cos(th)).ravel(), (r * np.sin(th)).ravel()])
    z, _ = on_sheet.heights(X, 0.1)
    keep = np.isfinite(z)
    fit = on_sheet.best_rotation(X[:, keep], z[keep] + 0.3)  # an offset is not a difference
    assert fit["phi"] == pytest.approx(0.1, abs=1e-3)
    assert fit["rms"] < 1e-3 * fit["rms_height"]


def test_slope_one_fit_of_exact_data():
    x = np.geomspace(1e-6, 1e-4, 6)
    fit = _fit(x, 0.24 * x)
    assert fit["slope"] == pytest.approx(1.0, abs=1e-12)
    assert fit["prefactor"] == pytest.approx(0.24, rel=1e-12)
    assert fit["prefactor_err"] == pytest.approx(0.0, abs=1e-12)


def test_residual_strain_and_slopes(out):
    fig4b = _make(out, "4b")
    samples = fig4b["samples"]
    assert len(samples) >= 5
    for s in samples:
        assert s["m"] == s["m_imposed"]
        assert s["x"] == pytest.approx((s["m"] * s["t"] / (1 + s["w"])) ** 2)
    assert np.isfinite([fig4b["fit"]["slope"], fig4b["fit_fvk"]["prefactor"]]).all()
    runs = len(list((out / "cases").iterdir()))
    fig4c = _make(out, "4c")
    assert len(list((out / "cases").iterdir())) == runs  # 4c reuses 4b's runs
    assert {(e["w"], e["m"]) for e in fig4c["examples"]} == {(1.0, 25), (0.33, 7)}
    for s in fig4c["series"]:
        # An FvK sheet's inner rim is inextensible on the FvK isometry, not on cos a = 1 - D.
        d = s["delta"][-1]
        assert np.degrees(s["alpha_in"][-1]) == pytest.approx(
            np.degrees(model.alpha_in_fvk(d)), abs=1.5)


def test_radial_strain(out):
    fig4a = _make(out, "4a")
    assert len(fig4a["radial_strain"]) == len(fig4a["delta"]) > 5
    assert fig4a["m"] == 25
    # The apparent strain is the projection of tilted FvK-inextensible radial lines.
    assert 0.5 < fig4a["radial_slope_term"] / fig4a["radial_strain"][-1] < 2.0


def test_energies_and_ring_profile(out):
    fig5 = _make(out, "5")
    series = fig5["amplitude_series"]
    assert [s["amplitude"] for s in series] == list(TEST.amplitudes)
    for s in series:
        f = s["fits"]
        assert s["ratio_model_over_sim"] == pytest.approx(
            f["U_model"]["slope"] / f["U_sim"]["slope"])
    a = np.array(TEST.amplitudes)
    ratios = np.array([s["ratio_model_over_sim"] for s in series])
    line = fig5["extrapolation"]["model"]
    assert ratios == pytest.approx(line["at_zero"] + line["slope"] * a)  # two points: exact
    s5a = _make(out, "S5a")
    smallest = series[int(np.argmin(a))]
    ring = np.array(s5a["ring_energy"])
    outer = np.array(s5a["outer"])
    assert np.array(s5a["r_minus_1"])[outer].min() > 0.25 * s5a["w"]
    # U_sim integrates over r - 1 >= w/4 exactly (the cut ring by its share): it lies between
    # the whole rings beyond the cut and those plus the cut ring (every ring energy > 0).
    cut = np.flatnonzero(outer)[0] - 1
    edge_of_cut = np.array(s5a["r_minus_1"])[cut] + 0.5 * s5a["w"] / len(ring)
    u_sim = smallest["U_sim"][-1]
    if abs(edge_of_cut - 0.25 * s5a["w"]) < 1e-9:
        assert ring[outer].sum() == pytest.approx(u_sim, rel=1e-9)
    else:
        assert ring[outer].sum() < u_sim < ring[outer].sum() + ring[cut]
    # The cone's ring energies telescope to (B/2) w K log(w / (r_first - 1)).
    B = model.predictions(0.2, 1.0, 25, t=s5a["t"])["B"]
    edge = np.array(s5a["r_minus_1"])[outer][0] - 0.5 * s5a["w"] / len(ring)
    cone = np.array(s5a["cone_ring_energy"])[outer]
    assert cone.sum() == pytest.approx(
        0.5 * B * s5a["w"] * s5a["kappa_n_sq_outer"] * np.log(s5a["w"] / edge), rel=1e-9)


def test_model_over_simulation_and_mid_circle(out):
    fig3 = _make(out, "3")
    assert fig3["covered"] > 0.9
    assert 0 <= fig3["phi"] < 2 * np.pi / fig3["m"]
    assert fig3["rms"] < 0.5 * fig3["rms_height"]  # the model explains most of the height
    s5b = _make(out, "S5b")
    assert len(s5b["boundaries"]) == 4  # two triangles and two cones per wavelength
    assert len(s5b["hoop_strain"]) == 2 * len(s5b["height"])  # two elements per column


def test_cli(out, capsys):
    assert main(["figure", "nope", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown figure" in err[0]
    assert main(["figure", "S4", "--out", str(out / "cli")]) == 0
    assert (out / "cli" / "figS4.json").exists()
    assert set(FIGURES) == {"2b", "3", "4a", "4b", "4c", "5", "S4", "S5a", "S5b", "lame-extent"}


def test_lame_extent_lies_between_the_predictions(out):
    """Beyond tau_c the wrinkled zone starts at the inner rim and ends between the Lamé and
    the tension-field predictions (model.lame), for both sheets."""
    (record,) = make_figure("lame-extent", out, TEST)
    for series in record["series"]:
        tau, extent = np.array(series["tau"]), np.array(series["extent"])
        assert np.all(extent[tau < 0.95 * record["tau_c"]] == 1.0)
        assert model.lame.extent_lame(tau[-1], 1.0) - 0.05 < extent[-1]
        assert extent[-1] < model.lame.extent_tension_field(tau[-1], 1.0)
    assert (out / "figlame-extent.png").exists() and len(record["comparison"]) == 2
