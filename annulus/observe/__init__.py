"""What is measured on a state.

- :mod:`~annulus.observe.observables` -- ring observables (wavenumber, slopes, strains),
- :mod:`~annulus.observe.measurements` -- the per-step measurements of a run.
"""
