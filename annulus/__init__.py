"""Föppl–von Kármán simulation of thin elastic sheets on scikit-fem.

The package solves the inner-Lamé problem of Pal, Pocivavsek & Witten
(*Faceted wrinkling by contracting a curved boundary*): an annulus whose inner
edge is drawn onto a smaller cylinder.  One physical concept lives in each module:

- :mod:`annulus.material` -- elastic moduli and constitutive laws,
- :mod:`annulus.kinematics` -- FvK strain and curvature measures,
- :mod:`annulus.space` -- the finite-element spaces (membrane + bending element),
- :mod:`annulus.forms` -- energy, residual and tangent as scikit-fem forms,
- :mod:`annulus.problem` -- the assembled FvK problem (energy, residual, tangent),
- :mod:`annulus.constraints` -- affine constraints ``x = T y + g``,
- :mod:`annulus.solver` -- the safeguarded Newton minimizer,
- :mod:`annulus.mesh` -- structured meshes.
"""

__version__ = "0.1.0"
