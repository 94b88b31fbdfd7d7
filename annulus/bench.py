"""``annulus bench``: run time against error, and the stress matrix of issue 6.

Every case runs in its own process so that its peak memory (``ru_maxrss``) is its
own.  The report (``bench/report.md``, ``bench/report.json`` and plots) gives wall
time, Newton iterations per accepted step, the time split and peak memory, on this
machine, with fixed seeds.  Timing is reported, never asserted.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import platform
import resource
import statistics
import time
from pathlib import Path

import numpy as np

from .scenes.scene import ONE_PERCENT_RESOLUTION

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
    from validation.cylinder import CylinderCase, run

    case = CylinderCase(material=Material(nu=0.0, t=t), nx=nx, ny=ny, grading=0.0,
                        membrane_order=order, bending=bending)
    out = run(case)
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


def _machine() -> dict:
    return {"platform": platform.platform(), "python": platform.python_version(),
            "cores": os.cpu_count(), "numpy": np.__version__,
            "linear_solver": __import__("annulus.engine.linalg", fromlist=["x"]).DEFAULT_BACKEND}


def run_bench(out: Path, quick: bool) -> dict:
    """Run every case and write ``report.json``, ``report.md`` and the plots into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    report: dict = {"machine": _machine(), "quick": quick}
    meshes = [(4, 2), (8, 4), (16, 8)] if quick else [(4, 2), (8, 4), (16, 8), (32, 16)]
    report["cylinder"] = [isolated(cylinder_case, order=o, nx=nx, ny=ny, t=t)
                          for t in ((1e-3,) if quick else (1e-3, 1e-4))
                          for o in (2, 3) for nx, ny in meshes]
    # Multiples of 4, so that the outer region r - 1 >= w/4 is a union of element rows.
    resolutions = [8, 12, 16, 24] if quick else [8, 12, 16, 24, 32, 48]
    report_at = 0.1 if quick else 0.2
    sector = [isolated(scene_case, delta_max=report_at if quick else 0.267, report_at=report_at,
                       n_r=n, n_theta=25 * n, sector=1, **REPRESENTATIVE) for n in resolutions]
    reference = sector[-1].get("energy_outer_at")
    for case, n in zip(sector, resolutions, strict=True):
        case["elements_per_wavelength"] = n
        if reference and case.get("energy_outer_at") and case is not sector[-1]:
            case["energy_error"] = abs(case["energy_outer_at"] - reference) / reference
    report["representative_sector"] = {"report_at": report_at, "cases": sector}
    accurate = [c for c in sector[:-1] if c.get("energy_error", 1.0) <= 0.01]
    report["one_percent_resolution"] = accurate[0]["elements_per_wavelength"] if accurate else None
    report["speed"] = speed_report(quick)
    if not quick:
        report["representative_full"] = isolated(
            scene_case, delta_max=0.267, n_r=16, n_theta=400, **REPRESENTATIVE)
        report["thin_wide_sector"] = isolated(
            scene_case, delta_max=0.267, w=1.67, t=1.33e-4, imperfection="mode 35",
            amplitude=5.0, n_r=30, n_theta=35 * 20, sector=1)
    report["wall_s"] = time.perf_counter() - tic
    (out / "report.json").write_text(json.dumps(report, indent=1, default=float))
    (out / "report.md").write_text(markdown(report))
    _plots(report, out)
    return report


