"""The paper's figures (annulus.figures) as ``annulus figure all --quick`` makes them.

The module makes every figure once, at the ``--quick`` size a user runs, into one folder
(the runs of all figures in one sweep, as the command does); the tests read the figures'
data.  The bands asserted are stated with their source beside each check; what a quick
figure can and cannot show is in docs/figures.md ("Quick figures").
"""

import json
import math

import numpy as np
import pytest

import model
from annulus.cli import main
from annulus.figures import FIGURES, QUICK, figS5b, make_figure
from annulus.figures.common import ModelOnSheet, flat_layout
from annulus.figures.fig4b import SAMPLES, _fit, chord_strain, polyline_curvature
from annulus.observe.observables import material_length_strain


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """``annulus figure all --quick``: the output folder and each figure's record."""
    out = tmp_path_factory.mktemp("figures")
    records = {r["figure"]: r for r in make_figure("all", out, QUICK)}
    assert list(records) == list(FIGURES)
    return out, records


def _figure(quick, name):
    """The record of figure ``name``, checked against its three files."""
    out, records = quick
    record = records[name]
    for ext in ("png", "json", "md"):
        assert (out / f"fig{name}.{ext}").stat().st_size > 0
    assert json.loads((out / f"fig{name}.json").read_text())["comparison"] == record["comparison"]
    table = (out / f"fig{name}.md").read_text().splitlines()
    assert sum(line.startswith("| ") for line in table) == len(record["comparison"]) + 1
    assert record["size"] == "quick" and record["elements_per_wavelength"] == 8
    return record


def _phi_f(w, m):
    """Flat sector angle, SI Eq. for the flat layout: pi/m + 2 atan(h / 2w), h = 2 sin(pi/2m)."""
    return math.pi / m + 2 * math.atan(math.sin(math.pi / (2 * m)) / w)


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


def test_model_only_figures(quick):
    fig2b = _figure(quick, "2b")
    assert (fig2b["w"], fig2b["m"]) == (1.0, 6) and len(fig2b["triangles"]) == 12  # paper: m = 6
    assert fig2b["phi_f"] == pytest.approx(_phi_f(1.0, 6), rel=1e-12)
    assert np.degrees(fig2b["phi_f"]) == pytest.approx(59.02, abs=0.005)
    assert fig2b["S"] == pytest.approx(fig2b["R_f"] * fig2b["phi_f"], rel=1e-12)
    s4 = _figure(quick, "S4")
    # SI Fig. 4: at w = 0.2 the construction exists for m = 4 (phi_f < pi), not for m = 2.
    assert {c["m"]: c["valid"] for c in s4["cases"]} == {4: True, 2: False}
    for case in s4["cases"]:
        assert case["phi_f"] == pytest.approx(_phi_f(0.2, case["m"]), rel=1e-12)
    assert model.m_min(0.2) == 4


def test_best_rotation_recovers_a_known_rotation():
    on_sheet = ModelOnSheet(0.2, 1.0, 12, resolution=6)
    r, th = np.meshgrid(np.linspace(1.1, 1.8, 8), np.linspace(0, 2 * np.pi / 12, 40))
    X = np.stack([(r * np.cos(th)).ravel(), (r * np.sin(th)).ravel()])
    z, _ = on_sheet.heights(X, 0.1)
    keep = np.isfinite(z)
    fit = on_sheet.best_rotation(X[:, keep], z[keep] + 0.3)  # an offset is not a difference
    assert fit["phi"] == pytest.approx(0.1, abs=1e-3)
    assert fit["rms"] < 1e-3 * fit["rms_height"]


@pytest.mark.parametrize("phi", [-0.02, -1e-3, 1e-3, 0.02])
def test_best_rotation_near_zero_is_reported_near_zero(phi):
    """A rotation just below zero is reported as such, not as 2 pi/m less a little: a best
    rotation near the crest on the cut no longer flips between the wavelength's two ends."""
    on_sheet = ModelOnSheet(0.2, 1.0, 12, resolution=6)
    r, th = np.meshgrid(np.linspace(1.1, 1.8, 8), np.linspace(0, 2 * np.pi / 12, 40))
    X = np.stack([(r * np.cos(th)).ravel(), (r * np.sin(th)).ravel()])
    z, _ = on_sheet.heights(X, phi)
    keep = np.isfinite(z)
    assert on_sheet.best_rotation(X[:, keep], z[keep])["phi"] == pytest.approx(phi, abs=1e-3)


