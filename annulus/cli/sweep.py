"""``annulus sweep``: a parameter sweep of scenes on Dask (:mod:`annulus.sweep`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import UsageError, user_input
from .interrupt import stop_on_signals


def sweep(args: argparse.Namespace) -> int:
    """Run or reuse every case of the spec; the catalog is written after each one."""
    from ..sweep import load_spec, run_sweep

    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    out = Path(args.out if args.out is not None else Path("sweeps") / Path(args.spec).stem)
    with user_input(ValueError, OSError):
        cases = load_spec(args.spec)
    try:
        # SIGTERM (``timeout``, a batch scheduler) stops the sweep as Ctrl-C does: the local
        # cluster is shut down, each stopped case is marked interrupted in its result.json
        # and the catalog (run_sweep), and a rerun resumes it.
        with stop_on_signals(), user_input(ValueError, OSError):
            rows = run_sweep(cases, out, workers=args.workers, scheduler=args.scheduler,
                             quiet=args.quiet)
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


def add(commands) -> None:
    """Add ``sweep`` to the subcommands ``commands``."""
    parser = commands.add_parser("sweep", help="run a parameter sweep of scenes on Dask")
    parser.add_argument("spec", help="sweep spec (TOML: [base], [grid], [[case]])")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="use a running Dask scheduler (tcp://host:8786) instead")
    parser.add_argument("--out", default=None, help="sweep folder (default: sweeps/<spec name>)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=sweep)
