"""Stress-free imperfections: the reference deflection ``w0`` a scene starts from."""

from __future__ import annotations

import numpy as np

from .buckling import buckling_mode, field, strip
from .scene import MIN_ELEMENTS_PER_WAVELENGTH, Scene


def imperfection_field(scene: Scene, p: np.ndarray) -> np.ndarray:
    """Stress-free reference deflection ``w0(x)`` in metres.

    ``mode M``: ``A t cos(M theta) f(r)``; ``random``: ``A t sum_k a_k cos(k theta + phi_k) f(r)``
    over ``k`` in ``mode_band`` with weights ``k**-slope`` normalised to unit maximum, random
    phases and signs from ``seed``.  The radial profile ``f = (1 + (r - 1)/w) / 2`` is smooth and
    vanishes at no boundary; it grows outward like the opening of a cone.  ``eigen M`` and
    ``eigen``: ``A t`` times the flat state's buckling mode (:func:`eigenmode`), largest nodal
    value ``A t``, a crest on ``theta = 0``.  A scene's ``noise`` ``N`` adds ``N t`` times the
    ``random`` series (the same draws as ``random`` of the same ``seed``).
    """
    r, theta = np.hypot(p[0], p[1]), np.arctan2(p[1], p[0])
    profile = 0.5 * (1.0 + (r - 1.0) / scene.w)
    noise = _random(scene, scene.noise * scene.t, theta, profile) if scene.noise else 0.0
    amplitude = scene.amplitude * scene.t
    if scene.imperfection == "none" or amplitude == 0.0:
        return 0.0 * r + noise
    if scene.imperfection.startswith("eigen"):
        return amplitude * field(eigenmode(scene), p) + noise
    mode = scene.imposed_mode
    if mode is not None:
        return amplitude * np.cos(mode * theta) * profile + noise
    return _random(scene, amplitude, theta, profile)


def random_series(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wavenumbers ``k``, weights ``a_k`` and phases ``phi_k`` of the ``random`` series.

    From ``seed``: one standard normal draw per ``k`` of ``mode_band``, then the uniform
    phases.  ``random_weights = "normal"``: ``a_k = k**-spectral_slope`` times the draw;
    ``"equal"``: times its sign only, so every ``k`` has the same magnitude (for slope 0)
    and the phases are those of ``"normal"`` with the same seed.  Not normalised.
    """
    rng = np.random.default_rng(scene.seed)
    ks = np.arange(scene.mode_band[0], scene.mode_band[1] + 1)
    draws = rng.standard_normal(ks.size)
    if scene.random_weights == "equal":
        draws = np.sign(draws)
    weights = ks.astype(float) ** -scene.spectral_slope * draws
    return ks, weights, rng.uniform(0, 2 * np.pi, ks.size)


def _random(scene: Scene, amplitude: float, theta: np.ndarray, profile: np.ndarray) -> np.ndarray:
    """``amplitude sum_k a_k cos(k theta + phi_k) f(r) / sum_k |a_k|``: the ``random`` field."""
    ks, weights, phases = random_series(scene)
    series = sum(a * np.cos(k * theta + ph) for k, a, ph in zip(ks, weights, phases, strict=True))
    return amplitude * series / np.sum(np.abs(weights)) * profile


def eigenmode(scene: Scene):
    """The buckling mode of an ``eigen`` scene on its own ``n_r x n_theta`` mesh.

    ``eigen M`` is wavenumber ``M``; ``eigen`` the one of smallest ``Delta_c`` among the
    wavenumbers the mesh resolves (``2 <= m <= n_theta / MIN_ELEMENTS_PER_WAVELENGTH``).

    Returns
    -------
    annulus.scenes.buckling.BucklingMode
    """
    bloch = strip(scene.w, scene.material, scene.n_r, scene.n_theta, scene.grading,
                  scene.membrane_order)
    mode = scene.imposed_mode
    if mode is not None:
        return buckling_mode(bloch, mode)
    top = min(scene.n_theta // MIN_ELEMENTS_PER_WAVELENGTH, (scene.n_theta - 1) // 4)
    return min((buckling_mode(bloch, m) for m in range(2, top + 1)), key=lambda b: b.delta_c)
