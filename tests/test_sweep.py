"""``annulus sweep``: spec expansion, a 3-case sweep on 2 Dask workers, reuse, failures, resume.

Every way a case can end (the run's own failure, an exception or a ``MemoryError`` that
escapes it, a killed worker, Ctrl-C) leaves its ``result.json`` and the catalog agreeing,
with every accepted step kept; a sweep of a sub-list keeps the catalog's other rows.
"""

import hashlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from annulus import sweep
from annulus.cli import main
from annulus.scenes import scene as scene_module
from annulus.scenes.scene import Scene, load_scene

#: A tiny sector scene: about ten steps, a few seconds per case.
SPEC = """
[base]
w = 0.5
n_r = 3
n_theta = 48
imperfection = "mode 6"
amplitude = 2.0
sector = 1
delta_max = 0.006
max_step = 1e-3
[grid]
t = [5e-3, 4e-3]
[[case]]
w = 0.6
t = 5e-3
"""
#: Columns that differ between two runs of the same case.
VOLATILE = {"wall_s", "folder"}


@pytest.fixture(scope="module")
def cluster():
    """Two local worker processes shared by the tests that call :func:`sweep.run_sweep`."""
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as local:
        yield local


@pytest.fixture(scope="module")
def reference(tmp_path_factory, cluster):
    """The uninterrupted 3-case sweep: its folder and the rows returned."""
    out = tmp_path_factory.mktemp("reference")
    spec = out / "spec.toml"
    spec.write_text(SPEC)
    rows = sweep.run_sweep(sweep.load_spec(spec), out / "sweep",
                           scheduler=cluster.scheduler_address)
    return out, rows


def _catalog(folder: Path) -> list[dict]:
    return json.loads((folder / "catalog.json").read_text())["cases"]


def _nan_to_none(row: dict) -> dict:
    return {k: None if isinstance(v, float) and math.isnan(v) else v for k, v in row.items()}


def _same_rows(a: list[dict], b: list[dict]) -> None:
    assert [r["id"] for r in a] == [r["id"] for r in b]
    for x, y in zip(a, b, strict=True):
        assert set(x) == set(y)
        for key in set(x) - VOLATILE:
            if isinstance(x[key], float):
                assert x[key] == pytest.approx(y[key], rel=1e-10, nan_ok=True), key
            else:
                assert x[key] == y[key], key


def test_grid_is_crossed_and_cases_extend_the_base():
    spec = {"base": {"w": 0.5, "imperfection": "mode 8"},
            "grid": {"t": [2e-3, 1e-3], "amplitude": [1.0, 5.0, 0.2]},
            "case": [{"w": 0.7}]}
    cases = sweep.expand(spec)
    assert [(c["t"], c["amplitude"]) for c in cases[:6]] == [
        (2e-3, 1.0), (2e-3, 5.0), (2e-3, 0.2), (1e-3, 1.0), (1e-3, 5.0), (1e-3, 0.2)]
    assert all(c["w"] == 0.5 for c in cases[:6])
    assert cases[6]["w"] == 0.7 and cases[6]["t"] == Scene().t  # a case sits on the base only
    assert all(c == Scene(**{**c, "mode_band": tuple(c["mode_band"])}).to_dict() for c in cases)
    assert len(sweep.expand({"base": {"w": 0.5}})) == 1


def test_the_documented_example_spec():
    cases = sweep.load_spec(Path(__file__).parents[1] / "docs" / "examples" / "thickness.toml")
    assert [(c["w"], c["t"]) for c in cases] == [
        (0.5, 2.67e-3), (0.5, 1.33e-3), (0.5, 6.67e-4), (1.0, 1.33e-3)]
    assert all(c["sector"] == 1 and c["imperfection"] == "mode 8" for c in cases)


def test_case_id_is_a_hash_of_the_keys_off_default():
    full = Scene(w=0.5).to_dict()
    assert sweep.case_id({"w": 0.5}) == sweep.case_id(full) == sweep.case_id({**full, "w": 0.5})
    assert sweep.case_id({"w": 0.5, "t": 1e-3}) != sweep.case_id({"w": 0.5, "t": 2e-3})
    assert sweep.case_id({"t": 1e-3}) == sweep.case_id({"t": 0.001})  # canonical numbers
    assert sweep.case_id({"n_theta": 192}) == sweep.case_id({})  # 192 is the default
    # The definition (docs/sweeps.md, "Case ids"): SHA-256 of the off-default keys as JSON.
    assert sweep.case_id({}) == hashlib.sha256(b"{}").hexdigest()[:16]
    assert sweep.case_id({"t": 1e-3, "w": 0.5}) == hashlib.sha256(
        b'{"t":0.001,"w":0.5}').hexdigest()[:16]
    # Keys a scene sets for itself are part of it: exact mode takes the Argyris element.
    assert sweep.case_id({"kinematics": "exact"}) == hashlib.sha256(
        b'{"bending":"argyris","kinematics":"exact"}').hexdigest()[:16]
    # Frozen for every key of the scene when the ids became relative; a key added later
    # needs no entry (it is compared with its own default), and none may be stale.
    assert set(sweep.ID_DEFAULTS) <= set(sweep.SCENE_KEYS)


