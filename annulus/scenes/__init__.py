"""Scenes: what is simulated, from its description to the discretized problem.

- :mod:`~annulus.scenes.scene` -- the :class:`Scene` inputs and the TOML reader,
- :mod:`~annulus.scenes.imperfections` -- stress-free reference deflections,
- :mod:`~annulus.scenes.symmetry` -- cyclic sectors (ties across the cuts),
- :mod:`~annulus.scenes.inner_lame` -- the inner-Lamé rim conditions and :class:`InnerLame`,
- :mod:`~annulus.scenes.buckling` -- linear buckling of the flat state, ``Delta_c(m)``.
"""

from .inner_lame import InnerLame
from .scene import MIN_ELEMENTS_PER_WAVELENGTH, ONE_PERCENT_RESOLUTION, Scene, load_scene

__all__ = ["InnerLame", "MIN_ELEMENTS_PER_WAVELENGTH", "ONE_PERCENT_RESOLUTION", "Scene",
           "load_scene"]
