"""Shared fixtures: small meshes, spaces and problems; the run's conditions in the header."""

import os

import numpy as np
import pytest


def _conditions(config) -> str:
    """The conditions that set the last digits of a result and the order of the tests
    (docs/contributing_tests.md): the BLAS and its variables, the usable CPUs, the seed."""
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        library = f"{blas.get('name', '?')} {blas.get('version', '')}".strip()
    except Exception:  # numpy < 1.26 has no dict form; the header is only informative
        library = "unknown"
    knobs = " ".join(f"{k}={os.environ[k]}" for k in
                     ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                      "OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES") if k in os.environ)
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    seed = getattr(config.option, "randomly_seed", None)
    order = (f"random order, reproduce with --randomly-seed={seed}" if isinstance(seed, int)
             else "file order")
    return f"blas: {library}; usable cpus: {cpus}; {knobs or 'no BLAS/CPU variables set'}; {order}"


_START: dict = {}


@pytest.hookimpl(trylast=True)  # after pytest-randomly has drawn its seed
def pytest_configure(config):
    # Taken before any test runs: dask sets the BLAS variables in the process that starts a
    # cluster, which says nothing about the BLAS the suite ran with.
    _START["conditions"] = _conditions(config)


def pytest_report_header(config):
    return _START.get("conditions") or _conditions(config)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """Repeat the conditions after the results, where ``pytest -q`` (CI) also shows them."""
    terminalreporter.write_line(_START.get("conditions") or _conditions(config))


@pytest.fixture
def rng():
    """A seeded generator so that every random test is reproducible."""
    return np.random.default_rng(20240613)


@pytest.fixture
def interrupt_after():
    """``interrupt_after(scene, folder, n)``: run ``scene`` into ``folder`` and stop it as
    Ctrl-C would (a KeyboardInterrupt from the progress callback) after its ``n``-th step."""
    from annulus.simulation import run_scene

    def run(scene, folder, n: int) -> None:
        seen = []

        def stop(step, measured):
            seen.append(step)
            if len(seen) == n:
                raise KeyboardInterrupt

        with pytest.raises(KeyboardInterrupt):
            run_scene(scene, folder, progress=stop)

    return run
