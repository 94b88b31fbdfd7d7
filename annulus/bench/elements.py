"""The bending-element study (docs/elements.md): each (element, membrane order) pair on the
cylinder and on the representative sample, with the thin limit."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from .common import REPRESENTATIVE, THICKNESSES, cylinder_case, isolated, machine, scene_case

#: (bending element, membrane order) pairs of the element study.  Argyris is left out of the
#: scene cases: the cyclic ties of a sector know Morley and DKT DOFs only.
ELEMENT_PAIRS = (("morley", 3), ("dkt", 2), ("dkt", 3))
#: The common reference of the representative-sample errors: the finest run of this pair.
ELEMENT_REFERENCE = ("dkt", 3)


def element_cases(quick: bool) -> list[dict]:
    """Every case of the element study, as ``(kind, parameters)`` dictionaries."""
    cases = []
    meshes = [(4, 2), (8, 4), (16, 8)] if quick else [(4, 2), (8, 4), (16, 8), (32, 16)]
    cylinder_pairs = ELEMENT_PAIRS + (("argyris", 3),)
    for t in (1e-3,) if quick else (1e-3, 1e-4):
        for bending, order in cylinder_pairs:
            for nx, ny in meshes[:3] if bending == "argyris" else meshes:
                cases.append({"kind": "cylinder", "bending": bending, "order": order,
                              "nx": nx, "ny": ny, "t": t})
    resolutions = [6, 8, 12] if quick else [8, 12, 16, 24, 32]
    reference = 16 if quick else 48
    delta = 0.05 if quick else 0.2
    for bending, order in ELEMENT_PAIRS:
        for n in resolutions + ([reference] if (bending, order) == ELEMENT_REFERENCE else []):
            cases.append({"kind": "sample", "bending": bending, "order": order, "n": n,
                          "t": REPRESENTATIVE["t"], "delta": delta})
    thin_t = THICKNESSES[::2] if quick else THICKNESSES
    for t in thin_t:
        if t == REPRESENTATIVE["t"]:
            continue  # the sample cases are this thickness' thin-limit runs
        for bending, order in ELEMENT_PAIRS:
            for n in (6, 8) if quick else (12, 24):
                cases.append({"kind": "sample", "bending": bending, "order": order, "n": n,
                              "t": t, "delta": delta})
    return cases


def element_case(case: dict) -> dict:
    """Run one case of :func:`element_cases` (in this process); its record."""
    if case["kind"] == "cylinder":
        return {**case, **cylinder_case(case["order"], case["nx"], case["ny"], case["t"],
                                        case["bending"])}
    out = scene_case(delta_max=case["delta"], report_at=case["delta"],
                     **{**REPRESENTATIVE, "t": case["t"]}, n_r=case["n"],
                     n_theta=25 * case["n"], sector=1, bending=case["bending"],
                     membrane_order=case["order"])
    energy = out["final"]["energy"]
    outer = energy["bending_outer"] + energy["stretching_outer"]
    return {**case, **out, "stretching_share_outer": energy["stretching_outer"] / outer}


def run_elements(out: Path, quick: bool) -> dict:
    """Run the element study; write ``elements.json``, ``elements.md`` and plots into ``out``.

    Each finished case is appended to ``out/elements.jsonl`` and reused when the study is
    run again into the same folder, so an interrupted study continues where it stopped.
    """
    out.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    log = out / "elements.jsonl"
    done = [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []

    def key(case):
        return tuple(sorted((k, v) for k, v in case.items() if k in (
            "kind", "bending", "order", "nx", "ny", "n", "t", "delta")))

    finished = {key(c): c for c in done}
    rows = []
    for case in element_cases(quick):
        if key(case) not in finished:
            record = isolated(element_case, case=case)
            record = {**case, **record}
            with log.open("a") as f:
                f.write(json.dumps(record, default=float) + "\n")
            finished[key(case)] = record
        rows.append(finished[key(case)])
    report = {"machine": machine(), "quick": quick, "rows": rows,
              "load_average": os.getloadavg(), "wall_s": time.perf_counter() - tic}
    _element_errors(report)
    (out / "elements.json").write_text(json.dumps(report, indent=1, default=float))
    (out / "elements.md").write_text(elements_markdown(report))
    _element_plots(report, out)
    return report


def _element_errors(report: dict) -> None:
    """Outer-energy error of every representative-sample case against the common reference."""
    sample_t = REPRESENTATIVE["t"]
    samples = [r for r in report["rows"] if r["kind"] == "sample" and r["t"] == sample_t
               and "error" not in r]
    ref = [r for r in samples if (r["bending"], r["order"]) == ELEMENT_REFERENCE]
    if not ref:
        return
    finest = max(ref, key=lambda r: r["n"])
    report["reference"] = {"bending": finest["bending"], "order": finest["order"],
                           "n": finest["n"], "energy_outer": finest["energy_outer_at"]}
    for r in samples:
        if r is not finest:
            r["energy_error"] = abs(r["energy_outer_at"] / finest["energy_outer_at"] - 1.0)
    report["one_percent"] = {}
    for bending, order in ELEMENT_PAIRS:
        ok = sorted((r for r in samples if (r["bending"], r["order"]) == (bending, order)
                     and r.get("energy_error", 1.0) <= 0.01), key=lambda r: r["wall_s"])
        report["one_percent"][f"{bending}+P{order}"] = (
            {"n": ok[0]["n"], "dofs": ok[0]["dofs"], "wall_s": ok[0]["wall_s"]} if ok else None)


def elements_markdown(report: dict) -> str:
    """The element study as Markdown tables."""
    m = report["machine"]
    load = ", ".join(f"{v:.1f}" for v in report["load_average"])
    lines = [f"# annulus bench --elements{' --quick' if report['quick'] else ''}", "",
             f"Machine: {m['platform']}, {m['cores']} cores, numpy {m['numpy']}, linear solver "
             f"`{m['linear_solver']}`; load average at the end {load}.", "",
             "## Cylinder rolling, nu = 0", "",
             "| t | element | mesh | DOFs | rel. error | wall s |", "|---|---|---|---|---|---|"]
    for r in report["rows"]:
        if r["kind"] != "cylinder":
            continue
        if "error" in r:
            lines.append(f"| {r['t']:g} | {r['bending']}+P{r['order']} | {r['nx']}x{r['ny']} "
                         f"| failed: {r['error']} | | |")
            continue
        lines.append(f"| {r['t']:g} | {r['bending']}+P{r['order']} | {r['nx']}x{r['ny']} | "
                     f"{int(r['dofs'])} | {r['rel_error']:.2e} | {r['wall_s']:.2f} |")
    ref = report.get("reference", {})
    lines += ["", "## Representative sample (w = 1, m = 25, one-wavelength sector), Delta = "
              f"{report['rows'][-1].get('delta', '')}", "",
              f"Reference: {ref.get('bending')}+P{ref.get('order')} at {ref.get('n')} elements "
              "per wavelength.", "",
              "| t | element | n | DOFs | steps | wall s | outer energy (J) | error | "
              "outer stretching share |", "|---|---|---|---|---|---|---|---|---|"]
    for r in report["rows"]:
        if r["kind"] != "sample":
            continue
        label = f"| {r['t']:g} | {r['bending']}+P{r['order']} | {r['n']} |"
        if "error" in r:
            lines.append(f"{label} failed: {r['error']} | | | | | |")
            continue
        err = r.get("energy_error")
        err_text = "" if r["t"] != REPRESENTATIVE["t"] else (
            "reference" if err is None else f"{err:.2e}")
        lines.append(f"{label} {int(r['dofs'])} | {r['steps']} | {r['wall_s']:.1f} | "
                     f"{r['energy_outer_at']:.5e} | {err_text} | "
                     f"{100 * r['stretching_share_outer']:.2f} % |")
    lines += ["", "Fastest run within 1 % of the reference, per element: "
              f"{json.dumps(report.get('one_percent'), default=float)}."]
    return "\n".join(lines) + "\n"


def _element_plots(report: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    rows = [r for r in report["rows"] if "error" not in r]
    for bending, order in ELEMENT_PAIRS:
        sel = [r for r in rows if r["kind"] == "sample" and r.get("energy_error")
               and (r["bending"], r["order"]) == (bending, order)]
        left.loglog([r["wall_s"] for r in sel], [r["energy_error"] for r in sel], "o-",
                    label=f"{bending}+P{order}")
        for r in sel:
            left.annotate(str(r["n"]), (r["wall_s"], r["energy_error"]), fontsize=7)
        for n, style in ((12, "--"), (24, "-")):
            thin = sorted((r for r in rows if r["kind"] == "sample" and r["n"] == n
                           and (r["bending"], r["order"]) == (bending, order)),
                          key=lambda r: r["t"])
            if thin:
                right.loglog([r["t"] for r in thin],
                             [r["stretching_share_outer"] for r in thin], style, marker="o",
                             label=f"{bending}+P{order}, {n}/wavelength")
    left.axhline(0.01, color="k", ls=":", lw=0.8)
    left.set_xlabel("wall time (s)")
    left.set_ylabel("outer-region energy error")
    left.set_title("representative sample, Delta = 0.2")
    right.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    right.set_xlabel("thickness t")
    right.set_ylabel("outer stretching share")
    right.set_title("thin limit, w = 1, m = 25, Delta = 0.2")
    for ax in (left, right):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "elements.png", dpi=120)
    plt.close(fig)
