"""Where an exact-kinematics run spends its CPU time (docs/exact_comparison.md, *Cost*).

``python -m validation.exact_cost pieces`` times one Newton iteration's pieces on the
representative sector (``w = 1``, ``t = 6.67e-4``, ``mode 25``, one wavelength, 24
elements per wavelength) at the state of docs/exact_comparison.md's table: the inner rim
drawn in to Delta = 0.1, the reference state elsewhere.  CPU seconds
(``time.process_time``), best of 3: ``energy``, ``linearize``, ``reduce_matrix``,
``factorize`` of the reduced tangent, one ``relax`` call, and the factorization of
``relax``'s in-plane block with the nonzeros of its ``L + U`` in the order ``relax`` uses
(reverse Cuthill-McKee) and in the component-major order of the state vector.

``python -m validation.exact_cost ratio`` compares one Newton iteration of the exact and the
FvK sector at equal unknowns (:func:`iteration_ratio`): the FvK mesh is the one whose
reduced unknowns are closest to the exact mesh's, both are measured in one process, back
to back, the same way.

``python -m validation.exact_cost path-ratio`` does the same over a whole short path
(:func:`path_ratio`): CPU seconds per Newton iteration, predictors and relaxations included.

``python -m validation.exact_cost profile OUT`` runs the exact sector at 8 elements per
wavelength to Delta = 0.02 (``annulus.simulation.run_scene`` into ``OUT``, as ``annulus
run`` does) under ``cProfile`` with a CPU
clock and prints the calls and cumulative CPU seconds of the functions that matter.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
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


#: The pieces of one minimizer iteration (:func:`annulus.solve.minimizer.minimize`) in the
#: order it runs them; ``relax`` and ``energy`` are its trial at the Newton step.
ITERATION = ("linearize", "reduce", "factorize", "solve", "relax", "energy")


def _setup(kinematics: str, elements_per_wavelength: int, **scene):
    return discretize(load_scene(None, {**SCENE, "kinematics": kinematics,
                                        "elements_per_wavelength": elements_per_wavelength,
                                        **scene}))


def _iteration(setup, delta: float):
    """Closures timing each piece of one minimizer iteration of ``setup`` at ``delta``.

    The state is the reference state projected onto the constraint of ``delta`` (the inner
    rim drawn in, the rest at the reference); the trial is its full Newton step, relaxed
    and evaluated as the minimizer's first trial is
    (:func:`annulus.solve.minimizer.relaxed_state`: ``relax``, then ``energy``).
    """
    problem, constraint = setup.problem, setup.constraint(delta)
    y = constraint.restrict(setup.reference_state())
    x = constraint.expand(y)
    problem.relax(x, constraint)  # builds the cached relax maps, as the first call of a run
    R, K = problem.linearize(x)
    r, A = constraint.reduce(R), constraint.reduce_matrix(K)
    factor = factorize(A)
    step = factor.solve(-r)
    trial = constraint.expand(y + step)
    columns, eta = problem.relax(trial, constraint)
    y_trial = y + step
    y_trial[columns] += eta
    pieces = {
        "linearize": lambda: problem.linearize(x),
        "reduce": lambda: (constraint.reduce(R), constraint.reduce_matrix(K)),
        "factorize": lambda: factorize(A),
        "solve": lambda: factor.solve(-r),
        "relax": lambda: problem.relax(trial, constraint),
        "energy": lambda: problem.energy(constraint.expand(y_trial)),
    }
    counts = {"unknowns": int(A.shape[0]), "nnz": int(A.nnz),
              "negative_pivots": int(factor.negative_pivots)}
    return pieces, counts


def equal_unknowns_mesh(unknowns: int, delta: float = 0.1, start: int = 6) -> int:
    """FvK elements per wavelength of the sector whose reduced unknowns are closest to
    ``unknowns`` (the count grows with the mesh, so the scan stops once it passes)."""
    previous = None
    n = start
    while True:
        count = _setup("fvk", n).constraint(delta).T.shape[1]
        if count >= unknowns:
            if previous is not None and unknowns - previous[1] < count - unknowns:
                return previous[0]
            return n
        previous, n = (n, count), n + 1


def iteration_ratio(elements_per_wavelength: int = 24, delta: float = 0.1, repeats: int = 5,
                    fvk_elements_per_wavelength: int | None = None) -> dict:
    """CPU seconds of one Newton iteration, exact against FvK at equal unknowns.

    Exact kinematics at ``elements_per_wavelength`` and FvK (Morley + P3) on the sector whose
    reduced unknowns are closest (:func:`equal_unknowns_mesh`, unless
    ``fvk_elements_per_wavelength`` is given) run the pieces of :data:`ITERATION` at the
    same state recipe (:func:`_iteration`).  Each repeat runs every piece of exact, then of
    FvK, back to back in this process (``time.process_time``: CPU seconds, which a loaded
    machine distorts less than wall seconds, though it still slows both); the medians of
    ``repeats`` are reported, per piece and for the whole iteration.

    Returns
    -------
    dict
        ``{"exact": {...}, "fvk": {...}, "ratio": {...}}``: per kinematics the mesh
        (``elements_per_wavelength``), ``unknowns``, ``nnz`` of the reduced tangent and the
        median CPU seconds of each piece and of ``iteration`` (the median of the per-repeat
        sums); ``ratio`` is exact over FvK for each of those times.
    """
    exact = _setup("exact", elements_per_wavelength)
    runs = {"exact": (elements_per_wavelength, exact)}
    if fvk_elements_per_wavelength is None:
        fvk_elements_per_wavelength = equal_unknowns_mesh(
            exact.constraint(delta).T.shape[1], delta)
    runs["fvk"] = (fvk_elements_per_wavelength, _setup("fvk", fvk_elements_per_wavelength))
    prepared = {name: _iteration(setup, delta) for name, (_, setup) in runs.items()}
    times = {name: {piece: [] for piece in (*ITERATION, "iteration")} for name in runs}
    for _ in range(repeats):
        for name, (pieces, _) in prepared.items():
            total = 0.0
            for piece in ITERATION:
                tic = time.process_time()
                pieces[piece]()
                elapsed = time.process_time() - tic
                times[name][piece].append(elapsed)
                total += elapsed
            times[name]["iteration"].append(total)
    out: dict = {}
    for name, (n, _) in runs.items():
        out[name] = {"elements_per_wavelength": n, **prepared[name][1],
                     **{k: statistics.median(v) for k, v in times[name].items()}}
    out["ratio"] = {k: out["exact"][k] / out["fvk"][k] for k in (*ITERATION, "iteration")}
    out["repeats"] = repeats
    return out


def ratio_markdown(report: dict) -> str:
    """The table of :func:`iteration_ratio`: one row per piece, CPU seconds and the ratio."""
    e, f = report["exact"], report["fvk"]
    lines = [f"exact {e['elements_per_wavelength']} per wavelength ({e['unknowns']} unknowns, "
             f"{e['nnz']} nonzeros) against FvK {f['elements_per_wavelength']} per wavelength "
             f"({f['unknowns']} unknowns, {f['nnz']} nonzeros); CPU seconds, medians of "
             f"{report['repeats']}",
             "| piece | exact (s) | FvK (s) | exact / FvK |", "|---|---|---|---|"]
    for piece in (*ITERATION, "iteration"):
        lines.append(f"| {piece} | {e[piece]:.4f} | {f[piece]:.4f} | "
                     f"{report['ratio'][piece]:.2f} |")
    return "\n".join(lines)


def path_ratio(elements_per_wavelength: int = 8, delta_max: float = 0.004,
               fvk_elements_per_wavelength: int | None = None) -> dict:
    """CPU seconds per Newton iteration over a whole short path, exact against FvK.

    Both sectors (FvK at equal unknowns, :func:`equal_unknowns_mesh`) follow the path from
    the reference state to ``delta_max`` (``InnerLame.follow``: predictors, minimizer,
    relaxations, cutbacks; setup and output excluded), one after the other in this process.
    Per iteration is the path's CPU over its Newton iterations (the accepted solves'); the
    counts of ``linearize`` calls (every minimizer iteration and predictor) are given too.

    Returns
    -------
    dict
        Per kinematics ``elements_per_wavelength``, ``unknowns``, ``steps``, ``iterations``,
        ``factorizations``, ``krylov_iterations``, ``linearize_calls``, ``cpu`` and
        ``per_iteration``; ``ratio`` of ``per_iteration``.
    """
    exact = _setup("exact", elements_per_wavelength, delta_max=delta_max)
    if fvk_elements_per_wavelength is None:
        fvk_elements_per_wavelength = equal_unknowns_mesh(
            exact.constraint(delta_max).T.shape[1], delta_max)
    runs = {"exact": (elements_per_wavelength, exact),
            "fvk": (fvk_elements_per_wavelength,
                    _setup("fvk", fvk_elements_per_wavelength, delta_max=delta_max))}
    out: dict = {}
    for name, (n, setup) in runs.items():
        problem, calls = setup.problem, []
        linearize = problem.linearize
        problem.linearize = lambda x, f=linearize, c=calls: c.append(1) or f(x)
        tic = time.process_time()
        try:
            steps = setup.follow()
        finally:
            del problem.linearize
        cpu = time.process_time() - tic
        iterations = sum(step.solve.iterations for step in steps)
        out[name] = {"elements_per_wavelength": n,
                     "unknowns": int(setup.constraint(delta_max).T.shape[1]),
                     "steps": len(steps), "iterations": iterations,
                     "factorizations": sum(step.factorizations for step in steps),
                     "krylov_iterations": sum(step.krylov_iterations for step in steps),
                     "linearize_calls": len(calls), "cpu": cpu, "per_iteration": cpu / iterations}
    out["ratio"] = out["exact"]["per_iteration"] / out["fvk"]["per_iteration"]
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
    """``python -m validation.exact_cost pieces|ratio|path-ratio|profile OUT``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("pieces", help="one iteration's pieces, representative sector")
    p.add_argument("--elements-per-wavelength", type=int, default=24)
    r = sub.add_parser("ratio", help="one Newton iteration, exact against FvK at equal unknowns")
    r.add_argument("--elements-per-wavelength", type=int, default=24)
    r.add_argument("--fvk-elements-per-wavelength", type=int, default=None,
                   help="FvK mesh (default: the one with the closest number of unknowns)")
    r.add_argument("--delta", type=float, default=0.1)
    r.add_argument("--repeats", type=int, default=5)
    t = sub.add_parser("path-ratio", help="CPU per Newton iteration of a short path, exact "
                       "against FvK at equal unknowns")
    t.add_argument("--elements-per-wavelength", type=int, default=8)
    t.add_argument("--fvk-elements-per-wavelength", type=int, default=None)
    t.add_argument("--delta-max", type=float, default=0.004)
    q = sub.add_parser("profile", help="CPU profile of a short exact sector run")
    q.add_argument("out", help="run folder (overwritten)")
    q.add_argument("--elements-per-wavelength", type=int, default=8)
    q.add_argument("--delta-max", type=float, default=0.02)
    args = parser.parse_args(argv)
    if args.command == "pieces":
        for key, value in pieces(args.elements_per_wavelength).items():
            print(f"{key:32s} {value:.3f}" if isinstance(value, float) else f"{key:32s} {value}")
    elif args.command == "path-ratio":
        report = path_ratio(args.elements_per_wavelength, args.delta_max,
                            args.fvk_elements_per_wavelength)
        for name in ("exact", "fvk"):
            print(name, " ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                 for k, v in report[name].items()))
        print(f"exact / FvK per iteration {report['ratio']:.2f}")
    elif args.command == "ratio":
        print(ratio_markdown(iteration_ratio(args.elements_per_wavelength, args.delta,
                                             args.repeats, args.fvk_elements_per_wavelength)))
    else:
        print(profile(args.out, args.elements_per_wavelength, args.delta_max))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