#: One change from the default scene per kind of key (float, int, str, pair, None, bool), and
#: combinations, each a different scene.
DISTINCT = [{}, {"w": 0.5}, {"t": 1e-3}, {"w": 0.5, "t": 1e-3}, {"amplitude": 0.0},
            {"seed": 1}, {"imperfection": "random"}, {"imperfection": "random", "seed": 1},
            {"mode_band": [2, 30]}, {"n_theta": 96}, {"sector": 1, "imperfection": "mode 8"},
            {"sector": 2, "imperfection": "mode 8"}, {"kinematics": "exact"},
            {"inplane_inertia": True}, {"protocol": "dynamic"}, {"bending": "dkt"},
            {"elements_per_wavelength": 8}]


def test_distinct_cases_have_distinct_ids():
    ids = [sweep.case_id(c) for c in DISTINCT]
    assert len(set(ids)) == len(DISTINCT)
    assert len({sweep.case_id(c) for c in sweep.expand(tomllib.loads(SPEC))}) == 3


def test_ids_stay_when_the_scene_gains_a_defaulted_key(monkeypatch):
    """A new Scene key at its default changes no id; a case that sets it off default moves."""
    cases = DISTINCT + sweep.expand(tomllib.loads(SPEC))
    before = [sweep.case_id(c) for c in cases]
    to_dict = Scene.to_dict
    monkeypatch.setattr(Scene, "to_dict", lambda self: {**to_dict(self), "new_key": 0.25})
    assert [sweep.case_id(c) for c in cases] == before
    # The new key off its default (0.25) is hashed: only those cases get new ids.
    monkeypatch.setattr(Scene, "to_dict", lambda self: {
        **to_dict(self), "new_key": 0.5 if self.w == 0.5 else 0.25})
    after = [sweep.case_id(c) for c in cases]
    moved = [load_scene(None, c).w == 0.5 for c in cases]
    assert [a != b for a, b in zip(after, before, strict=True)] == moved and any(moved)
    assert len(set(after)) == len(cases)


def test_a_sweep_of_schema_1_is_renamed_and_reused(tmp_path):
    """Folders named by the ids of catalog schema 1 (the hash of every scene key) get their
    new ids, their catalog rows follow, and a rerun reuses them: no cluster, nothing run."""
    case = sweep.expand(tomllib.loads(SPEC))[0]
    full = json.dumps(load_scene(None, case).to_dict(), sort_keys=True, separators=(",", ":"))
    old = hashlib.sha256(full.encode()).hexdigest()[:16]
    folder = tmp_path / "cases" / old
    folder.mkdir(parents=True)
    record = {"status": "complete", "reason": "", "params": load_scene(None, case).to_dict(),
              "steps": [], "timing": {"wall_s": 1.0}}
    (folder / "result.json").write_text(json.dumps(record))
    row = {**dict.fromkeys(sweep.COLUMNS), **case, "id": old, "status": "complete",
           "folder": str(folder)}
    (tmp_path / "catalog.json").write_text(json.dumps(
        {"schema": "annulus.catalog/1", "columns": list(sweep.COLUMNS), "cases": [row]}))
    new = sweep.case_id(case)
    assert old != new
    (row,) = sweep.run_sweep([case], tmp_path, scheduler="tcp://127.0.0.1:1")  # never reached
    assert row["id"] == new and row["status"] == "complete" and row["wall_s"] == 1.0
    assert not folder.exists() and (tmp_path / "cases" / new / "result.json").is_file()
    catalog = json.loads((tmp_path / "catalog.json").read_text())
    assert catalog["schema"] == sweep.CATALOG_SCHEMA
    assert [(r["id"], r["folder"]) for r in catalog["cases"]] == [
        (new, str((tmp_path / "cases" / new).resolve()))]
    assert sweep.migrate_case_folders(tmp_path) == {}


