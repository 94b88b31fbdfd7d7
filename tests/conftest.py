"""Shared fixtures: small meshes, spaces and problems."""

import numpy as np
import pytest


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
