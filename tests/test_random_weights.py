"""The ``random_weights`` scene key: normal or equal weights of the ``random`` series.

With normal weights one wavenumber of the band can dominate the start and leak into the
dynamic protocol's final m (docs/wavenumber.md, "The start's largest mode"); with equal
weights every k of the band has the same amplitude on a ring, with the same phases.
"""

from dataclasses import replace

import numpy as np

from annulus.cli import main
from annulus.scenes import Scene
from annulus.scenes.exact_sheet import _random_series
from annulus.scenes.imperfections import imperfection_field

BAND = (3, 20)


def _ring_coefficients(scene: Scene, r: float = 1.5, n: int = 256) -> np.ndarray:
    theta = 2 * np.pi * np.arange(n) / n
    p = np.array([r * np.cos(theta), r * np.sin(theta)])
    return np.fft.rfft(imperfection_field(scene, p)) / n


def test_equal_weights_give_a_flat_band_with_the_same_phases():
    normal = Scene(w=1.0, imperfection="random", amplitude=0.01, mode_band=BAND, seed=4)
    equal = replace(normal, random_weights="equal")
    a, b = _ring_coefficients(normal), _ring_coefficients(equal)
    band = np.arange(BAND[0], BAND[1] + 1)
    magnitudes = np.abs(b[band])
    assert magnitudes.max() - magnitudes.min() < 1e-12 * magnitudes.max()
    outside = np.delete(np.abs(b), band)
    assert outside.max() < 1e-12 * magnitudes.max()
    assert np.abs(a[band]).max() > 2 * np.abs(a[band]).min()  # normal draws are uneven
    # the same phases up to the sign of each draw
    assert np.abs(np.sin(np.angle(a[band]) - np.angle(b[band]))).max() < 1e-9
    # the largest value is A t times the profile at most, as for normal weights
    assert np.abs(b).sum() * 2 <= 0.01 * normal.t * 0.75 * (1 + 1e-12)


def test_exact_kinematics_uses_the_same_series():
    scene = Scene(w=1.0, imperfection="random", amplitude=0.01, mode_band=BAND, seed=4,
                  random_weights="equal")
    ks, weights, _ = _random_series(scene)
    assert list(ks) == list(range(BAND[0], BAND[1] + 1))
    assert np.allclose(np.abs(weights), 1 / ks.size, rtol=1e-14)


def test_normal_is_the_default_field_bit_for_bit():
    p = np.array([[1.2, -0.3, 0.0], [0.5, 1.4, -1.9]])
    scene = Scene(w=1.0, imperfection="random", amplitude=0.01, seed=2)
    assert np.array_equal(imperfection_field(scene, p),
                          imperfection_field(replace(scene, random_weights="normal"), p))


def test_bad_random_weights_is_one_line_exit_2(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "--random-weights", "flat", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "random_weights" in err and len(err.splitlines()) == 1 and not out.exists()
