"""Is the dynamic protocol's final wavenumber converged?  Mesh, seed and time step.

A quoted m of ``--protocol dynamic`` must be converged in time step, mesh and seed.  Each
case is one ``annulus run`` of the medium scene of docs/wavenumber_study.md (w = 0.5,
t = 5e-3, T = 2 s, c = 5 1/s, Delta_max = 0.1, ``random``
imperfection band 2-30 at 0.01 t, backward Euler) on one mesh, seed and step rule:

- ``n192_seed{0,1,2}``: 8 x 192, the default adaptive steps;
- ``n384_seed{0,1,2}``: 16 x 384 (twice the resolution both ways), default steps;
- ``n192_seed0_half``: 8 x 192 with every step at most ``HALF_STEP`` = 3.125 ms, half the
  6.25 ms at which the default steps settle through the onset and the coarsening (they
  range over 3.125-100 ms; the table gives each run's range);
- ``n192_seed0_tol{0.04,0.02,0.01}``: 8 x 192, seed 0, the average-acceleration scheme
  (second order, no numerical damping; the physical c = 5 1/s stays) with the
  error-controlled step at ``step_tolerance`` = 0.04, 0.02, 0.01 (docs/dynamics.md).
- ``n192_seed{1,2}_tol0.04``: the same at the loosest tolerance with seeds 1 and 2, the
  seed spread at a converged time step;
- ``n384_seed0_tol0.04``: 16 x 384 at the loosest tolerance, the mesh at a converged
  time step.

For each case the table has the final m (sign changes of w on the outer rim, and the
dominant Fourier mode of w - w0 there), the elastic energy, the largest K/E after the
onset, the steps, factorizations and Newton iterations, and the CPU seconds of the run
(``time.process_time`` of this process).

Run: ``python -m validation.wavenumber_convergence [--out DIR] [--only CASE ...]
[--no-run] [--quick] [--compare DELTA]``. Writes ``DIR/convergence.json``,
``DIR/convergence.csv`` and ``DIR/convergence.png`` (final m per case, and the Fourier m
of w - w0 against Delta); each case's run folder is ``DIR/CASE``, and a complete run
there with the same scene is read instead of rerun (so the study can be continued, or a
case run separately with ``annulus run``). A case not run (``--only``, ``--no-run``)
whose folder holds an interrupted or failed run of its scene enters the table as a
partial row (its ``status`` and ``delta_reached``; no part of the seed spread). Each row
also has the m at the common contraction ``compare`` (0.075, or ``--compare``), so
partial runs that got past it compare too.
``--quick`` runs a small version (2 x 32 and 3 x 48, T = 0.3 s,
Delta_max = 0.02, seeds 0 and 1, tolerances 0.1 and 0.05) in seconds; its numbers mean
nothing about the sheet.
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import sys
import time
from pathlib import Path

from annulus.observe.validity import kinetic_summary
from annulus.scenes.scene import Scene, load_scene
from annulus.simulation import load_checkpoint, run_scene

#: The medium scene of docs/wavenumber_study.md (cheap enough for a study over seeds).
BASE = {"w": 0.5, "t": 5e-3, "imperfection": "random", "amplitude": 0.01,
        "mode_band": [2, 30], "delta_max": 0.1, "protocol": "dynamic", "ramp_time": 2.0,
        "damping": 5.0}
#: The largest step (s) of the halved-step case: half the 6.25 ms that the default 8 x 192
#: run's step control settles at through the onset and the coarsening (docs/wavenumber_study.md).
HALF_STEP = 0.003125
#: The error-controlled cases: this scheme (second order, no numerical damping; the
#: physical c = 5 1/s stays) at each ``step_tolerance``, halving.
TOLERANCE_SCHEME = "average_acceleration"
TOLERANCES = (0.04, 0.02, 0.01)
FULL = {"meshes": {"192": (8, 192), "384": (16, 384)}, "seeds": (0, 1, 2),
        "half": HALF_STEP, "tolerances": TOLERANCES, "compare": 0.075, "base": BASE}
QUICK = {"meshes": {"32": (2, 32), "48": (3, 48)}, "seeds": (0, 1), "half": 0.01,
         "tolerances": (0.1, 0.05), "compare": 0.015,
         "base": {**BASE, "ramp_time": 0.3, "delta_max": 0.02, "output_every": 1000}}
COLUMNS = ["case", "mesh", "seed", "steps_rule", "status", "delta_reached", "m_sign",
           "m_fourier_dw", "m_sign_compare", "m_fourier_dw_compare", "energy_elastic",
           "kinetic_max_after_onset", "onset_delta", "steps", "rejected_steps",
           "factorizations", "newton_iterations", "h_min", "h_max", "cpu_s"]


def cases(study: dict) -> dict[str, dict]:
    """The scene overrides of every case, by name (the order in which they are run)."""
    out = {}
    (coarse, (n_r, n_theta)), *finer = study["meshes"].items()
    out[f"n{coarse}_seed0"] = {**study["base"], "n_r": n_r, "n_theta": n_theta, "seed": 0}
    for name, (n_r_f, n_theta_f) in finer:
        out[f"n{name}_seed0"] = {**study["base"], "n_r": n_r_f, "n_theta": n_theta_f, "seed": 0}
    seeds = [f"n{coarse}_seed{seed}" for seed in study["seeds"][1:]]
    out[seeds[0]] = {**out[f"n{coarse}_seed0"], "seed": study["seeds"][1]}
    out[f"n{coarse}_seed0_half"] = {**out[f"n{coarse}_seed0"], "time_step": study["half"],
                                    "max_time_step": study["half"]}
    for name, seed in zip(seeds[1:], study["seeds"][2:], strict=True):
        out[name] = {**out[f"n{coarse}_seed0"], "seed": seed}
    for tolerance in study["tolerances"]:
        out[f"n{coarse}_seed0_tol{tolerance:g}"] = {
            **out[f"n{coarse}_seed0"], "scheme": TOLERANCE_SCHEME, "step_tolerance": tolerance}
    loosest = f"n{coarse}_seed0_tol{study['tolerances'][0]:g}"
    for seed in study["seeds"][1:]:  # the seed spread at the loosest (cheapest) tolerance
        out[loosest.replace("seed0", f"seed{seed}")] = {**out[loosest], "seed": seed}
    for name, _ in finer:  # the mesh at the loosest tolerance
        out[loosest.replace(coarse, name, 1)] = {
            **out[f"n{name}_seed0"], "scheme": TOLERANCE_SCHEME,
            "step_tolerance": study["tolerances"][0]}
    for name, _ in finer:
        for seed in study["seeds"][1:]:
            out[f"n{name}_seed{seed}"] = {**out[f"n{name}_seed0"], "seed": seed}
    return out


def run_case(name: str, overrides: dict, out: Path, compare: float,
             run: bool = True) -> dict | None:
    """Run one case into ``out/name`` (or read it back), and its row of the table.

    A complete run of the same scene that ended at an earlier ``end_delta`` of the same
    ramp is extended from its last step; the CPU seconds are then those of both parts.
    With ``run`` false nothing is run: the row of a run found in ``out/name`` (also an
    interrupted or failed one, marked by its ``status``), or None.
    """
    scene = load_scene(None, overrides)
    folder = out / name
    record, cpu = finished_run(folder, scene, partial=not run), None
    if record is None and not run:
        return None
    spent = folder / "cpu_s.txt"
    if record is None:
        earlier = _extendable(folder, scene)
        print(f"  {'extending' if earlier else 'running'} {name} ...", file=sys.stderr,
              flush=True)
        tic = time.process_time()
        if earlier:  # the run to an earlier end_delta is the first part of this one
            before = float(spent.read_text()) if spent.exists() else None
            record = run_scene(scene, folder, resume=load_checkpoint(folder, scene.end_delta))
        else:
            before = 0.0
            record = run_scene(scene, folder, overwrite=True)
        spent.unlink(missing_ok=True)  # the CPU of a part alone is not the run's
        if before is not None:
            cpu = round(before + time.process_time() - tic, 1)
            spent.write_text(f"{cpu:.1f}\n")
    elif spent.exists():
        cpu = float(spent.read_text())
    return summarize(name, scene, record, cpu, compare)


def _extendable(folder: Path, scene: Scene) -> bool:
    """Whether ``folder`` holds a complete run of ``scene`` that ended at an earlier
    ``end_delta`` of the same ramp (``annulus run --resume DIR --end-delta``)."""
    path = folder / "result.json"
    if not path.exists():
        return False
    record = json.loads(path.read_text())
    params = record["params"]
    return (record["status"] == "complete" and params.get("end_delta", 1.0) < scene.end_delta
            and load_scene(None, {**params, "end_delta": scene.end_delta}) == scene)


def finished_run(folder: Path, scene: Scene, partial: bool = False) -> dict | None:
    """The ``result.json`` record of a complete run of ``scene`` in ``folder``.

    Parameters
    ----------
    folder : Path
        A run folder (it need not exist).
    scene : Scene
        The scene the run must have been made from, key for key.
    partial : bool
        Accept an interrupted or failed run too, if it holds at least one step.

    Returns
    -------
    dict or None
        The record, or None when there is no such run.
    """
    path = folder / "result.json"
    if not path.exists():
        return None
    record = json.loads(path.read_text())
    same = load_scene(None, record["params"]) == scene
    return record if same and record["steps"] and (
        partial or record["status"] == "complete") else None


def summarize(name: str, scene: Scene, record: dict, cpu: float | None,
              compare: float) -> dict:
    """One row: final m, m at ``compare``, energy, kinetic criterion, cost; m(Delta)."""
    steps = [s for s in record["steps"] if s.get("stage") == "dynamic"]
    last = steps[-1]
    at = [s for s in steps if s["delta"] <= compare * (1 + 1e-9)]
    reached = last["delta"] >= compare * (1 - 1e-9)
    dynamics = kinetic_summary(steps, scene.t)
    hs = [s["h"] for s in steps]
    return {
        "case": name, "mesh": f"{scene.n_r}x{scene.n_theta}", "seed": scene.seed,
        "steps_rule": steps_rule(scene),
        "status": record["status"], "delta_reached": last["delta"], "m_sign": last["m"],
        "m_fourier_dw": last["m_fourier_dw"],
        "m_sign_compare": at[-1]["m"] if reached else None,
        "m_fourier_dw_compare": at[-1]["m_fourier_dw"] if reached else None,
        "energy_elastic": last["energy_elastic"],
        "kinetic_max_after_onset": dynamics.get("kinetic_ratio_max_after_onset"),
        "onset_delta": dynamics.get("onset_delta"),
        "delta_below_criterion": dynamics.get("delta_below_criterion"), "steps": len(steps),
        "rejected_steps": sum(s["rejected_steps"] for s in steps),
        "factorizations": sum(s["factorizations"] + s["rejected_factorizations"] for s in steps),
        "newton_iterations": sum(s["newton_iterations"] + s["rejected_iterations"]
                                 for s in steps),
        "h_min": min(hs), "h_max": max(hs), "cpu_s": cpu,
        "history": [[s["delta"], s["m_fourier_dw"], s["m"]] for s in steps],
    }


def steps_rule(scene: Scene) -> str:
    """``default``, the halved-step rule, or the error tolerance and its scheme."""
    if scene.step_tolerance:
        return f"tol {scene.step_tolerance:g}, {scene.scheme}"
    if scene.max_time_step == Scene.max_time_step and scene.scheme == Scene.scheme:
        return "default"
    return f"h <= {scene.max_time_step:g} s, {scene.scheme}"


def spread(rows: list[dict]) -> dict:
    """Final Fourier m per mesh over the complete seeds of the default steps."""
    out = {}
    for mesh in dict.fromkeys(r["mesh"] for r in rows):
        ms = [r["m_fourier_dw"] for r in rows if r["mesh"] == mesh
              and r["steps_rule"] == "default" and r["status"] == "complete"]
        if not ms:
            continue
        out[mesh] = {"m": ms, "mean": statistics.fmean(ms), "range": max(ms) - min(ms),
                     "stdev": statistics.stdev(ms) if len(ms) > 1 else None}
    return out


def write(rows: list[dict], base: dict, out: Path) -> None:
    """``convergence.json`` (rows with their m histories, and the spread) and ``.csv``."""
    (out / "convergence.json").write_text(
        json.dumps({"base": base, "rows": rows, "spread": spread(rows)}, indent=1))
    with open(out / "convergence.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def plot(rows: list[dict], compare: float, out: Path) -> None:
    """Final m per case (left) and the Fourier m of w - w0 against Delta (right)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4))
    meshes = list(dict.fromkeys(r["mesh"] for r in rows))
    tolerances = sorted({r["steps_rule"] for r in rows if r["steps_rule"].startswith("tol")})
    for i, row in enumerate(rows):
        x = meshes.index(row["mesh"]) + 0.08 * (row["seed"] - 1)
        rule = row["steps_rule"]
        half = rule != "default"
        if rule in tolerances:  # error-controlled: diamonds, right of the halved step
            x += 0.45 + 0.1 * tolerances.index(rule)
        elif half:
            x += 0.3
        style = {"marker": "D" if rule in tolerances else "s" if half else "o",
                 "color": f"C{i}" if rule in tolerances else f"C{row['seed']}",
                 "mfc": "none" if half else None}
        ax.plot([x], [row["m_fourier_dw"]], ls="none", ms=8, **style, label=row["case"])
        ax.plot([x], [row["m_sign"]], ls="none", marker="x", color=style["color"])
        delta, m_dw, _ = zip(*row["history"], strict=True)
        bx.semilogx(delta, m_dw, color=f"C{i}", lw=1, drawstyle="steps-post", label=row["case"])
    ax.set_xticks(range(len(meshes)), meshes)
    ax.set_xlim(-0.5, len(meshes) + 0.2)
    ax.set_xlabel("mesh (seeds offset; squares: halved steps; diamonds: error control)")
    ax.set_ylabel("final m (o: Fourier of w - w0, x: sign changes)")
    ax.legend(fontsize=7)
    bx.axvline(compare, color="k", ls=":", lw=1)
    # before the onset the mode of w - w0 is the small response to w0
    bx.set_xlim(1e-3, 1.1 * max(r["delta_reached"] for r in rows))
    bx.set_xlabel("Delta (dotted: the common contraction of the table)")
    bx.set_ylabel("Fourier m of w - w0 on the outer rim")
    bx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=120)
    plt.close(fig)


