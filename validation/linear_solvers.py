"""Measure sparse linear solvers on saved FvK Newton matrices and print Markdown tables.

Expects, in the given folder (default ``/tmp/mats``), ``tangent_{small,large}.npz``
with right-hand sides ``rhs_{small,large}.npy`` (positive definite tangents) and
``indefinite_{small,large}.npz`` (tangents of the unstable flat state), all as
written by :func:`scipy.sparse.save_npz` / :func:`numpy.save`.

Candidates: SuperLU with COLAMD and in symmetric mode, CHOLMOD supernodal
``L L^T`` and simplicial ``L D L^T`` (scikit-sparse), the two
:mod:`annulus.engine.linalg` backends, smoothed-aggregation AMG + CG on the diagonally
scaled system (pyamg) and MKL PARDISO (pypardiso).  Optional packages that are
missing are skipped.  Direct methods report medians of ``--repeats`` runs; AMG,
whose runs take minutes, is run once.  A third table checks the inertia on the
indefinite matrices and against dense eigenvalues of a principal submatrix.

Run: ``python -m validation.linear_solvers [FOLDER]`` (about ten minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import ctypes
import importlib.metadata
import platform
import statistics
import sys
import time
import weakref
from collections.abc import Callable
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from annulus.engine import linalg

try:
    from sksparse.cholmod import cholesky
except ImportError:
    cholesky = None
try:
    import pyamg
except ImportError:
    pyamg = None
try:
    import pypardiso
except ImportError:
    pypardiso = None

SIZES = ("small", "large")
AMG_TOL = 1e-10

# A candidate factorizes A and returns (solve, nonzeros in the factor, negative pivots or None).
Candidate = Callable[[sp.csc_matrix], tuple[Callable[[np.ndarray], np.ndarray], int, int | None]]


def superlu_colamd(A: sp.csc_matrix):
    """SuperLU with scipy's defaults (COLAMD, partial pivoting): no inertia."""
    lu = spla.splu(A)
    return lu.solve, lu.L.nnz + lu.U.nnz, None


def superlu_symmetric(A: sp.csc_matrix):
    """SuperLU in symmetric mode, as in :mod:`annulus.engine.linalg`; fill counts ``L + U``."""
    lu = spla.splu(
        A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
    )
    return lu.solve, lu.L.nnz + lu.U.nnz, int(np.count_nonzero(lu.U.diagonal() < 0))


def cholmod_supernodal(A: sp.csc_matrix):
    """CHOLMOD supernodal ``L L^T``; fill is ``nnz(L)``."""
    factor = cholesky(A, mode="supernodal")
    return factor.solve_A, factor.L().nnz, 0


def cholmod_ldl(A: sp.csc_matrix):
    """CHOLMOD simplicial ``L D L^T``, inertia from ``D``; fill is ``nnz(L)``."""
    factor = cholesky(A, mode="simplicial")
    L, d = factor.L_D()
    return factor.solve_A, L.nnz, int(np.count_nonzero(d.diagonal() < 0))


def annulus_backend(name: str) -> Candidate:
    """The :func:`annulus.engine.linalg.factorize` backend ``name`` (fill not exposed)."""

    def candidate(A: sp.csc_matrix):
        factor = linalg.factorize(A, backend=name)
        if factor is None:
            raise RuntimeError("singular")
        return factor.solve, -1, factor.negative_pivots

    candidate.__doc__ = f"annulus.engine.linalg backend {name!r}"
    return candidate


def pardiso(mtype: int) -> Candidate:
    """PARDISO with matrix type ``mtype`` (11 general, 2 SPD, -2 symmetric indefinite).

    For the symmetric types PARDISO reads the upper triangle and reports the
    number of negative eigenvalues in ``iparm(23)``; fill is ``iparm(18)``.
    """

    def candidate(A: sp.csc_matrix):
        M = sp.csr_matrix(sp.triu(A) if mtype != 11 else A)
        solver = pypardiso.PyPardisoSolver(mtype=mtype)
        solver.factorize(M)
        negative = int(solver.get_iparm(23)) if mtype == -2 else (0 if mtype == 2 else None)

        def solve(b: np.ndarray) -> np.ndarray:
            return solver.solve(M, b)

        # pypardiso never frees MKL's factor by itself; repeated runs would exhaust memory.
        weakref.finalize(solve, solver.free_memory, True)
        return solve, int(solver.get_iparm(18)), negative

    candidate.__doc__ = f"pypardiso mtype={mtype}"
    return candidate