def test_a_changed_default_moves_no_scene(monkeypatch):
    """Ids are relative to the frozen ID_DEFAULTS: the same full scene keeps its id when a
    packaged default changes, and a scene that changes with the default gets the new one's."""
    explicit, thin = sweep.case_id({"w": 0.5, "t": 2.67e-3}), sweep.case_id({"w": 0.5, "t": 1e-3})
    table = scene_module.default_scene_table()
    monkeypatch.setattr(scene_module, "default_scene_table", lambda: {**table, "t": 1e-3})
    assert sweep.case_id({"w": 0.5, "t": 2.67e-3}) == explicit
    assert sweep.case_id({"w": 0.5}) == thin


@pytest.mark.parametrize(("text", "message"), [
    ("[base]\nwidth = 1.0\n", "unknown scene keys ['width']"),
    ("[grid]\nt = 1e-3\n", "[grid] t must be a non-empty list"),
    ("[grid]\nt = []\n", "[grid] t must be a non-empty list"),
    ("[grid]\nt = [1e-3, 2.0]\n", "case {t = 2.0}: t (thickness) must be < w"),
    ("[grid]\nt = [1e-3, 1e-3]\n", "are the same scene"),
    ("[sweeps]\nt = [1e-3]\n", "unknown sweep tables ['sweeps']"),
    ("[[case]]\nimperfection = 'wave 3'\n", "imperfection must be"),
    ("[base\n", "is not valid TOML"),
])
def test_bad_spec_is_one_line_exit_2_and_nothing_started(tmp_path, capsys, text, message):
    spec = tmp_path / "spec.toml"
    spec.write_text(text)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match="sweep spec .* does not exist"):
        sweep.load_spec(tmp_path / "missing.toml")


