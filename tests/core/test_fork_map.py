"""robust_pi.io.fork_map: the pool gives what a map in this process gives, in order, and the same errors."""

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from robust_pi.errors import NumericalFailure
from robust_pi.io.fork_map import available_workers, can_fork, limit_workers, ordered_map


def _square_and_pid(x):
    return x * x, os.getpid()


REPO = Path(__file__).resolve().parents[2]


def _fails_on_three(x):
    if x == 3:
        raise NumericalFailure("step three", "went wrong", "try four")
    return x


_IN_A_FRESH_PROCESS = """
import os, sys
from robust_pi.io.fork_map import can_fork, ordered_map
def square_and_pid(x):
    return x * x, os.getpid()
if not can_fork():
    sys.exit(3)
values = list(ordered_map(square_and_pid, range(12), workers=2))
assert [v for v, _ in values] == [x * x for x in range(12)], values
assert {pid for _, pid in values} - {os.getpid()}, values   # some items ran in a worker
"""


@pytest.mark.skipif(sys.platform != "linux", reason="the pool forks on Linux only")
def test_two_workers_give_the_serial_results_in_order_from_other_processes():
    """In a fresh, single-threaded process (this one may run other tests' threads, and then maps in-process)."""
    done = _fresh_process(_IN_A_FRESH_PROCESS)
    assert done.returncode == 0, done.stderr


def _fresh_process(code: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a new interpreter on this checkout: single-threaded, so the pool may fork."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(REPO)}, timeout=120)


def test_one_worker_maps_in_this_process():
    with limit_workers(1):
        assert available_workers() == 1
        values = list(ordered_map(_square_and_pid, range(5)))
    assert values == [(x * x, os.getpid()) for x in range(5)]


@pytest.mark.parametrize("workers", [1, 2])
def test_an_error_in_fn_is_the_original_exception_at_its_item(workers):
    """A NumericalFailure (keyword fields that pickling would lose) reaches the caller whole, after the
    earlier items."""
    seen = []
    with pytest.raises(NumericalFailure) as caught:
        for value in ordered_map(_fails_on_three, range(6), workers=workers):
            seen.append(value)
    assert seen == [0, 1, 2]
    assert caught.value.step == "step three" and caught.value.hint == "try four"


def test_no_fork_while_another_thread_runs():
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert not can_fork()
        values = list(ordered_map(_square_and_pid, range(4), workers=2))
    finally:
        release.set()
        other.join()
    assert {pid for _, pid in values} == {os.getpid()}


_DEAD_WORKER = """
import os, sys
from robust_pi.io.fork_map import can_fork, ordered_map
PARENT = os.getpid()
def dies_in_a_worker(x):
    if x == 2 and os.getpid() != PARENT:
        os._exit(1)   # a worker killed mid-item
    return x + 1
if not can_fork():
    sys.exit(3)
assert list(ordered_map(dies_in_a_worker, range(6), workers=2)) == [1, 2, 3, 4, 5, 6]
"""


@pytest.mark.skipif(sys.platform != "linux", reason="the pool forks on Linux only")
def test_a_dead_worker_leaves_its_items_to_this_process():
    assert _fresh_process(_DEAD_WORKER).returncode == 0
