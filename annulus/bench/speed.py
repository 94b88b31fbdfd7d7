"""Speed targets: the representative sample at the 1 % mesh, and one Newton iteration's pieces.

A speed case runs under a resident-memory cap (:data:`SPEED_RESIDENT_MB`).
"""

from __future__ import annotations

import os
import statistics
import time

from ..scenes.scene import ONE_PERCENT_RESOLUTION
from .common import REPRESENTATIVE, isolated, scene_case

#: Resident-memory cap of a speed case (MB), the speed target's memory bound: a case that
#: exceeds it stops with MemoryError, reported, instead of drawing the machine into the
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
    from ..engine.linalg import factorize
    from ..scenes import InnerLame, Scene
    from ..solve.continuation import tangent_predictor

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
    """The speed targets: the representative sample at the 1 % mesh.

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
