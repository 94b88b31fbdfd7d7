"""alpha_in of FvK and exact runs of one scene on a series of meshes (docs/exact_comparison.md).

One FvK and one exact run per mesh, e.g. the narrow, strongly splayed case at 12, 16 and
24 elements per wavelength::

    for n in 12 16 24; do
        annulus run --w 0.33 --t 2.67e-3 --imperfection "mode 7" --sector 1 \\
            --elements-per-wavelength $n --out runs/narrow${n}_fvk
        annulus run --w 0.33 --t 2.67e-3 --imperfection "mode 7" --sector 1 \\
            --elements-per-wavelength $n --kinematics exact --out runs/narrow${n}_exact
    done
    python -m validation.exact_mesh_series 12 runs/narrow12_fvk runs/narrow12_exact \\
        16 runs/narrow16_fvk runs/narrow16_exact 24 runs/narrow24_fvk runs/narrow24_exact

prints a markdown table: at each contraction of
:data:`validation.exact_side_by_side.TABLE_DELTAS` (steps interpolated linearly in Delta),
``alpha_in`` (the paper's zero crossing to adjacent crest) of both kinematics on every
mesh, against ``cos alpha = 1 - Delta`` and FvK's isometry
``tan alpha = sqrt(2 Delta) / (1 - Delta)``; then the rim flank slope of each final state
(:func:`validation.exact_side_by_side.rim_flank_slope`).
"""

from __future__ import annotations

import argparse
import math

from validation.exact_side_by_side import TABLE_DELTAS, at, load, rim_flank_slope, series


def table(meshes: list[tuple[str, str, str]], deltas: tuple[float, ...] = TABLE_DELTAS) -> str:
    """Markdown table of ``alpha_in`` (degrees) for ``(label, fvk_folder, exact_folder)``."""
    data = [(label, series(load(fvk)), series(load(exact))) for label, fvk, exact in meshes]
    head = ["Δ", *(f"{kind} {label}" for label, _, _ in meshes for kind in ("FvK", "exact")),
            "cos α = 1 − Δ", "FvK isometry"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for delta in deltas:
        values = [at(d, delta) for _, f, e in data for d in (f, e)]
        if all(math.isnan(v["alpha_in"]) for v in values):
            continue
        reference = next(v for v in values if not math.isnan(v["alpha_in"]))
        cells = [f"{math.degrees(v['alpha_in']):.2f}" for v in values]
        cells += [f"{math.degrees(reference[k]):.2f}" for k in ("alpha_in_cos", "alpha_in_fvk")]
        lines.append(f"| {delta:g} | " + " | ".join(cells) + " |")
    flanks = [f"{math.degrees(rim_flank_slope(folder)):.2f}"
              for _, fvk, exact in meshes for folder in (fvk, exact)]
    lines.append("| rim flank slope, last step | " + " | ".join(flanks) + " | | |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m validation.exact_mesh_series LABEL FVK_RUN EXACT_RUN [LABEL FVK EXACT ...]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="triples: mesh label, FvK run, exact run")
    args = parser.parse_args(argv)
    if len(args.runs) % 3:
        parser.error("give the runs as triples: LABEL FVK_RUN EXACT_RUN")
    triples = [tuple(args.runs[i:i + 3]) for i in range(0, len(args.runs), 3)]
    print(table(triples))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
