"""Bad input, table-driven, at every user-facing entry.

CLI: one line on stderr naming the input, exit code 2, no traceback, no result folder.
Python API: ValueError naming the input.
"""

import math

import pytest

import model
from annulus.cli import main
from annulus.engine.material import Material
from annulus.engine.space import FvKSpace
from annulus.scenes.scene import Scene, load_scene

RUN = ["run", "--quiet", "--n-r", "3", "--n-theta", "48", "--imperfection", "mode 6"]
MODEL = ["model", "--w", "1", "--m", "25", "--delta", "0.2"]
CYLINDER = ["validate", "cylinder"]

CLI_CASES = [
    # (argv, text the message must contain)
    (RUN + ["--t", "0"], "t (thickness)"),
    (RUN + ["--t", "1.5", "--w", "1"], "t (thickness)"),
    (RUN + ["--w", "-0.5"], "w (width)"),
    (RUN + ["--nu", "0.5"], "nu"),
    (RUN + ["--nu", "-1"], "nu"),
    (RUN + ["--E", "0"], "E"),
    (RUN + ["--delta-max", "0"], "delta_max"),
    (RUN + ["--delta-max", "1"], "delta_max"),
    (RUN + ["--imperfection", "mode 6.5"], "integer"),
    (RUN + ["--sector", "4"], "must divide the mode"),
    (RUN + ["--imperfection", "mode 12", "--n-theta", "48"], "elements per wavelength"),
    (RUN + ["--t", "nan"], "--t"),
    (RUN + ["--amplitude", "inf"], "--amplitude"),
    (RUN + ["--n-r", "x"], "--n-r"),
    (["model", "--w", "1", "--m", "2.5", "--delta", "0.2"], "integer"),
    (["model", "--w", "0.2", "--m", "3", "--delta", "0.2"], "m_min"),
    (["model", "--w", "-1", "--m", "25", "--delta", "0.2"], "w"),
    (["model", "--w", "1", "--m", "25", "--delta", "-0.1"], "delta"),
    (["model", "--w", "1", "--m", "25", "--delta", "nan"], "--delta"),
    (MODEL + ["--t", "0"], "t"),
    (MODEL + ["--nu", "0.7"], "nu"),
    (CYLINDER + ["--nu", "0.5"], "nu"),
    (CYLINDER + ["--t", "-1"], "t (thickness)"),
    (CYLINDER + ["--E", "nan"], "--E"),
    (["frobnicate"], "invalid choice"),
    # scene values out of range, each named with its bound
    (RUN + ["--sector", "0"], "sector (wavelengths simulated) must be >= 1"),
    (RUN + ["--grading", "1"], "grading must lie in [0, 1)"),
    (RUN + ["--w", "2.5e14"], "w (width) must be <= 1000 inner radii"),
    (RUN + ["--imperfection", "random", "--seed", "-3"], "seed must be >= 0"),
    (RUN + ["--imperfection", ""],
     "imperfection must be 'mode M', 'eigen M', 'eigen', 'random' or 'none'"),
    (RUN + ["--imperfection", "mode \u00b2"], "integer M >= 2"),
    (RUN + ["--sector", "1", "--n-theta", "50"], "must divide n_theta = 50"),
    (RUN + ["--elements-per-wavelength", "8"], "give one or the other"),
    (RUN + ["--out", "/proc/annulus-cannot-write-here"], "cannot be written"),
    (["run", "--resume", "somewhere", "--out", "elsewhere"], "drop --out elsewhere"),
    (["run", "--resume", "somewhere", "--overwrite"], "drop ['--overwrite']"),
    (MODEL + ["--t", "2"], "t (thickness) must be < w"),
    (MODEL[:-1] + ["1"], "delta must lie in (0, 1)"),
    (MODEL + ["--surface", "/no/such/folder/x.vtu"], "does not exist"),
    (MODEL + ["--surface", "shape.xyz123"], "unknown file type '.xyz123'"),
]


