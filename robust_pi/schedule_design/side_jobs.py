r"""A schedule tune's work besides the node certificates, as jobs on the same executor (docs/cli.md §tune).

Besides the distinct node pairs' certificates (jobs.py), a schedule tune

* measures each node's effective-gain sector on the slip plant (sector.py) and validates the schedule,
  the scenario's traditional PI and the small-error node's fixed PI on the nonlinear plant
  (robust_pi.validation.outcome): one job (``nonlinear_job``), since both run the simulation engine and
  a worker then loads its compiled kernels once;
* tries one common Lyapunov matrix over the hull of the table's gains (hull.py): a second job
  (``hull_job``), on the problem shipped as for the cell jobs (jobs.ship).

Each is a pure function of its arguments (the same seeded draws, the same LMI data wherever it runs), so
its result does not depend on where it ran. On an executor (``tune --workers N``, ``--scheduler``) both
are submitted before the cell jobs, so they run beside the certificates instead of after them; without
one they run in this process, when asked for, in the order of the serial tune. The outputs are the same
either way, byte for byte.
"""

from __future__ import annotations

import pickle
from concurrent.futures import Executor
from typing import Callable

from robust_pi.schedule_design.hull import hull_certificate
from robust_pi.schedule_design.jobs import shipped_problem, ship

#: Nonlinear validation of a schedule tune: draws of the scenario (and its heavy corner), as for every tune.
VALIDATION_RUNS = 16
#: The controllers of that validation, in the order of the report.
NAMES = ("scheduled", "traditional (scenario baseline)", "fixed (small-error node)")


def nonlinear_job(scenario, table, baseline: tuple[float, float], omega: float, seed: int) -> bytes:
    """``jobs.ship`` of ``nonlinear``'s (sectors, validation): bytes, since the outcome holds read-only
    mapping views, which the standard pickle of a process pool's results cannot store."""
    return ship(nonlinear(scenario, table, baseline, omega, seed))


def nonlinear(scenario, table, baseline: tuple[float, float], omega: float, seed: int):
    """(sectors, validation) of the module docstring: ``node_sectors`` at ``omega`` and ``run_outcome`` of
    the schedule ``table``, the ``baseline`` PI and the fixed PI of the table's node (0, 0)."""
    from robust_pi.schedule_design.sector import node_sectors
    from robust_pi.validation.outcome import OutcomeOptions, run_outcome

    sectors = node_sectors(scenario, table.e_breakpoints, table.kp, omega)
    small = (float(table.kp[0, 0]), float(table.ki[0, 0]))
    validation = run_outcome(scenario, {NAMES[0]: table, NAMES[1]: baseline, NAMES[2]: small},
                             OutcomeOptions(runs=VALIDATION_RUNS, seed=seed))
    return sectors, validation


def hull_job(shipped: bytes, kp, ki) -> dict:
    """The hull entry (hull.hull_certificate) of the table (kp, ki) for the shipped problem's loop."""
    return hull_certificate(shipped_problem(shipped).loop, kp, ki)


class SideJobs:
    """The two side jobs of one tune: submitted to ``executor`` at once, or (None) run here when asked for."""

    def __init__(self, executor: Executor | None, *, scenario, table, baseline, omega: float, seed: int,
                 shipped: bytes | None, loop=None):
        self._values: dict[str, Callable[[], object]] = {}
        args = (scenario, table, baseline, omega, seed)
        if executor is None:
            self._values["nonlinear"] = lambda: nonlinear(*args)
            self._values["hull"] = lambda: hull_certificate(loop, table.kp, table.ki)
            return
        measured = executor.submit(nonlinear_job, *args)
        hull = executor.submit(hull_job, shipped, table.kp, table.ki)
        self._values["nonlinear"] = lambda: pickle.loads(measured.result())
        self._values["hull"] = hull.result

    def nonlinear(self):
        """(sectors, validation): waits for the job, or runs it here."""
        return self._values["nonlinear"]()

    def hull(self) -> dict:
        """The hull entry: waits for the job, or runs it here."""
        return self._values["hull"]()
