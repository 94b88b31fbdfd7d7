"""Lamé threshold: the tension ratio at which the flat annulus' inner rim turns compressive.

The flat Lamé annulus (``annulus.scenes.lame``, no imperfection) is solved under the outer
tension alone (``tau = 0``) and with ``T_in = T_out`` (``tau = 1``).  At the inner rim the
plane-stress law with the prescribed ``N_rr = T_in`` gives the hoop stress from the rim's
radial displacement alone, ``N_tt(1) = Y u_r(1) + nu T_in`` (``eps_tt = u_r / r``), and
``N_tt(1)`` is affine in ``tau`` at ``w = 0``, so the two solves give the FE threshold

    tau_c = -N_tt(1; 0) / (N_tt(1; 1) - N_tt(1; 0)),

compared with the closed form ``tau_c = 2 R**2 / (1 + R**2)`` (:func:`model.lame.threshold`).
The same solves give the whole stress field, compared with :func:`model.lame.stress`.

Run with ``annulus validate lame-threshold --w W [--json]``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import model
from annulus.scenes import Scene
from annulus.scenes.lame import Lame
from annulus.solve.minimizer import NewtonOptions, minimize


@dataclass
class ThresholdResult:
    """FE and exact threshold, with the largest hoop-stress error over the sheet."""

    w: float
    tau_c: float
    tau_c_exact: float
    rel_error: float
    stress_error: float
    wall_s: float


def _rim_hoop_stress(setup: Lame, x: np.ndarray, tension_in: float) -> float:
    u, _ = setup.space.split(x)
    ub = setup.space.membrane_basis
    ux, uy = setup.inner_u[0], setup.inner_u[1]
    theta = np.arctan2(ub.doflocs[1, ux], ub.doflocs[0, ux])
    u_r = u[ux] * np.cos(theta) + u[uy] * np.sin(theta)
    material = setup.scene.material
    return float(material.Y * u_r.mean() + material.nu * tension_in)


def _hoop_stress_error(setup: Lame, x: np.ndarray, tension_in: float) -> float:
    """Largest ``|N_tt - N_tt exact|`` at the quadrature points, relative to ``T_out``."""
    quadrature = setup.space.membrane_basis.mapping.F(setup.space.membrane_basis.X)
    r, theta = np.hypot(*quadrature), np.arctan2(quadrature[1], quadrature[0])
    N = setup.problem.fields(x).N
    c, s = np.cos(theta), np.sin(theta)
    hoop = s * s * N[0, 0] - 2 * s * c * N[0, 1] + c * c * N[1, 1]
    scene = setup.scene
    _, exact = model.lame.stress(r, scene.w, tension_in, scene.tension_out)
    return float(np.abs(hoop - exact).max() / scene.tension_out)


def run(w: float = 1.0, n_r: int = 8, n_theta: int = 96, tension_out: float = 1.0,
        **scene_keys) -> ThresholdResult:
    """FE threshold of the flat Lamé annulus of width ``w`` on an ``n_r x n_theta`` mesh."""
    tic = time.perf_counter()
    scene = Scene(w=w, t=min(1e-3, 0.1 * w), problem="lame", tension_in=tension_out,
                  tension_out=tension_out, imperfection="none", n_r=n_r, n_theta=n_theta,
                  **scene_keys)
    setup = Lame(scene)
    newton = NewtonOptions(energy_scale=1e-9 * scene.material.Y)
    hoop, errors = [], []
    for tau in (0.0, 1.0):
        result = minimize(setup.problem, setup.reference_state(), setup.constraint(tau), newton)
        if not result.converged:
            raise RuntimeError(f"flat Lamé solve did not converge at tau = {tau}: {result.reason}")
        hoop.append(_rim_hoop_stress(setup, result.x, tau * tension_out))
        errors.append(_hoop_stress_error(setup, result.x, tau * tension_out))
    tau_c = -hoop[0] / (hoop[1] - hoop[0])
    exact = model.lame.threshold(w)
    return ThresholdResult(w, tau_c, exact, tau_c / exact - 1.0, max(errors),
                           time.perf_counter() - tic)


if __name__ == "__main__":
    out = run()
    print(f"tau_c {out.tau_c:.8f}  exact {out.tau_c_exact:.8f}  rel_error {out.rel_error:+.2e}")
