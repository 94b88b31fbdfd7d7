"""Checkpoint and resume: a run killed with SIGKILL and resumed equals an uninterrupted run."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from annulus.cli import main

SCENE = """
w = 0.5
t = 5e-3
n_r = 3
n_theta = 48
imperfection = "mode 6"
amplitude = 2.0
delta_max = 0.03
max_step = 1e-3
"""


def _steps(folder):
    return json.loads((folder / "result.json").read_text())


def _wait_for_steps(folder, count, process, timeout=600.0):
    # The wait ends when the run has ``count`` steps, so its length is the run's, which a
    # loaded machine stretches; the timeout, the suite's whole budget, only catches a hang.
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        try:
            if len(_steps(folder)["steps"]) >= count:
                return True
        except (FileNotFoundError, json.JSONDecodeError):
            pass
        time.sleep(0.02)
    return False


def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    reference, killed = tmp_path / "reference", tmp_path / "killed"
    assert main(["run", str(scene), "--out", str(reference), "--quiet"]) == 0

    process = subprocess.Popen(
        [sys.executable, "-m", "annulus.cli", "run", str(scene), "--out", str(killed), "--quiet"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    reached = _wait_for_steps(killed, 4, process)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert reached and process.returncode == -signal.SIGKILL, "the run must be killed mid-way"
    partial = _steps(killed)
    assert partial["status"] == "running"  # never looks complete
    assert not any(p.name.endswith(".tmp") for p in killed.iterdir() if p.name != "state.npz")

    assert main(["run", "--resume", str(killed), "--quiet"]) == 0
    done, expected = _steps(killed), _steps(reference)
    assert done["status"] == "complete"
    assert len(done["steps"]) == len(expected["steps"])
    for a, b in zip(done["steps"], expected["steps"], strict=True):
        assert a["delta"] == b["delta"]
        assert a["energy_total"] == pytest.approx(b["energy_total"], rel=1e-12)
        assert a["alpha_out"] == pytest.approx(b["alpha_out"], rel=1e-12)
    with np.load(killed / "final.npz") as x_resumed, np.load(reference / "final.npz") as x_ref:
        assert np.allclose(x_resumed["x"], x_ref["x"], rtol=1e-12, atol=1e-15)


def test_resume_errors(tmp_path, capsys):
    assert main(["run", "--resume", str(tmp_path / "nothing"), "--quiet"]) == 2
    assert "holds no readable checkpoint" in capsys.readouterr().err
    assert main(["run", "--resume", str(tmp_path), "--t", "1e-3", "--quiet"]) == 2
    assert "drop" in capsys.readouterr().err


def _default_sigint():
    # A shell starts background jobs with SIGINT ignored, and Python then keeps it ignored;
    # give the child the terminal's default so that the test means the same everywhere.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_and_sigterm_save_and_say_how_to_resume(tmp_path, capsys, stop):
    """Ctrl-C and SIGTERM (batch schedulers, timeout) stop a run alike: result.json says
    interrupted, final.vtu and the plots show the last accepted step, and a resume completes
    it with its step count continued."""
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    out = tmp_path / "interrupted"
    process = subprocess.Popen(
        [sys.executable, "-m", "annulus.cli", "run", str(scene), "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint,
    )
    reached = _wait_for_steps(out, 3, process)
    process.send_signal(stop)
    _, err = process.communicate(timeout=600)  # a hang guard, as in _wait_for_steps
    assert reached and process.returncode == 130, err
    assert "annulus run --resume" in err and "Traceback" not in err
    record = _steps(out)
    assert record["status"] == "interrupted" and "--resume" in record["reason"]
    done = len(record["steps"])
    assert done >= 3
    for name in ("final.vtu", "final.npz", "shape.png", "top.png", "energy.png", "slopes.png"):
        assert (out / name).stat().st_size > 0, name
    with np.load(out / "final.npz") as final, np.load(out / "state.npz") as state:
        assert np.array_equal(final["x"], state["states"][-1])
    if stop == signal.SIGINT:
        capsys.readouterr()
        assert main(["run", "--resume", str(out)]) == 0  # with the progress bar
        shown = [int(n) for n in re.findall(r"step=(\d+)", capsys.readouterr().err)]
        assert shown and min(shown) > done  # the bar goes on counting from the resumed step
        assert _steps(out)["status"] == "complete"
        assert main(["run", "--resume", str(out), "--quiet"]) == 2  # already complete
