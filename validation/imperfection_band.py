"""Which wavenumber does the imperfection select?  m against the imperfection's mode band.

Full annuli (w = 1) loaded quasi-statically from a seeded ``random`` imperfection whose
modes lie in a band ``[m_lo, m_hi]``, and from single ``mode M`` imperfections, at two
amplitudes.  Prints a Markdown table of the wavenumber on the outer rim at a few
contractions.  The results are discussed in ``docs/observables.md``.

Run: ``python -m validation.imperfection_band`` (several minutes on 2 cores).
"""

from __future__ import annotations

import sys
import time

from annulus.observe.measurements import measure
from annulus.scenes import InnerLame, Scene

CASES = [
    dict(imperfection="random", mode_band=(2, 40), amplitude=5.0),
    dict(imperfection="random", mode_band=(10, 16), amplitude=5.0),
    dict(imperfection="random", mode_band=(20, 30), amplitude=5.0),
    dict(imperfection="mode 12", amplitude=0.5),
    dict(imperfection="mode 12", amplitude=5.0),
    dict(imperfection="random", mode_band=(2, 40), amplitude=0.5),
]
REPORT_AT = (0.002, 0.01, 0.05)


def run_case(case: dict, t: float = 2.67e-3, n_r: int = 8, n_theta: int = 192) -> dict:
    """Follow one case to the last contraction of ``REPORT_AT``; m at each of them."""
    scene = Scene(w=1.0, t=t, n_r=n_r, n_theta=n_theta, delta_max=REPORT_AT[-1], **case)
    setup = InnerLame(scene)
    marks = {}

    def on_step(step):
        for delta in REPORT_AT:
            if delta not in marks and step.load >= delta - 1e-12:
                marks[delta] = measure(setup, step.x, step.load)["m"]

    tic = time.perf_counter()
    print(f"  {case}", file=sys.stderr, flush=True)
    steps = setup.follow(on_step, max_step=0.01)
    return {"marks": marks, "wall_s": time.perf_counter() - tic,
            "snaps": sum(s.snap for s in steps)}


def main() -> None:
    """Run every case and print the table."""
    print("| imperfection | band | amplitude / t | " + " | ".join(
        f"m at Delta = {d:g}" for d in REPORT_AT) + " | snaps | wall s |")
    print("|---" * (5 + len(REPORT_AT)) + "|")
    for case in CASES:
        out = run_case(case)
        band = case.get("mode_band", "-") if case["imperfection"] == "random" else "-"
        marks = " | ".join(str(out["marks"].get(d, "-")) for d in REPORT_AT)
        print(f"| {case['imperfection']} | {band} | {case['amplitude']:g} | {marks} | "
              f"{out['snaps']} | {out['wall_s']:.0f} |", flush=True)


if __name__ == "__main__":
    main()
