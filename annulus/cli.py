"""The ``annulus`` command line.

Every user error ends with one line on stderr naming the offending input and
exit code 2; no traceback is shown for bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence

#: Result folder of ``annulus run`` without ``--out``.
DEFAULT_OUT = "runs/default"


class UsageError(Exception):
    """Bad user input: reported as one line with exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own errors also exit 2, on one line
        raise UsageError(message)


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _validate_cylinder(args: argparse.Namespace) -> int:
    from validation.cylinder import CylinderCase, run

    from .engine.material import Material

    if args.kinematics == "exact":
        return _validate_exact_roll(args)

    try:
        material = Material(E=args.E, nu=args.nu, t=args.t)
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.t >= 1.0:
        raise UsageError(f"t (thickness) must be < the sheet width 1 m, got {args.t}")
    try:
        out = run(CylinderCase(material=material, membrane_order=args.order,
                               bending=args.bending))
    except RuntimeError as err:  # valid input the solver cannot roll up: a failure, not misuse
        print(f"annulus: validate cylinder did not converge: {err}", file=sys.stderr)
        return 1
    record = {
        "energy": out.energy,
        "exact": out.exact,
        "rel_error": out.rel_error,
        "wall_s": out.wall_s,
        "E": material.E,
        "nu": material.nu,
        "t": material.t,
    }
    if args.json:
        print(json.dumps(record))
    else:
        print(f"energy     {out.energy:.9e} J")
        print(f"exact      {out.exact:.9e} J   (B kappa^2 L b / 2)")
        print(f"rel_error  {out.rel_error:+.3e}")
        print(f"wall_s     {out.wall_s:.2f}")
    return 0


def _validate_plate(args: argparse.Namespace) -> int:
    from validation.plate import run

    from .engine.material import Material

    try:
        material = Material(E=1e6, nu=args.nu, t=1e-2)
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.n < 2:
        raise UsageError(f"--n must be >= 2 elements per side, got {args.n}")
    out = run(args.bending, args.bc, args.n, material)
    record = out.record(material)
    if args.json:
        print(json.dumps(record))
    else:
        print(f"w_center_coefficient  {out.w_center_coefficient:.8e}   (w_c D / (q a^4))")
        print(f"reference             {out.reference:.8e}   ({record['reference_source']})")
        print(f"rel_error             {out.rel_error:+.3e}")
        print(f"dofs {out.dofs}, wall_s {out.wall_s:.2f}")
    return 0


#: File types ``annulus model --surface`` writes (meshio; others need extra packages or
#: refuse a triangle surface in 3-D).
SURFACE_SUFFIXES = (".vtu", ".vtk", ".obj", ".ply", ".stl", ".off")


def _surface_path(text: str):
    """``--surface``: a file of a type in :data:`SURFACE_SUFFIXES`, in a folder that exists."""
    from pathlib import Path

    path = Path(text)
    if path.suffix.lower() not in SURFACE_SUFFIXES:
        raise UsageError(f"--surface {text}: unknown file type {path.suffix!r}; use one of "
                         f"{', '.join(SURFACE_SUFFIXES)}")
    if not path.parent.is_dir():
        raise UsageError(f"--surface {text}: folder {path.parent} does not exist")
    return path


def _validate_disc(args: argparse.Namespace) -> int:
    from validation.disc_buckling import run

    try:
        out = run(args.bc, args.nu, args.refinements)
    except ValueError as err:
        raise UsageError(str(err)) from None
    record = {"bc": out.bc, "nu": out.nu, "refinements": out.refinements,
              "elements": out.elements, "coefficient": out.coefficient, "exact": out.exact,
              "rel_error": out.rel_error, "wall_s": out.wall_s}
    if args.json:
        print(json.dumps(record))
    else:
        root = "j_{1,1}^2" if out.bc == "clamped" else "x^2, x J0(x) = (1 - nu) J1(x)"
        print(f"coefficient {out.coefficient:.6f}   "
              f"(N_cr a^2 / D, {out.elements} Morley triangles)")
        print(f"exact       {out.exact:.6f}   ({root})")
        print(f"rel_error   {out.rel_error:+.3e}")
        print(f"wall_s      {out.wall_s:.2f}")
    return 0


