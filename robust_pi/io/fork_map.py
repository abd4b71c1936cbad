"""Map a pure function over independent items on this machine's cores, results in input order.

For CPU-bound pure-Python work that holds the GIL (least-squares fits, arb box checks), threads
do not help; processes do. ``ordered_map`` uses a pool of ``fork``-ed worker processes, which
start in milliseconds because they inherit the parent's imported modules (a ``spawn``-ed worker
would import the package again, seconds of CPU, about what the work saves on two cores). Forking a
process that runs other threads is unsafe (a lock held by another thread stays held in the child),
so the pool is used only when the calling process runs a single Python thread, on Linux (macOS has
``fork`` but its system libraries are not fork-safe, which is why Python does not default to it there);
otherwise, and for ``workers <= 1`` or fewer than two items, the items are mapped in this
process. Each item's result is the same function on the same input either way, so the results do
not depend on where they ran.

Results are yielded in input order as they complete; a caller that stops iterating (e.g. the first
failure decides the answer) closes the generator, and the items not yet started are cancelled.
An item whose ``fn`` raises in a worker is run again in this process, which raises the same exception
at that item (``fn`` is pure), so the caller sees the exception itself, not a pickled copy of it
(an exception with keyword-only fields may not survive pickling). If a worker dies, the items
without a result are mapped in this process.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Iterable, Iterator, TypeVar

T = TypeVar("T")
R = TypeVar("R")

#: the worker limit set by ``limit_workers`` (None: the cores this process may run on)
_limit: list[int | None] = [None]


def available_workers() -> int:
    """The cores this process may run on (its CPU affinity where the platform has one), or the limit
    set by ``limit_workers``."""
    if _limit[0] is not None:
        return _limit[0]
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:   # no affinity on this platform
        return os.cpu_count() or 1


@contextlib.contextmanager
def limit_workers(workers: int) -> Iterator[None]:
    """Within the block, ``available_workers()`` is ``workers`` (1: every map runs in this process)."""
    previous, _limit[0] = _limit[0], max(1, int(workers))
    try:
        yield
    finally:
        _limit[0] = previous


def can_fork() -> bool:
    """True when a fork pool is safe here: Linux, and only this thread runs Python."""
    return (sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()
            and threading.active_count() == 1)


def ordered_map(fn: Callable[[T], R], items: Iterable[T], *, workers: int | None = None) -> Iterator[R]:
    """fn(item) for every item, in order (module docstring); ``fn`` must be a module-level function.

    ``workers`` None means ``available_workers()``.
    """
    items = list(items)
    count = min(available_workers() if workers is None else int(workers), len(items))
    if count <= 1 or not can_fork():
        yield from map(fn, items)
        return
    pool = ProcessPoolExecutor(max_workers=count, mp_context=multiprocessing.get_context("fork"))
    try:
        futures = [pool.submit(_guarded, fn, item) for item in items]
        for item, future in zip(items, futures):
            try:
                done, value = future.result()
            except BrokenProcessPool:   # a worker died (e.g. killed): this item and the rest here
                done = False
            yield value if done else fn(item)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _guarded(fn: Callable[[T], R], item: T) -> tuple[bool, R | None]:
    """(True, fn(item)), or (False, None) when fn raises (the caller repeats the item itself)."""
    try:
        return True, fn(item)
    except Exception:  # noqa: BLE001 -- re-raised by the caller's own run of the item
        return False, None
