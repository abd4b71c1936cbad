"""robust_pi.io.fork_worker: a job's result is what the call gives here, whether the helper ran it, failed
at it, died or could not be forked; shared objects reach the helper without pickling."""

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from robust_pi.errors import NumericalFailure
from robust_pi.io.fork_worker import ForkWorker

REPO = Path(__file__).resolve().parents[2]

_IN_A_FRESH_PROCESS = """
import os, signal, sys, threading, time
from robust_pi.errors import NumericalFailure
from robust_pi.io.fork_worker import ForkWorker
from tests.core.test_fork_worker import fails, kill_self, pid_and, total

class NotPicklable:
    def __init__(self):
        self.lock = threading.Lock()     # a lock does not pickle
        self.values = [1, 2, 3]

shared = NotPicklable()
with ForkWorker({"shared": shared}) as helper:
    assert helper.forked, "single-threaded on Linux: the helper forks"
    jobs = [helper.submit(pid_and, x) for x in range(5)]
    by_name = helper.submit(total, shared)                   # sent by name, not pickled
    failing = helper.submit(fails, 7)
    after = helper.submit(pid_and, 99)
    shared.values.append(100)                                # after the fork: the helper keeps its copy
    values = [j.result() for j in jobs]
    assert [v for _, v in values] == [x * x for x in range(5)], values
    assert {pid for pid, _ in values} == {helper._pid}, values   # all in the helper
    assert by_name.result() == 6, "the helper's copy of the shared object as at the fork"
    try:
        failing.result()
        raise AssertionError("the failing job must raise here")
    except NumericalFailure as exc:                          # the real exception, raised by the call here
        assert exc.step == "step 7" and exc.hint == "try 8", exc
    assert after.result()[1] == 99 * 99
    unpicklable = helper.submit(pid_and, 3, extra=lambda: None)   # a lambda does not pickle: runs here
    assert unpicklable.result() == (os.getpid(), 9)
    helper.submit(time.sleep, 0.5)                           # keeps the helper busy while the next two arrive
    normal, urgent = helper.submit(time.monotonic), helper.submit_first(time.monotonic)
    assert urgent.result() < normal.result(), "submit_first runs before the jobs waiting in the helper"
    doomed = helper.submit(kill_self)                        # the helper dies: the job and later ones run here
    later = helper.submit(pid_and, 4)
    assert doomed.result() == os.getpid()
    assert later.result() == (os.getpid(), 16)
print("ok")
"""


def pid_and(x, extra=None):
    return os.getpid(), x * x


def total(obj):
    return sum(obj.values)


def fails(x):
    from robust_pi.errors import NumericalFailure

    raise NumericalFailure(f"step {x}", "went wrong", f"try {x + 1}")


def kill_self():
    """In the helper: end it abruptly (os._exit, no reply); run here: this process's id."""
    if os.environ.get("FORK_WORKER_TEST_PARENT") != str(os.getpid()):
        os._exit(9)
    return os.getpid()


@pytest.mark.skipif(sys.platform != "linux", reason="the helper forks on Linux only")
def test_helper_results_equal_local_calls_and_failures_fall_back_here():
    """In a fresh, single-threaded process (this one may run other tests' threads: then nothing forks)."""
    code = "import os; os.environ['FORK_WORKER_TEST_PARENT'] = str(os.getpid())\n" + _IN_A_FRESH_PROCESS
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=str(REPO),
                          env={**os.environ, "PYTHONPATH": str(REPO)}, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"


def test_disabled_or_threaded_runs_each_job_here_when_submitted():
    calls = []
    with ForkWorker(enabled=False) as helper:
        assert not helper.forked
        job = helper.submit(calls.append, 1)
        assert calls == [1]                      # ran at submit
        assert job.result() is None
        failing = helper.submit(fails, 2)        # raises when its result is asked for, as a helper's job
        with pytest.raises(NumericalFailure) as caught:
            failing.result()
        assert caught.value.step == "step 2"
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        with ForkWorker() as helper:             # another thread runs: forking is unsafe, so no helper
            assert not helper.forked
            assert helper.submit(pid_and, 5).result() == (os.getpid(), 25)
    finally:
        release.set()
        other.join()
