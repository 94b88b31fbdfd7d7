"""The finite-element engine: from material and kinematics to an assembled energy problem.

- :mod:`~annulus.engine.material` -- elastic moduli and constitutive laws,
- :mod:`~annulus.engine.kinematics` -- FvK strain and curvature measures,
- :mod:`~annulus.engine.space` -- membrane and bending spaces (element registry),
- :mod:`~annulus.engine.forms` -- energy, residual and tangent as scikit-fem forms,
- :mod:`~annulus.engine.assembly` -- the vectorized tangent kernel,
- :mod:`~annulus.engine.fvk` -- the FvK energy problem (``energy``, ``linearize``, ``relax``),
- :mod:`~annulus.engine.constraints` -- affine constraints ``x = T y + g``,
- :mod:`~annulus.engine.linalg` -- symmetric factorizations with inertia,
- :mod:`~annulus.engine.mesh` -- structured meshes.

Nothing here knows about scenes, solvers or the command line.
"""
