"""Bad input, by machine: generated scene files and flag sets.

Every generated input to ``annulus run`` and ``annulus model`` must either be accepted
or refused with exactly one line ``annulus: error: ...`` and exit code 2: never a
traceback, never a result folder left behind.  ``annulus run`` is stopped before its
first step (the discretization is replaced by a stand-in that records the scene and
raises KeyboardInterrupt, as a Ctrl-C during setup would), so no solve runs; an accepted
scene must survive the round trip through its ``params`` that ``--resume`` makes, and a
small accepted scene must build its discretized problem.
"""

import contextlib
import io
import json
import math
import tempfile
from dataclasses import fields
from pathlib import Path
from unittest import mock

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from annulus import simulation
from annulus.cli import main
from annulus.scenes import discretize
from annulus.scenes.scene import Scene, load_scene

KEYS = [f.name for f in fields(Scene)]
FLAG_KEYS = ["w", "t", "E", "nu", "delta_max", "imperfection", "amplitude", "seed", "n_r",
             "n_theta", "grading", "sector", "elements_per_wavelength"]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-2, max_value=2),
    st.floats(min_value=1e-6, max_value=1e-2),
    st.integers(min_value=-3, max_value=400),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, 1, 2, 6, 12, 24, 48, 192, 0.5, 0.475, 0.267, 2.67e-3, 0.907125e6]),
)
imperfections = st.one_of(
    st.sampled_from(["mode 6", "mode 12", "mode 25", "random", "none", "", "mode", "mode 1",
                     "mode 6.5", "mode -4", "mode ²", "random 3", "Mode 6", " mode  12 "]),
    st.builds(lambda m: f"mode {m}", st.integers(min_value=-5, max_value=10**6)),
    st.text(max_size=12),
)
values = st.one_of(numbers, imperfections, st.booleans(),
                   st.lists(st.integers(min_value=-2, max_value=60), max_size=3))


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)  # JSON's escapes are TOML basic-string escapes
    return "[" + ", ".join(_toml_value(v) for v in value) + "]"


#: Values in each key's range, so that about half the generated scenes are accepted.
PLAUSIBLE = {
    "w": st.floats(0.2, 2.0), "t": st.floats(1e-4, 5e-3), "E": st.floats(1e5, 1e7),
    "nu": st.floats(0.0, 0.49), "delta_max": st.floats(1e-3, 0.5),
    "imperfection": st.one_of(st.sampled_from(["random", "none"]),
                              st.integers(2, 40).map(lambda m: f"mode {m}")),
    "amplitude": st.floats(0.0, 10.0), "seed": st.integers(0, 1000),
    "mode_band": st.tuples(st.just(2), st.integers(2, 40)).map(list),
    "spectral_slope": st.floats(0.0, 2.0), "n_r": st.integers(2, 30),
    "n_theta": st.sampled_from([48, 96, 144, 192, 240, 600]), "grading": st.floats(0.0, 0.9),
    "membrane_order": st.integers(1, 3), "first_step": st.floats(1e-5, 1e-3),
    "max_step": st.floats(1e-3, 0.05), "sector": st.integers(1, 4),
    "elements_per_wavelength": st.integers(6, 30),
}
scene_tables = st.tuples(
    st.fixed_dictionaries({}, optional=PLAUSIBLE),
    st.dictionaries(st.one_of(st.sampled_from(KEYS), st.sampled_from(["colour", "n-r"])),
                    values, max_size=1),
).map(lambda parts: {**parts[0], **parts[1]})
flag_values = st.one_of(numbers.map(str), imperfections,
                        st.text(alphabet="0123456789.e-+xn", max_size=6))
flag_sets = st.tuples(
    st.fixed_dictionaries({}, optional={k: PLAUSIBLE[k].map(str) for k in FLAG_KEYS}),
    st.lists(st.tuples(st.sampled_from(FLAG_KEYS), flag_values), max_size=1),
).map(lambda parts: list(parts[0].items()) + parts[1])


def _stand_in(accepted):
    """Replaces discretize in annulus.simulation: records the scene, then stops the run."""

    def build(scene):
        accepted.append(scene)
        if scene.n_r * scene.n_theta <= 600:
            discretize(scene)  # a small valid scene must also discretize
        raise KeyboardInterrupt

    return build


def _call(argv):
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _refused_in_one_line(code, err):
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("annulus: error: "), err
    assert "Traceback" not in err


def _check_run(argv, folder, accepted):
    code, _, err = _call(argv)
    event(f"exit {code}")
    assert not folder.exists(), f"{argv} left {folder}"
    if code == 130:  # accepted, stopped before the first step
        assert len(accepted) == 1 and isinstance(accepted[0], Scene)
        assert "nothing was saved" in err and "Traceback" not in err
        assert load_scene(None, accepted[0].to_dict()) == accepted[0]  # what --resume does
    else:
        assert not accepted
        _refused_in_one_line(code, err)


SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@SETTINGS
@given(table=scene_tables, flags=flag_sets, garbage=st.booleans())
def test_generated_scene_files_and_run_flags(table, flags, garbage):
    stopped_runs: list = []
    with (tempfile.TemporaryDirectory() as tmp,
          mock.patch.object(simulation, "discretize", _stand_in(stopped_runs))):
        scene = Path(tmp) / "scene.toml"
        text = "\n".join(f"{key} = {_toml_value(value)}" for key, value in table.items())
        scene.write_text(text[::-1] if garbage else text)
        argv = ["run", str(scene), "--quiet", "--out", str(Path(tmp) / "out")]
        for key, value in flags:
            argv += ["--" + key.replace("_", "-"), value]
        _check_run(argv, Path(tmp) / "out", stopped_runs)


model_flags = st.tuples(
    st.fixed_dictionaries(
        {"--w": st.floats(0.2, 2.0).map(str), "--m": st.integers(2, 60).map(str),
         "--delta": st.floats(1e-3, 0.9).map(str)},
        optional={"--t": PLAUSIBLE["t"].map(str), "--E": PLAUSIBLE["E"].map(str),
                  "--nu": PLAUSIBLE["nu"].map(str),
                  "--surface": st.sampled_from(["shape.vtu", "shape.obj", "shape.STL",
                                                "shape.su2", "nodir/x.vtu", "x.xyz123",
                                                "noext", ""])}),
    st.dictionaries(st.sampled_from(["--w", "--m", "--delta", "--t", "--E", "--nu"]),
                    flag_values, max_size=1),
).map(lambda parts: {**parts[0], **parts[1]})


@SETTINGS
@given(flags=model_flags, as_json=st.booleans())
def test_generated_model_flags(flags, as_json):
    with tempfile.TemporaryDirectory() as tmp:
        argv = ["model", *(["--json"] if as_json else [])]
        for flag, value in flags.items():
            argv += [flag, str(Path(tmp) / value) if flag == "--surface" and value else value]
        code, out, err = _call(argv)
        event(f"exit {code}")
        if code == 0:
            assert err == "" and out
            if as_json:
                json.loads(out)
        else:
            _refused_in_one_line(code, err)