def test_bad_options_are_one_line_exit_2_and_nothing_started(tmp_path, capsys):
    spec = _write(tmp_path, SPEC)
    blocked = tmp_path / "file"
    blocked.write_text("")
    out = ["--out", str(tmp_path / "out")]
    for options, message in ((["--out", str(blocked)], "is not a folder"),
                             ([*out, "--workers", "0"], "--workers must be >= 1"),
                             ([*out, "--scheduler", "no-port"], "cannot reach the Dask scheduler")):
        assert main(["sweep", str(spec), "--quiet", *options]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_three_cases_on_two_workers(reference):
    out, rows = reference
    assert [r["status"] for r in rows] == ["complete"] * 3
    assert _catalog(out / "sweep") == [_nan_to_none(r) for r in rows]
    header = (out / "sweep" / "catalog.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == sweep.COLUMNS and len(rows) == 3
    for row in rows:
        folder = Path(row["folder"])
        assert folder == (out / "sweep" / "cases" / row["id"]).resolve()
        record = json.loads((folder / "result.json").read_text())
        assert record["status"] == "complete" and (folder / "final.vtu").exists()
        assert sweep.case_id(record["params"]) == row["id"]
        last = record["steps"][-1]
        assert row["delta"] == pytest.approx(0.006) and row["m"] == last["m"] == 6
        assert row["energy_outer"] == (last["energy"]["bending_outer"]
                                       + last["energy"]["stretching_outer"])
        assert row["residual_strain"] == last["strain_theta_outer"]
        # The model columns are model.predictions for the final (delta, w, m) and the case's t.
        import model

        predicted = model.predictions(row["delta"], row["w"], row["m"], t=row["t"])
        assert row["model_alpha_out"] == predicted["alpha_out"]
        assert row["model_residual_strain"] == predicted["residual_strain"]
        assert row["model_U_bend"] == predicted["U_bend"]
    assert {(r["w"], r["t"]) for r in rows} == {(0.5, 5e-3), (0.5, 4e-3), (0.6, 5e-3)}


def test_rerun_recomputes_nothing(reference, cluster):
    out, rows = reference
    results = sorted((out / "sweep" / "cases").glob("*/result.json"))
    stamps = [p.stat().st_mtime_ns for p in results]
    again = sweep.run_sweep(sweep.load_spec(out / "spec.toml"), out / "sweep",
                            scheduler=cluster.scheduler_address)
    assert json.dumps(again) == json.dumps(rows)  # wall times too: read back, not measured
    assert [p.stat().st_mtime_ns for p in results] == stamps


def test_a_failing_case_leaves_the_others_complete(tmp_path, cluster):
    cases = sweep.load_spec(_write(tmp_path, SPEC))
    blocked = tmp_path / "sweep" / "cases" / sweep.case_id(cases[1])
    blocked.parent.mkdir(parents=True)
    blocked.write_text("not a folder")  # case 2 cannot write its results: it fails in its worker
    rows = sweep.run_sweep(cases, tmp_path / "sweep", scheduler=cluster.scheduler_address)
    assert [r["status"] for r in rows] == ["complete", "failed", "complete"]
    assert "exists and is not a folder" in rows[1]["reason"]
    assert math.isnan(rows[1]["energy_total"]) and rows[1]["t"] == 4e-3
    catalog = _catalog(tmp_path / "sweep")
    assert catalog[1]["status"] == "failed" and catalog[1]["energy_total"] is None
    csv_row = (tmp_path / "sweep" / "catalog.csv").read_text().splitlines()[2]
    assert ",failed,ValueError" in csv_row


def _write(folder: Path, text: str) -> Path:
    path = folder / "spec.toml"
    path.write_text(text)
    return path


def _partial(folder: Path) -> bool:
    """Some case of the sweep in ``folder`` has accepted steps but is not complete."""
    for result in folder.glob("cases/*/result.json"):
        try:
            record = json.loads(result.read_text())
        except (OSError, ValueError):
            continue
        if record["status"] == "running" and record["steps"]:
            return True
    return False


def test_killed_sweep_completes_on_rerun_with_the_same_catalog(tmp_path, reference, cluster):
    spec, out = _write(tmp_path, SPEC), tmp_path / "sweep"
    command = [sys.executable, "-m", "annulus.cli", "sweep", str(spec), "--out", str(out),
               "--workers", "2", "--quiet"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)  # its own group: client, nannies, workers
    # A hang guard (the suite's budget): the loop ends as soon as a case is part-way.
    deadline, reached = time.monotonic() + 600, False
    while time.monotonic() < deadline and process.poll() is None and not reached:
        reached = _partial(out)
        time.sleep(0.02)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert reached and process.returncode == -signal.SIGKILL, "the sweep must be killed mid-way"
    partial = _catalog(out)
    assert "pending" in {r["status"] for r in partial}  # an unfinished case never looks done
    rerun = ["sweep", str(spec), "--out", str(out), "--scheduler", cluster.scheduler_address]
    assert main([*rerun, "--quiet"]) == 0
    _same_rows(_catalog(out), _catalog(reference[0] / "sweep"))


#: One case of :data:`SPEC` (its first grid point), for the tests that run a case directly.
CASE = {"w": 0.5, "t": 5e-3, "n_r": 3, "n_theta": 48, "imperfection": "mode 6",
        "amplitude": 2.0, "sector": 1, "delta_max": 0.006, "max_step": 1e-3}


class _Stop(BaseException):
    """Stops a run from outside, as a killed process does: no handler of the run sees it."""


def _partial_run(folder: Path, steps: int = 2) -> dict:
    """A run of :data:`CASE` stopped from outside after ``steps`` accepted steps."""
    from annulus.scenes.scene import load_scene
    from annulus.simulation import run_scene

    accepted = []

    def stop(step, measured):
        accepted.append(step)
        if len(accepted) == steps:
            raise _Stop

    with pytest.raises(_Stop):
        run_scene(load_scene(None, CASE), folder, progress=stop)
    record = _result(folder)
    assert record["status"] == "running" and len(record["steps"]) == steps
    return record


def _result(folder: Path) -> dict:
    return json.loads((Path(folder) / "result.json").read_text())


def _agree(row: dict, record: dict) -> None:
    """A catalog row says what its case's result.json says, down to the last step."""
    assert row["status"] == record["status"] and row["reason"] == record["reason"]
    assert row["steps"] == len(record["steps"])
    assert row["delta"] == record["steps"][-1]["delta"]
    assert row["energy_total"] == record["steps"][-1]["energy_total"]


def test_memory_error_outside_the_run_marks_result_and_catalog_failed(tmp_path, monkeypatch):
    from annulus.simulation import load_checkpoint

    folder = tmp_path / "cases" / sweep.case_id(CASE)
    before = _partial_run(folder)

    def out_of_memory(scene):
        raise MemoryError("cannot allocate the tangent")

    monkeypatch.setattr("annulus.simulation.discretize", out_of_memory)  # resuming needs it
    row = sweep.run_case(CASE, str(folder))
    after = _result(folder)
    assert row["status"] == "failed" and row["reason"] == "MemoryError: cannot allocate the tangent"
    _agree(row, after)
    assert after["steps"] == before["steps"]  # nothing computed is lost ...
    record, path = load_checkpoint(folder)  # ... and annulus run --resume continues from it
    assert record["steps"] == before["steps"] and path.loads[-1] == before["steps"][-1]["delta"]
    _agree(sweep.run_case(CASE, str(folder)), after)  # a rerun reuses the failed case as it is


def test_an_error_after_the_last_step_fails_the_case_in_both(tmp_path, monkeypatch):
    def disk_full(*args, **kwargs):
        raise OSError("No space left on device")

    monkeypatch.setattr("annulus.simulation.save_fields", disk_full)
    folder = tmp_path / "case"
    row = sweep.run_case(CASE, str(folder))
    record = _result(folder)
    assert row["status"] == "failed" and "No space left on device" in row["reason"]
    assert "final fields or plots missing" in row["reason"]
    _agree(row, record)
    assert record["steps"][-1]["delta"] == pytest.approx(CASE["delta_max"])


def _exit_after_two_steps():
    """Installed in a worker: its process dies at the third measured step, like an OOM kill."""
    import os

    import annulus.simulation as simulation

    measure, calls = simulation.measure, []

    def dying(*args, **kwargs):
        calls.append(None)
        if len(calls) > 2:
            os._exit(1)
        return measure(*args, **kwargs)

    simulation.measure = dying


def test_a_killed_worker_marks_result_and_catalog_failed(tmp_path):
    import logging

    import cloudpickle
    import dask
    from dask.distributed import Client, LocalCluster

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests
    out = tmp_path / "sweep"
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0",
            silence_logs=logging.CRITICAL) as local, Client(local) as client:
        client.run(_exit_after_two_steps)
        (row,) = sweep.run_sweep([CASE], out, scheduler=local.scheduler_address)
    record = _result(row["folder"])
    assert row["status"] == "failed" and row["reason"].startswith("KilledWorker")
    _agree(row, record)
    assert len(record["steps"]) == 2  # the two steps measured before the worker died
    assert _catalog(out) == [_nan_to_none(row)]


def _default_sigint():
    # A shell starts background jobs with SIGINT ignored and Python then keeps it ignored
    # (the sweep would never see the Ctrl-C below): give the child the terminal's default.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_leaves_every_case_interrupted_or_pending_in_both(tmp_path):
    # Longer paths than SPEC's (at least 200 steps of 1e-3), so that Ctrl-C finds cases
    # part-way: the workers may finish a few more steps while the cluster shuts down.
    spec = _write(tmp_path, SPEC.replace("delta_max = 0.006", "delta_max = 0.2"))
    out = tmp_path / "sweep"
    command = [sys.executable, "-m", "annulus.cli", "sweep", str(spec), "--out", str(out),
               "--workers", "2", "--quiet"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               start_new_session=True, preexec_fn=_default_sigint)
    # A hang guard (the suite's budget): the loop ends as soon as a case is part-way.
    deadline, reached = time.monotonic() + 600, False
    while time.monotonic() < deadline and process.poll() is None and not reached:
        reached = _partial(out)
        time.sleep(0.02)
    os.killpg(process.pid, signal.SIGINT)  # what Ctrl-C in a terminal does: the whole group
    _, err = process.communicate(timeout=600)  # a hang guard: shutdown takes what load makes it
    assert reached and process.returncode == 130, err.decode()
    statuses = []
    for row in _catalog(out):
        statuses.append(row["status"])
        if row["status"] == "pending":
            assert not (Path(row["folder"]) / "result.json").exists()
            continue
        record = _result(row["folder"])
        assert row["status"] == record["status"] in ("complete", "interrupted")
        _agree(row, record)
    assert "interrupted" in statuses
    row = next(r for r in _catalog(out) if r["status"] == "interrupted")
    case = {k: row[k] for k in sweep.SCENE_KEYS}
    case["mode_band"] = tuple(case["mode_band"])
    done = sweep.run_case(case, row["folder"])  # what a rerun does with it: resume
    assert done["status"] == "complete" and done["steps"] > row["steps"]
    assert done["delta"] == pytest.approx(0.2)


def test_a_sweep_of_a_sub_list_keeps_every_row(tmp_path, reference, cluster):
    out = tmp_path / "sweep"
    shutil.copytree(reference[0] / "sweep", out)
    cases = sweep.load_spec(reference[0] / "spec.toml")
    expected = _catalog(out)
    (row,) = sweep.run_sweep(cases[1:2], out, scheduler=cluster.scheduler_address)
    assert row["id"] == expected[1]["id"] and row["status"] == "complete"
    _same_rows(_catalog(out), expected)  # all three rows, in their order
    (out / "catalog.json").unlink()  # a lost catalog is rebuilt from the case folders
    sweep.run_sweep(cases[2:], out, scheduler=cluster.scheduler_address)
    assert sorted(r["id"] for r in _catalog(out)) == sorted(r["id"] for r in expected)
    _same_rows(sorted(_catalog(out), key=lambda r: r["id"]),
               sorted(expected, key=lambda r: r["id"]))