def test_half_wave_offset_is_the_same_beside_the_crest_and_the_trough():
    """SI Fig. 5b's extrema: the two tied elements, 1 degree before the crest on the cut
    (theta = 35 deg of a 36-degree wavelength) and 1 degree before the trough (17 deg), give
    one offset, as does any angle a half wavelength on."""
    period = np.radians(36.0)
    offsets = figS5b.half_wave_offset(np.radians([35.0, 17.0, -1.0, 71.0]), 0.0, period)
    assert np.degrees(offsets) == pytest.approx([-1.0] * 4)
    assert np.degrees(figS5b.half_wave_offset(np.radians(23.0), 0.0, period)) == pytest.approx(5)


def _wavy_ring(n: int, m: int = 25, radius: float = 2.0, height: float = 0.1) -> np.ndarray:
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.stack([radius * np.cos(theta), radius * np.sin(theta),
                     height * np.cos(m * theta)])


def test_chord_strain_is_the_curvature_part_of_the_bond_measure():
    circle = _wavy_ring(200, height=0.0)
    # A dilated circle: every bond strain is the material strain, nothing is curvature.
    assert chord_strain(circle, 0.9 * circle) == pytest.approx(0.0, abs=1e-15)
    assert material_length_strain(circle, 0.9 * circle) == pytest.approx(-0.1, rel=1e-12)
    # Curvature from three points: coordinate differences of size R over h^2, a few eps R / h^2.
    h = np.linalg.norm(np.roll(circle, -1, axis=1) - circle, axis=0).min()
    bound = 16 * np.finfo(float).eps * np.abs(circle).max() / h**2
    assert polyline_curvature(circle) == pytest.approx(np.full(200, 0.5), abs=bound)
    # A wavy ring drawn on the cylinder r = 2: its length from 200 000 nodes; the node
    # measure falls short of it by the chord error, which chord_strain estimates to leading
    # order (measured: 64 % of it at 8 nodes per wavelength, 81 % at 16, 88 % at 32).
    fine = _wavy_ring(200_000)
    length = np.linalg.norm(np.roll(fine, -1, axis=1) - fine, axis=0).sum()
    shares = []
    for n in (400, 800):
        ring, flat = _wavy_ring(n), _wavy_ring(n, height=0.0)
        error = material_length_strain(flat, ring) - (length / (4 * np.pi) - 1)
        shares.append(chord_strain(flat, ring) / error)
    assert 0.75 < shares[0] < shares[1] < 1.0


def test_slope_one_fit_of_exact_data():
    x = np.geomspace(1e-6, 1e-4, 6)
    fit = _fit(x, 0.24 * x)
    assert fit["slope"] == pytest.approx(1.0, abs=1e-12)
    assert fit["prefactor"] == pytest.approx(0.24, rel=1e-12)
    assert fit["prefactor_err"] == pytest.approx(0.0, abs=1e-12)


