"""The wavenumber convergence study (validation/wavenumber_convergence.py) in its quick form.

The quick cases are far too coarse and fast to say anything about the sheet; the test
checks the study's machinery: the cases, the table against the runs' own records, the
halved-step rule, the reuse of finished runs, and the refusal of unknown cases.
"""

import csv
import json

import pytest

from validation import wavenumber_convergence as study

ONLY = ["n32_seed0", "n32_seed1", "n32_seed0_half", "n32_seed0_tol0.1"]


def test_the_cases_of_the_full_study():
    cases = study.cases(study.FULL)
    tolerances = [f"n192_seed0_tol{t:g}" for t in study.TOLERANCES]
    assert sorted(cases) == sorted(["n192_seed0", "n192_seed1", "n192_seed2", "n192_seed0_half",
                                    "n384_seed0", "n384_seed1", "n384_seed2", *tolerances,
                                    "n192_seed1_tol0.04", "n192_seed2_tol0.04",
                                    "n384_seed0_tol0.04"])
    assert cases["n192_seed2_tol0.04"] == {**cases["n192_seed0_tol0.04"], "seed": 2}
    assert cases["n384_seed0_tol0.04"] == {**cases["n192_seed0_tol0.04"], "n_r": 16,
                                           "n_theta": 384}
    assert (cases["n384_seed2"]["n_r"], cases["n384_seed2"]["n_theta"]) == (16, 384)
    assert cases["n192_seed0_half"]["max_time_step"] == study.HALF_STEP
    assert [cases[name]["step_tolerance"] for name in tolerances] == [0.04, 0.02, 0.01]
    assert all(cases[name]["scheme"] == "average_acceleration" for name in tolerances)
    assert all(c["protocol"] == "dynamic" and c["delta_max"] == 0.1 for c in cases.values())


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("convergence")
    assert study.main(["--quick", "--out", str(out), "--only", *ONLY]) == 0
    return out


def test_quick_study_writes_table_and_plot(quick):
    data = json.loads((quick / "convergence.json").read_text())
    rows = {r["case"]: r for r in data["rows"]}
    assert sorted(rows) == sorted(ONLY)
    for name, row in rows.items():
        record = json.loads((quick / name / "result.json").read_text())
        last = record["steps"][-1]
        assert row["status"] == record["status"] == "complete"
        assert (row["m_sign"], row["m_fourier_dw"]) == (last["m"], last["m_fourier_dw"])
        assert row["steps"] == len(record["steps"]) and row["cpu_s"] > 0
        assert last["delta"] == pytest.approx(study.QUICK["base"]["delta_max"])
    assert rows["n32_seed0_half"]["h_max"] <= study.QUICK["half"] * (1 + 1e-12)
    assert rows["n32_seed0"]["h_max"] > study.QUICK["half"]  # the default steps are longer
    assert rows["n32_seed0_tol0.1"]["steps_rule"] == "tol 0.1, average_acceleration"
    record = json.loads((quick / "n32_seed0_tol0.1" / "result.json").read_text())
    assert all(s["step_error"] <= 0.1 for s in record["steps"])
    assert data["spread"]["2x32"]["m"] == [rows["n32_seed0"]["m_fourier_dw"],
                                          rows["n32_seed1"]["m_fourier_dw"]]
    with open(quick / "convergence.csv") as f:
        table = list(csv.DictReader(f))
    assert [r["case"] for r in table] == [r["case"] for r in data["rows"]]
    assert list(table[0]) == study.COLUMNS
    assert (quick / "convergence.png").stat().st_size > 10_000


def test_finished_runs_are_read_back_not_rerun(quick, capsys):
    before = json.loads((quick / "convergence.json").read_text())["rows"]
    assert study.main(["--quick", "--out", str(quick), "--only", *ONLY]) == 0
    assert "running" not in capsys.readouterr().err
    assert json.loads((quick / "convergence.json").read_text())["rows"] == before


def test_unknown_case_is_refused(tmp_path, capsys):
    assert study.main(["--quick", "--out", str(tmp_path), "--only", "n999_seed0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown cases" in err[0]
    assert study.main(["--quick", "--out", str(tmp_path), "--compare", "-0.1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--compare must be > 0" in err[0]


def test_compare_moves_the_common_contraction(quick, tmp_path):
    import shutil

    shutil.copytree(quick / "n32_seed0", tmp_path / "n32_seed0")
    assert study.main(["--quick", "--out", str(tmp_path), "--no-run", "--compare", "0.01"]) == 0
    (row,) = json.loads((tmp_path / "convergence.json").read_text())["rows"]
    record = json.loads((tmp_path / "n32_seed0" / "result.json").read_text())
    assert row["m_fourier_dw_compare"] == next(
        s["m_fourier_dw"] for s in reversed(record["steps"]) if s["delta"] <= 0.01)


def test_an_interrupted_run_is_a_partial_row_outside_the_spread(quick, tmp_path):
    import shutil

    shutil.copytree(quick / "n32_seed1", tmp_path / "n32_seed1")
    path = tmp_path / "n32_seed1" / "result.json"
    record = json.loads(path.read_text())
    record["status"], record["steps"] = "interrupted", record["steps"][:-3]
    path.write_text(json.dumps(record))
    assert study.main(["--quick", "--out", str(tmp_path), "--no-run"]) == 0
    data = json.loads((tmp_path / "convergence.json").read_text())
    (row,) = data["rows"]
    assert row["status"] == "interrupted" and row["steps"] == len(record["steps"])
    assert row["delta_reached"] == record["steps"][-1]["delta"]
    assert row["m_fourier_dw_compare"] == next(
        s["m_fourier_dw"] for s in reversed(record["steps"]) if s["delta"] <= 0.015)
    assert data["spread"] == {}
