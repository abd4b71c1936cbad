"""Compiled (numba) kernel of the μ lower bound: the power iteration (power.py), compiled once per
machine (numba's on-disk cache) and then loaded in milliseconds; its numpy counterpart is
``robust_pi.mu.lower``'s reference path, which it is tested equal to."""