def direct_candidates() -> dict[str, Candidate]:
    """Direct solvers available in this environment, by table label."""
    candidates: dict[str, Candidate] = {
        "SuperLU COLAMD (scipy default)": superlu_colamd,
        "SuperLU symmetric mode": superlu_symmetric,
    }
    if cholesky is not None:
        candidates["CHOLMOD supernodal LLᵀ"] = cholmod_supernodal
        candidates["CHOLMOD simplicial LDLᵀ"] = cholmod_ldl
    for name in linalg.available_backends():
        candidates[f"annulus.engine.linalg backend={name}"] = annulus_backend(name)
    if pypardiso is not None:
        for mtype, label in ((11, "LU"), (2, "SPD LLᵀ"), (-2, "sym. indefinite LDLᵀ")):
            candidates[f"PARDISO mtype={mtype} ({label})"] = pardiso(mtype)
    return candidates


def relative_residual(A: sp.spmatrix, x: np.ndarray, b: np.ndarray) -> float:
    """``‖A x − b‖ / ‖b‖``."""
    return float(np.linalg.norm(A @ x - b) / np.linalg.norm(b))


def measure_direct(candidate: Candidate, A: sp.csc_matrix, b: np.ndarray, repeats: int) -> dict:
    """Median factorization and solve times, fill, residual and inertia of ``candidate``."""
    factor_times, solve_times = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        solve, fill, negative = candidate(A)
        factor_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        x = solve(b)
        solve_times.append(time.perf_counter() - start)
    return {
        "factor": statistics.median(factor_times),
        "solve": statistics.median(solve_times),
        "fill": fill,
        "residual": relative_residual(A, x, b),
        "negative": negative,
    }


def measure_amg(A: sp.csc_matrix, b: np.ndarray, maxiter: int) -> dict:
    """Smoothed aggregation + CG on ``D A D`` with ``D = diag(A)^(-1/2)``, tolerance 1e-10."""
    d = 1.0 / np.sqrt(A.diagonal())
    D = sp.diags(d)
    S = sp.csr_matrix(D @ A @ D)
    S = sp.csr_matrix(0.5 * (S + S.T))  # pyamg's symmetric setup assumes exact symmetry
    start = time.perf_counter()
    ml = pyamg.smoothed_aggregation_solver(S, symmetry="symmetric", max_coarse=500)
    setup = time.perf_counter() - start
    residuals: list[float] = []
    start = time.perf_counter()
    y = ml.solve(d * b, tol=AMG_TOL, accel="cg", maxiter=maxiter, residuals=residuals)
    solve = time.perf_counter() - start
    return {
        "setup": setup,
        "solve": solve,
        "iterations": len(residuals) - 1,
        "converged": residuals[-1] <= AMG_TOL * residuals[0],
        "residual": relative_residual(A, d * y, b),
        "complexity": ml.operator_complexity(),
    }


def inertia_counts(A: sp.csc_matrix, candidates: dict[str, Candidate]) -> dict[str, tuple]:
    """Negative-pivot count and factorization time of the candidates that compute inertia."""
    counts = {}
    for label, candidate in candidates.items():
        if "LDLᵀ" in label or "symmetric mode" in label or "annulus" in label:
            start = time.perf_counter()
            _, _, negative = candidate(A)
            counts[label] = (negative, time.perf_counter() - start)
    return counts


def principal_submatrix(A: sp.csc_matrix, n: int) -> sp.csc_matrix:
    """The principal submatrix on the ``n`` DOFs of smallest diagonal, where ``A`` is indefinite."""
    order = np.sort(np.argsort(A.diagonal())[:n])
    return sp.csc_matrix(A[order][:, order])


