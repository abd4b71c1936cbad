"""Compiled (numba) kernels of the μ bounds: the per-matrix BFGS of the D-G bound from an Osborne
start (bfgs.py; the start itself is robust_pi.mu.osborne), the compiled upper bound drivers
(bound.py), the general (mixed real/complex) objective (general.py), the shared kernels
(kernels.py: pencil eigenvalues, smoothed maximum) and the lower bound's power iteration (power.py).

Each module is also the reference for its numpy counterpart elsewhere in ``robust_pi.mu``; the
kernels are compiled once per machine (numba's on-disk cache) and then load in milliseconds.
"""
