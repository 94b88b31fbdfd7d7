"""``annulus bench``: the benchmark studies of :mod:`annulus.bench`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import user_input


def _failures(label: str, failed: list[str]) -> int:
    """Name every failed case on stderr; exit code 1 if there is one, else 0."""
    for text in failed:
        print(f"annulus: bench: {label} {text}", file=sys.stderr)
    return 1 if failed else 0


def bench(args: argparse.Namespace) -> int:
    """Run the chosen study into ``--out``; exit 1 if a case failed or a check did not pass."""
    from ..bench import failed_cases, failed_runs, run_bench, run_elements, run_exact, run_stress
    from ..io import check_writable

    out = Path(args.out)
    with user_input():
        # A report folder holds no run of its own (and the element study continues from its
        # log there), so only whether it can be a writable folder is checked.
        check_writable(out)
    if args.elements:
        report = run_elements(out, quick=args.quick)
        print(f"{out}/elements.md written ({len(report['rows'])} cases)")
        return _failures("case", [f"{r.get('kind')} {r.get('bending')}+P{r.get('order')}: "
                                  f"{r['error']}" for r in report["rows"] if "error" in r])
    if args.exact:
        report = run_exact(out, quick=args.quick)
        print(f"{out}/exact.md written: exact/FvK per Newton iteration {report['ratio']:.2f}")
        return 0
    if args.stress:
        rows = run_stress(out, quick=args.quick)
        failed = failed_runs(rows)
        print(f"{out}/stress.md written: {len(rows)} runs, {len(failed)} failed checks")
        return _failures("run", [
            f"{r.get('label')}: " + (r.get("error") or r.get("failure") or ", ".join(
                k for k, ok in r.get("checks", {}).items() if not ok) or "no checks")
            for r in failed])
    report = run_bench(out, quick=args.quick)
    print(f"{out}/report.md written ({report['wall_s']:.0f} s)")
    return _failures("case", failed_cases(report))


def add(commands) -> None:
    """Add ``bench`` to the subcommands ``commands``."""
    parser = commands.add_parser(
        "bench", help="benchmarks: run time against error",
        description="Run time against error (default), the stress matrix (--stress), the "
        "bending-element study (--elements) or exact kinematics against FvK (--exact). Exit "
        "code 1 if a case failed or a stress check did not pass (the report names them).")
    parser.add_argument("--quick", action="store_true", help="small cases (under 5 minutes)")
    study = parser.add_mutually_exclusive_group()
    study.add_argument("--stress", action="store_true",
                       help="the stress matrix (docs/robustness.md)")
    study.add_argument("--elements", action="store_true",
                       help="the bending-element study (docs/elements.md)")
    study.add_argument("--exact", action="store_true",
                       help="CPU per Newton iteration, exact against FvK at equal unknowns "
                       "(docs/performance.md)")
    parser.add_argument("--out", default="bench", help="report folder")
    parser.set_defaults(handler=bench)
