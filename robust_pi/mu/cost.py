"""Lower estimate of the cost of ``mu_sweep`` on an n-state system, for a refusal before it starts.

The sweep's all-frequency coverage (robust_pi.mu.coverage.crossings) solves one dense Hamiltonian
eigenvalue problem of order 2n per grid point it proves from, and the refinement may add up to
``SweepOptions.max_insertions`` points, so it needs at least (grid points + max_insertions)
such problems when coverage refines fully and at least ``grid points`` always. The unit cost is
measured on this machine (robust_pi.io.limits.eig_seconds); the μ bounds of each point, the
frequency responses and their error balls come on top, so the estimate is a lower one. Memory:
a few dense (2n)² complex matrices at a time, 16·(2n)²·8 bytes allowed for.
"""

from __future__ import annotations

from robust_pi.io.limits import Estimate, eig_seconds


def sweep_estimate(states: int, grid_points: int, max_insertions: int, *, unit: float | None = None) -> Estimate:
    """At-least estimate of ``mu_sweep`` (``unit``: seconds of one order-2n eigenproblem; measured if None)."""
    seconds_per = eig_seconds(2 * states) if unit is None else unit
    units = grid_points + max_insertions
    return Estimate(seconds=units * seconds_per, memory_bytes=8 * 16.0 * (2 * states) ** 2 + 250e6,
                    what=(f"mu sweep of a {states}-state system: at least {units} Hamiltonian eigenproblems of "
                          f"order {2 * states} at {seconds_per:.3g} s each (measured)"))
