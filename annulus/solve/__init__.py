"""Solvers that drive an energy problem through its interface, never its kinematics.

- :mod:`~annulus.solve.minimizer` -- the certified trust-region Newton minimizer and
  :class:`SolveResult`,
- :mod:`~annulus.solve.continuation` -- predictors and path following in the load.
"""
