"""The flags of ``annulus run``: one scene key each, in one table (:data:`RUN_FLAGS`)."""

from __future__ import annotations

import argparse
import math

from ..scenes.scene import run_flags

#: Scene key -> (type, help text) of every ``annulus run`` flag ``--key`` (underscores as
#: dashes), generated from the :class:`~annulus.scenes.scene.Scene` fields' metadata
#: (:func:`~annulus.scenes.scene.run_flags`), the one place a scene key is declared.  The flag
#: overrides the scene file's key of the same name.
RUN_FLAGS = run_flags()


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
