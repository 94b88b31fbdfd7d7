"""Input checks shared by the model modules.

Every public function of :mod:`model` funnels its arguments through these helpers so that a
parameter outside the construction's domain fails loudly, with the limit that was hit, instead
of propagating NaN through ``arccos`` or a root finder.
"""

from __future__ import annotations

import numbers

import numpy as np


def finite(name: str, value: float | np.ndarray) -> np.ndarray:
    """Return ``value`` as a float array, raising if any entry is NaN or infinite."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN/Inf), got {value!r}")
    return arr


def positive(name: str, value: float | np.ndarray, why: str = "") -> np.ndarray:
    """Return ``value`` as a float array, raising unless every entry is finite and > 0."""
    arr = finite(name, value)
    if np.any(arr <= 0):
        suffix = f": {why}" if why else ""
        raise ValueError(f"{name} must be > 0, got {value!r}{suffix}")
    return arr


def width(w: float | np.ndarray) -> np.ndarray:
    """Check the annulus width ``w`` (units of the inner radius)."""
    return positive("w", w, "the annulus width is the height of the triangles")


def contraction(delta: float | np.ndarray, upper: float | None = 1.0) -> np.ndarray:
    """Check the inner-boundary contraction ``delta``.

    ``upper`` is the largest admissible value; the default 1 is the tilt limit of the triangles:
    cos(alpha) = 1 - delta reaches 0 at delta = 1, where the triangles stand vertical and their
    projected bases have shrunk to nothing.
    """
    arr = finite("delta", delta)
    if np.any(arr < 0):
        raise ValueError(f"delta must be >= 0 (a contraction of the inner boundary), got {delta!r}")
    if upper is not None and np.any(arr > upper):
        raise ValueError(
            f"delta = {delta!r} exceeds {upper:g}: the triangles cannot tilt further, since "
            "cos(alpha_in) = 1 - delta/r needs delta/r <= 1 (triangles vertical at delta/r = 1)"
        )
    return arr


def integer(name: str, value: int, minimum: int) -> int:
    """Return ``value`` as an ``int``, raising unless it is an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if not np.isfinite(value) or float(value) != int(value):
        raise ValueError(f"{name} must be an integer (a wavenumber), got {value!r}")
    if int(value) < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


def poisson(nu: float) -> float:
    """Check the Poisson ratio of an isotropic, stable 3-D solid: -1 < nu < 1/2."""
    val = float(finite("nu", nu))
    if not -1.0 < val < 0.5:
        raise ValueError(
            f"nu must lie in (-1, 0.5) for a stable isotropic solid (1 - nu^2 > 0 and a finite "
            f"bulk modulus), got {nu!r}"
        )
    return val


def scalar_or_array(value: np.ndarray, like: float | np.ndarray) -> float | np.ndarray:
    """Return a Python float when ``like`` is a scalar, else the array."""
    if np.ndim(like) == 0 and np.ndim(value) == 0:
        return float(value)
    return value
