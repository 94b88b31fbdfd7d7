"""The flags of ``annulus run``: one scene key each, in one table (:data:`RUN_FLAGS`)."""

from __future__ import annotations

import argparse
import math

#: Scene key -> (type, help text) of every ``annulus run`` flag ``--key`` (underscores as
#: dashes).  The flag overrides the scene file's key of the same name.
RUN_FLAGS = {
    "w": (float, "annulus width (inner radii, m)"),
    "t": (float, "thickness (m)"),
    "E": (float, "Young's modulus (Pa)"),
    "nu": (float, "Poisson ratio"),
    "delta_max": (float, "final contraction Delta of the inner rim (inner radii)"),
    "imperfection": (str, "'mode M', 'eigen M', 'eigen', 'random' or 'none'"),
    "amplitude": (float, "imperfection amplitude (units of t)"),
    "noise": (float, "random field (units of t) added to a 'mode M', 'eigen' or 'none' start"),
    "seed": (int, "seed of the random imperfection (>= 0)"),
    "random_weights": (str, "'normal' or 'equal' weights of the random series"),
    "n_r": (int, "element rows across the width"),
    "n_theta": (int, "element columns around the full circle"),
    "grading": (float, "radial grading toward the inner rim, in [0, 1)"),
    "sector": (int, "simulate this many wavelengths of a 'mode M' scene (cyclic symmetry)"),
    "elements_per_wavelength": (int, "set n_theta = N M, n_r = N w from the mode M"),
    "rim": (str, "inner-rim condition: 'inner-lame', 'clamped' or 'slip'"),
    "problem": (str, "'inner-lame' (Delta prescribed) or 'lame' (rim tensions, docs/scenes.md)"),
    "tension_in": (float, "inner-rim tension T_in (N/m), problem lame"),
    "tension_out": (float, "outer-rim tension T_out (N/m), problem lame"),
    "protocol": (str, "'static' (quasi-static path) or 'dynamic' (docs/dynamics.md)"),
    "density": (float, "mass density (kg/m^3), dynamic protocol"),
    "ramp_time": (float, "ramp time T of the rim (s), dynamic protocol"),
    "damping": (float, "mass-proportional damping c (1/s), dynamic protocol"),
    "scheme": (str, "'backward_euler' or 'average_acceleration', dynamic protocol"),
    "step_tolerance": (float, "local error per time step, 0 = off (docs/dynamics.md)"),
    "dynamic_until": (float, "hybrid: dynamics up to this Delta, then quasi-static"),
    "end_delta": (float, "dynamic: end the run at this Delta of the unchanged ramp"),
    "bending": (str, "bending element: 'morley', 'dkt' or 'argyris' (docs/elements.md)"),
    "kinematics": (str, "'fvk' or 'exact' (geometrically exact, docs/exact.md)"),
}


def flag(key: str) -> str:
    """The command-line flag of scene key ``key`` (``delta_max`` -> ``--delta-max``)."""
    return "--" + key.replace("_", "-")


def finite(text: str) -> float:
    """argparse type: a finite float."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def run_help(key: str, text: str, defaults: dict, one_percent: int) -> str:
    """Help text of the run flag of ``key``, with its default."""
    if key in defaults and defaults[key] is not None:
        return f"{text} (default: {defaults[key]})"
    if key == "sector":
        return f"{text}; without a mesh: {one_percent} elements per wavelength (default: off)"
    return f"{text} (default: off)"


def add_run_flags(parser: argparse.ArgumentParser, defaults: dict, one_percent: int) -> None:
    """Add one ``--key`` option per entry of :data:`RUN_FLAGS` to ``parser`` (default None)."""
    for key, (kind, text) in RUN_FLAGS.items():
        parser.add_argument(flag(key), dest=key, type=finite if kind is float else kind,
                            default=None, help=run_help(key, text, defaults, one_percent))
