r"""The heading gain schedule as the kernel's arrays (control.control_update, firmware.heading_scheduled).

A schedule is any object with ``e_breakpoints`` (m,), ``de_breakpoints`` (n,) — |e_y| in rad and
|Δe_y| in rad per control period, each non-negative and strictly increasing — and node gains
``kp`` (m, n) > 0 (1/s), ``ki`` (m, n) >= 0 (1/s^2), e.g. robust_pi.export.schedule.ScheduleTable
(the gains@1 reader). The kernel interpolates them bilinearly (heading_law.scheduled_gains). Without a schedule the kernel gets 1-element placeholder
arrays and the flag off, so the fixed PI runs exactly as before.
"""

from __future__ import annotations

import numpy as np

from robust_pi.errors import BadInputError

SOURCE = "engine inputs"
KEY = "FirmwareParams.heading_schedule"


def packed_schedule(schedule) -> tuple[tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]], bool]:
    """(((e_bp, de_bp), (kp, ki)) as contiguous float64 arrays, on); placeholders and False for None.

    Two homogeneous pairs (not one mixed 4-tuple): numba's parallel kernel passes them as uniform tuples."""
    if schedule is None:
        return ((np.zeros(1), np.zeros(1)), (np.zeros((1, 1)), np.zeros((1, 1)))), False
    e_bp = _axis(schedule.e_breakpoints, "e_breakpoints")
    de_bp = _axis(schedule.de_breakpoints, "de_breakpoints")
    kp = _table(schedule.kp, (e_bp.size, de_bp.size), "kp", positive=True)
    ki = _table(schedule.ki, (e_bp.size, de_bp.size), "ki", positive=False)
    return ((e_bp, de_bp), (kp, ki)), True


def _axis(values, name: str) -> np.ndarray:
    bp = np.ascontiguousarray(values, dtype=float)
    if bp.ndim != 1 or bp.size == 0 or not np.all(np.isfinite(bp)) or bp[0] < 0 or np.any(np.diff(bp) <= 0):
        raise BadInputError("breakpoints must be a non-empty, finite, non-negative, strictly increasing list",
                            source=SOURCE, key=f"{KEY}.{name}")
    return bp


def _table(values, shape: tuple[int, int], name: str, *, positive: bool) -> np.ndarray:
    table = np.ascontiguousarray(values, dtype=float)
    if table.shape != shape or not np.all(np.isfinite(table)) or np.any(table < 0) or (positive and np.any(table == 0)):
        raise BadInputError(f"expected a finite {shape} table, {'> 0' if positive else '>= 0'}",
                            source=SOURCE, key=f"{KEY}.{name}")
    return table
