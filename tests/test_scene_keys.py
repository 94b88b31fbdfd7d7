"""The scene's keys are declared once, as Scene fields with their metadata.

The command line's flags (``annulus.cli.flags.RUN_FLAGS``) and the sweep's frozen case-id
defaults (``annulus.sweep.ID_DEFAULTS``) are generated from it.
"""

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

#: The scene values catalog schema 2 hashes case ids against (``annulus.sweep.case_id``), as
#: frozen when that schema was introduced: a sweep folder's case ids depend on them, so the
#: metadata must keep reproducing them value for value (lists and None included).
SCHEMA_2_ID_DEFAULTS = {
    "w": 1.0,
    "t": 0.00267,
    "E": 907125.0,
    "nu": 0.475,
    "delta_max": 0.267,
    "imperfection": "mode 12",
    "amplitude": 5.0,
    "seed": 0,
    "mode_band": [2, 40],
    "spectral_slope": 0.0,
    "random_weights": "normal",
    "n_r": 10,
    "n_theta": 192,
    "grading": 0.0,
    "membrane_order": 3,
    "bending": "morley",
    "first_step": 0.0001,
    "max_step": 0.02,
    "elements_per_wavelength": None,
    "problem": "inner-lame",
    "tension_in": 0.0,
    "tension_out": 0.0,
    "rim": "inner-lame",
    "sector": None,
    "protocol": "static",
    "density": 1000.0,
    "ramp_time": 20.0,
    "damping": 5.0,
    "scheme": "backward_euler",
    "time_step": 0.01,
    "max_time_step": 0.2,
    "min_time_step": 1e-06,
    "inplane_inertia": False,
    "dynamic_until": 1.0,
    "end_delta": 1.0,
    "output_every": 10,
    "kinematics": "fvk",
    "noise": 0.0,
}

def test_run_flags_are_the_scene_keys_with_a_flag():
    """``annulus run`` has one ``--key`` option per flagged Scene key, typed and helped by it."""
    from annulus.cli import build_parser
    from annulus.cli.flags import RUN_FLAGS

    flagged = {k.name: (k.flag, k.help) for k in scene_keys() if k.flag is not None}
    assert RUN_FLAGS == run_flags() == flagged
    parser = build_parser()
    run = parser._subparsers._group_actions[0].choices["run"]
    dests = {a.dest for a in run._actions if a.option_strings}
    assert set(flagged) <= dests
    for key, (_, text) in flagged.items():
        action = next(a for a in run._actions if a.dest == key)
        assert action.option_strings == ["--" + key.replace("_", "-")]
        assert action.help.startswith(text)


def test_id_defaults_are_schema_2s():
    """The case-id defaults generated from the metadata are schema 2's frozen values."""
    from annulus.scenes.scene import id_defaults
    from annulus.sweep import ID_DEFAULTS

    assert ID_DEFAULTS == id_defaults() == SCHEMA_2_ID_DEFAULTS
    assert {k: type(v) for k, v in id_defaults().items()} == {
        k: type(v) for k, v in SCHEMA_2_ID_DEFAULTS.items()}


def test_every_key_has_its_metadata():
    """One record per Scene field, in field order, each with help text and a known group."""
    keys = scene_keys()
    assert [k.name for k in keys] == [f.name for f in fields(Scene)]
    for k in keys:
        assert k.help and k.doc and k.group in GROUPS, k.name
        assert k.default == getattr(Scene(), k.name) or k.name in {"n_r", "n_theta"}
    # a key added after ids were frozen has no id default and is hashed against its own
    assert {k.name for k in keys if k.id_default is NO_ID_DEFAULT} == {"step_tolerance",
                                                                        "carry_factorization"}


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
