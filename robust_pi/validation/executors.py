"""Where independent jobs run (docs/cli.md §simulate, --workers and --scheduler): serially, in a local process pool, or on
a running Dask distributed scheduler, all behind ``concurrent.futures.Executor``.

``--workers N`` (N > 1) gives a ``ProcessPoolExecutor`` with the ``spawn`` start method (no
fork of a process that holds threads, e.g. the progress bar's). ``--scheduler ADDRESS`` gives
``distributed.Client(ADDRESS).get_executor()``; Dask is the optional extra
``robust-pi[distributed]``, and a missing install is bad usage (exit 2), not a crash.
"""

from __future__ import annotations

import multiprocessing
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
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


def _dask_client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise BadInputError("needs Dask distributed: pip install 'robust-pi[distributed]'", key="--scheduler") from None
    try:
        return Client(address, timeout=10)
    except (OSError, TimeoutError) as exc:
        raise BadInputError(f"cannot reach the Dask scheduler at {address!r} ({exc})", key="--scheduler") from None