def markdown(report: dict) -> str:
    """The report as Markdown tables."""
    m = report["machine"]
    lines = [f"# annulus bench{' --quick' if report['quick'] else ''}", "",
             f"Machine: {m['platform']}, {m['cores']} cores, Python {m['python']}, numpy "
             f"{m['numpy']}, linear solver `{m['linear_solver']}`. Total {report['wall_s']:.0f} s.",
             "", "## (a) Cylinder rolling, nu = 0: energy error against wall time", "",
             "| t | order | mesh | rel. error | wall s | Newton median | peak MB |",
             "|---|---|---|---|---|---|---|"]
    for c in report["cylinder"]:
        lines.append(f"| {c['t']:g} | P{c['order']} | {c['nx']}x{c['ny']} | {c['rel_error']:.2e} "
                     f"| {c['wall_s']:.2f} | {c['newton_median']:g} | {c['peak_rss_mb']:.0f} |")
    sector = report["representative_sector"]
    lines += ["", f"## (b) Representative sample (w = 1, t = 6.67e-4, m = 25) as a one-wavelength "
              f"sector; outer-region energy at Delta = {sector['report_at']}", "",
              "| elements/wavelength = n_r | DOFs | steps | wall s | Newton median/max | "
              "assembly / solve / measure / other s | energy error | peak MB |",
              "|---|---|---|---|---|---|---|---|"]
    for c in sector["cases"]:
        if "error" in c:
            lines.append(f"| {c.get('elements_per_wavelength')} | failed: {c['error']} |")
            continue
        split = " / ".join(f"{c['split_s'][k]:.1f}" for k in ("assembly", "solve", "measure",
                                                               "other"))
        err = c.get("energy_error")
        lines.append(f"| {c['elements_per_wavelength']} | {c['dofs']} | {c['steps']} | "
                     f"{c['wall_s']:.1f} | {c['newton_median']:g}/{c['newton_max']} | {split} | "
                     f"{'reference' if err is None else f'{err:.2e}'} | {c['peak_rss_mb']:.0f} |")
    lines += ["", f"Coarsest resolution within 1 % of the finest: "
              f"{report['one_percent_resolution']} elements per wavelength.", ""]
    for key, title in (("representative_full", "Representative sample, full annulus"),
                       ("thin_wide_sector", "Thinnest, widest sheet (t = 1.33e-4, w = 1.67), "
                                            "m = 35 sector")):
        c = report.get(key)
        if not c:
            continue
        if "error" in c:
            lines += [f"## {title}", "", f"failed: {c['error']}", ""]
            continue
        ratio = PAPER_CORE_SECONDS / (c["wall_s"] * m["cores"])
        lines += [f"## {title}", "", f"{c['dofs']} DOFs, {c['steps']} steps, wall "
                  f"{c['wall_s']:.0f} s, Newton median {c['newton_median']:g}, peak "
                  f"{c['peak_rss_mb']:.0f} MB; paper's average Abaqus run / this run "
                  f"(core-seconds, counting {m['cores']} cores) = {ratio:.0f}. Final: "
                  f"{json.dumps(c['final'], default=float)}", ""]
    lines += speed_markdown(report.get("speed"))
    return "\n".join(lines) + "\n"


def _plots(report: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for t in sorted({c["t"] for c in report["cylinder"]}):
        for order in (2, 3):
            sel = [c for c in report["cylinder"] if c["t"] == t and c["order"] == order]
            left.loglog([c["wall_s"] for c in sel], [max(c["rel_error"], 1e-16) for c in sel],
                        "o-", label=f"P{order}, t={t:g}")
    left.set_xlabel("wall time (s)")
    left.set_ylabel("relative energy error")
    left.set_title("cylinder, nu = 0")
    left.legend(fontsize=8)
    cases = [c for c in report["representative_sector"]["cases"] if c.get("energy_error")]
    right.loglog([c["wall_s"] for c in cases], [c["energy_error"] for c in cases], "s-")
    for c in cases:
        right.annotate(str(c["elements_per_wavelength"]), (c["wall_s"], c["energy_error"]))
    right.axhline(0.01, color="k", ls=":", lw=0.8)
    right.set_xlabel("wall time (s)")
    right.set_ylabel("outer-energy error vs finest")
    right.set_title("representative sample, sector")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "work_precision.png", dpi=120)
    plt.close(fig)


#: The paper's grid (SI, FEM simulation details).
THICKNESSES = (2.67e-3, 1.33e-3, 6.67e-4, 2.67e-4, 1.33e-4)
WIDTHS = (0.2, 0.33, 0.67, 1.0, 1.67)


