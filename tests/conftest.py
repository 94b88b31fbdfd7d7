"""Shared fixtures: small meshes, spaces and problems."""

import numpy as np
import pytest


@pytest.fixture
def rng():
    """A seeded generator so that every random test is reproducible."""
    return np.random.default_rng(20240613)
