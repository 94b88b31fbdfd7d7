"""A run's ``timing`` block: wall time, free unknowns, solver work and peak memory.

The totals are the sums over the records the run keeps (each step's factorizations and
Newton iterations, the rejected time steps' and the hand-off's), so they are exact counts.
"""

import json

import pytest

from annulus import io
from annulus.scenes import discretize
from annulus.scenes.scene import load_scene
from annulus.simulation import RunRecord, free_unknowns, run_scene, summary

#: A one-wavelength sector of a half-width annulus, 3 x 8 elements: ten steps to 0.05.
STATIC = {"w": 0.5, "imperfection": "mode 8", "sector": 1, "n_r": 3, "n_theta": 64,
          "delta_max": 0.05}
#: The dynamic scene of tests/test_dynamics.py, ended at Delta = 0.004 (nine time steps).
DYNAMIC = {"w": 0.5, "t": 5e-3, "n_r": 3, "n_theta": 48, "imperfection": "random",
           "amplitude": 0.01, "mode_band": [2, 12], "delta_max": 0.03, "protocol": "dynamic",
           "ramp_time": 0.5, "output_every": 5, "end_delta": 0.004}


def _totals(record: dict) -> dict:
    parts = [*record["steps"], record.get("handoff") or {}]
    return {
        "factorizations": sum(s.get("factorizations", 0) + s.get("rejected_factorizations", 0)
                              for s in parts),
        "newton_iterations": sum(s.get("newton_iterations", 0) + s.get("rejected_iterations", 0)
                                 for s in parts),
        "krylov_iterations": sum(s.get("krylov_iterations", 0) for s in parts),
    }


@pytest.mark.parametrize("keys", [STATIC, DYNAMIC], ids=["static", "dynamic"])
def test_timing_counts_the_runs_work(tmp_path, keys):
    """``timing`` holds wall_s, the free unknowns, the work totals and the peak memory."""
    scene = load_scene(None, keys)
    record = run_scene(scene, tmp_path / "run")
    assert record["status"] == "complete"
    timing = json.loads((tmp_path / "run" / "result.json").read_text())["timing"]
    assert timing == record["timing"]
    assert set(timing) == {"wall_s", "unknowns", "factorizations", "newton_iterations",
                           "krylov_iterations", "peak_rss_mb"}
    setup = discretize(scene)
    assert timing["unknowns"] == free_unknowns(setup) < setup.space.size
    assert {k: timing[k] for k in ("factorizations", "newton_iterations",
                                   "krylov_iterations")} == _totals(record)
    assert timing["factorizations"] >= len(record["steps"]) > 0
    # the process has at least loaded numpy and scikit-fem: tens of MB, and below 64 GB
    assert 20.0 < timing["peak_rss_mb"] < 64e3
    assert timing["wall_s"] > 0.0
    # --overwrite clears exactly what a run writes: every file this run wrote is one of them
    written = [p for p in (tmp_path / "run").rglob("*") if p.is_file()]
    assert written and all(io.is_run_file(tmp_path / "run", p) for p in written)


def test_a_resumed_record_counts_its_steps_and_hand_off(tmp_path):
    """Resuming recounts the kept steps, rejected attempts and hand-off; memory never drops."""
    kept = {"schema": "annulus.result/1", "status": "interrupted", "reason": "", "params": {},
            "steps": [{"factorizations": 2, "newton_iterations": 3, "rejected_factorizations": 4,
                       "rejected_iterations": 5}, {"factorizations": 1, "newton_iterations": 1}],
            "snaps": [], "handoff": {"factorizations": 7, "newton_iterations": 9},
            "warnings": [], "timing": {"wall_s": 10.0, "peak_rss_mb": 1e6}}
    record = RunRecord(load_scene(None, STATIC), tmp_path, 123, resumed=kept)
    record.append({"factorizations": 1, "newton_iterations": 2})
    timing = record.data["timing"]
    assert (timing["factorizations"], timing["newton_iterations"]) == (2 + 4 + 1 + 7 + 1,
                                                                      3 + 5 + 1 + 9 + 2)
    assert timing["unknowns"] == 123 and timing["peak_rss_mb"] == 1e6
    assert timing["wall_s"] >= 10.0


def test_a_lame_run_without_wrinkles_says_so(tmp_path):
    """A coarse Lamé run whose wrinkled zone never leaves the inner rim reports no wrinkles.

    Its ``m`` (20, the sign changes of the mode-20 imperfection the flat sheet keeps) is no
    wrinkle count, so the summary line does not report it.
    """
    scene = load_scene(None, {"w": 0.5, "t": 1e-3, "problem": "lame", "tension_in": 1.3,
                              "tension_out": 1.0, "imperfection": "mode 20", "amplitude": 0.1,
                              "n_r": 3, "n_theta": 120, "sector": 1, "first_step": 0.1,
                              "max_step": 0.25})
    record = run_scene(scene, tmp_path / "lame")
    assert record["status"] == "complete"
    assert all(step["wrinkled_extent"] == 1.0 for step in record["steps"])
    line = summary(record, tmp_path / "lame")
    assert "no wrinkles formed" in line and "m = " not in line
    assert line.startswith(f"{tmp_path / 'lame'}: {len(record['steps'])} steps, tau = 1.3, ")


def test_the_summary_of_a_wrinkled_run_counts_its_wrinkles():
    """Where a wrinkled zone exists the line gives m and its extent (and Delta runs, m, alphas)."""
    lame = {"params": {"problem": "lame"}, "timing": {"wall_s": 2.0},
            "steps": [{"tau": 1.85, "m": 20, "wrinkled_extent": 1.1234, "energy_total": 1.5}]}
    assert summary(lame, "out") == ("out: 1 steps, tau = 1.85, m = 20, wrinkled zone to r = "
                                    "1.1234, energy = 1.5000e+00 J (full annulus), wall 2.0 s")
    inner = {"params": {"problem": "inner-lame"}, "timing": {"wall_s": 2.0},
             "steps": [{"delta": 0.2, "m": 25, "alpha_in": 0.5, "alpha_out": 0.25,
                        "energy_total": 1.5}]}
    assert summary(inner, "out") == (
        "out: 1 steps, Delta = 0.2, m = 25, alpha_in = 0.5000, alpha_out = 0.2500 rad, "
        "energy = 1.5000e+00 J (full annulus), wall 2.0 s")
