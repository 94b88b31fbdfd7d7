"""``annulus bench``: five studies of run time, error and robustness, one module each.

- :mod:`~annulus.bench.work_precision` -- run time against error (``annulus bench``):
  the cylinder roll-up and the representative sample's sector, with the speed targets;
- :mod:`~annulus.bench.speed` -- the speed targets and the cost of one Newton iteration;
- :mod:`~annulus.bench.stress` -- the stress matrix (``annulus bench --stress``,
  docs/robustness.md);
- :mod:`~annulus.bench.elements` -- the bending-element study (``annulus bench
  --elements``, docs/elements.md);
- :mod:`~annulus.bench.exact` -- exact kinematics against FvK per Newton iteration
  (``annulus bench --exact``, docs/performance.md).

:mod:`~annulus.bench.common` holds what they share: every case runs in its own process so
that its peak memory (``ru_maxrss``) is its own; timing is reported, never asserted.
"""

from __future__ import annotations

from .common import (
    PAPER_CORE_SECONDS,
    REPRESENTATIVE,
    THICKNESSES,
    WIDTHS,
    cylinder_case,
    isolated,
    machine,
    scene_case,
)
from .elements import (
    ELEMENT_PAIRS,
    ELEMENT_REFERENCE,
    element_case,
    element_cases,
    elements_markdown,
    run_elements,
)
from .exact import EXACT_CASES, exact_markdown, run_exact
from .speed import (
    SPEED_RESIDENT_MB,
    newton_phases,
    newton_phases_case,
    speed_case,
    speed_markdown,
    speed_report,
)
from .stress import failed_runs, run_stress, stress_case, stress_markdown, stress_mode, stress_runs
from .work_precision import failed_cases, markdown, run_bench

__all__ = [
    "ELEMENT_PAIRS", "ELEMENT_REFERENCE", "EXACT_CASES", "PAPER_CORE_SECONDS", "REPRESENTATIVE",
    "SPEED_RESIDENT_MB", "THICKNESSES", "WIDTHS", "cylinder_case", "element_case", "element_cases",
    "elements_markdown", "exact_markdown", "failed_cases", "failed_runs", "isolated", "machine",
    "markdown", "newton_phases", "newton_phases_case", "run_bench", "run_elements", "run_exact",
    "run_stress", "scene_case", "speed_case", "speed_markdown", "speed_report", "stress_case",
    "stress_markdown", "stress_mode", "stress_runs",
]
