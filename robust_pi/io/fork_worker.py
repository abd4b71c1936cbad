"""One ``fork``-ed helper process that runs pure jobs beside this process, results collected later.

``robust_pi.io.fork_map`` maps one function over a list and waits for all of it; a tune run instead
has a few *different* steps that do not depend on each other (the certificate beside the front's
μ_RS and the simulations) and one step whose inputs are known early (the traditional PI's
validation, known before the design). ``ForkWorker`` forks one child when it is created, so the child
inherits every module this process has imported and the ``shared`` objects as they are at that
moment (the problem of a tune run, which need not be picklable); ``submit(fn, *args)`` sends a job
(``fn`` a module-level function, ``args`` pickled, an argument that *is* one of the shared objects sent
by name) and returns a handle whose ``result()`` waits for the job's value. The child runs the jobs
one after another in the order submitted (``submit_first``: before those still waiting) while this
process goes on with its own work, so two independent steps use the two cores.

The results do not depend on where a job ran: each is the same function on the same inputs in a
copy of the same process (the job sees the child's copy of the modules as of the fork, so a job must
not rely on state this process changes after the fork). If the worker cannot be forked (not Linux,
or another thread runs in this process: forking then is unsafe, see fork_map), or ``enabled`` is
False, each job runs here when submitted (if it raises, ``result()`` runs it again and raises there). If a job raises in the child, or the child dies, the job
is run again here when its result is asked for (jobs are pure), so the caller sees the exception
itself (not a pickled copy) and a lost child costs time, not the result.

The child never runs this process's ``atexit`` handlers or flushes its buffers: it ends with
``os._exit``; ``close()`` (or garbage collection of the worker) ends a child that is still running.
"""

from __future__ import annotations

import collections
import gc
import os
import pickle
import select
import signal
import struct
from pathlib import Path
from typing import Any, Callable

from robust_pi.io.fork_map import can_fork

_JOB = struct.Struct("!QQ?")    # a job's header: length, index, urgent
_REPLY = struct.Struct("!QQ")   # a reply's header: length, index


class _Shared:
    """The name of a shared object in a job's arguments (the child substitutes its copy)."""

    def __init__(self, name: str):
        self.name = name


class Job:
    """A submitted job; ``result()`` is fn(*args, **kwargs) (module docstring)."""

    def __init__(self, worker: "ForkWorker | None", index: int, fn: Callable, args: tuple, kwargs: dict,
                 value: Any = None, done: bool = False):
        self._worker, self._index, self._call = worker, index, (fn, args, kwargs)
        self._value, self._done = value, done

    def result(self) -> Any:
        if not self._done:
            ok, value = self._worker._collect(self._index)
            if not ok:   # raised in the child, or the child is gone: here, so the exception is the real one
                fn, args, kwargs = self._call
                value = fn(*args, **kwargs)
            self._value, self._done, self._worker, self._call = value, True, None, None
        return self._value