def _validate_lame_threshold(args: argparse.Namespace) -> int:
    from validation.lame_threshold import run

    if not (args.w > 0 and args.n_r >= 2 and args.n_theta >= 8):
        raise UsageError(f"need --w > 0, --n-r >= 2 and --n-theta >= 8, got {args.w}, "
                         f"{args.n_r}, {args.n_theta}")
    out = run(args.w, args.n_r, args.n_theta)
    record = {"w": out.w, "tau_c": out.tau_c, "tau_c_exact": out.tau_c_exact,
              "rel_error": out.rel_error, "hoop_stress_error": out.stress_error,
              "wall_s": out.wall_s}
    if args.json:
        print(json.dumps(record))
    else:
        print(f"tau_c        {out.tau_c:.9f}   (FE membrane solution)")
        print(f"tau_c_exact  {out.tau_c_exact:.9f}   (2 R^2 / (1 + R^2), R = 1 + w)")
        print(f"rel_error    {out.rel_error:+.3e}")
    return 0


def _exact_material(args: argparse.Namespace):
    from .engine.material import Material

    try:
        material = Material(E=args.E, nu=args.nu, t=args.t)
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.t >= 1.0:
        raise UsageError(f"t (thickness) must be < the sheet width 1 m, got {args.t}")
    return material


def _validate_exact_roll(args: argparse.Namespace) -> int:
    from validation.exact_roll import RollCase, run_roll

    material = _exact_material(args)
    if not 0.0 < args.roll <= 1.0:
        raise UsageError(f"--roll (fraction of the 2 pi roll) must lie in (0, 1], got {args.roll}")
    try:
        out = run_roll(RollCase(material=material), kappa=args.roll)
    except RuntimeError as err:
        raise UsageError(str(err)) from None
    record = {"energy": out.energy, "exact": out.exact, "rel_error": out.rel_error,
              "wall_s": out.wall_s, "E": material.E, "nu": material.nu, "t": material.t,
              "circularity": out.circularity}
    if args.json:
        print(json.dumps(record))
    else:
        for key, value in record.items():
            print(f"{key:12s} {value:.9e}")
    return 0


def _validate_cantilever(args: argparse.Namespace) -> int:
    from validation.exact_roll import RollCase, run_cantilever

    if args.kinematics != "exact":
        raise UsageError("the cantilever needs --kinematics exact: FvK cannot turn an end by 2 pi")
    material = _exact_material(args)
    if args.levels < 3:
        raise UsageError(f"--levels must be >= 3, got {args.levels}")
    try:
        out = run_cantilever(RollCase(material=material), levels=args.levels)
    except RuntimeError as err:
        raise UsageError(str(err)) from None
    levels = [{"moment": v.moment, "u_tip": v.u_tip, "w_tip": v.w_tip, "u_exact": v.u_exact,
               "w_exact": v.w_exact} for v in out.levels]
    if args.json:
        print(json.dumps({"length": out.case.length, "EI": out.EI, "levels": levels}))
    else:
        print(f"length {out.case.length:.6f} m   EI {out.EI:.6e} N m^2   wall {out.wall_s:.1f} s")
        for v in out.levels:
            print(f"theta {v.theta:.4f}  M {v.moment:.6e} (EI theta/L {v.moment_exact:.6e})  "
                  f"U {v.u_tip:+.6f} ({v.u_exact:+.6f})  W {v.w_tip:+.6f} ({v.w_exact:+.6f})")
    return 0


