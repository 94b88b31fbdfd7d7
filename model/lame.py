"""The classical Lamé problem: a flat annulus pulled by radial tensions at both rims.

An annulus ``1 <= r <= R = 1 + w`` carries the radial tension (force per length)
``T_in`` on its inner rim and ``T_out`` on its outer rim.  The plane-stress solution
(Timoshenko & Goodier, *Theory of Elasticity*, §28) is

    N_rr = A + B / r**2,   N_tt = A - B / r**2,
    A = (T_out R**2 - T_in) / (R**2 - 1),   B = (T_in - T_out) R**2 / (R**2 - 1),

independent of the material.  With ``tau = T_in / T_out`` the hoop stress at the inner
rim, ``N_tt(1) = (2 R**2 - tau (1 + R**2)) T_out / (R**2 - 1)``, turns compressive beyond

    tau_c = 2 R**2 / (1 + R**2)

(2 for R -> infinity, Davidovitch et al., PNAS 108, 18227 (2011)); the flat state then
wrinkles radially near the inner rim.  Two predictions of the wrinkled zone's outer
radius ``L``:

- **Lamé (near threshold)**: where the flat state's hoop stress changes sign,
  ``L**2 = B / A = (tau - 1) R**2 / (R**2 - tau)``;
- **tension field (far from threshold, infinite bendability)**: the wrinkled zone
  ``1 <= r <= L`` carries no hoop stress, so ``r N_rr = T_in`` there, and the unwrinkled
  Lamé annulus ``L <= r <= R`` matches ``N_tt(L) = 0``, ``N_rr(L) = T_in / L`` and
  ``N_rr(R) = T_out``: ``tau (1/L + L/R**2) = 2``, i.e.
  ``L = R**2/tau - sqrt(R**4/tau**2 - R**2)`` (``L = tau/2`` for R -> infinity, as in
  Davidovitch et al.).

Both give ``L = 1`` at ``tau = tau_c``.  The Lamé zone reaches the outer rim at
``tau = (1 + R**2) / 2`` and the tension-field zone at ``tau = R``; beyond ``tau = R`` there
is no tension-field equilibrium at all: a sheet wrinkled everywhere could contract
uniformly, ``u_r = -c``, gaining ``2 pi c (T_in - R T_out)`` from the rim loads at no
stretching cost, so with dead loads and a bendable sheet the energy is unbounded below.
Lengths in units of the inner radius.
"""

from __future__ import annotations

import numpy as np

from model import _validate as v


def _outer(w: float) -> float:
    return 1.0 + float(v.width(w))


def stress(r, w: float, tension_in: float, tension_out: float) -> tuple[np.ndarray, np.ndarray]:
    """Flat-state membrane stresses ``(N_rr, N_tt)`` (N/m) at radii ``r`` in ``[1, 1 + w]``."""
    R2 = _outer(w) ** 2
    r = v.finite("r", r)
    A = (tension_out * R2 - tension_in) / (R2 - 1.0)
    B = (tension_in - tension_out) * R2 / (R2 - 1.0)
    return A + B / r**2, A - B / r**2


def threshold(w: float) -> float:
    """Tension ratio ``tau_c = 2 R**2 / (1 + R**2)`` beyond which the inner rim is compressed."""
    R2 = _outer(w) ** 2
    return 2.0 * R2 / (1.0 + R2)


def collapse_ratio(w: float) -> float:
    """Tension ratio ``tau = R`` beyond which a bendable dead-loaded annulus has no equilibrium."""
    return _outer(w)


def _ratio(tau, w: float, upper: float) -> np.ndarray:
    tau = v.finite("tau", tau)
    if np.any(tau < threshold(w)) or np.any(tau > upper):
        raise ValueError(f"tau must lie in [tau_c = {threshold(w):.6g}, {upper:.6g}] for a "
                         f"wrinkled zone inside the annulus, got {tau!r}")
    return tau


def extent_lame(tau, w: float) -> np.ndarray:
    """Outer radius of the compressed zone of the flat (Lamé) state, ``sqrt(B / A)``."""
    R2 = _outer(w) ** 2
    tau = _ratio(tau, w, (1.0 + R2) / 2.0)
    return np.sqrt((tau - 1.0) * R2 / (R2 - tau))


def extent_tension_field(tau, w: float) -> np.ndarray:
    """Outer radius of the wrinkled zone in tension-field theory (no hoop stress in it)."""
    tau = _ratio(tau, w, collapse_ratio(w))
    R2 = _outer(w) ** 2
    return R2 / tau - np.sqrt(R2**2 / tau**2 - R2)