class ForkWorker:
    """The helper process of the module docstring; ``shared``: objects the child holds from the fork on."""

    def __init__(self, shared: dict[str, Any] | None = None, *, enabled: bool = True):
        self._shared = dict(shared or {})
        self._pid = None
        self._results: dict[int, tuple[bool, Any]] = {}
        self._pending: set[int] = set()   # sent, reply not yet read
        self._next = 0
        if not (enabled and can_fork()):
            return
        jobs_r, jobs_w = os.pipe()
        out_r, out_w = os.pipe()
        _widen(out_w)
        gc.freeze()   # the child's collector leaves the inherited objects alone: fewer copied pages
        pid = os.fork()
        if pid == 0:   # the child
            os.close(jobs_w)
            os.close(out_r)
            _serve(jobs_r, out_w, self._shared)   # never returns
        gc.unfreeze()
        os.close(jobs_r)
        os.close(out_w)
        self._pid, self._jobs, self._out = pid, os.fdopen(jobs_w, "wb"), os.fdopen(out_r, "rb")

    @property
    def forked(self) -> bool:
        """True while jobs go to a child process (False: they run here)."""
        return self._pid is not None

    def submit(self, fn: Callable, *args, **kwargs) -> Job:
        """Send fn(*args, **kwargs) to the child (or run it here: module docstring)."""
        return self._send(False, fn, args, kwargs)

    def submit_first(self, fn: Callable, *args, **kwargs) -> Job:
        """As ``submit``, but the child runs it before the jobs still waiting there (not before the one it
        is running), e.g. a job this process will soon wait for, sent after jobs it will not need for a while."""
        return self._send(True, fn, args, kwargs)

    def _send(self, urgent: bool, fn: Callable, args: tuple, kwargs: dict) -> Job:
        if self._pid is None:   # here, now; an exception is raised by result(), as for a job of the helper
            try:
                return Job(None, -1, fn, args, kwargs, value=fn(*args, **kwargs), done=True)
            except Exception:  # noqa: BLE001 -- result() calls fn again and raises it there
                return Job(self, -1, fn, args, kwargs)
        named = {id(obj): name for name, obj in self._shared.items()}
        wire = lambda value: _Shared(named[id(value)]) if id(value) in named else value   # noqa: E731
        index, self._next = self._next, self._next + 1
        try:
            data = pickle.dumps((fn, tuple(map(wire, args)), {k: wire(v) for k, v in kwargs.items()}),
                                protocol=pickle.HIGHEST_PROTOCOL)
            self._jobs.write(_JOB.pack(len(data), index, urgent) + data)
            self._jobs.flush()
            self._pending.add(index)
        except (pickle.PicklingError, TypeError, AttributeError, OSError):   # not sendable: here, at result()
            self._results[index] = (False, None)
        return Job(self, index, fn, args, kwargs)

    def _collect(self, index: int) -> tuple[bool, Any]:
        """(True, value) of job ``index``, or (False, None) when the child did not deliver it."""
        while index not in self._results and self._pending:
            header = self._out.read(_REPLY.size)
            size, done = _REPLY.unpack(header) if len(header) == _REPLY.size else (0, None)
            message = self._out.read(size) if done is not None else b""
            if done is None or len(message) < size:   # the child is gone: every job without a reply runs here
                self._reap()
                self._results.update((i, (False, None)) for i in self._pending)
                self._pending.clear()
                break
            try:
                reply = pickle.loads(message)
            except Exception:  # noqa: BLE001 -- a value that does not unpickle here: the job runs here
                reply = (False, None)
            self._results[done] = reply
            self._pending.discard(done)
        return self._results.pop(index, (False, None))

    def close(self) -> None:
        """End the child (if any): at the end of its job stream when every reply was read, else by
        SIGTERM; jobs without a result then run here when asked for."""
        if self._pid is None:
            return
        for stream in (self._jobs, self._out):
            try:
                stream.close()
            except OSError:
                pass
        if self._pending:
            try:
                os.kill(self._pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        self._reap()
        self._results.update((i, (False, None)) for i in self._pending)
        self._pending.clear()

    def _reap(self) -> None:
        if self._pid is None:
            return
        try:
            os.waitpid(self._pid, 0)
        except ChildProcessError:
            pass
        self._pid = None

    def __enter__(self) -> "ForkWorker":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        if getattr(self, "_pid", None) is not None:
            self.close()


#: the reply pipe's capacity asked for (Linux; the default 64 KiB would make the helper wait, with a reply
#: such as a certificate.json of 120 KiB written, until this process reads it, instead of starting its next job)
PIPE_BYTES = 1 << 20


def _widen(fd: int) -> None:
    """Ask for ``PIPE_BYTES`` of pipe buffer (best effort: up to the system's limit, else the default)."""
    try:
        import fcntl

        limit = int(Path("/proc/sys/fs/pipe-max-size").read_text())
        fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, min(PIPE_BYTES, limit))
    except (ImportError, AttributeError, OSError, ValueError):
        pass


class _Inbox:
    """The child's end of the job pipe: complete jobs as (index, urgent, message), read as they arrive."""

    def __init__(self, fd: int):
        self.fd, self.buffer, self.closed = fd, b"", False

    def take(self, block: bool) -> list[tuple[int, bool, bytes]]:
        """The jobs complete in the pipe now; with ``block``, wait for at least one (or the end of the stream)."""
        while not self.closed:
            ready = block or select.select([self.fd], [], [], 0)[0]
            if not ready:
                break
            chunk = os.read(self.fd, 1 << 16)
            self.closed = not chunk
            self.buffer += chunk
            jobs = self._split()
            if jobs or not block:
                return jobs
        return self._split()

    def _split(self) -> list[tuple[int, bool, bytes]]:
        jobs = []
        while len(self.buffer) >= _JOB.size:
            size, index, urgent = _JOB.unpack_from(self.buffer)
            if len(self.buffer) < _JOB.size + size:
                break
            jobs.append((index, urgent, self.buffer[_JOB.size:_JOB.size + size]))
            self.buffer = self.buffer[_JOB.size + size:]
        return jobs


def _serve(jobs_fd: int, out_fd: int, shared: dict[str, Any]) -> None:
    """The child's loop: run each job (urgent ones first, else in order), reply (index, (ok, value)); end
    when the job stream has ended and every job has run."""
    code = 0
    try:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        inbox, out = _Inbox(jobs_fd), os.fdopen(out_fd, "wb")
        waiting: dict[bool, collections.deque] = {True: collections.deque(), False: collections.deque()}
        while True:
            for index, urgent, message in inbox.take(block=not (waiting[True] or waiting[False])):
                waiting[urgent].append((index, message))
            if not (waiting[True] or waiting[False]):
                break   # the stream ended
            index, message = (waiting[True] or waiting[False]).popleft()
            try:
                fn, args, kwargs = pickle.loads(message)
                real = lambda value: shared[value.name] if isinstance(value, _Shared) else value   # noqa: E731
                reply = (True, fn(*map(real, args), **{k: real(v) for k, v in kwargs.items()}))
                data = pickle.dumps(reply, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:  # noqa: BLE001 -- the parent runs the job again and sees the exception itself
                data = pickle.dumps((False, None), protocol=pickle.HIGHEST_PROTOCOL)
            out.write(_REPLY.pack(len(data), index) + data)
            out.flush()
    except BaseException:  # noqa: BLE001 -- a broken pipe or a signal: the parent runs what is missing
        code = 1
    finally:
        os._exit(code)
