"""Does a pattern that is not exactly periodic raise the outer energy?  Full annulus against
the periodic state of the same m.

The paper's sheets are full annuli whose m the dynamics selected; ours for Fig. 5 are
one-wavelength sectors, exactly periodic.  If the wrinkles of a full annulus have widths
lambda_i spread about their mean, and each wrinkle's bending energy scales as 1/lambda_i at
a fixed contraction (its curvature ~ 1/lambda_i over an area ~ lambda_i), the energy rises
over the periodic state's by the factor

    F = (1/N) sum_i lambda_bar / lambda_i = 1 + CV^2 + O(CV^3),

with CV the coefficient of variation of the lambda_i.  This script measures CV and F on
the rims of complete full-annulus runs (the dynamic runs of ``validation.wavenumber_arrest``
that end at rest at the ramp's end) and compares the outer-region energy ``U_sim``
(bending + stretching over ``r - 1 >= w/4``, Fig. 5's) with that of the periodic state at
the same m, t, w, Delta and mesh rows, and so does ``U_<kappa^2>`` (the cone's formula
on the measured outer-rim curvature, Fig. 5's): a quasi-static one-wavelength sector (``sector 1``,
``mode m`` at the run's imperfection amplitude), on the two sector meshes whose columns per
wavelength, ``floor`` and ``ceil`` of ``n_theta / m``, bracket the full run's, and
interpolated linearly to it.

Wavelengths: the zero crossings theta_k of the height w on a node ring (linear between
nodes), k = 1 .. 2m round the circle; each wrinkle spans two half-waves,
lambda_k = theta_(k+2) - theta_k (mod 2 pi), one per crossing.  The rings are the inner rim
(r = 1) and the outer rim (r = 1 + w).

Run: ``python -m validation.wavelength_spread RUN_DIR ... [--out DIR]``.  Writes
``DIR/spread.json`` and ``DIR/spread.csv`` and prints the table; the sector runs are in
``DIR/periodic_{run}_{columns}`` and a complete one with the same scene is read instead of
rerun.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import meshio
import numpy as np

from annulus.scenes.scene import load_scene
from annulus.simulation import run_scene
from validation.wavenumber_convergence import finished_run

COLUMNS = ["run", "t", "w", "n_r", "n_theta", "delta", "m", "kinetic_ratio", "cv_inner",
           "factor_inner", "cv_outer", "factor_outer", "u_sim", "u_sim_periodic",
           "periodic_columns", "u_sim_periodic_each", "excess", "u_kappa",
           "u_kappa_periodic", "kappa_excess"]


def crossings(theta: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The zero crossings of ``z`` on a closed ring at angles ``theta`` (any order), linear
    between neighbours, in increasing angle in [0, 2 pi)."""
    order = np.argsort(theta)
    a, za = theta[order], z[order]
    b, zb = np.roll(a, -1), np.roll(za, -1)
    b = np.where(b <= a, b + 2 * np.pi, b)  # the segment that closes the ring
    cut = np.flatnonzero((za >= 0) != (zb >= 0))  # a node at zero counts as positive
    return np.sort((a[cut] - za[cut] * (b[cut] - a[cut]) / (zb[cut] - za[cut])) % (2 * np.pi))


def wavelengths(theta_k: np.ndarray) -> np.ndarray:
    """One wrinkle width per crossing: ``theta_(k+2) - theta_k`` round the circle."""
    if theta_k.size < 4 or theta_k.size % 2:
        raise ValueError(f"a wrinkled ring has an even number >= 4 of zero crossings, "
                         f"got {theta_k.size}")
    return (np.roll(theta_k, -2) - theta_k) % (2 * np.pi)


def spread(lam: np.ndarray) -> tuple[float, float]:
    """CV of the widths, and the factor ``(1/N) sum mean / lambda_i`` of a 1/lambda energy."""
    mean = float(lam.mean())
    return float(lam.std() / mean), float(np.mean(mean / lam))


def rim_spread(folder: Path, w: float) -> dict[str, tuple[float, float]]:
    """CV and factor on the inner and outer rims of the run's final field."""
    field = meshio.read(folder / "final.vtu")
    x, y = field.points[:, 0], field.points[:, 1]
    r, theta, z = np.hypot(x, y), np.arctan2(y, x), field.point_data["w"]
    out = {}
    for name, radius in (("inner", 1.0), ("outer", 1.0 + w)):
        ring = np.abs(r - radius) < 1e-9 * radius
        out[name] = spread(wavelengths(crossings(theta[ring], z[ring])))
    return out


def outer_energy(step: dict) -> float:
    """``U_sim`` of a step record: bending + stretching over ``r - 1 >= w/4`` (J)."""
    return step["energy"]["bending_outer"] + step["energy"]["stretching_outer"]


def energies(step: dict) -> tuple[float, float]:
    """``U_sim`` and ``U_<kappa^2>`` (the cone formula on the measured outer-rim curvature,
    Fig. 5's) of a step record (J)."""
    return outer_energy(step), step["model"]["U_kappa_measured"]


