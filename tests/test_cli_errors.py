"""Bad or contradictory command-line input: one ``annulus: error:`` line, exit 2, nothing run.

Also the exit code of a stress study whose checks fail, the figure names of ``--help`` and
the report of a figure that runs no simulation.
"""

import subprocess
import sys

import pytest

from annulus import bench as bench_package
from annulus.cli import main
from annulus.figures import FIGURES


def _one_error_line(capsys, code: int) -> str:
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("annulus: error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def afile(tmp_path):
    path = tmp_path / "afile"
    path.write_text("a file, not a folder")
    return path


@pytest.mark.parametrize("where", ["under-a-file", "unwritable"])
def test_bench_refuses_an_output_folder_it_cannot_make(tmp_path, afile, capsys, where):
    out = afile / "sub" if where == "under-a-file" else "/proc/annulus-cannot-write-here"
    line = _one_error_line(capsys, main(["bench", "--quick", "--out", str(out)]))
    assert str(out) in line
    assert ("is not a folder" if where == "under-a-file" else "cannot be written") in line


def test_sweep_and_figure_refuse_an_output_path_in_runs_wording(tmp_path, afile, capsys):
    spec = tmp_path / "tiny.toml"
    spec.write_text("[base]\nn_r = 3\n")
    line = _one_error_line(capsys, main(["sweep", str(spec), "--out", "/proc/x", "--quiet"]))
    assert line == ("annulus: error: output folder /proc/x cannot be written in /proc: "
                    "No such file or directory")
    line = _one_error_line(capsys, main(["figure", "2b", "--out", str(afile)]))
    assert line == f"annulus: error: output path {afile} exists and is not a folder"
    line = _one_error_line(capsys, main(["sweep", str(spec), "--out", str(afile), "--quiet"]))
    assert line == f"annulus: error: output path {afile} exists and is not a folder"


def test_roll_without_exact_kinematics_is_refused(capsys):
    line = _one_error_line(capsys, main(["validate", "cylinder", "--roll", "0.5"]))
    assert "--roll 0.5 needs --kinematics exact" in line


def test_stress_and_elements_together_are_refused(capsys):
    line = _one_error_line(capsys, main(["bench", "--stress", "--elements"]))
    assert "--elements" in line and "--stress" in line


def test_stress_study_with_a_failed_check_exits_non_zero(tmp_path, monkeypatch, capsys):
    """The exit code follows the checks: 0 when every run passes, 1 naming the failed run."""
    passing = {"label": "ok run", "checks": {"completes": True, "finite": True}}
    failing = {"label": "bad run", "checks": {"completes": True, "finite": False}}
    for rows, code in (([passing], 0), ([passing, failing], 1)):
        monkeypatch.setattr(bench_package, "run_stress", lambda out, quick, rows=rows: rows)
        assert main(["bench", "--stress", "--out", str(tmp_path)]) == code
        captured = capsys.readouterr()
        assert f"{len(rows)} runs, {code} failed checks" in captured.out
        assert ("annulus: bench: run bad run: finite" in captured.err) == bool(code)


def test_resume_names_the_flags_given(capsys):
    line = _one_error_line(capsys, main(["run", "--resume", "r1", "--t", "1e-3",
                                         "--delta-max", "0.1"]))
    assert "drop ['--t', '--delta-max']" in line and "another --out" in line


@pytest.mark.parametrize("flags", [["--E", "5"], ["--nu", "0.3"], ["--E", "5", "--nu", "0.3"]])
def test_model_material_without_thickness_is_refused(capsys, flags):
    argv = ["model", "--w", "1", "--m", "25", "--delta", "0.2", *flags]
    line = _one_error_line(capsys, main(argv))
    assert "without --t has no effect" in line and flags[0] in line


def test_model_material_with_thickness_sets_the_energy_scale(capsys):
    """--E scales the energies linearly (B = E t^3 / 12 (1 - nu^2)) once --t is given."""
    import json

    argv = ["model", "--w", "1", "--m", "25", "--delta", "0.2", "--t", "1e-3", "--json"]
    assert main(argv + ["--E", "1e6"]) == 0
    one = json.loads(capsys.readouterr().out)
    assert main(argv + ["--E", "2e6"]) == 0
    two = json.loads(capsys.readouterr().out)
    assert two["U_bend"] == pytest.approx(2 * one["U_bend"], rel=1e-12)


def test_figure_help_lists_every_figure(capsys):
    with pytest.raises(SystemExit):
        main(["figure", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert ", ".join(FIGURES) + " or all" in text


def test_model_only_figure_reports_no_runs(tmp_path, capsys):
    assert main(["figure", "2b", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "runs:" not in out and "catalog.csv" not in out
    assert not (tmp_path / "catalog.csv").exists()
    assert f"{tmp_path}/fig2b.png, .json, .md written" in out


def test_bench_with_a_failed_case_exits_non_zero(tmp_path, monkeypatch, capsys):
    """A case that raised (its record holds ``error``) makes ``annulus bench`` exit 1."""
    report = {"wall_s": 1.0, "cylinder": [{"order": 3, "nx": 4, "ny": 2, "t": 1e-3}],
              "representative_sector": {"cases": [{"elements_per_wavelength": 8,
                                                   "error": "MemoryError: x"}]}}
    monkeypatch.setattr(bench_package, "run_bench", lambda out, quick: report)
    assert main(["bench", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "representative sector, 8 per wavelength: MemoryError: x" in err
    report["representative_sector"]["cases"][0].pop("error")
    assert main(["bench", "--out", str(tmp_path)]) == 0


def test_python_dash_m_annulus_is_the_command(tmp_path):
    """``python -m annulus`` runs the same command line, with the same error contract."""
    done = subprocess.run([sys.executable, "-m", "annulus", "run", "--w", "-1", "--out",
                           str(tmp_path / "run")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == ["annulus: error: w (width) must be > 0, got -1.0"]
    assert not (tmp_path / "run").exists()
