"""Run time against error: the cylinder roll-up and the representative sample's sector.

The report (``report.md``, ``report.json`` and ``work_precision.png``) gives wall time,
Newton iterations per accepted step, the time split and peak memory, on this machine, with
fixed seeds, and the coarsest mesh within 1 % of the finest.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from .common import PAPER_CORE_SECONDS, REPRESENTATIVE, cylinder_case, isolated, machine, scene_case
from .speed import speed_markdown, speed_report


def run_bench(out: Path, quick: bool) -> dict:
    """Run every case and write ``report.json``, ``report.md`` and the plots into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    report: dict = {"machine": machine(), "quick": quick}
    meshes = [(4, 2), (8, 4), (16, 8)] if quick else [(4, 2), (8, 4), (16, 8), (32, 16)]
    report["cylinder"] = [isolated(cylinder_case, order=o, nx=nx, ny=ny, t=t)
                          for t in ((1e-3,) if quick else (1e-3, 1e-4))
                          for o in (2, 3) for nx, ny in meshes]
    # Multiples of 4, so that the outer region r - 1 >= w/4 is a union of element rows.
    resolutions = [8, 12, 16, 24] if quick else [8, 12, 16, 24, 32, 48]
    report_at = 0.1 if quick else 0.2
    sector = [isolated(scene_case, delta_max=report_at if quick else 0.267, report_at=report_at,
                       n_r=n, n_theta=25 * n, sector=1, **REPRESENTATIVE) for n in resolutions]
    reference = sector[-1].get("energy_outer_at")
    for case, n in zip(sector, resolutions, strict=True):
        case["elements_per_wavelength"] = n
        if reference and case.get("energy_outer_at") and case is not sector[-1]:
            case["energy_error"] = abs(case["energy_outer_at"] - reference) / reference
    report["representative_sector"] = {"report_at": report_at, "cases": sector}
    accurate = [c for c in sector[:-1] if c.get("energy_error", 1.0) <= 0.01]
    report["one_percent_resolution"] = accurate[0]["elements_per_wavelength"] if accurate else None
    report["speed"] = speed_report(quick)
    if not quick:
        report["representative_full"] = isolated(
            scene_case, delta_max=0.267, n_r=16, n_theta=400, **REPRESENTATIVE)
        report["thin_wide_sector"] = isolated(
            scene_case, delta_max=0.267, w=1.67, t=1.33e-4, imperfection="mode 35",
            amplitude=5.0, n_r=30, n_theta=35 * 20, sector=1)
    report["wall_s"] = time.perf_counter() - tic
    (out / "report.json").write_text(json.dumps(report, indent=1, default=float))
    (out / "report.md").write_text(markdown(report))
    _plots(report, out)
    return report


def failed_cases(report: dict) -> list[str]:
    """``"<part>: <error>"`` of every case of a :func:`run_bench` report that raised."""
    parts = [(f"cylinder P{c.get('order')} {c.get('nx')}x{c.get('ny')} t={c.get('t')}", c)
             for c in report.get("cylinder", [])]
    parts += [(f"representative sector, {c.get('elements_per_wavelength')} per wavelength", c)
              for c in report.get("representative_sector", {}).get("cases", [])]
    parts += [(f"speed {key}", c) for key, c in (report.get("speed") or {}).items()]
    parts += [(key.replace("_", " "), report[key])
              for key in ("representative_full", "thin_wide_sector") if report.get(key)]
    return [f"{label}: {case['error']}" for label, case in parts
            if isinstance(case, dict) and "error" in case]


