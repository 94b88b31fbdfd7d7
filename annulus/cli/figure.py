"""``annulus figure NAME``: one of the paper's figures, or all (:mod:`annulus.figures`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import UsageError, user_input


def figure(args: argparse.Namespace) -> int:
    """Make the figure(s) into ``--out``; their runs go into ``OUT/cases``."""
    from dataclasses import replace

    from ..figures import FIGURES, FULL, QUICK, FigureError, choices, make_figure
    from ..scenes import MIN_ELEMENTS_PER_WAVELENGTH

    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.name != "all" and args.name not in FIGURES:
        raise UsageError(f"unknown figure {args.name!r}; choose one of {choices()}")
    size = replace(QUICK if args.quick else FULL, kinematics=args.kinematics)
    if args.elements_per_wavelength is not None:
        if args.elements_per_wavelength < MIN_ELEMENTS_PER_WAVELENGTH:
            raise UsageError(f"--elements-per-wavelength must be >= "
                             f"{MIN_ELEMENTS_PER_WAVELENGTH}, got {args.elements_per_wavelength}")
        size = replace(size, elements_per_wavelength=args.elements_per_wavelength)
    try:
        with user_input(ValueError, OSError):
            records = make_figure(args.name, Path(args.out), size,
                                  workers=args.workers, scheduler=args.scheduler)
    except FigureError as err:
        print(f"annulus: figure {args.name} failed: {err}", file=sys.stderr)
        return 1
    if records and records[0]["runs"]:
        print(f"runs: {records[0]['runs']}, {records[0]['runs_wall_s']:.0f} s "
              f"({args.out}/catalog.csv)")
    for r in records:
        print(f"{args.out}/fig{r['figure']}.png, .json, .md written ({r['wall_s']:.0f} s)")
    return 0


def add(commands) -> None:
    """Add ``figure`` to the subcommands ``commands``."""
    from ..figures import choices

    parser = commands.add_parser("figure", help="make one of the paper's figures (or all)")
    parser.add_argument("name", help=choices())
    parser.add_argument("--quick", action="store_true", help="coarse mesh, fewest samples")
    parser.add_argument("--out", default="figures", help="output folder (runs in OUT/cases)")
    parser.add_argument("--workers", type=int, default=2, help="local Dask worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="address of a running Dask scheduler to use instead")
    parser.add_argument("--kinematics", choices=("fvk", "exact"), default="fvk",
                        help="kinematics of every run (exact: docs/exact.md)")
    parser.add_argument("--elements-per-wavelength", type=int, default=None, metavar="N",
                        help="mesh of every run (default: the size's, docs/figures.md)")
    parser.set_defaults(handler=figure)