def periodic(params: dict, m: int, columns: int, delta: float,
             folder: Path) -> tuple[float, float]:
    """:func:`energies` at ``delta`` of the quasi-static one-wavelength sector of ``params``'
    sheet at ``mode m`` with ``columns`` element columns per wavelength, run in ``folder``."""
    scene = load_scene(None, {
        key: params[key] for key in ("w", "t", "E", "nu", "n_r", "amplitude", "membrane_order",
                                     "bending", "kinematics")} | {
        "imperfection": f"mode {m}", "sector": 1, "n_theta": columns * m, "delta_max": delta})
    record = finished_run(folder, scene) or run_scene(scene, folder, overwrite=True)
    if record["status"] != "complete":
        raise ValueError(f"the periodic sector in {folder} did not complete: {record['reason']}")
    return energies(record["steps"][-1])


def row(folder: Path, out: Path) -> dict:
    """The table row of one complete full-annulus run."""
    record = json.loads((folder / "result.json").read_text())
    params = record["params"]
    if record["status"] != "complete" or params.get("sector") is not None:
        raise ValueError(f"{folder} is not a complete full-annulus run "
                         f"(status {record['status']}, sector {params.get('sector')})")
    last = [s for s in record["steps"] if "energy" in s and isinstance(s["energy"], dict)][-1]
    if last is not record["steps"][-1]:
        raise ValueError(f"{folder}: its last step has no full measurement")
    m, delta, n_theta = int(last["m"]), float(last["delta"]), int(params["n_theta"])
    rims = rim_spread(folder, params["w"])
    per = n_theta / m
    each = {c: periodic(params, m, c, delta, out / f"periodic_{folder.name}_{c}")
            for c in sorted({math.floor(per), math.ceil(per)})}
    if len(each) == 1:
        u_periodic = next(iter(each.values()))
    else:
        (c0, u0), (c1, u1) = each.items()
        u_periodic = tuple(a + (b - a) * (per - c0) / (c1 - c0)
                           for a, b in zip(u0, u1, strict=True))
    u_sim, u_kappa = energies(last)
    return {"run": folder.name, "t": params["t"], "w": params["w"], "n_r": params["n_r"],
            "n_theta": n_theta, "delta": delta, "m": m,
            "kinetic_ratio": last.get("kinetic_ratio"),
            "cv_inner": rims["inner"][0], "factor_inner": rims["inner"][1],
            "cv_outer": rims["outer"][0], "factor_outer": rims["outer"][1],
            "u_sim": u_sim, "u_sim_periodic": u_periodic[0], "periodic_columns": list(each),
            "u_sim_periodic_each": [u[0] for u in each.values()],
            "excess": u_sim / u_periodic[0] - 1, "u_kappa": u_kappa,
            "u_kappa_periodic": u_periodic[1], "kappa_excess": u_kappa / u_periodic[1] - 1}


def fit(rows: list[dict]) -> dict | None:
    """Least squares ``excess = a + b (F_outer - 1)`` over the rows, with standard errors
    from the residuals; None below three rows."""
    if len(rows) < 3:
        return None
    x = np.array([r["factor_outer"] - 1 for r in rows])
    y = np.array([r["excess"] for r in rows])
    design = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    dof = len(rows) - 2
    sigma2 = float(np.sum((y - design @ coef) ** 2) / dof) if dof else math.nan
    se = np.sqrt(np.diag(sigma2 * np.linalg.inv(design.T @ design)))
    return {"runs": len(rows), "intercept": float(coef[0]), "intercept_se": float(se[0]),
            "slope": float(coef[1]), "slope_se": float(se[1]),
            "excess_mean": float(y.mean()), "excess_min": float(y.min()),
            "excess_max": float(y.max()), "cv_outer_max": max(r["cv_outer"] for r in rows)}


def table(rows: list[dict]) -> str:
    """The markdown table of the rows."""
    lines = ["| run | t | w | Δ | m | K/E | CV inner | CV outer | F outer − 1 | U_sim (J) | "
             "U_sim periodic (J) | U_sim / periodic − 1 | U_⟨κ²⟩ / periodic − 1 |",
             "|" + "---|" * 13]
    for r in rows:
        lines.append(
            f"| {r['run']} | {r['t']:g} | {r['w']:g} | {r['delta']:.3g} | {r['m']} | "
            f"{r['kinetic_ratio']:.1e} | {r['cv_inner']:.3f} | {r['cv_outer']:.3f} | "
            f"{r['factor_outer'] - 1:.4f} | {r['u_sim']:.5e} | {r['u_sim_periodic']:.5e} | "
            f"{r['excess']:+.4f} | {r['kappa_excess']:+.4f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m validation.wavelength_spread RUN_DIR ... [--out DIR]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="folders of complete full-annulus runs")
    parser.add_argument("--out", default="runs/spread", help="table and sector runs here")
    args = parser.parse_args(argv)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        rows = [row(Path(folder), out) for folder in args.runs]
    except (OSError, ValueError, KeyError, meshio.ReadError) as err:
        print(f"wavelength_spread: error: {err}", file=sys.stderr)
        return 2
    fitted = fit(rows)
    (out / "spread.json").write_text(json.dumps({"rows": rows, "fit": fitted}, indent=1))
    with open(out / "spread.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    print(table(rows))
    if fitted:
        print(f"excess = {fitted['intercept']:+.4f} (± {fitted['intercept_se']:.4f}) + "
              f"{fitted['slope']:.2f} (± {fitted['slope_se']:.2f}) (F_outer - 1) over "
              f"{fitted['runs']} runs; excess {fitted['excess_min']:+.4f} to "
              f"{fitted['excess_max']:+.4f}, mean {fitted['excess_mean']:+.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
