"""Fig. 4c's inner slope on two meshes, extrapolated in the element size.

In exact kinematics the inner rim's flanks follow cos alpha = 1 - Delta on every mesh, but
the paper's measure alpha_in (zero crossing to adjacent crest, ``slope_angles``) reads the
crests, which one element rounds: it rises with the mesh as the crests sharpen
(docs/exact_comparison.md: 40.04, 40.76, 41.05, 41.57, 41.89 degrees at 8, 12, 16, 24, 32
elements per wavelength on the representative sample).  A rounding over one element of
size h ~ 1/N lowers it by O(h), so two meshes N1 < N2 give the extrapolation

    alpha_in(inf) ~ (N2 alpha_in(N2) - N1 alpha_in(N1)) / (N2 - N1),

and the pair's error is read where a longer series exists: on the representative sample the
pairs of the series above extrapolate to 42.20 (8-12), 41.92 (12-16), 42.06 (8-16), 42.38
(12-24), 42.61 (16-24), 42.85 (24-32) degrees, against 42.86 for cos alpha = 1 - Delta at
Delta = 0.267: the coarse pairs fall short by 0.7-0.9 degrees, and the rate is not
settled below 24 per wavelength.

Input: the output folders of ``annulus figure 4c --kinematics exact
--elements-per-wavelength N`` (or ``figure all``) at two meshes.  For every sample of Fig. 4b
run in both, the final alpha_in on each mesh, the extrapolation and its difference from
cos alpha = 1 - Delta; over the samples, their mean and standard deviation.

Run: ``python -m validation.alpha_in_extrapolation COARSE_DIR FINE_DIR [--out JSON]``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

import model


def final_alpha_in(folder: Path) -> tuple[int, dict[tuple, tuple[float, float]]]:
    """The mesh (elements per wavelength) of a Fig. 4c folder and, per sample (w, t, m),
    its last (Delta, alpha_in)."""
    record = json.loads((Path(folder) / "fig4c.json").read_text())
    if record.get("kinematics") != "exact":
        raise ValueError(f"{folder}/fig4c.json is in {record.get('kinematics')} kinematics, "
                         f"not exact")
    samples = {(s["w"], s["t"], s["m"]): (s["delta"][-1], s["alpha_in"][-1])
               for s in record["series"]}
    return int(record["elements_per_wavelength"]), samples


def extrapolate(n1: int, a1: float, n2: int, a2: float) -> float:
    """The O(1/N) extrapolation of two values at ``n1 < n2`` elements per wavelength."""
    return (n2 * a2 - n1 * a1) / (n2 - n1)


def table(coarse: Path, fine: Path) -> dict:
    """Per-sample values (radians) and their summary against cos alpha = 1 - Delta."""
    (n1, s1), (n2, s2) = final_alpha_in(coarse), final_alpha_in(fine)
    if n1 >= n2:
        raise ValueError(f"the first folder's mesh ({n1} per wavelength) must be coarser than "
                         f"the second's ({n2})")
    rows = []
    for key in sorted(set(s1) & set(s2)):
        (d1, a1), (d2, a2) = s1[key], s2[key]
        if not math.isclose(d1, d2, rel_tol=1e-9):
            raise ValueError(f"sample {key} ends at Delta = {d1:g} and {d2:g}")
        limit = extrapolate(n1, a1, n2, a2)
        rows.append({"w": key[0], "t": key[1], "m": key[2], "delta": d1, "alpha_in_coarse": a1,
                     "alpha_in_fine": a2, "alpha_in_extrapolated": limit,
                     "cos_rule": float(model.alpha_in(d1)),
                     "difference": limit - float(model.alpha_in(d1))})
    if not rows:
        raise ValueError(f"no sample of Fig. 4b is in both {coarse} and {fine}")
    diff = np.array([r["difference"] for r in rows])
    return {"meshes": [n1, n2], "rows": rows, "difference_mean": float(diff.mean()),
            "difference_std": float(diff.std(ddof=1)) if diff.size > 1 else math.nan}


def markdown(data: dict) -> str:
    """The table in degrees."""
    n1, n2 = data["meshes"]
    lines = [f"| w | t | m | Δ | α_in ({n1}) | α_in ({n2}) | extrapolated | cos α = 1 − Δ | "
             "difference |", "|" + "---|" * 9]
    for r in data["rows"]:
        lines.append(f"| {r['w']:g} | {r['t']:g} | {r['m']} | {r['delta']:.3g} | "
                     + " | ".join(f"{math.degrees(r[k]):.2f}" for k in (
                         "alpha_in_coarse", "alpha_in_fine", "alpha_in_extrapolated",
                         "cos_rule", "difference")) + " |")
    lines.append(f"\nDifference over {len(data['rows'])} samples: mean "
                 f"{math.degrees(data['difference_mean']):+.2f}°, standard deviation "
                 f"{math.degrees(data['difference_std']):.2f}°.")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m validation.alpha_in_extrapolation COARSE_DIR FINE_DIR [--out JSON]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("coarse", help="figure folder of the coarser mesh")
    parser.add_argument("fine", help="figure folder of the finer mesh")
    parser.add_argument("--out", default=None, help="write the table's data here (JSON)")
    args = parser.parse_args(argv)
    try:
        data = table(Path(args.coarse), Path(args.fine))
        if args.out:
            Path(args.out).write_text(json.dumps(data, indent=1))
    except (OSError, ValueError, KeyError) as err:
        print(f"alpha_in_extrapolation: error: {err}", file=sys.stderr)
        return 2
    print(markdown(data))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