def _model(args: argparse.Namespace) -> int:
    import model

    from .scenes.scene import check_contraction, check_sheet

    if args.m != int(args.m):
        raise UsageError(f"--m must be an integer wavenumber, got {args.m}")
    surface = _surface_path(args.surface) if args.surface else None
    try:
        check_contraction(args.delta)
        if args.t is not None:
            check_sheet(args.w, args.t, args.E, args.nu)
        record = model.predictions(args.delta, args.w, int(args.m), t=args.t, E=args.E, nu=args.nu)
        shape = model.surface(args.delta, args.w, int(args.m)) if surface else None
    except ValueError as err:
        raise UsageError(str(err)) from None
    if shape is not None:
        try:
            shape.write(surface)
        except OSError as err:
            raise UsageError(f"--surface {surface}: {err.strerror}") from None
    print(json.dumps(record) if args.json else model.format_predictions(record))
    return 0


def _mode_range(text: str) -> range:
    low, sep, high = text.partition("..")
    if not sep or not low.strip().isdigit() or not high.strip().isdigit():
        raise argparse.ArgumentTypeError(f"expected a wavenumber range A..B, got {text!r}")
    low, high = int(low), int(high)
    if not 2 <= low <= high:
        raise argparse.ArgumentTypeError(
            f"need 2 <= A <= B in A..B (m = 1, the tilt, is always reported), got {text!r}")
    return range(low, high + 1)


