"""Solvers that drive an energy problem through its interface, never its kinematics.

- :mod:`~annulus.solve.minimizer` -- the certified Newton minimizer and :class:`SolveResult`,
- :mod:`~annulus.solve.continuation` -- predictors and path following in the load,
- :mod:`~annulus.solve.stability` -- the smallest tangent eigenpair (escape directions).
"""