def load(folder: Path, size: str) -> tuple[sp.csc_matrix, np.ndarray, sp.csc_matrix]:
    """The SPD tangent, its right-hand side and the indefinite tangent of ``size``."""
    names = [f"tangent_{size}.npz", f"rhs_{size}.npy", f"indefinite_{size}.npz"]
    missing = [name for name in names if not (folder / name).is_file()]
    if missing:
        sys.exit(f"error: {folder} lacks {', '.join(missing)} (see this module's docstring)")
    return (
        sp.csc_matrix(sp.load_npz(folder / names[0])),
        np.load(folder / names[1]),
        sp.csc_matrix(sp.load_npz(folder / names[2])),
    )


def versions() -> str:
    """Versions of Python and of the measured packages."""
    packages = ["numpy", "scipy", "pyamg", "scikit-sparse", "pypardiso", "mkl"]
    found = []
    for package in packages:
        try:
            found.append(f"{package} {importlib.metadata.version(package)}")
        except importlib.metadata.PackageNotFoundError:
            pass
    if cholesky is not None:
        cholmod = ctypes.CDLL("libcholmod.so.3")
        version = (ctypes.c_int * 3)()
        cholmod.cholmod_version(version)
        found.append("CHOLMOD {}.{}.{}".format(*version))
    return f"Python {platform.python_version()}, " + ", ".join(found)


def main(argv: list[str] | None = None) -> None:
    """Parse arguments, measure and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder", nargs="?", type=Path, default=Path("/tmp/mats"))
    parser.add_argument("--repeats", type=int, default=3, help="runs per direct solver")
    parser.add_argument("--amg-maxiter", type=int, default=200, help="CG iteration cap")
    parser.add_argument("--submatrix", type=int, default=3000, help="size of the eigen check")
    args = parser.parse_args(argv)
    data = {size: load(args.folder, size) for size in SIZES}
    candidates = direct_candidates()
    print(f"{versions()}; default backend {linalg.DEFAULT_BACKEND!r}\n")

    print("| matrix | n | solver | factorize [s] | solve [s] | nnz(factor) | ‖Ax−b‖/‖b‖ |")
    print("|---|---|---|---|---|---|---|")
    for size, (A, b, _) in data.items():
        for label, candidate in candidates.items():
            m = measure_direct(candidate, A, b, args.repeats)
            fill = f"{m['fill'] / 1e6:.1f}M" if m["fill"] >= 0 else "—"
            print(
                f"| tangent_{size} | {A.shape[0]} | {label} | {m['factor']:.2f} | "
                f"{m['solve']:.3f} | {fill} | {m['residual']:.1e} |",
                flush=True,
            )

    if pyamg is not None:
        print(
            "\n| matrix | AMG setup [s] | CG solve [s] | iterations | converged to 1e-10 "
            "| ‖Ax−b‖/‖b‖ | operator complexity |"
        )
        print("|---|---|---|---|---|---|---|")
        for size, (A, b, _) in data.items():
            m = measure_amg(A, b, args.amg_maxiter)
            print(
                f"| tangent_{size} | {m['setup']:.2f} | {m['solve']:.1f} | {m['iterations']} | "
                f"{'yes' if m['converged'] else 'no'} | {m['residual']:.1e} | "
                f"{m['complexity']:.3f} |",
                flush=True,
            )

    print("\n| matrix | n | solver | negative pivots | factorize [s] |")
    print("|---|---|---|---|---|")
    small = principal_submatrix(data["small"][2], args.submatrix)
    eigenvalues = np.linalg.eigvalsh(small.toarray())
    cases = {f"indefinite_{size}": K for size, (_, _, K) in data.items()}
    cases[f"indefinite_small, block of {args.submatrix} smallest-diagonal DOFs"] = small
    for name, K in cases.items():
        for label, (negative, seconds) in inertia_counts(K, candidates).items():
            print(f"| {name} | {K.shape[0]} | {label} | {negative} | {seconds:.2f} |", flush=True)
    gap = np.min(np.abs(eigenvalues))
    print(
        f"| {name} | {small.shape[0]} | dense eigvalsh | {np.count_nonzero(eigenvalues < 0)} "
        f"| min abs eigenvalue {gap:.1e} |"
    )


if __name__ == "__main__":
    main()
