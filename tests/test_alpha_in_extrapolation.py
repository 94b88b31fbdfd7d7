"""Fig. 4c's two-mesh extrapolation of alpha_in (validation/alpha_in_extrapolation.py), on
made-up figure folders whose alpha_in follows c - C/N exactly."""

import json
import math

import pytest

import model
from validation import alpha_in_extrapolation as ext

SAMPLES = [(1.0, 6.67e-4, 25, 0.30), (0.33, 1.33e-3, 7, 0.55)]  # w, t, m, C (rad per 1/N)


def _folder(tmp_path, n, kinematics="exact", delta=0.267):
    folder = tmp_path / f"n{n}"
    folder.mkdir()
    series = [{"w": w, "t": t, "m": m, "delta": [0.1, delta],
               "alpha_in": [0.0, float(model.alpha_in(delta)) - c / n]}
              for w, t, m, c in SAMPLES]
    (folder / "fig4c.json").write_text(json.dumps(
        {"kinematics": kinematics, "elements_per_wavelength": n, "series": series}))
    return folder


def test_an_exact_first_order_error_extrapolates_to_the_limit():
    assert ext.extrapolate(8, 3.0 - 0.5 / 8, 12, 3.0 - 0.5 / 12) == pytest.approx(3.0, abs=1e-15)


def test_the_table_recovers_the_cos_rule(tmp_path, capsys):
    assert ext.main([str(_folder(tmp_path, 8)), str(_folder(tmp_path, 12)),
                     "--out", str(tmp_path / "a.json")]) == 0
    data = json.loads((tmp_path / "a.json").read_text())
    assert data["meshes"] == [8, 12] and len(data["rows"]) == 2
    for r in data["rows"]:
        assert r["alpha_in_extrapolated"] == pytest.approx(r["cos_rule"], abs=1e-14)
    assert abs(data["difference_mean"]) < 1e-14
    out = capsys.readouterr().out
    assert f"{math.degrees(model.alpha_in(0.267)):.2f}" in out and "2 samples" in out


@pytest.mark.parametrize("case, message", [
    ("fvk", "not exact"), ("order", "must be coarser"), ("delta", "ends at Delta"),
    ("missing", "fig4c.json")])
def test_bad_folders_are_one_error_line(tmp_path, capsys, case, message):
    coarse = _folder(tmp_path, 8, kinematics="fvk" if case == "fvk" else "exact")
    fine = _folder(tmp_path, 12, delta=0.2 if case == "delta" else 0.267)
    args = {"order": [fine, coarse], "missing": [coarse, tmp_path / "none"]}.get(
        case, [coarse, fine])
    assert ext.main([str(a) for a in args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("alpha_in_extrapolation: error:")
    assert message in err[0]
