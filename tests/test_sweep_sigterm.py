"""SIGTERM (``timeout``, a batch scheduler) stops ``annulus sweep`` as Ctrl-C does.

The signal goes to the sweep's own process only, as ``timeout`` sends it.  Every case then
says the same in its result.json and in the catalog: complete, or interrupted with its
accepted steps (a rerun resumes it), or pending with no result; none is left ``running``.
The test waits for an observable state (a case with accepted steps), not for a time.
"""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

SPEC = """
[base]
w = 0.5
n_r = 3
n_theta = 48
imperfection = "mode 6"
amplitude = 2.0
sector = 1
delta_max = 0.2
max_step = 1e-3
[grid]
t = [5e-3, 4e-3]
"""
#: Generous bound on each wait: the cluster's start and a case's first steps on a loaded
#: machine; the test never depends on how fast they are.
PATIENCE_S = 300


def _running_with_steps(out: Path) -> bool:
    for path in out.glob("cases/*/result.json"):
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if record.get("status") == "running" and record.get("steps"):
            return True
    return False


def test_sigterm_leaves_every_case_interrupted_complete_or_pending(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    out = tmp_path / "sweep"
    command = [sys.executable, "-m", "annulus.cli", "sweep", str(spec), "--out", str(out),
               "--workers", "1", "--quiet"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               start_new_session=True)
    deadline, reached = time.monotonic() + PATIENCE_S, False
    while time.monotonic() < deadline and process.poll() is None and not reached:
        reached = _running_with_steps(out)
        time.sleep(0.05)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=PATIENCE_S)
    err = err.decode()
    assert reached, err
    assert process.returncode == 130, err
    assert "leaked semaphore" not in err and "Traceback" not in err, err
    assert "annulus: interrupted" in err
    rows = json.loads((out / "catalog.json").read_text())["cases"]
    statuses = set()
    for row in rows:
        statuses.add(row["status"])
        result = Path(row["folder"]) / "result.json"
        if row["status"] == "pending":
            assert not result.exists()
            continue
        record = json.loads(result.read_text())
        assert row["status"] == record["status"] in ("complete", "interrupted")
        assert row["steps"] == len(record["steps"]) > 0
    assert "interrupted" in statuses
