"""Where independent jobs run (docs/cli.md §simulate, --workers and --scheduler): serially, in a local process pool, or on
a running Dask distributed scheduler, all behind ``concurrent.futures.Executor``.

``--workers N`` (N > 1) gives a ``ProcessPoolExecutor`` with the ``spawn`` start method (no
fork of a process that holds threads, e.g. the progress bar's). ``--scheduler ADDRESS`` gives
``distributed.Client(ADDRESS).get_executor()``; Dask is the optional extra
``robust-pi[distributed]``, and a missing install is bad usage (exit 2), not a crash.

A local worker does not outlive the process that started it (``_follow_parent``): on Linux it asks
the kernel for SIGKILL when its parent ends (``prctl(PR_SET_PDEATHSIG)``, prctl(2)), so a run killed
by SIGTERM or SIGKILL leaves no worker behind still computing, or blocked on a result nobody
reads; elsewhere the pool's own shutdown is all there is.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Iterator

from robust_pi.errors import BadInputError


@contextmanager
def job_executor(*, workers: int, scheduler: str | None) -> Iterator[Executor | None]:
    """The executor for ``workers``/``scheduler`` (None means run in this process), shut down after."""
    if scheduler:
        with _dask_client(scheduler) as client:
            yield client.get_executor()
        return
    if workers <= 1:
        yield None
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_follow_parent, initargs=(os.getpid(),)) as pool:
        yield pool


#: prctl option: the signal a process gets when its parent ends (linux/prctl.h)
PR_SET_PDEATHSIG = 1


def _follow_parent(parent: int) -> None:
    """Worker initializer: end this worker when ``parent`` ends (module docstring)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:            # the parent ended before the request took effect
        os._exit(1)


def _dask_client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise BadInputError("needs Dask distributed: pip install 'robust-pi[distributed]'", key="--scheduler") from None
    try:
        return Client(address, timeout=10)
    except (OSError, TimeoutError) as exc:
        raise BadInputError(f"cannot reach the Dask scheduler at {address!r} ({exc})", key="--scheduler") from None
