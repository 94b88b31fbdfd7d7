"""Inexact Newton steps against one factorization per iteration (docs/performance.md).

``python -m validation.inexact_newton`` follows the representative sector's path (``w = 1``,
``t = 6.67e-4``, ``mode 25``, one wavelength, Delta 0 -> 0.267) twice in this process, with
``NewtonOptions(krylov_iterations=0)`` (a factorization at every iteration) and with 12
conjugate-gradient iterations per inexact Newton step, and prints per run the
deterministic counts (steps, Newton iterations, factorizations, conjugate-gradient
iterations), the CPU and wall seconds of the path (setup and output excluded) and the
final energy and ``alpha_in``.  ``--kinematics exact`` and ``--elements-per-wavelength N``
choose the sector; ``--delta-max`` shortens the path.
"""

from __future__ import annotations

import argparse
import time

from annulus.observe.measurements import measure
from annulus.scenes import discretize
from annulus.scenes.scene import load_scene

#: The representative sample's sector.
SCENE = {"w": 1.0, "t": 6.67e-4, "imperfection": "mode 25", "sector": 1}


def path_counts(kinematics: str = "fvk", elements_per_wavelength: int = 24,
                delta_max: float = 0.267, krylov_iterations: int = 12) -> dict:
    """Follow the sector's path (:meth:`~annulus.scenes.inner_lame.InnerLame.follow`) with
    ``krylov_iterations`` and count it."""
    setup = discretize(load_scene(None, {**SCENE, "kinematics": kinematics,
                                         "delta_max": delta_max,
                                         "elements_per_wavelength": elements_per_wavelength}))
    cpu, wall = time.process_time(), time.perf_counter()
    steps = setup.follow(krylov_iterations=krylov_iterations)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    last = measure(setup, steps[-1].x, steps[-1].load)
    return {"kinematics": kinematics, "elements_per_wavelength": elements_per_wavelength,
            "krylov_iterations": krylov_iterations, "steps": len(steps),
            "newton": sum(s.solve.iterations for s in steps),
            "factorizations": sum(s.factorizations for s in steps),
            "cg": sum(s.krylov_iterations for s in steps),
            "cpu_s": cpu, "wall_s": wall, "energy": steps[-1].solve.energy,
            "alpha_in": last["alpha_in"], "m": last["m"]}


def markdown(rows: list[dict]) -> str:
    """The rows as the table of docs/performance.md."""
    lines = ["| kinematics, mesh | `krylov_iterations` | steps | Newton iterations | "
             "factorizations | CG iterations | CPU s | wall s | m | alpha_in (rad) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['kinematics']}, {r['elements_per_wavelength']} per wavelength | "
                     f"{r['krylov_iterations']} | {r['steps']} | {r['newton']} | "
                     f"{r['factorizations']} | {r['cg']} | {r['cpu_s']:.1f} | "
                     f"{r['wall_s']:.1f} | {r['m']} | {r['alpha_in']:.6f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m validation.inexact_newton",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--kinematics", choices=("fvk", "exact"), default="fvk")
    parser.add_argument("--elements-per-wavelength", type=int, default=24)
    parser.add_argument("--delta-max", type=float, default=0.267)
    args = parser.parse_args(argv)
    rows = [path_counts(args.kinematics, args.elements_per_wavelength, args.delta_max, k)
            for k in (0, 12)]
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