def _buckle(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .io import check_folder, write_vtu
    from .scenes import buckling
    from .scenes.scene import ONE_PERCENT_RESOLUTION, load_scene

    overrides = {key: getattr(args, key) for key in ("w", "t", "E", "nu")}
    try:
        scene = load_scene(args.scene, overrides)
        folder = None if args.out is None else check_folder(Path(args.out), args.overwrite)
    except ValueError as err:
        raise UsageError(str(err)) from None
    if folder is not None and (folder / "buckling.json").exists() and not args.overwrite:
        raise UsageError(f"output folder {folder} holds another buckling analysis; "
                         "pass --overwrite to replace it")
    per_wavelength = scene.elements_per_wavelength or ONE_PERCENT_RESOLUTION
    per_wavelength += per_wavelength % 2
    material = scene.material
    try:
        modes = buckling.curve(scene.w, material, args.modes, scene.n_r, per_wavelength,
                               scene.grading, scene.membrane_order)
    except ValueError as err:
        raise UsageError(str(err)) from None
    tilt = buckling.tilt(modes[0].strip, material)
    critical = min(modes, key=lambda b: b.delta_c)
    record = {
        "modes": [{"m": b.m, "delta_c": b.delta_c, "overtones": b.higher.tolist()}
                  for b in modes],
        "critical": {"m": critical.m, "delta_c": critical.delta_c},
        "tilt": {"m": 1, "delta_c": tilt.delta_c, "bending": tilt.bending,
                 "geometric": tilt.geometric, "geometric_closed_form": tilt.closed_form},
        "inputs": {"w": scene.w, "t": scene.t, "E": scene.E, "nu": scene.nu,
                   "elements_per_wavelength": per_wavelength, "n_r_min": scene.n_r,
                   "grading": scene.grading, "membrane_order": scene.membrane_order},
    }
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        for b in modes:
            points, triangles, w = buckling.display_mesh(b)
            write_vtu(folder / f"mode_{b.m:03d}.vtu", points, triangles, w=w)
        (folder / "buckling.json").write_text(json.dumps(record, indent=1))
    if args.json:
        print(json.dumps(record))
        return 0
    scale = 12.0 / scene.t**2  # lambda = Y' Delta_c / B, independent of t (docs/wavenumber.md)
    print(f"m = 1 (tilt): Delta_c = 0; bending {tilt.bending:.2e} J, "
          f"int N_xx dA = {tilt.geometric:.6g} J per unit Delta "
          f"(closed form {tilt.closed_form:.6g})")
    print(f"{'m':>4} {'delta_c':>12} {'12 delta_c/t^2':>15}")
    for b in modes:
        print(f"{b.m:>4} {b.delta_c:>12.5e} {b.delta_c * scale:>15.5g}")
    print(f"critical m = {critical.m}, Delta_c = {critical.delta_c:.5e}"
          + ("" if folder is None else f"; modes written to {folder}"))
    return 0


_RUN_FLAGS = {
    "w": (float, "annulus width (inner radii, m)"),
    "t": (float, "thickness (m)"),
    "E": (float, "Young's modulus (Pa)"),
    "nu": (float, "Poisson ratio"),
    "delta_max": (float, "final contraction Delta of the inner rim (inner radii)"),
    "imperfection": (str, "'mode M', 'eigen M', 'eigen', 'random' or 'none'"),
    "amplitude": (float, "imperfection amplitude (units of t)"),
    "noise": (float, "random field (units of t) added to a 'mode M', 'eigen' or 'none' start"),
    "seed": (int, "seed of the random imperfection (>= 0)"),
    "random_weights": (str, "'normal' or 'equal' weights of the random series"),
    "n_r": (int, "element rows across the width"),
    "n_theta": (int, "element columns around the full circle"),
    "grading": (float, "radial grading toward the inner rim, in [0, 1)"),
    "sector": (int, "simulate this many wavelengths of a 'mode M' scene (cyclic symmetry)"),
    "elements_per_wavelength": (int, "set n_theta = N M, n_r = N w from the mode M"),
    "rim": (str, "inner-rim condition: 'inner-lame', 'clamped' or 'slip'"),
    "problem": (str, "'inner-lame' (Delta prescribed) or 'lame' (rim tensions, docs/scenes.md)"),
    "tension_in": (float, "inner-rim tension T_in (N/m), problem lame"),
    "tension_out": (float, "outer-rim tension T_out (N/m), problem lame"),
    "protocol": (str, "'static' (quasi-static path) or 'dynamic' (docs/dynamics.md)"),
    "density": (float, "mass density (kg/m^3), dynamic protocol"),
    "ramp_time": (float, "ramp time T of the rim (s), dynamic protocol"),
    "damping": (float, "mass-proportional damping c (1/s), dynamic protocol"),
    "scheme": (str, "'backward_euler' or 'average_acceleration', dynamic protocol"),
    "step_tolerance": (float, "local error per time step, 0 = off (docs/dynamics.md)"),
    "dynamic_until": (float, "hybrid: dynamics up to this Delta, then quasi-static"),
    "end_delta": (float, "dynamic: end the run at this Delta of the unchanged ramp"),
    "bending": (str, "bending element: 'morley', 'dkt' or 'argyris' (docs/elements.md)"),
    "kinematics": (str, "'fvk' or 'exact' (geometrically exact, docs/exact.md)"),
}


def _run_help(key: str, text: str, defaults: dict, one_percent: int) -> str:
    if key in defaults and defaults[key] is not None:
        return f"{text} (default: {defaults[key]})"
    if key == "sector":
        return f"{text}; without a mesh: {one_percent} elements per wavelength (default: off)"
    return f"{text} (default: off)"


class _Stop:
    """SIGTERM (batch schedulers, ``timeout``) handled like Ctrl-C, and a stop that sticks.

    The handler raises KeyboardInterrupt; should that be swallowed where Python cannot
    raise (a finalizer, a C callback), the flag stops the run after the next accepted step.
    """

    def __init__(self) -> None:
        self.requested = False

    def __call__(self, signum, frame):
        self.requested = True
        raise KeyboardInterrupt


def _warn(warning: str) -> None:
    print(f"annulus: warning: {warning}", file=sys.stderr)


def _run(args: argparse.Namespace) -> int:
    import signal
    import threading
    from pathlib import Path

    from .io import check_folder
    from .scenes.scene import load_scene
    from .simulation import load_checkpoint, run_scene

    overrides = {key: getattr(args, key) for key in _RUN_FLAGS}
    resume = None
    if args.resume is not None:
        given = [key for key, value in overrides.items() if value is not None]
        if given or args.scene is not None or args.overwrite:
            dropped = given + (["scene"] if args.scene else []) + (
                ["--overwrite"] if args.overwrite else [])
            raise UsageError(f"--resume continues a run with its own inputs; drop {dropped}")
        if args.out is not None and Path(args.out).resolve() != Path(args.resume).resolve():
            raise UsageError(f"--resume continues the run in its own folder {args.resume}; "
                             f"drop --out {args.out}")
        folder = Path(args.resume)
        try:
            resume = load_checkpoint(folder)
            scene = load_scene(None, resume[0]["params"])
        except ValueError as err:
            raise UsageError(str(err)) from None
        done = len(resume[0]["steps"])
    else:
        notes: list[str] = []
        try:
            scene = load_scene(args.scene, overrides, notes)
            folder = check_folder(Path(args.out or DEFAULT_OUT), args.overwrite)
        except ValueError as err:
            raise UsageError(str(err)) from None
        for note in notes:
            print(f"annulus: {note}", file=sys.stderr)
        done = 0
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        name = "tau" if scene.problem == "lame" else "delta"
        reached = resume[0]["steps"][-1][name] if resume and resume[0]["steps"] else 0.0
        bar = tqdm(total=scene.load_max, initial=reached, unit=name, bar_format=(
            "{l_bar}{bar}| " + name + " {n:.4f}/{total:.3f} [{elapsed}<{remaining}{postfix}]"))

    def progress(step, measured):
        seen.append(step)
        if bar is not None:
            bar.update(step.load - bar.n)
            bar.set_postfix(step=done + len(seen), newton=step.solve.iterations,
                            E=f"{step.solve.energy:.3e}", m=measured["m"])
        if stop.requested:
            raise KeyboardInterrupt

    seen: list = []
    stop = _Stop()
    main_thread = threading.current_thread() is threading.main_thread()  # signal's requirement
    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGTERM, signal.SIGINT)
                if main_thread and signal.getsignal(sig) is not signal.SIG_IGN}
    try:
        record = run_scene(scene, folder, overwrite=args.overwrite, progress=progress,
                           resume=resume, notify=_warn)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        if done + len(seen) == 0:
            print("annulus: interrupted before the first step was accepted; nothing was saved",
                  file=sys.stderr)
        else:
            print(f"annulus: interrupted; the accepted steps are saved in {folder}; "
                  f"continue with: annulus run --resume {folder}", file=sys.stderr)
        return 130
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if bar is not None:
        bar.close()
    for warning in record.get("warnings", []):
        _warn(warning)
    if record["status"] != "complete":
        print(f"annulus: run failed: {record['reason']} (results so far in {folder})",
              file=sys.stderr)
        return 1
    last = record["steps"][-1]
    if scene.problem == "lame":
        print(f"{folder}: {len(record['steps'])} steps, tau = {last['tau']:.4g}, m = {last['m']}, "
              f"wrinkled zone to r = {last['wrinkled_extent']:.4f}, "
              f"energy = {last['energy_total']:.4e} J (full annulus), "
              f"wall {record['timing']['wall_s']:.1f} s")
        return 0
    print(f"{folder}: {len(record['steps'])} steps, Delta = {last['delta']:.4g}, m = {last['m']}, "
          f"alpha_in = {last['alpha_in']:.4f}, alpha_out = {last['alpha_out']:.4f} rad, "
          f"energy = {last['energy_total']:.4e} J (full annulus), "
          f"wall {record['timing']['wall_s']:.1f} s")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .bench import run_bench, run_elements, run_stress

    if args.elements:
        report = run_elements(Path(args.out), quick=args.quick)
        print(f"{args.out}/elements.md written ({len(report['rows'])} cases)")
        return 0
    if args.stress:
        rows = run_stress(Path(args.out), quick=args.quick)
        failed = [r for r in rows if not all(r.get("checks", {"completes": False}).values())]
        print(f"{args.out}/stress.md written: {len(rows)} runs, {len(failed)} failed checks")
        return 0
    report = run_bench(Path(args.out), quick=args.quick)
    print(f"{args.out}/report.md written ({report['wall_s']:.0f} s)")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .sweep import load_spec, run_sweep

    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    out = Path(args.out if args.out is not None else Path("sweeps") / Path(args.spec).stem)
    try:
        cases = load_spec(args.spec)
        rows = run_sweep(cases, out, workers=args.workers, scheduler=args.scheduler,
                         quiet=args.quiet)
    except (ValueError, OSError) as err:
        raise UsageError(str(err)) from None
    except KeyboardInterrupt:
        print(f"annulus: interrupted; finished cases are in {out}/catalog.csv; rerun the same "
              "command to continue", file=sys.stderr)
        return 130
    failed = [r for r in rows if r["status"] != "complete"]
    print(f"{out}/catalog.csv: {len(rows)} cases, {len(rows) - len(failed)} complete, "
          f"{len(failed)} failed")
    for row in failed:
        print(f"annulus: case {row['id']} failed: {row['reason']}", file=sys.stderr)
    return 1 if failed else 0


