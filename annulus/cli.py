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
    out = run(CylinderCase(material=material, membrane_order=args.order))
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

    if args.m != int(args.m):
        raise UsageError(f"--m must be an integer wavenumber, got {args.m}")
    try:
        record = model.predictions(args.delta, args.w, int(args.m), t=args.t, E=args.E, nu=args.nu)
        if args.surface:
            model.surface(args.delta, args.w, int(args.m)).write(args.surface)
    except ValueError as err:
        raise UsageError(str(err)) from None
    print(json.dumps(record) if args.json else model.format_predictions(record))
    return 0


_RUN_FLAGS = {
    "w": float, "t": float, "E": float, "nu": float, "delta_max": float,
    "imperfection": str, "amplitude": float, "seed": int, "n_r": int, "n_theta": int,
    "grading": float, "sector": int, "elements_per_wavelength": int,
}


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .io import check_folder
    from .scenes.scene import load_scene
    from .simulation import load_checkpoint, run_scene

    overrides = {key: getattr(args, key) for key in _RUN_FLAGS}
    resume = None
    if args.resume is not None:
        given = [key for key, value in overrides.items() if value is not None]
        if given or args.scene is not None:
            raise UsageError(f"--resume continues a run with its own inputs; drop {given}")
        folder = Path(args.resume)
        try:
            resume = load_checkpoint(folder)
            scene = load_scene(None, resume[0]["params"])
        except ValueError as err:
            raise UsageError(str(err)) from None
    else:
        try:
            scene = load_scene(args.scene, overrides)
        except ValueError as err:
            raise UsageError(str(err)) from None
        try:
            folder = check_folder(Path(args.out), args.overwrite)
        except ValueError as err:
            raise UsageError(str(err)) from None
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=scene.delta_max, initial=resume[1].loads[-1] if resume else 0.0,
                   unit="Delta", bar_format=(
            "{l_bar}{bar}| Delta {n:.4f}/{total:.3f} [{elapsed}<{remaining}{postfix}]"))

    def progress(step, measured):
        if bar is not None:
            bar.update(step.load - bar.n)
            bar.set_postfix(step=len(seen) + 1, newton=step.solve.iterations,
                            E=f"{step.solve.energy:.3e}", m=measured["m"])
        seen.append(step)

    seen: list = []
    try:
        record = run_scene(scene, folder, overwrite=args.overwrite, progress=progress,
                           resume=resume)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        print(f"annulus: interrupted; the accepted steps are saved in {folder}; "
              f"continue with: annulus run --resume {folder}", file=sys.stderr)
        return 130
    if bar is not None:
        bar.close()
    if record["status"] != "complete":
        print(f"annulus: run failed: {record['reason']} (results so far in {folder})",
              file=sys.stderr)
        return 1
    last = record["steps"][-1]
    print(f"{folder}: {len(record['steps'])} steps, Delta = {last['delta']:.4g}, m = {last['m']}, "
          f"alpha_in = {last['alpha_in']:.4f}, alpha_out = {last['alpha_out']:.4f} rad, "
          f"energy = {last['energy_total']:.4e} J, wall {record['timing']['wall_s']:.1f} s")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .bench import run_bench, run_stress

    if args.stress:
        rows = run_stress(Path(args.out), quick=args.quick)
        failed = [r for r in rows if not all(r.get("checks", {"completes": False}).values())]
        print(f"{args.out}/stress.md written: {len(rows)} runs, {len(failed)} failed checks")
        return 0
    report = run_bench(Path(args.out), quick=args.quick)
    print(f"{args.out}/report.md written ({report['wall_s']:.0f} s)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``annulus`` command."""
    from .engine.material import PAPER_POISSON_RATIO, PAPER_YOUNG_MODULUS

    parser = _Parser(prog="annulus", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    validate = commands.add_parser("validate", help="run a validation case with a known answer")
    cases = validate.add_subparsers(dest="case", required=True, parser_class=_Parser)
    cylinder = cases.add_parser("cylinder", help="roll a 1 x 2 pi sheet into a unit cylinder")
    cylinder.add_argument("--nu", type=_finite, default=PAPER_POISSON_RATIO, help="Poisson ratio")
    cylinder.add_argument("--t", type=_finite, default=1e-3, help="thickness (m)")
    cylinder.add_argument("--E", type=_finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    cylinder.add_argument("--order", type=int, choices=(1, 2, 3), default=3, help="membrane order")
    cylinder.add_argument("--json", action="store_true", help="print one JSON object")
    cylinder.add_argument("--kinematics", choices=("fvk", "exact"), default="fvk",
                          help="FvK (default) or geometrically exact (docs/exact.md)")
    cylinder.add_argument("--roll", type=_finite, default=1.0,
                          help="exact only: fraction of the full 2 pi roll (1 closes it)")
    cylinder.set_defaults(handler=_validate_cylinder)
    cantilever = cases.add_parser("cantilever", help="roll a clamped strip by its end (exact)")
    cantilever.add_argument("--kinematics", choices=("fvk", "exact"), default="exact",
                            help="must be exact")
    cantilever.add_argument("--nu", type=_finite, default=0.0, help="Poisson ratio")
    cantilever.add_argument("--t", type=_finite, default=1e-3, help="thickness (m)")
    cantilever.add_argument("--E", type=_finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    cantilever.add_argument("--levels", type=int, default=4, help="load levels up to 2 pi")
    cantilever.add_argument("--json", action="store_true", help="print one JSON object")
    cantilever.set_defaults(handler=_validate_cantilever)

    predict = commands.add_parser("model", help="cone-triangle predictions for (w, m, delta)")
    predict.add_argument("--w", type=_finite, required=True, help="annulus width")
    predict.add_argument("--m", type=_finite, required=True, help="wavenumber")
    predict.add_argument("--delta", type=_finite, required=True, help="inner contraction")
    predict.add_argument("--t", type=_finite, default=None, help="thickness (adds energies)")
    predict.add_argument("--E", type=_finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    predict.add_argument("--nu", type=_finite, default=PAPER_POISSON_RATIO, help="Poisson ratio")
    predict.add_argument("--json", action="store_true", help="print one JSON object")
    predict.add_argument("--surface", default=None, help="write the 3-D surface (e.g. out.vtu)")
    predict.set_defaults(handler=_model)

    run = commands.add_parser("run", help="run an inner-Lame scene (default: the packaged one)")
    run.add_argument("scene", nargs="?", default=None, help="scene file (TOML)")
    for key, kind in _RUN_FLAGS.items():
        flag = "--" + key.replace("_", "-")
        run.add_argument(flag, dest=key, type=_finite if kind is float else kind, default=None)
    run.add_argument("--out", default="runs/default", help="result folder")
    run.add_argument("--overwrite", action="store_true", help="replace a previous run in --out")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--resume", default=None, metavar="DIR",
                     help="continue an interrupted run from its last accepted step")
    run.set_defaults(handler=_run)

    bench = commands.add_parser("bench", help="benchmarks: run time against error")
    bench.add_argument("--quick", action="store_true", help="small cases (under 5 minutes)")
    bench.add_argument("--stress", action="store_true", help="the stress matrix (issue 6)")
    bench.add_argument("--out", default="bench", help="report folder")
    bench.set_defaults(handler=_bench)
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


if __name__ == "__main__":
    sys.exit(main())
