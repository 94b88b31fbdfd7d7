"""The bench and stress machinery on tiny cases (timings are reported, never asserted)."""

import json
import time

import pytest

from annulus import bench
from annulus.bench import elements, speed

TINY = dict(w=0.5, t=5e-3, n_r=3, n_theta=48, imperfection="mode 6", amplitude=2.0)


def test_stress_mode_spans_the_papers_range():
    """7 for the thickest sheet, 35 for the 20-times thinner one (paper: 7 <~ m <~ 35)."""
    assert bench.stress_mode(2.67e-3) == 7
    assert bench.stress_mode(1.33e-4) == 35
    modes = [bench.stress_mode(t) for t in bench.THICKNESSES]
    assert modes == sorted(modes)


def test_scene_case_reports_split_and_iterations():
    out = bench.isolated(bench.scene_case, delta_max=0.003, report_at=0.002, **TINY)
    assert out["all_stable"] and out["steps"] >= 3 and out["peak_rss_mb"] > 0
    split = out["split_s"]
    assert split["assembly"] > 0 and split["solve"] > 0
    assert sum(split.values()) == pytest.approx(out["wall_s"])
    assert out["energy_outer_at"] > 0 and out["final"]["m"] == 6


def test_stress_case_checks_and_report():
    row = bench.stress_case("tiny", delta_max=0.003, **TINY)
    assert row["checks"] == {"completes": True, "converged_and_stable": True,
                             "snaps_lower_the_energy": True, "finite": True,
                             "monotone_except_snaps": True}
    text = bench.stress_markdown([row], [])
    assert "| tiny |" in text and "Failures: 0." in text
    broken = {**row, "checks": {**row["checks"], "finite": False}}
    assert "Failures: 1." in bench.stress_markdown([broken], [])


def test_speed_cap_stops_a_case_with_memory_error():
    def busy():
        # A hang guard, not a speed check: the watcher interrupts at its first 0.2 s check
        # once it runs, however loaded the machine; the limit only bounds a failing run.
        deadline = time.perf_counter() + 120.0
        while time.perf_counter() < deadline:  # Python bytecode, so the interrupt lands
            pass
        return {}

    with pytest.raises(MemoryError, match="above the cap of 1 MB"):
        speed._capped(busy, limit_mb=1.0)


def test_newton_phases_report_every_piece():
    out = bench.isolated(bench.newton_phases_case, n_r=2, n_theta=150, repeats=1)
    assert set(out["phases"]) == {"linearize", "reduce", "factorize", "solve", "relax", "energy"}
    assert all(v["cpu_s"] >= 0 and v["rss_mb"] > 0 for v in out["phases"].values())
    assert out["negative_pivots"] == 0 and out["reduced"] < out["dofs"]
    text = "\n".join(bench.speed_markdown({"phases": out}))
    assert "| factorize |" in text


def test_element_study_cases_and_report(tmp_path):
    """The element study's case runner, error bookkeeping and report on tiny cases."""
    cylinder = bench.element_case({"kind": "cylinder", "bending": "dkt", "order": 3,
                                   "nx": 4, "ny": 2, "t": 1e-3})
    assert cylinder["rel_error"] < 1e-8 and cylinder["dofs"] > 0
    samples = [bench.element_case({"kind": "sample", "bending": "dkt", "order": 3, "n": n,
                                   "t": bench.REPRESENTATIVE["t"], "delta": 0.002})
               for n in (6, 8)]
    assert all(0 < s["stretching_share_outer"] < 1 for s in samples)
    report = {"machine": bench.machine(), "quick": True, "rows": [cylinder, *samples],
              "load_average": (1.0, 1.0, 1.0), "wall_s": 1.0}
    elements._element_errors(report)
    assert report["reference"]["n"] == 8
    expected = abs(samples[0]["energy_outer_at"] / samples[1]["energy_outer_at"] - 1)
    assert samples[0]["energy_error"] == pytest.approx(expected)
    text = bench.elements_markdown(report)
    assert "| 0.001 | dkt+P3 | 4x2 |" in text and "reference" in text
    elements._element_plots(report, tmp_path)
    assert (tmp_path / "elements.png").exists()


def test_exact_bench_measures_both_kinematics_at_equal_unknowns(tmp_path):
    """``annulus bench --exact --quick``: both sectors run the same path, at unknowns within
    the step of one FvK mesh, and the ratio is that of their costs per iteration."""
    from annulus.cli import main

    assert main(["bench", "--exact", "--quick", "--out", str(tmp_path)]) == 0
    report = json.loads((tmp_path / "exact.json").read_text())
    exact, fvk = report["exact"], report["fvk"]
    # Unknowns grow as n^2 with n elements per wavelength (n_r = n w, n_theta = n m), so the
    # closest FvK mesh is within the gap to its neighbour, (n + 1)^2 / n^2 - 1.
    n = fvk["elements_per_wavelength"]
    assert abs(exact["unknowns"] - fvk["unknowns"]) <= ((n + 1) ** 2 / n**2 - 1) * fvk["unknowns"]
    for r in (exact, fvk):
        assert r["iterations"] > 0 and r["factorizations"] > 0 and r["steps"] > 0
        assert r["per_iteration"] == pytest.approx(r["cpu"] / r["iterations"], rel=1e-12)
    assert report["ratio"] == pytest.approx(exact["per_iteration"] / fvk["per_iteration"],
                                            rel=1e-12)
    assert "Exact over FvK per Newton iteration" in (tmp_path / "exact.md").read_text()
