"""A figure marks the comparisons its size cannot resolve (``resolved: false``), in its JSON,
its table and its image, instead of showing the value beside the paper's.

Fig. 5 is drawn from synthetic runs (straight energy lines, so every fit is exact) to test
the marking itself without a simulation: its U_sim comparisons need the 1 % mesh, and the
extrapolation to zero amplitude also needs ratios monotonic in the amplitude.
"""

import json

import numpy as np
import pytest

from annulus.figures import FULL, QUICK, fig5
from annulus.figures.common import NOT_RESOLVED, markdown_table, row

DELTAS = np.linspace(0.0, 0.267, 12)
#: Rows of Fig. 5 that involve U_sim's extrapolation to zero amplitude.
EXTRAPOLATED = ("U_model / U_sim (slopes, zero amplitude)",
                "U_kappa / U_sim (slopes, zero amplitude)",
                "U_sim at Δ = 0.267, zero amplitude (J)")


def _record(slope_sim: float, folder: str) -> dict:
    """A run whose outer energies are straight lines in Delta (U_model slope 1, U_kappa 0.9)."""
    steps = [{"delta": float(d), "m": 25,
              "energy": {"bending_outer": 0.9 * slope_sim * d,
                         "stretching_outer": 0.1 * slope_sim * d},
              "model": {"U_bend": 1.0 * d, "U_kappa_measured": 0.9 * d}} for d in DELTAS]
    return {"steps": steps, "folder": folder, "warnings": [],
            "params": {"w": 1.0, "t": 6.67e-4, "imperfection": "mode 25"}}


def _make(tmp_path, monkeypatch, size, slopes, warnings=None):
    records = [_record(slopes[a], str(tmp_path / f"case{a}")) for a in size.amplitudes]
    for k, text in (warnings or {}).items():
        records[k]["warnings"] = [text]
    monkeypatch.setattr(fig5, "run_cases", lambda scenes, out: records)
    record = fig5.make(tmp_path, size)
    assert json.loads((tmp_path / "fig5.json").read_text())["comparison"] == record["comparison"]
    assert (tmp_path / "fig5.png").stat().st_size > 0
    rows = {r["quantity"]: r for r in record["comparison"]}
    table = {line.split(" | ")[0].lstrip("| "): line
             for line in (tmp_path / "fig5.md").read_text().splitlines()
             if line.startswith("| ") and not line.startswith("| quantity")}
    return record, rows, table


def _monotonic(size):
    """U_sim slopes whose ratio U_model / U_sim = 1.4 - 0.02 a falls linearly with a."""
    return {a: 1.0 / (1.4 - 0.02 * a) for a in size.amplitudes}


def test_quick_mesh_marks_every_u_sim_comparison(tmp_path, monkeypatch):
    record, rows, table = _make(tmp_path, monkeypatch, QUICK, _monotonic(QUICK))
    assert record["resolved"] == {"U_sim": False, "extrapolation": False}
    for quantity in (*EXTRAPOLATED, "linear in Δ"):
        assert rows[quantity]["resolved"] is False
        assert NOT_RESOLVED in table[quantity]
        value = rows[quantity]["this_project"]
        shown = table[quantity].split(" | ")[2]
        assert shown == NOT_RESOLVED and (isinstance(value, str) or np.isfinite(value))
    # U_model / U_kappa does not involve U_sim: shown at every size.
    quotient = rows["U_model / U_kappa (zero amplitude)"]
    assert quotient["resolved"] is True and quotient["this_project"] == pytest.approx(1 / 0.9)
    assert NOT_RESOLVED in (tmp_path / "fig5.md").read_text().split("| quantity")[0]


def test_full_mesh_with_a_series_that_turns_back_marks_the_extrapolation(tmp_path, monkeypatch):
    slopes = {5.0: 0.70, 1.0: 0.80, 0.2: 0.75, 0.05: 0.78}
    record, rows, table = _make(tmp_path, monkeypatch, FULL, slopes)
    assert record["resolved"] == {"U_sim": True, "extrapolation": False}
    assert all(rows[q]["resolved"] is False for q in EXTRAPOLATED)
    assert rows["linear in Δ"]["resolved"] is True


def test_full_mesh_with_a_monotonic_series_shows_every_value(tmp_path, monkeypatch):
    record, rows, table = _make(tmp_path, monkeypatch, FULL, _monotonic(FULL))
    assert record["resolved"] == {"U_sim": True, "extrapolation": True}
    assert all(r["resolved"] for r in rows.values())
    assert NOT_RESOLVED not in (tmp_path / "fig5.md").read_text()
    # The ratio is linear in the amplitude, so its extrapolation to zero is exact: 1.4.
    assert rows[EXTRAPOLATED[0]]["this_project"] == pytest.approx(1.4, rel=1e-9)


def test_markdown_shows_a_resolved_value_and_hides_an_unresolved_one():
    text = markdown_table([row("a", 1.0, 0.8, "n"), row("b", 1.0, 0.8, "n", resolved=False)])
    assert "| a | 1 | 0.8 | n |" in text and f"| b | 1 | {NOT_RESOLVED} | n |" in text


def test_a_figure_lists_the_validity_warnings_of_its_runs(tmp_path, monkeypatch):
    """A run's own warning (e.g. too much stretching for the cone model) reaches the figure's
    JSON and the text under its table, with the case it belongs to; no warning, no list."""
    text = "stretching holds 16% of the outer-region energy at Delta = 0.267 (> 10%)"
    record, _, _ = _make(tmp_path, monkeypatch, FULL, _monotonic(FULL), {1: text})
    case = f"case{FULL.amplitudes[1]}"
    assert record["run_warnings"] == [{"case": case, "w": 1.0, "t": 6.67e-4,
                                       "imperfection": "mode 25", "warning": text}]
    md = (tmp_path / "fig5.md").read_text()
    assert md.count(f"- `cases/{case}` (w = 1, t = 0.000667, mode 25): {text}") == 1
    record, _, _ = _make(tmp_path, monkeypatch, FULL, _monotonic(FULL))
    assert record["run_warnings"] == []
    assert "Validity warnings" not in (tmp_path / "fig5.md").read_text()
