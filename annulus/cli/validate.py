"""``annulus validate CASE``: the validation cases with a known answer (:mod:`validation`)."""

from __future__ import annotations

import argparse
import json
import sys

from .errors import Parser, UsageError, user_input
from .flags import finite


def _material(args: argparse.Namespace):
    """The material of ``--E --nu --t``; a sheet of width 1 m needs t < 1."""
    from ..engine.material import Material

    with user_input():
        material = Material(E=args.E, nu=args.nu, t=args.t)
    if args.t >= 1.0:
        raise UsageError(f"t (thickness) must be < the sheet width 1 m, got {args.t}")
    return material


def cylinder(args: argparse.Namespace) -> int:
    """Roll a 1 x 2 pi sheet into a unit cylinder (FvK; ``--kinematics exact``: :func:`roll`)."""
    from validation import cylinder as cases
    if args.kinematics == "exact":
        return roll(args)
    if args.roll is not None:
        raise UsageError(f"--roll {args.roll:g} needs --kinematics exact: the FvK roll-up "
                         "always closes the full 2 pi cylinder")
    material = _material(args)
    try:
        out = cases.run(cases.CylinderCase(material=material, membrane_order=args.order,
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


def roll(args: argparse.Namespace) -> int:
    """The geometrically exact roll of the cylinder sheet by ``--roll`` of 2 pi."""
    from validation import exact_roll

    material = _material(args)
    fraction = 1.0 if args.roll is None else args.roll
    if not 0.0 < fraction <= 1.0:
        raise UsageError(f"--roll (fraction of the 2 pi roll) must lie in (0, 1], got {fraction}")
    with user_input(RuntimeError):
        out = exact_roll.run_roll(exact_roll.RollCase(material=material), kappa=fraction)
    record = {"energy": out.energy, "exact": out.exact, "rel_error": out.rel_error,
              "wall_s": out.wall_s, "E": material.E, "nu": material.nu, "t": material.t,
              "circularity": out.circularity}
    if args.json:
        print(json.dumps(record))
    else:
        for key, value in record.items():
            print(f"{key:12s} {value:.9e}")
    return 0


def cantilever(args: argparse.Namespace) -> int:
    """A clamped strip rolled by an end moment up to 2 pi (exact kinematics only)."""
    from validation import exact_roll

    if args.kinematics != "exact":
        raise UsageError("the cantilever needs --kinematics exact: FvK cannot turn an end by 2 pi")
    material = _material(args)
    if args.levels < 3:
        raise UsageError(f"--levels must be >= 3, got {args.levels}")
    with user_input(RuntimeError):
        out = exact_roll.run_cantilever(exact_roll.RollCase(material=material),
                                        levels=args.levels)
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


def plate(args: argparse.Namespace) -> int:
    """The uniformly loaded unit square plate (linear Kirchhoff)."""
    from validation import plate as plate_case

    from ..engine.material import Material

    with user_input():
        material = Material(E=1e6, nu=args.nu, t=1e-2)
    if args.n < 2:
        raise UsageError(f"--n must be >= 2 elements per side, got {args.n}")
    out = plate_case.run(args.bending, args.bc, args.n, material)
    record = out.record(material)
    if args.json:
        print(json.dumps(record))
    else:
        print(f"w_center_coefficient  {out.w_center_coefficient:.8e}   (w_c D / (q a^4))")
        print(f"reference             {out.reference:.8e}   ({record['reference_source']})")
        print(f"rel_error             {out.rel_error:+.3e}")
        print(f"dofs {out.dofs}, wall_s {out.wall_s:.2f}")
    return 0


def disc(args: argparse.Namespace) -> int:
    """The disc under uniform radial compression: N_cr a^2 / D."""
    from validation import disc_buckling as disc_case

    with user_input():
        out = disc_case.run(args.bc, args.nu, args.refinements)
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


def lame_threshold(args: argparse.Namespace) -> int:
    """The tension ratio at which the flat Lamé annulus first compresses."""
    from validation import lame_threshold as threshold_case

    if not (args.w > 0 and args.n_r >= 2 and args.n_theta >= 8):
        raise UsageError(f"need --w > 0, --n-r >= 2 and --n-theta >= 8, got {args.w}, "
                         f"{args.n_r}, {args.n_theta}")
    out = threshold_case.run(args.w, args.n_r, args.n_theta)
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


def add(commands) -> None:
    """Add ``validate`` and its cases to the subcommands ``commands``."""
    from ..engine.material import PAPER_POISSON_RATIO, PAPER_YOUNG_MODULUS
    from ..engine.space import BENDING_ELEMENTS

    bending = tuple(BENDING_ELEMENTS)
    validate = commands.add_parser("validate", help="run a validation case with a known answer")
    cases = validate.add_subparsers(dest="case", required=True, parser_class=Parser)
    roll_up = cases.add_parser("cylinder", help="roll a 1 x 2 pi sheet into a unit cylinder")
    roll_up.add_argument("--nu", type=finite, default=PAPER_POISSON_RATIO, help="Poisson ratio")
    roll_up.add_argument("--t", type=finite, default=1e-3, help="thickness (m)")
    roll_up.add_argument("--E", type=finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    roll_up.add_argument("--order", type=int, choices=(1, 2, 3), default=3, help="membrane order")
    roll_up.add_argument("--bending", choices=bending, default="morley", help="bending element")
    roll_up.add_argument("--json", action="store_true", help="print one JSON object")
    roll_up.add_argument("--kinematics", choices=("fvk", "exact"), default="fvk",
                         help="FvK (default) or geometrically exact (docs/exact.md)")
    roll_up.add_argument("--roll", type=finite, default=None,
                         help="with --kinematics exact only: fraction of the full 2 pi roll "
                         "(default 1, which closes it)")
    roll_up.set_defaults(handler=cylinder)

    threshold = cases.add_parser("lame-threshold",
                                 help="tension ratio at which the flat Lame annulus compresses")
    threshold.add_argument("--w", type=finite, default=1.0, help="annulus width (default 1)")
    threshold.add_argument("--n-r", type=int, default=8, help="element rows (default 8)")
    threshold.add_argument("--n-theta", type=int, default=96, help="element columns (default 96)")
    threshold.add_argument("--json", action="store_true", help="print one JSON object")
    threshold.set_defaults(handler=lame_threshold)

    compressed = cases.add_parser("disc-buckling",
                                  help="disc under uniform radial compression: N_cr a^2 / D")
    compressed.add_argument("--bc", choices=("clamped", "simple"), default="clamped",
                            help="rim condition")
    compressed.add_argument("--nu", type=finite, default=PAPER_POISSON_RATIO,
                            help="Poisson ratio")
    compressed.add_argument("--refinements", type=int, default=5, help="mesh refinements (>= 1)")
    compressed.add_argument("--json", action="store_true", help="print one JSON object")
    compressed.set_defaults(handler=disc)

    strip = cases.add_parser("cantilever", help="roll a clamped strip by its end (exact)")
    strip.add_argument("--kinematics", choices=("fvk", "exact"), default="exact",
                       help="must be exact")
    strip.add_argument("--nu", type=finite, default=0.0, help="Poisson ratio")
    strip.add_argument("--t", type=finite, default=1e-3, help="thickness (m)")
    strip.add_argument("--E", type=finite, default=PAPER_YOUNG_MODULUS, help="Young modulus")
    strip.add_argument("--levels", type=int, default=4, help="load levels up to 2 pi")
    strip.add_argument("--json", action="store_true", help="print one JSON object")
    strip.set_defaults(handler=cantilever)

    square = cases.add_parser("plate", help="uniformly loaded unit square, linear Kirchhoff")
    square.add_argument("--bending", choices=bending, default="dkt", help="bending element")
    square.add_argument("--bc", choices=("clamped", "simple"), default="clamped",
                        help="edge condition")
    square.add_argument("--nu", type=finite, default=0.3, help="Poisson ratio")
    square.add_argument("--n", type=int, default=16, help="elements per side")
    square.add_argument("--json", action="store_true", help="print one JSON object")
    square.set_defaults(handler=plate)
