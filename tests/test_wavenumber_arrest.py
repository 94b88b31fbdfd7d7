"""The arrest study (validation/wavenumber_arrest.py): its cases, its measures, its quick form.

The measures are checked on made-up m histories whose answers follow from the definitions;
the quick runs are far too coarse to say anything about the sheet and check the study's
machinery only.
"""

import csv
import json
import math

import pytest

from validation import wavenumber_arrest as study
from validation import wavenumber_convergence as convergence
from validation import wavenumber_grid as grid


def test_the_cases_of_the_full_study():
    cases = study.cases(study.FULL)
    assert len(cases) == len(grid.POINTS) * 2 + 3
    for t, w, n_r, n_theta in grid.POINTS:
        for seed in (0, 1):
            case = cases[f"t{t:g}_w{w:g}_seed{seed}"]
            assert (case["t"], case["w"], case["n_r"], case["n_theta"], case["seed"]) == (
                t, w, n_r, n_theta, seed)
    assert all(c["delta_max"] == 0.2 and c["ramp_time"] in (16.0, 40.0, 100.0)
               and c["mode_band"] == [2, 60] and c["random_weights"] == "equal"
               for c in cases.values())
    centre = cases["t0.005_w0.5_seed0"]
    to_the_end = {name for name, c in cases.items() if c["end_delta"] == study.RAMP_END}
    assert to_the_end == {"t0.005_w0.5_seed0", "t0.00125_w0.5_seed0", "ramp16_seed0",
                          "ramp100_seed0"}
    assert all(c["end_delta"] == 0.1 for name, c in cases.items() if name not in to_the_end)
    assert centre["ramp_time"] == 40.0
    assert cases["mesh288_seed0"] == {**centre, "n_r": 12, "n_theta": 288, "end_delta": 0.1}
    assert cases["ramp16_seed0"] == {**centre, "ramp_time": 16.0}
    assert cases["ramp100_seed0"] == {**centre, "ramp_time": 100.0}


#: [delta, m_fourier_dw, m_sign] rows: the sign count holds 12 from 0.04 on.
HISTORY = [[0.01, 20, 18], [0.02, 15, 14], [0.03, 13, 13], [0.04, 12, 12], [0.08, 13, 12],
           [0.12, 12, 12]]


def test_m_at_takes_the_last_step_at_or_before():
    assert study.m_at(HISTORY, 0.025) == 14 and study.m_at(HISTORY, 0.025, 1) == 15
    assert study.m_at(HISTORY, 0.04) == 12
    assert study.m_at(HISTORY, 0.2) is None  # not reached


def test_held_from_is_where_the_final_value_starts():
    assert study.held_from(HISTORY) == 0.04  # sign count: 12 from 0.04
    assert study.held_from(HISTORY, 1) == 0.12  # the Fourier m left 12 at 0.08
    assert study.held_from(HISTORY, 1, within=1) == 0.03  # 13, 12, 13, 12 from 0.03
    assert study.held_from(HISTORY, within=1) == 0.03  # sign count 13 at 0.03, 14 before


def test_delta_exponent_over_the_last_factor_three():
    rows = [{"m_sign_fit": 12, "m_sign_fit_early": 12}, {"m_sign_fit": 18, "m_sign_fit_early": 9},
            {"m_sign_fit": 18, "m_sign_fit_early": None}]  # the last did not reach D / 3
    d = study.delta_exponent(rows)
    assert d["runs"] == 2
    assert d["mean"] == pytest.approx(math.log(2) / math.log(3) / 2)
    assert d["stdev"] == pytest.approx(math.log(2) / math.log(3) / math.sqrt(2))


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("arrest")
    only = [f"t{t:g}_w{w:g}_seed0" for t, w, *_ in study.QUICK["points"]]
    assert study.main(["--quick", "--out", str(out), "--only", *only]) == 0
    return out, only


def test_quick_study_writes_table_fits_and_plot(quick):
    out, only = quick
    data = json.loads((out / "arrest.json").read_text())
    rows = {r["case"]: r for r in data["rows"]}
    assert sorted(rows) == sorted(only)
    for name, row in rows.items():
        record = json.loads((out / name / "result.json").read_text())
        steps = [s for s in record["steps"] if s.get("stage") == "dynamic"]
        assert row["status"] == record["status"] == "complete"
        end = min(study.cases(study.QUICK)[name]["end_delta"], study.QUICK["base"]["delta_max"])
        assert steps[-1]["delta"] == pytest.approx(end)  # the centre and thinnest to the end
        assert (row["m_sign"], row["m_fourier_dw"]) == (steps[-1]["m"], steps[-1]["m_fourier_dw"])
        mark = study.QUICK["marks"][1]
        before = [s for s in steps if s["delta"] <= mark * (1 + 1e-9)][-1]
        assert row["marks"][f"{mark:g}"] == [before["m"], before["m_fourier_dw"]]
        held = [s for s in steps if s["delta"] >= row["held_from"]]
        assert {s["m"] for s in held} == {row["m_sign"]}
        assert row["arrested"] == (row["held_factor"] >= study.ARREST_FACTOR)
        at = [s for s in steps if s["delta"] <= study.QUICK["fit_delta"] * (1 + 1e-9)][-1]
        assert row["m_sign_fit"] == at["m"]
    cross = list(rows.values())
    assert data["fits"]["m_sign"] == grid.fit(cross, "m_sign_fit")
    assert data["fits"]["runs"] == 4
    with open(out / "arrest.csv") as f:
        assert list(next(csv.DictReader(f))) == study.COLUMNS
    assert (out / "arrest.png").stat().st_size > 10_000


def test_unknown_case_is_refused(tmp_path, capsys):
    assert study.main(["--quick", "--out", str(tmp_path), "--only", "t1_w1_seed9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown cases" in err[0]


def test_a_case_that_ended_earlier_is_extended(tmp_path):
    """A case run on to the ramp's end from a complete run that ended at end_delta keeps
    that run's steps and adds its CPU seconds."""
    case = study.cases(study.QUICK)["t0.005_w1_seed0"]
    early = convergence.run_case("c", case, tmp_path, 0.005)
    steps = json.loads((tmp_path / "c" / "result.json").read_text())["steps"]
    on = convergence.run_case("c", {**case, "end_delta": study.RAMP_END}, tmp_path, 0.005)
    record = json.loads((tmp_path / "c" / "result.json").read_text())
    assert record["status"] == "complete" and record["steps"][:len(steps)] == steps
    assert on["delta_reached"] == pytest.approx(case["delta_max"])
    assert early["delta_reached"] == pytest.approx(case["end_delta"])
    assert on["cpu_s"] > early["cpu_s"]
    assert float((tmp_path / "c" / "cpu_s.txt").read_text()) == on["cpu_s"]
