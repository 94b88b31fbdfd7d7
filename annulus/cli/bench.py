"""``annulus bench``: the benchmark studies of :mod:`annulus.bench`."""

from __future__ import annotations

import argparse
from pathlib import Path


def bench(args: argparse.Namespace) -> int:
    """Run the chosen study and write its report into ``--out``."""
    from ..bench import run_bench, run_elements, run_stress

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


def add(commands) -> None:
    """Add ``bench`` to the subcommands ``commands``."""
    parser = commands.add_parser("bench", help="benchmarks: run time against error")
    parser.add_argument("--quick", action="store_true", help="small cases (under 5 minutes)")
    parser.add_argument("--stress", action="store_true",
                        help="the stress matrix (docs/robustness.md)")
    parser.add_argument("--elements", action="store_true",
                        help="the bending-element study (docs/elements.md)")
    parser.add_argument("--out", default="bench", help="report folder")
    parser.set_defaults(handler=bench)
