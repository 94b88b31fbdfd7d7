"""The ``annulus`` command line.

Every user error ends with one line on stderr naming the offending input and
exit code 2; no traceback is shown for bad input (:mod:`annulus.cli.errors`).
One module per command: :mod:`~annulus.cli.validate`, :mod:`~annulus.cli.model`,
:mod:`~annulus.cli.run` (its flags in :mod:`~annulus.cli.flags`),
:mod:`~annulus.cli.sweep`, :mod:`~annulus.cli.buckle`, :mod:`~annulus.cli.bench` and
:mod:`~annulus.cli.figure`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import bench, buckle, figure, model, run, sweep, validate
from .errors import Parser, UsageError, report

__all__ = ["UsageError", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``annulus`` command."""
    parser = Parser(prog="annulus", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in (validate, model, run, sweep, buckle, bench, figure):
        command.add(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``annulus`` console script; returns the exit code."""
    try:
        args = build_parser().parse_args(argv)
        return args.handler(args)
    except UsageError as err:
        return report(err)
    except KeyboardInterrupt:
        print("annulus: interrupted", file=sys.stderr)
        return 130
    except MemoryError:  # e.g. a mesh too large to set up; a run's own steps are kept by run
        print("annulus: out of memory; try a coarser mesh or a sector", file=sys.stderr)
        return 1
