"""Bad scenes get one clear sentence naming the offending values (``annulus: error: ...``).

Driven through the command line's entry point ``annulus.cli.main``, as tests/test_bad_input.py.
"""

import pytest

from annulus.cli import main

RUN = ["run", "--quiet", "--n-r", "3", "--n-theta", "48"]


def _error(tmp_path, capsys, argv: list[str]) -> str:
    out = tmp_path / "never"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("annulus: error: ") and not out.exists()
    return err


@pytest.mark.parametrize(("argv", "wanted", "unwanted"), [
    # a sector without a mode: the reason is the missing mode, not a key the user never gave
    (["run", "--quiet", "--imperfection", "random", "--sector", "1"],
     ["sector needs a 'mode M' or 'eigen M' imperfection", "sector = 1",
      "imperfection = 'random'"],
     ["elements_per_wavelength"]),
    (["run", "--quiet", "--kinematics", "exact", "--bending", "morley"],
     ["kinematics = 'exact'", "bending = 'morley'", "bending = 'argyris'"],
     ["does not support bending = 'morley' is"]),
    (RUN + ["--imperfection", "mode 12.5"], ["mode 12.5: M must be a whole number"],
     ["['12.5']"]),
    (RUN + ["--imperfection", "eigen 1"], ["eigen 1: M must be at least 2"], ["['1']"]),
    (RUN + ["--imperfection", "random", "--elements-per-wavelength", "24"],
     ["elements_per_wavelength = 24", "imperfection = 'random' has none"], []),
])
def test_flags_get_one_clear_sentence(tmp_path, capsys, argv, wanted, unwanted):
    """The message names the offending keys and values, and nothing the user did not give."""
    err = _error(tmp_path, capsys, argv)
    for text in wanted:
        assert text in err, err
    for text in unwanted:
        assert text not in err, err


@pytest.mark.parametrize(("text", "wanted", "longest"), [
    ("first_step = -1.0\n", ["first_step = -1", "max_step = 0.02"], 200),
    ("n_thetaa = 96\n", ["'n_thetaa' (did you mean 'n_theta'?)", "docs/scene_keys.md"], 200),
    ("colour = 'red'\n", ["'colour'", "docs/scene_keys.md"], 200),
])
def test_scene_files_get_one_clear_sentence(tmp_path, capsys, text, wanted, longest):
    """Scene-file keys: the values of a bad path, the nearest key to an unknown one."""
    path = tmp_path / "scene.toml"
    path.write_text(text)
    err = _error(tmp_path, capsys, [*RUN, str(path)])
    for needle in wanted:
        assert needle in err, err
    assert len(err) < longest, err
