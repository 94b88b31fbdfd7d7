"""The cost of exact kinematics against FvK (``annulus bench --exact``, docs/performance.md).

One Newton iteration of the exact sector and of the FvK sector at (nearly) equal reduced
unknowns, measured the same way in one process: CPU seconds of a whole short path of the
representative sample (predictors, minimizer, relaxations, inexact and factorized
iterations) over its Newton iterations (:func:`validation.exact_cost.path_ratio`).
"""

from __future__ import annotations

import json
from pathlib import Path

from validation.exact_cost import path_ratio

from .common import machine

#: (elements per wavelength of the exact sector, Delta at the end of the path): the
#: representative sector at the 1 % mesh, and a small one for ``--quick``.
EXACT_CASES = {False: (24, 0.001), True: (6, 0.002)}


def exact_markdown(report: dict) -> str:
    """The report's table: per kinematics the mesh, unknowns, path and CPU per iteration."""
    host = ", ".join(f"{key} {value}" for key, value in report["machine"].items())
    lines = [f"Machine: {host}.", "",
             "| kinematics | elements per wavelength | unknowns | steps | Newton iterations | "
             "factorizations | CG iterations | CPU s | CPU s per iteration |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name in ("exact", "fvk"):
        r = report[name]
        lines.append(f"| {name} | {r['elements_per_wavelength']} | {r['unknowns']} | "
                     f"{r['steps']} | {r['iterations']} | {r['factorizations']} | "
                     f"{r['krylov_iterations']} | {r['cpu']:.1f} | {r['per_iteration']:.3f} |")
    lines += ["", f"Exact over FvK per Newton iteration: **{report['ratio']:.2f}**."]
    return "\n".join(lines) + "\n"


def run_exact(out: Path, quick: bool = False) -> dict:
    """Measure :func:`~validation.exact_cost.path_ratio` and write ``exact.md``, ``exact.json``."""
    n, delta_max = EXACT_CASES[quick]
    report = {"machine": machine(), **path_ratio(n, delta_max)}
    out.mkdir(parents=True, exist_ok=True)
    (out / "exact.json").write_text(json.dumps(report, indent=2))
    (out / "exact.md").write_text(exact_markdown(report))
    return report
