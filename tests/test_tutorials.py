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


#: A smaller size than QUICK for the test of 06_paper_figures: the coarsest allowed mesh
#: (MIN_ELEMENTS_PER_WAVELENGTH = 6), Fig. 4b's first sample, no Fig. 5 amplitude series.
SMALL_FIGURES = {"name": "small", "elements_per_wavelength": 6, "max_step": 0.05,
                 "samples": 1, "amplitudes": ()}


def test_paper_figures_imports_silently(capsys):
    """Importing 06_paper_figures prints nothing and runs nothing."""
    _load("06_paper_figures")
    assert capsys.readouterr().out == ""


def test_paper_figures_cases_and_fig4c(tmp_path):
    """all_cases holds Fig. 4c's samples and Fig. 5's amplitudes once each; Fig. 4c is made
    from the runs with alpha_in on the FvK isometry within 1.5 degrees.

    1.5 degrees is the bound docs/figures.md states for the quick figures (checked there by
    tests/test_figures.py); it holds on this coarser mesh too.  The quick Fig. 5 numbers the
    text quotes (U_model/U_kappa 1.21, U_model/U_sim 0.96) are checked by
    tests/test_figures.py, which makes every quick figure once.
    """
    from annulus.figures import QUICK, Size

    tutorial = _load("06_paper_figures")
    quick = tutorial.all_cases(QUICK)
    assert len(quick) == QUICK.samples + len(QUICK.amplitudes) - 1  # Fig. 5's 5 t is 4c's
    assert all(quick.count(c) == 1 for c in quick)
    size = Size(**SMALL_FIGURES)
    (record,) = tutorial.run_all(tmp_path, size, workers=1)  # one case: one worker
    assert record["status"] == "complete" and record["steps"][-1]["m"] == 10
    slopes = tutorial.fig4c.make(tmp_path, size)
    for s in slopes["series"]:
        assert abs(s["alpha_in"][-1] - model.alpha_in_fvk(s["delta"][-1])) < np.radians(1.5)
    assert tutorial.slopes_table(slopes).count("\n") == len(slopes["series"])
    assert tutorial.show(tmp_path / "fig4c.png").axes


def test_paper_figures_exact_flanks_follow_cos_alpha():
    """The text's claim: FvK flanks on the FvK isometry, exact flanks near cos a = 1 - D.

    At 6 elements per wavelength each flank slope is closer to its own kinematics' isometry
    than to the other's (the two are 2.05 degrees apart at Delta = 0.267), and the exact one
    lies below FvK's.
    """
    from annulus.figures import Size

    tutorial = _load("06_paper_figures")
    table = tutorial.kinematics_table(Size(**SMALL_FIGURES))
    d = table["fvk"]["delta"]
    assert d == pytest.approx(0.267) and table["exact"]["delta"] == pytest.approx(0.267)
    exact_curve, fvk_curve = model.alpha_in(d), model.alpha_in_fvk(d)
    assert abs(table["fvk"]["flank"] - fvk_curve) < abs(table["fvk"]["flank"] - exact_curve)
    assert abs(table["exact"]["flank"] - exact_curve) < abs(table["exact"]["flank"] - fvk_curve)
    assert table["exact"]["flank"] < table["fvk"]["flank"]
    assert table["exact"]["m"] == table["fvk"]["m"] == 7
    assert "flank slope" in tutorial.format_kinematics(table)


def test_dynamic_wavenumber_emerges_and_coarsens(capsys):
    """07_dynamic_wavenumber: the numbers its text quotes for the seed-0 run.

    The run is deterministic (fixed seed, fixed step rules), so the claims are checked to
    the digits the text prints: onset near Delta = 0.035 with m = 10, the kinetic peak
    43 %, the final m = 8 by both measures from Delta = 0.067 on.
    """
    tutorial = _load("07_dynamic_wavenumber")
    assert capsys.readouterr().out == ""
    records = tutorial.run()
    s = tutorial.summary(records)
    assert s["onset_delta"] == pytest.approx(0.035, abs=0.0005)
    assert s["onset_m"] == 10
    assert round(s["kinetic_peak"], 2) == 0.43
    assert (s["final_m"], s["final_m_fourier"]) == (8, 8)
    assert s["settled_delta"] == pytest.approx(0.067, abs=0.0005)
    # Before the onset the motion stays below t, as the text says.
    assert all(r["max_dw"] <= tutorial.SCENE["t"] for r in records
               if r["delta"] < s["onset_delta"])
    assert records[-1]["delta"] == pytest.approx(tutorial.SCENE["delta_max"], rel=1e-12)
    assert tutorial.plot(records).axes


def test_work_precision_errors_fall_with_the_mesh(capsys):
    """08_work_precision on its two cheapest meshes: the text's U_sim at 8 per wavelength and
    its 32.7 % error, errors falling and above 1 %, unknowns growing.

    References: U_sim = 1.09e-2 J at 8 elements per wavelength (docs/figures.md, Fig. 5
    mesh table, amplitude 5 t, quoted to 3 digits: rel 5e-3); the error 32.7 % (the
    tutorial's table, to its printed digit).
    """
    tutorial = _load("08_work_precision")
    assert capsys.readouterr().out == ""
    rows = tutorial.study((6, 8))
    coarse, fine = rows
    assert fine["U_sim"] == pytest.approx(1.09e-2, rel=5e-3)
    assert round(100 * fine["error"], 1) == 32.7
    assert coarse["error"] > fine["error"] > 0.01
    assert all(r["U_sim"] > tutorial.REFERENCE for r in rows)  # exercise 2
    assert coarse["unknowns"] < fine["unknowns"] and all(r["m"] == 25 for r in rows)
    assert tutorial.observed_order(rows) > 0
    assert tutorial.table(rows).count("\n") == len(rows)
    assert tutorial.plot(rows).axes


def test_dynamic_wavenumber_static_protocol_tilts():
    """07's exercise 2: from the same noise the quasi-static path is in the m = 1 tilt from
    its first step (checked to Delta = 1e-4; the answer quotes the whole path to 0.1)."""
    from annulus.scenes import discretize, load_scene

    tutorial = _load("07_dynamic_wavenumber")
    setup = discretize(load_scene(None, {**tutorial.SCENE, "protocol": "static",
                                         "delta_max": 1e-4}))
    steps = setup.follow()
    assert all(tutorial.outer_modes(setup, s.x)[:2] == (1, 1) for s in steps)


def test_tutorial_links_resolve_in_the_site():
    """Every Markdown link of tutorials 05-08 points at a page of the site.

    mkdocs-jupyter renders ``docs/tutorials/NAME.py`` at ``tutorials/NAME/`` and leaves the
    links of its Markdown cells as written (the strict build does not check them), so they
    are site URLs: ``../../X/`` is ``docs/X.md``, ``../NAME/`` the tutorial ``NAME.py``,
    ``../`` the tutorials' index.
    """
    import re

    docs = TUTORIALS.parent
    names = ("05_inner_lame", "06_paper_figures", "07_dynamic_wavenumber", "08_work_precision")
    for name in names:
        links = re.findall(r"\]\(([^)\s]+)\)", (TUTORIALS / f"{name}.py").read_text())
        assert links, name
        for link in links:
            target = (Path("/tutorials") / name / link).resolve()  # the page's URL is a folder
            parts = target.relative_to("/").parts
            if parts == ("tutorials",):
                page = TUTORIALS / "README.md"
            elif parts[0] == "tutorials":
                page = TUTORIALS / f"{parts[1]}.py"
            else:
                page = docs / f"{'/'.join(parts)}.md"
            assert link.endswith("/") and page.exists(), f"{name}: {link}"