def _figure(args: argparse.Namespace) -> int:
    from dataclasses import replace
    from pathlib import Path

    from .figures import FIGURES, FULL, QUICK, FigureError, make_figure
    from .scenes import MIN_ELEMENTS_PER_WAVELENGTH

    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.name != "all" and args.name not in FIGURES:
        raise UsageError(f"unknown figure {args.name!r}; choose one of {', '.join(FIGURES)} "
                         "or all")
    size = replace(QUICK if args.quick else FULL, kinematics=args.kinematics)
    if args.elements_per_wavelength is not None:
        if args.elements_per_wavelength < MIN_ELEMENTS_PER_WAVELENGTH:
            raise UsageError(f"--elements-per-wavelength must be >= "
                             f"{MIN_ELEMENTS_PER_WAVELENGTH}, got {args.elements_per_wavelength}")
        size = replace(size, elements_per_wavelength=args.elements_per_wavelength)
    try:
        records = make_figure(args.name, Path(args.out), size,
                              workers=args.workers, scheduler=args.scheduler)
    except (ValueError, OSError) as err:
        raise UsageError(str(err)) from None
    except FigureError as err:
        print(f"annulus: figure {args.name} failed: {err}", file=sys.stderr)
        return 1
    if records:
        print(f"runs: {records[0]['runs_wall_s']:.0f} s ({args.out}/catalog.csv)")
    for r in records:
        print(f"{args.out}/fig{r['figure']}.png, .json, .md written ({r['wall_s']:.0f} s)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``annulus`` command."""
    from .engine.material import PAPER_POISSON_RATIO, PAPER_YOUNG_MODULUS
    from .engine.space import BENDING_ELEMENTS

    BENDING = tuple(BENDING_ELEMENTS)

    parser = _Parser(prog="annulus", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    validate = commands.add_parser("validate", help="run a validation case with a known answer")
    cases = validate.add_subparsers(dest="case", required=True, parser_class=_Parser)
    cylinder = cases.add_parser("cylinder", help="roll a 1 x 2 pi sheet into a unit cylinder")
    cylinder.add_argument("--nu", type=_finite, default=PAPER_POISSON_RATIO, help="Poisson ratio")
    cylinder.add_argument("--t", type=_finite, default=1e-3, help="thickness (m)")
    cylinder.add_argument("--E", type=_finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    cylinder.add_argument("--order", type=int, choices=(1, 2, 3), default=3, help="membrane order")
    cylinder.add_argument("--bending", choices=BENDING, default="morley", help="bending element")
    cylinder.add_argument("--json", action="store_true", help="print one JSON object")
    cylinder.add_argument("--kinematics", choices=("fvk", "exact"), default="fvk",
                          help="FvK (default) or geometrically exact (docs/exact.md)")
    cylinder.add_argument("--roll", type=_finite, default=1.0,
                          help="exact only: fraction of the full 2 pi roll (1 closes it)")
    cylinder.set_defaults(handler=_validate_cylinder)
    threshold = cases.add_parser("lame-threshold",
                                 help="tension ratio at which the flat Lame annulus compresses")
    threshold.add_argument("--w", type=_finite, default=1.0, help="annulus width (default 1)")
    threshold.add_argument("--n-r", type=int, default=8, help="element rows (default 8)")
    threshold.add_argument("--n-theta", type=int, default=96, help="element columns (default 96)")
    threshold.add_argument("--json", action="store_true", help="print one JSON object")
    threshold.set_defaults(handler=_validate_lame_threshold)

    disc = cases.add_parser("disc-buckling",
                            help="disc under uniform radial compression: N_cr a^2 / D")
    disc.add_argument("--bc", choices=("clamped", "simple"), default="clamped",
                      help="rim condition")
    disc.add_argument("--nu", type=_finite, default=PAPER_POISSON_RATIO, help="Poisson ratio")
    disc.add_argument("--refinements", type=int, default=5, help="mesh refinements (>= 1)")
    disc.add_argument("--json", action="store_true", help="print one JSON object")
    disc.set_defaults(handler=_validate_disc)

    cantilever = cases.add_parser("cantilever", help="roll a clamped strip by its end (exact)")
    cantilever.add_argument("--kinematics", choices=("fvk", "exact"), default="exact",
                            help="must be exact")
    cantilever.add_argument("--nu", type=_finite, default=0.0, help="Poisson ratio")
    cantilever.add_argument("--t", type=_finite, default=1e-3, help="thickness (m)")
    cantilever.add_argument("--E", type=_finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    cantilever.add_argument("--levels", type=int, default=4, help="load levels up to 2 pi")
    cantilever.add_argument("--json", action="store_true", help="print one JSON object")
    cantilever.set_defaults(handler=_validate_cantilever)

    plate = cases.add_parser("plate", help="uniformly loaded unit square, linear Kirchhoff")
    plate.add_argument("--bending", choices=BENDING, default="dkt", help="bending element")
    plate.add_argument("--bc", choices=("clamped", "simple"), default="clamped",
                       help="edge condition")
    plate.add_argument("--nu", type=_finite, default=0.3, help="Poisson ratio")
    plate.add_argument("--n", type=int, default=16, help="elements per side")
    plate.add_argument("--json", action="store_true", help="print one JSON object")
    plate.set_defaults(handler=_validate_plate)

    predict = commands.add_parser("model", help="cone-triangle predictions for (w, m, delta)")
    predict.add_argument("--w", type=_finite, required=True, help="annulus width")
    predict.add_argument("--m", type=_finite, required=True, help="wavenumber")
    predict.add_argument("--delta", type=_finite, required=True, help="inner contraction")
    predict.add_argument("--t", type=_finite, default=None, help="thickness (adds energies)")
    predict.add_argument("--E", type=_finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    predict.add_argument("--nu", type=_finite, default=PAPER_POISSON_RATIO, help="Poisson ratio")
    predict.add_argument("--json", action="store_true", help="print one JSON object")
    predict.add_argument("--surface", default=None,
                         help=f"write the 3-D surface ({', '.join(SURFACE_SUFFIXES)})")
    predict.set_defaults(handler=_model)

    from .scenes.scene import ONE_PERCENT_RESOLUTION, Scene, default_scene_table

    defaults = {**Scene().to_dict(), **default_scene_table()}
    run = commands.add_parser(
        "run", help="run a scene: inner Lame (default, the packaged one) or Lame",
        description="Run a scene (inner Lame by default, or --problem lame). Flags override "
        "the scene file, which overrides the packaged default scene (defaults shown); lengths "
        "are in inner radii (1 m), SI units otherwise.")
    run.add_argument("scene", nargs="?", default=None, help="scene file (TOML)")
    for key, (kind, text) in _RUN_FLAGS.items():
        flag = "--" + key.replace("_", "-")
        run.add_argument(flag, dest=key, type=_finite if kind is float else kind, default=None,
                         help=_run_help(key, text, defaults, ONE_PERCENT_RESOLUTION))
    run.add_argument("--out", default=None, help=f"result folder (default: {DEFAULT_OUT})")
    run.add_argument("--overwrite", action="store_true", help="replace a previous run in --out")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--resume", default=None, metavar="DIR",
                     help="continue an interrupted run from its last accepted step")
    run.set_defaults(handler=_run)

    sweep = commands.add_parser("sweep", help="run a parameter sweep of scenes on Dask")
    sweep.add_argument("spec", help="sweep spec (TOML: [base], [grid], [[case]])")
    sweep.add_argument("--workers", type=int, default=2, help="local worker processes")
    sweep.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="use a running Dask scheduler (tcp://host:8786) instead")
    sweep.add_argument("--out", default=None, help="sweep folder (default: sweeps/<spec name>)")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.set_defaults(handler=_sweep)
    buckle = commands.add_parser("buckle", help="linear buckling of the flat state: Delta_c(m)")
    buckle.add_argument("scene", nargs="?", default=None, help="scene file (TOML)")
    for key in ("w", "t", "E", "nu"):
        buckle.add_argument(f"--{key}", dest=key, type=_finite, default=None)
    buckle.add_argument("--modes", type=_mode_range, default=range(2, 61), metavar="A..B",
                        help="wavenumbers (default 2..60)")
    buckle.add_argument("--json", action="store_true", help="print one JSON object")
    buckle.add_argument("--out", default=None, metavar="DIR",
                        help="write buckling.json and the modes as mode_MMM.vtu")
    buckle.add_argument("--overwrite", action="store_true", help="replace a previous DIR")
    buckle.set_defaults(handler=_buckle)

    bench = commands.add_parser("bench", help="benchmarks: run time against error")
    bench.add_argument("--quick", action="store_true", help="small cases (under 5 minutes)")
    bench.add_argument("--stress", action="store_true", help="the stress matrix (issue 6)")
    bench.add_argument("--elements", action="store_true",
                       help="the bending-element study (issue 12, docs/elements.md)")
    bench.add_argument("--out", default="bench", help="report folder")
    bench.set_defaults(handler=_bench)

    figure = commands.add_parser("figure", help="make one of the paper's figures (or all)")
    figure.add_argument("name", help="2b, 3, 4a, 4b, 4c, 5, S4, S5a, S5b or all")
    figure.add_argument("--quick", action="store_true", help="coarse mesh, fewest samples")
    figure.add_argument("--out", default="figures", help="output folder (runs in OUT/cases)")
    figure.add_argument("--workers", type=int, default=2, help="local Dask worker processes")
    figure.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="address of a running Dask scheduler to use instead")
    figure.add_argument("--kinematics", choices=("fvk", "exact"), default="fvk",
                        help="kinematics of every run (exact: docs/exact.md)")
    figure.add_argument("--elements-per-wavelength", type=int, default=None, metavar="N",
                        help="mesh of every run (default: the size's, docs/figures.md)")
    figure.set_defaults(handler=_figure)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``annulus`` console script; returns the exit code."""
    try:
        args = build_parser().parse_args(argv)
        return args.handler(args)
    except UsageError as err:
        print(f"annulus: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("annulus: interrupted", file=sys.stderr)
        return 130
    except MemoryError:  # e.g. a mesh too large to set up; a run's own steps are kept by run
        print("annulus: out of memory; try a coarser mesh or a sector", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
