"""Linear isotropic plate material: stretching and bending moduli, constitutive laws.

The Föppl–von Kármán energy uses the plane-stress law twice, once for the
membrane stress resultant ``N`` (per unit length, N/m) and once for the bending
moment ``M`` (N m / m):

    N = Y / (1 - nu^2) [(1 - nu) eps + nu tr(eps) I],   Y = E t,
    M = B [(1 - nu) kappa + nu tr(kappa) I],            B = E t^3 / (12 (1 - nu^2)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from skfem.helpers import eye, trace

#: The paper's rubber-like material (Materials and methods): E = 0.907125 MPa.
PAPER_YOUNG_MODULUS = 0.907125e6
#: The paper's Poisson ratio, nu = 0.475.
PAPER_POISSON_RATIO = 0.475


def _check_finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return value


@dataclass(frozen=True)
class Material:
    """Elastic sheet of Young's modulus ``E`` (Pa), Poisson ratio ``nu`` and thickness ``t`` (m).

    Parameters
    ----------
    E : float
        Young's modulus in Pa, > 0.
    nu : float
        Poisson ratio, in the open interval (-1, 0.5).
    t : float
        Thickness in m, > 0.

    Raises
    ------
    ValueError
        If a parameter is not finite or lies outside its range.
    """

    E: float = PAPER_YOUNG_MODULUS
    nu: float = PAPER_POISSON_RATIO
    t: float = 1e-3

    def __post_init__(self) -> None:
        E = _check_finite("E", self.E)
        nu = _check_finite("nu", self.nu)
        t = _check_finite("t", self.t)
        if E <= 0.0:
            raise ValueError(f"E (Young's modulus) must be > 0 Pa, got {E}")
        if not -1.0 < nu < 0.5:
            raise ValueError(f"nu (Poisson ratio) must lie in (-1, 0.5), got {nu}")
        if t <= 0.0:
            raise ValueError(f"t (thickness) must be > 0 m, got {t}")

    @property
    def Y(self) -> float:
        """Stretching modulus ``Y = E t`` in N/m."""
        return self.E * self.t

    @property
    def B(self) -> float:
        """Bending modulus ``B = E t^3 / (12 (1 - nu^2))`` in J."""
        return self.E * self.t**3 / (12.0 * (1.0 - self.nu**2))


def plane_stress(strain: np.ndarray, modulus: float, nu: float) -> np.ndarray:
    """Isotropic plane-stress law ``modulus [(1 - nu) A + nu tr(A) I]`` on a 2x2 field ``A``."""
    return modulus * ((1.0 - nu) * strain + nu * eye(trace(strain), 2))


def membrane_stress(eps: np.ndarray, material: Material) -> np.ndarray:
    """Membrane stress resultant ``N = Y/(1 - nu^2) [(1 - nu) eps + nu tr(eps) I]``."""
    return plane_stress(eps, material.Y / (1.0 - material.nu**2), material.nu)


def bending_moment(kappa: np.ndarray, material: Material) -> np.ndarray:
    """Bending moment ``M = B [(1 - nu) kappa + nu tr(kappa) I]``."""
    return plane_stress(kappa, material.B, material.nu)