def test_residual_strain(quick):
    fig4b = _figure(quick, "4b")
    samples = fig4b["samples"]
    assert len(samples) == QUICK.samples >= 5  # the issue: --quick keeps at least 5 samples
    assert [(s["w"], s["t"], s["m"]) for s in samples] == list(SAMPLES[:QUICK.samples])
    for s in samples:
        assert s["m"] == s["m_imposed"] and s["delta"] == pytest.approx(0.267)
        assert s["x"] == pytest.approx((s["m"] * s["t"] / (1 + s["w"])) ** 2)
        # The bond-length measure of an FvK state is the squares FvK drops (docs/figures.md,
        # Fig. 4b): about (1/2)(Delta/(1+w))^2, stretched, never the paper's 1e-5 compression.
        dropped = 0.5 * (s["delta"] / (1 + s["w"])) ** 2
        assert s["sign_bond"] > 0 and 1 / 3 < s["y"] / dropped < 3
        # The wrinkled ring is curved beyond its circle, so its chords fall short of its arcs.
        assert s["kappa_sq"] > 0 and s["chord"] < 0 and s["chord_at_paper"] < 0
    for key, fit in (("y", fig4b["fit"]), ("y_fvk", fig4b["fit_fvk"])):
        x, y = np.log([s["x"] for s in samples]), np.log([s[key] for s in samples])
        assert fit["slope"] == pytest.approx(np.polyfit(x, y, 1)[0], rel=1e-10)
        assert fit["prefactor"] == pytest.approx(np.exp(np.mean(y - x)), rel=1e-10)
    # The FvK hoop strain: six coarse samples spanning a decade in x do not reject the paper's
    # slope 1 (within 3 standard errors), and the error itself is bounded.
    fvk = fig4b["fit_fvk"]
    assert abs(fvk["slope"] - 1.0) < 3 * fvk["slope_err"] and fvk["slope_err"] < 3.0


def test_slope_angles(quick):
    out, _ = quick
    runs = {p.name for p in (out / "cases").iterdir()}
    fig4c = _figure(quick, "4c")
    assert {s["folder"].rsplit("/", 1)[-1] for s in fig4c["series"]} <= runs  # 4b's runs
    assert {(e["w"], e["m"]) for e in fig4c["examples"]} == {(1.0, 25), (0.33, 7)}
    for s in fig4c["series"]:
        # An FvK sheet's inner rim is inextensible on the FvK isometry, not on cos a = 1 - D.
        d = s["delta"][-1]
        assert np.degrees(s["alpha_in"][-1]) == pytest.approx(
            np.degrees(model.alpha_in_fvk(d)), abs=1.5)


def test_radial_strain(quick):
    fig4a = _figure(quick, "4a")
    assert len(fig4a["radial_strain"]) == len(fig4a["delta"]) > 5
    assert fig4a["m"] == 25 and fig4a["radial_strain"][-1] < 0  # paper: negative
    # The apparent strain is the projection of tilted FvK-inextensible radial lines.
    assert 0.5 < fig4a["radial_slope_term"] / fig4a["radial_strain"][-1] < 2.0


def test_energies_and_ring_profile(quick):
    fig5 = _figure(quick, "5")
    series = fig5["amplitude_series"]
    assert [s["amplitude"] for s in series] == list(QUICK.amplitudes)
    for s in series:
        f = s["fits"]
        assert s["ratio_model_over_sim"] == pytest.approx(
            f["U_model"]["slope"] / f["U_sim"]["slope"])
        # A coarse mesh is stiffer, so U_sim is larger and the ratio smaller than on the
        # 1 % mesh (1.58 at 5 t; docs/figures.md, Fig. 5 mesh table): finite, in (0.5, 1.6).
        assert 0.5 < s["ratio_model_over_sim"] < 1.6 and 0.4 < s["ratio_kappa_over_sim"] < 1.6
    assert np.isfinite([fig5["ratio_model_over_sim"], fig5["ratio_kappa_over_sim"]]).all()
    # U_model / U_kappa does not involve U_sim, only the rim's measured curvature: within
    # 15 % of the paper's 1.30 / 1.15 even on the quick mesh (full mesh: -0.1 %).
    assert fig5["model_over_kappa"] == pytest.approx(1.30 / 1.15, rel=0.15)
    s5a = _figure(quick, "S5a")
    a = np.array(QUICK.amplitudes)
    smallest = series[int(np.argmin(a))]
    ring = np.array(s5a["ring_energy"])
    outer = np.array(s5a["outer"])
    assert np.array(s5a["r_minus_1"])[outer].min() > 0.25 * s5a["w"]
    # U_sim integrates over r - 1 >= w/4 exactly (the cut ring by its share).  Where a ring
    # boundary lies on r - 1 = w/4 (8 rows per unit width: w/4 is two rows), the rings outside
    # it hold U_sim plus the circular segments between the circle and the chords of the
    # elements' inner edges: at most 2 s/dr of the first ring's energy, sagitta
    # s = r (1 - cos(pi / n)), n elements around.  Otherwise U_sim lies between the whole
    # rings beyond the cut and those plus the cut ring (every ring energy > 0).
    dr = s5a["w"] / len(ring)
    first = np.flatnonzero(outer)[0]
    u_sim = smallest["U_sim"][-1]
    if abs(np.array(s5a["r_minus_1"])[first] - 0.5 * dr - 0.25 * s5a["w"]) < 1e-9:
        r = 1 + 0.25 * s5a["w"]
        sagitta = r * (1 - np.cos(np.pi / (s5a["m"] * QUICK.elements_per_wavelength)))
        assert 0 < ring[outer].sum() - u_sim < 2 * sagitta / dr * ring[first]
    else:
        assert ring[outer].sum() < u_sim < ring[outer].sum() + ring[first - 1]
    # The cone's ring energies telescope to (B/2) w K log(w / (r_first - 1)).
    B = model.predictions(0.2, 1.0, 25, t=s5a["t"])["B"]
    edge = np.array(s5a["r_minus_1"])[outer][0] - 0.5 * s5a["w"] / len(ring)
    cone = np.array(s5a["cone_ring_energy"])[outer]
    assert cone.sum() == pytest.approx(
        0.5 * B * s5a["w"] * s5a["kappa_n_sq_outer"] * np.log(s5a["w"] / edge), rel=1e-9)