def markdown(report: dict) -> str:
    """The report as Markdown tables."""
    m = report["machine"]
    lines = [f"# annulus bench{' --quick' if report['quick'] else ''}", "",
             f"Machine: {m['platform']}, {m['cores']} cores, Python {m['python']}, numpy "
             f"{m['numpy']}, linear solver `{m['linear_solver']}`. Total {report['wall_s']:.0f} s.",
             "", "## (a) Cylinder rolling, nu = 0: energy error against wall time", "",
             "| t | order | mesh | rel. error | wall s | Newton median | peak MB |",
             "|---|---|---|---|---|---|---|"]
    for c in report["cylinder"]:
        lines.append(f"| {c['t']:g} | P{c['order']} | {c['nx']}x{c['ny']} | {c['rel_error']:.2e} "
                     f"| {c['wall_s']:.2f} | {c['newton_median']:g} | {c['peak_rss_mb']:.0f} |")
    sector = report["representative_sector"]
    lines += ["", f"## (b) Representative sample (w = 1, t = 6.67e-4, m = 25) as a one-wavelength "
              f"sector; outer-region energy at Delta = {sector['report_at']}", "",
              "| elements/wavelength = n_r | DOFs | steps | wall s | Newton median/max | "
              "assembly / solve / measure / other s | energy error | peak MB |",
              "|---|---|---|---|---|---|---|---|"]
    for c in sector["cases"]:
        if "error" in c:
            lines.append(f"| {c.get('elements_per_wavelength')} | failed: {c['error']} |")
            continue
        split = " / ".join(f"{c['split_s'][k]:.1f}" for k in ("assembly", "solve", "measure",
                                                               "other"))
        err = c.get("energy_error")
        lines.append(f"| {c['elements_per_wavelength']} | {c['dofs']} | {c['steps']} | "
                     f"{c['wall_s']:.1f} | {c['newton_median']:g}/{c['newton_max']} | {split} | "
                     f"{'reference' if err is None else f'{err:.2e}'} | {c['peak_rss_mb']:.0f} |")
    lines += ["", f"Coarsest resolution within 1 % of the finest: "
              f"{report['one_percent_resolution']} elements per wavelength.", ""]
    for key, title in (("representative_full", "Representative sample, full annulus"),
                       ("thin_wide_sector", "Thinnest, widest sheet (t = 1.33e-4, w = 1.67), "
                                            "m = 35 sector")):
        c = report.get(key)
        if not c:
            continue
        if "error" in c:
            lines += [f"## {title}", "", f"failed: {c['error']}", ""]
            continue
        ratio = PAPER_CORE_SECONDS / (c["wall_s"] * m["cores"])
        lines += [f"## {title}", "", f"{c['dofs']} DOFs, {c['steps']} steps, wall "
                  f"{c['wall_s']:.0f} s, Newton median {c['newton_median']:g}, peak "
                  f"{c['peak_rss_mb']:.0f} MB; paper's average Abaqus run / this run "
                  f"(core-seconds, counting {m['cores']} cores) = {ratio:.0f}. Final: "
                  f"{json.dumps(c['final'], default=float)}", ""]
    lines += speed_markdown(report.get("speed"))
    return "\n".join(lines) + "\n"


def _plots(report: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for t in sorted({c["t"] for c in report["cylinder"]}):
        for order in (2, 3):
            sel = [c for c in report["cylinder"] if c["t"] == t and c["order"] == order]
            left.loglog([c["wall_s"] for c in sel], [max(c["rel_error"], 1e-16) for c in sel],
                        "o-", label=f"P{order}, t={t:g}")
    left.set_xlabel("wall time (s)")
    left.set_ylabel("relative energy error")
    left.set_title("cylinder, nu = 0")
    left.legend(fontsize=8)
    cases = [c for c in report["representative_sector"]["cases"] if c.get("energy_error")]
    right.loglog([c["wall_s"] for c in cases], [c["energy_error"] for c in cases], "s-")
    for c in cases:
        right.annotate(str(c["elements_per_wavelength"]), (c["wall_s"], c["energy_error"]))
    right.axhline(0.01, color="k", ls=":", lw=0.8)
    right.set_xlabel("wall time (s)")
    right.set_ylabel("outer-energy error vs finest")
    right.set_title("representative sample, sector")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "work_precision.png", dpi=120)
    plt.close(fig)

