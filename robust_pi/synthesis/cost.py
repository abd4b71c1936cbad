"""Lower estimate of the cost of ``hinfstruct`` on an n-state plant, for a refusal before it starts.

Each evaluation of the closed-loop H∞ norm (robust_pi.synthesis.hamiltonian, Bruinsma-Steinbuch)
solves at least one dense Hamiltonian eigenvalue problem of order 2n (one per bisection level
it tries); a BFGS start stops on its relative decrease over ``window`` iterations, so it makes
at least ``window`` evaluations, and the polish of the best start at least ``polish_window``.
Hence at least (restarts + 1)·window + polish_window units, each measured on this machine
(robust_pi.io.limits.eig_seconds); and at most (restarts + 1)·2·explore_iter + max_iter
iterations, each with one or more evaluations. Memory: a few (2n)² matrices.
"""

from __future__ import annotations

from robust_pi.io.limits import Estimate, eig_seconds
from robust_pi.synthesis.solve import HinfstructOptions


def hinfstruct_estimate(states: int, restarts: int, options: HinfstructOptions = HinfstructOptions(), *,
                        unit: float | None = None) -> Estimate:
    """At-least estimate of ``hinfstruct`` (``unit``: seconds of one order-2n eigenproblem; measured if None)."""
    seconds_per = eig_seconds(2 * states) if unit is None else unit
    units = (restarts + 1) * options.window + options.polish_window
    most = (restarts + 1) * 2 * options.explore_iter + options.max_iter
    return Estimate(seconds=units * seconds_per, memory_bytes=8 * 16.0 * (2 * states) ** 2 + 250e6,
                    what=(f"hinfstruct on a {states}-state plant: at least {units} (at most {most} iterations of) "
                          f"H-inf norm evaluations, each at least one Hamiltonian eigenproblem of order {2 * states} "
                          f"at {seconds_per:.3g} s (measured)"))