def stress_mode(t: float) -> int:
    """Wavenumber of a stress run: the paper's range 7..35, log-interpolated in ``t``.

    ``m = 7 (2.67e-3 / t)^(ln 5 / ln 20)`` maps the thickest sheet to 7 and the thinnest
    (20 times thinner) to 35.  A short full-annulus run per (t, w) would pick m for each
    sheet, but its m depends on the imperfection (docs/observables.md), so a fixed rule
    makes the matrix reproducible.
    """
    return int(round(7 * (2.67e-3 / t) ** (np.log(5) / np.log(20))))


def stress_case(label: str, **kwargs) -> dict:
    """One stress run with its checks: completes, converged and stable, finite, monotone."""
    from annulus.observe.measurements import measure
    from annulus.scenes import InnerLame, Scene
    from annulus.solve.continuation import PathFailure

    tic = time.perf_counter()
    scene = Scene(**kwargs)
    setup = InnerLame(scene)
    try:
        steps = setup.follow()
        failure = ""
    except PathFailure as err:
        steps, failure = err.steps, str(err)
    wall = time.perf_counter() - tic
    row = {"label": label, "params": kwargs, "wall_s": wall, "steps": len(steps),
           "failure": failure}
    if not steps:
        row["checks"] = {"completes": False}
        return row
    last = measure(setup, steps[-1].x, steps[-1].load)
    energies = np.array([s.solve.energy for s in steps])
    snaps = np.array([s.snap for s in steps])
    drops = np.flatnonzero(np.diff(energies) < -1e-9 * np.abs(energies[1:]))
    outer = last["energy"]["bending_outer"] + last["energy"]["stretching_outer"]
    row.update({
        "cutbacks": sum(s.cutbacks for s in steps), "snaps": int(snaps.sum()),
        "negative_curvature_steps": sum(s.solve.negative_curvature_steps for s in steps),
        "newton_total": sum(s.solve.iterations for s in steps),
        "newton_median": statistics.median(s.solve.iterations for s in steps),
        "newton_max": max(s.solve.iterations for s in steps),
        "factorizations": sum(s.factorizations for s in steps),
        "m": last["m"], "energy": float(energies[-1]),
        "stretching_share_outer": last["energy"]["stretching_outer"] / outer,
        "alpha_in": last["alpha_in"], "alpha_out": last["alpha_out"],
        "model": {k: (last["model"] or {}).get(k) for k in ("alpha_in_fvk", "alpha_out")},
        "checks": {
            "completes": not failure and abs(steps[-1].load - scene.delta_max) < 1e-12,
            "converged_and_stable": all(s.stable for s in steps),
            "snaps_lower_the_energy": all(s.energy_before > s.solve.energy
                                          for s in steps if s.snap),
            "finite": bool(np.all([np.all(np.isfinite(s.x)) for s in steps])),
            "monotone_except_snaps": bool(np.all(snaps[drops + 1])),
        },
    })
    return row


