"""Exact and rigorous proof tools of the uncertain plant: the exact sampled-data response and the
branch-and-bound proof of its cover (python-flint arb), Sturm positivity, interval bisection,
forward-mode ball derivatives."""
