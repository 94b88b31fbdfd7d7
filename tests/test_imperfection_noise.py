"""The ``noise`` scene key: a small random field added to a symmetric imperfection.

An eigenmode on a mesh that shares its symmetry keeps the Newton iterates in the
symmetric subspace (docs/wavenumber.md), so the hysteresis runs add
``noise`` t of the ``random`` field; these tests pin down what that field is.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from annulus.cli import main
from annulus.scenes import InnerLame, Scene
from annulus.scenes.imperfections import imperfection_field

KW = {"w": 1.0, "imperfection": "eigen 6", "amplitude": 0.5, "n_r": 3, "n_theta": 48,
      "mode_band": (2, 20)}


def _outer_spectrum(setup: InnerLame) -> np.ndarray:
    nodal = setup.space.bending_basis.nodal_dofs[0]
    return np.abs(np.fft.rfft(setup.w0[nodal[setup.ring(setup.scene.n_r)]]))


def test_noise_is_the_random_field_added_to_the_start():
    scene = Scene(**KW, noise=0.01, seed=3)
    r, theta = np.random.default_rng(0).uniform((1.01, 0.0), (1.99, 2 * np.pi), (50, 2)).T
    p = np.array([r * np.cos(theta), r * np.sin(theta)])  # inside the annulus (w = 1)
    random = replace(scene, imperfection="random", amplitude=0.01, noise=0.0)
    for base in (replace(scene, noise=0.0), replace(scene, imperfection="mode 6", noise=0.0),
                 replace(scene, imperfection="none", noise=0.0)):
        noisy = replace(base, noise=0.01)
        np.testing.assert_allclose(imperfection_field(noisy, p),
                                   imperfection_field(base, p) + imperfection_field(random, p),
                                   rtol=0, atol=1e-15)
    # The default (no noise) is the plain imperfection, bit for bit.
    assert np.array_equal(imperfection_field(replace(scene, noise=0.0), p),
                          imperfection_field(Scene(**KW, seed=3), p))


def test_noise_breaks_the_symmetry_of_an_eigenmode_start():
    plain, noisy = InnerLame(Scene(**KW)), InnerLame(Scene(**KW, noise=0.01))
    quiet, loud = _outer_spectrum(plain), _outer_spectrum(noisy)
    others = [k for k in range(2, 21) if k not in (6, 18)]  # 18 = 24 - 6: the mesh alias
    assert quiet[others].max() < 1e-10 * quiet[6]
    # 0.01 t of noise against 0.5 t of mode: every band mode is present at about 1e-3-1e-2
    assert np.all(loud[others] > 1e-5 * loud[6])
    assert 1e-3 < loud[others].max() / loud[6] < 0.05
    assert noisy.problem.energy(noisy.reference_state()) == pytest.approx(0.0, abs=1e-20)


@pytest.mark.parametrize(("kw", "match"), [
    ({"noise": -0.01}, "noise must be >= 0"),
    ({"noise": 0.01, "imperfection": "random"}, "raise amplitude"),
    ({"noise": 0.01, "imperfection": "mode 6", "sector": 1}, "full annulus"),
])
def test_bad_noise_is_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        Scene(**{**KW, **kw})


def test_bad_noise_in_a_scene_file_is_one_line_and_exit_2(tmp_path: Path, capsys):
    scene = tmp_path / "noisy.toml"
    scene.write_text('imperfection = "random"\nnoise = 0.01\n')
    assert main(["run", str(scene), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("annulus: error: ") and "noise" in err[0]
    assert not (tmp_path / "out").exists()
