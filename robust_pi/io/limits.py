"""Resource limits: refuse a job whose estimated time or memory is out of bounds, before starting it.

A verb whose cost grows with its input (Monte Carlo runs, plant order) estimates the cost from
per-unit costs measured on the package's own kernels (the constants live beside each estimate,
with how they were measured) and refuses, with exit 2, a job whose estimate exceeds

* the memory available to the process (``MemAvailable`` of /proc/meminfo, else the physical
  memory): such a job would be killed by the kernel, so no flag overrides this refusal;
* a budget the user can raise with the flag the message names (the override).

The refusal message gives the estimated time and memory, so the user can decide. An estimate that
is only a lower one cannot promise the budget, so such verbs also run under ``wall_clock_limit``:
the computation is stopped when the budget of wall-clock time is spent (exit 2, the flag named),
before anything is written.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import threading
import time
from dataclasses import dataclass

from robust_pi.errors import BadInputError


@dataclass(frozen=True)
class Estimate:
    """Estimated wall time (s) and peak memory (bytes) of a job, and what it is made of."""

    seconds: float
    memory_bytes: float
    what: str

    def describe(self) -> str:
        return f"{self.what}: estimated {format_seconds(self.seconds)} and {format_bytes(self.memory_bytes)} of memory"


def format_seconds(seconds: float) -> str:
    """``12 s``, ``3.4 min``, ``2.1 h``."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def format_bytes(count: float) -> str:
    """``512 MB``, ``3.2 GB`` (decimal units)."""
    return f"{count / 1e6:.0f} MB" if count < 1e9 else f"{count / 1e9:.1f} GB"


def available_memory() -> float | None:
    """Bytes the process may still allocate: ``MemAvailable`` (Linux), else physical memory, else None."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def refuse_beyond(estimate: Estimate, *, within_budget: bool, override: str, source: str, key: str,
                  memory: float | None = None) -> None:
    """Raise ``BadInputError`` (exit 2) if the job would not fit in memory, or is over the budget.

    ``within_budget``: the caller's test of the user's budget (e.g. ``runs <= max_runs``);
    ``override``: the flag that raises that budget, named in the message; ``memory``: the bytes
    available (default: ``available_memory()``).
    """
    free = available_memory() if memory is None else memory
    if free is not None and estimate.memory_bytes > free:
        raise BadInputError(f"refused: {estimate.describe()}, more than the {format_bytes(free)} available "
                            f"(the process would be killed; {override} does not override this): make the job smaller",
                            source=source, key=key)
    if not within_budget:
        raise BadInputError(f"refused: {estimate.describe()}; raise {override} to run it anyway",
                            source=source, key=key)


def eig_seconds(order: int, *, seed: int = 0) -> float:
    """Measured wall time (s) of one dense nonsymmetric eigenvalue problem of ``order`` on this
    machine (numpy.linalg.eigvals of a seeded Gaussian matrix; the best of two when it is quick).

    This is the per-unit cost of the Hamiltonian / imaginary-axis tests of mu coverage and of the
    H-inf norm (order 2n for an n-state system): O(order^3), so measured rather than assumed.
    """
    import time

    import numpy as np

    matrix = np.random.default_rng(seed).standard_normal((max(order, 1), max(order, 1)))
    best = float("inf")
    for _ in range(2):
        start = time.perf_counter()
        np.linalg.eigvals(matrix)
        best = min(best, time.perf_counter() - start)
        if best > 0.5:
            break
    return best


class _TimeUp(BaseException):
    """Raised from SIGALRM inside a ``wall_clock_limit`` block. A BaseException, like
    KeyboardInterrupt, so that no ``except Exception`` of the computation takes it for a fault."""


#: Seconds between repeated alarms once the budget is spent (a stop swallowed by compiled code).
_REPEAT = 0.05


@contextlib.contextmanager
def wall_clock_limit(seconds: float, *, override: str, source: str, key: str, what: str):
    """Stop the block after ``seconds`` of wall-clock time with ``BadInputError`` (exit 2) naming
    ``override``, the flag that raises the budget.

    ``setitimer(ITIMER_REAL)`` delivers SIGALRM when the time is up, and again every ``_REPEAT``
    s; CPython runs the handler in the main thread at the next bytecode boundary (or when compiled
    code checks for signals), where it raises. Compiled code that checks signals may swallow that
    exception and fail in its own way (CasADi returns no result), so once the time is up any
    exception leaving the block, and a block that ends normally after all, is the stop: a run past
    its budget never yields a result. The previous handler is restored and the timer cancelled on
    exit. Outside the main thread (no signal handlers there) the block runs without a limit.
    Outputs written after the block are unaffected: a stopped run writes nothing.
    """
    if not math.isfinite(seconds) or threading.current_thread() is not threading.main_thread():
        yield
        return
    up = []

    def time_up(signum, frame):
        up.append(time.monotonic())
        raise _TimeUp()

    started = time.monotonic()
    previous = signal.signal(signal.SIGALRM, time_up)
    signal.setitimer(signal.ITIMER_REAL, max(seconds, 1e-3), _REPEAT)
    try:
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0.0)   # an alarm just before this is caught below
        if up:
            raise _TimeUp()
    except BaseException as exc:
        if not up or isinstance(exc, KeyboardInterrupt):
            raise
        spent = time.monotonic() - started
        shown = f"{spent:.2g} s" if spent < 10 else format_seconds(spent)
        raise BadInputError(f"stopped after {shown} of wall-clock time, the budget of {what}; "
                            f"nothing was written: raise {override} to let it run longer",
                            source=source, key=key) from None
    finally:
        signal.signal(signal.SIGALRM, previous)
