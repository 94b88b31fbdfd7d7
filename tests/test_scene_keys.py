"""The scene's keys are declared once, as Scene fields with their metadata.

The command line's flags (``annulus.cli._RUN_FLAGS``) and the sweep's frozen case-id defaults
(``annulus.sweep.ID_DEFAULTS``) are literals elsewhere; the metadata must reproduce them
exactly, so that either literal can be replaced by the function without changing a flag, a
help line or a case id.
"""

import importlib
from dataclasses import fields

import pytest

from annulus.scenes.scene import (
    GROUPS,
    NO_ID_DEFAULT,
    Scene,
    key_table,
    load_scene,
    resolve_mesh,
    run_flags,
    scene_keys,
)


def test_run_flags_are_the_command_lines():
    """Every ``annulus run`` flag, its type and its help line come from the metadata."""
    literal = importlib.import_module("annulus.cli")._RUN_FLAGS
    assert run_flags() == literal


def test_id_defaults_are_the_sweeps():
    """The frozen case-id defaults are the sweep's, value for value (lists, None included)."""
    from annulus.scenes.scene import id_defaults

    literal = importlib.import_module("annulus.sweep").ID_DEFAULTS
    assert id_defaults() == literal
    assert {k: type(v) for k, v in id_defaults().items()} == {
        k: type(v) for k, v in literal.items()}


def test_every_key_has_its_metadata():
    """One record per Scene field, in field order, each with help text and a known group."""
    keys = scene_keys()
    assert [k.name for k in keys] == [f.name for f in fields(Scene)]
    for k in keys:
        assert k.help and k.doc and k.group in GROUPS, k.name
        assert k.default == getattr(Scene(), k.name) or k.name in {"n_r", "n_theta"}
    # a key added after ids were frozen has no id default and is hashed against its own
    assert {k.name for k in keys if k.id_default is NO_ID_DEFAULT} == {"step_tolerance"}


def test_key_table_lists_every_key_once():
    """The markdown table has one row per key, under its group's heading."""
    table = key_table()
    rows = [line for line in table.splitlines() if line.startswith("| `")]
    assert [row.split("`")[1] for row in rows] == [
        k.name for g in GROUPS for k in scene_keys() if k.group == g]
    assert "| `sector` | int | None | `(off)` | `--sector` |" in table
    assert table.count("### ") == len(GROUPS)


def test_the_wavelength_sets_the_mesh_before_the_scene_is_built():
    """``elements_per_wavelength = N`` gives ``n_theta = N M`` and ``n_r = max(2, round(N w))``."""
    keys = resolve_mesh({"w": 0.5, "imperfection": "eigen 10", "elements_per_wavelength": 8})
    assert (keys["n_theta"], keys["n_r"]) == (80, 4)
    scene = Scene(w=1.0, imperfection="mode 25", elements_per_wavelength=24, sector=1)
    assert (scene.n_theta, scene.n_r) == (600, 24)
    loaded = load_scene(None, {"imperfection": "mode 25", "elements_per_wavelength": 24})
    assert (loaded.n_theta, loaded.n_r) == (600, 24)


@pytest.mark.parametrize("keys", [
    {"imperfection": "random", "elements_per_wavelength": 24},
    {"imperfection": "mode 8", "elements_per_wavelength": 4},
])
def test_the_wavelength_needs_a_mode_and_six_elements(keys):
    """A mesh from the wavelength needs a mode and MIN_ELEMENTS_PER_WAVELENGTH elements."""
    with pytest.raises(ValueError, match="elements_per_wavelength"):
        resolve_mesh(keys)
