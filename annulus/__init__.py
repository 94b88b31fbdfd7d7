"""Föppl–von Kármán simulation of thin elastic sheets on scikit-fem.

The package solves the inner-Lamé problem of Pal, Pocivavsek & Witten
(*Faceted wrinkling by contracting a curved boundary*): an annulus whose inner
edge is drawn onto a smaller cylinder.  The tree shows the architecture, one job
per subpackage and one physical concept per module:

- :mod:`annulus.engine` -- material, kinematics, spaces and elements, weak forms,
  assembly, the FvK energy problem, constraints, linear algebra, meshes;
- :mod:`annulus.solve` -- the minimizer, load stepping (continuation);
- :mod:`annulus.scenes` -- scene inputs, imperfections, cyclic sectors, the
  inner-Lamé rim conditions;
- :mod:`annulus.observe` -- ring observables and the measurements of a run;
- top level -- the command line (:mod:`~annulus.cli`), run folders (:mod:`~annulus.io`,
  :mod:`~annulus.simulation`), plots and benchmarks.

Only the command-line layer imports :mod:`validation`.
"""

__version__ = "0.1.0"
