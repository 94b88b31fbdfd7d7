"""Where an exact-kinematics run spends its CPU time (docs/exact_comparison.md, *Cost*).

``python -m validation.exact_cost pieces`` times one Newton iteration's pieces on the
representative sector (``w = 1``, ``t = 6.67e-4``, ``mode 25``, one wavelength, 24
elements per wavelength) at the state of docs/exact_comparison.md's table: the inner rim
drawn in to Delta = 0.1, the reference state elsewhere.  CPU seconds
(``time.process_time``), best of 3: ``energy``, ``linearize``, ``reduce_matrix``,
``factorize`` of the reduced tangent, one ``relax`` call, and the factorization of
``relax``'s in-plane block with the nonzeros of its ``L + U`` in the order ``relax`` uses
(reverse Cuthill-McKee) and in the component-major order of the state vector.

``python -m validation.exact_cost profile OUT`` runs the exact sector at 8 elements per
wavelength to Delta = 0.02 (``annulus.simulation.run_scene`` into ``OUT``, as ``annulus
run`` does) under ``cProfile`` with a CPU
clock and prints the calls and cumulative CPU seconds of the functions that matter.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from annulus.engine.linalg import factorize
from annulus.scenes import discretize
from annulus.scenes.scene import load_scene
from annulus.simulation import run_scene

#: The representative sample's sector (docs/exact_comparison.md).
SCENE = {"kinematics": "exact", "w": 1.0, "t": 6.67e-4, "imperfection": "mode 25",
         "sector": 1}
#: Functions reported by ``profile`` (suffixes of ``file:function``).
PROFILED = ("solve/continuation.py:follow", "solve/continuation.py:predict",
            "solve/minimizer.py:minimize", "engine/exact.py:relax", "engine/exact.py:linearize",
            "engine/exact.py:_tangent", "engine/_exact_density.py:hessian",
            "engine/_exact_density.py:hessian_inplane", "engine/linalg.py:factorize",
            "engine/exact.py:energy", "engine/exact.py:fields", "simulation.py:_finish")


def _best(f, repeat: int = 3):
    times, out = [], None
    for _ in range(repeat):
        tic = time.process_time()
        out = f()
        times.append(time.process_time() - tic)
    return min(times), out


def _lu_nonzeros(A: sp.spmatrix) -> int:
    """Nonzeros of ``L + U`` with the options of ``linalg``'s SuperLU backend."""
    lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                   options={"SymmetricMode": True})
    return lu.L.nnz + lu.U.nnz


def pieces(elements_per_wavelength: int = 24) -> dict[str, float]:
    """CPU seconds of one iteration's pieces and the in-plane fill (see the module doc)."""
    setup = discretize(load_scene(None, {**SCENE,
                                         "elements_per_wavelength": elements_per_wavelength}))
    problem, constraint = setup.problem, setup.constraint(0.1)
    x = constraint.expand(constraint.restrict(setup.reference_state()))
    out = {"unknowns": constraint.T.shape[1]}
    out["energy"], _ = _best(lambda: problem.energy(x))
    out["linearize"], (_, K) = _best(lambda: problem.linearize(x))
    out["reduce_matrix"], A = _best(lambda: constraint.reduce_matrix(K))
    out["nnz"] = A.nnz
    out["factorize"], _ = _best(lambda: factorize(A))
    out["relax"], _ = _best(lambda: problem.relax(x, constraint))
    T_b, columns, reduction = problem._inplane_reduction(constraint)
    A_b = reduction(problem._tangent(problem.fields(x).v, components=2))
    out["factorize_inplane"], _ = _best(lambda: factorize(A_b, inertia=False))
    out["lu_nnz_inplane"] = _lu_nonzeros(A_b)
    natural = np.argsort(columns)  # relax's order -> the state vector's component-major one
    out["lu_nnz_inplane_component_major"] = _lu_nonzeros(
        sp.csc_matrix(A_b)[natural][:, natural])
    return out


def profile(folder: str, elements_per_wavelength: int = 8, delta_max: float = 0.02) -> str:
    """Calls and cumulative CPU seconds of :data:`PROFILED` over one exact sector run."""
    scene = load_scene(None, {**SCENE, "elements_per_wavelength": elements_per_wavelength,
                              "delta_max": delta_max})
    profiler = cProfile.Profile(time.process_time)
    profiler.enable()
    run_scene(scene, folder, overwrite=True)
    profiler.disable()
    stats = pstats.Stats(profiler)
    lines = [f"total CPU {stats.total_tt:.1f} s", "| function | calls | cumulative CPU (s) |",
             "|---|---|---|"]
    for wanted in PROFILED:
        for (file, _, name), (_, calls, _, cumulative, _) in stats.stats.items():
            if f"{file}:{name}".endswith(wanted):
                lines.append(f"| `{wanted}` | {calls} | {cumulative:.2f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m validation.exact_cost pieces|profile OUT``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("pieces", help="one iteration's pieces, representative sector")
    p.add_argument("--elements-per-wavelength", type=int, default=24)
    q = sub.add_parser("profile", help="CPU profile of a short exact sector run")
    q.add_argument("out", help="run folder (overwritten)")
    q.add_argument("--elements-per-wavelength", type=int, default=8)
    q.add_argument("--delta-max", type=float, default=0.02)
    args = parser.parse_args(argv)
    if args.command == "pieces":
        for key, value in pieces(args.elements_per_wavelength).items():
            print(f"{key:32s} {value:.3f}" if isinstance(value, float) else f"{key:32s} {value}")
    else:
        print(profile(args.out, args.elements_per_wavelength, args.delta_max))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