@pytest.mark.parametrize("argv, needle", CLI_CASES)
def test_cli_rejects_bad_input(tmp_path, capsys, argv, needle):
    out = tmp_path / "never"
    if argv[0] == "run" and "--out" not in argv and "--resume" not in argv:
        argv = argv + ["--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


SCENE_FILES = [
    ("membrane_order = 5\n", "membrane_order must be one of [1, 2, 3]"),
    ("w = 1.0e400\n", "finite"),
    ("amplitude = 1" + "0" * 400 + "\n", "too large for a float"),
    ("w = 1.0\ncolour = 'red'\n", "unknown scene keys"),
    ('w = 1.0\nimperfection = "mode', "not valid TOML"),
    ("this is not toml at all", "not valid TOML"),
    ("t = -1.0\n", "t (thickness)"),
    ("t = nan\n", "finite"),
    ('n_theta = "many"\n', "n_theta"),
]


@pytest.mark.parametrize("text, needle", SCENE_FILES)
def test_scene_files_rejected(tmp_path, capsys, text, needle):
    path = tmp_path / "scene.toml"
    path.write_text(text)
    out = tmp_path / "never"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err and not out.exists()


def test_missing_scene_file(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.toml"), "--quiet"]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_scene_path_that_is_a_folder(tmp_path, capsys):
    assert main(["run", str(tmp_path), "--quiet", "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err
    assert "is a folder, not a TOML file" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "never").exists()


def test_out_below_a_file_is_refused(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    assert main(RUN + ["--out", str(tmp_path / "file" / "run")]) == 2
    assert "is not a folder" in capsys.readouterr().err


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04 truncated", b"garbage, not a zip"])
def test_resume_from_a_damaged_checkpoint(tmp_path, capsys, content):
    (tmp_path / "state.npz").write_bytes(content)
    assert main(["run", "--resume", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "state.npz is not a readable checkpoint" in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_resume_from_a_truncated_real_checkpoint(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(RUN + ["--delta-max", "0.0005", "--out", str(out)]) == 0
    data = (out / "state.npz").read_bytes()
    (out / "state.npz").write_bytes(data[: len(data) // 2])
    (out / "result.json").write_text('{"status": "running"}')
    capsys.readouterr()
    assert main(["run", "--resume", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "not a readable checkpoint" in err and len(err.strip().splitlines()) == 1


def test_cylinder_without_convergence_is_one_line_and_exit_1(capsys, monkeypatch):
    """A solve that stops unconverged is one line and exit 1: here the default cylinder with
    an iteration budget of 10, where its first load step needs 32 (validation.cylinder.run)."""
    import validation.cylinder

    monkeypatch.setattr(validation.cylinder, "ITERATIONS", 10)
    assert main(CYLINDER) == 1
    err = capsys.readouterr().err
    assert "did not converge" in err and len(err.strip().splitlines()) == 1


API_CASES = [
    (lambda: Material(E=-1.0), "E"),
    (lambda: Material(nu=0.5), "nu"),
    (lambda: Material(t=0.0), "t"),
    (lambda: Material(t=math.inf), "finite"),
    (lambda: Scene(w=0.0), "w (width)"),
    (lambda: Scene(t=2.0, w=1.0), "t (thickness)"),
    (lambda: Scene(delta_max=1.2), "delta_max"),
    (lambda: Scene(imperfection="mode 12", n_theta=48), "elements per wavelength"),
    (lambda: Scene(sector=5, imperfection="mode 12"), "must divide"),
    (lambda: load_scene(None, {"bogus": 1}), "unknown scene keys"),
    (lambda: FvKSpace(None, membrane_order=4), "membrane_order"),
    (lambda: model.alpha_out(0.5, -1.0), "w"),
    (lambda: model.flat_geometry(0.2, 3), "m_min"),
    (lambda: model.cone(0.2, 1.0, 25.5), "integer"),
]


@pytest.mark.parametrize("build, needle", API_CASES)
def test_api_constructors_raise_value_error(build, needle):
    with pytest.raises(ValueError) as info:
        build()
    assert needle in str(info.value)


def test_existing_run_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "taken"
    out.mkdir()
    (out / "result.json").write_text('{"status": "complete"}')
    assert main(RUN + ["--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert (out / "result.json").read_text() == '{"status": "complete"}'


def test_a_mesh_too_large_to_set_up_is_one_line(tmp_path, capsys, monkeypatch):
    from annulus import simulation

    def too_large(scene):
        raise MemoryError

    monkeypatch.setattr(simulation, "discretize", too_large)
    out = tmp_path / "never"
    assert main(RUN + ["--n-theta", "4800000", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.strip() == "annulus: out of memory; try a coarser mesh or a sector"
    assert not out.exists()
