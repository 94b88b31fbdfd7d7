"""The (t, w) wavenumber grid (validation/wavenumber_grid.py): its cases, its fit, its quick form.

The fit is checked on synthetic power laws, whose exponents it must return exactly (least
squares of a model that contains the data); the quick runs are far too coarse to say anything
about the sheet and check the study's machinery only.
"""

import csv
import json
import math

import numpy as np
import pytest

from validation import wavenumber_grid as study

ONLY = ["t0.005_w0.5_seed0", "t0.0025_w0.5_seed0", "t0.005_w1_seed0", "t0.005_w0.5_seed1"]


def test_the_cases_of_the_full_grid():
    cases = study.cases(study.FULL)
    assert len(cases) == 5 * 3 + 2 + 2 + 4
    for (t, w, n_r, n_theta) in study.POINTS:
        for seed in (0, 1, 2):
            case = cases[f"t{t:g}_w{w:g}_seed{seed}"]
            assert (case["t"], case["w"], case["seed"]) == (t, w, seed)
            assert case["n_r"] == n_r == round(16 * w) and n_theta in (192, 288, 384)
    assert all(c["end_delta"] == 0.05 and c["delta_max"] == 0.1 and c["mode_band"] == [2, 60]
               and c["step_tolerance"] == 0.04 for c in cases.values())
    normal = [name for name in cases if name.startswith("normal_")]
    assert all(cases[name]["random_weights"] == "normal" for name in normal)
    assert all(c["random_weights"] == "equal" for n, c in cases.items() if n not in normal)
    centre = cases["t0.005_w0.5_seed0"]
    assert cases["normal_t0.005_w0.5_seed0"] == {**centre, "random_weights": "normal"}
    assert cases["ramp4_seed0"] == {**centre, "ramp_time": 4.0}
    assert cases["damping0_seed0"] == {**centre, "damping": 0.0}


def _rows(m_of):
    return [{"t": t, "w": w, "m_fourier_dw": m_of(t, w, k), "status": "complete"}
            for k, (t, w) in enumerate([(1e-3, 0.3), (2e-3, 0.3), (4e-3, 0.3), (2e-3, 0.6),
                                        (2e-3, 1.2), (1e-3, 1.2)])]


def test_fit_returns_the_exponents_of_a_power_law():
    rows = _rows(lambda t, w, _: 3.0 * t ** (-1 / 3) * w ** (-2 / 3))
    f = study.fit(rows)
    assert f["exponent_t"] == pytest.approx(-1 / 3, abs=1e-12)
    assert f["exponent_w"] == pytest.approx(-2 / 3, abs=1e-12)
    assert f["prefactor"] == pytest.approx(3.0) and f["rms_log"] < 1e-12
    # lambda_out = 2 pi (1 + w) / m is a power law when m carries the factor (1 + w)
    rows = _rows(lambda t, w, _: 3.0 * (1 + w) * t ** (-0.3) * w ** (-0.5))
    f = study.fit(rows, outer=True)
    assert (f["exponent_t"], f["exponent_w"]) == pytest.approx((0.3, 0.5), abs=1e-12)


def test_fit_errors_grow_with_the_scatter():
    def noisy(scale):
        rng = np.random.default_rng(0)
        return study.fit(_rows(lambda t, w, _: t ** -0.3 * math.exp(scale * rng.normal())))
    small, large = noisy(0.01), noisy(0.1)
    assert 0 < small["error_t"] < large["error_t"] and 0 < small["error_w"] < large["error_w"]
    assert small["exponent_t"] == pytest.approx(-0.3, abs=0.05)
    assert study.fit(_rows(lambda t, w, _: 10.0)[:3]) is None  # fewer than 4 points


def test_delta_exponent():
    rows = [{"m_fourier_dw": 16, "m_fourier_dw_early": 8}, {"m_fourier_dw": 8,
             "m_fourier_dw_early": 8}, {"m_fourier_dw": 8, "m_fourier_dw_early": None}]
    d = study.delta_exponent(rows, 0.025, 0.05)
    assert d["runs"] == 2 and d["mean"] == pytest.approx(0.5)
    assert d["stdev"] == pytest.approx(math.sqrt(0.5))


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("grid")
    only = [name for name in study.cases(study.QUICK) if name.startswith("t") and name.endswith(
            ("w0.5_seed0", "w1_seed0")) or name == "t0.005_w0.5_seed1"]
    assert study.main(["--quick", "--out", str(out), "--only", *only]) == 0
    return out, only


def test_quick_grid_writes_table_fit_and_plot(quick):
    out, only = quick
    data = json.loads((out / "grid.json").read_text())
    rows = {r["case"]: r for r in data["rows"]}
    assert sorted(rows) == sorted(only)
    end = study.QUICK["base"]["end_delta"]
    for name, row in rows.items():
        record = json.loads((out / name / "result.json").read_text())
        last = record["steps"][-1]
        assert row["status"] == record["status"] == "complete"
        assert last["delta"] == pytest.approx(end)  # ended at end_delta, not delta_max
        assert (row["m_sign"], row["m_fourier_dw"]) == (last["m"], last["m_fourier_dw"])
        early = [s for s in record["steps"] if s["delta"] <= study.QUICK["early"] * (1 + 1e-9)]
        assert row["m_fourier_dw_early"] == early[-1]["m_fourier_dw"]
    assert data["fits"]["m_fourier_dw"] == study.fit(list(rows.values()))
    assert data["fits"]["m_fourier_dw"]["points"] == 4
    with open(out / "grid.csv") as f:
        assert list(next(csv.DictReader(f))) == study.COLUMNS
    assert (out / "grid.png").stat().st_size > 10_000


def test_unknown_case_is_refused(tmp_path, capsys):
    assert study.main(["--quick", "--out", str(tmp_path), "--only", "t1_w1_seed9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown cases" in err[0]