def stress_runs(quick: bool) -> list[tuple[str, dict]]:
    """The stress matrix: the paper's (t, w) grid as sectors, plus edge cases."""
    runs = []
    grid_t = THICKNESSES[::2] if quick else THICKNESSES
    grid_w = WIDTHS[::2] if quick else WIDTHS
    for t in grid_t:
        m = stress_mode(t)
        for w in grid_w:
            n_r = max(6, int(round(12 * w / (2 * np.pi / m))) // 2)
            runs.append((f"grid t={t:g} w={w:g} m={m}", dict(
                w=w, t=t, imperfection=f"mode {m}", amplitude=5.0, n_r=min(n_r, 24),
                n_theta=12 * m, sector=1, delta_max=0.267)))
    base = dict(w=1.0, t=6.67e-4, imperfection="mode 25", sector=1, n_theta=25 * 12, n_r=12)
    runs.append(("coarse mesh (6 per wavelength)", {**base, "n_theta": 150, "n_r": 6,
                                                    "delta_max": 0.267}))
    runs.append(("delta_max = 0.4", {**base, "delta_max": 0.4}))
    for amplitude in (1e-3, 1e-1, 1.0):
        runs.append((f"amplitude {amplitude:g} t", {**base, "amplitude": amplitude,
                                                     "delta_max": 0.1}))
    for seed in (0, 1, 2):
        runs.append((f"random seed {seed}", dict(w=0.5, t=2.67e-3, imperfection="random",
                                                 mode_band=(6, 14), amplitude=5.0, seed=seed,
                                                 n_r=6, n_theta=120, delta_max=0.1)))
    return runs[:4] + runs[-6:-3] if quick else runs


def run_stress(out: Path, quick: bool) -> list[dict]:
    """Run the stress matrix; write ``stress.md``, ``stress.json`` and the thin-limit plot."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [isolated(stress_case, label=label, **kwargs) for label, kwargs in stress_runs(quick)]
    # At 12 elements per wavelength the thinnest sheets lock (docs/robustness.md); the trend
    # is measured at the 1 % resolution.
    thin = [isolated(stress_case, label=f"thin limit t={t:g}", w=1.0, t=t,
                     imperfection="mode 25", amplitude=5.0, sector=1,
                     elements_per_wavelength=ONE_PERCENT_RESOLUTION, delta_max=0.2)
            for t in (THICKNESSES[1:4] if quick else THICKNESSES)]
    (out / "stress.json").write_text(json.dumps({"runs": rows, "thin_limit": thin}, indent=1,
                                                default=float))
    (out / "stress.md").write_text(stress_markdown(rows, thin))
    _thin_plot(thin, out / "thin_limit.png")
    return rows


def stress_markdown(rows: list[dict], thin: list[dict]) -> str:
    """The stress report: one row per run, its checks, and the failures."""
    lines = ["# annulus bench --stress", "", f"Machine: {_machine()['platform']}.", "",
             "| run | steps | cutbacks | snaps | Newton (median, max) | factorizations | wall s | "
             "m | energy J | stretching share (outer) | alpha_in (FvK model) | "
             "alpha_out (model) | checks |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    failures = []
    for r in rows + thin:
        checks = r.get("checks", {})
        ok = bool(checks) and all(checks.values())
        if not ok:
            failures.append(r)
        if "error" in r or "m" not in r:
            lines.append(f"| {r.get('label')} | {r.get('steps', 0)} | | | | | "
                         f"{r.get('wall_s', 0):.0f} | | | | | | FAIL: "
                         f"{r.get('error') or r.get('failure')} |")
            continue
        model = r["model"]
        fmt = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
        lines.append(
            f"| {r['label']} | {r['steps']} | {r['cutbacks']} | {r['snaps']} | "
            f"{r['newton_total']} ({r['newton_median']:g}, {r['newton_max']}) | "
            f"{r['factorizations']} | {r['wall_s']:.0f} | {r['m']} | "
            f"{r['energy']:.3e} | {r['stretching_share_outer']:.2e} | {r['alpha_in']:.3f} "
            f"({fmt(model['alpha_in_fvk'])}) | {r['alpha_out']:.3f} ({fmt(model['alpha_out'])}) "
            f"| {'pass' if ok else 'FAIL ' + str(checks)} |")
    ok = [r for r in rows + thin if "factorizations" in r]
    lines += ["", f"Failures: {len(failures)}. Factorizations in total: "
              f"{sum(r['factorizations'] for r in ok)} over {sum(r['steps'] for r in ok)} steps."]
    for r in failures:
        lines.append(f"- {r.get('label')}: {r.get('error') or r.get('failure') or r.get('checks')}")
    return "\n".join(lines) + "\n"


def _thin_plot(thin: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in thin if "stretching_share_outer" in r]
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.loglog([r["params"]["t"] for r in ok], [r["stretching_share_outer"] for r in ok], "o-")
    ax.set_xlabel("thickness t (m)")
    ax.set_ylabel("stretching share of outer-region energy")
    ax.set_title(f"w = 1, m = 25, Delta = 0.2, {ONE_PERCENT_RESOLUTION} per wavelength")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


#: Resident-memory cap of a speed case (MB), the target of issue 13: a case that exceeds
#: it stops with MemoryError, reported, instead of drawing the machine into the
#: out-of-memory killer.  (An address-space limit would not do: SuperLU reserves far
#: more virtual memory than it touches.)
SPEED_RESIDENT_MB = 8192.0


def _rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def _capped(function, limit_mb: float = SPEED_RESIDENT_MB, **kwargs) -> dict:
    """``function(**kwargs)``, stopped with MemoryError once the resident memory exceeds
    ``limit_mb`` (checked every 0.2 s; it takes effect when the running C call returns)."""
    import _thread
    import signal
    import threading

    done, exceeded = threading.Event(), []

    def watch() -> None:
        while not done.wait(0.2):
            if _rss_mb() > limit_mb:
                exceeded.append(_rss_mb())
                _thread.interrupt_main()
                return

    # interrupt_main raises KeyboardInterrupt only through Python's own SIGINT handler.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    threading.Thread(target=watch, daemon=True).start()
    try:
        return function(**kwargs)
    except KeyboardInterrupt:
        if not exceeded:
            raise
        raise MemoryError(f"resident memory {exceeded[0]:.0f} MB above the cap of "
                          f"{limit_mb:.0f} MB") from None
    finally:
        done.set()
        signal.signal(signal.SIGINT, previous)


def newton_phases_case(n_r: int, n_theta: int, delta: float = 1e-4, repeats: int = 3) -> dict:
    """:func:`newton_phases` under the resident-memory cap."""
    return _capped(newton_phases, n_r=n_r, n_theta=n_theta, delta=delta, repeats=repeats)


def newton_phases(n_r: int, n_theta: int, delta: float, repeats: int) -> dict:
    """Cost of the pieces of one Newton iteration on the full representative annulus.

    At the tangent-predicted state of the first load step (``delta``), each piece the
    minimizer and the predictor repeat per iteration is timed ``repeats`` times (wall
    and CPU seconds, the median), with the resident memory after it.  The membrane
    factorization of ``relax`` is cached by the problem: its first call is reported
    apart.
    """
    from .engine.linalg import factorize
    from .scenes import InnerLame, Scene
    from .solve.continuation import tangent_predictor

    tic = time.perf_counter()
    setup = InnerLame(Scene(n_r=n_r, n_theta=n_theta, **REPRESENTATIVE))
    problem = setup.problem
    setup_s = time.perf_counter() - tic
    old, new = setup.constraint(0.0), setup.constraint(delta)
    tic = time.perf_counter()
    problem.relax(setup.reference_state(), new)
    first_relax_s = time.perf_counter() - tic
    x = tangent_predictor(problem, setup.reference_state(), old, new)
    R, K = problem.linearize(x)
    A = new.reduce_matrix(K)
    factor = factorize(A)
    r = new.reduce(R)
    phases = {
        "linearize": lambda: problem.linearize(x),
        "reduce": lambda: (new.reduce(R), new.reduce_matrix(K)),
        "factorize": lambda: factorize(A),
        "solve": lambda: factor.solve(-r),
        "relax": lambda: problem.relax(x, new),
        "energy": lambda: problem.energy(x),
    }
    out: dict = {"n_r": n_r, "n_theta": n_theta, "dofs": setup.space.size,
                 "reduced": int(A.shape[0]), "negative_pivots": factor.negative_pivots,
                 "setup_s": setup_s, "first_relax_s": first_relax_s, "phases": {}}
    for name, phase in phases.items():
        wall, cpu = [], []
        for _ in range(repeats):
            w0, c0 = time.perf_counter(), time.process_time()
            phase()
            wall.append(time.perf_counter() - w0)
            cpu.append(time.process_time() - c0)
        out["phases"][name] = {"wall_s": statistics.median(wall), "cpu_s": statistics.median(cpu),
                               "rss_mb": _rss_mb()}
    out["load"] = os.getloadavg()
    return out


def speed_case(**kwargs) -> dict:
    """:func:`scene_case` under the resident-memory cap, with the machine load at the end."""
    out = _capped(scene_case, **kwargs)
    out["load"] = os.getloadavg()
    return out


def speed_report(quick: bool) -> dict:
    """Issue 13's speed targets: the representative sample at the 1 % mesh.

    The one-wavelength sector from Delta = 0 to 0.267 (target < 15 s) always; the
    full annulus (n_theta = 600, n_r = 24; target < 10 min, < 8 GiB) and its
    per-iteration costs only in the full bench (``--quick``: the costs on a small mesh).
    """
    n = ONE_PERCENT_RESOLUTION
    report = {
        "sector": isolated(speed_case, delta_max=0.267, n_r=n, n_theta=25 * n, sector=1,
                           **REPRESENTATIVE),
        "phases": isolated(newton_phases_case, n_r=8 if quick else n,
                           n_theta=200 if quick else 25 * n),
    }
    if not quick:
        report["full"] = isolated(speed_case, delta_max=0.267, n_r=n, n_theta=25 * n,
                                  **REPRESENTATIVE)
    return report


def speed_markdown(speed: dict | None) -> list[str]:
    """The speed section of the report."""
    if not speed:
        return []
    lines = ["## Speed targets: representative sample at the 1 % mesh", "",
             "| case | DOFs | steps | wall s | Newton median/max | assembly / solve / measure / "
             "other s | peak MB | load (1, 5, 15 min) |", "|---|---|---|---|---|---|---|---|"]
    for key, label in (("sector", "one-wavelength sector (target < 15 s)"),
                       ("full", "full annulus (target < 600 s, < 8192 MB)")):
        c = speed.get(key)
        if c is None:
            continue
        if "error" in c:
            lines.append(f"| {label} | failed: {c['error']} (peak {c['peak_rss_mb']:.0f} MB) |")
            continue
        split = " / ".join(f"{c['split_s'][k]:.1f}" for k in ("assembly", "solve", "measure",
                                                               "other"))
        load = ", ".join(f"{v:.1f}" for v in c["load"])
        lines.append(f"| {label} | {c['dofs']} | {c['steps']} | {c['wall_s']:.1f} | "
                     f"{c['newton_median']:g}/{c['newton_max']} | {split} | "
                     f"{c['peak_rss_mb']:.0f} | {load} |")
    c = speed.get("phases")
    if c and "error" not in c:
        load = ", ".join(f"{v:.1f}" for v in c["load"])
        lines += ["", f"Pieces of one Newton iteration, full annulus {c['n_theta']} x {c['n_r']} "
                  f"({c['dofs']} DOFs, {c['reduced']} reduced), at the first load step; medians "
                  f"of 3; setup {c['setup_s']:.1f} s, first relax (membrane factorization) "
                  f"{c['first_relax_s']:.1f} s; load {load}:", "",
                  "| piece | wall s | CPU s | resident MB after |", "|---|---|---|---|"]
        for name, v in c["phases"].items():
            lines.append(f"| {name} | {v['wall_s']:.3f} | {v['cpu_s']:.3f} | {v['rss_mb']:.0f} |")
    elif c:
        lines += ["", f"Newton pieces failed: {c['error']}"]
    return lines + [""]


# --- The element study (issue 12, docs/elements.md) ---------------------------------------

#: (bending element, membrane order) pairs of the element study.  Argyris is left out of the
#: scene cases: the cyclic ties of a sector know Morley and DKT DOFs only.
ELEMENT_PAIRS = (("morley", 3), ("dkt", 2), ("dkt", 3))
#: The common reference of the representative-sample errors: the finest run of this pair.
ELEMENT_REFERENCE = ("dkt", 3)


def element_cases(quick: bool) -> list[dict]:
    """Every case of the element study, as ``(kind, parameters)`` dictionaries."""
    cases = []
    meshes = [(4, 2), (8, 4), (16, 8)] if quick else [(4, 2), (8, 4), (16, 8), (32, 16)]
    cylinder_pairs = ELEMENT_PAIRS + (("argyris", 3),)
    for t in (1e-3,) if quick else (1e-3, 1e-4):
        for bending, order in cylinder_pairs:
            for nx, ny in meshes[:3] if bending == "argyris" else meshes:
                cases.append({"kind": "cylinder", "bending": bending, "order": order,
                              "nx": nx, "ny": ny, "t": t})
    resolutions = [6, 8, 12] if quick else [8, 12, 16, 24, 32]
    reference = 16 if quick else 48
    delta = 0.05 if quick else 0.2
    for bending, order in ELEMENT_PAIRS:
        for n in resolutions + ([reference] if (bending, order) == ELEMENT_REFERENCE else []):
            cases.append({"kind": "sample", "bending": bending, "order": order, "n": n,
                          "t": REPRESENTATIVE["t"], "delta": delta})
    thin_t = THICKNESSES[::2] if quick else THICKNESSES
    for t in thin_t:
        if t == REPRESENTATIVE["t"]:
            continue  # the sample cases are this thickness' thin-limit runs
        for bending, order in ELEMENT_PAIRS:
            for n in (6, 8) if quick else (12, 24):
                cases.append({"kind": "sample", "bending": bending, "order": order, "n": n,
                              "t": t, "delta": delta})
    return cases


def element_case(case: dict) -> dict:
    """Run one case of :func:`element_cases` (in this process); its record."""
    if case["kind"] == "cylinder":
        return {**case, **cylinder_case(case["order"], case["nx"], case["ny"], case["t"],
                                        case["bending"])}
    out = scene_case(delta_max=case["delta"], report_at=case["delta"],
                     **{**REPRESENTATIVE, "t": case["t"]}, n_r=case["n"],
                     n_theta=25 * case["n"], sector=1, bending=case["bending"],
                     membrane_order=case["order"])
    energy = out["final"]["energy"]
    outer = energy["bending_outer"] + energy["stretching_outer"]
    return {**case, **out, "stretching_share_outer": energy["stretching_outer"] / outer}


def run_elements(out: Path, quick: bool) -> dict:
    """Run the element study; write ``elements.json``, ``elements.md`` and plots into ``out``.

    Each finished case is appended to ``out/elements.jsonl`` and reused when the study is
    run again into the same folder, so an interrupted study continues where it stopped.
    """
    out.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    log = out / "elements.jsonl"
    done = [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []

    def key(case):
        return tuple(sorted((k, v) for k, v in case.items() if k in (
            "kind", "bending", "order", "nx", "ny", "n", "t", "delta")))

    finished = {key(c): c for c in done}
    rows = []
    for case in element_cases(quick):
        if key(case) not in finished:
            record = isolated(element_case, case=case)
            record = {**case, **record}
            with log.open("a") as f:
                f.write(json.dumps(record, default=float) + "\n")
            finished[key(case)] = record
        rows.append(finished[key(case)])
    report = {"machine": _machine(), "quick": quick, "rows": rows,
              "load_average": os.getloadavg(), "wall_s": time.perf_counter() - tic}
    _element_errors(report)
    (out / "elements.json").write_text(json.dumps(report, indent=1, default=float))
    (out / "elements.md").write_text(elements_markdown(report))
    _element_plots(report, out)
    return report


def _element_errors(report: dict) -> None:
    """Outer-energy error of every representative-sample case against the common reference."""
    sample_t = REPRESENTATIVE["t"]
    samples = [r for r in report["rows"] if r["kind"] == "sample" and r["t"] == sample_t
               and "error" not in r]
    ref = [r for r in samples if (r["bending"], r["order"]) == ELEMENT_REFERENCE]
    if not ref:
        return
    finest = max(ref, key=lambda r: r["n"])
    report["reference"] = {"bending": finest["bending"], "order": finest["order"],
                           "n": finest["n"], "energy_outer": finest["energy_outer_at"]}
    for r in samples:
        if r is not finest:
            r["energy_error"] = abs(r["energy_outer_at"] / finest["energy_outer_at"] - 1.0)
    report["one_percent"] = {}
    for bending, order in ELEMENT_PAIRS:
        ok = sorted((r for r in samples if (r["bending"], r["order"]) == (bending, order)
                     and r.get("energy_error", 1.0) <= 0.01), key=lambda r: r["wall_s"])
        report["one_percent"][f"{bending}+P{order}"] = (
            {"n": ok[0]["n"], "dofs": ok[0]["dofs"], "wall_s": ok[0]["wall_s"]} if ok else None)


def elements_markdown(report: dict) -> str:
    """The element study as Markdown tables."""
    m = report["machine"]
    load = ", ".join(f"{v:.1f}" for v in report["load_average"])
    lines = [f"# annulus bench --elements{' --quick' if report['quick'] else ''}", "",
             f"Machine: {m['platform']}, {m['cores']} cores, numpy {m['numpy']}, linear solver "
             f"`{m['linear_solver']}`; load average at the end {load}.", "",
             "## Cylinder rolling, nu = 0", "",
             "| t | element | mesh | DOFs | rel. error | wall s |", "|---|---|---|---|---|---|"]
    for r in report["rows"]:
        if r["kind"] != "cylinder":
            continue
        if "error" in r:
            lines.append(f"| {r['t']:g} | {r['bending']}+P{r['order']} | {r['nx']}x{r['ny']} "
                         f"| failed: {r['error']} | | |")
            continue
        lines.append(f"| {r['t']:g} | {r['bending']}+P{r['order']} | {r['nx']}x{r['ny']} | "
                     f"{int(r['dofs'])} | {r['rel_error']:.2e} | {r['wall_s']:.2f} |")
    ref = report.get("reference", {})
    lines += ["", "## Representative sample (w = 1, m = 25, one-wavelength sector), Delta = "
              f"{report['rows'][-1].get('delta', '')}", "",
              f"Reference: {ref.get('bending')}+P{ref.get('order')} at {ref.get('n')} elements "
              "per wavelength.", "",
              "| t | element | n | DOFs | steps | wall s | outer energy (J) | error | "
              "outer stretching share |", "|---|---|---|---|---|---|---|---|---|"]
    for r in report["rows"]:
        if r["kind"] != "sample":
            continue
        label = f"| {r['t']:g} | {r['bending']}+P{r['order']} | {r['n']} |"
        if "error" in r:
            lines.append(f"{label} failed: {r['error']} | | | | | |")
            continue
        err = r.get("energy_error")
        err_text = "" if r["t"] != REPRESENTATIVE["t"] else (
            "reference" if err is None else f"{err:.2e}")
        lines.append(f"{label} {int(r['dofs'])} | {r['steps']} | {r['wall_s']:.1f} | "
                     f"{r['energy_outer_at']:.5e} | {err_text} | "
                     f"{100 * r['stretching_share_outer']:.2f} % |")
    lines += ["", "Fastest run within 1 % of the reference, per element: "
              f"{json.dumps(report.get('one_percent'), default=float)}."]
    return "\n".join(lines) + "\n"


def _element_plots(report: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    rows = [r for r in report["rows"] if "error" not in r]
    for bending, order in ELEMENT_PAIRS:
        sel = [r for r in rows if r["kind"] == "sample" and r.get("energy_error")
               and (r["bending"], r["order"]) == (bending, order)]
        left.loglog([r["wall_s"] for r in sel], [r["energy_error"] for r in sel], "o-",
                    label=f"{bending}+P{order}")
        for r in sel:
            left.annotate(str(r["n"]), (r["wall_s"], r["energy_error"]), fontsize=7)
        for n, style in ((12, "--"), (24, "-")):
            thin = sorted((r for r in rows if r["kind"] == "sample" and r["n"] == n
                           and (r["bending"], r["order"]) == (bending, order)),
                          key=lambda r: r["t"])
            if thin:
                right.loglog([r["t"] for r in thin],
                             [r["stretching_share_outer"] for r in thin], style, marker="o",
                             label=f"{bending}+P{order}, {n}/wavelength")
    left.axhline(0.01, color="k", ls=":", lw=0.8)
    left.set_xlabel("wall time (s)")
    left.set_ylabel("outer-region energy error")
    left.set_title("representative sample, Delta = 0.2")
    right.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    right.set_xlabel("thickness t")
    right.set_ylabel("outer stretching share")
    right.set_title("thin limit, w = 1, m = 25, Delta = 0.2")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "elements.png", dpi=120)
    plt.close(fig)