def test_model_over_simulation_and_mid_circle(quick):
    fig3 = _figure(quick, "3")
    assert fig3["covered"] > 0.9
    assert -np.pi / fig3["m"] <= fig3["phi"] < np.pi / fig3["m"]  # the rotation nearest zero
    assert fig3["rms"] < 0.5 * fig3["rms_height"]  # the model explains most of the height
    s5b = _figure(quick, "S5b")
    assert len(s5b["boundaries"]) == 4  # two triangles and two cones per wavelength
    assert len(s5b["hoop_strain"]) == 2 * len(s5b["height"])  # two elements per column
    period = 2 * np.pi / s5b["m"]
    assert -period / 2 <= s5b["rotation"]["phi"] < period / 2
    # The strain repeats every half wavelength to round-off (measured 9e-13 of its range at
    # quick, 1.5e-11 at full), so its extrema are read as offsets modulo half a wavelength.
    assert s5b["half_wave_asymmetry"] < 1e-8
    assert all(-period / 4 <= v < period / 4 for v in s5b["extrema"].values())


def test_lame_extent_lies_between_the_predictions(quick):
    """Beyond tau_c the wrinkled zone starts at the inner rim and ends between the Lamé and
    the tension-field predictions (model.lame), for both sheets."""
    record = _figure(quick, "lame-extent")
    for series in record["series"]:
        tau, extent = np.array(series["tau"]), np.array(series["extent"])
        assert np.all(extent[tau < 0.95 * record["tau_c"]] == 1.0)
        assert model.lame.extent_lame(tau[-1], 1.0) - 0.05 < extent[-1]
        assert extent[-1] < model.lame.extent_tension_field(tau[-1], 1.0)
    assert len(record["comparison"]) == 2


def test_cli_and_the_catalog_of_every_figure(quick, capsys):
    out, records = quick
    assert main(["figure", "nope", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown figure" in err[0]
    assert main(["figure", "S4", "--quick", "--out", str(out / "cli")]) == 0
    assert (out / "cli" / "figS4.json").exists()
    # Every figure's cases are in the catalog, whichever figure ran them last.
    catalog = {r["id"] for r in json.loads((out / "catalog.json").read_text())["cases"]}
    assert catalog == {p.name for p in (out / "cases").iterdir()}
    assert main(["figure", "4a", "--quick", "--out", str(out)]) == 0  # reuses: no new case
    assert {r["id"] for r in json.loads((out / "catalog.json").read_text())["cases"]} == catalog