def study_parser(doc: str, out: str) -> argparse.ArgumentParser:
    """The options every wavenumber study has: ``--out``, ``--quick``, ``--only``, ``--no-run``."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--out", default=out, help="folder of the runs, the table and the plot")
    parser.add_argument("--quick", action="store_true", help="a small study, seconds")
    parser.add_argument("--only", nargs="+", metavar="CASE",
                        help="run only these cases (the table lists every run it finds)")
    parser.add_argument("--no-run", action="store_true",
                        help="run nothing: the table and plot of the runs in --out")
    return parser


def known_cases(prog: str, only: list[str] | None, every: dict) -> bool:
    """Whether every case of ``--only`` is a case of the study; else one line on stderr."""
    unknown = sorted(set(only or ()) - set(every))
    if unknown:
        print(f"{prog}: error: unknown cases {unknown}; known: {sorted(every)}", file=sys.stderr)
    return not unknown


def collect(args: argparse.Namespace, every: dict, row_of, write_rows) -> list[dict]:
    """The rows of every case in order: ``row_of(name, overrides, run)`` runs a case only if
    ``--no-run`` and ``--only`` allow (else reads it back, or None); ``write_rows(rows)``
    rewrites the table after each row, so an interrupted study keeps what it has."""
    rows = []
    for name, overrides in every.items():
        found = row_of(name, overrides, not args.no_run and (not args.only or name in args.only))
        if found is not None:
            rows.append(found)
            write_rows(rows)
    return rows


def run_study(prog: str, args: argparse.Namespace, every: dict, row_of, write_rows, plot,
              columns: list[str]) -> int:
    """The body of a study's ``main``: check ``--only``, collect the rows into ``args.out``
    (``row_of(name, overrides, out, run)``), write them (``write_rows(rows, out)`` returns
    the fits), plot (``plot(rows, fits, out)``) and print the table and the fits."""
    if not known_cases(prog, args.only, every):
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = collect(args, every, lambda name, overrides, run: row_of(name, overrides, out, run),
                   lambda rows: write_rows(rows, out))
    fits = write_rows(rows, out)
    plot(rows, fits, out)
    for r in rows:
        print(" | ".join(str(r[c]) for c in columns))
    print(json.dumps(fits, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run (or read back) the cases, write the table and the plot."""
    parser = study_parser(__doc__, "runs/wavenumber_convergence")
    parser.add_argument("--compare", type=float, default=None, metavar="DELTA",
                        help="the common contraction of the table's 'compare' columns "
                        f"(default {FULL['compare']}, quick {QUICK['compare']})")
    args = parser.parse_args(argv)
    study = QUICK if args.quick else FULL
    if args.compare is not None:
        if not 0 < args.compare:
            print(f"wavenumber_convergence: error: --compare must be > 0, got {args.compare}",
                  file=sys.stderr)
            return 2
        study = {**study, "compare": args.compare}
    every = cases(study)
    if not known_cases("wavenumber_convergence", args.only, every):
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = collect(args, every,
                   lambda name, overrides, run: run_case(name, overrides, out, study["compare"],
                                                         run=run),
                   lambda rows: write(rows, study["base"], out))
    write(rows, study["base"], out)
    plot(rows, study["compare"], out)
    for row in rows:
        print(" | ".join(str(row[c]) for c in COLUMNS))
    return 0


if __name__ == "__main__":
    sys.exit(main())
