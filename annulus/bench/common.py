"""What the studies share: the representative sample, process isolation, the two case runners.

Every case runs in its own process (:func:`isolated`) so that its peak memory
(``ru_maxrss``) is its own.  Timing is reported, never asserted.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import platform
import resource
import statistics
import time

import numpy as np

#: The paper's average Abaqus run: about 30 core-hours (SI, FEM simulation details).
PAPER_CORE_SECONDS = 30 * 3600.0
#: The representative sample of the paper's Fig. 5.
REPRESENTATIVE = dict(w=1.0, t=6.67e-4, imperfection="mode 25", amplitude=5.0)


def _in_child(function, kwargs: dict, queue) -> None:
    try:
        out = function(**kwargs)
    except Exception as err:  # a failed case is reported, not fatal to the bench
        out = {"error": f"{type(err).__name__}: {err}"}
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    queue.put(out)


def isolated(function, **kwargs) -> dict:
    """Run ``function(**kwargs)`` in a fresh process; its result plus ``peak_rss_mb``."""
    context = mp.get_context("fork")
    queue = context.Queue()
    process = context.Process(target=_in_child, args=(function, kwargs, queue))
    process.start()
    out = queue.get()
    process.join()
    return out


def cylinder_case(order: int, nx: int, ny: int, t: float, bending: str = "morley") -> dict:
    """One cylinder solve at nu = 0 (exact energy known)."""
    from annulus.engine.material import Material
    from validation import cylinder
    case = cylinder.CylinderCase(material=Material(nu=0.0, t=t), nx=nx, ny=ny, grading=0.0,
                        membrane_order=order, bending=bending)
    out = cylinder.run(case)
    iterations = [s.iterations for s in out.solves]
    return {"order": order, "bending": bending, "nx": nx, "ny": ny, "t": t,
            "wall_s": out.wall_s, "dofs": out.space.size,
            "rel_error": abs(out.rel_error), "newton_median": statistics.median(iterations),
            "assembly_s": sum(s.timing["assembly"] for s in out.solves),
            "solve_s": sum(s.timing["solve"] for s in out.solves)}


def scene_case(delta_max: float, report_at: float | None = None, **scene_kwargs) -> dict:
    """Follow an inner-Lamé scene; timings, iterations and the energy at ``report_at``."""
    from annulus.observe.measurements import measure
    from annulus.scenes import InnerLame, Scene

    scene = Scene(delta_max=delta_max, **scene_kwargs)
    tic = time.perf_counter()
    setup = InnerLame(scene)
    marks: dict = {}
    measure_s = [0.0]

    def on_step(step):
        # follow() keeps its own reference for the next predictor; the list of steps need not
        # keep every step's factorization alive (about 1 GB per 20 steps at 23k DOFs).
        step.solve.factor = None
        if report_at is not None and "energy" not in marks and step.load >= report_at - 1e-12:
            t0 = time.perf_counter()
            marks.update(measure(setup, step.x, step.load), at=step.load)
            measure_s[0] += time.perf_counter() - t0

    steps = setup.follow(on_step, stops=() if report_at is None else (report_at,))
    wall = time.perf_counter() - tic
    last = measure(setup, steps[-1].x, steps[-1].load)
    iterations = [s.solve.iterations for s in steps]
    assembly = sum(s.solve.timing["assembly"] for s in steps)
    solve = sum(s.solve.timing["solve"] for s in steps)
    return {
        "params": {k: v for k, v in scene.to_dict().items() if k in (
            "w", "t", "imperfection", "amplitude", "n_r", "n_theta", "sector", "delta_max")},
        "dofs": setup.space.size, "steps": len(steps), "wall_s": wall,
        "newton_median": statistics.median(iterations), "newton_max": max(iterations),
        "cutbacks": sum(s.cutbacks for s in steps), "snaps": sum(s.snap for s in steps),
        "all_stable": all(s.stable for s in steps),
        "split_s": {"assembly": assembly, "solve": solve, "measure": measure_s[0],
                    "other": wall - assembly - solve - measure_s[0]},
        "energy_outer_at": (marks["energy"]["bending_outer"] + marks["energy"]["stretching_outer"])
        if marks else None,
        "final": {"delta": steps[-1].load, "m": last["m"], "alpha_in": last["alpha_in"],
                  "alpha_out": last["alpha_out"], "energy": last["energy"],
                  "model": {k: (last["model"] or {}).get(k) for k in (
                      "alpha_in", "alpha_in_fvk", "alpha_out", "U_bend")}},
    }



def machine() -> dict:
    """Platform, Python, cores, numpy and the default linear solver of this machine."""
    return {"platform": platform.platform(), "python": platform.python_version(),
            "cores": os.cpu_count(), "numpy": np.__version__,
            "linear_solver": __import__("annulus.engine.linalg", fromlist=["x"]).DEFAULT_BACKEND}



#: The paper's grid (SI, FEM simulation details).
THICKNESSES = (2.67e-3, 1.33e-3, 6.67e-4, 2.67e-4, 1.33e-4)
WIDTHS = (0.2, 0.33, 0.67, 1.0, 1.67)
