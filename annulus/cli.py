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

    try:
        material = Material(E=args.E, nu=args.nu, t=args.t)
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.t >= 1.0:
        raise UsageError(f"t (thickness) must be < the sheet width 1 m, got {args.t}")
    out = run(CylinderCase(material=material, membrane_order=args.order, bending=args.bending))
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
    "bending": str,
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
    cylinder.set_defaults(handler=_validate_cylinder)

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
    bench.add_argument("--elements", action="store_true",
                       help="the bending-element study (issue 12, docs/elements.md)")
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
