"""Scenes: what is simulated, from its description to the discretized problem.

- :mod:`~annulus.scenes.scene` -- the :class:`Scene` inputs and the TOML reader,
- :mod:`~annulus.scenes.imperfections` -- stress-free reference deflections,
- :mod:`~annulus.scenes.symmetry` -- cyclic sectors (ties across the cuts),
- :mod:`~annulus.scenes.rims` -- rim conditions: drawn onto a cylinder, sliding on it, tied,
- :mod:`~annulus.scenes.sheet` -- the discretized annulus every scene shares,
- :mod:`~annulus.scenes.inner_lame` -- the inner-Lamé rim conditions and :class:`InnerLame`,
- :mod:`~annulus.scenes.lame` -- the classical Lamé problem (rim tensions),
- :mod:`~annulus.scenes.buckling` -- linear buckling of the flat state, ``Delta_c(m)``,
- :mod:`~annulus.scenes.exact_sheet` -- the inner-Lamé scene in geometrically exact kinematics,
- :mod:`~annulus.scenes.exact_lame` -- the Lamé problem in geometrically exact kinematics.
"""

from .exact_lame import ExactLame
from .exact_sheet import ExactInnerLame
from .inner_lame import InnerLame
from .lame import Lame
from .scene import MIN_ELEMENTS_PER_WAVELENGTH, ONE_PERCENT_RESOLUTION, Scene, load_scene


def discretize(scene: Scene) -> InnerLame | Lame:
    """The discretized problem of ``scene``: :class:`Lame`, :class:`InnerLame` or, with
    ``kinematics = "exact"``, :class:`ExactLame` and :class:`ExactInnerLame`."""
    if scene.kinematics == "exact":
        return ExactLame(scene) if scene.problem == "lame" else ExactInnerLame(scene)
    return Lame(scene) if scene.problem == "lame" else InnerLame(scene)


__all__ = ["ExactInnerLame", "ExactLame", "InnerLame", "Lame", "MIN_ELEMENTS_PER_WAVELENGTH",
           "ONE_PERCENT_RESOLUTION", "Scene", "discretize", "load_scene"]
